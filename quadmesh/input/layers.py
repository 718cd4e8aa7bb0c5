"""Boundary layers in the input: parsing them, and moving their walls in by their thickness
(the rows themselves are grown by :mod:`quadmesh.improve.layers`)."""

from __future__ import annotations
import math
from dataclasses import dataclass, replace
import numpy as np


#: Keys of a ``boundary_layers`` entry in outline and explicit cases.
OUTLINE_KEYS = ("along", "first", "ratio", "count")


EXPLICIT_KEYS = ("edges", "first", "ratio", "count")


#: At most this many rows per layer (a bound on the work, far above need).
MAX_COUNT = 1000


#: The ratio is at most this (the last row would dwarf the first).
MAX_RATIO = 10.0


@dataclass(frozen=True, eq=False)
class BoundaryLayer:
    """One ``boundary_layers`` entry.

    Attributes
    ----------
    first : float
        Thickness of the row on the wall.
    ratio : float
        Growth factor from row to row (>= 1).
    count : int
        Number of rows (>= 1).
    edges : (K, 2) int64 or None
        Coarse boundary edges (point id pairs) the layer grows outwards from;
        None until an outline case is decomposed.
    along : tuple of str
        The names an outline entry gives (``()`` for an explicit entry).
    key : tuple
        Key path of the entry, e.g. ``("boundary_layers", 0)``.
    """

    first: float
    ratio: float
    count: int
    edges: np.ndarray | None = None
    along: tuple = ()
    key: tuple = ()

    @property
    def thickness(self) -> float:
        return float(self.offsets()[-1])

    def offsets(self) -> np.ndarray:
        """(count + 1,) float64: distance of row line ``j`` from the wall."""
        rows = self.first * self.ratio ** np.arange(self.count)
        return np.concatenate([[0.0], np.cumsum(rows)])


def parse_layers(v, value, *, outline: bool) -> tuple[BoundaryLayer, ...]:
    """The ``boundary_layers`` list (``v`` is the case validator)."""
    from .outline import _number

    key0 = ("boundary_layers",)
    if not isinstance(value, list) or not value:
        raise v.error("must be a non-empty list of layers, e.g. [{along: hole, first: "
                      "0.002, ratio: 1.2, count: 6}]", key0)
    allowed = OUTLINE_KEYS if outline else EXPLICIT_KEYS
    out = []
    for i, item in enumerate(value):
        key = key0 + (i,)
        if isinstance(item, dict):
            other = "edges" if outline else "along"
            if other in item:
                raise v.error(
                    f"{other!r} belongs to {'explicit' if outline else 'outline'} cases; "
                    f"an {'outline' if outline else 'explicit'} case names its wall by "
                    f"{'along: NAME' if outline else 'edges: [[a, b], ...]'}",
                    key + (other,))
        entry = v.mapping(item, key, allowed, "a boundary layer")
        for k in allowed:
            if k not in entry:
                raise v.error(f"missing key {k!r} (a layer needs {', '.join(allowed)})",
                              key)
        count = entry["count"]
        if isinstance(count, bool) or not isinstance(count, int):
            raise v.error(f"must be an integer (the number of rows), got "
                          f"{type(count).__name__} {count!r}"[:200], key + ("count",))
        if count < 1:
            raise v.error(f"count must be at least 1 (rows of quads), got {count}",
                          key + ("count",))
        if count > MAX_COUNT:
            raise v.error(f"count must be at most {MAX_COUNT}, got {count}",
                          key + ("count",))
        first = _number(v, entry["first"], key + ("first",), "a positive number")
        if first <= 0:
            raise v.error(f"first (the thickness of the row on the wall) must be "
                          f"positive, got {entry['first']}", key + ("first",))
        ratio = _number(v, entry["ratio"], key + ("ratio",), "a number >= 1")
        if ratio < 1:
            raise v.error(f"ratio must be at least 1 (rows grow away from the wall), got "
                          f"{entry['ratio']}", key + ("ratio",))
        if ratio > MAX_RATIO:
            raise v.error(f"ratio must be at most {MAX_RATIO:g}, got {entry['ratio']}",
                          key + ("ratio",))
        if outline:
            names = entry["along"]
            names = names if isinstance(names, list) else [names]
            if not names or not all(isinstance(n, str) for n in names):
                raise v.error(f"must be a boundary name (a named segment, outer or "
                              f"hole-K) or a list of them, got {entry['along']!r}"[:200],
                              key + ("along",))
            out.append(BoundaryLayer(first, ratio, count, along=tuple(names), key=key))
        else:
            from .validation import _edge_list
            edges = _edge_list(v, entry["edges"], key + ("edges",))
            out.append(BoundaryLayer(first, ratio, count, edges=edges, key=key))
        if not math.isfinite(out[-1].thickness):
            raise v.error("the layer's thickness overflows", key)
    return tuple(out)


