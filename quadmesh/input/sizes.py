"""Local element sizes of an outline case: the ``sizes:`` list and its field.

::

    size: 0.1                  # the default (far) size
    sizes:
      - {near: hole, size: 0.01, grow: 1.2}       # a named segment, a loop, a point [x, y]
      - {inside: {circle: {center: [0.6, 0.5], radius: 0.1}}, size: 0.02}
      - {inside: {box: [[0, 0], [0.2, 0.1]]}, size: 0.02, grow: 1.1}

The element size at a point ``x`` is

    h(x) = min(size, min over entries e of (size_e + (grow_e - 1) * d_e(x)))

with ``d_e`` the distance from ``x`` to the entry's geometry (0 inside an
``inside`` region).  :class:`SizeField` evaluates it for arrays of points:
exact point-segment and point-arc distances, brute force over a few
segments and through a k-d tree of the segments' end points for many.

The coarse triangulation is made with ``n`` elements per coarse edge, so it
follows :meth:`SizeField.coarse`: every size times ``n``, each entry's slope
``n (grow - 1)`` capped at :data:`COARSE_GRADE` (at 2.0 the refinement
cascaded into about four times the coarse triangles on the square hole).
The mesh is therefore not coarser than ``h`` (to the kernels' spread of edge
lengths), and grades more gently than
``grow`` where ``n (grow - 1)`` exceeds that cap.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

#: ``grow`` of an entry that gives none.
DEFAULT_GROW = 1.2
#: Steepest slope of the coarse spacing (coarse edge length per unit
#: distance).  On the square hole at the 100k size (n = 32) 1.0 gave 17 % fewer
#: quads than 0.5 at the same quality, 2.0 a refinement cascade; not tuned further.
COARSE_GRADE = 0.5
#: Points evaluated per chunk (bounds the (chunk, segments) temporaries).
CHUNK = 1 << 16
#: Up to this many straight segments an entry is measured by brute force.
BRUTE_SEGMENTS = 32

_ENTRY_KEYS = ("near", "inside", "size", "grow")
_INSIDE_KEYS = ("circle", "box")


@dataclass(frozen=True, eq=False)
class SizeEntry:
    """One ``sizes`` entry: a geometry, its size and its growth.

    Attributes
    ----------
    size : float
    grow : float
        >= 1; the field's slope away from the geometry is ``grow - 1``.
    points : (P, 2) float64
        Points (``near: [x, y]``).
    lines : (L, 2, 2) float64
        Straight segments (start, end).
    arcs : (A, 5) float64
        Circular arcs: centre x, y, radius, start angle, counter-clockwise
        sweep (radians, > 0).
    circle : (3,) float64 or None
        ``inside: circle``: centre x, y, radius (distance 0 inside).
    box : (2, 2) float64 or None
        ``inside: box``: lower-left and upper-right corners.
    key : tuple
        Key path of the entry in the case (``("sizes", 0)``).
    """

    size: float
    grow: float
    points: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    lines: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 2)))
    arcs: np.ndarray = field(default_factory=lambda: np.zeros((0, 5)))
    circle: np.ndarray | None = None
    box: np.ndarray | None = None
    key: tuple = ()

    @functools.cached_property
    def _trees(self) -> dict:
        """k-d trees of the points and the lines' ends, built on first use
        (the field is evaluated many times on the same entries)."""
        return {}

    def distance(self, xy: np.ndarray, cap: float = math.inf) -> np.ndarray:
        """Distance (K,) float64 from each point of ``xy`` (K, 2) to the entry
        (where it is at least ``cap``: some value at least ``cap``)."""
        xy = np.asarray(xy, dtype=np.float64)
        d = np.full(xy.shape[0], np.inf)
        if self.circle is not None:
            c = self.circle
            d = np.minimum(d, np.maximum(np.hypot(xy[:, 0] - c[0], xy[:, 1] - c[1]) - c[2], 0))
        if self.box is not None:
            lo, hi = self.box
            dx = np.maximum(np.maximum(lo[0] - xy[:, 0], xy[:, 0] - hi[0]), 0)
            dy = np.maximum(np.maximum(lo[1] - xy[:, 1], xy[:, 1] - hi[1]), 0)
            d = np.minimum(d, np.hypot(dx, dy))
        if self.points.shape[0]:
            d = np.minimum(d, _point_distance(self.points, xy, self._trees))
        if self.lines.shape[0]:
            d = np.minimum(d, _line_distance(self.lines, xy, cap, self._trees))
        for arc in self.arcs:                      # arcs of one entry: a handful
            d = np.minimum(d, _arc_distance(arc, xy))
        return d


@dataclass(frozen=True, eq=False)
class SizeField:
    """The element size field of an outline case (see the module doc).

    ``size`` is the far size (the clamp); ``slopes`` (E,) each entry's slope,
    ``grow - 1`` unless :meth:`coarse` capped it.
    """

    size: float
    entries: tuple = ()
    slopes: tuple = ()

    @classmethod
    def of(cls, size: float, entries) -> "SizeField":
        entries = tuple(entries)
        return cls(size=float(size), entries=entries,
                   slopes=tuple(e.grow - 1.0 for e in entries))

    @property
    def uniform(self) -> bool:
        """Whether no entry refines anything (the size is ``size`` everywhere)."""
        return all(e.size >= self.size for e in self.entries)

    def raw(self, xy: np.ndarray) -> np.ndarray:
        """``min over entries of (size_e + slope_e * d_e)`` (K,), not clamped
        (``inf`` without entries)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        out = np.full(xy.shape[0], np.inf)
        for e, slope in zip(self.entries, self.slopes):      # a few entries
            # beyond this distance the entry is above the clamp
            cap = (self.size - e.size) / slope if slope > 0 else math.inf
            for c0 in range(0, xy.shape[0], CHUNK):
                part = xy[c0:c0 + CHUNK]
                out[c0:c0 + CHUNK] = np.minimum(out[c0:c0 + CHUNK],
                                                e.size + slope * e.distance(part, cap))
        return out

    def __call__(self, xy: np.ndarray) -> np.ndarray:
        """The size h (K,) float64 at each point of ``xy`` (K, 2)."""
        return np.minimum(self.raw(xy), self.size)

    def reach(self, xy: np.ndarray) -> np.ndarray:
        """Distance (K,) from each point to where the size drops below
        ``size`` (``inf`` where it never does, 0 where it is below there)."""
        xy = np.asarray(xy, dtype=np.float64).reshape(-1, 2)
        out = np.full(xy.shape[0], np.inf)
        for e, slope in zip(self.entries, self.slopes):
            if e.size >= self.size:
                continue
            d = e.distance(xy)
            if slope > 0:
                out = np.minimum(out, np.maximum(d - (self.size - e.size) / slope, 0))
            else:                              # grow 1: the whole plane
                out[:] = 0.0
        return out

    def coarse(self, n: int) -> "SizeField":
        """The coarse spacing field for ``n`` elements per coarse edge."""
        return SizeField(size=self.size * n,
                         entries=tuple(_scaled(e, n) for e in self.entries),
                         slopes=tuple(min(s * n, COARSE_GRADE) for s in self.slopes))

    def estimate(self, domain_area: float) -> float:
        """About how many more triangles of this spacing the entries add to a
        uniform triangulation at ``size`` (an upper estimate: each entry's
        graded zone as if it lay wholly in the domain)."""
        unit = 0.25 * math.sqrt(3)                # area of the unit equilateral
        total = 0.0
        for e, slope in zip(self.entries, self.slopes):
            if e.size >= self.size:
                continue
            length = float(np.hypot(*(e.lines[:, 1] - e.lines[:, 0]).T).sum()
                           + (e.arcs[:, 2] * e.arcs[:, 4]).sum())
            area = 0.0
            if e.circle is not None:
                length += 2 * math.pi * e.circle[2]
                area += math.pi * e.circle[2] ** 2
            if e.box is not None:
                side = e.box[1] - e.box[0]
                length += 2 * float(side.sum())
                area += float(side.prod())
            if slope <= 0:                          # the whole domain at e.size
                total += domain_area / (unit * e.size ** 2)
                continue
            total += area / (unit * e.size ** 2)
            total += 2 * length / (unit * slope * e.size)
            # a disc about each point (or one about a line's or region's end)
            discs = max(1, e.points.shape[0])
            total += discs * 2 * math.pi / (unit * slope ** 2) * math.log1p(self.size / e.size)
        return total

    def smallest(self) -> float:
        """The smallest size anywhere (a lower bound)."""
        return min([self.size] + [e.size for e in self.entries])


