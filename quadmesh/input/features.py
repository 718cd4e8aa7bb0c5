"""Local sizes from the outline itself: where a coarse triangle of the spacing does not fit.

A boundary edge far shorter than the coarse spacing, a gap narrower than it,
or a circle smaller than it cannot be met by well-shaped coarse triangles of
that spacing: the triangles there keep angles of a few degrees, and the quads
cut from them keep those angles (random ``--kind hard`` outlines: 10 of 100
with no corner below 60 degrees reached only min SJ 0.50-0.70, every one at
such a feature).  :func:`feature_field` measures the outline's *feature size*
along its boundary and returns a coarse size field (:class:`~quadmesh.input.sizes.SizeField`
entries, in coarse spacing units) that grades down to it, so the coarse
triangulation is graded there as if the user had written ``sizes`` entries.

The feature size at a boundary point ``x`` is the smallest of

- the length of the outline segment through ``x`` (a short edge gets one
  coarse edge of its own length);
- the radius of curvature at ``x`` (a circle, an arc or a drawing's curve;
  estimated from the sampled turn);
- the distance from ``x`` to the boundary across the domain: to any segment
  that is neither ``x``'s own segment nor one of its neighbours in the loop
  (those meet ``x``'s segment at a corner, whose angle bounds the quads there
  whatever the size), or to a far part of ``x``'s own arc or curve (along
  the boundary more than twice as far as across), counted only where the
  line between them leaves both ends into the domain (so the two sides of a
  slot cut into the outline are no gap).

Only features smaller than :data:`FEATURE_FRACTION` of the coarse spacing
there (the user's field, or the far spacing; gaps: :data:`GAP_FRACTION`) make entries: a point entry at
each such sample and a line entry along each sampled edge whose two ends are
such samples, grouped by size into classes :data:`CLASS_RATIO` apart.  The
boundary is sampled at a quarter of the spacing
(:func:`~quadmesh.input.outline.sample_boundary`); distances to the sampled
edges are exact point-segment distances to the edges at each sample's
:data:`NEIGHBOURS` nearest samples (a k-d tree, within the distance that can
make an entry), in chunks, so the field is array code in bounded memory.
"""

from __future__ import annotations

import math

import numpy as np

from .outline import Domain, sample_boundary
from .sizes import COARSE_GRADE, DEFAULT_GROW, SizeEntry, SizeField

#: Boundary samples per coarse spacing (the gap distances are exact to the
#: sampled chords; the sample spacing only bounds where a feature's entry
#: starts and ends along the boundary).
SAMPLES_PER_SPACING = 4
#: ... fewer where the boundary would need more samples than this (a domain
#: of tens of millions of coarse triangles), down to one per spacing: as many
#: as the triangulation's own boundary sample.
MAX_SAMPLES = 2_000_000
#: Feature sizes are grouped into classes this far apart (each class one
#: entry of the field at its smallest feature size, never coarser).
CLASS_RATIO = 1.25
#: Features smaller than this share of the coarse spacing there make entries.
#: The triangulation's own refinement meets larger ones well: every random
#: quality outline of seeds 0-599 reaches min SJ 0.70 without entries, though
#: 22 of them have a feature below half the spacing (a polygon hole's short
#: edge), none below a quarter; at half, those 22 changed by -0.037 to +0.028
#: and the bracket drawing at size 4 (fillets of 0.26-0.5 spacings) went from
#: 0.741 to 0.699.
FEATURE_FRACTION = 0.25
#: ... and gaps narrower than this share: a gap of a third of the spacing
#: left a thin coarse triangle across it (hard seed 172: 0.684), while a fillet
#: or slot end of 0.26-0.5 spacings is met as it is.
GAP_FRACTION = 0.5
#: Nearest samples each sample is measured against (within the radius) ...
NEIGHBOURS = 16
#: ... this many samples at a time.
CHUNK = 8192
#: Along its own arc or curve, a point counts as across the domain only when
#: it is more than this many times farther along the boundary than straight.
FOLD_RATIO = 2.0


