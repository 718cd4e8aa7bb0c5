"""A well-shaped coarse triangulation of an outline, from numpy and scipy alone.

The lattice kernel turns each coarse triangle into quads that are scaled
copies of its shape, and its three quads per six-node triangle meet at a
valence-3 centroid; the best mesh it can make comes from equilateral coarse
triangles whose vertices have six neighbours.  So instead of a general
refinement mesher (Triangle, whose licence forbids commercial use) this
module seeds the interior with the equilateral lattice itself:

1. sample the boundary at the target coarse spacing ``h``
   (:func:`quadmesh.outline.sample_boundary`);
2. put an equilateral lattice of spacing ``h`` over the domain and drop the
   lattice points outside it or nearer the boundary than ``PRUNE * h``;
3. Delaunay-triangulate boundary and lattice points together (scipy's Qhull);
   split every boundary edge the triangulation lacks at its middle (on the
   curve) and repeat until the boundary is conforming;
4. where boundary spacing and lattice do not match, a few rounds of
   Delaunay refinement put a point at the circumcentre of each badly shaped
   or oversized triangle (a boundary edge whose diametral circle would hold
   it is split instead), then a few rounds of Laplacian smoothing of the
   points near the boundary, each followed by a fresh Delaunay
   triangulation.  A refinement round without a boundary split puts its
   points into the present triangulation (their cavities re-triangulated,
   :func:`_delaunay_with`) and looks only at the triangles the last round
   made: a graded mesh's refinement takes 30-50 rounds of a few points
   each, a wave that crosses the graded zone one layer a round;
5. drop the triangles outside the domain;
6. flip edges at boundary vertices that carry too many triangles for their
   angle (each triangle there becomes a quad corner sharing that angle) and
   relax the band again with the connectivity fixed; repair what is left by
   short flip chains (:func:`_repair_valence`); an interior vertex with
   seven triangles beside a boundary point whose triangles take 80 degrees
   or more each (one of a small circle's points in two) is split in two, the
   boundary point gaining a triangle (:func:`_split_crowded`); a boundary
   point whose score is still below ``REPAIR_SCORE`` (a straight point in
   four triangles beside settled neighbours: the boundary there has one
   point fewer than the row inside it) gets a new boundary point beside it
   that takes part of its fan (:func:`_split_boundary_fans`);
7. lift the angles those flips traded away: the vertices of triangles below
   ``LIFT_ANGLE`` move to their star's best smallest angle, and an edge of a
   triangle still below ``MIN_ANGLE`` is flipped where that raises it
   (:func:`_lift_angles`, :func:`_flip_for_angles`): no angle ends below 30
   degrees except beside an input corner sharper than ``APEX_ANGLE``, whose
   own angle bounds its triangles.  Where an angle is still below
   ``MIN_ANGLE`` after that, boundary points inside a line or arc slide
   along it too (a short boundary edge beside a vertex in seven triangles).

A seeded corner whose edges refinement splits gets its guard refitted to
the new corner triangle (:meth:`_Band._reguard`), so refinement reaches the
gap between the old chord and the new.

Convex corners of 40-100 degrees get one triangle each: a fixed seed point
over the corner's two neighbours, with the lattice cleared around it and
circles that refinement and smoothing keep clear (:func:`_corner_seeds`);
a corner neighbour still overloaded loses its nearest band point
(:meth:`_Band.unload`).

Every step is array code over all points or triangles, with loops over
rounds (a handful).  The repair searches the flip chains of all the defects
the flips leave at once (at most ``REPAIR_DEPTH`` = 3 flips a chain, on
copies of each defect's region, one depth at a time), in at most
``REPAIR_ROUNDS`` = 3 rounds of up to ``REPAIR_BATCHES`` batches (chains
that would read what an earlier defect's chain changed wait for the next
batch): 0.03-0.23 s for the 16-64 defects of a graded mesh of 1M quads on
the five bench domains, where the former Python search over defects took
0.29-1.54 s.  Deep inside, the lattice is kept as it is: valence 6, every
angle 60 degrees.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .outline import BoundarySample, Domain, sample_boundary

#: Lattice points nearer the boundary than this many local spacings are dropped.
PRUNE = 0.6
#: Triangles with an angle below this (degrees) are refined.
MIN_ANGLE = 30.0
#: Rounds of boundary recovery, refinement and smoothing.
RECOVERY_ROUNDS = 30
REFINE_ROUNDS = 25
#: ... with a size field (the graded part starts from its boundary points).
GRADED_REFINE_ROUNDS = 80
SMOOTH_ROUNDS = 6
#: Smoothing steps between two re-triangulations (connectivity kept between).
SMOOTH_STEPS = 3
#: Rounds of corner flips, each followed by smoothing on the flipped mesh.
FLIP_ROUNDS = 3
#: Smallest angle (degrees) a flip may create; the smoothing after it repairs.
FLIP_MIN_ANGLE = 20.0
#: Smallest angle (degrees) a flip that only hands a vertex's surplus on may create.
HANDOVER_MIN_ANGLE = 22.0
#: Convex corners with an angle (degrees) in this range get a single triangle
#: (from 40: a 44-degree corner's shell triangles left quads at 42 degrees,
#: hard seed 170; of the 19 of hard seeds 0-199 with a corner of 40-45, none
#: fell below its target).
CORNER_MIN_ANGLE = 40.0
CORNER_MAX_ANGLE = 100.0
#: Slack (radians) on those limits: a 100-degree corner computed from its
#: points' coordinates comes out a few ulps either side.
CORNER_ANGLE_TOL = 1e-9
#: Lattice points nearer a corner seed than this many corner chords are dropped.
CORNER_CLEAR = 0.6
#: No point is added or moved within this many circumradii of a corner triangle.
GUARD = 1.15
#: Vertices whose corner score (sin of angle per triangle) is below this are
#: repaired by chains of at most REPAIR_DEPTH flips, in up to REPAIR_ROUNDS rounds.
REPAIR_SCORE = math.sin(math.radians(50.0))
REPAIR_DEPTH = 3
REPAIR_ROUNDS = 3
#: Batches of chains in one repair: defects whose regions overlap an earlier
#: defect's chain are searched again after it.
REPAIR_BATCHES = 8
#: Smallest angle (degrees) a repair flip may create (the relaxing repairs it;
#: at 8 a straight-edge point three spacings from a corner kept four triangles,
#: its one flip inwards making 7.9 degrees).
REPAIR_MIN_ANGLE = 6.0
#: ... and the smallest angle (degrees) the mesh may keep after that relaxing
#: (the last pass lifts it again) ...
REPAIR_KEEP_ANGLE = 15.0
#: ... or this, where the round lifts a vertex scoring below CROWDED_SCORE (an
#: interior vertex in nine triangles, 40 degrees a quad: a graded part's
#: Delaunay refinement leaves a few; hard outline seeds 18, 170 and 197 kept
#: one each at 15, their quads at 0.643).
REPAIR_CROWDED_KEEP_ANGLE = 8.0
CROWDED_SCORE = math.sin(math.radians(44.0))
#: The last pass moves the vertices of triangles with an angle below this
#: (degrees) to raise their star's smallest angle (:func:`_lift_angles`):
#: MIN_ANGLE is the bound it must reach; a little above it, the lattice
#: kernel's quads at n = 2 (three per coarse triangle) follow the shapes
#: closely enough to gain (random quality outlines: seeds 159, 260, 269 from
#: 0.62-0.69 at 30 to 0.70-0.71; at 40 the true annulus's Poisson error
#: converged more slowly, 1.63 for 1.7, the lattice's regularity lost), in
#: this many rounds.
LIFT_ANGLE = 35.0
LIFT_ROUNDS = 20
#: ... alternating with flips of their edges (:func:`_flip_for_angles`).
LIFT_FLIP_ROUNDS = 3
#: Fractions of the way to a neighbour that a boundary point sliding along
#: its line or arc tries, where an angle is still below MIN_ANGLE after that.
SLIDE_STEPS = (0.3, 0.25, 0.2, 0.16, 0.12, 0.09, 0.06, 0.04, 0.03, 0.02, 0.01, 0.005, 0.0025)
#: An interior vertex with this many triangles or more beside a boundary
#: point whose triangles each take this many degrees or more of its angle
#: is split in two (:func:`_split_crowded`).
SPLIT_VALENCE = 7
SPLIT_ANGLE = 80.0
#: Rounds of new boundary points beside boundary points whose score stays
#: below REPAIR_SCORE (:func:`_split_boundary_fans`), and the smallest angle
#: (degrees) their new triangles may have before the relaxing.
FAN_ROUNDS = 3
FAN_MIN_ANGLE = 15.0
#: ... and the most triangles a neighbour may get from the last, trial round.
FAN_LOOSE_VALENCE = 8
#: Rounds of dropping a band point beside an overloaded boundary point.
UNLOAD_ROUNDS = 2
#: Points within this many spacings of the boundary are smoothed.
SMOOTH_BAND = 3.0
#: A level of :func:`_graded_points` (spacing ``s``) is used where the field
#: is below ``2 * GRADED_LEVEL * s``.
GRADED_LEVEL = 0.75
#: Close-point checks query each point's own radius when the radii differ
#: by more than this factor (graded refinement).
GRADED_SPREAD = 4.0
#: Two outline segments meeting at less than this angle (degrees, on either
#: side: a sharp corner, or the tip of a sliver hole) form an *apex*.  Edges
#: at an apex are split at power-of-two distances from it (concentric shells,
#: so both segments get vertices at the same radii and the splitting of one
#: stops encroaching the other), and the thin triangles between its two
#: segments are not refined for their angles: Ruppert's refinement does not
#: end at small input angles without this protection (Shewchuk, "Mesh
#: generation for domains with small angles", 2000).
APEX_ANGLE = 60.0
#: Bounds that make every triangulation end: no boundary edge shorter than
#: this fraction of the domain's extent (double-precision Delaunay tests fail
#: well before 1e-8) ...
MIN_EDGE = 1e-6
#: ... at most this many times the first band's points (plus MIN_POINTS) in
#: one Delaunay triangulation, and at most WORK times them (plus MIN_WORK) in
#: all of them together.  Normal outlines use a few percent of each.
MAX_POINTS = 20
MIN_POINTS = 50_000
WORK = 400
MIN_WORK = 2_000_000


class TriangulationError(ValueError):
    """The coarse triangulation cannot be made within its bounds; ``key`` is
    the case key of the outline segment where it failed."""

    def __init__(self, message: str, key: tuple = ("domain",)) -> None:
        super().__init__(message)
        self.key = key


@dataclass(frozen=True, eq=False)
class CoarseMesh:
    """A triangulation of a domain whose first points are its boundary points.

    Attributes
    ----------
    points : (V, 2) float64
        ``points[:B]`` are ``boundary.points`` (same order), the rest interior.
    triangles : (T, 3) int64
        Counter-clockwise vertex indices.
    boundary : BoundarySample
        Boundary edges with the outline segment and curve parameters of each.
    """

    points: np.ndarray
    triangles: np.ndarray
    boundary: BoundarySample

    def min_angles(self) -> np.ndarray:
        """Smallest angle (degrees) of each triangle, (T,) float64."""
        return np.degrees(_angles(self.points, self.triangles).min(axis=1))


def triangulate(domain: Domain, spacing: float, field=None) -> CoarseMesh:
    """Triangulate ``domain`` with edges of about ``spacing``; see the module doc.

    With a ``field`` (:class:`quadmesh.sizes.SizeField`, the coarse one:
    ``field.size == spacing``) the edges follow it instead: the boundary is
    sampled by it, the lattice is kept only where the field is ``spacing``
    (farther than ``PRUNE`` spacings from where it is smaller), and the
    graded part is made by the Delaunay refinement, whose size bound is the
    field; that part is all band (never core).

    Only a band along the boundary is ever re-triangulated: lattice points
    deeper than ``SMOOTH_BAND + 2`` spacings (the *core*) never move, and their
    triangles are the lattice's own, written down directly.  The band's
    Delaunay triangulation includes two more spacings of core points as
    context, so every band triangle it keeps is one the Delaunay triangulation
    of all points would have too.
    """
    h = spacing
    bs = sample_boundary(domain, h, field)
    grid, pts = _lattice(bs, h)                 # grid: (rows, cols) lattice ids or -1
    dist, local = boundary_distance(bs, pts)
    keep = dist > PRUNE * local
    depth = dist                    # how far inside the uniform lattice's part
    if field is not None:
        depth = np.minimum(dist, field.reach(pts))
    seeds, clear, guard, corners = _corner_seeds(bs, pts)
    keep &= ~clear
    band_w = SMOOTH_BAND * h
    core = keep & (depth >= band_w + 2 * h)
    context = core & (depth < band_w + 4 * h)
    noncore = keep & ~core
    # the core keeps its lattice ids; the band is a sub-problem
    core_ids = np.full(pts.shape[0], -1, dtype=np.int64)
    core_ids[core] = np.arange(int(core.sum()))
    core_xy = pts[core]
    ctx_xy = pts[context]
    ctx_core = core_ids[context]
    band = np.concatenate([pts[noncore], seeds])
    movable = np.concatenate([depth[noncore] < band_w, np.zeros(seeds.shape[0], dtype=bool)])
    if field is not None:
        fine = _graded_points(bs, field, h)
        d_fine, local_fine = boundary_distance(bs, fine)
        fine = fine[(d_fine > PRUNE * local_fine) & ~_guarded(guard, fine)
                    & ~_near_corner_seeds(seeds, guard, fine)]
        band = np.concatenate([band, fine])
        movable = np.concatenate([movable, np.ones(fine.shape[0], dtype=bool)])
    sub = _Band(bs, band, movable, ctx_xy, guard, corners, field, spacing=h)
    sub.conform()
    if field is not None:
        sub.smooth(h)       # even out the graded points' level steps first
    sub.refine(h)
    sub.smooth(h)
    sub.unload()
    if field is not None:
        sub.refine(h)       # what the smoothing's re-triangulation left below 30 degrees
    bs, band, guard = sub.bs, sub.band, sub.guard
    n_b, n_band = bs.points.shape[0], band.shape[0]
    # band triangles: those touching a boundary or band point
    tri = sub.tri
    ctx_start = n_b + n_band
    in_band = (tri < ctx_start).any(axis=1)
    tri = tri[in_band]
    offset = n_b + n_band
    ctx_map = np.concatenate([ctx_core, [0]])     # [0]: a safe index when empty
    remap = np.where(tri >= ctx_start, ctx_map[np.maximum(tri - ctx_start, 0)] + offset,
                     tri)
    lattice_tri = _lattice_triangles(grid, core_ids) + offset
    points = np.concatenate([bs.points, band, core_xy])
    tri = np.concatenate([remap, lattice_tri])
    movable = np.zeros(points.shape[0], dtype=bool)
    movable[n_b:n_b + n_band] = sub.movable
    turn = _tangent_turn(bs)
    # a graded part is Delaunay refinement's, not the lattice: its interior
    # vertices may carry 8 or more triangles, which the flips spread too
    also = None if field is None else movable
    for _ in range(FLIP_ROUNDS):
        tri = _flip_for_corners(points, tri, n_b, turn, also=also,
                                min_angle=FLIP_MIN_ANGLE if field is None else MIN_ANGLE)
        points = _relax(points, tri, movable, guard)
    theta = _interior_angles(bs)[0]
    # a boundary point with too few triangles beside an interior vertex with
    # too many: split that vertex (a point inserted, which moves cannot do;
    # not in a graded part, where the bench domains lost up to 0.002 by it).
    # The split's eighth triangle at the opposite vertex is the repair's to
    # spread: where it cannot, the mesh without the splits is kept
    band_pts = np.zeros(points.shape[0], dtype=bool)
    band_pts[n_b:n_b + n_band] = field is None
    n_old = points.shape[0]
    split_pts, split_tri, split_mov = _split_crowded_repaired(
        points, tri, movable, band_pts & movable, guard, theta)
    tri, points = _repair(points, tri, movable, guard, theta)
    if split_pts.shape[0] > n_old:              # (each split adds a point)
        if _worst_score(split_pts, split_tri, theta) >= _worst_score(points, tri, theta) - 1e-12:
            points, tri, movable = split_pts, split_tri, split_mov
    # a boundary point still below REPAIR_SCORE (a straight point in four
    # triangles beside settled neighbours) gets a new boundary point beside
    # it, which takes part of its fan (every interior index moves up)
    points, tri, bs, movable = _split_boundary_fans(
        points, tri, bs, movable, guard, crowd=band_pts)
    added = bs.points.shape[0] - n_b
    if added:
        n_b += added
        n_old += added
        theta = _interior_angles(bs)[0]
    # what the flips and the repair left below MIN_ANGLE: moved (any band
    # point now, the corner seeds too, and into the guard circles: they keep
    # the corners' triangles Delaunay, and the connectivity is final now),
    # else flipped
    angle = _vertex_angles(theta, points.shape[0])
    free = np.zeros(points.shape[0], dtype=bool)
    free[n_b:n_b + n_band] = True
    free[n_old:] = True
    # (on the triangles within two rings of those below LIFT_ANGLE only, a
    # few percent of them: a vertex moves or flips only if its whole star is
    # in there)
    n = points.shape[0]
    near = np.zeros(n, dtype=bool)
    near[tri[np.degrees(_angles(points, tri).min(axis=1)) < LIFT_ANGLE].ravel()] = True
    near[tri[near[tri].any(axis=1)].ravel()] = True
    region = np.flatnonzero(near[tri].any(axis=1))
    local = tri[region]
    whole = np.bincount(local.ravel(), minlength=n) == np.bincount(tri.ravel(), minlength=n)
    free &= whole
    for _ in range(LIFT_FLIP_ROUNDS):
        points = _lift_angles(points, local, free)
        local, flipped = _flip_for_angles(points, local, angle, whole)
        if not flipped:
            break
    else:
        points = _lift_angles(points, local, free)
    # what is still below MIN_ANGLE is held by boundary points (a short
    # boundary edge beside a long one, a graded boundary's split): those
    # inside a line or arc slide along it, with the interior moving too
    if np.degrees(_angles(points, local).min(initial=180.0)) < MIN_ANGLE:
        slide = np.zeros(n, dtype=bool)
        slide[:n_b] = _slidable(bs)
        points, bs = _lift_angles(points, local, free | (slide & whole),
                                  target=MIN_ANGLE, slide=bs)
    tri = tri.copy()
    tri[region] = local
    return CoarseMesh(points=points, triangles=tri, boundary=bs)


def _repair(points, tri, movable, guard, theta):
    """Rounds of :func:`_repair_valence`, each relaxed; returns the
    triangles and the points."""
    low = None                          # the mesh's smallest angle, once asked for
    score = _worst_score(points, tri, theta)
    for _ in range(REPAIR_ROUNDS):
        new_tri, fixed = _repair_valence(points, tri, theta)
        if not fixed:
            break
        new_points = _relax(points, new_tri, movable, guard)
        # a repair flip may go down to REPAIR_MIN_ANGLE for the relaxing to
        # mend; a round whose relaxed mesh is still worse than REPAIR_KEEP_ANGLE
        # (and than before) is not taken: between fixed points nothing mends
        if low is None:
            low = np.degrees(_angles(points, tri).min())
        worst = np.degrees(_angles(new_points, new_tri).min())
        new_score = _worst_score(new_points, new_tri, theta)
        keep = REPAIR_CROWDED_KEEP_ANGLE if score < CROWDED_SCORE < new_score \
            else REPAIR_KEEP_ANGLE
        if worst < min(keep, low):
            break
        tri, points, low, score = new_tri, new_points, worst, new_score
    return tri, points


def _split_crowded_repaired(points, tri, movable, free, guard, theta):
    """:func:`_split_crowded` of the ``free`` (V,) bool vertices, then the
    two halves of each split vertex relaxed (the rest is settled) and the
    :func:`_repair`: the points (V + S, 2), the triangles and the movable
    flags (V + S,) (True for the new halves); the inputs as they are where
    nothing is split."""
    n = points.shape[0]
    split_pts, split_tri, split = _split_crowded(points, tri, free, theta)
    if split.size == 0:
        return points, tri, movable
    split_mov = np.concatenate([movable, np.ones(split_pts.shape[0] - n, dtype=bool)])
    halves = np.zeros(split_pts.shape[0], dtype=bool)
    halves[split] = True
    halves[n:] = True
    split_pts = _relax(split_pts, split_tri, halves, guard)
    split_tri, split_pts = _repair(split_pts, split_tri, split_mov, guard, theta)
    return split_pts, split_tri, split_mov


def _worst_score(points, tri, theta) -> float:
    """The smallest corner score (:func:`_corner_scores`) of any vertex."""
    k = np.bincount(tri.ravel(), minlength=points.shape[0])
    return float(_corner_scores(_vertex_angles(theta, points.shape[0]), k).min())


# --------------------------------------------------------------------------
# seeding


def _lattice(bs: BoundarySample, h: float):
    """Equilateral lattice points inside the domain.

    Returns ``grid`` (R, C) int64, the index into ``points`` of lattice node
    (row, column) or -1 outside, and ``points`` (K, 2).  Odd rows are shifted
    by half a spacing.
    """
    x, y = _lattice_xy(bs, h)
    pts = np.stack([x.ravel(), y.ravel()], axis=1)
    ok = inside(bs, pts)
    grid = np.full(pts.shape[0], -1, dtype=np.int64)
    grid[ok] = np.arange(int(ok.sum()))
    return grid.reshape(x.shape), pts[ok]


def _lattice_xy(bs: BoundarySample, h: float) -> tuple[np.ndarray, np.ndarray]:
    """The lattice of :func:`_lattice` over the domain's box, inside or not:
    x and y (R, C) float64."""
    lo = bs.points.min(axis=0)
    hi = bs.points.max(axis=0)
    dy = h * math.sqrt(3) / 2
    rows = np.arange(int(math.ceil((hi[1] - lo[1]) / dy)) + 1)
    cols = np.arange(int(math.ceil((hi[0] - lo[0]) / h)) + 2)
    # Centre the lattice on the box so symmetric domains get symmetric seeds.
    y0 = lo[1] + 0.5 * ((hi[1] - lo[1]) - rows[-1] * dy)
    x0 = lo[0] + 0.5 * ((hi[0] - lo[0]) - (cols[-1] - 0.5) * h)
    x = x0 + cols[None, :] * h + (rows[:, None] % 2) * (0.5 * h)
    y = np.broadcast_to((y0 + rows * dy)[:, None], x.shape)
    return x, y


def _graded_points(bs: BoundarySample, field, h: float) -> np.ndarray:
    """Points (K, 2) that refine the lattice where ``field`` is below ``h``.

    The equilateral lattice of spacing ``h / 2`` holds the one of spacing
    ``h`` (the new points are its edges' midpoints), and so on down: level
    ``L`` adds the midpoints of level ``L - 1``'s edges, spacing
    ``s = h / 2**L``, wherever the field is below ``GRADED_LEVEL * 2 s``, so
    the spacing is within ``(0.67, 1.33]`` of the field everywhere (a
    factor-2 step between levels, which the refinement and smoothing even
    out).  Each level looks only at the points whose field value can reach
    its threshold (the field's slope bounds how fast it changes), so the
    work follows the output.  Points outside the domain are dropped; the
    caller prunes those near the boundary.
    """
    x, y = _lattice_xy(bs, h)
    parents = np.stack([x.ravel(), y.ravel()], axis=1)
    slope = max(list(field.slopes) + [0.0])
    turns = np.array([[1.0, 0.0], [0.5, 0.5 * math.sqrt(3)], [-0.5, 0.5 * math.sqrt(3)]])
    found = []
    s = h                                       # the parents' spacing
    for _ in range(60):                         # (levels: log2 of the size range)
        hp = field(parents)
        active = hp < (GRADED_LEVEL + 0.5 * slope) * s
        if not active.any():
            break
        p = parents[active]
        mids = (p[:, None, :] + 0.5 * s * turns[None]).reshape(-1, 2)
        new = mids[field(mids) < GRADED_LEVEL * s]
        found.append(new)
        parents = np.concatenate([p, mids])
        s *= 0.5
    if not found:
        return np.zeros((0, 2))
    pts = np.concatenate(found)
    return pts[inside(bs, pts)]


def _interior_angles(bs: BoundarySample) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The domain's angle (B,) at each boundary point between the curve's
    tangents (radians), and each point's successor and predecessor (B,)
    along its loop."""
    p = bs.points
    nxt = np.empty(p.shape[0], dtype=np.int64)
    prev = np.empty(p.shape[0], dtype=np.int64)
    nxt[bs.edges[:, 0]] = bs.edges[:, 1]
    prev[bs.edges[:, 1]] = bs.edges[:, 0]
    u, w = p[nxt] - p, p[prev] - p
    # the domain is on the left: from the next edge round to the previous one
    chord = np.mod(np.arctan2(w[:, 1], w[:, 0]) - np.arctan2(u[:, 1], u[:, 0]), 2 * np.pi)
    return chord + _tangent_turn(bs), nxt, prev


def _corner_seeds(bs: BoundarySample, pts: np.ndarray):
    """Fixed interior points that make each convex corner a single triangle.

    A corner whose angle is at most ``CORNER_MAX_ANGLE`` should carry one
    coarse triangle, the one spanned by its two boundary neighbours ``b1``,
    ``b2``: with two, its quads share the corner angle (45 degrees at a right
    angle).  The lattice knows nothing of the corner, and its point nearest
    the corner often sits inside that triangle's circumcircle, so Delaunay
    splits the corner.  Here the lattice points near the corner are cleared
    and one point is put at the apex of the equilateral triangle on
    ``b1 b2`` (away from the corner): the corner triangle is then Delaunay,
    and ``b1``, ``b2`` keep about 60 degrees per triangle beside it.

    Where the corner has room (its own sides are the boundary nearest the
    seed) the *flank* triangles, each neighbour's next boundary edge with the
    seed, are guarded too: otherwise refinement puts a point in one (or splits
    that edge) and the neighbour ends with four triangles on a straight line.

    Returns the seed points (S, 2), which of ``pts`` (K, 2) to drop, the
    guard: the corner and flank triangles' circumcircles (centres (G, 2),
    radii (G,), and each circle's corner (G,) int64, an index into the
    corners), where refinement and smoothing must not put a point later,
    and the seeded corners' boundary indices (S,).
    """
    theta, nxt, prev = _interior_angles(bs)
    c = np.flatnonzero((theta >= np.radians(CORNER_MIN_ANGLE) - CORNER_ANGLE_TOL)
                       & (theta <= np.radians(CORNER_MAX_ANGLE) + CORNER_ANGLE_TOL))
    clear = np.zeros(pts.shape[0], dtype=bool)
    if c.size == 0:
        return (np.zeros((0, 2)), clear,
                (np.zeros((0, 2)), np.zeros(0), np.zeros(0, dtype=np.int64)), c)
    p, b1, b2 = bs.points[c], bs.points[nxt[c]], bs.points[prev[c]]
    mid = 0.5 * (b1 + b2)
    chord = np.hypot(*(b1 - b2).T)
    out = mid - p
    out /= np.maximum(np.hypot(*out.T), 1e-300)[:, None]
    seed = mid + (0.5 * math.sqrt(3) * chord)[:, None] * out
    dist, _ = boundary_distance(bs, seed)
    # not where the seed would crowd another boundary (a thin part, a hole)
    ok = inside(bs, seed) & (dist > 0.6 * chord)
    seed, mid, chord, c, dist = seed[ok], mid[ok], chord[ok], c[ok], dist[ok]
    # nor where two corners' seeds would crowd each other (a short edge
    # between two corners)
    ok = _drop_later_of_close(seed, chord, np.maximum)
    seed, mid, chord, c, dist = seed[ok], mid[ok], chord[ok], c[ok], dist[ok]
    # the flanks: each neighbour's next triangle, over its next boundary
    # point and the seed, so that it keeps three triangles in all -- where
    # the corner has room, i.e. its own sides are the boundary nearest the seed
    own = np.minimum(_line_distance(seed, bs.points[c], bs.points[nxt[c]]),
                     _line_distance(seed, bs.points[c], bs.points[prev[c]]))
    room = dist >= (1 - 1e-6) * own
    b1, b2 = nxt[c[room]], prev[c[room]]
    flanks = np.concatenate([np.stack([b1, nxt[b1]], 1), np.stack([prev[b2], b2], 1)])
    s2 = np.concatenate([seed[room]] * 2)
    f_centre, f_radius = _circumcentres(np.concatenate([bs.points, s2]), np.concatenate(
        [flanks, bs.points.shape[0] + np.arange(s2.shape[0])[:, None]], axis=1))
    # (the third array: each circle's corner, by index into the seeded corners)
    room_at = np.flatnonzero(room)
    guard = (np.concatenate([mid, f_centre]), np.concatenate([0.5 * chord, f_radius]),
             np.concatenate([np.arange(c.size), room_at, room_at]))
    if seed.shape[0] and pts.shape[0]:
        from scipy.spatial import cKDTree

        tree = cKDTree(pts)
        for centre, radius in ((seed, CORNER_CLEAR * chord), (mid, 0.6 * chord)):
            for near in tree.query_ball_point(centre, radius):     # one per corner
                clear[near] = True
    return seed, clear, guard, c


def _near_corner_seeds(seeds: np.ndarray, guard, x: np.ndarray) -> np.ndarray:
    """Which points of ``x`` (K, 2) :func:`_corner_seeds` would have cleared
    had they been lattice points, (K,) bool (the first ``S`` guard circles
    are the corner triangles': their chords' midpoints and half-chords)."""
    out = np.zeros(x.shape[0], dtype=bool)
    s = seeds.shape[0]
    if s == 0 or x.shape[0] == 0:
        return out
    from scipy.spatial import cKDTree

    tree = cKDTree(x)
    chord = 2 * guard[1][:s]
    for centre, radius in ((seeds, CORNER_CLEAR * chord), (guard[0][:s], 0.6 * chord)):
        for near in tree.query_ball_point(centre, radius):     # one per corner
            out[near] = True
    return out


def _drop_later_of_close(x: np.ndarray, size: np.ndarray, combine) -> np.ndarray:
    """Which points of ``x`` (K, 2) to keep, (K,) bool: of each pair ``i < j``
    nearer than ``combine(size[i], size[j])`` (``size`` (K,); ``combine``
    ``np.minimum`` or ``np.maximum``) the later, ``j``, goes."""
    keep = np.ones(x.shape[0], dtype=bool)
    if x.shape[0] > 1:
        from scipy.spatial import cKDTree

        tree = cKDTree(x)
        if float(size.max()) <= GRADED_SPREAD * float(size.min()):
            pairs = tree.query_pairs(r=float(size.max()), output_type="ndarray")
        else:
            # graded sizes: each point's own radius (one radius for all would
            # pair every fine point with all its neighbours out to the largest)
            near = tree.query_ball_point(x, size, return_sorted=False)
            count = np.fromiter((len(a) for a in near), dtype=np.int64, count=x.shape[0])
            other = np.fromiter((j for a in near for j in a), dtype=np.int64,
                                count=int(count.sum()))
            pairs = np.stack([np.repeat(np.arange(x.shape[0]), count), other], axis=1)
            pairs = pairs[pairs[:, 0] != pairs[:, 1]]
        i, j = pairs.min(axis=1), pairs.max(axis=1)
        keep[j[np.hypot(*(x[i] - x[j]).T) < combine(size[i], size[j])]] = False
    return keep


def _line_distance(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance (K,) from each point ``x`` (K, 2) to the line through ``a``, ``b`` (K, 2)."""
    ab = b - a
    cross = ab[:, 0] * (x - a)[:, 1] - ab[:, 1] * (x - a)[:, 0]
    return np.abs(cross) / np.maximum(np.hypot(*ab.T), 1e-300)


def _guarded(guard: tuple[np.ndarray, np.ndarray], x: np.ndarray) -> np.ndarray:
    """Whether each point (K, 2) lies in a guarded corner circle, (K,) bool."""
    hold, _ = _circles_holding(guard[0], GUARD * guard[1], x, 4)
    return hold.any(axis=1)


def _circles_holding(centre: np.ndarray, radius: np.ndarray, x: np.ndarray,
                     k: int) -> tuple[np.ndarray, np.ndarray]:
    """Which of its ``k`` nearest circles (centres (C, 2), radii (C,)) strictly
    hold each point of ``x`` (K, 2).

    Returns ``hold`` (K, min(k, C)) bool, column j for the j-th nearest
    centre, and ``near`` (K, min(k, C)) int64, that centre's index.
    """
    k = min(k, centre.shape[0])
    if k == 0 or x.shape[0] == 0:
        return np.zeros((x.shape[0], k), dtype=bool), np.zeros((x.shape[0], k), dtype=np.int64)
    from scipy.spatial import cKDTree

    d, near = cKDTree(centre).query(x, k=k)
    d, near = d.reshape(x.shape[0], k), near.reshape(x.shape[0], k)
    return d < radius[near], near


def _lattice_triangles(grid: np.ndarray, ids: np.ndarray) -> np.ndarray:
    """Counter-clockwise lattice triangles (T, 3) whose corners all have ids >= 0.

    ``grid`` maps (row, col) to a lattice point, ``ids`` a lattice point to
    its output index (-1: not a core point).
    """
    if ids.size == 0:
        return np.zeros((0, 3), dtype=np.int64)
    g = np.where(grid >= 0, ids[np.maximum(grid, 0)], -1)
    r0, r1 = g[:-1], g[1:]
    even = (np.arange(g.shape[0] - 1) % 2 == 0)[:, None]
    a, b = r0[:, :-1], r0[:, 1:]               # (i, j), (i, j+1)
    c0, c1 = r1[:, :-1], r1[:, 1:]             # (i+1, j), (i+1, j+1)
    # even row i: row i+1 is shifted right, (i+1, j) sits over the gap j..j+1
    up = np.where(even[..., None], np.stack([a, b, c0], -1), np.stack([a, b, c1], -1))
    down = np.where(even[..., None], np.stack([b, c1, c0], -1), np.stack([a, c1, c0], -1))
    tri = np.concatenate([up.reshape(-1, 3), down.reshape(-1, 3)])
    return tri[(tri >= 0).all(axis=1)]


def inside(bs: BoundarySample, pts: np.ndarray) -> np.ndarray:
    """Whether each point (K, 2) is inside the sampled domain, (K,) bool.

    The even-odd rule over all loops at once (holes lie inside the outer loop
    and apart, so an odd number of boundary crossings to the right means
    inside).
    """
    return _even_odd(bs.points[bs.edges[:, 0]], bs.points[bs.edges[:, 1]], pts)


def _even_odd(a: np.ndarray, b: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Whether each point (K, 2) is enclosed by the closed loops of edges
    ``a`` -> ``b`` (E, 2) by the even-odd rule, (K,) bool.

    Edges are bucketed into horizontal strips, so each point is tested only
    against the few edges of its strip.
    """
    if pts.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    lo_y = np.minimum(a[:, 1], b[:, 1])
    hi_y = np.maximum(a[:, 1], b[:, 1])
    y0 = float(lo_y.min())
    height = float(np.median(np.abs(b - a).max(axis=1))) or 1.0
    strips = max(1, int(math.ceil((float(hi_y.max()) - y0) / height)) + 1)
    s0 = np.clip(((lo_y - y0) / height).astype(np.int64), 0, strips - 1)
    s1 = np.clip(((hi_y - y0) / height).astype(np.int64), 0, strips - 1)
    span = s1 - s0 + 1
    edge = np.repeat(np.arange(span.size), span)
    strip = s0[edge] + np.arange(edge.size) - np.repeat(np.cumsum(span) - span, span)
    order = np.argsort(strip, kind="stable")
    edge, strip = edge[order], strip[order]
    start = np.searchsorted(strip, np.arange(strips + 1))
    ps = np.clip(((pts[:, 1] - y0) / height).astype(np.int64), 0, strips - 1)
    count = start[ps + 1] - start[ps]
    result = np.zeros(pts.shape[0], dtype=bool)
    for c0 in range(0, pts.shape[0], 1 << 18):      # bounded temporaries
        sl = slice(c0, min(pts.shape[0], c0 + (1 << 18)))
        cnt = count[sl]
        who = np.repeat(np.arange(sl.start, sl.stop), cnt)
        first = np.repeat(start[ps[sl]], cnt)
        k = edge[first + np.arange(who.size) - np.repeat(np.cumsum(cnt) - cnt, cnt)]
        px, py = pts[who, 0], pts[who, 1]
        ay, by = a[k, 1], b[k, 1]
        straddle = (ay > py) != (by > py)
        t = (py - ay) / np.where(straddle, by - ay, 1.0)
        x = a[k, 0] + t * (b[k, 0] - a[k, 0])
        hit = straddle & (x > px)
        result[sl] = np.bincount(who[hit] - sl.start, minlength=sl.stop - sl.start) % 2 == 1
    return result


def _loop_polygon(bs: BoundarySample, li: int) -> np.ndarray:
    """The sampled loop as an ordered polygon (K, 2).

    Segments are numbered in loop order and each edge knows where it starts
    along its segment, so sorting by (segment, t0) walks the loop.
    """
    sel = np.flatnonzero(bs.loop == li)
    order = sel[np.lexsort((bs.t0[sel], bs.segment[sel]))]
    return bs.points[bs.edges[order, 0]]


def boundary_distance(bs: BoundarySample, pts: np.ndarray, k: int = 4):
    """Distance (K,) from each point to the sampled boundary, and the boundary
    spacing (K,) where it is nearest.

    Exact as long as the nearest edge touches one of the ``k`` nearest boundary
    points, which holds for points farther in than the boundary spacing.
    """
    from scipy.spatial import cKDTree

    if pts.shape[0] == 0:
        return np.zeros(0), np.zeros(0)
    n_b = bs.points.shape[0]
    k = min(k, n_b)
    _, near = cKDTree(bs.points).query(pts, k=k)
    near = near.reshape(pts.shape[0], k)
    out_edge = np.empty(n_b, dtype=np.int64)
    in_edge = np.empty(n_b, dtype=np.int64)
    out_edge[bs.edges[:, 0]] = np.arange(bs.edges.shape[0])
    in_edge[bs.edges[:, 1]] = np.arange(bs.edges.shape[0])
    cand = np.concatenate([out_edge[near], in_edge[near]], axis=1)   # (K, 2k)
    a = bs.points[bs.edges[cand, 0]]
    b = bs.points[bs.edges[cand, 1]]
    ab = b - a
    t = ((pts[:, None] - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300)
    proj = a + np.clip(t, 0, 1)[..., None] * ab
    d = np.hypot(*(pts[:, None] - proj).transpose(2, 0, 1))
    best = d.argmin(axis=1)
    length = np.hypot(*ab.transpose(2, 0, 1))
    rows = np.arange(pts.shape[0])
    return d[rows, best], length[rows, best]


# --------------------------------------------------------------------------
# Delaunay with the boundary recovered


def _delaunay(points: np.ndarray) -> np.ndarray:
    """Delaunay triangles (T, 3), counter-clockwise, of ``points`` (K, 2).

    Four far-away corners are added and their triangles dropped again: no
    input point is then on the convex hull, where Qhull can leave flat
    triangles on collinear boundary points.
    """
    from scipy.spatial import Delaunay

    n = points.shape[0]
    lo, hi = points.min(axis=0), points.max(axis=0)
    mid, ext = 0.5 * (lo + hi), float((hi - lo).max())
    box = mid + 10 * ext * np.array([[-1, -1], [1, -1], [1, 1], [-1, 1]])
    tri = Delaunay(np.concatenate([points, box]),
                   qhull_options="Qbb Qc Qz Q12").simplices.astype(np.int64)
    tri = tri[(tri < n).all(axis=1)]
    area = _signed(points, tri)
    flip = area < 0
    tri[flip] = tri[flip][:, [0, 2, 1]]
    return tri[area != 0]


def _delaunay_without(points: np.ndarray, tri: np.ndarray, gone: np.ndarray):
    """The Delaunay triangulation ``tri`` (T, 3) of ``points`` (V, 2) with the
    points ``gone`` (V,) bool taken out: (T', 3) int64, still indexing
    ``points`` (no triangle uses a gone point), or None where Qhull's choice
    among cocircular points does not tile the hole.

    Only the triangles at a gone point (the *cavity*) change: those left are
    the Delaunay triangles of the cavity's other points that lie inside it
    (each has an empty circumcircle, so it is one of theirs).
    """
    star = gone[tri].any(axis=1)
    cavity = tri[star]
    ring = np.unique(cavity[~gone[cavity]])
    new = ring[_delaunay(points[ring])]
    # the cavity's outline: its triangles' edges between kept points that no
    # other cavity triangle shares
    e = np.concatenate([cavity[:, [0, 1]], cavity[:, [1, 2]], cavity[:, [2, 0]]])
    e = e[~gone[e].any(axis=1)]
    n = points.shape[0]
    rim = e[~np.isin(e[:, 0] * n + e[:, 1], e[:, 1] * n + e[:, 0])]
    new = new[_even_odd(points[rim[:, 0]], points[rim[:, 1]], points[new].mean(axis=1))]
    area = _signed(points, cavity).sum()
    if abs(_signed(points, new).sum() - area) > 1e-9 * area:
        return None
    return np.concatenate([tri[~star], new])


def _delaunay_with(points: np.ndarray, tri: np.ndarray, new: np.ndarray):
    """The triangulation ``tri`` (T, 3) of ``points`` (V, 2) with the points
    ``new`` (K,) int64 (indices into ``points``, in no triangle yet, each
    inside the triangulated region) put in: (T', 3) int64, the kept
    triangles ``tri[kept]`` first, and ``kept`` (T,) bool; or None where the
    local re-triangulation does not tile its cavity (the caller then
    triangulates afresh).

    Bowyer-Watson, all points at once: the *cavity* is every triangle whose
    circumcircle holds a new point (ties included); the rest keep an empty
    circumcircle, and the Delaunay triangles of the cavity's vertices and the
    new points that lie inside the cavity tile it.  Where ``tri`` is the
    Delaunay triangulation this is the one of all points; where ``tri`` is
    only the domain's part of it (the triangles outside the boundary were
    dropped), the cavity stays inside the domain and its outline, boundary
    edges included, is kept, so the boundary stays recovered.  Work follows
    the cavities, not the mesh: one refinement round re-triangulates a few
    percent of the points.
    """
    from scipy.spatial import cKDTree

    if new.size == 0:
        return tri, np.ones(tri.shape[0], dtype=bool)
    centre, radius = _circumcentres(points, tri)
    d, _ = cKDTree(points[new]).query(centre)
    conflict = d < radius * (1 + 1e-9)
    cavity = tri[conflict]
    ring = np.unique(np.concatenate([cavity.ravel(), new]))
    if ring.size < 3:
        return None
    loc = ring[_delaunay(points[ring])]
    e = np.concatenate([cavity[:, [0, 1]], cavity[:, [1, 2]], cavity[:, [2, 0]]])
    n = points.shape[0]
    key = e[:, 0] * n + e[:, 1]
    rim = e[~np.isin(key, e[:, 1] * n + e[:, 0])]
    loc = loc[_even_odd(points[rim[:, 0]], points[rim[:, 1]], points[loc].mean(axis=1))]
    # a tiling: the outline's edges all there (no new triangle crosses it),
    # the same area, and every new point used
    have = np.concatenate([loc[:, [0, 1]], loc[:, [1, 2]], loc[:, [2, 0]]])
    area = _signed(points, cavity).sum()
    if (not np.isin(rim[:, 0] * n + rim[:, 1], have[:, 0] * n + have[:, 1]).all()
            or abs(_signed(points, loc).sum() - area) > 1e-9 * area
            or not np.isin(new, loc).all()):
        return None
    return np.concatenate([tri[~conflict], loc]), ~conflict


def _signed(points, tri) -> np.ndarray:
    a, b, c = points[tri[:, 0]], points[tri[:, 1]], points[tri[:, 2]]
    return 0.5 * ((b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1])
                  - (b[:, 1] - a[:, 1]) * (c[:, 0] - a[:, 0]))


def _missing_edges(tri: np.ndarray, edges: np.ndarray, n: int) -> np.ndarray:
    """Indices of ``edges`` (K, 2) that are not edges of ``tri``."""
    t = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    have = np.unique(np.minimum(t[:, 0], t[:, 1]) * n + np.maximum(t[:, 0], t[:, 1]))
    want = np.minimum(edges[:, 0], edges[:, 1]) * n + np.maximum(edges[:, 0], edges[:, 1])
    return np.flatnonzero(~np.isin(want, have))


def _inside_triangles(bs: BoundarySample, pts: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Triangles inside the domain: any with an interior vertex, else by centroid."""
    n_b = bs.points.shape[0]
    all_boundary = (tri < n_b).all(axis=1)
    keep = ~all_boundary
    cand = np.flatnonzero(all_boundary)
    if cand.size:
        centroid = pts[tri[cand]].mean(axis=1)
        keep[cand] = inside(bs, centroid)
    return tri[keep]


# --------------------------------------------------------------------------
# quality


def _angles(points: np.ndarray, tri: np.ndarray) -> np.ndarray:
    """Interior angles (T, 3) in radians at each vertex."""
    p = points[tri]
    u = np.roll(p, -1, axis=1) - p
    w = np.roll(p, 1, axis=1) - p
    cross = u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]
    dot = (u * w).sum(-1)
    return np.arctan2(np.abs(cross), dot)


def _circumcentres(points: np.ndarray, tri: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    a, b, c = points[tri[:, 0]], points[tri[:, 1]], points[tri[:, 2]]
    ba, ca = b - a, c - a
    d = 2 * (ba[:, 0] * ca[:, 1] - ba[:, 1] * ca[:, 0])
    bb = (ba * ba).sum(1)
    cc = (ca * ca).sum(1)
    ux = (ca[:, 1] * bb - ba[:, 1] * cc) / d
    uy = (ba[:, 0] * cc - ca[:, 0] * bb) / d
    centre = a + np.stack([ux, uy], axis=1)
    return centre, np.hypot(ux, uy)


def _off_centres(points: np.ndarray, tri: np.ndarray, centre: np.ndarray,
                 radius: np.ndarray, ang: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Üngör's off-centres (T, 2) for the triangles ``tri`` (T, 3) whose
    smallest angle ``ang`` (T,) (degrees) is below ``MIN_ANGLE``: the point
    on the bisector of the shortest edge that makes a triangle with it whose
    apex angle is ``MIN_ANGLE``, where that is nearer the edge than the
    circumcentre (``centre`` (T, 2), ``radius`` (T,)); other triangles keep
    their circumcentre.  Refining a graded mesh this way inserts far fewer
    points than circumcentres do: a skinny triangle beside a small one gets a
    point at the small one's scale only as far out as the angle needs.
    Returns the points and their radii (T,): the circumradius, or an
    off-centre's distance to the shortest edge's ends.
    """
    p = points[tri]
    edge = np.roll(p, -1, axis=1) - p                       # edge k: vertex k -> k+1
    length = np.hypot(edge[..., 0], edge[..., 1])
    k = length.argmin(axis=1)
    rows = np.arange(tri.shape[0])
    a = p[rows, k]
    shortest = length[rows, k]
    mid = a + 0.5 * edge[rows, k]
    to_centre = centre - mid
    far = np.hypot(to_centre[:, 0], to_centre[:, 1])
    off = 0.5 * shortest / math.tan(0.5 * math.radians(MIN_ANGLE))
    use = (ang < MIN_ANGLE) & (far > off) & (far > 0)
    step = np.where(use, off / np.where(far > 0, far, 1.0), 1.0)
    return (np.where(use[:, None], mid + step[:, None] * to_centre, centre),
            np.where(use, np.hypot(off, 0.5 * shortest), radius))


def _encroached(bs: BoundarySample, c: np.ndarray) -> np.ndarray:
    """For each point (K, 2), a boundary edge whose diametral circle holds it,
    or -1: (K,) int64."""
    a = bs.points[bs.edges[:, 0]]
    b = bs.points[bs.edges[:, 1]]
    hold, near = _circles_holding(0.5 * (a + b), 0.5 * np.hypot(*(b - a).T) * (1 - 1e-9),
                                  c, 6)
    out = np.full(c.shape[0], -1, dtype=np.int64)
    has = hold.any(axis=1)
    out[has] = near[np.flatnonzero(has), hold.argmax(axis=1)[has]]
    return out


def _corner_scores(theta, k):
    """The best scaled Jacobian the quads at a vertex can reach: the vertex's
    angle ``theta`` (radians) shared by its ``k`` triangles, ``sin(theta / k)``,
    taken no further than 180 degrees per corner (beyond: -1).  Any shape
    (``theta`` and ``k`` broadcast), float64."""
    per = theta / np.maximum(k, 1)
    return np.where(per <= np.pi, np.sin(per), -1.0)


def _vertex_angles(theta: np.ndarray, n: int) -> np.ndarray:
    """Each of ``n`` vertices' angle (n,), radians: ``theta`` (B,) for the
    boundary points, which come first, and 360 degrees inside."""
    full = np.full(n, 2 * np.pi)
    full[:theta.size] = theta
    return full


def _tangent_turn(bs: BoundarySample) -> np.ndarray:
    """What to add (B,) to the chord angle at each boundary point to get the
    angle between the curve's own tangents there, radians.

    The mesh puts its boundary nodes on the true curve, so at a refined
    coarse vertex the quads share the tangent angle, not the chord angle: a
    point inside an arc has 180 degrees whatever its chords.  An arc edge
    turning by ``phi`` (signed, counter-clockwise positive) leaves the
    tangent by ``phi / 2`` at each end.
    """
    sweep = np.zeros(bs.edges.shape[0])
    for s, segment in enumerate(bs.segments):        # a handful of segments
        if segment.kind == "arc":
            sel = bs.segment == s
            sweep[sel] = (bs.t1[sel] - bs.t0[sel]) * (segment.theta1 - segment.theta0)
    turn = np.zeros(bs.points.shape[0])
    np.add.at(turn, bs.edges[:, 0], 0.5 * sweep)
    np.add.at(turn, bs.edges[:, 1], 0.5 * sweep)
    return turn


def _disjoint_flips(cand: np.ndarray, t1: np.ndarray, t2: np.ndarray,
                    quad: np.ndarray) -> np.ndarray:
    """The flips of ``cand`` (K,) int, best first, that touch no triangle
    (``t1``, ``t2`` (F,)) and no vertex (``quad`` (F, 4)) of a better one:
    each triangle and each vertex in at most one flip, so that one round of
    flips is the same in any order."""
    take = np.ones(cand.size, dtype=bool)
    for ids in (np.stack([t1[cand], t2[cand]], 1), quad[cand]):
        flat = ids.ravel()
        rank = np.repeat(np.arange(cand.size), ids.shape[1])
        first = np.full(max(int(flat.max()) + 1, 1), cand.size)
        np.minimum.at(first, flat, rank)
        take &= (first[ids] == np.arange(cand.size)[:, None]).all(axis=1)
    return cand[take]


def _flip_for_corners(points: np.ndarray, tri: np.ndarray, n_b: int,
                      turn: np.ndarray | None = None, passes: int = 8,
                      also: np.ndarray | None = None,
                      min_angle: float = FLIP_MIN_ANGLE) -> np.ndarray:
    """Edge flips near the boundary that raise the worst vertex's corner score.

    The lattice kernel puts one quad corner at each coarse vertex per triangle
    there, so after smoothing those corners share the vertex's angle evenly: a
    boundary vertex with four triangles on a straight boundary gets 45 degree
    quad corners.  Flipping an edge at it moves a triangle to the neighbours;
    a flip is taken when it raises the smallest ``sin(angle / triangles)`` of
    its four vertices (at a boundary point the angle between the curve's
    tangents, ``turn`` (B,) added to the chord angle: see :func:`_tangent_turn`) and leaves both new triangles with angles of at least
    ``MIN_ANGLE``.  Flips sharing a triangle or a vertex are never taken in
    the same pass.
    """
    n = points.shape[0]
    k = np.bincount(tri.ravel(), minlength=n).astype(np.float64)
    # the triangles within two rings of the boundary: a boundary vertex's
    # surplus can be handed inwards, and spread there
    ring = np.zeros(n, dtype=bool)
    ring[:n_b] = True
    ring[tri[ring[tri].any(axis=1)]] = True
    if also is not None:                # (V,) bool: more vertices to flip at
        ring |= also
    near = np.flatnonzero(ring[tri].any(axis=1))
    look = near
    for _ in range(passes):
        # (the triangles at boundary points, all in near: their angles and
        # edges give each boundary point's angle and interior neighbours)
        at_b = near[(tri[near] < n_b).any(axis=1)]
        ang = _angles(points, tri[at_b])
        theta = np.full(n, 2 * np.pi)
        theta[:n_b] = 0.0 if turn is None else turn
        bmask = tri[at_b] < n_b
        np.add.at(theta, tri[at_b][bmask], ang[bmask])
        # interior edges among the triangles near the boundary (after the
        # first pass only those within a ring of the last pass's candidate
        # flips: an edge elsewhere has its triangles and its four vertices'
        # counts and angles unchanged, so its gain too, and it was no
        # candidate)
        t_loc = tri[look]
        u = t_loc.ravel()
        v = np.roll(t_loc, -1, axis=1).ravel()
        opp = np.roll(t_loc, -2, axis=1).ravel()
        owner = np.repeat(look, 3)
        key = np.minimum(u, v).astype(np.int64) * n + np.maximum(u, v)
        order = np.argsort(key, kind="stable")
        ks = key[order]
        pair = np.flatnonzero(ks[1:] == ks[:-1])
        if pair.size == 0:
            break
        i1, i2 = order[pair], order[pair + 1]
        uu, vv, a, b = u[i1], v[i1], opp[i1], opp[i2]
        t1, t2 = owner[i1], owner[i2]
        quad = np.stack([uu, b, vv, a], axis=1)
        dk = np.array([-1.0, 1.0, -1.0, 1.0])
        score0 = _corner_scores(theta[quad], k[quad])
        score1 = _corner_scores(theta[quad], k[quad] + dk)
        before, after = score0.min(axis=1), score1.min(axis=1)
        # only a flip that raises the worst score, or keeps it with a
        # boundary vertex in its quad (the token flips below), can be taken:
        # the others' new triangles need no angles
        on_b = quad < n_b
        maybe = np.flatnonzero((after - before > 1e-9)
                               | ((np.abs(after - before) <= 1e-9) & on_b.any(axis=1)))
        uu, vv, a, b, t1, t2 = uu[maybe], vv[maybe], a[maybe], b[maybe], t1[maybe], t2[maybe]
        quad, score0, score1, on_b = quad[maybe], score0[maybe], score1[maybe], on_b[maybe]
        before, after = before[maybe], after[maybe]
        new1 = np.stack([uu, b, a], axis=1)
        new2 = np.stack([b, vv, a], axis=1)
        new_angle = np.degrees(np.minimum(_angles(points, new1).min(1),
                                          _angles(points, new2).min(1)))
        ok = (_signed(points, new1) > 0) & (_signed(points, new2) > 0)
        ok &= new_angle >= min_angle
        gain = np.where(ok, after - before, -1.0)
        # a flip that keeps the worst score but hands it from a boundary
        # vertex to an interior one is taken too (with a token gain): inside,
        # later flips can spread a surplus that no flip at the boundary can
        level = before[:, None] + 1e-9
        inward = (np.abs(gain) <= 1e-9) & (on_b & (score0 <= level)).any(axis=1) \
            & ~(on_b & (score1 <= level)).any(axis=1)
        # ... and one that hands it along the boundary to a vertex that can
        # then hand it inwards (three interior neighbours: a flip there has
        # two interior ends; next to a corner's lone triangle there is no such
        # flip)
        t_b = tri[at_b]
        kb = (np.minimum(t_b, np.roll(t_b, -1, axis=1)).astype(np.int64).ravel() * n
              + np.maximum(t_b, np.roll(t_b, -1, axis=1)).ravel())
        uniq = np.unique(kb)
        ends = np.stack([uniq // n, uniq % n], axis=1)
        inner = np.zeros(n, dtype=np.int64)
        for x, y in ((0, 1), (1, 0)):
            sel = ends[:, y] >= n_b
            inner += np.bincount(ends[sel, x], minlength=n)
        gets = np.stack([quad[:, 1], quad[:, 3]], axis=1)            # b, a
        other = np.stack([quad[:, 3], quad[:, 1]], axis=1)
        heirs = (gets < n_b) & (score1[:, [1, 3]] <= level) \
            & (inner[gets] + (other >= n_b) >= 3)
        givers = on_b[:, [0, 2]] & (score0[:, [0, 2]] <= level)
        settled = ~(on_b[:, [0, 2]] & (score1[:, [0, 2]] <= level)).any(axis=1)
        along = (np.abs(gain) <= 1e-9) & givers.any(axis=1) & heirs.any(axis=1) & settled \
            & ~(on_b[:, [1, 3]] & (score1[:, [1, 3]] <= level) & ~heirs).any(axis=1)
        # (neither may make a triangle worse than the refinement allows)
        fine = new_angle >= max(HANDOVER_MIN_ANGLE, min_angle)
        gain = np.where(ok & fine & along, 5e-7, gain)
        gain = np.where(ok & fine & inward, 1e-6, gain)
        cand = np.flatnonzero(gain > 1e-9)
        if cand.size == 0:
            break
        chosen = _disjoint_flips(cand[np.argsort(-gain[cand], kind="stable")], t1, t2, quad)
        tri = tri.copy()
        tri[t1[chosen]] = new1[chosen]
        tri[t2[chosen]] = new2[chosen]
        np.add.at(k, quad[chosen].ravel(), np.tile(dk, chosen.size))
        # (all candidates: one not chosen, held back by a better one that
        # was itself held back, is one again)
        hit = np.zeros(n, dtype=bool)
        hit[quad[cand].ravel()] = True
        hit[tri[near][hit[tri[near]].any(axis=1)].ravel()] = True
        look = near[hit[tri[near]].any(axis=1)]
    return tri


def _repair_valence(points: np.ndarray, tri: np.ndarray, theta: np.ndarray):
    """Fix the vertices whose quads cannot reach ``REPAIR_SCORE`` by a short
    chain of edge flips; returns the triangles and how many were fixed.

    The lattice kernel gives each coarse triangle one quad corner at each of
    its vertices, and smoothing shares a vertex's angle evenly among them:
    a vertex with ``k`` triangles in an angle ``A`` caps the scaled Jacobian
    at ``sin(A / k)`` (:func:`_corner_scores`) whatever the triangles' shapes.
    :func:`_flip_for_corners` spreads surpluses with flips that keep every
    angle above a bound; the few vertices it leaves (typically a straight
    boundary point beside a corner's lone triangle, with four triangles:
    45 degrees) are searched here: every chain of up to ``REPAIR_DEPTH``
    flips, each at a vertex the previous ones left worst, scored by the
    worst vertex score it touches, then its smallest triangle angle.  A
    chain is taken if it raises the worst score and keeps every new
    triangle's angles above ``REPAIR_MIN_ANGLE``: the smoothing that
    follows (here with the connectivity fixed, then on the refined mesh)
    evens out shapes, not valences.

    The search is array code over all defects at once
    (:func:`_best_chains`: each defect's few rings of triangles copied per
    search node, one depth at a time); a chain that read a triangle an
    earlier defect's chain changes waits for the next batch, searched again
    on the flipped mesh (a handful of batches, ``REPAIR_BATCHES`` at most).
    """
    n = points.shape[0]
    angle = _vertex_angles(theta, n)
    out = tri.copy()
    fixed = 0
    for _ in range(REPAIR_BATCHES):
        k = np.bincount(out.ravel(), minlength=n)
        score = _corner_scores(angle, k)
        # (a sharp corner's one triangle is as good as it gets)
        bad = np.flatnonzero((score < REPAIR_SCORE) & (k > 1))
        if bad.size == 0:
            break
        found = _best_chains(points, out, bad, k, angle)
        if found is None:
            break
        glob, new, reads, changed = found             # per chosen chain
        take = _sequential_take(glob, reads, changed)
        sel = changed & take[:, None]
        out[glob[sel]] = new[sel]
        fixed += int(take.sum())
    return out, fixed


def _apply_flips(T, parent, s1, s2, new1, new2):
    """Copies ``T[parent]`` (K, L, 3) with slots ``s1``, ``s2`` (K,) set to
    the flipped triangles ``new1``, ``new2`` (K, 3)."""
    out = T[parent]
    q = np.arange(parent.size)
    out[q, s1] = new1
    out[q, s2] = new2
    return out


def _sequential_take(glob, reads, changed):
    """Which chains (C,) bool to take, as taking them one by one in order
    would: a chain is dropped (searched again in the next batch) when an
    earlier taken chain changed a triangle it read (``reads`` (C, L) global
    triangles or -1, ``changed`` (C, L) bool slots of ``glob`` (C, L)).
    Resolved in rounds over the chains' conflict pairs, not one by one."""
    c = glob.shape[0]
    ci, cl = np.nonzero(changed)
    ri, rl = np.nonzero(reads >= 0)
    ct, rt = glob[ci, cl], reads[ri, rl]
    # pairs (earlier i changes t, later j reads t)
    order = np.argsort(ct, kind="stable")
    ct, ci = ct[order], ci[order]
    lo = np.searchsorted(ct, rt, side="left")
    hi = np.searchsorted(ct, rt, side="right")
    cnt = hi - lo
    j = np.repeat(ri, cnt)
    pos = np.repeat(lo, cnt) + (np.arange(j.size) - np.repeat(np.cumsum(cnt) - cnt, cnt))
    i = ci[pos]
    keep = i < j
    i, j = i[keep], j[keep]
    state = np.zeros(c, dtype=np.int8)             # 0 open, 1 taken, -1 dropped
    for _ in range(c + 1):                         # (a few rounds: chains are few)
        open_before = np.zeros(c, dtype=bool)
        open_before[j[state[i] == 0]] = True
        taken_before = np.zeros(c, dtype=bool)
        taken_before[j[state[i] == 1]] = True
        state[(state == 0) & taken_before] = -1
        state[(state == 0) & ~open_before & ~taken_before] = 1
        if not (state == 0).any():
            break
    return state == 1


def _best_chains(points, tri, bad, k, angle):
    """The best flip chain of each defect ``bad`` (D,) (see
    :func:`_repair_valence`), searched on copies of its region.

    Returns, for the defects with a chain, ``glob`` (C, L) the global
    triangle of each region slot (-1 padding), ``new`` (C, L, 3) the region's
    triangles after the chain, ``reads`` (C, L) the global triangles the chain
    depends on (the fans of the vertices it touched; -1 elsewhere) and
    ``changed`` (C, L) bool which slots the chain rewrote; or None when no
    defect has one.
    """
    n = points.shape[0]
    # vertex -> triangles, as CSR
    flat = tri.ravel()
    order = np.argsort(flat, kind="stable")
    start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(flat, minlength=n), out=start[1:])
    tri_of = order // 3

    def star(owner, v):
        """(owner, triangle) pairs of every triangle at vertex v[i]."""
        cnt = start[v + 1] - start[v]
        rows = np.repeat(np.arange(v.size), cnt)
        pos = start[v][rows] + (np.arange(rows.size) - np.repeat(start_of(cnt), cnt))
        return owner[rows], tri_of[pos]

    def start_of(cnt):
        s = np.zeros(cnt.size, dtype=np.int64)
        np.cumsum(cnt[:-1], out=s[1:])
        return s

    # each defect's region: REPAIR_DEPTH + 1 rings of vertices around it, and
    # the triangles with all three vertices in there
    D = bad.size
    d_of, v_in = np.arange(D), bad.copy()
    for _ in range(REPAIR_DEPTH + 1):
        o, t = star(d_of, v_in)
        key = np.unique(np.repeat(o, 3) * n + tri[t].ravel())
        d_of, v_in = key // n, key % n
    member = d_of * n + v_in                                  # sorted
    o, t = star(d_of, v_in)
    pair = np.unique(o * tri.shape[0] + t)
    o, t = pair // tri.shape[0], pair % tri.shape[0]
    keys = o[:, None] * n + tri[t]
    pos = np.minimum(np.searchsorted(member, keys), member.size - 1)
    whole = (member[pos] == keys).all(axis=1)
    o, t = o[whole], t[whole]
    count = np.bincount(o, minlength=D)
    L = int(count.max())
    slot = np.arange(o.size) - np.repeat(start_of(count), count)
    glob = np.full((D, L), -1, dtype=np.int64)
    glob[o, slot] = t
    base = np.full((D, L, 3), -1, dtype=np.int64)
    base[o, slot] = tri[t]
    # inner vertices (their whole fan in the region): (defect, vertex) keys
    kk = np.unique(np.repeat(o, 3) * n + tri[t].ravel(), return_counts=True)
    inner = kk[0][kk[1] == k[kk[0] % n]]

    def is_inner(d, x):
        key = d * n + x
        if inner.size == 0:
            return np.zeros(key.shape, dtype=bool)
        return inner[np.minimum(np.searchsorted(inner, key), inner.size - 1)] == key

    def scores(x, kx):
        return _corner_scores(angle[x], kx)

    M = 1 + 4 * REPAIR_DEPTH
    # the search nodes of one depth
    node_d = np.arange(D)
    T = base.copy()
    touched = np.full((D, M), -1, dtype=np.int64)
    touched[:, 0] = bad
    kt = np.zeros((D, M), dtype=np.int64)
    kt[:, 0] = k[bad]
    low = np.full(D, 180.0)
    path = np.full((D, 2 * REPAIR_DEPTH), -1, dtype=np.int64)
    start_score = scores(bad, k[bad])
    found = []                              # (defect, worst, low, path, T) per depth
    for depth in range(REPAIR_DEPTH):
        if node_d.size == 0:
            break
        used = touched >= 0
        s = np.where(used, scores(np.maximum(touched, 0), kt), np.inf)
        worst = s.min(axis=1)
        # carriers: touched vertices at the worst score, inner, once each
        cand = used & (s <= worst[:, None] + 1e-9)
        ni, si = np.nonzero(cand)
        cv = touched[ni, si]
        ok = is_inner(node_d[ni], cv)
        ni, cv = ni[ok], cv[ok]
        key = np.unique(ni * n + cv)
        ni, cv = key // n, key % n
        # the carriers' fans; each fan triangle's other two vertices make
        # an edge (carrier, w), interior when two fan triangles have it
        at_c = (T[ni] == cv[:, None, None]).any(axis=2)       # (P, L)
        pi, li = np.nonzero(at_c)
        pe = np.repeat(pi, 3)
        le = np.repeat(li, 3)
        w = T[ni[pi], li].ravel()
        keep = w != cv[pe]
        pe, le, w = pe[keep], le[keep], w[keep]
        key = pe * n + w
        o = np.argsort(key, kind="stable")
        key, pe, le, w = key[o], pe[o], le[o], w[o]
        two = np.flatnonzero(key[1:] == key[:-1])
        s1, s2, w = le[two], le[two + 1], w[two]
        ni, c = ni[pe[two]], cv[pe[two]]
        nd = node_d[ni]
        ok = is_inner(nd, w)
        ni, c, w, nd, s1, s2 = ni[ok], c[ok], w[ok], nd[ok], s1[ok], s2[ok]
        t1 = T[ni, s1]
        i = (t1 == c[:, None]).argmax(axis=1)
        q = np.arange(ni.size)
        forward = t1[q, (i + 1) % 3] == w
        s1, s2 = np.where(forward, s1, s2), np.where(forward, s2, s1)
        t1, t2 = T[ni, s1], T[ni, s2]
        i = (t1 == c[:, None]).argmax(axis=1)
        a = t1[q, (i + 2) % 3]
        b = np.where((t2 != c[:, None]) & (t2 != w[:, None]), t2, -1).max(axis=1)
        ok = is_inner(nd, a) & is_inner(nd, b)
        new1 = np.stack([c, b, a], axis=1)
        new2 = np.stack([b, w, a], axis=1)
        ang = np.degrees(np.minimum(_angles(points, new1).min(axis=1),
                                    _angles(points, new2).min(axis=1)))
        ok &= (_signed(points, new1) > 0) & (_signed(points, new2) > 0)
        ok &= ang >= REPAIR_MIN_ANGLE
        sel = np.flatnonzero(ok)
        parent = ni[sel]
        ni, c, w, nd, a, b = ni[sel], c[sel], w[sel], nd[sel], a[sel], b[sel]
        # the children's triangles: copied only where they are searched on
        # (the last depth's are made for the chosen chains alone)
        flips = (T, parent, s1[sel], s2[sel], new1[sel], new2[sel])
        Tn = _apply_flips(*flips) if depth + 1 < REPAIR_DEPTH else None
        # touched and their triangle counts after the flip
        tch = touched[ni].copy()
        kn = kt[ni].copy()
        base_slot = 1 + 4 * depth
        for j, x in enumerate((c, w, a, b)):
            same = tch == x[:, None]
            kx = np.where(same.any(axis=1), np.where(same, kn, 0).max(axis=1), k[x])
            tch[:, base_slot + j] = x
            kn[:, base_slot + j] = kx
        for x, dk in ((c, -1), (w, -1), (a, 1), (b, 1)):
            kn += dk * (tch == x[:, None])
        lw = np.minimum(low[ni], ang[sel])
        pn = path[ni].copy()
        pn[:, 2 * depth] = c
        pn[:, 2 * depth + 1] = w
        used = tch >= 0
        wn = np.where(used, scores(np.maximum(tch, 0), kn), np.inf).min(axis=1)
        found.append((nd, wn, lw, pn, flips, tch))
        node_d, T, touched, kt, low, path = nd, Tn, tch, kn, lw, pn
    if not found:
        return None
    nd = np.concatenate([f[0] for f in found])
    wn = np.concatenate([f[1] for f in found])
    lw = np.concatenate([f[2] for f in found])
    pn = np.concatenate([f[3] for f in found])
    good = wn > start_score[nd] + 1e-9
    if not good.any():
        return None
    idx = np.flatnonzero(good)
    # best key (worst score to 1e-9, then smallest angle), first in the
    # depth-first order of the chains (paths with -1 padding sort first)
    cols = [pn[idx, j] for j in range(pn.shape[1] - 1, -1, -1)]
    order = np.lexsort(cols + [-lw[idx], -np.round(wn[idx], 9), nd[idx]])
    idx = idx[order]
    first = np.r_[True, nd[idx][1:] != nd[idx][:-1]]
    idx = idx[first]
    offsets = np.cumsum([0] + [f[0].size for f in found])
    new = np.empty((idx.size, L, 3), dtype=np.int64)
    tch = np.full((idx.size, M), -1, dtype=np.int64)
    for j, f in enumerate(found):                     # REPAIR_DEPTH depths
        inj = (idx >= offsets[j]) & (idx < offsets[j + 1])
        parents_t, parent, s1, s2, new1, new2 = f[4]
        pick = idx[inj] - offsets[j]
        new[inj] = _apply_flips(parents_t, parent[pick], s1[pick], s2[pick],
                                new1[pick], new2[pick])
        tch[inj] = f[5][idx[inj] - offsets[j]]
    d = nd[idx]
    g = glob[d]
    changed = (new != base[d]).any(axis=2) & (g >= 0)
    # what the chain read: the fans of the vertices it touched (their
    # triangle counts, the flipped edges' triangles)
    def at_touched(t):
        return (t[:, :, :, None] == tch[:, None, None, :]).any(axis=(2, 3))
    reads = np.where(at_touched(base[d]) | at_touched(new) | changed, g, -1)
    return g, new, reads, changed


def _relax(points: np.ndarray, tri: np.ndarray, movable: np.ndarray,
           guard=None, steps: int = 4) -> np.ndarray:
    """Laplacian steps for ``movable`` points with the connectivity fixed; a
    step is kept only where no triangle at a moved point turns over or gets
    an angle below 15 degrees, and no point enters a ``guard`` circle (see
    :func:`_corner_seeds`)."""
    n = points.shape[0]
    near = np.flatnonzero(movable[tri].any(axis=1))
    tri = tri[near]                     # every edge at a movable point is in here
    near = np.arange(near.size)
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    deg = np.bincount(e[:, 0], minlength=n).astype(np.float64)
    moving = np.flatnonzero(movable)     # (only these can enter a guard circle)
    for _ in range(steps):
        sx = np.bincount(e[:, 0], weights=points[e[:, 1], 0], minlength=n)
        sy = np.bincount(e[:, 0], weights=points[e[:, 1], 1], minlength=n)
        target = np.stack([sx, sy], axis=1) / np.maximum(deg, 1)[:, None]
        new = np.where(movable[:, None], target, points)
        t = tri[near]
        bad = (_signed(new, t) <= 0) | (np.degrees(_angles(new, t).min(axis=1)) < 15.0)
        stuck = np.zeros(n, dtype=bool)
        stuck[t[bad].ravel()] = True
        if guard is not None:
            stuck[moving] |= _guarded(guard, new[moving])
        new[stuck] = points[stuck]
        t_bad = (_signed(new, t) <= 0)
        if t_bad.any():          # a neighbour's move alone can still fold one
            back = np.zeros(n, dtype=bool)
            back[t[t_bad].ravel()] = True
            new[back] = points[back]
        points = new
    return points


def _lift_angles(points: np.ndarray, tri: np.ndarray, movable: np.ndarray,
                 guard=None, rounds: int = LIFT_ROUNDS,
                 target: float = LIFT_ANGLE, slide=None):
    """Move the ``movable`` vertices of triangles with an angle below
    ``target`` (degrees) to where the smallest angle of their star is largest, with
    the connectivity fixed; returns the points (V, 2).

    The corner flips and the valence repair trade triangle angles for quad
    corners and leave the rest to Laplacian relaxing, which evens out edge
    lengths, not angles: beside a small hole a point with one triangle too
    many ends at 17 degrees, and that triangle's quads at min SJ 0.6.  Here
    each such vertex tries a pattern of moves (eight directions, three step
    lengths, in fractions of its shortest edge) and the mean of the apexes
    of the equilateral triangles on its star's outer edges, and takes the
    best that raises its star's smallest angle; a round moves only vertices
    that share no triangle (the worst star first), so every step is exact.
    Array code over the few vertices concerned, a few rounds.

    With ``slide``, a :class:`BoundarySample`, its ``movable`` boundary
    points (they must be :func:`_slidable`) try positions along their
    segment instead, up to ``0.3`` of the way to either neighbour; then the
    points and the boundary sample (its parameters moved with them) are
    returned.
    """
    n = points.shape[0]
    steps = np.array([0.3, 0.12, 0.04])
    turn = np.exp(1j * np.pi / 4 * np.arange(8))
    pattern = (steps[:, None] * turn[None, :]).ravel()
    pattern = np.stack([pattern.real, pattern.imag], axis=1)          # (P, 2)
    for _ in range(rounds):
        low = np.degrees(_angles(points, tri).min(axis=1))
        bad = low < target
        if not bad.any():
            break
        cand = np.zeros(n, dtype=bool)
        cand[tri[bad].ravel()] = True
        cand &= movable
        if not cand.any():
            break
        # stars of the candidates: (pair, 3) rows rotated so the candidate is first
        star = np.flatnonzero(cand[tri].any(axis=1))
        t = tri[star]
        rows, col = np.nonzero(cand[t])
        rot = t[rows][np.arange(rows.size)[:, None], (col[:, None] + np.arange(3)) % 3]
        v = rot[:, 0]
        order = np.argsort(v, kind="stable")
        rot, v, owner = rot[order], v[order], star[rows[order]]
        verts, first = np.unique(v, return_index=True)
        a, b = points[rot[:, 1]], points[rot[:, 2]]
        # the equilateral apex on each outer edge (left of a -> b)
        d = b - a
        apex = 0.5 * (a + b) + (0.5 * math.sqrt(3)) * np.stack([-d[:, 1], d[:, 0]], 1)
        count = np.diff(np.r_[first, v.size])
        ideal = np.add.reduceat(apex, first, axis=0) / count[:, None]
        scale = np.minimum.reduceat(np.minimum(np.hypot(*(a - points[v]).T),
                                               np.hypot(*(b - points[v]).T)), first)
        here = points[verts]
        trial = np.concatenate([here[:, None], ideal[:, None],
                                0.5 * (here + ideal)[:, None],
                                here[:, None] + scale[:, None, None] * pattern[None]],
                               axis=1)                              # (C, Q, 2)
        if slide is not None:
            on = verts < slide.points.shape[0]
            if on.any():
                par = _slide_trials(slide, verts[on], trial.shape[1])
                trial[on] = _curve_points(slide, verts[on], par)
                t_trial = np.zeros(trial.shape[:2])
                t_trial[on] = par
        slot = np.searchsorted(verts, v)                            # pair -> candidate
        x = trial[slot]                                             # (pairs, Q, 2)
        ab = np.broadcast_to(a[:, None], x.shape), np.broadcast_to(b[:, None], x.shape)
        score = _star_angles(x, *ab)                                # (pairs, Q)
        score = np.minimum.reduceat(score, first, axis=0)           # (C, Q)
        if guard is not None and guard[0].shape[0]:
            inside_guard = _guarded(guard, trial[:, 1:].reshape(-1, 2))
            score[:, 1:][inside_guard.reshape(verts.size, -1)] = -1.0
        best = score.argmax(axis=1)
        gain = score[np.arange(verts.size), best] - score[:, 0]
        go = gain > 1e-9
        if not go.any():
            break
        # an independent set: no two moving vertices share a triangle (the
        # worst star first)
        go_v = verts[go]
        rank = np.full(n, verts.size)
        by = np.argsort(score[go, 0], kind="stable")
        rank[go_v[by]] = np.arange(go_v.size)
        tr = rank[tri[star]]
        first_in = tr.min(axis=1)
        take = np.zeros(n, dtype=bool)
        take[go_v] = True
        # a vertex moves only if it is its every star triangle's best-ranked mover
        loser = np.zeros(n, dtype=bool)
        for c in range(3):
            who = tri[star][:, c]
            loser[who[(rank[who] > first_in) & (rank[who] < verts.size)]] = True
        take &= ~loser
        sel = take[verts]
        new = points.copy()
        new[verts[sel]] = trial[np.flatnonzero(sel), best[sel]]
        points = new
        if slide is not None and (sel & on).any():
            w = np.flatnonzero(sel & on)
            slide = _slid(slide, verts[w], t_trial[w, best[w]], points[verts[w]])
    if slide is not None:
        return points, slide
    return points


def _edges_at(bs: BoundarySample) -> tuple[np.ndarray, np.ndarray]:
    """Each boundary point's edge in and edge out, (B,) int64 each."""
    e_in = np.empty(bs.points.shape[0], dtype=np.int64)
    e_out = np.empty_like(e_in)
    e_in[bs.edges[:, 1]] = np.arange(bs.edges.shape[0])
    e_out[bs.edges[:, 0]] = np.arange(bs.edges.shape[0])
    return e_in, e_out


def _slidable(bs: BoundarySample) -> np.ndarray:
    """Boundary points (B,) bool that may slide along their segment: inside
    one line or arc (both edges on it and meeting at one parameter), so the
    domain's angle there stays 180 degrees and no input vertex moves."""
    e_in, e_out = _edges_at(bs)
    kind = np.array([s.kind in ("line", "arc") for s in bs.segments], dtype=bool)
    return ((bs.segment[e_in] == bs.segment[e_out]) & kind[bs.segment[e_out]]
            & (bs.t1[e_in] == bs.t0[e_out]))


def _slide_trials(bs: BoundarySample, v: np.ndarray, q: int) -> np.ndarray:
    """Segment parameters (C, q) to try for boundary points ``v`` (C,):
    their own first, then ``SLIDE_STEPS`` towards each neighbour."""
    e_in, e_out = _edges_at(bs)
    t = bs.t0[e_out[v]]
    f = np.asarray(SLIDE_STEPS)
    towards = np.concatenate([(bs.t1[e_out[v]] - t)[:, None] * f,
                              (bs.t0[e_in[v]] - t)[:, None] * f], axis=1)
    par = np.repeat(t[:, None], q, axis=1)
    m = min(q - 1, towards.shape[1])
    par[:, 1:1 + m] += towards[:, :m]
    return par


def _curve_points(bs: BoundarySample, v: np.ndarray, par: np.ndarray) -> np.ndarray:
    """Points (C, Q, 2) at parameters ``par`` (C, Q) on boundary points ``v``'s segments."""
    seg = bs.segment[_edges_at(bs)[1][v]]
    out = _segment_points(bs, np.repeat(seg, par.shape[1]), par.ravel())
    out = out.reshape(par.shape + (2,))
    # (the point's own position exactly, not re-evaluated)
    out[:, 0] = bs.points[v]
    return out


def _slid(bs: BoundarySample, v: np.ndarray, t: np.ndarray, xy: np.ndarray) -> BoundarySample:
    """``bs`` with boundary points ``v`` (C,) moved to parameters ``t`` (C,), at ``xy`` (C, 2)."""
    e_in, e_out = _edges_at(bs)
    points, t0, t1 = bs.points.copy(), bs.t0.copy(), bs.t1.copy()
    points[v] = xy
    t0[e_out[v]] = t
    t1[e_in[v]] = t
    return BoundarySample(points=points, edges=bs.edges, segment=bs.segment, t0=t0, t1=t1,
                          loop=bs.loop, segments=bs.segments)


def _flip_for_angles(points: np.ndarray, tri: np.ndarray, angle: np.ndarray,
                     whole: np.ndarray | None = None):
    """Flip interior edges of triangles below ``MIN_ANGLE`` where that raises
    the smallest angle of the pair, unless a vertex's corner score
    (:func:`_corner_scores`, ``angle`` (V,) radians each vertex's angle) then
    falls below both ``REPAIR_SCORE`` and its worst before; returns the
    triangles and how many edges were flipped.

    Where :func:`_lift_angles` stalls (a vertex between fixed corner seeds
    and boundary points, every star triangle at 29 degrees) the connectivity
    is what bounds the angle.  ``tri`` may be part of the mesh: then
    ``whole`` (V,) bool says which vertices have all their triangles in it,
    and only edges among four of those are flipped.
    """
    n = points.shape[0]
    low = np.degrees(_angles(points, tri).min(axis=1))
    bad = np.flatnonzero(low < MIN_ANGLE)
    if bad.size == 0:
        return tri, 0
    u = tri.ravel()
    v = np.roll(tri, -1, axis=1).ravel()
    opp = np.roll(tri, -2, axis=1).ravel()
    owner = np.repeat(np.arange(tri.shape[0]), 3)
    key = np.minimum(u, v).astype(np.int64) * n + np.maximum(u, v)
    order = np.argsort(key, kind="stable")
    ks = key[order]
    pair = np.flatnonzero(ks[1:] == ks[:-1])
    i1, i2 = order[pair], order[pair + 1]
    t1, t2 = owner[i1], owner[i2]
    is_bad = np.zeros(tri.shape[0], dtype=bool)
    is_bad[bad] = True
    sel = is_bad[t1] | is_bad[t2]
    i1, i2, t1, t2 = i1[sel], i2[sel], t1[sel], t2[sel]
    if i1.size == 0:
        return tri, 0
    uu, vv, a, b = u[i1], v[i1], opp[i1], opp[i2]
    new1 = np.stack([uu, b, a], axis=1)
    new2 = np.stack([b, vv, a], axis=1)
    before = np.minimum(low[t1], low[t2])
    after = np.degrees(np.minimum(_angles(points, new1).min(1), _angles(points, new2).min(1)))
    ok = (_signed(points, new1) > 0) & (_signed(points, new2) > 0) & (after > before + 1e-6)
    quad = np.stack([uu, b, vv, a], axis=1)
    k = np.bincount(tri.ravel(), minlength=n)
    score0 = _corner_scores(angle[quad], k[quad]).min(axis=1)
    score1 = _corner_scores(angle[quad], k[quad] + np.array([-1, 1, -1, 1])).min(axis=1)
    ok &= score1 >= np.minimum(score0, REPAIR_SCORE) - 1e-12
    if whole is not None:
        ok &= whole[quad].all(axis=1)
    cand = np.flatnonzero(ok)
    if cand.size == 0:
        return tri, 0
    chosen = _disjoint_flips(cand[np.argsort(-(after - before)[cand], kind="stable")],
                             t1, t2, quad)
    tri = tri.copy()
    tri[t1[chosen]] = new1[chosen]
    tri[t2[chosen]] = new2[chosen]
    return tri, int(chosen.size)


def _split_crowded(points: np.ndarray, tri: np.ndarray, free: np.ndarray,
                   theta: np.ndarray):
    """Split interior vertices with ``SPLIT_VALENCE`` or more triangles that
    sit beside a boundary point whose triangles each take ``SPLIT_ANGLE`` or
    more of its angle ``theta`` (B,) radians (a point of a small circle in
    two triangles beside an interior vertex in seven: the ring of points
    round the hole is one short, which no move or flip mends).

    The vertex ``q`` (``free`` (V,) bool: a band point) becomes two joined
    by a new edge, both seen by the boundary point, which gains a triangle,
    and by the ring vertex opposite it, the one of the two opposite with the
    fewest triangles for its angle: 7 triangles at ``q`` become 5 and 6 (or
    6 and 5).  Returns the points (V + S, 2), the triangles (T + 2 S, 3) and
    the S split vertices (S,) int64 (the new ones are ``V .. V + S - 1``).
    The opposite vertex may end with eight triangles: this runs before
    :func:`_repair_valence`, which spreads that surplus.  A loop over the
    splits, which are a handful (0-3 on the five bench domains at the 100k
    size; the triangulator calls it on uniform parts only).
    """
    n, n_b = points.shape[0], theta.size
    k = np.bincount(tri.ravel(), minlength=n)
    pairs = np.unique(_starved_crowded_pairs(tri, k, theta, free)[0], axis=0)   # (b, q)
    if pairs.size == 0:
        return points, tri, np.zeros(0, dtype=np.int64)
    ideal = np.full(n, 6.0)
    ideal[:n_b] = theta / math.radians(60.0)
    is_q = np.zeros(n, dtype=bool)
    is_q[pairs[:, 1]] = True
    stars = np.flatnonzero(is_q[tri].any(axis=1))       # every candidate's star
    used = np.zeros(n, dtype=bool)
    tri = tri.copy()
    extra, split = [], []
    for b, q in pairs:
        if used[b] or used[q]:
            continue
        star = stars[(tri[stars] == q).any(axis=1)]
        # the ring of q, counter-clockwise: rotate each star triangle to q first
        t = tri[star]
        col = np.argmax(t == q, axis=1)
        rot = t[np.arange(t.shape[0])[:, None], (col[:, None] + np.arange(3)) % 3]
        nxt = dict(zip(rot[:, 1].tolist(), zip(rot[:, 2].tolist(), star.tolist())))
        if b not in nxt or len(nxt) != star.size:
            continue                                        # q not inside, or b not in order
        ring, tris, v = [], [], int(b)
        for _ in range(star.size):
            ring.append(v)
            v, ti = nxt.get(v, (None, None))
            tris.append(ti)
            if v is None:
                break
        if v != b or len(ring) != star.size:
            continue                                        # q on the boundary
        m = len(ring)
        opposite = [m // 2, (m + 1) // 2]
        j = min(opposite, key=lambda i: k[ring[i]] - ideal[ring[i]])
        if (used[ring]).any():
            continue
        r = points[ring]
        q2 = n + len(extra)
        # q keeps ring[0..j], the new vertex takes ring[j..m-1, 0]
        side1, side2 = r[:j + 1], np.concatenate([r[j:], r[:1]])
        p1 = 0.5 * (points[q] + side1.mean(axis=0))
        p2 = 0.5 * (points[q] + side2.mean(axis=0))
        new = [(q, ring[i], ring[i + 1]) for i in range(j)]
        new += [(q2, ring[i], ring[(i + 1) % m]) for i in range(j, m)]
        new += [(q, ring[j], q2), (q2, ring[0], q)]
        xy = np.concatenate([points, np.array(extra).reshape(-1, 2), p2[None]])
        xy[q] = p1
        nt = np.array(new, dtype=tri.dtype)
        if (_signed(xy, nt) <= 0).any():
            continue
        points = points.copy()
        points[q] = p1
        extra.append(p2)
        tri[tris] = nt[:m]
        tri = np.concatenate([tri, nt[m:]])
        used[ring] = True
        used[q] = True
        split.append(q)
    if split:
        points = np.concatenate([points, np.array(extra)])
    return points, tri, np.array(split, dtype=np.int64)


def _starved_crowded_pairs(tri: np.ndarray, k: np.ndarray, theta: np.ndarray,
                           free: np.ndarray):
    """The pairs of a triangle's boundary point ``b`` whose ``k`` (V,)
    triangles take ``SPLIT_ANGLE`` or more each of its angle ``theta`` (B,)
    radians and a vertex ``q`` of that triangle in ``SPLIT_VALENCE`` or more
    triangles, ``free`` (V,) bool: the pairs (P, 2) int64 ``(b, q)`` and
    their triangles (P,) int64 (a pair once per triangle it shares)."""
    n_b = theta.size
    u = tri.ravel()
    owner = np.repeat(np.arange(tri.shape[0]), 3)
    nb = (u < n_b) & (theta[np.minimum(u, n_b - 1)] / np.maximum(k[u], 1)
                      >= math.radians(SPLIT_ANGLE))
    # (triangle, its three vertices) at each such boundary point
    rows = owner[nb]
    cand = tri[rows]
    crowd = ((k[cand] >= SPLIT_VALENCE) & free[cand]).ravel()
    pairs = np.stack([np.repeat(u[nb], 3), cand.ravel()], 1)[crowd]
    return pairs, np.repeat(rows, 3)[crowd]


def _split_boundary_fans(points: np.ndarray, tri: np.ndarray, bs: BoundarySample,
                         movable: np.ndarray, guard=None, crowd=None):
    """Give boundary points whose corner score (:func:`_corner_scores`) is
    still below ``REPAIR_SCORE`` a new boundary point beside them, in up to
    ``FAN_ROUNDS`` rounds (:func:`_split_fans_once`).

    ``crowd`` (V,) bool, the vertices :func:`_split_crowded` may split
    (None: none), is for the last, trial round.  Returns the points, the
    triangles, the boundary sample (the new points appended to it: every
    interior index moves up by their number) and the ``movable`` flags
    (False for the new points).
    """
    for _ in range(FAN_ROUNDS):
        step = _split_fans_once(points, tri, bs, movable, guard)
        if step is None:
            break
        n_b = bs.points.shape[0]
        points, tri, bs, movable, _ = step
        if crowd is not None:
            crowd = _shifted(crowd, n_b, bs.points.shape[0] - n_b)
    # what is left (a corner of 90-100 degrees in two triangles beside an
    # interior vertex in seven): split where the interior vertex may take an
    # eighth triangle, which the repair then spreads; kept for the defects
    # whose two rings end better than the defect was (_fixes_kept), if the
    # mesh's worst score does not fall
    theta = _interior_angles(bs)[0]
    only = None
    for _ in range(2):
        step = _split_fans_once(points, tri, bs, movable, guard, loose=True, only=only)
        if step is None:
            break
        p2, t2, b2, mov2, done = step
        theta2 = _interior_angles(b2)[0]
        t2, p2 = _repair(p2, t2, mov2, guard, theta2)
        if crowd is not None:
            # a starved point beside a crowded vertex the repair left: split
            # that vertex (:func:`_split_crowded`; ``crowd`` (V,) bool the
            # points it may split, band points of a uniform part)
            free = np.zeros(p2.shape[0], dtype=bool)
            n_b = bs.points.shape[0]
            own = _shifted(crowd, n_b, b2.points.shape[0] - n_b)
            free[:own.size] = own
            p2, t2, mov2 = _split_crowded_repaired(p2, t2, mov2, free & mov2, guard, theta2)
        better = _fixes_kept(tri, points.shape[0], theta, t2, p2.shape[0], theta2, done)
        if better.all():
            if _worst_score(p2, t2, theta2) >= _worst_score(points, tri, theta) - 1e-12:
                points, tri, bs, movable = p2, t2, b2, mov2
            break
        if not better.any():
            break
        only = done[better]
    return points, tri, bs, movable


def _fixes_kept(tri: np.ndarray, n: int, theta: np.ndarray, t2: np.ndarray, n2: int,
                theta2: np.ndarray, done: np.ndarray) -> np.ndarray:
    """Which fixes of the trial fan split to keep (D,) bool, one per defect
    ``done`` (D,) int64: those whose two rings (in ``t2``) end better than
    the defect was, every vertex there whose triangle count changed (the
    new points, the defect itself always) above the defect's score before,
    and no boundary point left starved beside a crowded vertex
    (:func:`_starved_beside_crowded`, which :func:`_split_crowded` mends: a
    small circle's ring one point short).  A vertex the split and the repair
    left in as many triangles (already worse than the defect, or a sharp
    corner's lone triangle) does not count, nor does any vertex in one
    triangle.  ``tri`` (T, 3) of ``n`` vertices with ``theta`` (B,) is the
    mesh before; ``t2`` (T2, 3) of ``n2`` with ``theta2`` (B2,) after: the
    new boundary points after the old ones, the interior moved up by their
    number, points the repair's splits added last."""
    n_b, m = theta.size, theta2.size - theta.size
    k = np.bincount(tri.ravel(), minlength=n)
    k2 = np.bincount(t2.ravel(), minlength=n2)
    before = _corner_scores(theta[done], k[done])
    k_old = np.full(n2, -1)                         # (-1: a new point)
    k_old[:n_b] = k[:n_b]
    k_old[n_b + m:n + m] = k[n_b:]
    counted = (k2 != k_old) & (k2 > 1)
    counted[done] = k2[done] > 1
    score2 = np.where(counted, _corner_scores(_vertex_angles(theta2, n2), k2), np.inf)
    owner = np.full(n2, -1)
    owner[done] = np.arange(done.size)
    for _ in range(2):                              # two rings round each defect
        at = owner[t2].max(axis=1)
        hit = at >= 0
        np.maximum.at(owner, t2[hit].ravel(), np.repeat(at[hit], 3))
    worst = np.full(done.size, np.inf)
    np.minimum.at(worst, owner[owner >= 0], score2[owner >= 0])
    starved = _starved_beside_crowded(t2, theta2, n2)
    worst[owner[starved & (owner >= 0)]] = -np.inf
    return worst > before + 1e-9


def _shifted(flags: np.ndarray, n_b: int, m: int) -> np.ndarray:
    """Per-vertex ``flags`` after ``m`` boundary points were appended to the
    ``n_b`` (False for them; every later index moves up by ``m``)."""
    return np.concatenate([flags[:n_b], np.zeros(m, dtype=flags.dtype), flags[n_b:]])


def _starved_beside_crowded(tri: np.ndarray, theta: np.ndarray, n: int) -> np.ndarray:
    """Vertices (V,) bool of triangles that have a boundary point whose
    triangles take ``SPLIT_ANGLE`` or more each of its angle ``theta`` (B,)
    and an interior vertex in ``SPLIT_VALENCE`` or more
    (:func:`_starved_crowded_pairs`, as :func:`_split_crowded` looks for)."""
    k = np.bincount(tri.ravel(), minlength=n)
    rows = _starved_crowded_pairs(tri, k, theta, np.arange(n) >= theta.size)[1]
    out = np.zeros(n, dtype=bool)
    out[tri[rows].ravel()] = True
    return out


def _fans(tri: np.ndarray, n: int, centre: np.ndarray, first: np.ndarray, width: int):
    """The fans of vertices ``centre`` (C,) counter-clockwise from their
    neighbour ``first`` (C,): triangles (C, width) and neighbours
    (C, width + 1), int64, -1 past a fan's end (or where it has a gap)."""
    is_c = np.zeros(n, dtype=bool)
    is_c[centre] = True
    rows, col = np.nonzero(is_c[tri])
    c = tri[rows, col]
    a = tri[rows, (col + 1) % 3]
    b = tri[rows, (col + 2) % 3]
    key = c.astype(np.int64) * n + a
    order = np.argsort(key, kind="stable")
    key, rows, b = key[order], rows[order], b[order]
    fan_t = np.full((centre.size, width), -1, dtype=np.int64)
    fan_w = np.full((centre.size, width + 1), -1, dtype=np.int64)
    fan_w[:, 0] = first
    cur = first.astype(np.int64)
    for i in range(width):                      # (a fan's few triangles)
        q = centre.astype(np.int64) * n + cur
        pos = np.minimum(np.searchsorted(key, q), max(key.size - 1, 0))
        hit = (cur >= 0) & (key.size > 0) & (key[pos] == q)
        fan_t[hit, i] = rows[pos[hit]]
        cur = np.where(hit, b[pos], -1)
        fan_w[hit, i + 1] = cur[hit]
    return fan_t, fan_w


def _split_fans_once(points, tri, bs, movable, guard, loose: bool = False, only=None):
    """One round of :func:`_split_boundary_fans`, or None if nothing changed.

    A boundary point ``P`` in ``k`` triangles (its fan ``w_0 .. w_k``
    counter-clockwise: ``w_0`` its successor ``R`` on the boundary, ``w_k``
    its predecessor ``L``) whose score is below ``REPAIR_SCORE`` (a straight
    point in four triangles: 45 degrees each; a 140-degree corner in three)
    cannot hand a triangle on where its neighbours are settled: the boundary
    beside it has one point fewer than the row of interior points next to
    it.  A new boundary point on one of its edges (a line or an arc) takes
    the fan triangles on that side of ``w_j`` and shares the new triangle
    with ``P`` and ``w_j``:

    - ``B`` on ``P -> R``: ``(B, w_i, w_i+1)`` for ``i < j``, ``(P, B, w_j)``:
      ``P`` keeps ``k - j + 1`` triangles, ``B`` (180 degrees) gets ``j + 1``;
    - ``B'`` on ``L -> P``, mirrored;
    - both (a corner in two triangles: one is its bound): ``P`` keeps
      ``(P, B, B')``, ``(B, w_j, B')`` joins the two halves.

    ``w_j`` gains a triangle; a straight point's four become three and three.
    A new point sits at its edge's middle, or it and ``P`` (or it and the
    neighbour beyond it) slide to thirds of their span (:func:`_slidable`
    points only).  Each defect takes the side, ``j`` and placing with the
    best worst score of the vertices whose triangles change, then the best
    smallest angle, if that beats the defect's score and leaves no new angle
    below ``FAN_MIN_ANGLE``; defects whose regions share a vertex wait for
    the next round.  The points near the changes then relax.  With
    ``loose``, an interior ``w_j`` may end in up to ``FAN_LOOSE_VALENCE``
    triangles whatever its score (for :func:`_repair_valence` to spread);
    ``only`` (D,) int limits the defects to those boundary points.  Returns
    the points, triangles, boundary sample (the new points appended),
    movable flags and the defects (C,) int64 split.
    """
    n_b, n = bs.points.shape[0], points.shape[0]
    theta, nxt, prv = _interior_angles(bs)
    angle = _vertex_angles(theta, n)
    k = np.bincount(tri.ravel(), minlength=n)
    score = _corner_scores(angle, k)
    bad = np.flatnonzero((score[:n_b] < REPAIR_SCORE) & (k[:n_b] > 1))
    if only is not None:
        bad = np.intersect1d(bad, only)
    if bad.size == 0:
        return None
    width = int(k[bad].max())
    fan_t, fan_w = _fans(tri, n, bad, nxt[bad], width)
    kb = k[bad]
    whole = fan_w[np.arange(bad.size), kb] == prv[bad]
    bad, fan_t, fan_w, kb = bad[whole], fan_t[whole], fan_w[whole], kb[whole]
    if bad.size == 0:
        return None
    e_in, e_out = _edges_at(bs)
    line_or_arc = np.array([s.kind in ("line", "arc") for s in bs.segments], dtype=bool)
    slide = _slidable(bs)
    # the combinations (defect, side, j, placing): side 0 puts B on P -> R,
    # 1 puts B' on L -> P, 2 both; placing 0 at the edges' middles, 1 slides
    # P, 2 slides the neighbours beyond the new points
    D = bad.size
    d, side, j, place = (x.ravel() for x in np.meshgrid(
        np.arange(D), np.arange(3), np.arange(width + 1), np.arange(3), indexing="ij"))
    P, kk = bad[d], kb[d]
    R, L = nxt[P], prv[P]
    out, inn = side != 1, side != 0
    ok = np.where(side == 0, (j >= 1) & (j <= kk),
                  np.where(side == 1, j <= kk - 1, (j >= 1) & (j <= kk - 1)))
    ok &= ~out | line_or_arc[bs.segment[e_out[P]]]
    ok &= ~inn | line_or_arc[bs.segment[e_in[P]]]
    ok &= (place != 1) | (slide[P] & (side != 2))
    ok &= (place != 2) | ((~out | slide[R]) & (~inn | slide[L]))
    d, side, j, place, P, kk, R, L, out, inn = (
        x[ok] for x in (d, side, j, place, P, kk, R, L, out, inn))
    if d.size == 0:
        return None
    # parameters along P's edges
    eo, ei = e_out[P], e_in[P]
    t_po, t_r, t_rr = bs.t0[eo], bs.t1[eo], bs.t1[e_out[R]]
    t_pi, t_l, t_ll = bs.t1[ei], bs.t0[ei], bs.t0[e_in[L]]
    third, two = 1.0 / 3.0, 2.0 / 3.0
    t_bo = np.where(place == 0, 0.5 * (t_po + t_r),
                    np.where(place == 1, t_l + two * (t_r - t_l), t_po + third * (t_rr - t_po)))
    t_bi = np.where(place == 0, 0.5 * (t_l + t_pi),
                    np.where(place == 1, t_l + third * (t_r - t_l), t_ll + two * (t_pi - t_ll)))
    t_p = np.where(side == 0, t_l + third * (t_r - t_l), t_l + two * (t_r - t_l))
    t_r2 = t_po + two * (t_rr - t_po)
    t_l2 = t_ll + third * (t_pi - t_ll)
    move_p = place == 1
    move_r = (place == 2) & out
    move_l = (place == 2) & inn
    so, si = bs.segment[eo], bs.segment[ei]
    xy_bo = _segment_points(bs, so, t_bo)
    xy_bi = _segment_points(bs, si, t_bi)
    xy_p = np.where(move_p[:, None], _segment_points(bs, so, t_p), points[P])
    xy_r = np.where(move_r[:, None], _segment_points(bs, so, t_r2), points[R])
    xy_l = np.where(move_l[:, None], _segment_points(bs, si, t_l2), points[L])
    # the new fan: slot i < k is (X_i, w_i, w_i+1); two more slots for the
    # new triangles at P (n stands for B, n + 1 for B')
    i = np.arange(width)[None, :]
    w = fan_w[d]
    lo = (i < j[:, None])
    X = np.where((side == 0)[:, None], np.where(lo, n, P[:, None]),
                 np.where((side == 1)[:, None], np.where(lo, P[:, None], n + 1),
                          np.where(lo, n, n + 1)))
    wj = w[np.arange(d.size), j]
    b, b2, none = np.full(d.size, n), np.full(d.size, n + 1), np.full(d.size, -1)
    extra1 = np.where((side == 0)[:, None], np.stack([P, b, wj], 1),
                      np.where((side == 1)[:, None], np.stack([b2, P, wj], 1),
                               np.stack([b, wj, b2], 1)))
    extra2 = np.where((side == 2)[:, None], np.stack([P, b, b2], 1),
                      np.stack([none, none, none], 1))
    new = np.concatenate([np.stack([X, w[:, :-1], w[:, 1:]], axis=2),
                          extra1[:, None], extra2[:, None]], axis=1)
    valid = np.concatenate([i < kk[:, None], np.ones((d.size, 1), dtype=bool),
                            (side == 2)[:, None]], axis=1)
    n_new = width + 2
    # ... and the triangles of a sliding neighbour (those not in P's fan)
    for F, move in ((R, move_r), (L, move_l)):
        f_t, _ = _fans(tri, n, F, nxt[F], int(k[F].max()))
        in_p = (f_t[:, :, None] == fan_t[d][:, None, :]).any(axis=2)
        f_valid = (f_t >= 0) & ~in_p & move[:, None]
        new = np.concatenate([new, np.where(f_valid[:, :, None], tri[np.maximum(f_t, 0)], -1)],
                             axis=1)
        valid = np.concatenate([valid, f_valid], axis=1)

    def xy(v):
        out = points[np.clip(v, 0, n - 1)]
        for x, at in ((n, xy_bo), (n + 1, xy_bi), (P, xy_p), (R, xy_r), (L, xy_l)):
            x = np.asarray(x)
            same = v == (x[:, None] if x.ndim else x)
            out = np.where(same[..., None], at[:, None], out)
        return out

    low = _star_angles(xy(new[..., 0]), xy(new[..., 1]), xy(new[..., 2]))
    # (a fan triangle that P keeps unmoved is as it was: before the last
    # angle pass, perhaps below FAN_MIN_ANGLE)
    kept = np.zeros(valid.shape, dtype=bool)
    kept[:, :width] = (X == P[:, None]) & ~move_p[:, None]
    low = np.where(valid & ~kept, low, 180.0).min(axis=1)
    # the scores after: P, the new points (180 degrees) and w_j changed
    k_p = np.where(side == 0, kk - j + 1, np.where(side == 1, j + 1, 1))
    k_bo = np.where(side == 0, j + 1, j + 2)
    k_bi = np.where(side == 1, kk - j + 1, kk - j + 2)
    s_wj = _corner_scores(angle[wj], k[wj] + 1)
    if loose:
        s_wj = np.where((wj >= n_b) & (k[wj] + 1 <= FAN_LOOSE_VALENCE), 1.0, s_wj)
    after = np.minimum(_corner_scores(angle[P], k_p), s_wj)
    after = np.minimum(after, np.where(out, _corner_scores(np.pi, k_bo), 1.0))
    after = np.minimum(after, np.where(inn, _corner_scores(np.pi, k_bi), 1.0))
    good = (after > score[P] + 1e-9) & (low >= FAN_MIN_ANGLE)
    if not good.any():
        return None
    c = np.flatnonzero(good)
    c = c[np.lexsort((-low[c], -np.round(after[c], 9), d[c]))]
    c = c[np.r_[True, d[c][1:] != d[c][:-1]]]              # each defect's best
    # defects whose regions share a vertex: the worst first, the rest wait
    c = c[np.argsort(score[P[c]], kind="stable")]
    region = np.where(valid[c][:, :, None], new[c], -1).reshape(c.size, -1)
    region = np.concatenate([region, np.stack([R[c], L[c]], 1)], axis=1)
    real = (region >= 0) & (region < n)
    first = np.full(n, c.size)
    np.minimum.at(first, region[real], np.nonzero(real)[0])
    take = (~real | (first[np.clip(region, 0, n - 1)] == np.arange(c.size)[:, None])).all(axis=1)
    c = c[take]
    # the new boundary points, numbered as BoundarySample.split numbers them
    split_edge = np.concatenate([eo[c][out[c]], ei[c][inn[c]]])
    split_t = np.concatenate([t_bo[c][out[c]], t_bi[c][inn[c]]])
    m = split_edge.size
    by_edge = np.argsort(split_edge, kind="stable")
    new_id = np.empty(m, dtype=np.int64)
    new_id[by_edge] = n_b + np.arange(m)
    bo_id = np.full(c.size, -1, dtype=np.int64)
    bi_id = np.full(c.size, -1, dtype=np.int64)
    n_out = int(out[c].sum())
    bo_id[out[c]] = new_id[:n_out]
    bi_id[inn[c]] = new_id[n_out:]
    bs2 = bs.split(split_edge[by_edge], at=split_t[by_edge])
    moved = np.concatenate([P[c][move_p[c]], R[c][move_r[c]], L[c][move_l[c]]])
    if moved.size:
        bs2 = _slid(bs2, moved,
                    np.concatenate([t_p[c][move_p[c]], t_r2[c][move_r[c]], t_l2[c][move_l[c]]]),
                    np.concatenate([xy_p[c][move_p[c]], xy_r[c][move_r[c]],
                                    xy_l[c][move_l[c]]]))
    points2 = np.concatenate([bs2.points, points[n_b:]])
    tri2 = np.where(tri >= n_b, tri + m, tri)
    nc = new[c][:, :n_new]
    ids = np.where(nc == n, bo_id[:, None, None],
                   np.where(nc == n + 1, bi_id[:, None, None], np.where(nc >= n_b, nc + m, nc)))
    vc = valid[c][:, :n_new]
    fan_rows = fan_t[d[c]][vc[:, :width]]
    tri2[fan_rows] = ids[:, :width][vc[:, :width]]
    added = ids[:, width:][vc[:, width:]]
    tri2 = np.concatenate([tri2, added])
    movable2 = _shifted(movable, n_b, m)
    # the points within two rings of the changes relax
    near = np.zeros(points2.shape[0], dtype=bool)
    near[tri2[np.concatenate([fan_rows, tri.shape[0] + np.arange(added.shape[0])])]] = True
    for _ in range(2):
        near[tri2[near[tri2].any(axis=1)].ravel()] = True
    points2 = _relax(points2, tri2, movable2 & near, guard)
    return points2, tri2, bs2, movable2, P[c]


def _segment_points(bs: BoundarySample, seg: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points (C, 2) at parameters ``t`` (C,) of segments ``seg`` (C,)."""
    out = np.empty((t.size, 2))
    for s in np.unique(seg).tolist():               # one call per segment
        sel = seg == s
        out[sel] = bs.segments[s].at(t[sel])
    return out


def _star_angles(x: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest angle (degrees) of each triangle ``(x, a, b)`` (all (..., 2)),
    or -1 where it is not counter-clockwise: (...,) float64."""
    p = np.stack([x, a, b], axis=-2)                                # (..., 3, 2)
    u = np.roll(p, -1, axis=-2) - p
    w = np.roll(p, 1, axis=-2) - p
    cross = u[..., 0] * w[..., 1] - u[..., 1] * w[..., 0]
    ang = np.degrees(np.arctan2(np.abs(cross), (u * w).sum(-1)).min(axis=-1))
    return np.where(cross[..., 0] > 0, ang, -1.0)


class _Apexes:
    """The outline's small input angles (see :data:`APEX_ANGLE`).

    Built from the first boundary sample: its points at segment starts are
    the input vertices, and their indices never change as edges are split
    (new points are appended).  ``at_start`` / ``at_end`` (S,) give the apex
    point at each segment's start / end, or -1.
    """

    def __init__(self, bs: BoundarySample) -> None:
        theta = _interior_angles(bs)[0]
        n_s = len(bs.segments)
        self.at_start = np.full(n_s, -1, dtype=np.int64)
        self.at_end = np.full(n_s, -1, dtype=np.int64)
        first = np.flatnonzero(bs.t0 == 0)                  # an edge leaving a vertex
        vertex = bs.edges[first, 0]
        entering = np.empty(bs.points.shape[0], dtype=np.int64)
        entering[bs.edges[:, 1]] = np.arange(bs.edges.shape[0])
        angle = np.minimum(theta[vertex], 2 * np.pi - theta[vertex])
        small = angle < np.radians(APEX_ANGLE)
        self.at_start[bs.segment[first[small]]] = vertex[small]
        self.at_end[bs.segment[entering[vertex[small]]]] = vertex[small]
        self.points = bs.points[vertex[small]]
        self.angles = np.degrees(angle[small])
        self.lengths = np.array([s.length for s in bs.segments])

    def split_parameters(self, bs: BoundarySample, which: np.ndarray) -> np.ndarray | None:
        """Where to split the edges ``which`` (unique, sorted): the middle, or
        for an edge at an apex the power of two (in the case's length unit)
        nearest half its length, measured from the apex along the segment,
        so both segments at an apex share their vertices' radii."""
        if self.points.shape[0] == 0:
            return None
        t0, t1 = bs.t0[which], bs.t1[which]
        seg = bs.segment[which]
        at = 0.5 * (t0 + t1)
        length = self.lengths[seg]
        shell = 2.0 ** np.round(np.log2(np.maximum(0.5 * (t1 - t0) * length, 1e-300)))
        from_start = (t0 == 0) & (self.at_start[seg] >= 0)
        from_end = (t1 == 1) & (self.at_end[seg] >= 0) & ~from_start
        at = np.where(from_start, shell / length, at)
        return np.where(from_end, 1 - shell / length, at)

    def protected(self, bs: BoundarySample, pts: np.ndarray, tri: np.ndarray) -> np.ndarray:
        """Which triangles (T,) have their shortest edge between the two
        segments of an apex: thin because the apex is, whatever refinement
        does."""
        out = np.zeros(tri.shape[0], dtype=bool)
        if self.points.shape[0] == 0 or tri.shape[0] == 0:
            return out
        n_b = bs.points.shape[0]
        seg_out = np.empty(n_b, dtype=np.int64)
        seg_in = np.empty(n_b, dtype=np.int64)
        seg_out[bs.edges[:, 0]] = bs.segment
        seg_in[bs.edges[:, 1]] = bs.segment
        p = pts[tri]
        side = np.hypot(*(np.roll(p, -1, axis=1) - p).transpose(2, 0, 1))   # (T, 3)
        k = side.argmin(axis=1)
        rows = np.arange(tri.shape[0])
        a, b = tri[rows, k], tri[rows, (k + 1) % 3]
        both = (a < n_b) & (b < n_b)
        a, b = np.where(both, a, 0), np.where(both, b, 0)
        for sa in (seg_in[a], seg_out[a]):
            for sb in (seg_in[b], seg_out[b]):
                e, s = self.at_end[sa], self.at_start[sb]
                out |= (sa != sb) & (e >= 0) & (e == s)
                e, s = self.at_end[sb], self.at_start[sa]
                out |= (sa != sb) & (e >= 0) & (e == s)
        return out & both

    def describe(self, at: np.ndarray, near: float) -> str:
        """What is at point ``at`` (2,): the angle of an apex within ``near``."""
        if self.points.shape[0]:
            d = np.hypot(*(self.points - at).T)
            i = int(d.argmin())
            if d[i] <= near:
                return f"two of its segments meet there at {self.angles[i]:.3g} degrees"
        return "a feature far below the size"


class _Band:
    """The boundary band: boundary points, band points and fixed context points.

    Point indices in ``tri``: ``[0, B)`` boundary, ``[B, B + K)`` band, then
    the context (core lattice points that never move).
    """

    def __init__(self, bs, band, movable, context, guard, corners, field=None,
                 spacing=None) -> None:
        self.bs = bs
        self.field = field
        self.guard = guard
        self.corners = corners
        # each seeded corner's two boundary neighbours (:meth:`_reguard`)
        _, nxt, prev = _interior_angles(bs)
        self.corner_nb = np.stack([nxt[corners], prev[corners]], axis=1)
        self.band = band
        self.movable = movable
        self.context = context
        self.tri = np.zeros((0, 3), dtype=np.int64)
        # the bounds that make every triangulation end (see MIN_EDGE)
        self.apexes = _Apexes(bs)
        start = bs.points.shape[0] + band.shape[0] + context.shape[0]
        self.max_points = MAX_POINTS * start + MIN_POINTS
        self.work, self.max_work = 0, WORK * start + MIN_WORK
        self.min_edge = MIN_EDGE * float(np.ptp(bs.points, axis=0).max())
        self.spacing = spacing

    def _delaunay(self, pts: np.ndarray) -> np.ndarray:
        """:func:`_delaunay`, counted against the bounds."""
        self.work += pts.shape[0]
        if pts.shape[0] > self.max_points or self.work > self.max_work:
            raise self._runaway(self.bs, "needs ever more points")
        return _delaunay(pts)

    def _split(self, which: np.ndarray) -> None:
        """Split boundary edges: at the middle, or on the shells of an apex."""
        which = np.unique(which)
        bs = self.bs.split(which, self.apexes.split_parameters(self.bs, which))
        new = np.concatenate([which, np.arange(self.bs.edges.shape[0], bs.edges.shape[0])])
        length = np.hypot(*(bs.points[bs.edges[new, 1]] - bs.points[bs.edges[new, 0]]).T)
        if length.min() < self.min_edge:
            raise self._runaway(bs, "splits the boundary without end")
        self.bs = bs
        self._reguard()

    def _reguard(self) -> None:
        """Fit the guard to corners whose edges refinement has split.

        A seeded corner's guard holds the circle of its triangle over its
        first two neighbours (and the flanks beside it).  Once a circumcentre
        encroaches one of its edges and that edge is split, the corner's
        triangle is the smaller one over its new neighbours, and the old
        circles would keep refinement out of the gap between the two chords:
        a triangle of three boundary points there, the old neighbour and the
        two new ones, kept its 16 degrees.  The corner's circle becomes the
        new chord's and its flank circles go.
        """
        c = self.corners
        if c.size == 0:
            return
        edges = self.bs.edges
        nxt = np.empty(self.bs.points.shape[0], dtype=np.int64)
        prev = np.empty_like(nxt)
        nxt[edges[:, 0]] = edges[:, 1]
        prev[edges[:, 1]] = edges[:, 0]
        nb = np.stack([nxt[c], prev[c]], axis=1)
        moved = (nb != self.corner_nb).any(axis=1)
        if not moved.any():
            return
        self.corner_nb = nb
        centre, radius, owner = (a.copy() for a in self.guard)
        s = c.size
        p = self.bs.points
        at = np.flatnonzero(moved)
        centre[at] = 0.5 * (p[nb[at, 0]] + p[nb[at, 1]])
        radius[at] = 0.5 * np.hypot(*(p[nb[at, 0]] - p[nb[at, 1]]).T)
        keep = np.ones(owner.size, dtype=bool)
        keep[s:] = ~moved[owner[s:]]
        self.guard = (centre[keep], radius[keep], owner[keep])

    def _runaway(self, bs, what: str) -> TriangulationError:
        """The located error for a triangulation that would not end: at the
        shortest boundary edge, where the splitting concentrates."""
        length = np.hypot(*(bs.points[bs.edges[:, 1]] - bs.points[bs.edges[:, 0]]).T)
        e = int(length.argmin())
        segment = bs.segments[int(bs.segment[e])]
        at = 0.5 * (bs.points[bs.edges[e, 0]] + bs.points[bs.edges[e, 1]])
        cause = self.apexes.describe(at, 3 * float(length[e]) + 0.1 * (self.spacing or 0.0))
        h = "" if self.spacing is None else f", the coarse spacing is {self.spacing:.3g}"
        return TriangulationError(
            f"the coarse triangulation {what} near ({at[0]:.6g}, {at[1]:.6g}): "
            f"{cause}; its boundary edges there are down to {length[e]:.3g}{h}. "
            f"Widen or round off that feature, or leave it out", segment.key)

    def points(self) -> np.ndarray:
        return np.concatenate([self.bs.points, self.band, self.context])

    def conform(self) -> None:
        """Split boundary edges until the Delaunay triangulation has them all."""
        for _ in range(RECOVERY_ROUNDS):
            pts = self.points()
            tri = self._delaunay(pts)
            missing = _missing_edges(tri, self.bs.edges, pts.shape[0])
            if missing.size == 0:
                self.tri = _inside_triangles(self.bs, pts, tri)
                return
            self._split(missing)
            # band points now too close to the refined boundary would block it
            dist, local = boundary_distance(self.bs, self.band)
            ok = dist > 0.5 * local
            self.band, self.movable = self.band[ok], self.movable[ok]
        raise self._runaway(self.bs, "cannot recover the boundary")

    def _band_triangles(self) -> np.ndarray:
        return (self.tri < self.bs.points.shape[0] + self.band.shape[0]).any(axis=1)

    def refine(self, h: float) -> None:
        """Circumcentre insertion for small-angle or oversized band triangles."""
        from scipy.spatial import cKDTree

        rounds = REFINE_ROUNDS if self.field is None else GRADED_REFINE_ROUNDS
        # triangles (of self.tri) found good and unchanged since: a triangle's
        # badness is its own (its corners, the field), so each round looks
        # only at the triangles the last one made
        good = np.zeros(self.tri.shape[0], dtype=bool)
        for _ in range(rounds):
            pts = self.points()
            look = np.flatnonzero(self._band_triangles() & ~good)
            tri = self.tri[look]
            ang = np.degrees(_angles(pts, tri).min(axis=1))
            centre, radius = _circumcentres(pts, tri)
            if self.field is None:
                bound = h
            else:
                bound = self.field(pts[tri].mean(axis=1))
            # (the thin triangles inside an apex are as good as it allows)
            sharp = (ang < MIN_ANGLE) & ~self.apexes.protected(self.bs, pts, tri)
            bad = sharp | (radius > 0.8 * bound)
            good[look[~bad]] = True
            if not bad.any():
                return
            if self.field is not None:
                # (an off-centre's own scale is its distance to the short
                # edge's ends, not the skinny triangle's circumradius)
                centre, radius = _off_centres(pts, tri, centre, radius, ang)
            idx = np.flatnonzero(bad)
            idx = idx[np.argsort(ang[idx], kind="stable")]    # worst first
            c, r = centre[idx], radius[idx]
            # a centre that encroaches a boundary edge splits that edge instead
            enc = _encroached(self.bs, c)
            split = np.unique(enc[enc >= 0])
            c, r = c[enc < 0], r[enc < 0]
            if c.shape[0]:
                ok = inside(self.bs, c)
                dist, _ = boundary_distance(self.bs, c)
                if self.field is not None:
                    dist = np.minimum(dist, self.field.reach(c))
                ok &= dist < SMOOTH_BAND * h
                ok &= ~_guarded(self.guard, c)
                c, r = c[ok], r[ok]
            # an independent set: no two new points closer than half the
            # smaller circumradius (the worse triangle, listed first, wins)
            ok = _drop_later_of_close(c, 0.5 * r, np.minimum)
            c, r = c[ok], r[ok]
            # ... and none almost on an existing point (scaled to its triangle)
            if c.shape[0]:
                d, _ = cKDTree(pts).query(c)
                c = c[d > 0.2 * r]
            if split.size:
                self._split(split)
            if c.shape[0] == 0 and split.size == 0:
                return
            n_old = self.bs.points.shape[0] + self.band.shape[0]
            self.band = np.concatenate([self.band, c])
            self.movable = np.concatenate([self.movable, np.ones(c.shape[0], dtype=bool)])
            # without a boundary split the new points go into the present
            # triangulation (its boundary edges stay); else afresh
            kept = None if split.size else self._insert(n_old, c.shape[0])
            if kept is None:
                self.conform()
                good = np.zeros(self.tri.shape[0], dtype=bool)
            else:
                good = np.concatenate([good[kept],
                                       np.zeros(self.tri.shape[0] - int(kept.sum()), dtype=bool)])

    def _insert(self, start: int, count: int) -> np.ndarray | None:
        """Put the band's last ``count`` points (point ids from ``start``)
        into ``self.tri`` by :func:`_delaunay_with`; returns which of the old
        triangles (T,) bool are kept, first and in order, or None where it
        cannot (``self.tri`` is then unchanged)."""
        pts = self.points()
        self.work += count
        if pts.shape[0] > self.max_points or self.work > self.max_work:
            raise self._runaway(self.bs, "needs ever more points")
        tri = np.where(self.tri >= start, self.tri + count, self.tri)
        got = _delaunay_with(pts, tri, np.arange(start, start + count))
        if got is None:
            return None
        self.tri, kept = got
        return kept

    def unload(self) -> None:
        """Drop a band point beside each boundary point that carries too many
        triangles for its angle, and re-triangulate.

        Next to a corner's lone triangle the band's first row of points is
        out of step with the boundary points (it came from a lattice that
        knows nothing of the corner), and a boundary point there gets four
        triangles on a straight line: 45-degree quads.  Without its nearest
        band neighbour the point's fan closes over the gap with one triangle
        fewer; no flip can do that without moving the surplus elsewhere.
        """
        for _ in range(UNLOAD_ROUNDS):
            n_b, n_band = self.bs.points.shape[0], self.band.shape[0]
            pts = self.points()
            tri = self.tri
            theta, nxt, prev = _interior_angles(self.bs)
            k = np.bincount(tri.ravel(), minlength=pts.shape[0])
            # only beside a seeded corner: elsewhere the flips hand a surplus inwards
            beside = np.zeros(n_b, dtype=bool)
            beside[nxt[self.corners]] = beside[prev[self.corners]] = True
            bad = np.flatnonzero((_corner_scores(theta, k[:n_b]) < REPAIR_SCORE) & beside)
            if bad.size == 0:
                return
            # each defect's nearest movable band neighbour
            e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
            e = e[np.isin(e[:, 0], bad) & (e[:, 1] >= n_b) & (e[:, 1] < n_b + n_band)]
            e = e[self.movable[e[:, 1] - n_b]]
            if e.shape[0] == 0:
                return
            d = np.hypot(*(pts[e[:, 0]] - pts[e[:, 1]]).T)
            order = np.lexsort((d, e[:, 0]))
            e = e[order]
            first = np.r_[True, e[1:, 0] != e[:-1, 0]]
            gone = np.zeros(pts.shape[0], dtype=bool)
            gone[e[first, 1]] = True
            drop = gone[n_b:n_b + n_band]
            self.band, self.movable = self.band[~drop], self.movable[~drop]
            # a Delaunay triangulation changes only in the removed points'
            # stars: re-triangulate those, not the whole band
            tri = _delaunay_without(pts, self.tri, gone)
            if tri is None:
                self.conform()
            else:
                self.tri = (np.cumsum(~gone) - 1)[tri]

    def smooth(self, h: float) -> None:
        """Laplacian smoothing of the movable band points, re-triangulated
        after every ``SMOOTH_STEPS`` steps (moves are a fraction of a spacing,
        so the connectivity in between stays valid)."""
        n_b = self.bs.points.shape[0]
        for step in range(SMOOTH_ROUNDS):
            pts = self.points()
            tri = self.tri
            e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
            n = pts.shape[0]
            # every edge at a band point is interior, so it is listed twice
            # (once per triangle, both ways): plain means are unbiased
            deg = np.bincount(e[:, 0], minlength=n).astype(np.float64)
            sx = np.bincount(e[:, 0], weights=pts[e[:, 1], 0], minlength=n)
            sy = np.bincount(e[:, 0], weights=pts[e[:, 1], 1], minlength=n)
            target = np.stack([sx, sy], axis=1) / np.maximum(deg, 1)[:, None]
            moved = np.where(self.movable[:, None], target[n_b:n_b + self.band.shape[0]],
                             self.band)
            ok = inside(self.bs, moved)
            dist, local = boundary_distance(self.bs, moved)
            ok &= dist > 0.3 * local
            # (a fixed point stays where it is, guarded or not)
            ok[self.movable] &= ~_guarded(self.guard, moved[self.movable])
            self.band = np.where(ok[:, None], moved, self.band)
            if (step + 1) % SMOOTH_STEPS == 0 or step == SMOOTH_ROUNDS - 1:
                self.conform()
                n_b = self.bs.points.shape[0]
