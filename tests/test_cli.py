"""The command line: exit codes, stdout/stderr discipline, real subprocess runs."""

import json
import os
import shutil
import subprocess
import time
import sys
from pathlib import Path

import meshio
import numpy as np
import pytest
from click.testing import CliRunner

import quadmesh
from quadmesh.cli import main

CASES = Path(__file__).resolve().parent.parent / "cases"
RING4 = CASES / "square-hole-ring4.yaml"


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_version_and_help():
    result = invoke("--version")
    assert result.exit_code == 0 and quadmesh.__version__ in result.stdout
    result = invoke("build", "--help")
    assert result.exit_code == 0
    assert "Examples" in result.stdout and "--divisions" in result.stdout
    assert "default: CPS4" in result.stdout          # defaults are shown


def test_build_json_is_the_only_stdout(tmp_path):
    out = tmp_path / "sub" / "mesh.vtu"              # missing folders are created
    result = invoke("build", RING4, "-o", out, "-o", tmp_path / "mesh.inp", "--json")
    assert result.exit_code == 0, result.stderr
    summary = json.loads(result.stdout)
    assert set(summary) >= {"name", "divisions", "nodes", "quads", "area", "outputs",
                            "seconds"}
    assert set(summary["seconds"]) == {"load", "topology", "mesh", "quality", "summary",
                                       "write"}
    assert summary["name"] == "square-hole-ring4" and summary["quads"] == 36
    assert summary["area"] == pytest.approx(0.75)
    assert summary["outputs"] == [str(out), str(tmp_path / "mesh.inp")]
    assert result.stderr == ""
    mesh = meshio.read(out)
    assert mesh.cells_dict["quad"].shape == (36, 4)


def test_build_human_summary_goes_to_stderr(tmp_path):
    result = invoke("build", RING4, "-o", tmp_path / "m.csv")
    assert result.exit_code == 0
    assert result.stdout == ""
    assert "36 quads" in result.stderr and "m.nodes.csv" in result.stderr
    assert (tmp_path / "m.nodes.csv").exists() and (tmp_path / "m.elements.csv").exists()


def test_build_without_outputs_writes_nothing(tmp_path):
    result = invoke("build", RING4)
    assert result.exit_code == 0 and "nothing written" in result.stderr


def test_divisions_option(tmp_path):
    result = invoke("build", RING4, "--divisions", 8, "--json")
    summary = json.loads(result.stdout)
    assert summary["divisions"] == 8
    assert summary["quads"] == 4 * 3 * (2 * 8 * 4 - 16) // 4
    assert summary["area"] == pytest.approx(0.75)       # geometry kept


def test_check_counts_match_build():
    checked = json.loads(invoke("check", RING4, "-n", 16, "--json").stdout)
    built = json.loads(invoke("build", RING4, "-n", 16, "--json").stdout)
    assert checked["nodes"] == built["nodes"] and checked["quads"] == built["quads"]
    assert checked["holes"] == 1 and checked["boundary_loops"] == 2


def test_unknown_extension_is_usage_error_before_meshing(tmp_path):
    result = invoke("build", RING4, "-o", tmp_path / "mesh.stl")
    assert result.exit_code == 2
    assert result.stderr.startswith("Error: ") and "unknown output format" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_unknown_element_type(tmp_path):
    result = invoke("build", RING4, "-o", tmp_path / "m.inp", "--element-type", "C3D8")
    assert result.exit_code == 2 and "element type" in result.stderr


