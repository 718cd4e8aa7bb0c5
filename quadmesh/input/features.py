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
  the boundary more than twice as far as across), measured only where the
  line between them runs through the domain.

Only features smaller than :data:`FEATURE_FRACTION` of the coarse spacing
there (the user's field, or the far spacing) make entries: a point entry at
each such sample and a line entry along each sampled edge whose two ends are
such samples, grouped by size into classes :data:`CLASS_RATIO` apart.  The
boundary is sampled at a quarter of the spacing
(:func:`~quadmesh.input.outline.sample_boundary`); distances to the sampled
edges are exact point-segment distances for the pairs of samples a k-d tree
finds within the spacing, so the field is array code throughout.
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
#: of tens of millions of coarse triangles; memory stays bounded).
MAX_SAMPLES = 2_000_000
#: Feature sizes are grouped into classes this far apart (each class one
#: entry of the field at its smallest feature size, never coarser).
CLASS_RATIO = 1.25
#: Features smaller than this share of the coarse spacing there make entries.
#: The triangulation's own refinement meets larger ones: every random quality
#: outline of seeds 0-599 reaches min SJ 0.70 without them, and 22 of the 600
#: have a feature below half the spacing (a polygon hole's short edge).
FEATURE_FRACTION = 0.5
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
    perimeter = sum(s.length for loop in domain.loops for s in loop.segments)
    per = int(np.clip(MAX_SAMPLES * spacing // perimeter, 1, SAMPLES_PER_SPACING))
    bs = sample_boundary(domain, spacing / per)
    lfs = _feature_sizes(domain, bs, spacing, spacing / per)
    start = bs.points[bs.edges[:, 0]]
    end = bs.points[bs.edges[:, 1]]
    local = spacing if field is None else field(bs.points)
    small = lfs < FEATURE_FRACTION * local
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
        entries.append(SizeEntry(size=size, grow=1.0 + slope,
                                 points=bs.points[points],
                                 lines=np.stack([start[lines], end[lines]], axis=1),
                                 key=("domain",)))
    slopes = [slope] * len(entries)
    if field is None:
        return SizeField(size=spacing, entries=tuple(entries), slopes=tuple(slopes))
    return SizeField(size=field.size, entries=field.entries + tuple(entries),
                     slopes=field.slopes + tuple(slopes))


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


def _feature_sizes(domain: Domain, bs, spacing: float, step: float) -> np.ndarray:
    """The feature size (B,) float64 at each boundary sample ``bs.points`` (B, 2)
    (sampled at most ``step`` apart), where it is below ``spacing``."""
    from scipy.spatial import cKDTree

    from .triangulate import inside

    n_b = bs.points.shape[0]
    seg = bs.segment                               # (B,) segment of the edge starting at k
    prev = np.empty(n_b, dtype=np.int64)
    prev[bs.edges[:, 1]] = np.arange(n_b)          # the edge ending at k
    seg_prev = seg[prev]
    length = np.array([s.length for s in bs.segments])
    lfs = np.minimum(length[seg], length[seg_prev])
    # curvature: the turn between the two edges at a point inside one arc or curve
    a, b = bs.points[bs.edges[prev, 0]], bs.points[bs.edges[:, 1]]
    u, w = bs.points - a, b - bs.points
    cross = np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    chords = np.hypot(*u.T) * np.hypot(*w.T) * np.hypot(*(u + w).T)
    curved = (seg == seg_prev) & np.array([s.kind != "line" for s in bs.segments])[seg] \
        & (cross > 1e-12 * chords ** (2 / 3))
    # the radius of the circle through the point and its two neighbours
    lfs[curved] = np.minimum(lfs[curved], chords[curved] / (2.0 * cross[curved]))
    # the gaps: each sample against the edges at its neighbouring samples
    loop_of = np.array([li for li, loop in enumerate(domain.loops) for _ in loop.segments])
    index_in = np.array([k for loop in domain.loops for k in range(len(loop.segments))])
    count_in = np.array([len(loop.segments) for loop in domain.loops])[loop_of]
    radius = spacing + step
    pairs = cKDTree(bs.points).query_pairs(radius, output_type="ndarray")
    if pairs.shape[0] == 0:
        return lfs
    pt = np.concatenate([pairs[:, 0], pairs[:, 0], pairs[:, 1], pairs[:, 1]])
    ed = np.concatenate([pairs[:, 1], prev[pairs[:, 1]], pairs[:, 0], prev[pairs[:, 0]]])
    se = seg[ed]
    far = ~(_near_segment(seg[pt], se, loop_of, index_in, count_in)
            | _near_segment(seg_prev[pt], se, loop_of, index_in, count_in))
    # along its own arc or curve: far enough along the boundary
    own = (seg[pt] == se) & np.array([s.kind != "line" for s in bs.segments])[se]
    p0, p1 = bs.points[bs.edges[ed, 0]], bs.points[bs.edges[ed, 1]]
    x = bs.points[pt]
    ab = p1 - p0
    t = np.clip(((x - p0) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-300), 0.0, 1.0)
    foot = p0 + t[:, None] * ab
    d = np.hypot(*(x - foot).T)
    along = np.abs(bs.t0[pt] - (bs.t0[ed] + t * (bs.t1[ed] - bs.t0[ed]))) * length[se]
    closed = np.array([len(domain.loops[li].segments) == 1 for li in loop_of])[se]
    along = np.where(closed, np.minimum(along, length[se] - along), along)
    far |= own & (along > FOLD_RATIO * d)
    keep = np.flatnonzero(far & (d > 0) & (d < lfs[pt]))
    if keep.size:
        across = inside(bs, 0.5 * (x[keep] + foot[keep]))
        keep = keep[across]
        np.minimum.at(lfs, pt[keep], d[keep])
    return lfs


def _near_segment(s: np.ndarray, t: np.ndarray, loop_of, index_in, count_in) -> np.ndarray:
    """Whether segments ``s`` and ``t`` (K,) are the same or neighbours in
    their loop, (K,) bool."""
    same_loop = loop_of[s] == loop_of[t]
    gap = np.abs(index_in[s] - index_in[t])
    gap = np.minimum(gap, count_in[s] - gap)
    return same_loop & (gap <= 1)
