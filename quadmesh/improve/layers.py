"""Boundary layers: graded structured rows of quads along a wall.

A ``boundary_layers`` entry asks for ``count`` rows of quads along a boundary,
row ``i`` (from the wall) of thickness ``first * ratio**i``, so the layer is
``T = first * (ratio**count - 1) / (ratio - 1)`` thick (``first * count`` when
``ratio == 1``).

Design (docs/case-format.md, "Boundary layers"):

- **Outline input** (``along: NAME``): the named boundary (a named segment, or
  a whole loop ``outer`` / ``hole-K``) is offset into the domain by ``T``
  (:func:`offset_domain`): lines shift along their normal, corners between
  two layered lines take the miter point, arcs become concentric arcs
  (``r -/+ T``), and a segment that the layer ends on (a straight one) is
  trimmed to where the offset curve meets it.  The outline triangulator meshes
  the offset domain; the layer's coarse edges are the offset boundary's
  coarse edges, and ``quadmesh decompose`` writes them as an explicit
  ``boundary_layers: [{edges: [[a, b], ...], first, ratio, count}]`` entry.
- **The mesh** (:func:`attach`, after refinement and smoothing): every mesh
  node ``x`` on the layer's coarse edges gets its wall point ``W = x + T m``:
  ``m`` is the edge's outward normal (a curved edge's radial direction, so
  rows are concentric circles), the miter ``(n1 + n2) / (1 + n1 . n2)`` at a
  corner between two layered edges, and at the end of a layer the direction
  of the boundary edge it ends on, scaled to reach the wall.  Row ``j`` nodes
  are ``W + (D_j / T) (x - W)`` with ``D_j`` the summed thicknesses of the
  first ``j`` rows; row ``count`` is ``x`` itself.  So the layer's outer edge
  *is* the interior mesh's boundary: the same node ids, conformity by
  topology.  Each mesh side ``u -> v`` on the layer gets ``count`` quads
  ``[R(u, j), R(v, j), R(v, j + 1), R(u, j + 1)]`` (counter-clockwise: the
  layer lies to the right of the boundary direction).  Boundary sets on the
  layer's coarse edges move to the wall; a layer's end columns join the sets
  of the boundary edge the layer ends on.

The kernel is array code over the layer's mesh sides and nodes; the only
Python loops run over layer entries and division counts (a handful).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from ..input.layers import _fmt, _meet


# --------------------------------------------------------------------------
# parsing


# --------------------------------------------------------------------------
# outline input: the offset domain


# --------------------------------------------------------------------------
# the mesh


@dataclass(frozen=True, eq=False)
class _Sides:
    """The mesh sides of one layer: u -> v in boundary direction.

    nodes : (S, 2) int64 mesh nodes; normal : (S, 2) outward unit normal of a
    straight side's coarse edge (unused where curved); center : (S, 2);
    curved : (S,) bool; patch : (S,) int64 the interior patch behind it.
    """

    nodes: np.ndarray
    normal: np.ndarray
    center: np.ndarray
    curved: np.ndarray
    patch: np.ndarray
    edge_ends: np.ndarray


def _layer_sides(topo, layer) -> _Sides:
    """The mesh sides along ``layer.edges`` (documented node numbering)."""
    case = topo.case
    ids = layer.edges
    key = layer.key + ("edges",)
    known = np.isin(ids, topo.vertex_ids)
    if not known.all():
        i, j = np.argwhere(~known)[0]
        raise case.error(f"point {ids[i, j]} is not a corner of any patch", key + (int(i),))
    n_v = topo.vertex_ids.size
    vi = np.searchsorted(topo.vertex_ids, ids)
    bkey = topo.boundary_edges[:, 0].astype(np.int64) * n_v + topo.boundary_edges[:, 1]
    order = np.argsort(bkey)
    sk = bkey[order]

    def find(a, b):
        want = a.astype(np.int64) * n_v + b
        pos = np.minimum(np.searchsorted(sk, want), sk.size - 1)
        return np.where(sk[pos] == want, order[pos], -1)

    fwd, back = find(vi[:, 0], vi[:, 1]), find(vi[:, 1], vi[:, 0])
    bidx = np.where(fwd >= 0, fwd, back)
    if (bidx < 0).any():
        i = int(np.flatnonzero(bidx < 0)[0])
        raise case.error(f"edge [{ids[i, 0]}, {ids[i, 1]}] is not a boundary edge of the "
                         f"decomposition (a side of exactly one patch); a layer grows "
                         f"out of the domain from boundary edges", key + (i,))
    uniq, cnt = np.unique(bidx, return_counts=True)
    if (cnt > 1).any():
        i = int(np.flatnonzero(bidx == uniq[np.flatnonzero(cnt > 1)[0]])[1])
        raise case.error(f"edge [{ids[i, 0]}, {ids[i, 1]}] is listed twice", key + (i,))
    ab = topo.boundary_edges[bidx].astype(np.int64)          # boundary direction
    lo, hi = np.minimum(ab[:, 0], ab[:, 1]), np.maximum(ab[:, 0], ab[:, 1])
    ekey = topo.edges[:, 0].astype(np.int64) * n_v + topo.edges[:, 1]
    e = np.searchsorted(ekey, lo * n_v + hi)
    d = np.asarray(topo.edge_divisions)[e]
    start = n_v + np.concatenate([[0], np.cumsum(np.asarray(topo.edge_divisions) - 1)[:-1]])
    xy = topo.vertex_xy
    tang = xy[ab[:, 1]] - xy[ab[:, 0]]
    tang /= np.hypot(tang[:, 0], tang[:, 1])[:, None]
    normal = np.stack([tang[:, 1], -tang[:, 0]], axis=1)     # right: out of the domain
    curved = np.zeros(e.size, dtype=bool)
    center = np.zeros((e.size, 2))
    if topo.curved is not None and topo.curved.edge.size:
        ce = topo.curved.edge
        corder = np.argsort(ce)
        pos = np.minimum(np.searchsorted(ce[corder], e), ce.size - 1)
        hit = ce[corder][pos] == e
        curved = hit
        center[hit] = topo.curved.center[corder[pos[hit]]]
    patch = topo.boundary_sides[bidx, 0].astype(np.int64)
    nodes, normals, centers, curveds, patches, edge_ends = [], [], [], [], [], []
    for dd in np.unique(d).tolist():                         # a handful of counts
        sel = np.flatnonzero(d == dd)
        inner = start[e[sel]][:, None] + np.arange(dd - 1)
        inner = np.where((ab[sel, 0] < ab[sel, 1])[:, None], inner, inner[:, ::-1])
        chain = np.concatenate([ab[sel, :1], inner, ab[sel, 1:]], axis=1)
        nodes.append(np.stack([chain[:, :-1], chain[:, 1:]], axis=-1).reshape(-1, 2))
        for src, dst in ((normal, normals), (center, centers), (curved, curveds),
                         (patch, patches), (ab, edge_ends)):
            dst.append(np.repeat(src[sel], dd, axis=0))
    return _Sides(np.concatenate(nodes), np.concatenate(normals),
                  np.concatenate(centers), np.concatenate(curveds),
                  np.concatenate(patches), np.concatenate(edge_ends))


def layer_counts(topo) -> tuple[int, int]:
    """(nodes, quads) the case's boundary layers add to the mesh of ``topo``."""
    nodes = quads = 0
    for layer in getattr(topo.case, "boundary_layers", ()):
        sides = _layer_sides(topo, layer)
        nodes += np.unique(sides.nodes).size * layer.count
        quads += sides.nodes.shape[0] * layer.count
    return nodes, quads