def _cross(a, b) -> float:
    return float(a[0] * b[1] - a[1] * b[0])


def _tangent(s, at_end: bool) -> np.ndarray:
    """Unit tangent of segment ``s`` (in its direction) at its start or end."""
    if s.kind == "line":
        d = s.end - s.start
        return d / np.hypot(*d)
    if s.kind == "curve":
        d = s.points[-1] - s.points[-2] if at_end else s.points[1] - s.points[0]
        return d / np.hypot(*d)
    th = s.theta1 if at_end else s.theta0
    sgn = 1.0 if s.theta1 > s.theta0 else -1.0
    return sgn * np.array([-math.sin(th), math.cos(th)])


def _inward(s, at_end: bool) -> np.ndarray:
    """Unit normal into the domain (the left of the boundary direction)."""
    t = _tangent(s, at_end)
    return np.array([-t[1], t[0]])


def _offset_radius(s, T: float) -> float:
    """Radius of an arc moved into the domain by ``T``."""
    ccw = s.theta1 > s.theta0           # domain on the left: the centre's side
    return s.radius - T if ccw else s.radius + T


#: Where the boundary turns by less than this (degrees) it runs on smoothly: a
#: drawing's flattened curve meets its tangent line or arc with a kink of the
#: order of its polyline's (or its coarse edges' circles') own turn, and
#: the moved sides of such a joint meet at the miter point, not by a
#: (nearly tangent, ill-conditioned) intersection.
SMOOTH_TURN = 3.0


def _smooth_joint(n1, n2) -> bool:
    """Whether unit normals ``n1``, ``n2`` turn by less than :data:`SMOOTH_TURN`."""
    return bool(n1 @ n2 > math.cos(math.radians(SMOOTH_TURN)))


def _curve_normals(points: np.ndarray, closed: bool) -> np.ndarray:
    """Unit normals (K, 2) to the left of polyline ``points`` (K, 2): at a vertex
    the perpendicular of the chord through its neighbours, at an open end of
    its end piece."""
    if closed:
        ring = points[:-1]
        d = np.roll(ring, -1, axis=0) - np.roll(ring, 1, axis=0)
        d = np.concatenate([d, d[:1]])
    else:
        d = np.empty_like(points)
        d[1:-1] = points[2:] - points[:-2]
        d[0], d[-1] = points[1] - points[0], points[-1] - points[-2]
    d = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    return np.stack([-d[:, 1], d[:, 0]], axis=1)


def curve_radii(points: np.ndarray, closed: bool) -> np.ndarray:
    """Signed radius of curvature (K,) at each vertex of polyline ``points``
    (K, 2): the circle through a vertex and its neighbours, positive where the
    polyline turns left (its centre on the left), inf where it runs straight
    (and at an open curve's ends)."""
    if closed:
        ring = points[:-1]
        a, b, c = np.roll(ring, 1, axis=0), ring, np.roll(ring, -1, axis=0)
    else:
        a, b, c = points[:-2], points[1:-1], points[2:]
    u, w = b - a, c - b
    cross = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
    lengths = np.hypot(*u.T) * np.hypot(*w.T) * np.hypot(*(c - a).T)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(cross != 0, lengths / (2 * np.where(cross != 0, cross, 1)), np.inf)
    if closed:
        return np.concatenate([r, r[:1]])
    return np.concatenate([[np.inf], r, [np.inf]])


def _curve_offset(s, T: float) -> np.ndarray:
    """Curve ``s``'s polyline moved into the domain (its left) by ``T`` along
    its normals (K, 2)."""
    return s.points + T * _curve_normals(s.points, s.closed)


def _extended(points: np.ndarray, reach: float) -> np.ndarray:
    """Open polyline ``points`` with its end pieces prolonged by ``reach``."""
    t0 = points[1] - points[0]
    t1 = points[-1] - points[-2]
    t0, t1 = t0 / np.hypot(*t0), t1 / np.hypot(*t1)
    return np.concatenate([[points[0] - reach * t0], points, [points[-1] + reach * t1]])


def _to_pieces(a: np.ndarray, d: np.ndarray, q):
    """For pieces ``a + t d`` (K, 2) of a polyline: the ``t`` (K,) of the point of
    each nearest ``q`` and its distance (K,) from ``q``."""
    dd = np.maximum((d * d).sum(axis=1), np.finfo(float).tiny)
    t = np.clip(((q - a) * d).sum(axis=1) / dd, 0.0, 1.0)
    return t, np.hypot(*(a + t[:, None] * d - q).T)


