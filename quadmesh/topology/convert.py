"""The coarse topology of a converted triangle mesh, with what the topology's
words mean for a mesh (a hanging node, inverted triangles)."""

from __future__ import annotations
import numpy as np
from ..input.model import Case
from ..errors import CaseError


def mesh_topology(case: Case):
    """:func:`~quadmesh.topology.coarse_topology` of a converted mesh's case.

    When the topology refuses the mesh and a node hangs on another
    triangle's side -- which the topology may report as a pinched boundary
    or a T-junction, in patch terms -- the error says so instead.
    """
    from .coarse import coarse_topology

    try:
        topo = coarse_topology(case)
    except CaseError as exc:
        # the topology's words for a hanging node, in patch terms
        pinched = "boundary passes through point" in exc.message or \
            "T-junction" in exc.message
        hanging = _hanging_node(case) if pinched else None
        if hanging is None:
            raise
        raise CaseError(hanging, file=exc.file, key=exc.key) from None
    turned = topo.reoriented
    count, total = int(np.count_nonzero(turned)), topo.n_patches
    cells = _cell_words(case)
    if count == total:
        # one orientation, the other way round: the mesh seen from -z
        note = next(i for i, w in enumerate(topo.warnings) if "reoriented" in w)
        topo.warnings[note] = (f"{case.file}: all {total:,} {cells} turn clockwise (the "
                               f"mesh is seen from -z); each was turned round")
    elif count:
        minority = turned if 2 * count <= total else ~turned
        t = int(np.flatnonzero(minority)[0])
        entry = case.entries[int(topo.patch_entry[t])]
        i = int(topo.patch_position[t])
        corners = (entry.n1, entry.n2, entry.n3) if entry.kind != "quad" else \
            (entry.n1, entry.n2, entry.cut4, entry.cut3)
        nodes = ", ".join(str(int(c[i])) for c in corners)
        what = "quad" if entry.kind == "quad" else "triangle"
        raise CaseError(f"{what} with nodes {nodes} is inverted: "
                        f"{min(count, total - count):,} of {total:,} {cells} turn the "
                        f"other way round from the rest", file=case.file,
                        key=f"{entry.label}[{i}]")
    return topo


def _cell_words(case: Case) -> str:
    """What a converted mesh's patches are called: triangles, quads, or both."""
    kinds = {e.kind for e in case.entries}
    if "quad" not in kinds:
        return "triangles"
    return "quads" if len(kinds) == 1 else "cells (triangles and quads)"


def _cell_sides(case: Case):
    """Every side of every cell as point indices (S, 2), with the entry and
    position of its cell (S,) each: triangles 3 sides, quads 4."""
    ids = case.point_ids
    sides, entry_of, position = [], [], []
    for k, entry in enumerate(case.entries):           # triangles, quads
        corners = (entry.n1, entry.n2, entry.n3) if entry.kind != "quad" else \
            (entry.n1, entry.n2, entry.cut4, entry.cut3)
        cell = np.stack([np.searchsorted(ids, c) for c in corners], axis=1)
        m = cell.shape[1]
        sides += [cell[:, [j, (j + 1) % m]] for j in range(m)]
        entry_of.append(np.full(m * cell.shape[0], k))
        position.append(np.tile(np.arange(cell.shape[0]), m))
    return np.concatenate(sides), np.concatenate(entry_of), np.concatenate(position)


def _hanging_node(case: Case) -> str | None:
    """A message naming a node that lies inside a boundary side, or None.

    Only on the error path: boundary sides from one sort of all sides, then
    boundary nodes against boundary sides through the topology's box grid.
    """
    from .geometry import COINCIDENT, _domain_size
    from .checks import _box_pairs

    ids, xy = case.point_ids, case.point_xy
    if len(case.entries) == 1:
        entry = case.entries[0]
        tri = np.stack([np.searchsorted(ids, entry.n1), np.searchsorted(ids, entry.n2),
                        np.searchsorted(ids, entry.n3)], axis=1)
        sides = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
        owner = np.tile(np.arange(tri.shape[0]), 3)
        owner_entry = np.zeros_like(owner)
    else:                                        # a mixed mesh: triangles and quads
        sides, owner_entry, owner = _cell_sides(case)
    low, high = sides.min(axis=1), sides.max(axis=1)
    key = low * ids.size + high
    _, inverse, count = np.unique(key, return_inverse=True, return_counts=True)
    single = count[inverse.ravel()] == 1
    edges, owner, owner_entry = sides[single], owner[single], owner_entry[single]
    nodes = np.unique(edges)
    tol = COINCIDENT * _domain_size(xy)
    a, b = xy[edges[:, 0]], xy[edges[:, 1]]
    lo = np.concatenate([np.minimum(a, b), xy[nodes]]) - tol
    hi = np.concatenate([np.maximum(a, b), xy[nodes]]) + tol
    i, j = _box_pairs(lo, hi)
    m = edges.shape[0]
    pick = (i < m) & (j >= m)
    e, v = i[pick], nodes[j[pick] - m]
    pick = (v != edges[e, 0]) & (v != edges[e, 1])
    e, v = e[pick], v[pick]
    p0, d = xy[edges[e, 0]], xy[edges[e, 1]] - xy[edges[e, 0]]
    length = np.hypot(d[:, 0], d[:, 1])
    r = xy[v] - p0
    off = np.abs(d[:, 0] * r[:, 1] - d[:, 1] * r[:, 0]) / length
    along = (r * d).sum(axis=1) / length
    inside = np.flatnonzero((off <= tol) & (along > tol) & (along < length - tol))
    if not inside.size:
        return None
    k = int(inside[0])
    node, side, t = int(ids[v[k]]), ids[edges[e[k]]], int(owner[e[k]])
    at = xy[v[k]]
    cell = case.entries[int(owner_entry[e[k]])]
    what = "quad" if cell.kind == "quad" else "triangle"
    cells = _cell_words(case)
    return (f"node {node} at ({at[0]:.6g}, {at[1]:.6g}) hangs on the side ({side[0]}, "
            f"{side[1]}) of {cell.label}[{t}]: it is a corner of the {cells} on one side "
            f"of that edge but not of the {what} on the other (a hanging node); a "
            f"conforming mesh has the same nodes along an edge from both sides")
