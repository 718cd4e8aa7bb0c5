"""Domains given by their outline: parsing, validation and boundary sampling.

A case may describe its region by the loops that bound it instead of by coarse
patches (``docs/case-format.md``, "Outline input")::

    domain:
      outer: [[0, 0], [2, 0], [2, 1], [0, 1]]
      holes:
        - circle: {center: [0.5, 0.5], radius: 0.2}
          name: hole
    size: 0.02

This module turns the ``domain`` mapping into a :class:`Domain` of straight and
circular :class:`Segment` s, checks it (zero-length segments, loops that cross
themselves or each other, holes outside the outer loop or inside another hole)
with errors that name the loop, and samples the loops at a target spacing
(:func:`sample_boundary`).  Triangulating the sampled domain is
:mod:`quadmesh.triangulate`'s job.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

#: Points closer than this fraction of the domain's extent are the same point.
SAME_POINT = 1e-9
#: Largest angle a coarse boundary edge may span on a circle (radians): keeps
#: the arc's sagitta below ~6.5% of the chord so bending the edge onto the
#: curve cannot fold the triangle behind it.
MAX_ARC_STEP = math.radians(30.0)
#: ... and an arc's edge at most this.  The mesh's nodes on a circle give the
#: quads at its points the tangents' angle: the triangle on an edge gets
#: half the edge's turn less than its chord angle at both ends, 15 degrees
#: at 30 a step, 10 at 20 (random quality outlines: every one below min SJ
#: 0.70 of seeds 0-599 had a circle of 0.75-2 spacings' radius, its worst
#: quads at such a triangle; bench/bench_random_outlines.py).
ARC_STEP = math.radians(20.0)
#: Chords per full turn used only for the crossing and containment checks.
CHECK_CHORDS = 256

_DOMAIN_KEYS = ("outer", "holes")
_LOOP_KEYS = ("loop", "circle", "name")
_ARC_KEYS = ("center", "radius", "start", "end")
_CIRCLE_KEYS = ("center", "radius")


@dataclass(frozen=True, eq=False)
class Segment:
    """One piece of a loop: a straight line, a circular arc, or a flattened curve.

    A ``"curve"`` is a drawing's ellipse, spline or Bezier curve, kept whole as
    its fine polyline (``points``, with a sagitta far below the size) so that
    the outline cuts it into coarse edges of the coarse spacing like any other
    segment; each coarse edge then follows the circle through its ends and the
    curve's point midway (:mod:`quadmesh.input.decompose`), so the mesh nodes
    lie on the curve (to the circle's distance from it, third order in the
    edge length), not on chords.

    Attributes
    ----------
    kind : {"line", "arc", "curve"}
    start, end : (2,) float64
        End points, in the loop's direction.
    center : (2,) float64 or None
    radius : float
        0 for a line.
    theta0, theta1 : float
        Arc angles (radians) at ``start`` and ``end``; ``theta1 > theta0`` runs
        counter-clockwise.  A full circle has ``|theta1 - theta0| = 2 pi``.
    name : str or None
        Boundary name given in the case (``name:`` on the item or its loop).
    key : tuple
        Key path of the item in the case file, for errors.
    points : (K, 2) float64 or None
        A curve's fine polyline from ``start`` to ``end`` (equal for a closed
        curve); its parameter ``t`` is the fraction of its length.
    """

    kind: str
    start: np.ndarray
    end: np.ndarray
    center: np.ndarray | None = None
    radius: float = 0.0
    theta0: float = 0.0
    theta1: float = 0.0
    name: str | None = None
    key: tuple = ()
    points: np.ndarray | None = None

    @property
    def length(self) -> float:
        if self.kind == "arc":
            return self.radius * abs(self.theta1 - self.theta0)
        if self.kind == "curve":
            return float(self.arclength()[-1])
        return float(np.hypot(*(self.end - self.start)))

    @property
    def closed(self) -> bool:
        """A curve that ends where it starts (a loop by itself)."""
        return self.kind == "curve" and bool(np.array_equal(self.start, self.end))

    def arclength(self) -> np.ndarray:
        """A curve's length (K,) from its start to each of its ``points``."""
        step = np.hypot(*np.diff(self.points, axis=0).T)
        return np.concatenate([[0.0], np.cumsum(step)])

    def at(self, t: np.ndarray) -> np.ndarray:
        """Points (K, 2) at parameters ``t`` (K,) in [0, 1] along the segment."""
        t = np.asarray(t, dtype=np.float64)
        if self.kind == "curve":
            s = self.arclength()
            at = t * s[-1]
            return np.stack([np.interp(at, s, self.points[:, 0]),
                             np.interp(at, s, self.points[:, 1])], axis=1)
        if self.kind == "arc":
            th = self.theta0 + (self.theta1 - self.theta0) * t
            return self.center + self.radius * np.stack([np.cos(th), np.sin(th)], axis=1)
        return self.start + (self.end - self.start) * t[:, None]