def _near_pieces(P: np.ndarray, guess, near: float):
    """The pieces ``(a, d)`` (start, step; (K, 2) each) of polyline ``P`` within
    ``near`` of ``guess`` (all of them without a guess)."""
    a, d = P[:-1], P[1:] - P[:-1]
    if guess is not None and math.isfinite(near):
        keep = _to_pieces(a, d, guess)[1] <= near
        a, d = a[keep], d[keep]
    return a, d


def _project(points: np.ndarray, q) -> float:
    """Where ``q`` is nearest polyline ``points`` (K, 2): piece index + fraction."""
    t, gap = _to_pieces(points[:-1], np.diff(points, axis=0), q)
    i = int(np.argmin(gap))
    return i + float(t[i])


def _trim(points: np.ndarray, q0, q1) -> np.ndarray:
    """The piece of polyline ``points`` from its point nearest ``q0`` to its
    point nearest ``q1`` (in its direction), with ``q0`` and ``q1`` as ends
    (None if ``q1`` does not come after ``q0``)."""
    u0, u1 = _project(points, q0), _project(points, q1)
    if u1 <= u0:
        return None
    i0, i1 = int(math.floor(u0)) + 1, int(math.ceil(u1))
    inner = points[i0:i1] if i1 > i0 else points[:0]
    # drop inner points that would sit on top of the new ends
    tol = 1e-9 * max(float(np.ptp(points, axis=0).max()), np.finfo(float).tiny)
    if inner.shape[0] and np.hypot(*(inner[0] - q0)) <= tol:
        inner = inner[1:]
    if inner.shape[0] and np.hypot(*(inner[-1] - q1)) <= tol:
        inner = inner[:-1]
    return np.concatenate([[q0], inner, [q1]])


def _check_curvature(v, s, T: float, where: str, key) -> None:
    """A layer of thickness ``T`` inside curve ``s``: the curve must not bend
    round tighter than ``T`` on the domain's side (the moved curve would fold)."""
    r = curve_radii(s.points, s.closed)
    tight = np.flatnonzero((r > 0) & (r <= T))
    if tight.size:
        i = int(tight[np.argmin(r[tight])])
        raise v.error(f"the layer (thickness {T:.6g}) is thicker than the curve it "
                      f"follows allows: {where} bends round with a radius of "
                      f"{r[i]:.6g} at {_fmt(s.points[i])} on the domain's side (its "
                      f"moved edge would fold); make the layer thinner than the "
                      f"smallest radius", key)


def _line_hits(p, d, s, T_s):
    """Smallest u > 0 with ``p + u d`` on segment ``s`` moved in by ``T_s``."""
    if s.kind == "curve":
        moved = _extended(_curve_offset(s, T_s), 2 * T_s + s.length)
        hits = [float((q - p) @ d) for q in _poly_meets(moved, ("line", p, d))]
        pos = [u for u in hits if u > 1e-12 * max(1.0, s.length)]
        return min(pos) if pos else None
    if s.kind == "line":
        n = _inward(s, False)
        q = s.start + T_s * n
        t = s.end - s.start
        den = _cross(d, t)
        if abs(den) < 1e-12 * np.hypot(*t):
            return None
        u = _cross(q - p, t) / den
        return u if u > 0 else None
    r = _offset_radius(s, T_s)
    f = p - s.center
    b = float(f @ d)
    c = float(f @ f) - r * r
    disc = b * b - c
    if disc < 0:
        return None
    roots = sorted([-b - math.sqrt(disc), -b + math.sqrt(disc)])
    pos = [u for u in roots if u > 1e-12 * max(1.0, r)]
    return pos[0] if pos else None


