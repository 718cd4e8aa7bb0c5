"""Curved boundaries in the coarse topology: which coarse edges lie on which circle."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import CaseError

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
