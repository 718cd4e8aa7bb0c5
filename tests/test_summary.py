"""The cheap mesh summary: total area from the boundary loops, set sizes, counts."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

import quadmesh
from quadmesh import coarse_topology, load_case, refine
from quadmesh.cli import main
from quadmesh.improve.highorder import elevate
from quadmesh.mesh import QuadMesh, quad_area_sum, signed_areas, total_area
from quadmesh.improve.multilevel import smooth_mesh
from quadmesh.improve.renumber import rcm
from quadmesh.measure.summary import mesh_summary, set_sizes

CASES = Path(__file__).resolve().parent.parent / "cases"
CASE_FILES = sorted(CASES.glob("*.yaml"))
TWO_REGIONS = {
    "name": "two-regions", "divisions": 4,
    "points": {1: [0, 0], 2: [1, 0], 3: [1, 1], 4: [0, 1], 5: [0.5, 0.5]},
    "fans": [{"n1": [1, 2], "n2": [2, 3], "n3": 5, "region": "steel"},
             {"n1": [3, 4], "n2": [4, 1], "n3": 5}],
    "boundaries": {"left": [[4, 1]], "bottom": [[1, 2]]},
    "nodes": {"corners": [3, 1]},
}


def quad_sum(mesh: QuadMesh) -> float:
    return float(signed_areas(mesh.points, mesh.quads).sum())


def close(a: float, b: float, mesh: QuadMesh) -> bool:
    """Equal to rounding: relative 1e-12 of the area, or of the squared size
    when the signed area nearly cancels."""
    size = float(np.ptp(mesh.points, axis=0).max()) if mesh.n_nodes else 1.0
    return abs(a - b) <= 1e-12 * max(abs(b), size * size)


def old_set_sizes(mesh: QuadMesh) -> dict:
    """The CLI's set sizes before quadmesh.summary (the reference)."""
    return {
        "boundaries": {name: {"kind": mesh.boundary_kinds.get(name, "case"),
                              "sides": int(sides.shape[0]),
                              "nodes": int(mesh.set_nodes(name).size)}
                       for name, sides in mesh.boundary_sets.items()},
        "nodes": {name: int(nodes.size) for name, nodes in mesh.node_sets.items()},
        "regions": dict(zip(mesh.region_names, np.bincount(
            mesh.regions, minlength=len(mesh.region_names)).tolist())),
    }


@pytest.mark.parametrize("scheme", ["paper", "blocks"])
def test_boundary_area_is_the_quad_sum_on_every_case(scheme):
    for path in CASE_FILES:
        topo = coarse_topology(load_case(path))
        mesh = refine(topo, scheme=scheme)
        assert any(k == "loop" for k in mesh.boundary_kinds.values()), path
        assert close(mesh.area, quad_sum(mesh), mesh), path
        assert close(quad_area_sum(mesh.points, mesh.quads), quad_sum(mesh), mesh), path


@pytest.mark.parametrize("stem", ["annulus-16", "cracked-square", "l-shape-cracked",
                                  "square-quarter-circle-hole", "outline-plate-two-holes"])
def test_boundary_area_after_smoothing_elevation_and_renumbering(stem):
    """Smoothing moves nodes (boundary nodes slide on straight sides and on
    curves), second order adds nodes, RCM renumbers: the identity holds."""
    topo = coarse_topology(load_case(CASES / f"{stem}.yaml"))
    mesh, _ = smooth_mesh(topo, refine(topo, scheme="blocks"), "blocks")
    for m in (mesh, elevate(mesh), rcm(elevate(mesh))[0], rcm(elevate(mesh, quad9=True))[0]):
        assert close(m.area, quad_sum(m), m)