def offset_domain(v, domain, layers):
    """The domain with every layer's wall moved inwards by its thickness
    (a line along its normal, an arc to a concentric arc, a drawing's curve
    as its fine polyline along its normals: :func:`_moved_curve`).

    Returns ``(offset, segments)``: the offset :class:`~quadmesh.outline.Domain`
    (same loops and segments, in the same order: a segment keeps its index)
    and, per layer, the indices (over ``offset.loops``' segments, in order) of
    the segments the layer follows.  Raises located errors for unknown names,
    layers that overlap or meet, and layers thicker than their feature.
    """
    from .outline import Domain, Loop, Segment, _check_crossings, _check_nesting

    loops = domain.loops
    flat = [(li, si, s) for li, loop in enumerate(loops) for si, s in enumerate(loop.segments)]
    names = {}
    for g, (li, si, s) in enumerate(flat):
        if s.name is not None:
            names.setdefault(s.name, []).append(g)
    loop_names = {"outer": 0} | {f"hole-{k}": k for k in range(1, len(loops))}
    owner = np.full(len(flat), -1)
    chosen = []
    for k, layer in enumerate(layers):
        picked = []
        for j, name in enumerate(layer.along):
            where = layer.key + (("along", j) if len(layer.along) > 1 else ("along",))
            if name in loop_names:
                li = loop_names[name]
                picked += [g for g, f in enumerate(flat) if f[0] == li]
            elif name in names:
                picked += names[name]
            else:
                known = sorted(loop_names, key=lambda n: (n != "outer", len(n), n)) \
                    + sorted(names)
                raise v.error(f"unknown boundary {name!r}; known names: "
                              f"{', '.join(known)}", where)
        for g in picked:
            if owner[g] >= 0 and owner[g] != k:
                other = layers[owner[g]]
                raise v.error(f"this layer overlaps {_label(other.key)}: both follow "
                              f"segment {flat[g][1]} of {loops[flat[g][0]].label}",
                              layer.key + ("along",))
            owner[g] = k
        chosen.append(sorted(set(picked)))
    T = np.array([layer.thickness for layer in layers])

    new_loops = []
    base = 0
    for li, loop in enumerate(loops):
        segs = list(loop.segments)
        m = len(segs)
        own = owner[base:base + m]
        base += m
        if (own < 0).all():
            new_loops.append(loop)
            continue
        starts = [s.start.copy() for s in segs]
        ends = [s.end.copy() for s in segs]
        for i in range(m):                               # joints: a handful
            a, b = segs[i], segs[(i + 1) % m]
            ka, kb = int(own[i]), int(own[(i + 1) % m])
            p = a.end
            if (ka < 0 and kb < 0) or a.closed:
                continue
            if ka >= 0 and kb >= 0:
                q = _joint(v, a, b, p, layers, ka, kb, T)
                ends[i], starts[(i + 1) % m] = q, q.copy()
                continue
            # the layer ends here on a segment it does not follow
            k = ka if ka >= 0 else kb
            layered, other = (a, b) if ka >= 0 else (b, a)
            d = _tangent(other, False) if ka >= 0 else -_tangent(other, True)
            if (d @ _inward(layered, ka >= 0)) < 0.1:
                raise v.error(f"the layer cannot end at {_fmt(p)}: the boundary it ends "
                              f"on does not leave the wall", layers[k].key)
            if other.kind == "line":
                u = _line_hits(p, d, layered, T[k])
                q = None if u is None else p + u * d
                short = u is None or u >= other.length * (1 - 1e-9)
            else:
                along = ("poly", other.points) if other.kind == "curve" else \
                    ("circle", other.center, other.radius)
                q = _meet(_moved(layered, p, ka >= 0, T[k]), along, p + T[k] * d,
                          near=4 * T[k])
                short = q is None or np.hypot(*(q - p)) >= 0.5 * other.length
            if short:
                raise v.error(f"the layer (thickness {T[k]:.6g}) is thicker than the "
                              f"feature it sits in: its edge does not meet the segment "
                              f"it ends on at {_fmt(p)}", layers[k].key)
            ends[i], starts[(i + 1) % m] = q, q.copy()
        out = []
        for i, s in enumerate(segs):
            k = int(own[i])
            if s.kind == "line":
                t_old = s.end - s.start
                t_new = ends[i] - starts[i]
                if t_new @ t_old <= 1e-6 * (t_old @ t_old):
                    key = layers[k].key if k >= 0 else layers[int(own[(i + 1) % m])
                                                             if own[(i + 1) % m] >= 0
                                                             else int(own[i - 1])].key
                    raise v.error(f"the layer is thicker than the feature it sits in: "
                                  f"segment {i} of {loop.label} ({s.length:.6g} long) "
                                  f"would vanish", key)
                out.append(Segment("line", starts[i], ends[i], name=s.name, key=s.key))
                continue
            if s.kind == "curve":
                out.append(_moved_curve(v, s, k, starts[i], ends[i], T, layers,
                                        f"segment {i} of {loop.label}",
                                        layers[k].key if k >= 0 else layers[
                                            int(own[(i + 1) % m]) if own[(i + 1) % m] >= 0
                                            else int(own[i - 1])].key))
                continue
            if k < 0:
                if np.array_equal(starts[i], s.start) and np.array_equal(ends[i], s.end):
                    out.append(s)
                    continue
                t0 = _unwrap(math.atan2(*(starts[i] - s.center)[::-1]), s.theta0)
                t1 = _unwrap(math.atan2(*(ends[i] - s.center)[::-1]), s.theta1)
                if (t1 - t0) * (s.theta1 - s.theta0) <= 0:
                    raise v.error(f"the layer is thicker than the feature it sits in: "
                                  f"the arc {i} of {loop.label} would vanish",
                                  layers[int(own[(i + 1) % m]) if own[(i + 1) % m] >= 0
                                         else int(own[i - 1])].key)
                out.append(Segment("arc", starts[i], ends[i], s.center, s.radius, t0, t1,
                                   s.name, s.key))
                continue
            r = _offset_radius(s, T[k])
            if r <= 1e-9 * s.radius:
                raise v.error(f"the layer (thickness {T[k]:.6g}) is thicker than the "
                              f"radius {s.radius:.6g} of the arc it follows",
                              layers[k].key)
            full = abs(s.theta1 - s.theta0) >= 2 * math.pi - 1e-12
            if full:
                t0, t1 = s.theta0, s.theta1
                st = s.center + r * np.array([math.cos(t0), math.sin(t0)])
                out.append(Segment("arc", st, st.copy(), s.center, r, t0, t1, s.name,
                                   s.key))
                continue
            t0 = _unwrap(math.atan2(*(starts[i] - s.center)[::-1]), s.theta0)
            t1 = _unwrap(math.atan2(*(ends[i] - s.center)[::-1]), s.theta1)
            if (t1 - t0) * (s.theta1 - s.theta0) <= 0:
                raise v.error(f"the layer is thicker than the feature it sits in: the "
                              f"arc {i} of {loop.label} would vanish", layers[k].key)
            out.append(Segment("arc", starts[i], ends[i], s.center, r, t0, t1, s.name,
                               s.key))
        new_loops.append(Loop(tuple(out), loop.key, loop.label))

    _check_offsets(v, domain, new_loops, owner, layers, _check_crossings, _check_nesting)
    offset = Domain(outer=new_loops[0], holes=tuple(new_loops[1:]), size=domain.size,
                    features=domain.features)
    return offset, chosen


