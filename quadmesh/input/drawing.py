"""Outlines from drawings: loose curves assembled into a :class:`~quadmesh.outline.Domain`.

The drawing readers (:mod:`quadmesh.dxf`, :mod:`quadmesh.svg`) turn each
entity or element into :class:`Piece` s -- straight lines, circular arcs,
closed circles and flattened curves (ellipses, splines, Bezier curves: one
piece each, a fine polyline the outline keeps whole), each labelled with the entity it came from and the boundary
set it belongs to.  This module joins them into loops end to end (ends closer
than the tolerance are one point), decides which loop is the outer one (the
largest), and runs the outline checks, so that a drawing yields exactly the
:class:`Domain` an equivalent ``domain:`` mapping would and everything
downstream (decomposition, curved boundaries, sets) is unchanged.

A broken drawing raises one :class:`DrawingError` that names the entity
(``LINE #2A on layer 'outer'``, ``<path id='slot'>``) and the place: an
open loop (the gap and both end points), a point where more than two
entities meet, a duplicate entity, loops that cross or overlap.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from .outline import (Domain, Loop, Segment, _fmt, _loop_area, _reversed, first_crossing,
    with_ends)

#: Default end-point tolerance, as a fraction of the drawing's extent.
DEFAULT_TOLERANCE = 1e-6
#: Largest number of pieces a drawing may have (a bound on time and memory).
MAX_PIECES = 1_000_000
#: Most chords one flattened curve may become.
MAX_CHORDS = 100_000
#: Largest drawing file read (the parsers hold ~10x the file in memory).
MAX_DRAWING_BYTES = 256 * 2**20


class DrawingError(Exception):
    """A broken drawing: ``entity`` names the culprit (or None), ``message`` what is wrong."""

    def __init__(self, message: str, entity: str | None = None) -> None:
        super().__init__(message)
        self.message = message
        self.entity = entity


@dataclass
class Piece:
    """One curve of a drawing, in drawing order.

    Attributes
    ----------
    kind : {"line", "arc", "circle", "curve", "closed curve"}
    start, end : (2,) float64
        End points (a circle's are its point at ``theta0``, a closed curve's
        its first point).
    center : (2,) float64 or None
    radius : float
    theta0, theta1 : float
        Arc angles in radians, ``theta1 > theta0`` counter-clockwise.
    entity : str
        The entity it came from, for errors: ``"LINE #2A on layer 'outer'"``.
    name : str or None
        The boundary set it belongs to (a mapped layer name or SVG id).
    points : (K, 2) float64 or None
        A curve's fine polyline, ``start`` to ``end``.
    """

    kind: str
    start: np.ndarray
    end: np.ndarray
    entity: str
    name: str | None = None
    center: np.ndarray | None = None
    radius: float = 0.0
    theta0: float = 0.0
    theta1: float = 0.0
    points: np.ndarray | None = None

    def segment(self, forward: bool = True) -> Segment:
        key = (self.entity,)
        if self.kind in ("curve", "closed curve"):
            pts = self.points if forward else self.points[::-1].copy()
            return Segment("curve", pts[0], pts[-1], name=self.name, key=key, points=pts)
        if self.kind == "line":
            a, b = (self.start, self.end) if forward else (self.end, self.start)
            return Segment("line", a, b, name=self.name, key=key)
        t0, t1 = (self.theta0, self.theta1) if forward else (self.theta1, self.theta0)
        a, b = (self.start, self.end) if forward else (self.end, self.start)
        return Segment("arc", a, b, self.center, self.radius, t0, t1, self.name, key)

    def midpoint(self) -> np.ndarray:
        if self.kind in ("curve", "closed curve"):
            return self.segment().at(np.array([0.5]))[0]
        if self.kind == "line":
            return 0.5 * (self.start + self.end)
        t = 0.5 * (self.theta0 + self.theta1)
        return self.center + self.radius * np.array([math.cos(t), math.sin(t)])


def annotation_note(file: str, ignored: dict, one: str, many: str, label=str) -> str:
    """The one warning that counts a drawing's left-out annotation by kind
    (``ignored``: kind -> count; ``one``/``many``: the noun for 1 / more)."""
    count = sum(ignored.values())
    return (f"{file}: left out {count} annotation {one if count == 1 else many}, "
            f"not geometry: " + ", ".join(f"{label(k)} {ignored[k]}" for k in sorted(ignored)))


def check_file_size(path) -> None:
    """Refuse a drawing file larger than :data:`MAX_DRAWING_BYTES`."""
    size = os.path.getsize(path)
    if size > MAX_DRAWING_BYTES:
        raise DrawingError(f"the file is {size / 2**20:.0f} MiB, larger than the "
                           f"{MAX_DRAWING_BYTES // 2**20} MiB read for a drawing")


def _check_count(pieces: list, entity: str) -> None:
    if len(pieces) > MAX_PIECES:
        raise DrawingError(f"the drawing makes more than {MAX_PIECES:,} lines, arcs and "
                           f"chords (at this entity); give a larger size", entity)


def line(a, b, entity: str, name: str | None) -> Piece:
    return Piece("line", np.asarray(a, float), np.asarray(b, float), entity, name)


def arc(center, radius: float, theta0: float, theta1: float, entity: str,
        name: str | None) -> Piece:
    """A circular arc from ``theta0`` to ``theta1`` (radians; counter-clockwise when
    ``theta1 > theta0``); a full turn is a circle."""
    center = np.asarray(center, float)
    if abs(theta1 - theta0) >= 2 * math.pi * (1 - 1e-12):
        theta1 = theta0 + math.copysign(2 * math.pi, theta1 - theta0)
        kind = "circle"
    else:
        kind = "arc"
    p0 = center + radius * np.array([math.cos(theta0), math.sin(theta0)])
    p1 = center + radius * np.array([math.cos(theta1), math.sin(theta1)])
    if kind == "circle":
        p1 = p0.copy()
    return Piece(kind, p0, p1, entity, name, center, float(radius), theta0, theta1)


def bulge_arc(p0, p1, bulge: float, entity: str, name: str | None) -> Piece:
    """The arc of a polyline vertex with ``bulge = tan(angle / 4)`` from ``p0`` to
    ``p1`` (positive: counter-clockwise), as DXF defines it."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    angle = 4.0 * math.atan(bulge)
    chord = p1 - p0
    c = math.hypot(*chord)
    if c == 0.0:
        return line(p0, p1, entity, name)          # reported as zero length later
    left = np.array([-chord[1], chord[0]]) / c
    center = 0.5 * (p0 + p1) + left * (0.5 * c / math.tan(0.5 * angle))
    radius = 0.5 * c / abs(math.sin(0.5 * angle))
    t0 = math.atan2(*(p0 - center)[::-1])
    piece = arc(center, radius, t0, t0 + angle, entity, name)
    piece.start, piece.end = p0, p1                # exact vertices
    return piece


