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
  (``r -/+ T``), a drawing's flattened curve (kind ``"curve"``) becomes its
  fine polyline moved along its normals (a curve again, so its coarse edges
  follow circles through their ends and middles like any curve's), and a
  segment that the layer ends on is trimmed to where the offset curve meets
  it.  A curve bending round on the domain's side more tightly than ``T``
  would fold: one located error.  The outline triangulator meshes
  the offset domain; the layer's coarse edges are the offset boundary's
  coarse edges, and ``quadmesh decompose`` writes them as an explicit
  ``boundary_layers: [{edges: [[a, b], ...], first, ratio, count}]`` entry.
- **The mesh** (:func:`attach`, after refinement and smoothing): every mesh
  node ``x`` on the layer's coarse edges gets its wall point ``W = x + T m``:
  ``m`` is the edge's outward normal (a curved edge's radial direction, so
  rows are concentric circles; on a moved drawing curve the circle of each
  coarse edge, so the wall nodes lie on the circle ``T`` further out, which
  follows the drawn curve as closely as an unlayered curve's edge circles), the miter ``(n1 + n2) / (1 + n1 . n2)`` at a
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
- **Corners** (:func:`_plan`): where two layered sides meet at a convex
  corner, a *corner block* if its worst quad beats the miter column's
  (:func:`quadmesh.input.layers.joins_by_block`: below 120 degrees where the
  rows are the same, ``sin a`` against the miter's ``sin(a / 2)``; where the
  rows differ, against the bent column's :func:`~quadmesh.input.layers.miter_quality`):
  each side's rows end on a column along the other side's moved edge, and
  ``count_a x count_b`` quads on the grid of both layers' row lines fill the
  corner (:func:`_attach_blocks`).  Elsewhere a *miter column* shared by both
  sides; two entries sharing one form a group (one ``count``) attached
  together (:func:`_attach_group`).

The kernel is array code over the layer's mesh sides and nodes; the only
Python loops run over layer entries and division counts (a handful).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from ..input.layers import _fmt, _label, _meet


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


def _take(sides: _Sides, which: np.ndarray) -> _Sides:
    return _Sides(*(getattr(sides, f)[which] for f in _FIELDS))


def _concat(parts) -> _Sides:
    return _Sides(*(np.concatenate([getattr(p, f) for p in parts]) for f in _FIELDS))


_FIELDS = ("nodes", "normal", "center", "curved", "patch", "edge_ends")


@dataclass(frozen=True, eq=False)
class _Group:
    """Layers whose rows meet in shared miter columns, attached together (one
    ``count``).  ``sides`` are their sides, layer by layer; ``keys`` (S, 2)
    int64 the column of each side end: its mesh node, or ``-(b + 1)`` for the
    second column of corner block ``b``; ``layer`` (S,) the position in
    ``layers`` (indices into the case's ``boundary_layers``) of each side's."""

    layers: tuple
    sides: _Sides
    keys: np.ndarray
    layer: np.ndarray


@dataclass(frozen=True, eq=False)
class _Block:
    """A corner block at interior corner node ``node``: layer ``a`` enters it
    along side ``side_a`` of ``sides``, layer ``b`` leaves it along ``side_b``."""

    node: int
    a: int
    b: int
    sides: _Sides
    side_a: int
    side_b: int


def _plan(topo):
    """The case's layers as groups (attached in this order) and corner blocks.

    Every interior corner node where layer sides meet is a miter (the rows of
    both sides share one column: one group, one count) or, at a convex corner
    where that is the better (:func:`quadmesh.input.layers.joins_by_block`), a
    corner block: each side's rows end on a column along the other side's
    edge, and a block of ``count_a x count_b`` quads fills the corner.
    """
    from ..input.layers import corner_block, joins_by_block

    case = topo.case
    layers = tuple(getattr(case, "boundary_layers", ()) or ())
    if not layers:
        return [], []
    per = [_layer_sides(topo, layer) for layer in layers]
    every = _concat(per)
    lay = np.concatenate([np.full(p.nodes.shape[0], k) for k, p in enumerate(per)])
    nodes = every.nodes.astype(np.int64)
    n = int(nodes.max()) + 1
    edge = np.minimum(nodes[:, 0], nodes[:, 1]) * n + np.maximum(nodes[:, 0], nodes[:, 1])
    _, inv, cnt = np.unique(edge, return_inverse=True, return_counts=True)
    if (cnt > 1).any():
        twice = np.flatnonzero(inv == inv[np.flatnonzero(cnt[inv] > 1)[0]])
        k0, k1 = int(lay[twice].min()), int(lay[twice].max())
        raise case.error(f"this layer overlaps {_label(layers[k0].key)}: both follow the "
                         f"boundary at "
                         f"{_fmt(topo.vertex_xy[every.edge_ends[twice[0]]].mean(axis=0))}",
                         layers[k1].key + ("edges",))
    uniq = np.unique(nodes)
    rank = np.searchsorted(uniq, nodes)
    for col in (0, 1):
        many = np.bincount(rank[:, col], minlength=uniq.size) > 1
        if many.any():
            s = np.flatnonzero(many[rank[:, col]])
            raise case.error("the layers' edges pinch (two of them leave or enter one "
                             "point)", layers[int(lay[s].max())].key + ("edges",))
    enter = np.full(uniq.size, -1)
    leave = np.full(uniq.size, -1)
    enter[rank[:, 1]] = np.arange(nodes.shape[0])
    leave[rank[:, 0]] = np.arange(nodes.shape[0])
    n_v = topo.vertex_ids.size
    corner = np.flatnonzero((enter >= 0) & (leave >= 0) & (uniq < n_v))
    e, l = enter[corner], leave[corner]
    xy = topo.vertex_xy[uniq[corner]]
    n_in, n_out = _normals_at(every, e, xy), _normals_at(every, l, xy)
    t_in = np.stack([-n_in[:, 1], n_in[:, 0]], axis=1)
    t_out = np.stack([-n_out[:, 1], n_out[:, 0]], axis=1)
    offsets = [layer.offsets() for layer in layers]
    # one entry's rows are its own: corner_block's rule, for every vertex at once;
    # only where two entries meet may their rows differ
    block = corner_block(t_in, t_out)
    for c in np.flatnonzero(lay[e] != lay[l]):
        block[c] = joins_by_block(t_in[c], t_out[c], offsets[lay[e[c]]], offsets[lay[l[c]]])
    parent = list(range(len(layers)))

    def root(k):
        while parent[k] != k:
            k = parent[k]
        return k

    keys = nodes.copy()
    blocks = []
    for c in range(corner.size):                        # corners: a handful
        ka, kb = int(lay[e[c]]), int(lay[l[c]])
        if block[c]:
            keys[l[c], 0] = -(len(blocks) + 1)
            blocks.append(_Block(int(uniq[corner[c]]), ka, kb, every, int(e[c]), int(l[c])))
            continue
        if ka == kb:
            continue
        at = _fmt(xy[c])
        if layers[ka].count != layers[kb].count:
            raise case.error(f"this layer ({layers[kb].count} rows) meets "
                             f"{_label(layers[ka].key)} ({layers[ka].count} rows) at {at}, "
                             f"where their rows share one miter column: give both the "
                             f"same count (a convex corner below 120 degrees, which "
                             f"gets a corner block, joins different counts)",
                             layers[kb].key + ("count",))
        straight = abs(t_in[c, 0] * t_out[c, 1] - t_in[c, 1] * t_out[c, 0]) < 1e-9
        if straight and not np.allclose(offsets[ka], offsets[kb], rtol=1e-12, atol=0):
            raise case.error(f"this layer meets {_label(layers[ka].key)} at {at}, where "
                             f"the boundary runs straight on: their rows must line up, so "
                             f"give both the same first, ratio and count",
                             layers[kb].key + ("edges",))
        parent[root(kb)] = root(ka)
    members = {}
    for k in range(len(layers)):
        members.setdefault(root(k), []).append(k)
    groups = []
    for ks in sorted(members.values()):
        mask = np.isin(lay, ks)
        pos = np.searchsorted(np.array(ks), lay[mask])
        groups.append(_Group(tuple(ks), _take(every, mask), keys[mask], pos))
    return groups, blocks


def layer_counts(topo) -> tuple[int, int]:
    """(nodes, quads) the case's boundary layers add to the mesh of ``topo``."""
    groups, blocks = _plan(topo)                       # also checks their edges
    layers = getattr(topo.case, "boundary_layers", ())
    nodes = quads = 0
    for g in groups:
        count = layers[g.layers[0]].count
        nodes += np.unique(g.keys).size * count
        quads += g.keys.shape[0] * count
    for b in blocks:
        nodes += layers[b.a].count * layers[b.b].count
        quads += layers[b.a].count * layers[b.b].count
    return int(nodes), int(quads)


def attach(mesh):
    """``mesh`` with the boundary layers of its case attached (see the module
    docstring); the mesh itself when the case has none.

    ``mesh`` is the (smoothed or not) mesh of ``mesh.coarse`` in the
    documented numbering, before second order and renumbering.
    """
    topo = mesh.coarse
    layers = getattr(getattr(topo, "case", None), "boundary_layers", ())
    if not layers:
        return mesh
    groups, blocks = _plan(topo)
    block_ends = {}
    for b, blk in enumerate(blocks):
        x = mesh.points[blk.node]
        # each side's end column runs along the other side's edge (offset 0)
        block_ends[blk.node] = (_row_curve(blk.sides, blk.side_b, x)(0.0),
                                _normals_at(blk.sides, np.array([blk.side_b]), x[None])[0])
        block_ends[-(b + 1)] = (_row_curve(blk.sides, blk.side_a, x)(0.0),
                                _normals_at(blk.sides, np.array([blk.side_a]), x[None])[0])
    columns = {}
    for group in groups:
        mesh, cols = _attach_group(mesh, topo, group, block_ends)
        columns.update(cols)
    if blocks:
        mesh = _attach_blocks(mesh, topo, blocks, columns)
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


def _attach_group(mesh, topo, group: _Group, block_ends: dict):
    """``mesh`` with one group of layers: their nodes, quads, sets and curved
    sides added; and ``{key: (column node ids (count + 1,), quad of row 0)}``
    for the columns that end on a corner block."""
    case = topo.case
    layers = [case.boundary_layers[k] for k in group.layers]
    sides = group.sides
    count = layers[0].count
    T_l = np.array([layer.thickness for layer in layers])
    D_l = np.stack([layer.offsets() for layer in layers])      # (G, count + 1)
    pts = mesh.points
    S = sides.nodes.shape[0]
    nodes, first = np.unique(group.keys, return_index=True)    # column keys
    real = sides.nodes.ravel()[first].astype(np.int64)          # their mesh nodes
    n_old = pts.shape[0]
    # the side entering and the side leaving every column (-1 at the ends)
    rank = np.searchsorted(nodes, group.keys)
    enter = np.full(nodes.size, -1)
    leave = np.full(nodes.size, -1)
    enter[rank[:, 1]] = np.arange(S)
    leave[rank[:, 0]] = np.arange(S)
    x = pts[real]
    side_of = np.where(leave >= 0, leave, enter)
    node_layer = group.layer[side_of]
    Tn, Dn = T_l[node_layer], D_l[node_layer]
    T = float(T_l.max())
    keyof = [layers[int(k)].key for k in node_layer]
    mid = (enter >= 0) & (leave >= 0)
    m = np.zeros_like(x)
    n_in = _normals_at(sides, np.where(mid, enter, 0), x)
    n_out = _normals_at(sides, np.where(mid, leave, 0), x)
    dot = (n_in * n_out).sum(axis=1)
    if (dot[mid] < -1 + 1e-3).any():
        k = int(np.flatnonzero(mid & (dot < -1 + 1e-3))[0])
        raise case.error(f"the boundary turns back at {_fmt(x[k])}; a layer cannot "
                         f"follow it round", keyof[k])
    m[mid] = (n_in[mid] + n_out[mid]) / (1 + dot[mid])[:, None]
    ends = np.flatnonzero(~mid)
    blocked = np.array([int(nodes[i]) in block_ends for i in ends], dtype=bool)
    true_ends = ends[~blocked]
    end_curves = {}
    if true_ends.size:
        m[true_ends], end_curves = _end_directions(mesh, topo, keyof, sides, real, x,
                                                   true_ends, enter, leave, Tn)
    partner = {}
    for i in ends[blocked].tolist():
        end_curves[i], partner[i] = block_ends[int(nodes[i])]
    # corners with a curved side, corners between two layers, the layers' ends
    # and their columns on corner blocks: the rows are where the two row curves
    # (or the row curve and the curve the layer ends on) meet, exactly
    mixed = np.flatnonzero(mid & (real < topo.vertex_ids.size)
                           & (sides.curved[np.where(mid, enter, 0)]
                              | sides.curved[np.where(mid, leave, 0)]
                              | (group.layer[np.where(mid, enter, 0)]
                                 != group.layer[np.where(mid, leave, 0)]))
                           & (np.abs(n_in[:, 0] * n_out[:, 1] - n_in[:, 1] * n_out[:, 0])
                              > 1e-9))
    exact = {}
    for i in mixed.tolist() + ends.tolist():            # a handful of nodes
        if i in end_curves:
            s_l = leave[i] if leave[i] >= 0 else enter[i]
            pair = (_row_curve(sides, s_l, x[i]), lambda o, c=end_curves[i]: c)
            offs = (Tn[i] - Dn[i, :count], np.zeros(count))
            normals = None if i not in partner else \
                np.stack([_normals_at(sides, np.array([s_l]), x[i:i + 1])[0], partner[i]])
        else:
            pair = (_row_curve(sides, enter[i], x[i]), _row_curve(sides, leave[i], x[i]))
            le, ll = group.layer[enter[i]], group.layer[leave[i]]
            offs = (T_l[le] - D_l[le, :count], T_l[ll] - D_l[ll, :count])
            normals = np.stack([n_in[i], n_out[i]])
        rows = np.empty((count, 2))
        for j in range(count):
            if normals is None:
                guess = x[i] + offs[0][j] * m[i]
            else:
                guess = x[i] + np.linalg.solve(normals, np.array([offs[0][j], offs[1][j]]))
            hit = _meet(pair[0](offs[0][j]), pair[1](offs[1][j]), guess)
            if hit is None or np.hypot(*(hit - guess)) > 2 * T:
                raise case.error(f"the layer cannot turn the corner at {_fmt(x[i])}: its "
                                 f"rows do not meet there", keyof[i])
            rows[j] = hit
        exact[i] = rows
        m[i] = (rows[0] - x[i]) / Tn[i]
    m = _blend_corners(topo, sides, real, x, m, enter, leave, Tn)
    wall = x + Tn[:, None] * m
    # rows: (nodes, count) new node ids, row j = wall + D_j / T (x - wall)
    frac = Dn[:, :count] / Tn[:, None]
    row_xy = wall[:, None, :] + frac[:, :, None] * (x - wall)[:, None, :]
    for i, rows in exact.items():
        row_xy[i] = rows
    row_id = n_old + np.arange(nodes.size * count).reshape(nodes.size, count)
    table = np.concatenate([row_id, real[:, None]], axis=1)    # (nodes, count + 1)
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
        layer = layers[int(group.layer[q // count])]
        raise case.error(f"the layer (thickness {layer.thickness:.6g}) folds near "
                         f"{_fmt(at)}: it is thicker than the mesh along its wall allows "
                         f"there (a corner or a feature narrower than the layer); make it "
                         f"thinner", layer.key)
    m_old = mesh.n_quads
    index = mesh.quads.dtype if points.shape[0] < 2**31 - 1 else np.int64
    new_quads = np.concatenate([mesh.quads, quads.astype(index)])
    patch = np.concatenate([mesh.patch, np.repeat(sides.patch, count).astype(mesh.patch.dtype)])
    region = None
    if mesh.region is not None:
        region = np.concatenate([mesh.region, mesh.region[_owner_quads(mesh, sides)]
                                 .repeat(count)])
    is_end = np.zeros(nodes.size, dtype=bool)
    is_end[true_ends] = True
    sets = _move_sets(mesh, sides, m_old, count, enter, leave, real, is_end)
    kept = nodes >= 0                                    # not a block's second column
    node_sets = {name: _to_wall(ids, real[kept], row_id[kept])
                 for name, ids in mesh.node_sets.items()}
    curved = _curved_rows(mesh.curved, sides, tu, tv, points)
    curved = _curved_ends(curved, end_curves, table, nodes)
    columns = {int(nodes[i]): (table[i], m_old + int(side_of[i]) * count)
               for i in ends[blocked].tolist()}
    return replace(mesh, points=points, quads=new_quads, patch=patch, region=region,
                   boundary_sets=sets, node_sets=node_sets, curved=curved), columns


def _attach_blocks(mesh, topo, blocks, columns):
    """``mesh`` with a corner block at each of ``blocks``.

    Block node ``(i, j)`` is where row ``j`` of layer ``a`` (entering the
    corner) crosses row ``i`` of layer ``b`` (leaving it): ``(count_b, j)`` is
    ``a``'s end column, ``(i, count_a)`` ``b``'s, ``(0, 0)`` the wall corner.
    The new nodes (``i < count_b``, ``j < count_a``, by ``i`` then ``j``) and
    quads (cells ``(i, j)``, the same order, counter-clockwise) follow block
    by block, in the order of ``blocks`` (docs/case-format.md, "Numbering").
    The block's wall sides join the sets of the walls' sides next to them.
    """
    from ..mesh import CurvedSides, signed_areas
    from ..measure.quality import scaled_jacobian

    case = topo.case
    layers = case.boundary_layers
    points, quads_all = [mesh.points], [mesh.quads]
    patch, region = [mesh.patch], None if mesh.region is None else [mesh.region]
    n_next = mesh.points.shape[0]
    q_next = mesh.n_quads
    sets = dict(mesh.boundary_sets)
    node_sets = dict(mesh.node_sets)
    curved_parts = []
    for b, blk in enumerate(blocks):                   # corners: a handful
        la, lb = layers[blk.a], layers[blk.b]
        ca, cb = la.count, lb.count
        col_a, quad_a = columns[blk.node]
        col_b, _ = columns[-(b + 1)]
        x = mesh.points[blk.node]
        o_a = la.thickness - la.offsets()[:ca]          # row j of a, out from x
        o_b = lb.thickness - lb.offsets()[:cb]
        n_a = _normals_at(blk.sides, np.array([blk.side_a]), x[None])[0]
        n_b = _normals_at(blk.sides, np.array([blk.side_b]), x[None])[0]
        inv = np.linalg.inv(np.stack([n_a, n_b]))
        rhs = np.stack(np.broadcast_arrays(o_a[None, :], o_b[:, None]), axis=-1)  # (cb, ca, 2)
        xy = x + rhs @ inv.T                              # straight rows: exact
        curved_a, curved_b = bool(blk.sides.curved[blk.side_a]), bool(blk.sides.curved[blk.side_b])
        if curved_a or curved_b:
            ra, rb = _row_curve(blk.sides, blk.side_a, x), _row_curve(blk.sides, blk.side_b, x)
            for i in range(cb):                           # count_a x count_b: small
                for j in range(ca):
                    hit = _meet(ra(o_a[j]), rb(o_b[i]), xy[i, j])
                    if hit is None or np.hypot(*(hit - xy[i, j])) > 2 * max(la.thickness,
                                                                             lb.thickness):
                        raise case.error(f"the layer cannot turn the corner at {_fmt(x)}: "
                                         f"its rows do not meet there", lb.key)
                    xy[i, j] = hit
        grid = np.empty((cb + 1, ca + 1), dtype=np.int64)
        grid[cb, :] = col_a
        grid[:, ca] = col_b
        grid[:cb, :ca] = n_next + np.arange(cb * ca).reshape(cb, ca)
        n_next += cb * ca
        pts = np.concatenate(points + [xy.reshape(-1, 2)])
        cell = np.stack([grid[:-1, :-1], grid[1:, :-1], grid[1:, 1:], grid[:-1, 1:]],
                        axis=-1).reshape(-1, 4)
        if signed_areas(pts, cell[:1])[0] < 0:
            cell = cell[:, [0, 3, 2, 1]]
        bad = (signed_areas(pts, cell) <= 0) | ~(scaled_jacobian(pts, cell) > 0)
        if bad.any():
            raise case.error(f"the corner block at {_fmt(x)} folds: the layers are "
                             f"thicker than the mesh along their walls allows there; make "
                             f"them thinner", lb.key)
        points.append(xy.reshape(-1, 2))
        quads_all.append(cell.astype(mesh.quads.dtype))
        patch.append(np.full(cell.shape[0], mesh.patch[quad_a], dtype=mesh.patch.dtype))
        if region is not None:
            region.append(np.full(cell.shape[0], mesh.region[quad_a], dtype=mesh.region.dtype))
        # the wall: from a's foot to the corner, then on to b's foot
        cid = (q_next + np.arange(cb * ca)).reshape(cb, ca)
        wall_a = _find_sides(cell, cid[::-1, 0] - q_next, grid[cb:0:-1, 0], grid[cb - 1::-1, 0],
                             q_next)
        wall_b = _find_sides(cell, cid[0, :] - q_next, grid[0, :-1], grid[0, 1:], q_next)
        q_next += cell.shape[0]
        foot_a, foot_b = col_a[0], col_b[0]
        for name, s in sets.items():                   # a handful of sets
            ends = _side_ends(quads_all, s)
            after = np.flatnonzero(ends[:, 1] == foot_a)
            before = np.flatnonzero(ends[:, 0] == foot_b)
            if not (after.size or before.size):
                continue
            cuts = sorted([(int(k) + 1, wall_a) for k in after] +
                          [(int(k), wall_b) for k in before], key=lambda t: t[0])
            pieces, last = [], 0
            for at, add in cuts:
                pieces += [s[last:at], add.astype(s.dtype)]
                last = at
            pieces.append(s[last:])
            sets[name] = np.concatenate(pieces)
        node_sets = {name: np.where(ids == foot_a, grid[0, 0], ids)
                     for name, ids in node_sets.items()}
        for curved_side, center_side, fixed in ((curved_a, blk.side_a, "j"),
                                                (curved_b, blk.side_b, "i")):
            if not curved_side:
                continue
            c = blk.sides.center[center_side]
            if fixed == "j":        # along a's rows: (i, j) - (i + 1, j), j < count_a
                pairs = np.stack([grid[:-1, :-1], grid[1:, :-1]], axis=-1).reshape(-1, 2)
            else:                   # along b's rows: (i, j) - (i, j + 1), i < count_b
                pairs = np.stack([grid[:-1, :-1], grid[:-1, 1:]], axis=-1).reshape(-1, 2)
            curved_parts.append((pairs, c))
    points = np.concatenate(points)
    curved = mesh.curved
    if curved_parts:
        pairs = np.concatenate([p for p, _ in curved_parts])
        center = np.concatenate([np.broadcast_to(c, (p.shape[0], 2)) for p, c in curved_parts])
        radius = np.hypot(*(points[pairs[:, 0]] - center).T)
        if curved is not None and curved.size:
            pairs = np.concatenate([curved.nodes, pairs.astype(curved.nodes.dtype)])
            center = np.concatenate([curved.center, center])
            radius = np.concatenate([curved.radius, radius])
        curved = CurvedSides(nodes=pairs, center=center, radius=radius)
    return replace(mesh, points=points, quads=np.concatenate(quads_all),
                   patch=np.concatenate(patch),
                   region=None if region is None else np.concatenate(region),
                   boundary_sets=sets, node_sets=node_sets, curved=curved)


def _find_sides(cell, which, start, end, base):
    """(K, 2) [quad, side] of cells ``which`` whose side runs ``start -> end``."""
    q = cell[which]
    hit = (q == start[:, None]) & (np.roll(q, -1, axis=1) == end[:, None])
    assert hit.any(axis=1).all()
    return np.stack([base + which, hit.argmax(axis=1)], axis=1)


def _side_ends(quads_all, s):
    """Start and end nodes of sides ``s`` over the quads so far (a list of arrays)."""
    quads = np.concatenate(quads_all) if len(quads_all) > 1 else quads_all[0]
    q, k = s[:, 0], s[:, 1]
    return np.stack([quads[q, k], quads[q, (k + 1) % 4]], axis=1)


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
    # a corner turns the rays of the walls it is on: its entering and leaving
    # sides' (a block's columns: one side each)
    c_in = np.where((enter[corner] >= 0)[:, None], sides.normal[enter[corner]], np.nan)
    c_out = np.where((leave[corner] >= 0)[:, None], sides.normal[leave[corner]], np.nan)
    T = np.broadcast_to(np.asarray(T, float), (nodes.size,))
    cT = T[corner]
    per_chunk = max(1, (1 << 22) // corner.size)
    for lo in range(0, free.size, per_chunk):            # chunks of nodes
        f = free[lo:lo + per_chunk]
        rel = cx[None, :, :] - x[f, None, :]              # (F, C, 2)
        along = (rel * t[f, None, :]).sum(axis=2)
        off = np.abs((rel * normal[f, None, :]).sum(axis=2))
        on_line = (off <= 1e-9 * scale) & (
            ((c_in[None, :, :] * normal[f, None, :]).sum(axis=2) > 1 - 1e-9)
            | ((c_out[None, :, :] * normal[f, None, :]).sum(axis=2) > 1 - 1e-9))
        extra = np.zeros(f.size)
        ahead = np.where(on_line & (along > 0), along, np.inf)
        behind = np.where(on_line & (along < 0), -along, np.inf)
        ia, ib = ahead.argmin(axis=1), behind.argmin(axis=1)
        da, db = ahead[np.arange(f.size), ia], behind[np.arange(f.size), ib]
        run = da + db
        for dist, ic in ((da, ia), (db, ib)):
            # the corner's tangential reach, in units of this node's thickness
            c = (cm[ic] * t[f]).sum(axis=1) * (cT[ic] / T[f])
            reach = np.minimum(BLEND * T[f] * np.abs(c), 0.45 * np.where(np.isfinite(run),
                                                                          run, np.inf))
            ok = np.isfinite(dist) & (reach > 0)
            w = np.zeros(f.size)
            w[ok] = np.clip(1 - dist[ok] / reach[ok], 0, 1)
            extra += c * w
        out[f] = normal[f] + extra[:, None] * t[f]
    return out


def _end_directions(mesh, topo, keyof, sides, nodes, x, ends, enter, leave, Tn):
    """``m`` at the layers' ends: along the boundary side it ends on, to the wall
    (``keyof``: the layer key per node, for messages; ``Tn`` its thickness)."""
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
        T = float(Tn[i])
        layer_key = keyof[i]
        if leave[i] >= 0:            # the layer starts here: the side entering it
            other = np.flatnonzero(bnodes[:, 1] == node)
            s = leave[i]
        else:                        # the layer ends here: the side leaving it
            other = np.flatnonzero(bnodes[:, 0] == node)
            s = enter[i]
        if other.size != 1:
            raise case.error(f"the layer ends at {_fmt(x[i])}, where the boundary "
                             f"pinches", layer_key)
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
                             f"the layer's side)", layer_key)
        out[k] = d * along / T
    return out, curves


def _move_sets(mesh, sides, m_old, count, enter, leave, nodes, is_end):
    """Boundary sets with the layer's sides moved to the wall, end columns added
    (at the true ends ``is_end``: a column on a corner block is inside)."""
    n = mesh.n_nodes
    skey = sides.nodes[:, 0] * n + sides.nodes[:, 1]
    order = np.argsort(skey)
    sk = skey[order]
    starts = np.flatnonzero((enter < 0) & is_end)      # layer nodes where it begins
    finishes = np.flatnonzero((leave < 0) & is_end)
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