def _moved_curve(v, s, k: int, start, end, T, layers, where: str, key):
    """Curve segment ``s`` from ``start`` to ``end``: moved in by its layer's
    thickness (layer ``k``), or, where no layer follows it (``k < 0``), cut back
    to where a layer next to it ends."""
    from .outline import Segment

    if k < 0:
        if np.array_equal(start, s.start) and np.array_equal(end, s.end):
            return s
        points = _trim(s.points, start, end)
    else:
        _check_curvature(v, s, T[k], where, key)
        moved = _curve_offset(s, T[k])
        # (a stand-by for the radii: no piece of the moved polyline turns back)
        if (np.einsum("ij,ij->i", np.diff(s.points, axis=0),
                      np.diff(moved, axis=0)) <= 0).any():
            raise v.error(f"the layer (thickness {T[k]:.6g}) is thicker than the curve "
                          f"it follows allows: the moved {where} folds", key)
        if s.closed:
            moved[-1] = moved[0]
            points = moved
        else:
            points = _trim(_extended(moved, 2 * T[k] + s.length), start, end)
    if points is None or points.shape[0] < 2:
        raise v.error(f"the layer is thicker than the feature it sits in: the curve "
                      f"{where} would vanish", key)
    return Segment("curve", points[0].copy(), points[-1].copy(), name=s.name, key=s.key,
                   points=points)


#: A convex corner of the domain sharper than this (degrees) gets a corner
#: block (:func:`corner_block`); a wider one, or a concave one, a miter --
#: unless two entries' rows differ there (:func:`joins_by_block`).
BLOCK_BELOW = 120.0


def corner_block(t_in, t_out):
    """Whether a corner turning from unit tangent ``t_in`` to ``t_out`` (the
    domain on the left; arrays (..., 2) or single vectors) gets a corner block:
    convex (a left turn) and of angle below :data:`BLOCK_BELOW`.

    A block puts one quad at the corner, a parallelogram of the corner's angle
    ``a`` (scaled Jacobian ``sin a``); the miter splits the corner between two
    quads of angle ``a / 2`` (``sin(a / 2)``), better only above 120 degrees.
    The small margin keeps a corner of exactly 120 degrees a miter however it
    was rounded.
    """
    t_in, t_out = np.asarray(t_in, float), np.asarray(t_out, float)
    cross = t_in[..., 0] * t_out[..., 1] - t_in[..., 1] * t_out[..., 0]
    dot = (t_in * t_out).sum(axis=-1)
    return (cross > 0) & (dot < math.cos(math.radians(180 - BLOCK_BELOW)) - 1e-6)


