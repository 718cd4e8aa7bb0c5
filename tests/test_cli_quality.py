"""The quality report in `quadmesh build`, `quadmesh quality`, --smooth, --scheme,
--quality-fields and the case file's `smooth:`."""

from __future__ import annotations

import json
from pathlib import Path

import meshio
import numpy as np
import pytest
from click.testing import CliRunner

from quadmesh import io
from quadmesh.cli import main
from quadmesh.measure.quality import METRIC_NAMES, metrics, summary

CASES = Path(__file__).resolve().parent.parent / "cases"
RING4 = CASES / "square-hole-ring4.yaml"
HEXAGON = CASES / "square-hexagon-hole.yaml"


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_build_reports_the_quality_of_what_it_wrote(tmp_path):
    out = tmp_path / "m.vtu"
    result = invoke("build", HEXAGON, "-o", out, "--json")
    assert result.exit_code == 0
    report = json.loads(result.stdout)
    mesh = io.read(out)
    want = summary(metrics(mesh.points, mesh.quads))
    assert set(report["quality"]) == set(want)
    for key, value in want.items():      # floats to rounding (the exact-patch path)
        got = report["quality"][key]
        if isinstance(value, float):
            assert got == pytest.approx(value, rel=1e-12, abs=0), key
        else:
            assert got == value, key
    assert report["smooth"] is None and report["scheme"] == "paper"
    human = invoke("build", HEXAGON)
    for words in ("scaled Jacobian", "p01", "interior angle", "max aspect ratio",
                  "scaled Jacobian < 0.2", "scaled Jacobian <= 0"):
        assert words in human.stderr
    quiet = json.loads(invoke("build", HEXAGON, "--no-quality", "--json").stdout)
    assert quiet["quality"] is None and "quality" not in quiet["seconds"]


def test_smooth_and_blocks(tmp_path):
    plain = json.loads(invoke("build", HEXAGON, "--scheme", "blocks", "--json").stdout)
    out = tmp_path / "s.msh"
    result = invoke("build", HEXAGON, "--smooth", "--scheme", "blocks", "-o", out, "--json")
    report = json.loads(result.stdout)
    assert report["scheme"] == "blocks" and "smooth" in report["seconds"]
    q, s = report["quality"], report["smooth"]
    assert s["scaled_jacobian_min"][0] == plain["quality"]["scaled_jacobian_min"]
    assert q["scaled_jacobian_min"] == s["scaled_jacobian_min"][1]
    assert q["scaled_jacobian_min"] > plain["quality"]["scaled_jacobian_min"]
    assert q["scaled_jacobian_mean"] > plain["quality"]["scaled_jacobian_mean"]
    assert q["n_invalid"] == 0
    mesh = io.read(out)
    assert summary(metrics(mesh.points, mesh.quads)) == q
    human = invoke("build", HEXAGON, "--smooth")
    assert "smoothed" in human.stderr and "->" in human.stderr


def test_check_counts_match_build_for_both_schemes():
    for scheme in ("paper", "blocks"):
        checked = json.loads(invoke("check", RING4, "-n", 8, "--scheme", scheme, "--json").stdout)
        built = json.loads(invoke("build", RING4, "-n", 8, "--scheme", scheme, "--json").stdout)
        assert (checked["nodes"], checked["quads"]) == (built["nodes"], built["quads"])
        assert checked["scheme"] == built["scheme"] == scheme
    assert built["quads"] == 4 * (4 * 4 + 3 * 2 ** 2)          # (n-L) L + 3 L^2 / 4


def test_case_file_smooth_key(tmp_path):
    text = HEXAGON.read_text()
    case = tmp_path / "smooth.yaml"
    case.write_text(text.replace("divisions: 4\n", "divisions: 4\nsmooth:\n  sweeps: 2\n"
                                 "  boundary: fixed\n", 1))
    report = json.loads(invoke("build", case, "--json").stdout)
    assert report["smooth"]["options"] == {"sweeps": 2, "fraction": 0.05, "rings": 2,
                                           "boundary": "fixed", "multilevel": True,
                                           "polish": 2, "side_ratio": 0.1}
    assert json.loads(invoke("build", case, "--no-smooth", "--json").stdout)["smooth"] is None
    bad = tmp_path / "bad.yaml"
    bad.write_text(text.replace("divisions: 4\n", "divisions: 4\nsmooth:\n  sweps: 2\n", 1))
    result = invoke("build", bad)
    assert result.exit_code == 2
    assert result.stderr.strip() == (f"Error: {bad}:21: smooth.sweps: unknown key 'sweps'; "
                                     f"did you mean 'sweeps'?")


def test_quality_fields(tmp_path):
    outs = [tmp_path / f"f.{ext}" for ext in ("vtu", "vtk", "msh", "inp")]
    args = sum((["-o", o] for o in outs), [])
    result = invoke("build", RING4, "--smooth", "--quality-fields", *args)
    assert result.exit_code == 0
    assert "f.inp: the format has no per-element data" in result.stderr
    mesh = io.read(outs[0])
    expected = metrics(mesh.points, mesh.quads)
    for path in outs[:3]:
        cell_data = meshio.read(path).cell_data
        for name in METRIC_NAMES:
            np.testing.assert_array_equal(cell_data[name][0], getattr(expected, name))
    result = invoke("build", RING4, "--quality-fields", "--no-quality")
    assert result.exit_code == 2 and result.stderr.startswith("Error: --quality-fields")


def test_quality_command(tmp_path):
    out = tmp_path / "ring.inp"
    invoke("build", RING4, "-n", 8, "-o", out)
    result = invoke("quality", out, "--json", "--histogram", "--bins", 5)
    assert result.exit_code == 0
    report = json.loads(result.stdout)
    mesh = io.read(out)
    assert report["quality"] == summary(metrics(mesh.points, mesh.quads))
    assert report["quads"] == mesh.n_quads == 144
    assert sum(report["histogram"]["counts"]) == 144
    assert len(report["histogram"]["edges"]) == 6
    human = invoke("quality", out, "--histogram")
    assert human.stdout == "" and "histogram (144 elements)" in human.stderr
    assert "scaled Jacobian" in human.stderr


@pytest.mark.parametrize("name,content", [("bad.msh", "not a mesh\n"), ("none.vtu", None),
                                          ("tri.inp", "*NODE\n1,0,0\n2,1,0\n3,0,1\n"
                                           "*ELEMENT, TYPE=CPS3\n1,1,2,3\n")])
def test_quality_of_a_bad_file_is_one_line_and_exit_2(tmp_path, name, content):
    path = tmp_path / name
    if content is not None:
        path.write_text(content)
    result = invoke("quality", path)
    assert result.exit_code == 2
    assert result.stdout == ""
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"Error: {path}: ")


def test_smoothing_comes_before_second_order(tmp_path):
    out = tmp_path / "q8.msh"
    report = json.loads(invoke("build", HEXAGON, "--smooth", "--order", "2", "-o", out,
                               "--json").stdout)
    assert report["nodes_per_element"] == 8 and report["smooth"]["moved_nodes"] > 0
    mesh = io.read(out)
    cells = meshio.read(out).cells_dict["quad8"]
    mids = mesh.points[cells[:, 4:]]
    ends = (mesh.points[cells[:, :4]] + mesh.points[np.roll(cells[:, :4], -1, axis=1)]) / 2
    np.testing.assert_allclose(mids, ends, rtol=0, atol=1e-15)   # midpoints of moved corners