def feature_field(domain: Domain, spacing: float, divisions: int,
                  field: SizeField | None = None) -> SizeField | None:
    """The coarse size field of ``domain`` at ``spacing`` with the outline's
    features added (see the module doc); ``field``: the coarse field of the
    case's ``sizes`` (or None).  Returns ``field`` unchanged (None if it was)
    where no feature is that small.

    The entries grade as a ``sizes`` entry with the default ``grow`` does at
    ``divisions`` elements per coarse edge (coarse slope
    ``min(divisions * (grow - 1), COARSE_GRADE)``).
    """
    bs, own, gap = _measure(domain, spacing)
    lfs = np.minimum(own, gap)
    start = bs.points[bs.edges[:, 0]]
    end = bs.points[bs.edges[:, 1]]
    local = spacing if field is None else field(bs.points)
    small = (own < FEATURE_FRACTION * local) | (gap < GAP_FRACTION * local)
    if not small.any():
        return field
    # a feature at a point (a short edge's ends) is a point entry; one along
    # the boundary (a narrow gap) also lines, the sampled edges whose both
    # ends are small, at the larger of their ends' sizes (the smaller end
    # has its point)
    both = small[bs.edges[:, 0]] & small[bs.edges[:, 1]]
    edge_lfs = np.maximum(lfs[bs.edges[:, 0]], lfs[bs.edges[:, 1]])
    slope = min(divisions * (DEFAULT_GROW - 1.0), COARSE_GRADE)
    entries = []
    for points, lines in _classes(spacing, lfs, small, edge_lfs, both):
        size = float(np.concatenate([lfs[points], edge_lfs[lines]]).min())
        # (a line's ends are no nearer than the line: not points too)
        points = np.setdiff1d(points, bs.edges[lines].ravel())
        entries.append(SizeEntry(size=size, grow=1.0 + slope,
                                 points=bs.points[points],
                                 lines=np.stack([start[lines], end[lines]], axis=1),
                                 key=("domain",)))
    slopes = [slope] * len(entries)
    if field is None:
        return SizeField(size=spacing, entries=tuple(entries), slopes=tuple(slopes))
    return SizeField(size=field.size, entries=field.entries + tuple(entries),
                     slopes=field.slopes + tuple(slopes))


def largest_spacing(domain: Domain, spacing: float) -> float:
    """The largest coarse spacing, up to ``spacing``, at which no feature of
    ``domain`` makes an entry: every segment and arc at least
    ``FEATURE_FRACTION`` of it, every gap at least ``GAP_FRACTION``."""
    _, own, gap = _measure(domain, spacing)
    return float(min(spacing, own.min() / FEATURE_FRACTION, gap.min() / GAP_FRACTION))