def miter_quality(t_in, t_out, rows_in, rows_out) -> float:
    """The scaled Jacobian of the worst quad beside a miter column at a corner
    turning from unit tangent ``t_in`` to ``t_out`` (the domain on the left)
    between walls whose row lines lie at distances ``rows_in`` and ``rows_out``
    (the layers' :meth:`BoundaryLayer.offsets`) from them; ``-inf`` when the
    counts differ (no miter column can join them).

    The column's node ``j`` is where the two walls' row lines ``j`` cross, so
    its piece ``e_j`` from node ``j`` to ``j + 1`` rises by the rows'
    thicknesses ``d_j`` and ``g_j`` above the two walls.  Beside it lies a
    trapezium on each wall (its rows are parallel to the wall) whose corners at
    the column have sine ``d_j / |e_j|`` (``g_j / |e_j|`` on the other wall):
    ``sin(a / 2)`` where the rows are the same (the column is the bisector),
    less where they differ and the column bends (a hexagon's 120-degree
    corner, rows 0.0039 and 0.00195: 0.5).
    """
    rows_in, rows_out = np.asarray(rows_in, float), np.asarray(rows_out, float)
    if rows_in.shape != rows_out.shape:
        return -math.inf
    n = np.array([[-t_in[1], t_in[0]], [-t_out[1], t_out[0]]], float)
    d, g = np.diff(rows_in), np.diff(rows_out)
    e = np.linalg.solve(n, np.stack([d, g]))
    return float((np.minimum(d, g) / np.hypot(*e)).min())


def joins_by_block(t_in, t_out, rows_in, rows_out) -> bool:
    """Whether the corner turning from unit tangent ``t_in`` to ``t_out``
    between walls with row lines at ``rows_in`` and ``rows_out`` (as in
    :func:`miter_quality`) gets a corner block rather than a miter column:
    whichever's worst quad is the better.

    Where the rows are the same, :func:`corner_block` (a convex corner below
    120 degrees: ``sin a`` against ``sin(a / 2)``).  Where the counts are the
    same and the rows differ, a convex corner (not one where the boundary runs
    straight on) gets a block when its ``sin a`` beats :func:`miter_quality`
    of the bent column.  Different counts, which no column joins, keep
    :func:`corner_block`'s rule: a block below 120 degrees, a located error
    (give both the same count) at a wider convex corner.
    """
    rows_in, rows_out = np.asarray(rows_in, float), np.asarray(rows_out, float)
    if rows_in.shape != rows_out.shape or np.allclose(rows_in, rows_out, rtol=1e-12,
                                                      atol=0):
        return bool(corner_block(t_in, t_out))
    sin_a = float(t_in[0] * t_out[1] - t_in[1] * t_out[0])
    return sin_a > 1e-9 and sin_a > miter_quality(t_in, t_out, rows_in, rows_out) + 1e-9


def _tangent_at(s, q) -> np.ndarray:
    """Unit tangent (in the segment's direction) at ``q`` of segment ``s`` or of
    ``s`` moved in (a concentric arc)."""
    if s.kind == "line":
        return _tangent(s, False)
    if s.kind == "curve":                # the piece of its polyline nearest q
        i = min(int(_project(s.points, np.asarray(q, float))), s.points.shape[0] - 2)
        d = s.points[i + 1] - s.points[i]
        return d / np.hypot(*d)
    r = np.asarray(q, float) - s.center
    r = r / np.hypot(*r)
    sgn = 1.0 if s.theta1 > s.theta0 else -1.0
    return sgn * np.array([-r[1], r[0]])


