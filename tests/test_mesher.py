"""Meshing through the library: invariants, numbering, golden arrays, properties."""

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import quadmesh
from quadmesh import case_from_data, coarse_topology, refine
from quadmesh.refinement.mesher import counts

from invariants import check_mesh

HERE = Path(__file__).parent

UNIT_SQUARE = {
    "divisions": 8,
    "points": {1: [0.0, 0.0], 2: [1.0, 0.0], 3: [1.0, 1.0], 4: [0.0, 1.0], 5: [0.5, 0.5]},
    "fans": [{"n1": [1, 2, 3, 4], "n2": [2, 3, 4, 1], "n3": [5, 5, 5, 5]}],
}
SQUARE_HOLE_RING4 = {
    "divisions": 4,
    "points": {1: [0, 0], 2: [1, 0], 3: [1, 1], 4: [0, 1], 5: [0.5, 0.5]},
    "rings": [{"n1": [1, 2, 3, 4], "n2": [2, 3, 4, 1], "n3": [5, 5, 5, 5],
               "N1": [1, 2, 3, 4], "N2": [2, 3, 4, 1], "N3": [6, 7, 8, 9],
               "N4": [7, 8, 9, 6], "layers": 2}],
}


def mesh_of(data, **kw):
    case = case_from_data(data, **kw)
    topo = coarse_topology(case)
    return topo, refine(topo)


