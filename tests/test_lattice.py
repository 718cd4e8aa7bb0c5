"""The lattice kernel alone: templates, counts and the closed-form formulas."""

import numpy as np
import pytest

from quadmesh.refinement.lattice import (bilinear_weights, interior_node_count, kernel,
    lattice_node_count, map_nodes, quad_count, six_node_count, template)
from quadmesh.mesh import signed_areas

SHAPES = [(n, L) for n in (2, 4, 6, 8, 10, 16) for L in range(2, n + 1, 2)]


@pytest.mark.parametrize("n, L", SHAPES)
def test_template_counts_match_formulas(n, L):
    tpl = template(n, L)
    assert tpl.lattice_nodes == lattice_node_count(n, L)
    assert tpl.six_node.shape == (six_node_count(n, L), 6)
    assert tpl.quads.shape == (quad_count(n, L), 4)
    assert tpl.interior.size == interior_node_count(n, L)
    if L == n:  # a triangle: the paper's 3 (n/2)^2 quads and (n+1)(n+2)/2 nodes
        assert quad_count(n, L) == 3 * (n // 2) ** 2
        assert tpl.lattice_nodes == (n + 1) * (n + 2) // 2
    assert 4 * quad_count(n, L) == 3 * (2 * n * L - L * L)
    # every local node is used by some quad, each corner/side/interior node once
    assert np.array_equal(np.unique(tpl.quads), np.arange(tpl.local_nodes))
    parts = np.concatenate([np.unique(tpl.corners), *tpl.sides, tpl.interior])
    assert np.array_equal(np.sort(parts), np.arange(tpl.lattice_nodes))


@pytest.mark.parametrize("n, L", SHAPES)
def test_template_quads_tile_the_unit_trapezium(n, L):
    tpl = template(n, L)
    # the paper's triangle (0,0), (1,0), (0,1) cut at height L/n
    h = L / n
    corners = np.array([[[0, 0], [1, 0], [1 - h, h], [0, h]]], dtype=float)
    xy = map_nodes(tpl.weights, corners)[0]
    # area coordinates: node (k, j) at (j/n, k/n)
    np.testing.assert_allclose(xy, np.stack([tpl.j / n, tpl.k / n], axis=1), atol=1e-15)
    six = tpl.six_node
    g = xy[six[:, :3]].mean(axis=1)
    local = np.concatenate([xy, g])
    area = signed_areas(local, tpl.quads)
    assert (area > 0).all()
    np.testing.assert_allclose(area.sum(), h - h * h / 2, rtol=1e-13)
    # six-node triangles all have the same area, 4/n^2 of the triangle's
    tri = signed_areas(xy, six[:, :3])
    np.testing.assert_allclose(tri, 2 / n**2, rtol=1e-12)


def test_weights_partition_unity():
    tpl = template(8, 4)
    w = bilinear_weights(8, 4, tpl.k, tpl.j)
    np.testing.assert_allclose(w.sum(axis=1), 1.0)
    assert (w >= 0).all()


@pytest.mark.parametrize("bad", [(3, 2), (4, 3), (4, 6), (0, 0), (4, 0)])
def test_template_rejects_bad_shapes(bad):
    with pytest.raises(ValueError):
        template(*bad)


KERNEL_SHAPES = [(n, L) for n in (2, 4, 6, 8, 12, 18, 26) for L in range(2, n + 1, 2)]


@pytest.mark.parametrize("n, L", KERNEL_SHAPES)
def test_kernel_is_the_templates_block_layout(n, L):
    """The closed-form kernel equals the block arrays derived from the full template."""
    tpl, kern = template(n, L), kernel(n, L)
    assert kern.n_own == tpl.block_weights.shape[0]
    assert kern.n_boundary == tpl.boundary.size
    np.testing.assert_array_equal(kern.block_quads, tpl.block_quads)
    assert kern.block_quads.dtype == np.int32
    np.testing.assert_array_equal(kern.boundary_slots, tpl.boundary_slots)
    np.testing.assert_array_equal(kern.boundary_columns, tpl.boundary_columns)
    np.testing.assert_array_equal(kern.side_divisions, tpl.side_divisions)
    for mine, ref in zip(kern.side_faces, tpl.side_faces):
        np.testing.assert_array_equal(mine, ref)


@pytest.mark.parametrize("n, L", [(2, 2), (4, 2), (6, 6), (10, 4), (16, 8), (18, 18)])
def test_kernel_places_own_nodes_like_the_weights(n, L):
    """Row progressions give the bilinear map of every own node (to rounding)."""
    rng = np.random.default_rng(n * 100 + L)
    vertex_xy = rng.uniform(-3, 3, size=(20, 2))
    ids = rng.permutation(20)[:20].reshape(5, 4)
    if n == L:
        ids[:, 2] = ids[:, 3]                  # a triangle repeats its apex
    ref = map_nodes(template(n, L).block_weights, vertex_xy[ids])
    out = np.full_like(ref, np.nan)
    kernel(n, L).place(vertex_xy, ids, out)
    np.testing.assert_allclose(out, ref, rtol=0, atol=1e-14)