@dataclass(frozen=True, eq=False)
class Loop:
    """A closed boundary loop: segments end to end, the domain on the left."""

    segments: tuple[Segment, ...]
    key: tuple
    label: str           # "domain.outer", "domain.holes[1]"

    def polyline(self, chords: int = CHECK_CHORDS) -> np.ndarray:
        """Closed polyline (K, 2) (last point not repeated); arcs as fine chords."""
        parts = []
        for s in self.segments:
            if s.kind == "arc":
                m = max(2, math.ceil(chords * abs(s.theta1 - s.theta0) / (2 * math.pi)))
                parts.append(s.at(np.arange(m) / m))
            elif s.kind == "curve":
                parts.append(s.points[:-1])
            else:
                parts.append(s.start[None])
        return np.concatenate(parts)


@dataclass(frozen=True, eq=False)
class Domain:
    """A validated outline: one outer loop (counter-clockwise) and holes (clockwise)."""

    outer: Loop
    holes: tuple[Loop, ...]
    size: float
    #: notes for stderr from reading it (a drawing's units)
    notes: tuple[str, ...] = ()
    #: The ``sizes:`` field (:class:`quadmesh.sizes.SizeField`), None if uniform.
    sizes: object = None
    #: Whether the coarse triangulation grades to the outline's own small
    #: features (:mod:`quadmesh.input.features`; case key ``auto_sizes``).
    features: bool = True

    @property
    def loops(self) -> tuple[Loop, ...]:
        return (self.outer,) + self.holes

    def area(self) -> float:
        """The true area, arcs included (exact for lines and circular arcs)."""
        return sum(_loop_area(loop) for loop in self.loops)

    def extent(self) -> float:
        xy = self.outer.polyline()
        return float(np.ptp(xy, axis=0).max())


def _loop_area(loop: Loop) -> float:
    """Signed area by Green's theorem, exact for circular arcs."""
    total = 0.0
    for s in loop.segments:
        x0, y0 = s.start
        x1, y1 = s.end
        if s.kind == "line":
            total += 0.5 * (x0 * y1 - x1 * y0)
        elif s.kind == "curve":
            x, y = s.points[:, 0], s.points[:, 1]
            total += 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))
        else:
            cx, cy = s.center
            r, a, b = s.radius, s.theta0, s.theta1
            # 1/2 \int (x dy - y dx) along c + r(cos t, sin t)
            total += 0.5 * (r * r * (b - a)
                            + cx * r * (math.sin(b) - math.sin(a))
                            - cy * r * (math.cos(b) - math.cos(a)))
    return total


# --------------------------------------------------------------------------
# parsing


def parse_domain(v, value, size_value, key=("domain",)) -> Domain:
    """Validate the ``domain`` mapping (and ``size``) into a :class:`Domain`.

    ``v`` is the case validator (its ``error(message, key)`` locates errors).
    """
    if isinstance(value, dict) and any(k in value for k in ("dxf_layers", "units",
                                                             "tolerance")):
        raise v.error("missing key 'file' (the drawing that dxf_layers, units and "
                      "tolerance are for)", key)
    top = v.mapping(value, key, _DOMAIN_KEYS, "domain")
    if "outer" not in top:
        raise v.error("missing key 'outer' (the outer boundary loop)", key)
    size = _positive(v, size_value, ("size",), "size")
    outer = _loop(v, top["outer"], key + ("outer",))
    holes_value = top.get("holes", [])
    if not isinstance(holes_value, list):
        raise v.error(f"must be a list of loops, got {_kind(holes_value)}", key + ("holes",))
    holes = [_loop(v, h, key + ("holes", i)) for i, h in enumerate(holes_value)]
    scale = max(float(np.ptp(outer.polyline(), axis=0).max()), np.finfo(float).tiny)
    loops = [outer] + holes
    for loop in loops:
        _check_lengths(v, loop, scale)
    _check_crossings(v, loops, scale)
    # Orientation: outer counter-clockwise, holes clockwise (domain on the left).
    oriented = []
    for i, loop in enumerate(loops):
        area = _loop_area(loop)
        if abs(area) <= 1e-12 * scale * scale:
            raise v.error("the loop encloses no area", loop.key)
        if (area > 0) != (i == 0):
            loop = _reversed(loop)
        oriented.append(loop)
    _check_nesting(v, oriented)
    return Domain(outer=oriented[0], holes=tuple(oriented[1:]), size=size)