def attach(mesh):
    """``mesh`` with the boundary layers of its case attached (see the module
    docstring); the mesh itself when the case has none.

    ``mesh`` is the (smoothed or not) mesh of ``mesh.coarse`` in the
    documented numbering, before second order and renumbering.
    """
    topo = mesh.coarse
    layers = getattr(getattr(topo, "case", None), "boundary_layers", ())
    for layer in layers:
        mesh = _attach_one(mesh, topo, layer)
    return mesh


def _normals_at(sides: _Sides, which: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Outward unit normal of sides ``which`` at points ``x`` (K, 2)."""
    n = sides.normal[which].copy()
    c = sides.curved[which]
    if c.any():
        r = x[c] - sides.center[which][c]
        r /= np.hypot(r[:, 0], r[:, 1])[:, None]
        # outward: the same side of the chord as the straight normal
        flip = (r * sides.normal[which][c]).sum(axis=1) < 0
        r[flip] *= -1
        n[c] = r
    return n


def _attach_one(mesh, topo, layer):
    """``mesh`` with one layer: its nodes, quads, sets and curved sides added."""
    case = topo.case
    sides = _layer_sides(topo, layer)
    T = layer.thickness
    D = layer.offsets()
    count = layer.count
    pts = mesh.points
    u, v = sides.nodes[:, 0], sides.nodes[:, 1]
    S = u.size
    nodes = np.unique(sides.nodes)
    n_old = pts.shape[0]
    # the side entering and the side leaving every layer node (-1 at the ends)
    rank = np.searchsorted(nodes, sides.nodes)
    enter = np.full(nodes.size, -1)
    leave = np.full(nodes.size, -1)
    enter[rank[:, 1]] = np.arange(S)
    leave[rank[:, 0]] = np.arange(S)
    if np.bincount(rank[:, 0], minlength=nodes.size).max() > 1 or \
            np.bincount(rank[:, 1], minlength=nodes.size).max() > 1:
        raise case.error("the layer's edges pinch (two of them leave one point)",
                         layer.key + ("edges",))
    x = pts[nodes]
    mid = (enter >= 0) & (leave >= 0)
    m = np.zeros_like(x)
    n_in = _normals_at(sides, np.where(mid, enter, 0), x)
    n_out = _normals_at(sides, np.where(mid, leave, 0), x)
    dot = (n_in * n_out).sum(axis=1)
    if (dot[mid] < -1 + 1e-3).any():
        k = int(np.flatnonzero(mid & (dot < -1 + 1e-3))[0])
        raise case.error(f"the boundary turns back at {_fmt(x[k])}; a layer cannot "
                         f"follow it round", layer.key)
    m[mid] = (n_in[mid] + n_out[mid]) / (1 + dot[mid])[:, None]
    ends = np.flatnonzero(~mid)
    end_curves = {}
    if ends.size:
        m[ends], end_curves = _end_directions(mesh, topo, layer, sides, nodes, x, ends,
                                              enter, leave, T)
    # corners with a curved side, and the layer's ends: the rows are where the
    # two row curves (or the row curve and the boundary the layer ends on)
    # meet, exactly
    mixed = np.flatnonzero(mid & (nodes < topo.vertex_ids.size)
                           & (sides.curved[np.where(mid, enter, 0)]
                              | sides.curved[np.where(mid, leave, 0)])
                           & (np.abs(n_in[:, 0] * n_out[:, 1] - n_in[:, 1] * n_out[:, 0])
                              > 1e-9))
    exact = {}
    for i in mixed.tolist() + ends.tolist():            # a handful of nodes
        if i in end_curves:
            s_l = leave[i] if leave[i] >= 0 else enter[i]
            pair = (_row_curve(sides, s_l, x[i]), lambda o, c=end_curves[i]: c)
        else:
            pair = (_row_curve(sides, enter[i], x[i]), _row_curve(sides, leave[i], x[i]))
        rows = np.empty((count, 2))
        for j in range(count):
            o = T - D[j]
            guess = x[i] + o * m[i]
            hit = _meet(pair[0](o), pair[1](o), guess)
            if hit is None or np.hypot(*(hit - guess)) > 2 * T:
                raise case.error(f"the layer cannot turn the corner at {_fmt(x[i])}: its "
                                 f"rows do not meet there", layer.key)
            rows[j] = hit
        exact[i] = rows
        m[i] = (rows[0] - x[i]) / T
    m = _blend_corners(topo, sides, nodes, x, m, enter, leave, T)
    wall = x + T * m
    # rows: (nodes, count) new node ids, row j = wall + D_j / T (x - wall)
    frac = D[:count] / T
    row_xy = wall[:, None, :] + frac[None, :, None] * (x - wall)[:, None, :]
    for i, rows in exact.items():
        row_xy[i] = rows
    row_id = n_old + np.arange(nodes.size * count).reshape(nodes.size, count)
    table = np.concatenate([row_id, nodes[:, None]], axis=1)   # (nodes, count + 1)
    tu, tv = table[rank[:, 0]], table[rank[:, 1]]                # (S, count + 1)
    quads = np.stack([tu[:, :-1], tv[:, :-1], tv[:, 1:], tu[:, 1:]], axis=-1).reshape(-1, 4)
    points = np.concatenate([pts, row_xy.reshape(-1, 2)])
    from ..mesh import signed_areas
    area = signed_areas(points, quads)
    from ..measure.quality import scaled_jacobian
    bad = (area <= 0) | ~(scaled_jacobian(points, quads) > 0)
    if bad.any():
        q = int(np.flatnonzero(bad)[0])
        at = points[quads[q]].mean(axis=0)
        raise case.error(f"the layer (thickness {T:.6g}) folds near {_fmt(at)}: it is "
                         f"thicker than the mesh along its wall allows there (a corner "
                         f"or a feature narrower than the layer); make it thinner",
                         layer.key)
    m_old = mesh.n_quads
    index = mesh.quads.dtype if points.shape[0] < 2**31 - 1 else np.int64
    new_quads = np.concatenate([mesh.quads, quads.astype(index)])
    patch = np.concatenate([mesh.patch, np.repeat(sides.patch, count).astype(mesh.patch.dtype)])
    region = None
    if mesh.region is not None:
        region = np.concatenate([mesh.region, mesh.region[_owner_quads(mesh, sides)]
                                 .repeat(count)])
    sets = _move_sets(mesh, sides, m_old, count, enter, leave, rank, nodes)
    node_sets = {name: _to_wall(ids, nodes, row_id) for name, ids in mesh.node_sets.items()}
    curved = _curved_rows(mesh.curved, sides, tu, tv, points)
    curved = _curved_ends(curved, end_curves, table, nodes)
    return replace(mesh, points=points, quads=new_quads, patch=patch, region=region,
                   boundary_sets=sets, node_sets=node_sets, curved=curved)


def _to_wall(ids: np.ndarray, nodes: np.ndarray, row_id: np.ndarray) -> np.ndarray:
    """Node group ``ids`` with every layer node replaced by the wall node below it."""
    pos = np.minimum(np.searchsorted(nodes, ids), nodes.size - 1)
    on = nodes[pos] == ids
    out = ids.copy()
    out[on] = row_id[pos[on], 0]
    return out


def _row_curve(sides: _Sides, s: int, x: np.ndarray):
    """``o -> curve``: the line or circle of layer side ``s`` at node ``x`` moved
    out of the domain by ``o`` (``o = T - D_j``: row ``j``)."""
    n = sides.normal[s]
    if not sides.curved[s]:
        t = np.array([-n[1], n[0]])
        return lambda o: ("line", x + o * n, t)
    c = sides.center[s]
    u = x - c
    r = float(np.hypot(*u))
    sign = 1.0 if u @ n > 0 else -1.0            # outward: away from the centre?
    return lambda o: ("circle", c, r + sign * o)


def _curved_ends(curved, end_curves, table, nodes):
    """``curved`` plus the end columns that lie on a circle they end on."""
    from ..mesh import CurvedSides

    extra = [(i, c) for i, c in end_curves.items() if c[0] == "circle"]
    if not extra:
        return curved
    pairs = np.concatenate([np.stack([table[i, :-1], table[i, 1:]], axis=1) for i, _ in extra])
    center = np.concatenate([np.broadcast_to(c[1], (table.shape[1] - 1, 2)) for _, c in extra])
    radius = np.concatenate([np.full(table.shape[1] - 1, c[2]) for _, c in extra])
    if curved is not None and curved.size:
        pairs = np.concatenate([curved.nodes, pairs.astype(curved.nodes.dtype)])
        center = np.concatenate([curved.center, center])
        radius = np.concatenate([curved.radius, radius])
    return CurvedSides(nodes=pairs, center=center, radius=radius)


def _curved_rows(curved, sides: _Sides, tu, tv, points):
    """``mesh.curved`` plus every row side of the layer's curved columns: rows
    along a curved wall are concentric circles (elevation puts their mid-side
    nodes on them)."""
    from ..mesh import CurvedSides

    c = np.flatnonzero(sides.curved)
    if not c.size:
        return curved
    count = tu.shape[1] - 1
    pairs = np.stack([tu[c, :count], tv[c, :count]], axis=-1).reshape(-1, 2)
    center = np.repeat(sides.center[c], count, axis=0)
    radius = np.hypot(*(points[pairs[:, 0]] - center).T)
    if curved is not None and curved.size:
        pairs = np.concatenate([curved.nodes, pairs.astype(curved.nodes.dtype)])
        center = np.concatenate([curved.center, center])
        radius = np.concatenate([curved.radius, radius])
    return CurvedSides(nodes=pairs, center=center, radius=radius)


def _boundary_sides(mesh):
    """Every boundary side of ``mesh`` from its loop sets: (K, 2) [quad, side], (K, 2) nodes."""
    loops = [s for n, s in mesh.boundary_sets.items() if mesh.boundary_kinds.get(n) == "loop"]
    qs = np.concatenate(loops)
    return qs, mesh.side_nodes(qs)[:, :2]


def _owner_quads(mesh, sides: _Sides) -> np.ndarray:
    """The interior quad on each layer side."""
    qs, ends = _boundary_sides(mesh)
    n = mesh.n_nodes
    key = ends[:, 0].astype(np.int64) * n + ends[:, 1]
    order = np.argsort(key)
    want = sides.nodes[:, 0] * n + sides.nodes[:, 1]
    pos = np.minimum(np.searchsorted(key[order], want), key.size - 1)
    return qs[order[pos], 0]


#: Along a straight wall, the rays of the nodes next to a corner turn from the
#: corner's miter (or end) direction to the normal over this many times the
#: miter's tangential reach ``T |m . t|`` (at most half the coarse edge).
BLEND = 3.0


def _blend_corners(topo, sides, nodes, x, m, enter, leave, T):
    """Turn the rays near corners and layer ends gradually (see :data:`BLEND`).

    At a corner the ray is the miter, which reaches ``T (m . t)`` along the
    wall; a node at distance ``s`` from the corner along its straight wall
    gets ``m = n + (m_c . t) max(0, 1 - s / l) t`` with ``l = BLEND T |m_c . t|``
    (at most 0.45 of the run to the next corner), so its wall point moves
    along the wall monotonically and the wall's first elements at a concave
    corner keep about their length instead of ``h - T`` (which folds once
    the mesh spacing ``h`` is below ``T``).  Row lines stay at their distances
    from the wall (the normal part of ``m`` is 1).
    """
    n_v = topo.vertex_ids.size
    s_idx = np.where(leave >= 0, leave, enter)
    straight = ~sides.curved[s_idx]
    normal = sides.normal[s_idx]
    t = np.stack([-normal[:, 1], normal[:, 0]], axis=1)
    c_node = (m * t).sum(axis=1)
    # corners: vertices whose ray leaves the normal (miters, layer ends)
    corner = np.flatnonzero((nodes < n_v) & (np.abs((m * normal).sum(axis=1) - 1) + 
                                              np.abs(c_node) > 1e-9))
    free = np.flatnonzero(straight & ~np.isin(np.arange(nodes.size), corner))
    if not corner.size or not free.size:
        return m
    out = m.copy()
    scale = float(np.ptp(x, axis=0).max()) or 1.0
    cx = x[corner]
    cm = m[corner]
    per_chunk = max(1, (1 << 22) // corner.size)
    for lo in range(0, free.size, per_chunk):            # chunks of nodes
        f = free[lo:lo + per_chunk]
        rel = cx[None, :, :] - x[f, None, :]              # (F, C, 2)
        along = (rel * t[f, None, :]).sum(axis=2)
        off = np.abs((rel * normal[f, None, :]).sum(axis=2))
        on_line = off <= 1e-9 * scale
        extra = np.zeros(f.size)
        ahead = np.where(on_line & (along > 0), along, np.inf)
        behind = np.where(on_line & (along < 0), -along, np.inf)
        ia, ib = ahead.argmin(axis=1), behind.argmin(axis=1)
        da, db = ahead[np.arange(f.size), ia], behind[np.arange(f.size), ib]
        run = da + db
        for dist, ic in ((da, ia), (db, ib)):
            c = (cm[ic] * t[f]).sum(axis=1)
            reach = np.minimum(BLEND * T * np.abs(c), 0.45 * np.where(np.isfinite(run), run,
                                                                       np.inf))
            ok = np.isfinite(dist) & (reach > 0)
            w = np.zeros(f.size)
            w[ok] = np.clip(1 - dist[ok] / reach[ok], 0, 1)
            extra += c * w
        out[f] = normal[f] + extra[:, None] * t[f]
    return out


def _end_directions(mesh, topo, layer, sides, nodes, x, ends, enter, leave, T):
    """``m`` at the layer's ends: along the boundary side it ends on, to the wall."""
    case = topo.case
    qs, bnodes = _boundary_sides(mesh)
    out = np.zeros((ends.size, 2))
    curves = {}
    on_circle = {}
    if mesh.curved is not None and mesh.curved.size:
        cn = mesh.curved.nodes.astype(np.int64)
        key = np.minimum(cn[:, 0], cn[:, 1]) * mesh.n_nodes + np.maximum(cn[:, 0], cn[:, 1])
        on_circle = {"key": key, "curved": mesh.curved}
    for k, i in enumerate(ends.tolist()):               # two per open layer
        node = nodes[i]
        if leave[i] >= 0:            # the layer starts here: the side entering it
            other = np.flatnonzero(bnodes[:, 1] == node)
            s = leave[i]
        else:                        # the layer ends here: the side leaving it
            other = np.flatnonzero(bnodes[:, 0] == node)
            s = enter[i]
        if other.size != 1:
            raise case.error(f"the layer ends at {_fmt(x[i])}, where the boundary "
                             f"pinches", layer.key)
        a, b = bnodes[other[0]]
        d = mesh.points[b] - mesh.points[a]
        if leave[i] < 0:
            d = -d
        d /= np.hypot(*d)
        curves[i] = ("line", x[i], d)
        if on_circle:
            want = min(int(a), int(b)) * mesh.n_nodes + max(int(a), int(b))
            hit = np.flatnonzero(on_circle["key"] == want)
            if hit.size:
                cs = on_circle["curved"]
                curves[i] = ("circle", cs.center[hit[0]], float(cs.radius[hit[0]]))
        n = _normals_at(sides, np.array([s]), x[i:i + 1])[0]
        if sides.curved[s]:
            c = sides.center[s]
            r0 = np.hypot(*(x[i] - c))
            r = r0 + T if (x[i] - c) @ n > 0 else r0 - T
            f = x[i] - c
            b_, cc = float(f @ d), float(f @ f) - r * r
            disc = b_ * b_ - cc
            roots = [] if disc < 0 else [-b_ - math.sqrt(disc), -b_ + math.sqrt(disc)]
            pos = [t for t in roots if t > 0]
            along = min(pos) if pos else None
        else:
            along = T / (d @ n) if d @ n > 0.1 else None
        if along is None or d @ n <= 0.1:
            raise case.error(f"the layer cannot end at {_fmt(x[i])}: the boundary it "
                             f"ends on does not leave the wall (it must run away from "
                             f"the layer's side)", layer.key)
        out[k] = d * along / T
    return out, curves


def _move_sets(mesh, sides, m_old, count, enter, leave, rank, nodes):
    """Boundary sets with the layer's sides moved to the wall, end columns added."""
    n = mesh.n_nodes
    skey = sides.nodes[:, 0] * n + sides.nodes[:, 1]
    order = np.argsort(skey)
    sk = skey[order]
    starts = np.flatnonzero(enter < 0)                 # layer nodes where it begins
    finishes = np.flatnonzero(leave < 0)
    # the end columns, boundary order: down to the wall at a start, up at a finish
    col_start = {int(nodes[i]): np.stack([m_old + leave[i] * count + np.arange(count)[::-1],
                                          np.full(count, 3)], axis=1) for i in starts}
    col_end = {int(nodes[i]): np.stack([m_old + enter[i] * count + np.arange(count),
                                        np.full(count, 1)], axis=1) for i in finishes}
    out = {}
    for name, qs in mesh.boundary_sets.items():        # a handful of sets
        ends = mesh.side_nodes(qs)[:, :2].astype(np.int64)
        key = ends[:, 0] * n + ends[:, 1]
        pos = np.minimum(np.searchsorted(sk, key), sk.size - 1)
        on = sk[pos] == key
        moved = qs.copy()
        moved[on, 0] = m_old + order[pos[on]] * count
        moved[on, 1] = 0
        if col_start or col_end:
            pieces, last = [], 0
            after = np.flatnonzero(np.isin(ends[:, 1], list(col_start)) & ~on)
            before = np.flatnonzero(np.isin(ends[:, 0], list(col_end)) & ~on)
            cuts = sorted([(int(j) + 1, col_start[int(ends[j, 1])]) for j in after]
                          + [(int(j), col_end[int(ends[j, 0])]) for j in before],
                          key=lambda t: t[0])
            for at, col in cuts:
                pieces += [moved[last:at], col.astype(moved.dtype)]
                last = at
            pieces.append(moved[last:])
            moved = np.concatenate(pieces)
        out[name] = moved
    return out


__all__ = ["BoundaryLayer", "attach", "layer_counts", "offset_domain", "parse_layers",
           "with_edges"]