def test_unit_square_counts_and_invariants():
    topo, mesh = mesh_of(UNIT_SQUARE)
    n = 8
    assert mesh.n_quads == 4 * 3 * (n // 2) ** 2
    # 5 corners + 8 edges * (n-1) + 4 interiors + 4 (n/2)^2 centroids
    assert mesh.n_nodes == 5 + 8 * (n - 1) + 4 * ((n - 1) * (n - 2) // 2) + 4 * (n // 2) ** 2
    check_mesh(mesh, topo, holes=0)
    assert mesh.area == pytest.approx(1.0, rel=1e-14)


def test_ring_square_with_hole_counts_and_invariants():
    topo, mesh = mesh_of(SQUARE_HOLE_RING4)
    n, L = 4, 2
    assert mesh.n_quads == 4 * 3 * (2 * n * L - L * L) // 4 == 36
    check_mesh(mesh, topo, holes=1)
    assert mesh.area == pytest.approx(0.75, rel=1e-14)
    # the derived cut vertices are the lattice points at L/n towards the centre
    assert set(topo.derived_ids.tolist()) == {6, 7, 8, 9}
    inner = topo.vertex_xy[np.searchsorted(topo.vertex_ids, [6, 7, 8, 9])]
    np.testing.assert_allclose(inner, [[0.25, 0.25], [0.75, 0.25], [0.75, 0.75],
                                       [0.25, 0.75]])


def test_golden_square_hole_ring4():
    """Exact arrays for the 4-trapezium square with hole at n = 4 (regression);
    coordinates to rounding (the kernel may evaluate the same map differently)."""
    _, mesh = mesh_of(SQUARE_HOLE_RING4)
    golden = json.loads((HERE / "golden" / "square-hole-ring4-n4.json").read_text())
    np.testing.assert_array_equal(mesh.quads, np.array(golden["quads"]))
    np.testing.assert_allclose(mesh.points, np.array(golden["points"]), rtol=0, atol=4e-16)
    np.testing.assert_array_equal(mesh.patch, np.array(golden["patch"]))


def test_numbering_is_the_documented_one():
    topo, mesh = mesh_of(UNIT_SQUARE)
    n = 8
    # coarse vertices first, by id
    np.testing.assert_array_equal(mesh.points[:5], [[0, 0], [1, 0], [1, 1], [0, 1],
                                                    [0.5, 0.5]])
    # then edge (1, 2) from id 1 to id 2: x = 1/8 .. 7/8 on y = 0
    np.testing.assert_allclose(mesh.points[5:5 + n - 1],
                               np.stack([np.arange(1, n) / n, np.zeros(n - 1)], 1))
    # then one block per patch: its interior lattice nodes, then its centroids,
    # which are the first node of each of its quads
    start, interior, six = 5 + 8 * (n - 1), (n - 1) * (n - 2) // 2, (n // 2) ** 2
    for p in range(4):
        first = start + p * (interior + six)
        centroids = mesh.quads[mesh.patch == p, 0]
        assert set(centroids.tolist()) == set(range(first + interior, first + interior + six))
        inner = np.setdiff1d(mesh.quads[mesh.patch == p], np.arange(start))
        assert set(inner.tolist()) == set(range(first, first + interior + six))


def test_deterministic_arrays():
    a = mesh_of(SQUARE_HOLE_RING4)[1]
    b = mesh_of(SQUARE_HOLE_RING4)[1]
    assert np.array_equal(a.points, b.points) and np.array_equal(a.quads, b.quads)
    assert a.quads.dtype == np.int32


def test_crack_faces_stay_apart():
    # a fan around 9 from 1 round to 8, with 10 at 1's place: a slit 9-1 / 9-10
    ang = np.linspace(0, 2 * np.pi, 9)[:-1]
    pts = {i + 1: [float(np.cos(a)), float(np.sin(a))] for i, a in enumerate(ang)}
    pts[9] = [0.0, 0.0]
    pts[10] = pts[1]
    data = {"divisions": 4, "points": pts,
            "fans": [{"center": 9, "loop": [1, 2, 3, 4, 5, 6, 7, 8, 10],
                      "closed": False}]}
    topo, mesh = mesh_of(data)
    check_mesh(mesh, topo, holes=0)
    _, first = np.unique(mesh.points, axis=0, return_index=True)
    assert first.size < mesh.n_nodes           # coincident nodes exist ...
    assert topo.n_loops == 1                   # ... and the slit is open boundary
    # the slit's nodes: each of the n-1 inner nodes of edges 9-1 and 9-10 doubled
    doubled = mesh.n_nodes - first.size
    assert doubled == 1 + (4 - 1)              # the mouth vertex and the edge nodes


def test_graded_ring_transition_to_a_coarser_fan():
    # ring with base 8 and layers 4 leaves 4 divisions on its top, where a fan
    # with divisions 4 continues: all quads, conforming
    data = {
        "divisions": 8,
        "points": {1: [0, 0], 2: [1, 0], 3: [1, 1], 4: [0, 1], 5: [0.5, 0.5]},
        "rings": [{"center": 5, "loop": [1, 2, 3, 4], "cut": [6, 7, 8, 9], "layers": 4}],
        "fans": [{"center": 5, "loop": [6, 7, 8, 9], "divisions": 4}],
    }
    topo, mesh = mesh_of(data)
    check_mesh(mesh, topo, holes=0)
    assert mesh.area == pytest.approx(1.0, rel=1e-14)
    assert mesh.n_quads == 4 * 3 * (2 * 8 * 4 - 16) // 4 + 4 * 3 * 4


def test_chained_cut_vertices_and_general_quadrilateral_rings():
    # ring 1 derives 6..9 from the square; ring 2 is cut from those; 14..17 given
    data = {
        "divisions": 8,
        "points": {1: [0, 0], 2: [1, 0], 3: [1, 1], 4: [0, 1], 5: [0.5, 0.5],
                   14: [0.4, 0.4], 15: [0.6, 0.4], 16: [0.6, 0.6], 17: [0.4, 0.6]},
        "rings": [
            {"center": 5, "loop": [1, 2, 3, 4], "cut": [6, 7, 8, 9], "layers": 2},
            {"center": 5, "loop": [6, 7, 8, 9], "cut": [10, 11, 12, 13], "layers": 2,
             "divisions": 6},
            {"center": 5, "loop": [10, 11, 12, 13], "cut": [14, 15, 16, 17],
             "layers": 2, "divisions": 4},
        ],
    }
    topo, mesh = mesh_of(data)
    check_mesh(mesh, topo, holes=1)
    assert set(topo.derived_ids.tolist()) == set(range(6, 14))
    assert mesh.area == pytest.approx(1 - 0.2**2, rel=1e-13)


def test_with_divisions_scales_counts_and_keeps_geometry():
    case = case_from_data(SQUARE_HOLE_RING4)
    fine = case.with_divisions(8)
    assert fine.entries[0].layers == 4 and fine.entries[0].divisions == 8
    topo = coarse_topology(fine)
    inner = topo.vertex_xy[np.searchsorted(topo.vertex_ids, [6])]
    np.testing.assert_allclose(inner, [[0.25, 0.25]])
    check_mesh(refine(topo), topo, holes=1)
    with pytest.raises(quadmesh.CaseError, match="not an even integer"):
        case.with_divisions(6)       # layers 2 * 6/4 = 3


def test_clockwise_patches_are_reoriented_with_one_warning():
    data = copy.deepcopy(UNIT_SQUARE)
    data["fans"][0]["n1"], data["fans"][0]["n2"] = [2, 3, 4, 1], [1, 2, 3, 4]
    topo, mesh = mesh_of(data)
    assert topo.reoriented.all()
    assert len(topo.warnings) == 1 and "clockwise" in topo.warnings[0]
    check_mesh(mesh, topo, holes=0)


def test_unused_point_warns():
    data = copy.deepcopy(UNIT_SQUARE)
    data["points"][42] = [3.0, 3.0]
    topo, mesh = mesh_of(data)
    assert any("42" in w for w in topo.warnings)
    assert mesh.n_nodes == mesh_of(UNIT_SQUARE)[1].n_nodes


def test_derived_cut_vertex_used_by_another_patch():
    data = copy.deepcopy(SQUARE_HOLE_RING4)
    data["fans"] = [{"n1": [6], "n2": [7], "n3": [5], "divisions": 2}]  # a quarter of the hole
    data["divisions"] = 4
    topo, mesh = mesh_of(data)
    check_mesh(mesh, topo)
    assert mesh.area == pytest.approx(0.75 + 0.0625)


def test_max_quads_guard():
    topo = coarse_topology(case_from_data(UNIT_SQUARE))
    with pytest.raises(quadmesh.CaseError, match="max-quads"):
        refine(topo, max_quads=10)


def test_counts_without_meshing():
    topo = coarse_topology(case_from_data(UNIT_SQUARE).with_divisions(1000))
    assert counts(topo).quads == 4 * 3 * 500**2


# ---------------------------------------------------------------------------
# properties over generated valid cases


@st.composite
def star_fans(draw):
    """A fan around the origin over a star-shaped polygon (gaps below 180 deg)."""
    k = draw(st.integers(3, 9))
    # gap ratios within [0.6, 1] keep every gap below 2 pi / 2.2 < pi
    gaps = np.array(draw(st.lists(st.floats(0.6, 1.0), min_size=k, max_size=k)))
    angles = np.cumsum(gaps / gaps.sum() * 2 * np.pi)
    assert (np.diff(np.concatenate([[0], angles])) < np.pi).all()
    radii = draw(st.lists(st.floats(0.3, 3.0), min_size=k, max_size=k))
    cx, cy = draw(st.floats(-10, 10)), draw(st.floats(-10, 10))
    points = {i + 1: [cx + r * np.cos(a), cy + r * np.sin(a)]
              for i, (r, a) in enumerate(zip(radii, angles))}
    points[k + 1] = [cx, cy]
    n = 2 * draw(st.integers(1, 5))
    return {"divisions": n, "points": points,
            "fans": [{"center": k + 1, "loop": list(range(1, k + 1))}]}


@st.composite
def graded_rings(draw):
    """A convex polygon: an outer ring (derived cuts) and an inner fan or a hole."""
    k = draw(st.integers(3, 10))
    angles = np.linspace(0, 2 * np.pi, k, endpoint=False)
    angles = angles + np.array(draw(st.lists(st.floats(-0.3, 0.3), min_size=k,
                                             max_size=k))) * (2 * np.pi / k) / 2
    scale = draw(st.floats(0.1, 100.0))
    points = {i + 1: [scale * np.cos(a), scale * np.sin(a)] for i, a in enumerate(angles)}
    centre = k + 1
    points[centre] = [0.0, 0.0]
    half = draw(st.integers(2, 5))
    n = 2 * half
    layers = 2 * draw(st.integers(1, half - 1))
    cut = list(range(k + 2, 2 * k + 2))
    data = {"divisions": n, "points": points,
            "rings": [{"center": centre, "loop": list(range(1, k + 1)), "cut": cut,
                       "layers": layers}]}
    filled = draw(st.booleans())
    if filled:
        data["fans"] = [{"center": centre, "loop": cut, "divisions": n - layers}]
    return data, 0 if filled else 1


@settings(max_examples=60, deadline=None)
@given(star_fans())
def test_property_fans(data):
    topo, mesh = mesh_of(data)
    check_mesh(mesh, topo, holes=0)


@settings(max_examples=60, deadline=None)
@given(graded_rings())
def test_property_graded_rings(drawn):
    data, holes = drawn
    topo, mesh = mesh_of(data)
    check_mesh(mesh, topo, holes=holes)


@settings(max_examples=30, deadline=None)
@given(star_fans(), st.floats(0, 2 * np.pi), st.floats(-50, 50), st.floats(-50, 50))
def test_property_rigid_motion_changes_coordinates_only(data, theta, dx, dy):
    topo, mesh = mesh_of(data)
    c, s = np.cos(theta), np.sin(theta)
    moved = copy.deepcopy(data)
    moved["points"] = {k: [c * x - s * y + dx, s * x + c * y + dy]
                       for k, (x, y) in data["points"].items()}
    _, other = mesh_of(moved)
    assert np.array_equal(mesh.quads, other.quads)
    rotated = mesh.points @ np.array([[c, s], [-s, c]]) + [dx, dy]
    np.testing.assert_allclose(other.points, rotated, atol=1e-9 * (1 + abs(dx) + abs(dy)))