def domain_from_data(value, size: float, file: str | None = None) -> Domain:
    """A :class:`Domain` from plain data (the ``domain`` mapping), without
    decomposing it; raises :class:`~quadmesh.errors.CaseError`."""
    from .validation import _Validator
    return parse_domain(_Validator(file, {}), value, size)


def _kind(value) -> str:
    from .validation import _kind as kind
    return kind(value)


def _number(v, value, key, what="a number") -> float:
    """A finite number no larger than the case format's coordinate limit."""
    from .validation import MAX_COORDINATE, _yaml11_float

    if isinstance(value, bool) or not isinstance(value, (int, float)):
        fixed = _yaml11_float(value) if isinstance(value, str) else None
        hint = f" (YAML 1.1 reads {value} as text: write {fixed})" if fixed else ""
        raise v.error(f"must be {what}, got {_kind(value)} {value!r}"[:200] + hint, key)
    if isinstance(value, float) and not math.isfinite(value):
        raise v.error(f"must be finite, got {value}", key)
    if abs(value) > MAX_COORDINATE:
        shown = f"{value:g}" if isinstance(value, float) else \
            f"an integer of about {int(value.bit_length() * 0.30103) + 1} digits"
        raise v.error(f"{shown} is larger than {MAX_COORDINATE:.0e} in magnitude", key)
    return float(value)


def _positive(v, value, key, what) -> float:
    x = _number(v, value, key, "a positive number")
    if x <= 0:
        raise v.error(f"{what} must be positive, got {value}", key)
    return x


def _xy(v, value, key) -> np.ndarray:
    if not isinstance(value, list) or len(value) != 2:
        raise v.error(f"a point must be [x, y], got {_kind(value)} {value!r}"[:200], key)
    return np.array([_number(v, c, key + (i,)) for i, c in enumerate(value)])


def _name(v, item: dict, key) -> str | None:
    if "name" not in item:
        return None
    return v.set_name(item["name"], key + ("name",), "a boundary")


def _loop(v, value, key) -> Loop:
    """One loop: a list of items, ``{circle: ...}`` or ``{loop: [...], name}``."""
    label = _label(key)
    name = None
    if isinstance(value, dict):
        item = v.mapping(value, key, _LOOP_KEYS, "a loop")
        name = _name(v, item, key)
        if "circle" in item and "loop" in item:
            raise v.error("give either 'circle' or 'loop', not both", key)
        if "circle" in item:
            c = v.mapping(item["circle"], key + ("circle",), _CIRCLE_KEYS, "circle")
            for k in _CIRCLE_KEYS:
                if k not in c:
                    raise v.error(f"missing key {k!r}", key + ("circle",))
            center = _xy(v, c["center"], key + ("circle", "center"))
            radius = _positive(v, c["radius"], key + ("circle", "radius"), "radius")
            start = center + [radius, 0.0]
            seg = Segment("arc", start, start.copy(), center, radius, 0.0, 2 * math.pi,
                          name, key + ("circle",))
            return Loop((seg,), key, label)
        if "loop" not in item:
            raise v.error("missing key 'loop' (or 'circle')", key)
        value, key_items = item["loop"], key + ("loop",)
    else:
        key_items = key
    if not isinstance(value, list):
        raise v.error(f"a loop must be a list of points [x, y] and arcs, a "
                      f"circle or a mapping with 'loop', got {_kind(value)}", key)
    if not value:
        raise v.error("a loop must not be empty", key_items)
    pieces = [_piece(v, it, key_items + (i,), name) for i, it in enumerate(value)]
    return Loop(_join(v, pieces, key_items, name, label), key, label)


def _label(key: tuple) -> str:
    from .validation import format_key
    return format_key(key)


@dataclass
class _Piece:
    """A loop item before joining: a bare point, or a named line/arc run."""

    kind: str                   # "point", "line", "arc"
    points: list                # for point/line: the points; for arc: [start, end]
    key: tuple
    name: str | None
    arc: tuple | None = None    # (center, radius, theta0, theta1)