def polyline(points, closed: bool, entity: str, name: str | None) -> list[Piece]:
    """Straight pieces through ``points`` (K, 2); closed joins the last to the first."""
    pts = np.asarray(points, float)
    if closed and len(pts) > 1 and np.array_equal(pts[0], pts[-1]):
        pts = pts[:-1]
    ends = np.arange(len(pts) if closed else len(pts) - 1)
    return [line(pts[i], pts[(i + 1) % len(pts)], entity, name) for i in ends]


def curve(points, size: float, entity: str, name: str | None,
          closed: bool = False) -> Piece:
    """A flattened curve through its fine polyline ``points`` (K, 2) (sagitta far
    below ``size``): one piece, which the outline cuts into coarse edges and
    the mesh follows (:class:`quadmesh.input.outline.Segment`).  ``closed``:
    the curve returns to its start (its last point is made its first).

    Refuses a curve that chords of ``size`` would cut into more than
    :data:`MAX_CHORDS` (a bound on time and memory).
    """
    pts = np.array(points, dtype=np.float64)
    length = float(np.hypot(*np.diff(pts, axis=0).T).sum()) if len(pts) > 1 else 0.0
    if length / size > MAX_CHORDS:
        raise DrawingError(f"flattening this curve of length {length:.6g} to the size "
                           f"{size:g} takes {math.ceil(length / size):,} chords, more than "
                           f"{MAX_CHORDS:,}; give a larger size", entity)
    # fine points closer than rounding to their neighbour are one point
    keep = np.ones(len(pts), dtype=bool)
    keep[1:] = np.hypot(*np.diff(pts, axis=0).T) > 1e-12 * max(length, 1e-300)
    pts = pts[keep] if keep.sum() >= 2 else pts[[0, -1]]
    if closed:
        if len(pts) < 4:
            raise DrawingError("a closed curve needs more points", entity)
        pts[-1] = pts[0]
        return Piece("closed curve", pts[0].copy(), pts[0].copy(), entity, name, points=pts)
    return Piece("curve", pts[0].copy(), pts[-1].copy(), entity, name, points=pts)


# --------------------------------------------------------------------------
# joining the pieces into loops


