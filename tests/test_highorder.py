"""Second-order quads and node renumbering."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import quadmesh
from quadmesh.improve.highorder import elevate
from quadmesh.improve.renumber import bandwidth, rcm

from invariants import check_mesh, mesh_edges

CASES = Path(__file__).resolve().parent.parent / "cases"


def built(stem: str, n: int | None = None):
    case = quadmesh.load_case(CASES / f"{stem}.yaml")
    if n is not None:
        case = case.with_divisions(n)
    topo = quadmesh.coarse_topology(case)
    return topo, quadmesh.refine(topo)


@pytest.mark.parametrize("quad9", [False, True], ids=["quad8", "quad9"])
@pytest.mark.parametrize("stem", ["square-hole-ring4", "cracked-square", "annulus-16"])
def test_mid_side_nodes_are_shared_midpoints(stem, quad9):
    topo, linear = built(stem)
    mesh = elevate(linear, quad9=quad9)
    assert mesh.nodes_per_element == (9 if quad9 else 8)
    assert mesh.elements.shape == (linear.n_quads, mesh.nodes_per_element)
    # the 4-node mesh is untouched: same corners, same first nodes
    assert np.array_equal(mesh.quads, linear.quads)
    assert np.array_equal(mesh.points[:linear.n_nodes], linear.points)
    check_mesh(linear, topo)
    # one mid-side node per mesh side: shared by both quads of an interior side
    edges, _, _ = mesh_edges(linear.quads)
    mid = mesh.higher[:, :4]
    assert np.unique(mid).size == edges.shape[0]
    assert np.array_equal(np.unique(mid), linear.n_nodes + np.arange(edges.shape[0]))
    corners = mesh.points[mesh.quads]
    np.testing.assert_allclose(mesh.points[mid],
                               0.5 * (corners + np.roll(corners, -1, axis=1)), rtol=0,
                               atol=1e-15 * np.abs(mesh.points).max())
    # the documented order: sides by (low, high) corner node pair
    a, b = mesh.quads, np.roll(mesh.quads, -1, axis=1)
    pair = np.stack([np.minimum(a, b), np.maximum(a, b)], axis=-1).reshape(-1, 2)
    order = np.lexsort((pair[:, 1], pair[:, 0]))
    assert (np.diff(mid.ravel()[order]) >= 0).all()
    # crack faces keep distinct mid-side nodes (coincident, not merged)
    every = np.unique(mesh.elements)
    assert np.array_equal(every, np.arange(mesh.n_nodes))
    if quad9:
        np.testing.assert_allclose(mesh.points[mesh.higher[:, 4]], corners.mean(axis=1))
        assert np.array_equal(mesh.higher[:, 4], linear.n_nodes + edges.shape[0]
                              + np.arange(mesh.n_quads))
    # sets: a boundary side's middle node is the element's mid-side node
    for name, sides in mesh.boundary_sets.items():
        nodes = mesh.side_nodes(sides)
        assert nodes.shape == (sides.shape[0], 3)
        xy = mesh.points[nodes]
        np.testing.assert_allclose(xy[:, 2], 0.5 * (xy[:, 0] + xy[:, 1]), atol=1e-14)
        assert set(mesh.set_nodes(name)) == set(nodes.ravel())


def test_elevate_twice_is_an_error():
    _, mesh = built("unit-square")
    from quadmesh.errors import QuadmeshError

    with pytest.raises(QuadmeshError, match="already"):
        elevate(elevate(mesh))


@pytest.mark.parametrize("order", [1, 2, 9])
def test_rcm_keeps_the_mesh_and_narrows_the_band(order):
    _, mesh = built("annulus-16", 16)
    if order > 1:
        mesh = elevate(mesh, quad9=order == 9)
    out, before, after = rcm(mesh)
    assert before == bandwidth(mesh) and after == bandwidth(out)
    assert after < before / 5
    # the same elements at the same places, only the names changed
    np.testing.assert_array_equal(out.points[out.elements], mesh.points[mesh.elements])
    assert sorted(out.points.tolist()) == sorted(mesh.points.tolist())
    assert np.array_equal(np.unique(out.elements), np.arange(out.n_nodes))
    for name in mesh.boundary_sets:
        np.testing.assert_array_equal(out.boundary_sets[name], mesh.boundary_sets[name])
        np.testing.assert_array_equal(out.points[out.side_nodes(out.boundary_sets[name])],
                                      mesh.points[mesh.side_nodes(mesh.boundary_sets[name])])
    assert out.quads.dtype == mesh.quads.dtype


def test_rcm_moves_node_groups():
    data = {"divisions": 8,
            "points": {1: [0, 0], 2: [1, 0], 3: [1, 1], 4: [0, 1], 5: [0.5, 0.5]},
            "fans": [{"center": 5, "loop": [1, 2, 3, 4]}],
            "nodes": {"corners": [3, 1], "centre": [5]}}
    mesh = quadmesh.build(quadmesh.case_from_data(data))
    out, _, _ = rcm(mesh)
    np.testing.assert_array_equal(out.points[out.node_sets["corners"]], [[1, 1], [0, 0]])
    np.testing.assert_array_equal(out.points[out.node_sets["centre"]], [[0.5, 0.5]])
    assert not np.array_equal(out.node_sets["corners"], mesh.node_sets["corners"])


def test_bandwidth_definition():
    _, mesh = built("unit-square")
    e = mesh.elements.astype(np.int64)
    assert bandwidth(mesh) == int((e.max(1) - e.min(1)).max())