def _piece(v, item, key, loop_name) -> _Piece:
    if isinstance(item, list):
        return _Piece("point", [_xy(v, item, key)], key, loop_name)
    item = v.mapping(item, key, ("arc", "line", "name"), "a loop item")
    name = _name(v, item, key) or loop_name
    if ("arc" in item) == ("line" in item):
        raise v.error("a loop item is a point [x, y], {arc: {...}} or "
                      "{line: [[x, y], ...]}", key)
    if "line" in item:
        pts = item["line"]
        if not isinstance(pts, list) or len(pts) < 2:
            raise v.error("a line needs at least two points [[x0, y0], [x1, y1]]",
                          key + ("line",))
        return _Piece("line", [_xy(v, p, key + ("line", i)) for i, p in enumerate(pts)],
                      key, name)
    a = v.mapping(item["arc"], key + ("arc",), _ARC_KEYS, "arc")
    for k in _ARC_KEYS:
        if k not in a:
            raise v.error(f"missing key {k!r} (an arc needs center, radius, start "
                          f"and end angles in degrees)", key + ("arc",))
    center = _xy(v, a["center"], key + ("arc", "center"))
    radius = _positive(v, a["radius"], key + ("arc", "radius"), "radius")
    start = _number(v, a["start"], key + ("arc", "start"))
    end = _number(v, a["end"], key + ("arc", "end"))
    if start == end:
        raise v.error("zero-length arc: start and end angles are equal", key + ("arc",))
    if abs(end - start) > 360:
        raise v.error(f"an arc turns at most 360 degrees, got {abs(end - start):g}",
                      key + ("arc",))
    t0, t1 = math.radians(start), math.radians(end)
    pts = [center + radius * np.array([math.cos(t), math.sin(t)]) for t in (t0, t1)]
    return _Piece("arc", pts, key, name, (center, radius, t0, t1))


def _join(v, pieces: list[_Piece], key, loop_name, label) -> tuple[Segment, ...]:
    """Segments of a loop: each piece's own, plus straight joins between pieces.

    A piece's end that repeats the next piece's start (to ``SAME_POINT``) is
    the same vertex, except between two bare points, where it is a zero-length
    segment (almost always a typing slip) and an error.
    """
    allxy = np.array([p for pc in pieces for p in pc.points])
    scale = max(float(np.ptp(allxy, axis=0).max()), 1.0 if allxy.shape[0] < 2 else 0.0)
    tol = SAME_POINT * max(scale, np.finfo(float).tiny)
    segs: list[Segment] = []
    count = len(pieces)
    for pc in pieces:
        if count > 1 and pc.kind == "arc" and abs(pc.arc[3] - pc.arc[2]) >= 2 * math.pi:
            raise v.error("a full-turn arc closes on itself: give it as a loop of its "
                          "own ({circle: {center, radius}})", pc.key + ("arc",))
    if count < 3 and all(pc.kind == "point" for pc in pieces):
        raise v.error("a polygon loop needs at least three points", key)
    for i, pc in enumerate(pieces):
        if pc.kind == "line":
            for j in range(len(pc.points) - 1):
                segs.append(Segment("line", pc.points[j], pc.points[j + 1], name=pc.name,
                                    key=pc.key + ("line", j)))
        elif pc.kind == "arc":
            c, r, t0, t1 = pc.arc
            segs.append(Segment("arc", pc.points[0], pc.points[1], c, r, t0, t1,
                                pc.name, pc.key + ("arc",)))
        nxt = pieces[(i + 1) % count]
        a, b = pc.points[-1], nxt.points[0]
        if count == 1 and pc.kind == "arc" and abs(pc.arc[3] - pc.arc[2]) >= 2 * math.pi:
            break                                   # a full circle closes itself
        if np.abs(a - b).max() <= tol:
            if pc.kind == "point" and nxt.kind == "point":
                raise v.error(f"zero-length segment in {label}: point {i} repeats "
                              f"point {(i + 1) % count} ({_fmt(a)})", nxt.key)
            # two runs meeting end to start, or a bare point restating a run's
            # end: one vertex, no join
            continue
        segs.append(Segment("line", a, b, name=loop_name, key=nxt.key))
    # Snap: a bare point that restates a run's end takes the run's exact point.
    segs = _snap(segs, tol)
    if not segs:
        raise v.error(f"{label} has no segments", key)
    return tuple(segs)


def _snap(segs: list[Segment], tol: float) -> list[Segment]:
    """Make consecutive segments share the exact same end point (arcs win)."""
    out = list(segs)
    m = len(out)
    for i in range(m):
        s, t = out[i], out[(i + 1) % m]
        if s is t:
            continue
        p = s.end if s.kind == "arc" else t.start
        if np.abs(s.end - t.start).max() <= tol:
            if s.kind != "arc" and t.kind == "arc":
                p = t.start
            out[i] = _with_end(s, p)
            out[(i + 1) % m] = _with_start(out[(i + 1) % m], p)
    return out


def _with_end(s: Segment, p) -> Segment:
    return with_ends(s, s.start, p)


def _with_start(s: Segment, p) -> Segment:
    return with_ends(s, p, s.end)


def with_ends(s: Segment, start, end) -> Segment:
    """``s`` from ``start`` to ``end`` (a curve's polyline ends move with them)."""
    points = s.points
    if points is not None:
        points = points.copy()
        points[0], points[-1] = start, end
    return Segment(s.kind, start, end, s.center, s.radius, s.theta0, s.theta1, s.name,
                   s.key, points)


