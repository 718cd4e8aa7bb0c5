"""Curved boundaries: mesh nodes on the true circle, not on the coarse chord.

A case's ``curves`` list coarse boundary edges that lie on circles.  The
lattice kernel places every node of such an edge on its chord; :func:`bend`
then moves them onto the circle, at equal angles between the edge's ends, and
carries the same displacement into the patch behind the edge by linear
blending in the lattice's own coordinates, so the patch's other sides (and so
every neighbour) stay exactly where they were and conformity is untouched:

- triangle ``(n1, n2, n3)`` with barycentric ``lambda``: a curved side
  ``a -> b`` with displacement ``d(t) = arc(t) - chord(t)`` moves a node by
  ``(lambda_a + lambda_b) d(lambda_b / (lambda_a + lambda_b))``;
- trapezium with bilinear ``(r, s)``: side ``N1 N2`` moves a node by
  ``(1 - s) d(r)``, side ``N2 N4`` by ``r d(s)``, ``N4 N3`` by ``s d(1 - r)``,
  ``N3 N1`` by ``(1 - r) d(1 - s)`` (the displacement part of a Coons patch).

Each term vanishes on the patch's other sides.  Only the template nodes'
corner weights enter (``tpl.weights``: barycentric for a triangle, bilinear
``(r, s)`` for a trapezium), and a :func:`quadmesh.blocks.template` gives its
nodes the same weights as the paper's lattice, so both schemes bend alike.
The bent patches are then
checked: a quad that would invert is a located error (the coarse edge spans
too much of its circle for the patch behind it).

The area of the meshed region is that of the polygon through the bent
boundary nodes; :func:`area_change` gives it per patch, so the topology's
patch areas and the mesh still agree to rounding.
"""

from __future__ import annotations


import numpy as np

from .lattice import template as lattice_template
from ..topology.curves import CurvedEdges, _side_ends, arc_points


def bend(topo, points: np.ndarray, quads: np.ndarray, patch: np.ndarray,
         quad_start: np.ndarray, template=lattice_template) -> None:
    """Move the nodes of curved patches onto their curves (in place); see module doc.

    points : (N, 2) float64, modified; quads : (M, 4); patch : (M,) patch of
    each quad; quad_start : (P,) int, the first quad of each patch (a
    patch's quads are consecutive); template : the scheme's template function
    ``(n, L) -> LatticeTemplate`` the mesh was built with (the patch's quads
    are its template's quads, in order).
    """
    curved = topo.curved
    if curved is None or curved.edge.size == 0:
        return
    a, b = _side_ends(topo, curved)
    patches = np.unique(curved.patch)
    shapes = np.stack([topo.divisions[patches], topo.layers[patches]], axis=1)
    uniq, shape_of = np.unique(shapes, axis=0, return_inverse=True)
    shape_of = shape_of.ravel()
    for s, (n, L) in enumerate(uniq.tolist()):           # one pass per patch shape
        tpl = template(n, L)
        group = patches[shape_of == s]
        table = _node_table(tpl, quads, quad_start[group])     # (G, local)
        w = np.concatenate([tpl.weights, tpl.centroid_weights])  # (local, 4)
        disp = np.zeros(table.shape + (2,))
        slot = np.searchsorted(group, curved.patch)
        mine = np.flatnonzero(np.isin(curved.patch, group))
        for side in range(4):
            k = mine[curved.side[mine] == side]
            if k.size == 0:
                continue
            t, weight = _side_coordinates(w, side, triangle=(L == n))
            arc = arc_points(curved.center[k], curved.radius[k], a[k], b[k], t)
            chord = a[k][:, None] + (b[k] - a[k])[:, None] * t[None, :, None]
            d = arc - chord
            d[:, (t <= 0) | (t >= 1)] = 0.0             # exactly zero at the corners
            disp[slot[k]] += weight[None, :, None] * d
        # nodes shared between patches get zero from every patch but their own
        np.add.at(points, table.ravel(), disp.reshape(-1, 2))
    _exact_edge_nodes(topo, curved, points)
    _check_bent(topo, points, quads, patch, patches)


def _node_table(tpl, quads, starts) -> np.ndarray:
    """Global node ids (G, local) of each patch's template nodes, from its quads."""
    per = tpl.quads.shape[0]
    rows = starts[:, None] + np.arange(per)                  # (G, per)
    table = np.empty((starts.size, tpl.local_nodes), dtype=np.int64)
    table[:, tpl.quads.ravel()] = quads[rows].reshape(starts.size, -1)
    return table