def _joint(v, a, b, p, layers, ka, kb, T):
    """The corner where layered segments ``a`` (layer ``ka``) and ``b`` (layer
    ``kb``, maybe the same) meet at ``p``, moved in: where the two moved curves
    meet.  Two different layers meet at any convex corner below
    :data:`BLOCK_BELOW` (a corner block joins any two layers); elsewhere their
    rows share one miter column, so they need the same ``count``, and where
    the boundary runs straight on, the same rows."""
    n1, n2 = _inward(a, True), _inward(b, False)
    Ta, Tb = T[ka], T[kb]
    same = ka == kb
    curve = a.kind == "curve" or b.kind == "curve"
    if (abs(_cross(n1, n2)) < 1e-9 and n1 @ n2 > 0) or (curve and _smooth_joint(n1, n2)):
        if not same and not np.allclose(layers[ka].offsets(), layers[kb].offsets(),
                                        rtol=1e-12, atol=0):
            raise v.error(f"this layer meets {_label(layers[ka].key)} at {_fmt(p)}, where "
                          f"the boundary runs straight on: there their rows must line "
                          f"up, so give both the same first, ratio and count (or make "
                          f"them one entry, along: [NAME, NAME])",
                          layers[kb].key + ("along",))
        return p + Ta * (n1 + n2) / (1 + n1 @ n2) if curve else p + Ta * n1
    if 1 + n1 @ n2 < 1e-3:
        raise v.error(f"the boundary turns back at {_fmt(p)}; a layer "
                      f"cannot follow it round", layers[ka].key)
    if same and a.kind == "line" and b.kind == "line":
        q = p + Ta * (n1 + n2) / (1 + n1 @ n2)
    else:
        guess = p + np.linalg.solve(np.stack([n1, n2]), np.array([Ta, Tb]))
        q = guess
        if a.kind != "line" or b.kind != "line":
            # where the two moved curves meet (near the miter point)
            q = _meet(_moved(a, p, True, Ta), _moved(b, p, False, Tb), guess,
                      near=4 * max(Ta, Tb))
            if q is None or np.hypot(*(q - guess)) > 2 * max(Ta, Tb):
                raise v.error(f"the layer cannot turn the corner at {_fmt(p)}: "
                              f"its moved sides do not meet there", layers[ka].key)
    if not same and layers[ka].count != layers[kb].count and \
            not corner_block(_tangent_at(a, q), _tangent_at(b, q)):
        t1, t2 = _tangent_at(a, q), _tangent_at(b, q)
        angle = 180 - math.degrees(math.atan2(_cross(t1, t2), float(t1 @ t2)))
        raise v.error(f"this layer ({layers[kb].count} rows) meets "
                      f"{_label(layers[ka].key)} ({layers[ka].count} rows) at {_fmt(p)}, "
                      f"a corner of {angle:.4g} degrees, where their rows share one "
                      f"miter column: give both the same count (only a convex corner "
                      f"below {BLOCK_BELOW:g} degrees, which gets a corner block, joins "
                      f"different counts)", layers[kb].key + ("count",))
    return q


def _moved(s, p, at_end: bool, T: float):
    """Segment ``s`` moved into the domain by ``T``, as a curve for :func:`_meet`
    (a drawing's curve: its moved polyline, prolonged past its ends)."""
    if s.kind == "line":
        return ("line", p + T * _inward(s, at_end), _tangent(s, at_end))
    if s.kind == "curve":
        return ("poly", _extended(_curve_offset(s, T), 2 * T + s.length))
    return ("circle", s.center, _offset_radius(s, T))


def _poly_meets(P: np.ndarray, c, guess=None, near: float = math.inf) -> list:
    """Points where polyline ``P`` (K, 2) meets curve ``c`` (a line, circle or
    polyline, as in :func:`_meet`), among its pieces within ``near`` of ``guess``."""
    a, d = _near_pieces(P, guess, near)
    if c[0] == "line":
        q, e = np.asarray(c[1], float), np.asarray(c[2], float)
        den = d[:, 0] * e[1] - d[:, 1] * e[0]
        ok = np.abs(den) > 1e-12 * np.hypot(d[:, 0], d[:, 1]) * math.hypot(*e)  # any units
        w = q - a
        t = np.where(ok, (w[:, 0] * e[1] - w[:, 1] * e[0]) / np.where(ok, den, 1), -1)
        hit = ok & (t >= 0) & (t <= 1)
        return list(a[hit] + t[hit, None] * d[hit])
    if c[0] == "circle":
        f = a - np.asarray(c[1], float)
        A = (d * d).sum(axis=1)
        B = (f * d).sum(axis=1)
        C = (f * f).sum(axis=1) - float(c[2]) ** 2
        disc = B * B - A * C
        ok = (disc >= 0) & (A > 0)
        root = np.sqrt(np.where(ok, disc, 0))
        out = []
        for sg in (-1.0, 1.0):
            t = np.where(ok, (-B + sg * root) / np.where(A > 0, A, 1), -1)
            hit = ok & (t >= 0) & (t <= 1)
            out += list(a[hit] + t[hit, None] * d[hit])
        return out
    b, e = _near_pieces(np.asarray(c[1], float), guess, near)
    den = d[:, None, 0] * e[None, :, 1] - d[:, None, 1] * e[None, :, 0]   # (A, B)
    w = b[None, :, :] - a[:, None, :]
    ok = np.abs(den) > 1e-12 * np.hypot(d[:, 0], d[:, 1])[:, None] * np.hypot(e[:, 0], e[:, 1])[None, :]
    safe = np.where(ok, den, 1)
    t = (w[..., 0] * e[None, :, 1] - w[..., 1] * e[None, :, 0]) / safe
    u = (w[..., 0] * d[:, None, 1] - w[..., 1] * d[:, None, 0]) / safe
    hit = ok & (t >= 0) & (t <= 1) & (u >= 0) & (u <= 1)
    i, _ = np.nonzero(hit)
    return list(a[i] + t[hit][:, None] * d[i])


