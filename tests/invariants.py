"""The mesh invariants every test asserts (shared by case, property and CLI tests)."""

from __future__ import annotations

import numpy as np

from quadmesh.refinement import blocks
from quadmesh.refinement.mesher import counts
from quadmesh.refinement.lattice import quad_count
from quadmesh.mesh import QuadMesh
from quadmesh.topology.coarse import Topology


def mesh_edges(quads: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Unique undirected edges (E, 2), use counts (E,), and directed edges (4M, 2)."""
    directed = np.stack([quads, np.roll(quads, -1, axis=1)], axis=2).reshape(-1, 2)
    undirected = np.sort(directed, axis=1)
    edges, counts_ = np.unique(undirected, axis=0, return_counts=True)
    return edges, counts_, directed


def boundary_loop_count(quads: np.ndarray, n_nodes: int) -> int:
    """Closed loops formed by the edges used by one quad (each node degree 2)."""
    _, _, directed = mesh_edges(quads)
    key = np.sort(directed, axis=1)
    uniq, inverse, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    boundary = directed[cnt[inverse.ravel()] == 1]
    out_deg = np.bincount(boundary[:, 0], minlength=n_nodes)
    in_deg = np.bincount(boundary[:, 1], minlength=n_nodes)
    assert (out_deg <= 1).all() and (out_deg == in_deg).all(), \
        "boundary is not a set of simple closed loops"
    nxt = np.full(n_nodes, -1)
    nxt[boundary[:, 0]] = boundary[:, 1]
    seen = np.zeros(n_nodes, dtype=bool)
    loops = 0
    for start in boundary[:, 0]:      # test code: a plain walk is clearest
        if seen[start]:
            continue
        loops += 1
        v = start
        while not seen[v]:
            seen[v] = True
            v = nxt[v]
        assert v == start, "boundary walk did not close"
    return loops


def _patch_quads(n: int, L: int, scheme: str) -> int:
    """Quads of one patch, from the closed forms written out per scheme."""
    if L == 0:                                   # a quad patch: one n x n grid
        return n * n
    if scheme == "paper":
        return quad_count(n, L)
    if L == n:                                   # three (n/2) x (n/2) blocks
        return 3 * (n // 2) ** 2
    return 2 * ((n - L) // 2) * L + 3 * (L // 2) ** 2   # two parallelograms + triangle


def check_mesh(mesh: QuadMesh, topo: Topology, *, holes: int | None = None,
               scheme: str | None = None, patch_areas: bool = True) -> None:
    """Assert every invariant of the core issue on ``mesh`` built from ``topo``.

    ``scheme`` is the one the mesh was built with (default: the case's).

    ``patch_areas=False`` (for a smoothed mesh, whose interior nodes have left
    the coarse edges) checks the total area only.
    """
    pts, quads = mesh.points, mesh.quads
    assert pts.dtype == np.float64 and pts.ndim == 2 and pts.shape[1] == 2
    assert quads.ndim == 2 and quads.shape[1] == 4
    assert np.isfinite(pts).all()

    # counts: closed forms per patch, and the documented numbering
    scheme = scheme or topo.case.scheme
    size = counts(topo, scheme)
    per = [_patch_quads(int(n), int(L), scheme)
           for n, L in zip(topo.divisions, topo.layers)]
    assert mesh.n_quads == sum(per) == size.quads
    assert mesh.n_nodes == size.nodes
    assert np.array_equal(np.bincount(mesh.patch, minlength=topo.n_patches), per)
    if scheme == "blocks":
        assert np.array_equal(blocks.quad_count(topo.divisions, topo.layers), per)

    # every quad counter-clockwise with positive area, every node used
    area = mesh.quad_areas()
    assert (area > 0).all(), f"{(area <= 0).sum()} quads not counter-clockwise"
    assert np.array_equal(np.unique(quads), np.arange(mesh.n_nodes)), "unused nodes"
    for c in range(4):  # no repeated node within a quad
        assert (quads[:, c] != quads[:, (c + 1) % 4]).all()

    # the quads tile each patch exactly
    patch_area = topo.patch_areas()
    # Rounding in a shoelace sum scales with the coordinates squared, not with
    # the area: a sliver patch has a large relative error.
    noise = 1e-12 * max(abs(patch_area).max(), float(np.ptp(pts, axis=0).max()) ** 2)
    if patch_areas:
        per_patch = np.bincount(mesh.patch, weights=area, minlength=topo.n_patches)
        np.testing.assert_allclose(per_patch, patch_area, rtol=1e-12, atol=noise)
    np.testing.assert_allclose(area.sum(), patch_area.sum(), rtol=1e-12,
                               atol=noise * topo.n_patches)

    # conformity: each edge in one quad (boundary) or two (interior), opposite ways
    edges, use, directed = mesh_edges(quads)
    assert use.max() <= 2, "an edge is shared by more than two quads"
    assert np.unique(directed, axis=0).shape[0] == directed.shape[0], \
        "two quads traverse an edge in the same direction"

    # boundary: closed loops, one per component plus one per hole
    loops = boundary_loop_count(quads, mesh.n_nodes)
    assert loops == topo.n_loops == topo.n_components + topo.n_holes
    if holes is not None:
        assert topo.n_holes == holes and loops == topo.n_components + holes

    # Euler characteristic of the quad mesh matches the coarse topology
    assert mesh.n_nodes - edges.shape[0] + mesh.n_quads == \
        topo.n_components - topo.n_holes

    check_sets(mesh, topo)


def check_sets(mesh: QuadMesh, topo: Topology) -> None:
    """Assert the named sets are what quadmesh.sets documents."""
    _, _, directed = mesh_edges(mesh.quads)
    key = np.sort(directed, axis=1)
    _, inverse, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    on_boundary = cnt[inverse.ravel()] == 1                 # row 4q + k
    sets = mesh.boundary_sets
    kinds = mesh.boundary_kinds
    assert set(sets) == set(kinds)
    for name, sides in sets.items():
        assert sides.ndim == 2 and sides.shape[1] == 2 and sides.shape[0] > 0, name
        assert on_boundary[sides[:, 0] * 4 + sides[:, 1]].all(), f"{name}: not boundary"
        assert np.unique(sides, axis=0).shape[0] == sides.shape[0], f"{name}: repeated"

    # the loops: outer first, then hole-1.., together every boundary side once
    loops = [n for n in sets if kinds[n] == "loop"]
    holes = [f"hole-{k}" for k in range(1, topo.n_loops - topo.n_components + 1)]
    assert loops == ["outer"] + holes
    everything = np.concatenate([sets[n] for n in loops])
    rows = np.sort(everything[:, 0] * 4 + everything[:, 1])
    assert np.array_equal(rows, np.flatnonzero(on_boundary))
    lowest = []
    for name in loops:
        ends = mesh.side_nodes(sets[name])[:, :2]
        assert np.array_equal(ends[1:, 0], ends[:-1, 1]) or topo.n_components > 1, \
            f"{name}: not in boundary order"
        if topo.n_components == 1:
            assert ends[-1, 1] == ends[0, 0], f"{name}: does not close"
            # starts at its lowest coarse vertex (vertex index = mesh node index)
            assert ends[0, 0] == ends[:, 0][ends[:, 0] < topo.vertex_ids.size].min()
            lowest.append(ends[0, 0])
        xy = mesh.points[ends]
        area = 0.5 * (xy[:, 0, 0] * xy[:, 1, 1] - xy[:, 1, 0] * xy[:, 0, 1]).sum()
        assert (area > 0) == (name == "outer"), f"{name}: wrong orientation"
    assert lowest[1:] == sorted(lowest[1:]), "holes not ordered by lowest point id"

    # crack faces: pairs, each the other reversed in place
    cracks = sorted(n for n in sets if kinds[n] == "crack")
    assert len(cracks) % 2 == 0
    scale = float(np.ptp(mesh.points, axis=0).max())
    for a, b in zip(cracks[::2], cracks[1::2]):
        assert a[:-1] == b[:-1] and a.endswith("-a") and b.endswith("-b")
        face_a = mesh.points[mesh.side_nodes(sets[a])[:, :2]]
        face_b = mesh.points[mesh.side_nodes(sets[b])[:, :2]]
        np.testing.assert_allclose(face_a, face_b[::-1, ::-1], atol=1e-9 * scale)

    regions = mesh.regions
    assert regions.shape == (mesh.n_quads,)
    assert np.array_equal(np.unique(regions), np.arange(len(mesh.region_names)))
    for name, nodes in mesh.node_sets.items():
        assert (nodes >= 0).all() and (nodes < topo.vertex_ids.size).all(), name


def check_layered_mesh(mesh: QuadMesh, topo: Topology, area: float,
                       area_rtol: float = 1e-12) -> None:
    """Assert the invariants of a mesh with boundary layers (quadmesh.layers).

    The interior (the first ``counts(topo).quads`` quads) is the mesh of
    ``topo``; the layers add the closed-form ``layer_counts(topo)``; the whole
    mesh covers ``area`` (the outline's true area, to ``area_rtol``).
    """
    from quadmesh.improve.layers import layer_counts

    size = counts(topo)
    layer_nodes, layer_quads = layer_counts(topo)
    assert mesh.n_quads == size.quads + layer_quads
    assert mesh.n_nodes == size.nodes + layer_nodes
    per = [_patch_quads(int(n), int(L), topo.case.scheme)
           for n, L in zip(topo.divisions, topo.layers)]
    assert np.array_equal(np.bincount(mesh.patch[:size.quads], minlength=topo.n_patches),
                          per)
    q_area = mesh.quad_areas()
    assert (q_area > 0).all(), f"{(q_area <= 0).sum()} quads not counter-clockwise"
    assert np.array_equal(np.unique(mesh.quads), np.arange(mesh.n_nodes)), "unused nodes"
    np.testing.assert_allclose(q_area.sum(), area, rtol=area_rtol)
    edges, use, directed = mesh_edges(mesh.quads)
    assert use.max() <= 2
    assert np.unique(directed, axis=0).shape[0] == directed.shape[0]
    loops = boundary_loop_count(mesh.quads, mesh.n_nodes)
    assert loops == topo.n_loops == topo.n_components + topo.n_holes
    assert mesh.n_nodes - edges.shape[0] + mesh.n_quads == topo.n_components - topo.n_holes
    # sets: loops in boundary order, closed, together every boundary side once
    key = np.sort(directed, axis=1)
    _, inverse, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    on_boundary = cnt[inverse.ravel()] == 1
    sets, kinds = mesh.boundary_sets, mesh.boundary_kinds
    for name, sides in sets.items():
        assert on_boundary[sides[:, 0] * 4 + sides[:, 1]].all(), f"{name}: not boundary"
        assert np.unique(sides, axis=0).shape[0] == sides.shape[0], f"{name}: repeated"
    names = [n for n in sets if kinds[n] == "loop"]
    assert names == ["outer"] + [f"hole-{k}" for k in range(1, topo.n_holes + 1)]
    everything = np.concatenate([sets[n] for n in names])
    assert np.array_equal(np.sort(everything[:, 0] * 4 + everything[:, 1]),
                          np.flatnonzero(on_boundary))
    for name in names:
        ends = mesh.side_nodes(sets[name])[:, :2]
        assert np.array_equal(ends[1:, 0], ends[:-1, 1]), f"{name}: not in boundary order"
        assert ends[-1, 1] == ends[0, 0], f"{name}: does not close"
        xy = mesh.points[ends]
        a = 0.5 * (xy[:, 0, 0] * xy[:, 1, 1] - xy[:, 1, 0] * xy[:, 0, 1]).sum()
        assert (a > 0) == (name == "outer"), f"{name}: wrong orientation"
    for name in sets:
        if kinds[name] == "case":           # a named segment: one connected run
            ends = mesh.side_nodes(sets[name])[:, :2]
            joined = np.count_nonzero(ends[1:, 0] != ends[:-1, 1])
            assert joined <= topo.n_loops, f"{name}: in pieces"
