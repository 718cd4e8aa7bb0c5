"""Coarse vertex scores of random quality outlines (issue 13 item 3).

A coarse vertex with ``k`` triangles in an angle ``A`` caps the scaled
Jacobian of its quads at ``sin(A / k)`` whatever the smoothing does
(:func:`quadmesh.input.triangulate._corner_scores`).  A straight boundary
point in four triangles (45 degrees each) that no flip chain could mend
gets a new boundary point beside it (:func:`triangulate._split_boundary_fans`);
these properties hold over seeds of :func:`star_outline` (derandomized under
``CI=true``) and the seeds that kept such a point before.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quadmesh.input import triangulate

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "bench"))
from bench_vertex_scores import coarse, vertex_scores  # noqa: E402

#: The worst vertex score (k > 1) of seeds 0-599 uniform is 0.756 (0.707
#: before: a straight point in four triangles, 14 of the 600; what is left
#: is seed 55's corner of 98 degrees in two triangles); the seeds listed
#: here are held to SEEDS_BOUND, random seeds to UNIFORM_BOUND (none of
#: the 600 below 0.72 now, 20 before).
SEEDS_BOUND = 0.75
UNIFORM_BOUND = 0.72
#: ... graded (seeds 0-99): an interior vertex of the refined part in eight
#: triangles (seed 74, as before), 45 degrees.
GRADED_BOUND = math.sin(math.radians(45.0)) - 1e-9

#: Seeds whose triangulation kept a straight boundary point in four
#: triangles after the repair (14 of 600 uniform, 16 of 100 graded; now 0
#: and 1, graded 74, beside interior vertices in eight): uniform 307
#: (vertex 59, beside a 128-degree corner in two), 570 (vertex 26), 166 (a
#: point inside an arc), and corners of 91-92 degrees in two triangles (440,
#: 471: their interior neighbour in seven takes an eighth, which the repair
#: spreads, on 440 with a crowded vertex split); graded 9, 51, 96.
UNIFORM_SEEDS = [307, 570, 166, 440, 471]
GRADED_SEEDS = [9, 51, 96]

def _coarse(seed: int, graded: bool = False):
    """The coarse triangulation the quality outline case of ``seed`` is
    built from (the bench's draw)."""
    return coarse("quality", seed, graded)[0]


def _scores(cm):
    """Each vertex's score, triangle count and whether it is a boundary
    point inside a line or an arc (180 degrees between its tangents)."""
    score, k, _, kind = vertex_scores(cm)
    return score, k, np.isin(kind, ("straight", "arc"))


def _check_triangulation(cm):
    """Counter-clockwise triangles that tile the boundary sample's polygon,
    with boundary points on their segments at their edges' parameters."""
    bs = cm.boundary
    n_b = bs.points.shape[0]
    assert np.array_equal(cm.points[:n_b], bs.points)
    assert (triangulate._signed(cm.points, cm.triangles) > 0).all()
    t = cm.triangles
    directed = np.stack([t, np.roll(t, -1, axis=1)], axis=2).reshape(-1, 2)
    key = directed[:, 0].astype(np.int64) * cm.points.shape[0] + directed[:, 1]
    back = directed[:, 1].astype(np.int64) * cm.points.shape[0] + directed[:, 0]
    assert np.unique(key).size == key.size                 # each side used once
    lone = np.sort(key[~np.isin(key, back)])
    b_key = np.sort(bs.edges[:, 0].astype(np.int64) * cm.points.shape[0] + bs.edges[:, 1])
    assert np.array_equal(lone, b_key)                     # the boundary is the sample's
    p = bs.points[bs.edges]
    polygon = 0.5 * np.sum(p[:, 0, 0] * p[:, 1, 1] - p[:, 1, 0] * p[:, 0, 1])
    area = triangulate._signed(cm.points, cm.triangles).sum()
    assert area == pytest.approx(polygon, rel=1e-12)
    # (every edge's ends on its segment at its parameters, the new ones too)
    for end, t in enumerate((bs.t0, bs.t1)):
        on_curve = triangulate._segment_points(bs, bs.segment, t)
        np.testing.assert_allclose(on_curve, bs.points[bs.edges[:, end]], atol=1e-12)


def _assert_bounds(cm, bound):
    score, k, inside = _scores(cm)
    assert not (inside & (k >= 4)).any(), np.flatnonzero(inside & (k >= 4))
    n_b = cm.boundary.points.shape[0]
    assert k[n_b:].max() <= 8
    assert score[k > 1].min() >= bound
    assert cm.min_angles().min() >= triangulate.MIN_ANGLE


@pytest.mark.parametrize("seed", UNIFORM_SEEDS)
def test_seeds_once_left_below_the_repair_score(seed):
    cm = _coarse(seed)
    _check_triangulation(cm)
    _assert_bounds(cm, SEEDS_BOUND)


@pytest.mark.parametrize("seed", GRADED_SEEDS)
def test_graded_seeds_once_left_with_a_straight_point_in_four(seed):
    cm = _coarse(seed, graded=True)
    _check_triangulation(cm)
    _assert_bounds(cm, GRADED_BOUND)


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
def test_random_outlines_keep_the_vertex_bound(seed):
    cm = _coarse(seed)
    _check_triangulation(cm)
    _assert_bounds(cm, UNIFORM_BOUND)


def test_a_fan_split_gives_a_straight_point_three_triangles(monkeypatch):
    # seed 307 has a straight point beside a 128-degree corner in two
    # triangles that keeps four triangles through the repair; the split
    # leaves it and its new neighbour three each (found by its count, not by
    # its number: another machine's rounding may number the points otherwise)
    calls = []
    real = triangulate._split_fans_once

    def spy(*args, **kw):
        out = real(*args, **kw)
        calls.append((args[2].points.shape[0], args[1], out))
        return out

    monkeypatch.setattr(triangulate, "_split_fans_once", spy)
    cm = _coarse(307)
    assert calls, "no fan split round ran"
    n_b0, tri0, step = calls[0]
    assert step is not None, "the first fan split round split nothing"
    points, tri, bs, movable, done = step
    m = bs.points.shape[0] - n_b0
    k0 = np.bincount(tri0.ravel(), minlength=n_b0)
    four = done[k0[done] == 4]
    assert m >= 1 and four.size >= 1
    k = np.bincount(tri.ravel(), minlength=points.shape[0])
    assert (k[four] == 3).all()
    new = np.arange(n_b0, n_b0 + m)
    assert (k[new] == 3).all()
    assert not movable[new].any()
    assert cm.boundary.points.shape[0] >= n_b0 + m


def test_a_fix_is_kept_whatever_its_rings_held_before():
    # a straight defect P (0) in four triangles (45 degrees each) gets a new
    # boundary point B (5) that takes two of them: P and B end in three, P's
    # fan vertex b in five.  In P's two rings a sharp corner X (3) keeps its
    # one triangle and a corner Y (4) of 69 degrees its two (worse than P
    # was): neither changed, so neither blocks the fix (both did)
    theta = np.array([math.pi, math.pi / 2, 2.0, 0.5, 1.2])     # P, R, L, X, Y
    a, b, c = 5, 6, 7
    rest = [(3, 2, c), (4, c, b), (4, b, a)]
    tri = np.array([(0, 1, a), (0, a, b), (0, b, c), (0, c, 2)] + rest)
    up = np.array([0, 1, 2, 3, 4, 6, 7, 8])                     # the interior moves up by one
    a, b, c, B = 6, 7, 8, 5
    t2 = np.array([(B, 1, a), (B, a, b), (0, B, b), (0, b, c), (0, c, 2)]
                  + [tuple(up[list(t)]) for t in rest])
    theta2 = np.append(theta, math.pi)
    done = np.array([0])
    assert triangulate._fixes_kept(tri, 8, theta, t2, 9, theta2, done).tolist() == [True]
    # ... but a vertex the fix changed that ends no better than P was does
    low = theta2.copy()
    low[B] = 2.0                                                # B in three: sin(38 degrees)
    assert triangulate._fixes_kept(tri, 8, theta, t2, 9, low, done).tolist() == [False]