def _reversed(loop: Loop) -> Loop:
    segs = tuple(Segment(s.kind, s.end, s.start, s.center, s.radius, s.theta1, s.theta0,
                         s.name, s.key, None if s.points is None else s.points[::-1].copy())
                 for s in reversed(loop.segments))
    return Loop(segs, loop.key, loop.label)


def _fmt(p) -> str:
    return f"({p[0]:.6g}, {p[1]:.6g})"


# --------------------------------------------------------------------------
# geometric checks


def _check_lengths(v, loop: Loop, scale: float) -> None:
    for i, s in enumerate(loop.segments):
        if s.length <= SAME_POINT * scale:
            raise v.error(f"zero-length segment {i} in {loop.label} at {_fmt(s.start)}",
                          s.key)


def _chords(loops: list[Loop]):
    """Fine chords of every loop: (C, 2, 2), loop (C,), segment (C,), position (C,).

    ``position`` numbers the chords of each loop in order, so neighbours are
    told apart from chords that merely share a point (a pinched loop).
    """
    a, lp, sg = [], [], []
    for li, loop in enumerate(loops):
        for si, s in enumerate(loop.segments):
            if s.kind == "arc":
                m = max(2, math.ceil(CHECK_CHORDS * abs(s.theta1 - s.theta0) / (2 * math.pi)))
                t = np.arange(m + 1) / m
                p = s.at(t)
                p[0], p[-1] = s.start, s.end
            elif s.kind == "curve":
                p = s.points
            else:
                p = np.stack([s.start, s.end])
            a.append(np.stack([p[:-1], p[1:]], axis=1))
            lp.append(np.full(p.shape[0] - 1, li))
            sg.append(np.full(p.shape[0] - 1, si))
    lp_all = np.concatenate(lp)
    first = np.searchsorted(lp_all, lp_all)
    return np.concatenate(a), lp_all, np.concatenate(sg), np.arange(lp_all.size) - first


def _check_crossings(v, loops: list[Loop], scale: float) -> None:
    """No two segments of any loops may meet except consecutive ones at their joint."""
    hit = first_crossing(loops, scale)
    if hit is None:
        return
    la_i, sa, lb_i, sb, p = hit
    la, lb = loops[la_i], loops[lb_i]
    if la_i == lb_i:
        sa, sb = sorted((sa, sb))
        raise v.error(f"the loop crosses itself: its segments {sa} and {sb} "
                      f"meet at {_fmt(p)}", la.key)
    raise v.error(f"this loop crosses {la.label} at {_fmt(p)}; loops must not "
                  f"touch", lb.key)


def first_crossing(loops: list[Loop], scale: float):
    """The first place where two segments of ``loops`` meet other than at a joint.

    Returns None, or ``(loop_a, segment_a, loop_b, segment_b, point)`` with
    ``loop_a <= loop_b`` (indices into ``loops`` and their segments) and the
    meeting point (2,).
    """
    ch, lp, sg, pos = _chords(loops)
    per_loop = np.bincount(lp)
    n = ch.shape[0]
    lo = np.minimum(ch[:, 0], ch[:, 1])
    hi = np.maximum(ch[:, 0], ch[:, 1])
    order = np.argsort(lo[:, 0], kind="stable")
    # Sweep and prune on x: candidate pairs overlap in x; pairs built in blocks.
    xs = lo[order, 0]
    reach = np.searchsorted(xs, hi[order, 0], side="right")
    tol = SAME_POINT * scale
    for b0 in range(0, n, 4096):
        rows = np.arange(b0, min(n, b0 + 4096))
        cnt = np.maximum(reach[rows] - rows - 1, 0)
        if not cnt.any():
            continue
        i = np.repeat(rows, cnt)
        j = i + 1 + (np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt))
        i, j = order[i], order[j]
        keep = (lo[i, 1] <= hi[j, 1] + tol) & (lo[j, 1] <= hi[i, 1] + tol)
        i, j = i[keep], j[keep]
        hit, where = _intersect(ch[i], ch[j], tol)
        # Neighbouring chords touch at their shared end: that is not a crossing.
        gap = np.abs(pos[i] - pos[j])
        adjacent = (lp[i] == lp[j]) & ((gap == 1) | (gap == per_loop[lp[i]] - 1)) & \
            _meet_only_at_end(ch[i], ch[j])
        bad = np.flatnonzero(hit & ~adjacent)
        if bad.size:
            k = bad[np.argmin(np.minimum(i[bad], j[bad]))]
            a, b = int(i[k]), int(j[k])
            if lp[a] > lp[b]:
                a, b = b, a
            return int(lp[a]), int(sg[a]), int(lp[b]), int(sg[b]), where[k]
    return None


