"""The topology's fast paths against the plain computations they stand for.

``coarse_topology`` takes shortcuts at scale: a table for point ids, an exact
integer count instead of arctan2 sums around interior vertices, a coarse
summed-area filter before the overlap grid, timsort for keys in runs.  Each
must give what the plain computation gives, bit for bit where it is a
verdict: these tests compare them on generated input, including the nearly
straight corners and huge or tiny coordinates where a shortcut must step
aside.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from quadmesh import CaseError, coarse_topology
from quadmesh.input.model import Case, Entry
from quadmesh.topology.checks import _angle_sums, _box_cells, _boxes_near, _grid, _wraps
from quadmesh.topology.geometry import _Geometry
from quadmesh.topology.coarse import _IdLookup


def fan_case(ids, xy, triangles) -> Case:
    ids, xy = np.asarray(ids, dtype=np.int64), np.asarray(xy, dtype=float)
    order = np.argsort(ids)
    t = np.asarray(triangles, dtype=np.int64).reshape(-1, 3)
    entry = Entry(kind="fan", n1=t[:, 0].copy(), n2=t[:, 1].copy(), n3=t[:, 2].copy(),
                  cut3=t[:, 2].copy(), cut4=t[:, 2].copy(), divisions=2, layers=2,
                  key=("fans", 0))
    return Case(name="t", divisions=2, point_ids=ids[order], point_xy=xy[order],
                entries=(entry,))


def grid_case(m: int, rng, sy: float = 1.0, flat: float | None = None) -> Case:
    """A jittered m x m grid of triangles; ``flat`` puts some vertices
    within ``flat`` (relative) of the line through their neighbours."""
    n = m + 1
    x, y = np.meshgrid(np.arange(n, dtype=float), np.arange(n, dtype=float))
    x = x + 0.3 * (rng.random((n, n)) - 0.5)
    y = (y + 0.3 * (rng.random((n, n)) - 0.5)) * sy
    if flat is not None and n > 2:
        for i, j in zip(rng.integers(0, n, m), rng.integers(1, n - 1, m)):
            x[i, j] = 0.5 * (x[i, j - 1] + x[i, j + 1])
            y[i, j] = 0.5 * (y[i, j - 1] + y[i, j + 1]) + flat * sy * rng.choice([-1, 0, 1])
    ids = np.arange(1, n * n + 1).reshape(n, n)
    a, b, c, d = ids[:-1, :-1].ravel(), ids[:-1, 1:].ravel(), ids[1:, 1:].ravel(), \
        ids[1:, :-1].ravel()
    triangles = np.stack([np.r_[a, a], np.r_[b, c], np.r_[c, d]], axis=1)
    return fan_case(ids.ravel(), np.stack([x.ravel(), y.ravel()], axis=1), triangles)


def star_case(turns: float, k: int, closed: bool = True) -> Case:
    """Triangles round point 1 through ``turns`` turns, k per turn."""
    n = int(round(k * turns))
    xy = [[0.0, 0.0]] + [[(1 + 0.05 * (i // k)) * math.cos(2 * math.pi * i / k),
                          (1 + 0.05 * (i // k)) * math.sin(2 * math.pi * i / k)]
                         for i in range(n if closed else n + 1)]
    ring = len(xy) - 1
    triangles = [[1, i + 2, (i + 1) % ring + 2 if closed else i + 3] for i in range(n)]
    return fan_case(range(1, len(xy) + 1), xy, triangles)


def check_wraps(topo) -> int:
    """Every vertex _wraps settles has arctan2 sum 2 pi wraps; returns how many it left."""
    corners, xy = topo.corners, topo.vertex_xy
    wraps, doubtful = _wraps(corners, xy, _Geometry(xy, corners))
    total = _angle_sums(corners, xy, np.arange(corners.shape[0]))
    inner = np.ones(xy.shape[0], dtype=bool)
    inner[topo.boundary_edges.ravel()] = False
    settled = inner & ~doubtful
    assert np.allclose(total[settled], 2 * np.pi * wraps[settled], rtol=0, atol=1e-9)
    return int((inner & doubtful).sum())


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 9), st.integers(0, 2**32 - 1),
       st.sampled_from([1.0, 1e-5, 1e-8]),
       st.sampled_from([None, 0.0, 1e-17, 1e-13]))
def test_wraps_match_the_angle_sums(m, seed, sy, flat):
    case = grid_case(m, np.random.default_rng(seed), sy, flat)
    try:
        topo = coarse_topology(case)
    except CaseError:
        return                    # e.g. a vertex pushed onto its neighbours' line
    check_wraps(topo)


def test_wraps_leave_nearly_straight_corners_to_arctan2():
    # a strip 1e-5 high (so the zero-area test lets slivers be); V is 1e-15
    # above the interior edge PQ: the corners of P Q V turn by ~5e-16
    h = 1e-5
    xy = [[0, 0], [1, 0], [1, h], [0, h], [0.25, h / 2], [0.75, h / 2], [0.5, h / 2 + 1e-15]]
    A, B, C, D, P, Q, V = range(1, 8)
    triangles = [[A, B, Q], [A, Q, P], [A, P, D], [B, C, Q],
                 [P, Q, V], [Q, C, V], [C, D, V], [D, P, V]]
    assert check_wraps(coarse_topology(fan_case(range(1, 8), xy, triangles))) == 3


@pytest.mark.parametrize("turns, k", [(2, 5), (3, 4), (2, 7)])
def test_a_star_winding_twice_is_refused(turns, k):
    with pytest.raises(CaseError, match=r"around point 1 overlap: their angles there sum "
                                        rf"to {360 * turns:.1f} degrees \(360 expected\)"):
        coarse_topology(star_case(turns, k))


def test_a_closed_star_is_accepted_and_counted_once():
    topo = coarse_topology(star_case(1, 6))
    wraps, doubtful = _wraps(topo.corners, topo.vertex_xy,
                             _Geometry(topo.vertex_xy, topo.corners))
    assert wraps[0] == 1 and not doubtful[0]


def test_huge_coordinates_take_the_arctan2_path():
    case = grid_case(3, np.random.default_rng(1))
    topo = coarse_topology(case)
    big = topo.vertex_xy * 1e120
    _, doubtful = _wraps(topo.corners, big, _Geometry(big, topo.corners))
    assert doubtful.all()


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(-2**63, 2**63 - 1), min_size=1, max_size=30, unique=True),
       st.lists(st.integers(-2**63, 2**63 - 1), max_size=30),
       st.integers(-2**62, 2**62), st.booleans())
def test_id_lookup_is_isin_and_searchsorted(ids, others, shift, dense):
    ids = np.array(sorted(ids), dtype=np.int64)
    if dense:                       # a dense run, shifted anywhere the table allows
        ids = np.arange(ids.size, dtype=np.int64) * 2 + shift
    values = np.concatenate([ids, np.array(others, dtype=np.int64), ids + 1, ids - 1,
                             np.array([np.iinfo(np.int64).min, np.iinfo(np.int64).max])])
    found = _IdLookup(ids)(values)
    at = np.minimum(np.searchsorted(ids, values), ids.size - 1)
    assert np.array_equal(found >= 0, np.isin(values, ids))
    assert np.array_equal(found[found >= 0], at[found >= 0])


@settings(max_examples=40, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 50), st.floats(0, 50), st.floats(0, 3),
                          st.floats(0, 3)), min_size=1, max_size=80),
       st.lists(st.tuples(st.floats(-5, 60), st.floats(-5, 60)), min_size=1, max_size=40),
       st.sampled_from([1.0, 1e-7, 1e9]))
@example(boxes=[(0.0, 0.0, 5e-324, 0.0)], points=[(0.0, 0.0)], scale=1.0)  # subnormal spread
def test_boxes_near_keep_every_box_with_a_point_cell(boxes, points, scale):
    b = np.array(boxes) * scale
    lo, hi = b[:, :2], b[:, :2] + b[:, 2:]
    grid = _grid(lo, hi)
    origin, size, rows = grid
    cell = ((np.array(points) * scale - origin) // size).astype(np.int64)
    qkey = np.sort(cell[:, 0] * rows + cell[:, 1])
    key, box = _box_cells(lo, hi, *grid)
    meets = np.unique(box[np.isin(key, qkey)])
    assert np.isin(meets, _boxes_near(qkey, lo, hi, grid)).all()


@pytest.mark.parametrize("shuffle", [False, True])
def test_sides_in_runs_or_not_give_the_same_edges(shuffle):
    """Keys in long runs take timsort, others the default sort: same topology."""
    rng = np.random.default_rng(3)
    case = grid_case(12, rng)
    entry = case.entries[0]
    order = rng.permutation(len(entry)) if shuffle else np.arange(len(entry))
    moved = Entry(kind="fan", n1=entry.n1[order], n2=entry.n2[order], n3=entry.n3[order],
                  cut3=entry.n3[order], cut4=entry.n3[order], divisions=2, layers=2,
                  key=("fans", 0))
    a = coarse_topology(case)
    b = coarse_topology(Case(name="t", divisions=2, point_ids=case.point_ids,
                             point_xy=case.point_xy, entries=(moved,)))
    assert np.array_equal(a.edges, b.edges)
    assert np.array_equal(a.patch_edges[order], b.patch_edges)
    assert np.array_equal(a.boundary_edges[np.argsort(a.boundary_edges[:, 0])],
                          b.boundary_edges[np.argsort(b.boundary_edges[:, 0])])