def test_the_area_follows_moved_nodes():
    """Any node positions: jiggle every node (inverting quads) and the
    boundary shoelace still equals the sum of the signed quad areas."""
    mesh = refine(coarse_topology(load_case(CASES / "cracked-square.yaml")))
    rng = np.random.default_rng(3)
    moved = dataclasses.replace(mesh, points=mesh.points + rng.normal(0, 0.05, mesh.points.shape))
    assert (signed_areas(moved.points, moved.quads) < 0).any()
    assert close(moved.area, quad_sum(moved), moved)
    assert not close(moved.area, mesh.area, mesh)        # it did change


def test_a_mesh_without_loops_takes_the_pass():
    mesh = refine(coarse_topology(load_case(CASES / "annulus-16.yaml")))
    bare = dataclasses.replace(mesh, boundary_sets={}, boundary_kinds={})
    assert close(bare.area, quad_sum(mesh), mesh)
    assert bare.area == quad_area_sum(mesh.points, mesh.quads)
    # loop sets that are not the whole boundary are not trusted for the area:
    # a loop the kinds name is missing, a loop does not close, or no set is a loop
    outer = mesh.boundary_sets["outer"]
    for sets, kinds in [({"outer": outer}, mesh.boundary_kinds),
                        ({**mesh.boundary_sets, "outer": outer[:-3]}, mesh.boundary_kinds),
                        (mesh.boundary_sets, {name: "case" for name in mesh.boundary_kinds})]:
        wrong = dataclasses.replace(mesh, boundary_sets=sets, boundary_kinds=kinds)
        assert wrong.area == quad_area_sum(mesh.points, mesh.quads)


def test_empty_mesh():
    empty = QuadMesh(points=np.zeros((0, 2)), quads=np.zeros((0, 4), dtype=np.int32),
                     patch=np.zeros(0, dtype=np.int32))
    assert empty.area == 0.0 and total_area(empty) == 0.0
    assert mesh_summary(empty)["sets"]["regions"] == {"domain": 0}


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 30), st.integers(1, 200), st.integers(1, 70), st.integers(0, 2**32 - 1))
def test_quad_area_sum_is_the_shoelace_sum(n_nodes, n_quads, chunk, seed):
    """Any quads (inverted, collapsed, repeated nodes), any chunking."""
    rng = np.random.default_rng(seed)
    pts = rng.normal(size=(n_nodes, 2)) * 10.0 ** rng.integers(-3, 4)
    quads = rng.integers(0, n_nodes, size=(n_quads, 4)).astype(np.int32)
    want = float(signed_areas(pts, quads).sum())
    # each quad's rounding is a few ulp of its coordinates' products
    scale = n_quads * float(np.abs(pts).max()) ** 2
    assert abs(quad_area_sum(pts, quads, chunk_size=chunk) - want) <= 1e-14 * scale
    # a quad whose diagonals are parallel (collapsed) has area 0 exactly
    flat = np.array([[0, 1, 0, 0], [1, 0, 0, 1], [0, 1, 1, 0]], dtype=np.int32) % n_nodes
    assert quad_area_sum(pts, flat, chunk_size=chunk) == 0.0


@pytest.mark.parametrize("which", ["regions", "cracked-square", "square-duct"])
def test_set_sizes_as_before(which):
    case = (quadmesh.case_from_data(TWO_REGIONS) if which == "regions"
            else load_case(CASES / f"{which}.yaml"))
    mesh = quadmesh.build(case)
    assert set_sizes(mesh) == old_set_sizes(mesh)
    if which == "regions":
        assert set(set_sizes(mesh)["regions"]) == {"steel", "domain"}
        assert sum(set_sizes(mesh)["regions"].values()) == mesh.n_quads


def test_mesh_summary_is_what_build_prints(tmp_path):
    path = CASES / "cracked-square.yaml"
    result = CliRunner().invoke(main, ["build", str(path), "--json"])
    assert result.exit_code == 0, result.output
    printed = json.loads(result.stdout)
    summary = mesh_summary(quadmesh.build(load_case(path)))
    json.dumps(summary)
    for key, value in summary.items():
        assert printed[key] == value, key