def _meet_only_at_end(p, q) -> np.ndarray:
    """Consecutive chords that are not folded back onto each other."""
    u = p[:, 1] - p[:, 0]
    w = q[:, 1] - q[:, 0]
    cross = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
    dot = (u * w).sum(axis=1)
    lu = np.hypot(u[:, 0], u[:, 1])
    lw = np.hypot(w[:, 0], w[:, 1])
    # collinear and opposite: the second chord runs back over the first
    folded = (np.abs(cross) <= 1e-12 * lu * lw) & (dot < 0)
    return ~folded


def _intersect(p, q, tol):
    """Whether chords p[k] and q[k] (K, 2, 2) meet; and a meeting point (K, 2)."""
    a, b = p[:, 0], p[:, 1]
    c, d = q[:, 0], q[:, 1]

    def orient(o, s, t):
        return (s[:, 0] - o[:, 0]) * (t[:, 1] - o[:, 1]) - (s[:, 1] - o[:, 1]) * (t[:, 0] - o[:, 0])

    d1, d2 = orient(c, d, a), orient(c, d, b)
    d3, d4 = orient(a, b, c), orient(a, b, d)
    lab = np.hypot(*(b - a).T)
    lcd = np.hypot(*(d - c).T)
    eps1 = tol * lcd
    eps2 = tol * lab
    proper = (((d1 > eps1) & (d2 < -eps1)) | ((d1 < -eps1) & (d2 > eps1))) & \
             (((d3 > eps2) & (d4 < -eps2)) | ((d3 < -eps2) & (d4 > eps2)))

    def on_seg(o, s, t, e):       # t collinear with o-s and within its box
        return (np.abs(orient(o, s, t)) <= e) & \
            (np.minimum(o, s) - tol <= t).all(axis=1) & (t <= np.maximum(o, s) + tol).all(axis=1)

    touch_a = on_seg(c, d, a, eps1)
    touch_b = on_seg(c, d, b, eps1)
    touch_c = on_seg(a, b, c, eps2)
    touch_d = on_seg(a, b, d, eps2)
    hit = proper | touch_a | touch_b | touch_c | touch_d
    denom = d1 - d2
    t = np.where(np.abs(denom) > 0, d1 / np.where(denom == 0, 1, denom), 0.0)
    where = a + (b - a) * np.clip(t, 0, 1)[:, None]
    where = np.where(touch_c[:, None], c, where)
    where = np.where(touch_d[:, None], d, where)
    where = np.where(touch_a[:, None], a, where)
    where = np.where(touch_b[:, None], b, where)
    return hit, where


def _check_nesting(v, loops: list[Loop]) -> None:
    """Every hole inside the outer loop, and no hole inside another."""
    from matplotlib.path import Path as MplPath

    paths = [MplPath(loop.polyline()) for loop in loops]
    # a point certainly inside each loop's boundary is not needed: loops do not
    # touch, so any vertex of one loop is inside another iff the whole loop is
    probes = [loop.segments[0].start for loop in loops]
    for h in range(1, len(loops)):
        if not paths[0].contains_point(probes[h]):
            raise v.error(f"this hole lies outside {loops[0].label}", loops[h].key)
    for h in range(1, len(loops)):
        for g in range(1, len(loops)):
            if g != h and paths[g].contains_point(probes[h]):
                raise v.error(f"this hole lies inside {loops[g].label}; holes "
                              f"must not be nested", loops[h].key)


# --------------------------------------------------------------------------
# sampling the boundary for the coarse triangulation


@dataclass(frozen=True, eq=False)
class BoundarySample:
    """The loops cut into coarse boundary edges.

    Attributes
    ----------
    points : (B, 2) float64
        Boundary vertices, loop after loop, each loop in boundary direction.
    edges : (B, 2) int64
        Boundary edge ``k`` runs from ``points[edges[k, 0]]`` to ``edges[k, 1]``.
    segment : (B,) int64
        Global segment index (over ``Domain.loops``, in order) of each edge.
    t0, t1 : (B,) float64
        Parameters of the edge's ends along its segment.
    loop : (B,) int64
    segments : tuple of Segment
        All segments, indexed by ``segment``.
    """

    points: np.ndarray
    edges: np.ndarray
    segment: np.ndarray
    t0: np.ndarray
    t1: np.ndarray
    loop: np.ndarray
    segments: tuple

    def split(self, which: np.ndarray, at: np.ndarray | None = None) -> "BoundarySample":
        """Split the boundary edges ``which`` at their middle (on the curve),
        or at the segment parameters ``at`` (one per edge of ``np.unique(which)``,
        strictly inside each edge)."""
        which = np.unique(which)
        n_b = self.points.shape[0]
        tm = 0.5 * (self.t0[which] + self.t1[which]) if at is None else np.asarray(at)
        new_xy = np.empty((which.size, 2))
        for s in np.unique(self.segment[which]).tolist():   # one call per segment
            sel = self.segment[which] == s
            new_xy[sel] = self.segments[s].at(tm[sel])
        new_ids = n_b + np.arange(which.size)
        edges = self.edges.copy()
        end = edges[which, 1].copy()
        edges[which, 1] = new_ids
        t1 = self.t1.copy()
        t1[which] = tm
        add = np.stack([new_ids, end], axis=1)
        return BoundarySample(
            points=np.concatenate([self.points, new_xy]),
            edges=np.concatenate([edges, add]),
            segment=np.concatenate([self.segment, self.segment[which]]),
            t0=np.concatenate([self.t0, tm]), t1=np.concatenate([t1, self.t1[which]]),
            loop=np.concatenate([self.loop, self.loop[which]]), segments=self.segments)


