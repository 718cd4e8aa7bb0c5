"""The one pipeline: the library builds what the command line builds, the
stages hand each other what they need as data, and the seconds name their phase."""

from __future__ import annotations

import importlib
import json
import math
from pathlib import Path

import meshio
import numpy as np
import pytest
from click.testing import CliRunner

import quadmesh
from quadmesh.cli import main
from quadmesh.errors import QuadmeshError
from quadmesh.pipeline import PHASES, pipeline

CASES = Path(__file__).resolve().parent.parent / "cases"
BUNDLED = sorted(CASES.glob("*.yaml"))
QUARTER = CASES / "outline-quarter-plate.yaml"     # a true circular arc, smoothed


@pytest.mark.parametrize("path", BUNDLED, ids=lambda p: p.stem)
def test_library_build_is_the_command_lines_mesh(tmp_path, path):
    mesh = quadmesh.build(quadmesh.load_case(path))
    out = tmp_path / "mesh.vtu"          # binary float64: read back exactly
    result = CliRunner().invoke(main, ["build", str(path), "-o", str(out), "--no-quality"])
    assert result.exit_code == 0, result.stderr
    back = meshio.read(out)
    assert np.array_equal(back.points[:, :2], mesh.points)
    assert np.array_equal(back.cells[0].data, mesh.quads)


def test_outline_build_is_smoothed_as_the_command_line_does():
    case = quadmesh.load_case(QUARTER)
    assert case.smooth is not None
    smoothed = quadmesh.build(case)
    plain = quadmesh.build(case, smooth=False)
    assert not np.array_equal(smoothed.points, plain.points)
    result = pipeline(case)
    assert result.smoothing is not None
    assert np.array_equal(result.mesh.points, smoothed.points)


def _on_circle(mesh, center=(0.0, 0.0), radius=0.3):
    """(S,) relative radius error of the mid-side nodes of the curved sides."""
    curved = mesh.curved
    a, b = mesh.quads, np.roll(mesh.quads, -1, axis=1)
    lo, hi = np.minimum(a, b).astype(np.int64), np.maximum(a, b).astype(np.int64)
    big = np.int64(mesh.points.shape[0])
    side_key = lo * big + hi
    pairs = curved.nodes.astype(np.int64)
    want = pairs.min(axis=1) * big + pairs.max(axis=1)
    on = np.isin(side_key, want)
    assert on.sum() == pairs.shape[0]
    mid = mesh.points[mesh.higher[:, :4][on]]
    return np.abs(np.hypot(*(mid - center).T) / radius - 1)


@pytest.mark.parametrize("quad9", [False, True])
@pytest.mark.parametrize("renumber", ["none", "rcm"])
def test_second_order_after_smoothing_puts_mid_sides_on_the_circle(quad9, renumber):
    result = pipeline(QUARTER, order=2, quad9=quad9, renumber=renumber)
    assert result.smoothing is not None and result.smoothing.moved_nodes > 0
    mesh = result.mesh
    assert mesh.curved is not None and mesh.curved.size > 0
    assert _on_circle(mesh).max() <= 1e-12
    # and the corners of the curved sides stay on it too (smoothing pinned them)
    ends = mesh.points[mesh.curved.nodes.ravel()]
    assert np.abs(np.hypot(*ends.T) / 0.3 - 1).max() <= 1e-12


def test_the_command_line_builds_the_stress_analysts_mesh(tmp_path):
    out = tmp_path / "plate.inp"
    result = CliRunner().invoke(main, ["build", str(QUARTER), "--order", "2", "-o", str(out),
                                       "--json"])
    assert result.exit_code == 0, result.stderr
    assert "Traceback" not in result.stderr
    assert json.loads(result.stdout)["nodes_per_element"] == 8
    assert "TYPE=CPS8" in out.read_text()


def test_stages_called_in_the_wrong_order_say_what_to_do():
    from quadmesh.improve.highorder import elevate
    from quadmesh.improve.smooth import smooth

    mesh = quadmesh.build(quadmesh.load_case(QUARTER))
    high = elevate(mesh)
    with pytest.raises(QuadmeshError, match="smooth the 4-node mesh, then elevate"):
        smooth(high)
    with pytest.raises(QuadmeshError, match="already second order"):
        elevate(high)
    renumbered, _, _ = quadmesh.rcm(mesh)            # renumbering first is fine
    assert _on_circle(elevate(renumbered)).max() <= 1e-12