def _measure(domain: Domain, spacing: float):
    """The boundary sampled for a coarse ``spacing`` and each sample's own and
    across-the-domain feature sizes (:func:`_feature_sizes`), gaps looked for
    as far as they can make an entry."""
    perimeter = sum(s.length for loop in domain.loops for s in loop.segments)
    per = int(np.clip(MAX_SAMPLES * spacing // perimeter, 1, SAMPLES_PER_SPACING))
    bs = sample_boundary(domain, spacing / per)
    own, gap = _feature_sizes(domain, bs, GAP_FRACTION * spacing + spacing / per)
    return bs, own, gap


def _classes(spacing: float, lfs: np.ndarray, small: np.ndarray, edge_lfs: np.ndarray,
             both: np.ndarray):
    """``(points, lines)`` index arrays of the samples and sampled edges of each
    class of feature sizes (``CLASS_RATIO`` apart below ``spacing``)."""
    def level(x):
        return np.floor(np.log(spacing / x) / math.log(CLASS_RATIO)).astype(np.int64)

    points, lines = np.flatnonzero(small), np.flatnonzero(both)
    lp, ll = level(lfs[points]), level(edge_lfs[lines])
    for k in np.union1d(lp, ll).tolist():              # a handful of classes
        yield points[lp == k], lines[ll == k]


def _feature_sizes(domain: Domain, bs, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """The feature sizes (B,) float64 at each boundary sample ``bs.points``
    (B, 2): its own (segment length, radius of curvature) and across the
    domain (``inf`` where no gap is below ``radius``, as far as it is looked for)."""
    from scipy.spatial import cKDTree

    n_b = bs.points.shape[0]
    seg = bs.segment                               # (B,) segment of the edge starting at k
    prev = np.empty(n_b, dtype=np.int64)
    prev[bs.edges[:, 1]] = np.arange(n_b)          # the edge ending at k
    seg_prev = seg[prev]
    length = np.array([s.length for s in bs.segments])
    loops = _Loops(domain, bs)
    lfs = np.minimum(length[seg], length[seg_prev])
    # curvature: the turn between the two edges at a point inside one arc or curve
    a, b = bs.points[bs.edges[prev, 0]], bs.points[bs.edges[:, 1]]
    u, w = bs.points - a, b - bs.points
    cross = np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    chords = np.hypot(*u.T) * np.hypot(*w.T) * np.hypot(*(u + w).T)
    curved = (seg == seg_prev) & loops.curved[seg] & (cross > 1e-12 * chords ** (2 / 3))
    # the radius of the circle through the point and its two neighbours
    lfs[curved] = np.minimum(lfs[curved], chords[curved] / (2.0 * cross[curved]))
    gap = np.full(n_b, np.inf)
    # the gaps: each sample against the edges at its nearest samples
    tree = cKDTree(bs.points)
    k = min(NEIGHBOURS, n_b)
    for c0 in range(0, n_b, CHUNK):               # bounded temporaries
        mine = np.arange(c0, min(n_b, c0 + CHUNK))
        _, near = tree.query(bs.points[mine], k=k, distance_upper_bound=radius)
        near = near.reshape(mine.size, k)
        found = near < n_b                          # (missing neighbours are n_b)
        pt = np.repeat(mine[:, None], k, axis=1)[found]
        other = near[found]
        pt, ed = np.concatenate([pt, pt]), np.concatenate([other, prev[other]])
        d, pt = _gaps(bs, loops, prev, length, pt, ed, np.minimum(lfs, gap))
        np.minimum.at(gap, pt, d)
    return lfs, gap


class _Loops:
    """Which segments are the same or neighbours in their loop, and which
    are arcs or curves, by global segment index."""

    def __init__(self, domain: Domain, bs) -> None:
        self.loop = np.array([li for li, loop in enumerate(domain.loops)
                              for _ in loop.segments])
        self.index = np.array([k for loop in domain.loops for k in range(len(loop.segments))])
        self.count = np.array([len(loop.segments) for loop in domain.loops])[self.loop]
        self.curved = np.array([s.kind != "line" for s in bs.segments])

    def near(self, s: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Whether segments ``s`` and ``t`` (K,) are the same or neighbours, (K,) bool."""
        gap = np.abs(self.index[s] - self.index[t])
        return (self.loop[s] == self.loop[t]) & (np.minimum(gap, self.count[s] - gap) <= 1)


def _gaps(bs, loops: _Loops, prev, length, pt, ed, lfs):
    """Distances ``d`` (K,) from samples ``pt`` to sampled edges ``ed`` that
    are across the domain and below the samples' feature sizes so far, and
    those samples (K,)."""
    seg = bs.segment
    se = seg[ed]
    far = ~(loops.near(seg[pt], se) | loops.near(seg[prev[pt]], se))
    # along its own arc or curve: far enough along the boundary
    own = (seg[pt] == se) & loops.curved[se]
    p0, p1 = bs.points[bs.edges[ed, 0]], bs.points[bs.edges[ed, 1]]
    x = bs.points[pt]
    ab = p1 - p0
    t = np.clip(((x - p0) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-300), 0.0, 1.0)
    foot = p0 + t[:, None] * ab
    d = np.hypot(*(x - foot).T)
    along = np.abs(bs.t0[pt] - (bs.t0[ed] + t * (bs.t1[ed] - bs.t0[ed]))) * length[se]
    along = np.where(loops.count[se] == 1, np.minimum(along, length[se] - along), along)
    far |= own & (along > FOLD_RATIO * d)
    keep = np.flatnonzero(far & (d > 0) & (d < lfs[pt]))
    # across the domain: the line between them leaves both ends into the
    # domain (on the left of the boundary, into a corner's angle)
    way = foot[keep] - x[keep]
    tk = t[keep]
    at_end = np.where(tk <= 0.0, bs.edges[ed[keep], 0], bs.edges[ed[keep], 1])
    inner = (tk > 0.0) & (tk < 1.0)
    edge = ab[keep]
    across = _into_domain(bs, prev, pt[keep], way)
    across &= np.where(inner, edge[:, 0] * way[:, 1] - edge[:, 1] * way[:, 0] < 0,
                       _into_domain(bs, prev, at_end, -way))
    keep = keep[across]
    return d[keep], pt[keep]


def _into_domain(bs, prev: np.ndarray, k: np.ndarray, way: np.ndarray) -> np.ndarray:
    """Whether the directions ``way`` (K, 2) from boundary samples ``k`` (K,)
    point into the domain (within the angle between the sample's two edges,
    on their left), (K,) bool."""
    p = bs.points[k]
    u_in = p - bs.points[bs.edges[prev[k], 0]]
    u_out = bs.points[bs.edges[k, 1]] - p

    def left(u):
        return u[:, 0] * way[:, 1] - u[:, 1] * way[:, 0] > 0

    convex = u_in[:, 0] * u_out[:, 1] - u_in[:, 1] * u_out[:, 0] >= 0
    return np.where(convex, left(u_in) & left(u_out), left(u_in) | left(u_out))