def sample_boundary(domain: Domain, spacing: float, field=None) -> BoundarySample:
    """Cut every segment into near-equal pieces of about ``spacing``.

    A line gets ``max(1, round(length / spacing))`` pieces; an arc at least
    enough that none spans more than :data:`ARC_STEP` (so a full circle
    has at least 18); a curve as many that none is longer than the spacing
    or turns more than :data:`MAX_ARC_STEP` (:func:`_curve_parameters`).  Pieces are equal in length (equal in angle on arcs).
    With a ``field`` (a callable giving the spacing (K,) at points (K, 2),
    e.g. :meth:`quadmesh.sizes.SizeField.coarse`) the pieces follow it
    instead: ``round(integral of ds / field)`` pieces, each spanning an equal
    share of that integral.
    """
    pts, edges, seg, t0s, t1s, lps = [], [], [], [], [], []
    segments = []
    base = 0
    for li, loop in enumerate(domain.loops):
        loop_pts = []
        for s in loop.segments:
            if s.kind == "curve":
                t, m = _curve_parameters(s, spacing, field, domain.size)
            elif field is not None:
                t, m = _graded_parameters(s, field)
            else:
                m = max(1, round(s.length / spacing))
            if s.kind == "arc":
                m_arc = math.ceil(abs(s.theta1 - s.theta0) / ARC_STEP - 1e-9)
                if m_arc > m:
                    m = m_arc
                    t = np.arange(m) / m if field is None else _graded_parameters(s, field, m)[0]
            if field is None and s.kind != "curve":
                t = np.arange(m) / m
            p = s.at(t)
            p[0] = s.start
            gi = len(segments)
            segments.append(s)
            loop_pts.append(p)
            seg.append(np.full(m, gi))
            t0s.append(t)
            t1s.append(np.append(t[1:], 1.0))
        p = np.concatenate(loop_pts)
        k = p.shape[0]
        ids = base + np.arange(k)
        edges.append(np.stack([ids, np.roll(ids, -1)], axis=1))
        lps.append(np.full(k, li))
        pts.append(p)
        base += k
    return BoundarySample(points=np.concatenate(pts), edges=np.concatenate(edges),
                          segment=np.concatenate(seg), t0=np.concatenate(t0s),
                          t1=np.concatenate(t1s), loop=np.concatenate(lps),
                          segments=tuple(segments))


def _graded_parameters(s: Segment, field, m: int | None = None):
    """Start parameters (m,) of ``m`` pieces of segment ``s`` that each span
    an equal share of the integral of ``ds / field`` (``m`` by default: that
    integral, rounded, at least 1); returns them and ``m``."""
    t = np.linspace(0.0, 1.0, 257)
    while True:                        # coarse first, then fine enough for the field
        h = field(s.at(t))
        mid = 0.5 * (1 / h[1:] + 1 / h[:-1]) * np.diff(t) * s.length
        total = float(mid.sum())
        fine = int(min(max(257, 16 * total), 1 << 20))
        if fine <= t.size:
            break
        t = np.linspace(0.0, 1.0, fine)
    cum = np.concatenate([[0.0], np.cumsum(mid)])
    if m is None:
        m = max(1, round(total))
    return np.interp(np.arange(m) * (total / m), cum, t), m


