"""The coarse triangulation's valence repair (``triangulate._repair_valence``):
array code over all defects at once, which must leave a valid triangulation,
never lower the worst vertex score and fix the defects the flips leave."""

from __future__ import annotations

import numpy as np
import pytest

from quadmesh import case_from_data
from quadmesh.input import triangulate as tr

SQUARE_HOLE = {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
               "holes": [[[0.25, 0.25], [0.75, 0.25], [0.75, 0.75], [0.25, 0.75]]]}
HEX = {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
       "holes": [[[0.5 + 0.25 * np.cos(k * np.pi / 3), 0.5 + 0.25 * np.sin(k * np.pi / 3)]
                  for k in range(6)]]}
PLATE = {"outer": [[1, 0], [1, 1], [0, 1],
                   {"arc": {"center": [0, 0], "radius": 0.3, "start": 90, "end": 0},
                    "name": "hole"}]}

CASES = [
    ("square-hole", {"domain": SQUARE_HOLE, "size": 0.005,
                     "sizes": [{"near": "hole-1", "size": 0.0005}]}),
    ("hexagon-hole", {"domain": HEX, "size": 0.006,
                      "sizes": [{"near": "hole-1", "size": 0.0006}]}),
    ("plate", {"domain": PLATE, "size": 0.006, "sizes": [{"near": "hole", "size": 0.0006}]}),
    ("square-hole-uniform", {"domain": SQUARE_HOLE, "size": 0.01}),
]


def _captured(monkeypatch, data):
    """Every (points, triangles, theta) the case's triangulation repairs, with
    what the repair returned."""
    calls = []
    real = tr._repair_valence

    def spy(points, tri, theta):
        out = real(points, tri, theta)
        calls.append((points, tri, theta, out))
        return out

    monkeypatch.setattr(tr, "_repair_valence", spy)
    case_from_data(data)
    return calls


def _scores(points, tri, theta):
    n = points.shape[0]
    k = np.bincount(tri.ravel(), minlength=n)
    return tr._corner_scores(tr._vertex_angles(theta, n), k), k


def _edges(tri, n):
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    key = np.minimum(e[:, 0], e[:, 1]) * n + np.maximum(e[:, 0], e[:, 1])
    return np.unique(key, return_counts=True)


@pytest.mark.parametrize("name,data", CASES, ids=[c[0] for c in CASES])
def test_repair_keeps_a_valid_triangulation_and_fixes_the_defects(monkeypatch, name, data):
    calls = _captured(monkeypatch, data)
    assert calls
    defects_seen = 0
    for points, tri, theta, (out, fixed) in calls:
        n = points.shape[0]
        assert out.shape == tri.shape
        # the same region, tiled by counter-clockwise triangles
        area = tr._signed(points, out)
        assert (area > 0).all()
        assert np.isclose(area.sum(), tr._signed(points, tri).sum(), rtol=1e-12)
        key0, count0 = _edges(tri, n)
        key1, count1 = _edges(out, n)
        assert count1.max() <= 2
        assert np.array_equal(key0[count0 == 1], key1[count1 == 1])    # same boundary
        # only flips: as many edges as before, each inside one shared by two
        assert key1.size == key0.size and (count1[count1 != 1] == 2).all()
        before, k0 = _scores(points, tri, theta)
        after, k1 = _scores(points, out, theta)
        assert after[k1 > 1].min() >= before[k0 > 1].min() - 1e-12
        bad_before = int(((before < tr.REPAIR_SCORE) & (k0 > 1)).sum())
        bad_after = int(((after < tr.REPAIR_SCORE) & (k1 > 1)).sum())
        defects_seen += bad_before
        assert bad_after <= bad_before
        if fixed == 0:
            assert np.array_equal(out, tri)
        # the new triangles keep the repair's smallest angle
        changed = (np.sort(out, axis=1) != np.sort(tri, axis=1)).any(axis=1)
        if changed.any():
            assert np.degrees(tr._angles(points, out[changed]).min()) \
                >= tr.REPAIR_MIN_ANGLE - 1e-9
    if "uniform" not in name:
        # a graded triangulation leaves tens of defects to the repair; its
        # first round fixes most of them (some, e.g. four on the square hole,
        # have no chain of three flips that helps: the Python search this
        # replaced left the same four)
        assert defects_seen >= 5
        points, tri, theta, (out, fixed) = calls[0]
        before, k0 = _scores(points, tri, theta)
        after, k1 = _scores(points, out, theta)
        bad_before = ((before < tr.REPAIR_SCORE) & (k0 > 1)).sum()
        assert ((after < tr.REPAIR_SCORE) & (k1 > 1)).sum() <= 0.2 * bad_before
        assert fixed >= 0.5 * bad_before


def test_sequential_take_drops_a_chain_that_read_an_earlier_change():
    # chain 0 changes triangles 10, 11; chain 1 reads 11 (stale): dropped;
    # chain 2 reads only 20, 21 (its own): taken; chain 3 reads what the
    # dropped chain 1 changes (30): taken, as one-by-one taking would
    glob = np.array([[10, 11, -1], [11, 30, 31], [20, 21, -1], [30, 40, 41]])
    changed = np.array([[True, True, False], [False, True, True],
                        [True, True, False], [False, True, True]])
    reads = np.where(glob >= 0, glob, -1)
    take = tr._sequential_take(glob, reads, changed)
    assert take.tolist() == [True, False, True, True]