def test_io_failure_exits_1_with_one_line(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    result = invoke("build", RING4, "-o", blocker / "mesh.vtu")
    assert result.exit_code == 1
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: cannot ")
    assert "not a folder" in lines[0]


def test_max_quads_guard(tmp_path):
    result = invoke("build", RING4, "-n", 1000, "--max-quads", 1000, "-o", tmp_path / "m.vtu")
    assert result.exit_code == 2 and "max-quads" in result.stderr
    assert list(tmp_path.iterdir()) == []


def test_same_input_gives_byte_identical_files(tmp_path):
    for name in ("a", "b"):
        assert invoke("build", RING4, "-n", 8, "-o", tmp_path / f"{name}.inp",
                      "-o", tmp_path / f"{name}.csv").exit_code == 0
    for suffix in (".inp", ".nodes.csv", ".elements.csv"):
        assert (tmp_path / f"a{suffix}").read_bytes() == (tmp_path / f"b{suffix}").read_bytes()


def _installed_quadmesh():
    exe = shutil.which("quadmesh", path=str(Path(sys.executable).parent))
    return [exe] if exe else [sys.executable, "-m", "quadmesh"]


def test_real_subprocess_of_the_installed_command(tmp_path):
    out = tmp_path / "mesh.msh"
    proc = subprocess.run([*_installed_quadmesh(), "build", str(RING4), "-o", str(out),
                           "--json"], capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["quads"] == 36 and proc.stderr == ""
    mesh = meshio.read(out, file_format="gmsh")
    assert mesh.cells_dict["quad"].shape == (36, 4)
    # bad input through a real process: exit 2, one line, no traceback
    bad = tmp_path / "bad.yaml"
    bad.write_text("divisions: 3\npoints: {1: [0, 0]}\nfans: []\n")
    proc = subprocess.run([*_installed_quadmesh(), "check", str(bad)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr == f"Error: {bad}:1: divisions: must be even (each six-node " \
        "triangle spans two divisions), got 3\n"



@pytest.mark.skipif(not Path("/proc/self/stat").exists(), reason="start-up is read from /proc")
def test_json_seconds_start_at_the_process_start(tmp_path):
    """The command's phases begin with its start-up (interpreter, imports), so they
    account for what the user waits for; they can never exceed the wall time the
    caller sees (one 10 ms clock tick of slack: the start is read in ticks)."""
    began = time.perf_counter()
    proc = subprocess.run([*_installed_quadmesh(), "build", str(RING4), "-o",
                           str(tmp_path / "m.vtu"), "--json"],
                          capture_output=True, text=True, timeout=120)
    wall = time.perf_counter() - began
    assert proc.returncode == 0, proc.stderr
    seconds = json.loads(proc.stdout)["seconds"]
    assert list(seconds)[:2] == ["startup", "load"]
    assert 0 < seconds["startup"] < wall
    assert sum(seconds.values()) <= wall + 0.011

def test_python_dash_m(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "quadmesh", "--version"],
                          capture_output=True, text=True, timeout=60,
                          env={**os.environ, "PYTHONPATH": str(CASES.parent)})
    assert proc.returncode == 0 and quadmesh.__version__ in proc.stdout


def test_library_build_matches_cli(tmp_path):
    mesh = quadmesh.build(quadmesh.load_case(RING4), divisions=8)
    invoke("build", RING4, "-n", 8, "-o", tmp_path / "m.csv")
    nodes = np.loadtxt(tmp_path / "m.nodes.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(nodes[:, 1:], mesh.points)


def test_plot_case_and_mesh_file(tmp_path):
    png = tmp_path / "pic" / "ring.png"
    result = invoke("plot", RING4, "-o", png, "--coarse", "--color", "patch")
    assert result.exit_code == 0, result.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and result.stdout == ""
    vtu = tmp_path / "m.vtu"
    result = invoke("build", RING4, "-o", vtu, "--plot", tmp_path / "m.svg", "--json")
    assert result.exit_code == 0
    assert str(tmp_path / "m.svg") in json.loads(result.stdout)["outputs"]
    result = invoke("plot", vtu, "-o", tmp_path / "m.pdf", "--color", "quality")
    assert result.exit_code == 0 and (tmp_path / "m.pdf").read_bytes()[:4] == b"%PDF"


def test_plot_refuses_bad_requests_before_work(tmp_path):
    result = invoke("plot", RING4, "-o", tmp_path / "m.gif")
    assert result.exit_code == 2 and result.stderr.startswith("Error: ")
    result = invoke("build", RING4, "-o", tmp_path / "m.vtu", "--plot", tmp_path / "m.gif")
    assert result.exit_code == 2 and not (tmp_path / "m.vtu").exists()
    vtu = tmp_path / "n.vtu"
    invoke("build", RING4, "-o", vtu)
    result = invoke("plot", vtu, "-o", tmp_path / "x.png", "--coarse")
    assert result.exit_code == 2 and "need a case file" in result.stderr