def _side_coordinates(w: np.ndarray, side: int, triangle: bool):
    """Parameter along ``side`` and blending weight for template nodes (local,)."""
    if triangle:
        lam = np.stack([w[:, 0], w[:, 1], w[:, 2] + w[:, 3]], axis=1)
        i, j = {0: (0, 1), 1: (1, 2), 3: (2, 0)}[side]
        weight = lam[:, i] + lam[:, j]
        t = np.where(weight > 0, lam[:, j] / np.where(weight > 0, weight, 1), 0.0)
        return np.clip(t, 0, 1), weight
    s = w[:, 2] + w[:, 3]
    r = w[:, 1] + w[:, 2]
    t, weight = {0: (r, 1 - s), 1: (s, r), 2: (1 - r, s), 3: (1 - s, 1 - r)}[side]
    return np.clip(t, 0, 1), weight


def _exact_edge_nodes(topo, curved: CurvedEdges, points: np.ndarray) -> None:
    """Put each curved edge's own nodes on the circle exactly (not chord + d)."""
    n_v = topo.vertex_ids.size
    inner = topo.edge_divisions - 1
    start = n_v + np.concatenate([[0], np.cumsum(inner)[:-1]])
    d = topo.edge_divisions[curved.edge]
    lo = topo.vertex_xy[topo.edges[curved.edge, 0]]
    hi = topo.vertex_xy[topo.edges[curved.edge, 1]]
    for dd in np.unique(d).tolist():
        sel = np.flatnonzero(d == dd)
        if dd < 2:
            continue
        t = np.arange(1, dd) / dd
        pts = arc_points(curved.center[sel], curved.radius[sel], lo[sel], hi[sel], t)
        idx = start[curved.edge[sel]][:, None] + np.arange(dd - 1)
        points[idx] = pts


def curved_sides(topo) -> tuple[np.ndarray, np.ndarray]:
    """The mesh sides on curves and their midpoints on the curve.

    Returns ``pairs`` (S, 2) int64, the two mesh nodes (documented global
    numbering) of every side that lies on a curved coarse edge, and ``mid``
    (S, 2) float64, the point of the circle halfway (in angle) between them:
    where a second-order element's mid-side node belongs.
    """
    pairs, mids, _, _ = _sides_on_curves(topo)
    return pairs, mids


def mesh_curved_sides(topo):
    """The :class:`~quadmesh.mesh.CurvedSides` of the mesh refined from ``topo``
    (None when the case has no curves), in the documented numbering."""
    from ..mesh import CurvedSides

    if topo.curved is None or topo.curved.edge.size == 0:
        return None
    pairs, _, center, radius = _sides_on_curves(topo)
    return CurvedSides(nodes=pairs, center=center, radius=radius)


def _sides_on_curves(topo):
    """(pairs (S, 2) int64, mid (S, 2), center (S, 2), radius (S,)) of the mesh
    sides on curved coarse edges (see :func:`curved_sides`)."""
    curved = topo.curved
    if curved is None or curved.edge.size == 0:
        return (np.zeros((0, 2), dtype=np.int64), np.zeros((0, 2)), np.zeros((0, 2)),
                np.zeros(0))
    n_v = topo.vertex_ids.size
    inner = topo.edge_divisions - 1
    start = n_v + np.concatenate([[0], np.cumsum(inner)[:-1]])
    d = topo.edge_divisions[curved.edge]
    lo = topo.edges[curved.edge, 0]
    hi = topo.edges[curved.edge, 1]
    pairs, mids, centers, radii = [], [], [], []
    for dd in np.unique(d).tolist():                 # one pass per division count
        sel = np.flatnonzero(d == dd)
        e = curved.edge[sel]
        # the nodes along each edge, low id to high id
        chain = np.concatenate([lo[sel, None], start[e][:, None] + np.arange(dd - 1),
                                hi[sel, None]], axis=1)
        pairs.append(np.stack([chain[:, :-1], chain[:, 1:]], axis=-1).reshape(-1, 2))
        t = (np.arange(dd) + 0.5) / dd
        xy = topo.vertex_xy
        mids.append(arc_points(curved.center[sel], curved.radius[sel], xy[lo[sel]],
                               xy[hi[sel]], t).reshape(-1, 2))
        centers.append(np.repeat(curved.center[sel], dd, axis=0))
        radii.append(np.repeat(curved.radius[sel], dd))
    return (np.concatenate(pairs).astype(np.int64), np.concatenate(mids),
            np.concatenate(centers), np.concatenate(radii))


def _check_bent(topo, points, quads, patch, patches) -> None:
    from ..mesh import signed_areas

    rows = np.flatnonzero(np.isin(patch, patches))
    area = signed_areas(points, quads[rows])
    bad = rows[area <= 0]
    if bad.size:
        p = int(patch[bad[0]])
        case = topo.case
        entry = case.entries[int(topo.patch_entry[p])]
        raise case.error(
            f"{bad.size} quads of {topo.patch_label(p)} would be inverted when its "
            f"boundary is bent onto the curve: the coarse edge spans too much of "
            f"its circle for the patch behind it (use a smaller size, or split "
            f"the edge)", entry.patch_key(int(topo.patch_position[p])))