def build_domain(pieces: list[Piece], size: float,
                 tolerance: float | None = None) -> Domain:
    """The :class:`Domain` bounded by ``pieces``.

    ``tolerance`` is the end-point distance below which two ends are one point
    (default :data:`DEFAULT_TOLERANCE` times the drawing's extent).  Raises
    :class:`DrawingError`.
    """
    if not pieces:
        raise DrawingError("the drawing has no lines, arcs or curves to mesh")
    if len(pieces) > MAX_PIECES:
        raise DrawingError(f"the drawing has {len(pieces):,} curves, more than "
                           f"{MAX_PIECES:,}")
    ends = np.array([[p.start, p.end] for p in pieces])          # (P, 2, 2)
    scale = float(np.ptp(ends.reshape(-1, 2), axis=0).max())
    scale = max([scale] + [float(np.ptp(p.points, axis=0).max()) for p in pieces
                           if p.points is not None])
    if scale == 0.0:
        scale = max((p.radius for p in pieces), default=0.0)
    if not scale > 0:
        raise DrawingError("the drawing has no extent: every curve is a point",
                           pieces[0].entity)
    tol = DEFAULT_TOLERANCE * scale if tolerance is None else tolerance
    for p in pieces:
        length = p.segment().length
        if length <= tol:
            raise DrawingError(f"has length {length:.3g} at {_fmt(p.start)}, not more "
                               f"than the end-point tolerance {tol:.3g}", p.entity)
    _check_duplicates(pieces, tol)
    loops = _assemble(pieces, ends, tol)
    domain_loops = []
    for chain in loops:
        segs = tuple(pieces[i].segment(forward) for i, forward in chain)
        first = pieces[chain[0][0]]
        label = f"the loop through {first.entity}"
        domain_loops.append(Loop(_joined(segs), (first.entity,), label))
    return _domain(domain_loops, size)


def _check_duplicates(pieces: list[Piece], tol: float) -> None:
    """Two pieces with the same ends and the same middle are one drawn twice."""
    key = np.array([np.concatenate([*sorted([tuple(p.start), tuple(p.end)]),
                                    p.midpoint()]) for p in pieces])
    cell = np.round(key / max(tol * 4, np.finfo(float).tiny)).astype(np.int64)
    order = np.lexsort(cell.T[::-1])
    same = np.flatnonzero((cell[order[1:]] == cell[order[:-1]]).all(axis=1))
    # rounding can split near-equal keys: the gap test below and the crossing
    # check (which sees overlapping curves) catch those
    if same.size:
        a, b = sorted((int(order[same[0]]), int(order[same[0] + 1])))
        raise DrawingError(f"duplicates {pieces[a].entity} (the same curve drawn twice, "
                           f"from {_fmt(pieces[b].start)} to {_fmt(pieces[b].end)})",
                           pieces[b].entity)