def test_seconds_name_their_phases_and_add_up(tmp_path):
    import time

    start = time.perf_counter()
    result = pipeline(QUARTER, order=2, renumber="rcm", outputs=[tmp_path / "m.vtu"],
                      plot=tmp_path / "m.png")
    wall = time.perf_counter() - start
    assert list(result.seconds) == [p for p in PHASES if p in result.seconds]
    # every phase ran here but the boundary layers' (tests/test_layers.py)
    assert set(result.seconds) == set(PHASES) - {"layers"}
    total = sum(result.seconds.values())
    assert 0 < total <= wall
    # the phases cover the pipeline's whole wall time, bar the return itself
    assert total >= 0.9 * wall
    plain = pipeline(CASES / "unit-square.yaml", quality=False)
    assert set(plain.seconds) == {"load", "topology", "mesh", "summary"}



def test_quality_beside_the_writes_is_the_serial_summary(tmp_path, monkeypatch):
    """The summary a thread computes while the files are written is the one the
    serial pipeline computes; its wait is timed as the quality phase, in order;
    a write that fails still fails with its own error, the thread awaited."""
    P = importlib.import_module("quadmesh.pipeline")   # the package exports the function
    gmsh_plate = CASES / "plate-gmsh.msh"
    monkeypatch.setattr(P, "_cores", lambda: 2)
    monkeypatch.setattr(P, "OVERLAP_QUADS", 10 ** 12)
    serial = pipeline(gmsh_plate, convert=True, outputs=[tmp_path / "a.msh"])
    monkeypatch.setattr(P, "OVERLAP_QUADS", 0)
    beside = pipeline(gmsh_plate, convert=True, outputs=[tmp_path / "b.msh"])
    assert beside.quality == serial.quality and beside.quality is not None
    assert list(beside.seconds) == [p for p in PHASES if p in beside.seconds]
    assert "quality" in beside.seconds
    assert (tmp_path / "a.msh").read_bytes() == (tmp_path / "b.msh").read_bytes()
    import quadmesh.io

    def disk_full(*args, **kwargs):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(quadmesh.io, "write", disk_full)
    with pytest.raises(OSError, match="No space left"):
        pipeline(gmsh_plate, convert=True, outputs=[tmp_path / "c.msh"])
    import threading                                       # the thread was awaited
    assert not any(t.name.startswith("quadmesh-quality") and t.is_alive()
                   for t in threading.enumerate())
    monkeypatch.undo()
    no_outputs = pipeline(gmsh_plate, convert=True)       # nothing to hide it behind
    assert no_outputs.quality == serial.quality

def test_options_are_checked_before_any_work(tmp_path):
    out = tmp_path / "m.inp"
    with pytest.raises(QuadmeshError, match="9-node"):
        pipeline(QUARTER, order=2, quad9=True, outputs=[out])
    with pytest.raises(QuadmeshError, match="--quad9 needs --order 2"):
        pipeline(QUARTER, quad9=True)
    with pytest.raises(QuadmeshError, match="order must be 1 or 2"):
        pipeline(QUARTER, order=3)
    with pytest.raises(QuadmeshError, match="renumbering must be one of"):
        pipeline(QUARTER, renumber="metis")
    assert not out.exists()


def test_result_summary_is_the_json_of_build(tmp_path):
    result = pipeline(QUARTER, renumber="rcm")
    summary = result.summary()
    assert summary["bandwidth"] == result.bandwidth
    assert summary["area"] == result.area
    assert math.isclose(result.area, 1 - math.pi * 0.09 / 4, rel_tol=2e-3)
    cli = CliRunner().invoke(main, ["build", str(QUARTER), "--renumber", "rcm", "--json"])
    got = json.loads(cli.stdout)
    for key in ("nodes", "quads", "area", "sets", "quality", "bandwidth", "divisions"):
        assert got[key] == summary[key], key