def _meet(c1, c2, guess, near: float = math.inf):
    """The point where curves ``c1`` and ``c2`` meet nearest ``guess`` (None if
    they do not).  A curve is ``("line", point, unit direction)``,
    ``("circle", centre, radius)`` or ``("poly", points (K, 2))`` (only its
    pieces within ``near`` of ``guess`` are tried)."""
    if c2[0] == "poly" and c1[0] != "poly":
        c1, c2 = c2, c1
    if c1[0] == "poly":
        found = _poly_meets(np.asarray(c1[1], float), c2, np.asarray(guess, float), near)
        if not found:
            return None
        return min(found, key=lambda z: float(np.hypot(*(z - guess))))
    if c1[0] == "circle" and c2[0] == "line":
        c1, c2 = c2, c1
    found = []
    if c1[0] == "line" and c2[0] == "line":
        p, d = np.asarray(c1[1]), np.asarray(c1[2])
        q, e = np.asarray(c2[1]), np.asarray(c2[2])
        den = _cross(d, e)
        if abs(den) > 1e-12:
            found = [p + (_cross(q - p, e) / den) * d]
    elif c1[0] == "line":
        p, d = np.asarray(c1[1]), np.asarray(c1[2])
        c, r = np.asarray(c2[1]), float(c2[2])
        f = p - c
        b, cc = float(f @ d), float(f @ f) - r * r
        disc = b * b - cc
        if disc >= 0:
            found = [p + (-b + sg * math.sqrt(disc)) * d for sg in (-1.0, 1.0)]
    else:
        c, r = np.asarray(c1[1]), float(c1[2])
        e, R = np.asarray(c2[1]), float(c2[2])
        w = e - c
        dd = float(np.hypot(*w))
        if dd > 0:
            a = (r * r - R * R + dd * dd) / (2 * dd)
            h2 = r * r - a * a
            if h2 >= 0:
                base = c + a * w / dd
                off = math.sqrt(h2) * np.array([-w[1], w[0]]) / dd
                found = [base + off, base - off]
    if not found:
        return None
    return min(found, key=lambda z: float(np.hypot(*(z - guess))))


def _unwrap(theta: float, near: float) -> float:
    return theta + 2 * math.pi * round((near - theta) / (2 * math.pi))


class _Catch:
    """A validator stand-in whose errors are plain exceptions."""

    class Hit(Exception):
        pass

    def error(self, message, key):
        return self.Hit(message)


def _check_offsets(v, domain, new_loops, owner, layers, check_crossings,
                   _check_nesting) -> None:
    """No offset loop crosses itself, another loop or another layer."""
    scale = max(float(np.ptp(domain.outer.polyline(), axis=0).max()),
                np.finfo(float).tiny)
    seg_loop = np.concatenate([np.full(len(loop.segments), li)
                               for li, loop in enumerate(domain.loops)])
    loop_layers = [sorted(set(owner[seg_loop == li].tolist()) - {-1})
                   for li in range(len(new_loops))]
    catch = _Catch()
    for li, loop in enumerate(new_loops):
        if not loop_layers[li]:
            continue
        try:
            check_crossings(catch, [loop], scale)
        except _Catch.Hit:
            raise v.error(f"the layer is thicker than the feature it sits in: its "
                          f"edge along {loop.label} crosses itself",
                          layers[loop_layers[li][0]].key) from None
        for lj, other in enumerate(new_loops):
            if lj == li or (loop_layers[lj] and lj < li):
                continue
            try:
                check_crossings(catch, [loop, other], scale)
            except _Catch.Hit:
                k = loop_layers[li][0]
                if loop_layers[lj]:
                    raise v.error(f"this layer overlaps {_label(layers[loop_layers[lj][0]].key)}"
                                  f" (along {other.label}): together they are thicker "
                                  f"than the gap between the loops",
                                  layers[k].key) from None
                raise v.error(f"the layer (thickness {layers[k].thickness:.6g}) is "
                              f"thicker than the feature it sits in: its edge along "
                              f"{loop.label} reaches {other.label}", layers[k].key) from None
    try:
        _check_nesting(catch, new_loops)
    except _Catch.Hit as hit:
        k = next(ks[0] for ks in loop_layers if ks)
        raise v.error(f"a layer is thicker than the feature it sits in: with the layers' "
                      f"edges in place of their walls, {hit}", layers[k].key) from None


def _label(key) -> str:
    from .validation import format_key
    return format_key(key)


def _fmt(p) -> str:
    return f"({p[0]:.6g}, {p[1]:.6g})"


def with_edges(layers, chosen, segment_edges) -> tuple[BoundaryLayer, ...]:
    """Outline layers with their coarse edges (``segment_edges[g]`` (K, 2) per segment)."""
    return tuple(replace(layer, edges=np.concatenate([segment_edges[g] for g in segs]))
                 for layer, segs in zip(layers, chosen))