def _assemble(pieces: list[Piece], ends: np.ndarray, tol: float) -> list[list]:
    """Loops as lists of ``(piece index, forward)``, each in walking order."""
    from scipy.spatial import cKDTree

    closed = [i for i, p in enumerate(pieces) if p.kind in ("circle", "closed curve")]
    open_ = np.array([i for i, p in enumerate(pieces)
                      if p.kind not in ("circle", "closed curve")], dtype=np.int64)
    loops = [[(i, True)] for i in closed]
    if open_.size == 0:
        return loops
    xy = ends[open_].reshape(-1, 2)                   # end 2k: start of open_[k], 2k+1: end
    pairs = cKDTree(xy).query_pairs(tol, output_type="ndarray")
    # one point per cluster of ends (union-find over the close pairs)
    parent = np.arange(xy.shape[0])

    def root(i):
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for a, b in pairs.tolist():
        ra, rb = root(a), root(b)
        if ra != rb:
            parent[max(ra, rb)] = min(ra, rb)
    point = np.array([root(i) for i in range(xy.shape[0])])
    degree = np.bincount(point, minlength=xy.shape[0])
    lonely = np.flatnonzero(degree[point] == 1)
    if lonely.size:
        _open_loop_error(pieces, open_, xy, lonely, tol)
    crowded = np.flatnonzero(degree[point] > 2)
    if crowded.size:
        at = point[crowded[0]]
        who = [pieces[open_[e // 2]].entity for e in np.flatnonzero(point == at)]
        raise DrawingError(f"{len(who)} curves meet at {_fmt(xy[at])} ({', '.join(who)}); "
                           f"a boundary point joins exactly two: overlapping or "
                           f"branching entities?", who[0])
    # a piece whose two ends are one point closes by itself (a closed spline)
    self_closed = np.flatnonzero(point[0::2] == point[1::2])
    if self_closed.size:
        k = int(self_closed[0])
        p = pieces[open_[k]]
        raise DrawingError(f"starts and ends at {_fmt(p.start)}: a closed curve must "
                           f"have more than one segment", p.entity)
    # walk: each point has exactly two ends; the other end of a piece is e ^ 1
    partner = np.empty(xy.shape[0], dtype=np.int64)
    order = np.argsort(point, kind="stable")
    first, second = order[0::2], order[1::2]
    partner[first], partner[second] = second, first
    seen = np.zeros(open_.size, dtype=bool)
    for k0 in range(open_.size):
        if seen[k0]:
            continue
        chain = []
        e = 2 * k0                                    # enter piece k0 at its start
        while not seen[e // 2]:
            k = e // 2
            seen[k] = True
            chain.append((int(open_[k]), e % 2 == 0))
            e = partner[e ^ 1]                        # leave by the other end
        loops.append(chain)
    loops.sort(key=lambda chain: min(i for i, _ in chain))
    return loops


def _open_loop_error(pieces, open_, xy, lonely, tol) -> None:
    """The first free end, and the nearest other free end: the gap to close."""
    e = int(lonely[0])
    here = xy[e]
    others = lonely[lonely != e]
    if e ^ 1 in others.tolist() and others.size > 1:
        others = others[others != (e ^ 1)]           # prefer another entity's end
    piece = pieces[open_[e // 2]]
    if others.size == 0:
        raise DrawingError(f"the loop is open: the end at {_fmt(here)} joins nothing",
                           piece.entity)
    d = np.hypot(*(xy[others] - here).T)
    o = int(others[np.argmin(d)])
    other = pieces[open_[o // 2]]
    raise DrawingError(f"the loop is open: a gap of {d.min():.6g} between its end at "
                       f"{_fmt(here)} and the end of {other.entity} at {_fmt(xy[o])} "
                       f"(ends closer than the tolerance {tol:.3g} join)", piece.entity)


def _joined(segs: tuple[Segment, ...]) -> tuple[Segment, ...]:
    """Make each segment start exactly where the previous one ends (arcs keep theirs)."""
    out = list(segs)
    m = len(out)
    if m == 1:
        return tuple(out)
    for i in range(m):
        s, t = out[i], out[(i + 1) % m]
        p = s.end if s.kind == "arc" or t.kind != "arc" else t.start
        out[i] = with_ends(s, s.start, p)
        t = out[(i + 1) % m]
        out[(i + 1) % m] = with_ends(t, p, t.end)
    return tuple(out)


def _domain(loops: list[Loop], size: float) -> Domain:
    """Outer loop = the one of largest area; checks as for ``domain:`` input."""
    from matplotlib.path import Path as MplPath

    scale = max(float(np.ptp(np.concatenate([lp.polyline() for lp in loops]), axis=0).max()),
                np.finfo(float).tiny)
    hit = first_crossing(loops, scale)
    if hit is not None:
        la, sa, lb, sb, p = hit
        a, b = loops[la].segments[sa].key[0], loops[lb].segments[sb].key[0]
        if a == b:
            raise DrawingError(f"crosses itself at {_fmt(p)}", a)
        if la == lb:
            raise DrawingError(f"the loop crosses itself: {a} and {b} meet at "
                               f"{_fmt(p)}", b)
        raise DrawingError(f"crosses or overlaps {a} at {_fmt(p)} (the loops of "
                           f"a drawing must not touch)", b)
    areas = [_loop_area(lp) for lp in loops]
    for lp, area in zip(loops, areas):
        if abs(area) <= 1e-12 * scale * scale:
            raise DrawingError("this loop encloses no area", lp.key[0])
    outer = int(np.argmax(np.abs(areas)))
    order = [outer] + [i for i in range(len(loops)) if i != outer]
    oriented = []
    for rank, i in enumerate(order):
        loop = loops[i]
        if (areas[i] > 0) != (rank == 0):
            loop = _reversed(loop)
        label = "the outer loop" if rank == 0 else loop.label
        oriented.append(Loop(loop.segments, loop.key, label))
    paths = [MplPath(lp.polyline()) for lp in oriented]
    for h in range(1, len(oriented)):
        probe = oriented[h].segments[0].start
        if not paths[0].contains_point(probe):
            raise DrawingError(f"this loop lies outside the outer loop (through "
                               f"{oriented[0].key[0]}): a drawing is one region, its "
                               f"other loops are holes", oriented[h].key[0])
        for g in range(1, len(oriented)):
            if g != h and paths[g].contains_point(probe):
                raise DrawingError(f"this loop lies inside the hole through "
                                   f"{oriented[g].key[0]}; holes must not be nested",
                                   oriented[h].key[0])
    return Domain(outer=oriented[0], holes=tuple(oriented[1:]), size=size)