def _curve_parameters(s: Segment, spacing: float, field=None, size: float | None = None):
    """Start parameters (m,) of the coarse edges of a curve, and ``m``.

    Each edge is at most the spacing long (the field's, with one) and turns at
    most :data:`MAX_ARC_STEP`, as an arc's edges do, so that bending the edge
    onto its circle (through its ends and its middle) cannot fold the triangle
    behind it: the edges split the measure ``sum over the fine chords of
    max(length / spacing, turn / MAX_ARC_STEP)`` equally (a chord's turn: half
    the turn at each of its ends).  Then, with the element ``size``, an edge
    whose circle strays from the curve's points by more than
    :data:`CURVE_FIT` of the sagitta of an element side on that circle is
    halved (a few rounds), so the mesh nodes lie on the curve to well within
    the chord error of the mesh's own sides.
    """
    pts = s.points
    arc = s.arclength()
    d = np.diff(pts, axis=0)
    heading = np.arctan2(d[:, 1], d[:, 0])
    turn = np.abs(np.angle(np.exp(1j * np.diff(heading))))      # at inner vertices
    chord_turn = np.zeros(d.shape[0])
    chord_turn[:-1] += 0.5 * turn
    chord_turn[1:] += 0.5 * turn
    if s.closed:                                                # the joint at the start
        wrap = abs(float(np.angle(np.exp(1j * (heading[0] - heading[-1])))))
        chord_turn[[0, -1]] += 0.5 * wrap
    h = spacing if field is None else field(0.5 * (pts[1:] + pts[:-1]))
    weight = np.maximum(np.diff(arc) / h, chord_turn / MAX_ARC_STEP)
    cum = np.concatenate([[0.0], np.cumsum(weight)])
    m = max(3 if s.closed else 1, math.ceil(cum[-1] - 1e-9))
    bounds = np.append(np.interp(np.arange(m) * (cum[-1] / m), cum, arc), arc[-1])
    # the fine polyline's own distance from the curve (a chord turning by
    # phi strays by about its length times phi / 8): no circle can do better
    fine_sagitta = np.diff(arc) * chord_turn / 8.0
    if size is not None:
        for _ in range(CURVE_FIT_ROUNDS):
            loose = _loose_fits(s, arc, bounds, size, spacing, field, fine_sagitta)
            if not loose.any():
                break
            mids = 0.5 * (bounds[:-1] + bounds[1:])[loose]
            bounds = np.sort(np.concatenate([bounds, mids]))
    t = bounds[:-1] / arc[-1]
    return t, t.size


#: A curve's coarse edge follows the circle through its ends and its middle;
#: the curve's points must lie within this fraction of the sagitta of an
#: element side (``size`` long) on that circle of it ...
CURVE_FIT = 0.5
#: ... after at most this many rounds of halving the edges that do not.
CURVE_FIT_ROUNDS = 6


def _loose_fits(s: Segment, arc: np.ndarray, bounds: np.ndarray, size: float,
                spacing: float, field, fine_sagitta: np.ndarray) -> np.ndarray:
    """Which coarse edges (M,) of curve ``s`` (arc-length ``bounds`` (M+1,))
    have a circle straying from the curve's fine points by more than
    :data:`CURVE_FIT` of an element side's sagitta on it (the side: ``size``,
    or with a ``field`` its coarse spacing there times ``size / spacing``), or
    by more than twice the fine polyline's own sagitta ``fine_sagitta`` (K-1,)
    there."""
    total = arc[-1]
    p0, pm, p1 = (s.at(b / total) for b in (bounds[:-1], 0.5 * (bounds[:-1] + bounds[1:]),
                                             bounds[1:]))
    u, w = p1 - p0, pm - p0
    cross = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
    chord = np.hypot(u[:, 0], u[:, 1])
    uu, ww = (u * u).sum(axis=1), (w * w).sum(axis=1)
    bent = np.abs(cross) > 1e-9 * chord * chord
    den = np.where(bent, 2.0 * cross, 1.0)
    center = p0 + np.stack([(w[:, 1] * uu - u[:, 1] * ww) / den,
                            (u[:, 0] * ww - w[:, 0] * uu) / den], axis=1)
    radius = np.where(bent, np.hypot(*(center - p0).T), np.inf)
    piece = np.clip(np.searchsorted(bounds, arc, side="right") - 1, 0, bounds.size - 2)
    q = s.points - p0[piece]
    line_gap = np.abs(u[piece, 0] * q[:, 1] - u[piece, 1] * q[:, 0]) / \
        np.maximum(chord[piece], np.finfo(float).tiny)
    circle_gap = np.abs(np.hypot(*(s.points - center[piece]).T) - radius[piece])
    gap = np.zeros(bounds.size - 1)
    np.maximum.at(gap, piece, np.where(bent[piece], circle_gap, line_gap))
    floor = np.zeros(bounds.size - 1)
    np.maximum.at(floor, piece[:-1], 2.0 * fine_sagitta)
    np.maximum.at(floor, piece[1:], 2.0 * fine_sagitta)
    element = size if field is None else field(pm) * (size / spacing)
    sagitta = np.where(bent, element * element / (8.0 * np.where(bent, radius, 1.0)), 0.0)
    return gap > np.maximum(np.maximum(CURVE_FIT * sagitta, floor), 1e-9 * chord)
