"""quadmesh sweep: every level written, a table, parallel levels, early refusal."""

import csv
import json
from pathlib import Path

import pytest
from click.testing import CliRunner

import quadmesh
from quadmesh import sweep as sweeps
from quadmesh.cli import main

CASES = Path(__file__).resolve().parent.parent / "cases"
ANNULUS = CASES / "annulus-16.yaml"


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_sweep_writes_every_level_and_a_table(tmp_path):
    pattern = str(tmp_path / "{name}-n{divisions}.vtu")
    result = invoke("sweep", ANNULUS, "-n", "4,8,16", "-o", pattern,
                    "-o", tmp_path / "inp" / "L{level}.inp", "--table", tmp_path / "t.csv")
    assert result.exit_code == 0, result.stderr
    assert result.stdout == ""
    for n in (4, 8, 16):
        assert (tmp_path / f"annulus-16-n{n}.vtu").exists()
    assert sorted(p.name for p in (tmp_path / "inp").iterdir()) == ["L0.inp", "L1.inp",
                                                                     "L2.inp"]
    rows = list(csv.DictReader((tmp_path / "t.csv").open()))
    assert [int(r["divisions"]) for r in rows] == [4, 8, 16]
    quads = [int(r["quads"]) for r in rows]
    assert quads == [16 * 3 * (2 * n * (n // 2) - (n // 2) ** 2) // 4 for n in (4, 8, 16)]
    h = [float(r["h"]) for r in rows]
    assert h[0] == pytest.approx(2 * h[1]) and h[1] == pytest.approx(2 * h[2])
    assert "SJ min" in result.stderr          # the human table


def test_sweep_json_and_parallel_jobs_agree(tmp_path):
    serial = json.loads(invoke("sweep", ANNULUS, "-r", "1,2,3", "--json").stdout)
    parallel = json.loads(invoke("sweep", ANNULUS, "-r", "1,2,3", "--json", "-j", "2").stdout)
    strip = [{k: v for k, v in row.items() if not k.startswith("seconds")}
             for row in serial["levels"]]
    assert strip == [{k: v for k, v in row.items() if not k.startswith("seconds")}
                     for row in parallel["levels"]]
    assert [row["divisions"] for row in serial["levels"]] == [4, 8, 12]


def test_sweep_refuses_a_bad_level_before_writing(tmp_path):
    # annulus-16 has layers 2 at n = 4: n = 6 gives layers 3
    result = invoke("sweep", ANNULUS, "-n", "4,6", "-o", tmp_path / "{divisions}.vtu")
    assert result.exit_code == 2
    assert "not an even integer" in result.stderr and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("pattern, message", [
    ("same.vtu", "for levels 0 and 1"),
    ("{nme}.vtu", "uses {nme}"),
    ("{divisions}.stl", "unknown output format"),
])
def test_sweep_refuses_bad_patterns(tmp_path, pattern, message):
    result = invoke("sweep", ANNULUS, "-n", "4,8", "-o", tmp_path / pattern)
    assert result.exit_code == 2 and message in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_sweep_needs_exactly_one_of_divisions_and_refine():
    assert invoke("sweep", ANNULUS).exit_code == 2
    assert invoke("sweep", ANNULUS, "-n", "4", "-r", "2").exit_code == 2
    assert invoke("sweep", ANNULUS, "-n", "4,x").exit_code == 2


def test_library_sweep_rows_in_level_order():
    case = quadmesh.load_case(ANNULUS)
    levels = sweeps.levels_from(case, divisions=[8, 4])
    rows = sweeps.sweep(case, levels, [])
    assert [r["divisions"] for r in rows] == [8, 4]
    assert all(r["outputs"] == [] for r in rows)


OUTLINE = CASES / "outline-plate-two-holes.yaml"


def test_sweep_levels_are_the_meshes_build_makes(tmp_path):
    """An outline case smooths by default: each sweep level is byte-identical
    to 'quadmesh build' at its divisions, and --no-smooth gives the raw mesh."""
    result = invoke("sweep", OUTLINE, "-n", "2,4", "-o", tmp_path / "s{divisions}.inp",
                    "--quiet")
    assert result.exit_code == 0, result.stderr
    built = invoke("build", OUTLINE, "-n", "4", "-o", tmp_path / "b4.inp")
    assert built.exit_code == 0, built.stderr
    assert (tmp_path / "s4.inp").read_bytes() == (tmp_path / "b4.inp").read_bytes()
    raw = invoke("sweep", OUTLINE, "-n", "4", "-o", tmp_path / "r{divisions}.inp",
                 "--no-smooth", "--quiet")
    assert raw.exit_code == 0, raw.stderr
    assert (tmp_path / "r4.inp").read_bytes() != (tmp_path / "s4.inp").read_bytes()
    rows = {s: json.loads(invoke("sweep", OUTLINE, "-n", "4", flag, "--json").stdout)
            for s, flag in (("smooth", "--smooth"), ("raw", "--no-smooth"))}
    assert rows["smooth"]["levels"][0]["sj_min"] > rows["raw"]["levels"][0]["sj_min"]
