"""The blocks scheme: templates, closed-form counts, numbering, invariants, properties."""

import numpy as np
import pytest
from hypothesis import given, settings

from quadmesh import CaseError, case_from_data, coarse_topology, refine
from quadmesh.refinement import blocks
from quadmesh.refinement.mesher import counts
from quadmesh.refinement.lattice import bilinear_weights

from invariants import check_mesh
from test_mesher import SQUARE_HOLE_RING4, UNIT_SQUARE, graded_rings, star_fans


def blocks_mesh(data):
    topo = coarse_topology(case_from_data(data))
    return topo, refine(topo, scheme="blocks")


@pytest.mark.parametrize("n,layers", [(2, 2), (4, 4), (10, 10), (4, 2), (8, 2), (8, 6),
                                      (12, 4), (6, 4)])
def test_template_is_a_quad_mesh_of_the_patch(n, layers):
    tpl = blocks.template(n, layers)
    # counter-clockwise, positive quads in lattice coordinates (j along the base, k up)
    jk = np.stack([tpl.j, tpl.k], axis=1)
    x, y = jk[tpl.quads, 0], jk[tpl.quads, 1]
    area = 0.5 * (x * np.roll(y, -1, 1) - np.roll(x, -1, 1) * y).sum(1)
    assert (area > 0).all()
    full = (n * n - (n - layers) ** 2) / 2            # the truncated lattice's area
    assert area.sum() == pytest.approx(full, rel=1e-12)
    assert tpl.quads.shape[0] == blocks.quad_count(n, layers)
    assert np.array_equal(np.unique(tpl.quads), np.arange(tpl.lattice_nodes))
    # sides: d - 1 inner nodes each, on the side, in boundary direction
    for side, d in zip(tpl.sides, tpl.side_divisions):
        assert side.size == max(int(d) - 1, 0)
    assert np.allclose(tpl.k[tpl.sides[0]], 0) and np.all(np.diff(tpl.j[tpl.sides[0]]) > 0)
    assert np.allclose(tpl.j[tpl.sides[3]], 0) and np.all(np.diff(tpl.k[tpl.sides[3]]) < 0)
    assert tpl.interior.size == blocks.interior_node_count(n, layers)
    # weights are the lattice's corner weights at each node's lattice coordinates
    np.testing.assert_array_equal(tpl.weights, bilinear_weights(n, layers, tpl.k, tpl.j))
    # every interior edge in two quads, boundary edges once (2n + L or 3n of them)
    e = np.sort(np.stack([tpl.quads, np.roll(tpl.quads, -1, 1)], 2).reshape(-1, 2), 1)
    _, use = np.unique(e, axis=0, return_counts=True)
    assert use.max() == 2
    assert (use == 1).sum() == (3 * n if layers == n else 2 * n + layers)


def test_closed_forms():
    assert blocks.quad_count(8, 8) == 3 * 16                  # a triangle: 3 (n/2)^2
    assert blocks.quad_count(8, 2) == 6 * 2 + 3 * 1           # t L + 3 L^2 / 4
    assert blocks.interior_node_count(8, 8) == 1 + 3 * 3 + 3 * 9
    with pytest.raises(ValueError):
        blocks.template(6, 3)


def test_unit_square_and_ring_counts():
    topo, mesh = blocks_mesh(UNIT_SQUARE)                     # n = 8, four triangles
    assert mesh.n_quads == 4 * 3 * 4 ** 2
    # 5 corners, 8 edges of 7 nodes, per triangle a centroid, 3 block edges of 3, 3 x 9
    assert mesh.n_nodes == 5 + 8 * 7 + 4 * (1 + 3 * 3 + 3 * 9)
    check_mesh(mesh, topo, holes=0, scheme="blocks")
    topo, mesh = blocks_mesh(SQUARE_HOLE_RING4)               # n = 4, L = 2
    assert mesh.n_quads == 4 * (2 * 2 + 3)
    check_mesh(mesh, topo, holes=1, scheme="blocks")
    assert mesh.area == pytest.approx(0.75, rel=1e-14)
    assert counts(topo, "blocks").quads == mesh.n_quads


def test_numbering_shares_the_coarse_part_with_the_paper():
    """Coarse vertices and coarse-edge nodes are numbered and placed alike."""
    topo = coarse_topology(case_from_data(SQUARE_HOLE_RING4).with_divisions(8))
    paper, blocked = refine(topo), refine(topo, scheme="blocks")
    shared = topo.vertex_ids.size + int((topo.edge_divisions - 1).sum())
    np.testing.assert_array_equal(paper.points[:shared], blocked.points[:shared])
    assert counts(topo, "blocks").centroids == 0
    # quads patch by patch in case order
    assert np.all(np.diff(blocked.patch) >= 0)


def test_derived_trapezium_is_affine():
    """With derived cut vertices the parallelogram blocks are real parallelograms."""
    topo, mesh = blocks_mesh(SQUARE_HOLE_RING4)
    first = mesh.quads[mesh.patch == 0][0]             # the left parallelogram's first quad
    p = mesh.points[first]
    np.testing.assert_allclose(p[0] + p[2], p[1] + p[3], atol=1e-15)


def test_unknown_scheme():
    topo = coarse_topology(case_from_data(UNIT_SQUARE))
    with pytest.raises(CaseError, match="unknown scheme"):
        refine(topo, scheme="pave")


@settings(max_examples=40, deadline=None)
@given(star_fans())
def test_property_fans(data):
    topo, mesh = blocks_mesh(data)
    check_mesh(mesh, topo, holes=0, scheme="blocks")


@settings(max_examples=40, deadline=None)
@given(graded_rings())
def test_property_graded_rings(drawn):
    data, holes = drawn
    topo, mesh = blocks_mesh(data)
    check_mesh(mesh, topo, holes=holes, scheme="blocks")
