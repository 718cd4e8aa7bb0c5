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

from dataclasses import dataclass

import numpy as np

from .errors import CaseError
from .lattice import template as lattice_template

#: A curve edge's ends must lie on its circle to this fraction of the radius.
ON_CIRCLE = 1e-6


@dataclass(frozen=True, eq=False)
class CurvedEdges:
    """The coarse boundary edges on circles, as the topology sees them.

    Attributes
    ----------
    edge : (C,) int64
        Index into ``Topology.edges``.
    center : (C, 2) float64
    radius : (C,) float64
    patch, side : (C,) int64
        The patch the edge bounds and which of its sides (0..3, ``N1 N2``,
        ``N2 N4``, ``N4 N3``, ``N3 N1``) it is.
    curve : (C,) int64
        Index of the case's ``curves`` entry it comes from.
    """

    edge: np.ndarray
    center: np.ndarray
    radius: np.ndarray
    patch: np.ndarray
    side: np.ndarray
    curve: np.ndarray


def index_curves(case, vertex_ids, vertex_xy, edges, patch_edges, counts) -> CurvedEdges:
    """Match each ``curves`` edge to a coarse boundary edge; check it lies on its circle."""
    n_v = vertex_ids.size
    rows, keys, centers, radii, which = [], [], [], [], []
    for ci, c in enumerate(case.curves):
        ids = c.edges
        known = np.isin(ids, vertex_ids)
        if not known.all():
            i, j = np.argwhere(~known)[0]
            raise case.error(f"point {ids[i, j]} is not a corner of any patch",
                             c.key + ("edges", int(i)))
        v = np.searchsorted(vertex_ids, ids)
        rows.append(v)
        keys.extend((c.key, i) for i in range(ids.shape[0]))
        centers.append(np.broadcast_to(c.center, (ids.shape[0], 2)))
        radii.append(np.full(ids.shape[0], c.radius))
        which.append(np.full(ids.shape[0], ci))
    v = np.concatenate(rows)
    center = np.concatenate(centers)
    radius = np.concatenate(radii)
    curve = np.concatenate(which)

    def error(k: int, message: str) -> CaseError:
        key, i = keys[k]
        return case.error(message, key + ("edges", i))

    edge_key = edges[:, 0].astype(np.int64) * n_v + edges[:, 1]    # int32 indices: no overflow
    want = np.minimum(v[:, 0], v[:, 1]) * n_v + np.maximum(v[:, 0], v[:, 1])
    pos = np.searchsorted(edge_key, want)
    pos_c = np.minimum(pos, edge_key.size - 1)
    found = edge_key[pos_c] == want
    shown = lambda k: f"[{vertex_ids[v[k, 0]]}, {vertex_ids[v[k, 1]]}]"  # noqa: E731
    if not found.all():
        k = int(np.flatnonzero(~found)[0])
        raise error(k, f"edge {shown(k)} is not an edge of any patch")
    e = pos_c
    if (counts[e] != 1).any():
        k = int(np.flatnonzero(counts[e] != 1)[0])
        raise error(k, f"edge {shown(k)} is inside the domain (shared by two patches); "
                       f"only boundary edges can follow a curve")
    uniq, first, cnt = np.unique(e, return_index=True, return_counts=True)
    if (cnt > 1).any():
        k = int(np.flatnonzero(e == uniq[np.flatnonzero(cnt > 1)[0]])[1])
        raise error(k, f"edge {shown(k)} is listed twice under curves")
    ends = vertex_xy[v]                                      # (C, 2, 2)
    off = np.hypot(*(ends - center[:, None]).transpose(2, 0, 1))
    bad = np.abs(off - radius[:, None]).max(axis=1) > ON_CIRCLE * radius
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise error(k, f"edge {shown(k)} does not lie on its circle (its ends are at "
                       f"distances {off[k, 0]:.9g} and {off[k, 1]:.9g} from the centre, "
                       f"radius {radius[k]:.9g})")
    span = np.abs(_sweep(ends[:, 0] - center, ends[:, 1] - center))
    wide = span > np.radians(179.0)
    if wide.any():
        k = int(np.flatnonzero(wide)[0])
        raise error(k, f"edge {shown(k)} spans {np.degrees(span[k]):.1f} degrees of its "
                       f"circle; a curved edge must span less than 180 (split it)")
    # the patch and side of each edge (boundary edges are in one patch only)
    real = patch_edges >= 0
    owner = np.full(edges.shape[0], -1, dtype=np.int64)
    owner_side = np.full(edges.shape[0], -1, dtype=np.int64)
    p_idx, s_idx = np.nonzero(real)
    owner[patch_edges[p_idx, s_idx]] = p_idx
    owner_side[patch_edges[p_idx, s_idx]] = s_idx
    return CurvedEdges(edge=e, center=np.ascontiguousarray(center), radius=radius,
                       patch=owner[e], side=owner_side[e], curve=curve)


def _sweep(u: np.ndarray, w: np.ndarray) -> np.ndarray:
    """Signed angle (K,) from vectors u to w (K, 2), in (-pi, pi]."""
    return np.arctan2(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0], (u * w).sum(axis=1))


def arc_points(center, radius, a, b, t) -> np.ndarray:
    """Points on the shorter arc from ``a`` to ``b`` at fractions ``t``.

    center, a, b : (C, 2); radius : (C,); t : (C, K) or (K,).  Returns (C, K, 2).
    Equal steps in ``t`` are equal steps in angle.
    """
    ua = a - center
    start = np.arctan2(ua[:, 1], ua[:, 0])
    sweep = _sweep(ua, b - center)
    t = np.broadcast_to(t, (a.shape[0],) + np.shape(t)[-1:]) if np.ndim(t) == 1 else t
    th = start[:, None] + sweep[:, None] * t
    return center[:, None] + radius[:, None, None] * np.stack([np.cos(th), np.sin(th)], -1)


def _side_ends(topo, curved: CurvedEdges):
    """Each curved edge's ends in its patch's direction: (C, 2) and (C, 2)."""
    corners = topo.corners[curved.patch]
    a = corners[np.arange(corners.shape[0]), curved.side]
    b = corners[np.arange(corners.shape[0]), (curved.side + 1) % 4]
    return topo.vertex_xy[a], topo.vertex_xy[b]


def area_change(topo) -> np.ndarray:
    """Signed area (P,) each patch gains when its curved sides are bent."""
    curved = topo.curved
    out = np.zeros(topo.n_patches)
    if curved is None or curved.edge.size == 0:
        return out
    a, b = _side_ends(topo, curved)
    d = topo.edge_divisions[curved.edge]
    for dd in np.unique(d).tolist():                 # one pass per division count
        sel = np.flatnonzero(d == dd)
        t = np.arange(dd + 1) / dd
        poly = arc_points(curved.center[sel], curved.radius[sel], a[sel], b[sel], t)
        poly[:, 0], poly[:, -1] = a[sel], b[sel]
        x, y = poly[..., 0], poly[..., 1]
        shoelace = 0.5 * (x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(1)
        np.add.at(out, curved.patch[sel], shoelace)
    return out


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
    from .mesh import CurvedSides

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
    from .mesh import signed_areas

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