def _scaled(e: SizeEntry, n: int) -> SizeEntry:
    return SizeEntry(size=e.size * n, grow=e.grow, points=e.points, lines=e.lines,
                     arcs=e.arcs, circle=e.circle, box=e.box, key=e.key)


# --------------------------------------------------------------------------
# distances


def _tree(trees: dict | None, name: str, xy: np.ndarray):
    """The k-d tree of ``xy`` kept in ``trees`` under ``name`` (a new one
    without ``trees``)."""
    from scipy.spatial import cKDTree

    if trees is None:
        return cKDTree(xy)
    if name not in trees:
        trees[name] = cKDTree(xy)
    return trees[name]


def _point_distance(points: np.ndarray, xy: np.ndarray, trees: dict | None = None) -> np.ndarray:
    if points.shape[0] <= BRUTE_SEGMENTS:
        d = np.full(xy.shape[0], np.inf)
        for p in points:
            d = np.minimum(d, np.hypot(xy[:, 0] - p[0], xy[:, 1] - p[1]))
        return d
    return _tree(trees, "points", points).query(xy)[0]


def _segment_distance(a: np.ndarray, b: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Distance (K, S) from points ``xy`` (K, 2) to segments ``a``-``b`` (S, 2)
    (or, with ``a``, ``b`` (K, S, 2), to each point's own candidates)."""
    ab = b - a
    px = xy[:, None, :] - a
    t = (px * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300)
    t = np.clip(t, 0.0, 1.0)
    q = px - t[..., None] * ab
    return np.hypot(q[..., 0], q[..., 1])


def _line_distance(lines: np.ndarray, xy: np.ndarray, cap: float = math.inf,
                   trees: dict | None = None) -> np.ndarray:
    """Distance (K,) to the nearest of ``lines`` (L, 2, 2), exact (where it
    is at least ``cap``: some value at least ``cap``)."""
    if lines.shape[0] <= BRUTE_SEGMENTS or xy.shape[0] == 0:
        return _segment_distance(lines[:, 0], lines[:, 1], xy).min(axis=1)
    # many segments: measure the segments of the k nearest ends.  Another
    # segment s (both ends beyond the k-th nearest end, at e_k) is nearer
    # than that only if e_k - L_s / 2 < d, so only points with
    # 2 (e_k - d) below the longest segment are checked again, against the
    # segments longer than that
    ends = lines.reshape(-1, 2)
    length = np.hypot(*(lines[:, 1] - lines[:, 0]).T)
    tree = _tree(trees, "ends", ends)
    d = np.full(xy.shape[0], np.inf)
    again = np.arange(xy.shape[0])
    # the 8 nearest ends, then 64 for the points that cannot tell from 8 (a
    # long chain of short segments: a drawing's polyline), then all segments
    # long enough for the few left
    for k in (8, 64):
        k = min(k, ends.shape[0])
        left, taus = [], []
        for c0 in range(0, again.size, CHUNK >> 3):      # (K, k, 2) temporaries
            part = again[c0:c0 + (CHUNK >> 3)]
            d_end, near = tree.query(xy[part], k=k)
            d_end, near = d_end.reshape(-1, k), near.reshape(-1, k)
            cand = near // 2                              # (K, k) segment ids
            d[part] = _segment_distance(lines[cand, 0], lines[cand, 1], xy[part]).min(axis=1)
            tau = 2 * (d_end[:, -1] - d[part])
            # (a segment is within half its length of one of its ends)
            undecided = (tau < length.max()) & (d_end[:, 0] - 0.5 * length.max() < cap)
            left.append(part[undecided])
            taus.append(tau[undecided])
        again, tau = np.concatenate(left), np.concatenate(taus)
        if again.size == 0 or k == ends.shape[0]:
            return d
    long_ = np.flatnonzero(length > tau.min())
    for s0 in range(0, long_.size, BRUTE_SEGMENTS):
        sel = long_[s0:s0 + BRUTE_SEGMENTS]
        d[again] = np.minimum(d[again], _segment_distance(
            lines[sel, 0], lines[sel, 1], xy[again]).min(axis=1))
    return d


def _arc_distance(arc: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Distance (K,) to one arc (centre x, y, radius, start, ccw sweep)."""
    cx, cy, r, start, sweep = arc
    dx, dy = xy[:, 0] - cx, xy[:, 1] - cy
    rho = np.hypot(dx, dy)
    phi = np.mod(np.arctan2(dy, dx) - start, 2 * np.pi)
    on = (phi <= sweep) | (sweep >= 2 * np.pi - 1e-12)
    ends = np.array([[cx + r * math.cos(start), cy + r * math.sin(start)],
                     [cx + r * math.cos(start + sweep), cy + r * math.sin(start + sweep)]])
    to_end = np.minimum(np.hypot(xy[:, 0] - ends[0, 0], xy[:, 1] - ends[0, 1]),
                        np.hypot(xy[:, 0] - ends[1, 0], xy[:, 1] - ends[1, 1]))
    return np.where(on, np.abs(rho - r), to_end)


# --------------------------------------------------------------------------
# parsing


def loop_names(domain) -> dict:
    """Names ``near:`` accepts -> the outline segments they stand for: the
    named segments, ``outer`` and ``hole-K`` (the K-th hole, from 1)."""
    names: dict = {}
    for loop in domain.loops:
        for s in loop.segments:
            if s.name is not None:
                names.setdefault(s.name, []).append(s)
    names["outer"] = list(domain.outer.segments)
    for k, hole in enumerate(domain.holes, start=1):
        names[f"hole-{k}"] = list(hole.segments)
    return names


def _geometry(segments) -> dict:
    lines = [np.stack([s.start, s.end]) for s in segments if s.kind == "line"]
    lines += [np.stack([s.points[:-1], s.points[1:]], axis=1)    # a curve's fine chords
              for s in segments if s.kind == "curve"]
    lines = [np.reshape(x, (-1, 2, 2)) for x in lines]
    arcs = []
    for s in segments:
        if s.kind == "arc":
            t0, t1 = (s.theta0, s.theta1) if s.theta1 >= s.theta0 else (s.theta1, s.theta0)
            arcs.append([s.center[0], s.center[1], s.radius, t0, t1 - t0])
    return {"lines": np.concatenate(lines) if lines else np.zeros((0, 2, 2)), "arcs": np.array(arcs).reshape(-1, 5)}


def parse_sizes(v, value, domain, key=("sizes",)) -> tuple[SizeField, list]:
    """Validate the ``sizes`` list against ``domain`` (a validated
    :class:`~quadmesh.outline.Domain`).

    Returns the field and the warnings (``(message, key)`` pairs: a region
    or point outside the domain)."""
    from .outline import _number, _positive, _xy

    if not isinstance(value, list):
        from .validation import _kind
        raise v.error(f"must be a list of entries ({{near: ..., size: ...}} or "
                      f"{{inside: ..., size: ...}}), got {_kind(value)}", key)
    names = loop_names(domain)
    entries, warnings = [], []
    for i, item in enumerate(value):
        k = key + (i,)
        item = v.mapping(item, k, _ENTRY_KEYS, "a sizes entry")
        if ("near" in item) == ("inside" in item):
            raise v.error("a sizes entry needs exactly one of 'near' (a boundary name "
                          "or a point [x, y]) and 'inside' (a circle or a box)", k)
        if "size" not in item:
            raise v.error("missing key 'size' (the element edge length there)", k)
        size = _positive(v, item["size"], k + ("size",), "size")
        grow = DEFAULT_GROW
        if "grow" in item:
            grow = _number(v, item["grow"], k + ("grow",), "a number >= 1")
            if grow < 1:
                raise v.error(f"grow must be at least 1 (the size may only grow away "
                              f"from the entry), got {item['grow']}", k + ("grow",))
        geometry: dict = {}
        outside = None
        if "near" in item:
            near = item["near"]
            if isinstance(near, list):
                p = _xy(v, near, k + ("near",))
                geometry["points"] = p[None]
                outside = "the point" if not _inside_domain(domain, p[None]).any() else None
            elif isinstance(near, str):
                if near not in names:
                    raise v.error(f"unknown boundary name {near!r}; known names: "
                                  f"{', '.join(names)}", k + ("near",))
                geometry.update(_geometry(names[near]))
            else:
                from .validation import _kind
                raise v.error(f"must be a boundary name or a point [x, y], got "
                              f"{_kind(near)} {near!r}"[:200], k + ("near",))
        else:
            region = v.mapping(item["inside"], k + ("inside",), _INSIDE_KEYS, "inside")
            if len(region) != 1:
                raise v.error("give one region: {circle: {center, radius}} or "
                              "{box: [[x0, y0], [x1, y1]]}", k + ("inside",))
            if "circle" in region:
                ck = k + ("inside", "circle")
                c = v.mapping(region["circle"], ck, ("center", "radius"), "circle")
                for name in ("center", "radius"):
                    if name not in c:
                        raise v.error(f"missing key {name!r}", ck)
                center = _xy(v, c["center"], ck + ("center",))
                radius = _positive(v, c["radius"], ck + ("radius",), "radius")
                geometry["circle"] = np.array([center[0], center[1], radius])
                probe = center + radius * np.stack(
                    [np.cos(np.linspace(0, 2 * np.pi, 65)), np.sin(np.linspace(0, 2 * np.pi, 65))], 1)
                probe = np.concatenate([probe, center[None]])
                inner = lambda xy: np.hypot(*(xy - center).T) <= radius  # noqa: E731
                what = "the circle"
            else:
                bk = k + ("inside", "box")
                b = region["box"]
                if not isinstance(b, list) or len(b) != 2:
                    raise v.error("a box is [[x0, y0], [x1, y1]] (two corners)", bk)
                c0, c1 = _xy(v, b[0], bk + (0,)), _xy(v, b[1], bk + (1,))
                lo, hi = np.minimum(c0, c1), np.maximum(c0, c1)
                if not (hi > lo).all():
                    raise v.error("the box has no area", bk)
                geometry["box"] = np.stack([lo, hi])
                g = np.linspace(0, 1, 17)
                gx, gy = np.meshgrid(lo[0] + g * (hi[0] - lo[0]), lo[1] + g * (hi[1] - lo[1]))
                probe = np.stack([gx.ravel(), gy.ravel()], 1)
                inner = lambda xy: ((xy >= lo) & (xy <= hi)).all(axis=1)  # noqa: E731
                what = "the box"
            boundary = np.concatenate([loop.polyline() for loop in domain.loops])
            if not _inside_domain(domain, probe).any() and not inner(boundary).any():
                outside = what
        if outside is not None:
            warnings.append((f"{outside} lies outside the domain; it sets sizes inside only "
                             f"through its growth", k))
        entries.append(SizeEntry(size=size, grow=grow, key=k, **geometry))
    return SizeField.of(domain.size, entries), warnings


def _inside_domain(domain, xy: np.ndarray) -> np.ndarray:
    """Whether each point (K, 2) is inside the domain (arcs as fine chords)."""
    from .triangulate import _even_odd

    polys = [loop.polyline() for loop in domain.loops]
    a = np.concatenate(polys)
    b = np.concatenate([np.roll(p, -1, axis=0) for p in polys])
    return _even_odd(a, b, xy)
