"""The geometric overlap checks against brute force.

Two triangles with ids of their own are accepted exactly when a brute-force
oracle (separating axes, point-on-segment) finds neither an overlap nor a
T-junction; corners on a small integer grid make touching, coincident and
collinear configurations common.  The grid that proposes candidate pairs
misses no overlapping pair and proposes a number of pairs linear in the
number of edges.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from quadmesh import CaseError, case_from_data, coarse_topology
from quadmesh.topology.checks import _box_pairs

corner = st.tuples(st.integers(0, 4), st.integers(0, 4))
triangle = st.tuples(corner, corner, corner)


def area2(t) -> float:
    (ax, ay), (bx, by), (cx, cy) = t
    return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)


def interiors_overlap(s, t) -> bool:
    """Separating axis test on the edge normals of two triangles (exact on integers)."""
    for poly in (s, t):
        for k in range(3):
            (ax, ay), (bx, by) = poly[k], poly[(k + 1) % 3]
            nx, ny = ay - by, bx - ax
            ps = [nx * x + ny * y for x, y in s]
            pt = [nx * x + ny * y for x, y in t]
            if max(ps) <= min(pt) or max(pt) <= min(ps):
                return False
    return True


def point_inside_edge(p, a, b) -> bool:
    cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
    dot = (p[0] - a[0]) * (b[0] - a[0]) + (p[1] - a[1]) * (b[1] - a[1])
    return cross == 0 and 0 < dot < (b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2


def t_junction(s, t) -> bool:
    return any(point_inside_edge(p, poly[k], poly[(k + 1) % 3])
               for p_poly, poly in ((s, t), (t, s)) for p in p_poly for k in range(3))


@settings(max_examples=400, deadline=None)
@given(triangle, triangle)
def test_two_triangles_against_brute_force(s, t):
    points = {i + 1: [float(x), float(y)] for i, (x, y) in enumerate(s + t)}
    data = {"divisions": 2, "points": points,
            "fans": [{"n1": [1, 4], "n2": [2, 5], "n3": [3, 6]}]}
    try:
        coarse_topology(case_from_data(data))
        accepted = True
    except CaseError as exc:
        accepted = False
        message = str(exc)
    if area2(s) == 0 or area2(t) == 0:
        assert not accepted and "zero area" in message
        return
    assert accepted == (not interiors_overlap(s, t) and not t_junction(s, t)), (s, t)
    if not accepted:
        assert "overlap" in message or "T-junction" in message, message


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 10), st.floats(0, 10), st.floats(0, 3),
                          st.floats(0, 3)), min_size=2, max_size=60))
def test_grid_pairs_contain_every_overlapping_pair(boxes):
    b = np.array(boxes)
    lo, hi = b[:, :2], b[:, :2] + b[:, 2:]
    i, j = _box_pairs(lo, hi)
    found = set(zip(i.tolist(), j.tolist()))
    assert all(a < c for a, c in found) and len(found) == i.size
    for a in range(len(b)):
        for c in range(a + 1, len(b)):
            if (lo[a] <= hi[c]).all() and (lo[c] <= hi[a]).all():
                assert (a, c) in found


@pytest.mark.parametrize("k", [1_000, 100_000])
def test_grid_pairs_grow_linearly(k):
    """Short edges spread over a square plus four long sides: ~ a few pairs each."""
    rng = np.random.default_rng(7)
    start = rng.uniform(0, np.sqrt(k), (k, 2))
    end = start + rng.uniform(-1, 1, (k, 2))
    side = np.sqrt(k)
    start = np.vstack([start, [[0, 0], [side, 0], [side, side], [0, side]]])
    end = np.vstack([end, [[side, 0], [side, side], [0, side], [0, 0]]])
    i, _ = _box_pairs(np.minimum(start, end), np.maximum(start, end))
    assert i.size < 12 * k
