"""The fused quality summary (quality.summary_of) and the shared chunk kernel.

``summary_of(points, quads)`` must give ``summary(metrics(points, quads))``:
the counts exactly, every float to 1e-12.  ``metrics`` must equal the
reference kernel ``_block`` bit for bit (both run here, on this machine).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quadmesh import coarse_topology, load_case, refine
from quadmesh.measure import quality as Q
from quadmesh.improve.multilevel import smooth_mesh

CASE_FILES = sorted((Path(__file__).resolve().parent.parent / "cases").glob("*.yaml"))
FLOATS = ("scaled_jacobian_min", "scaled_jacobian_p01", "scaled_jacobian_mean",
          "min_angle", "max_angle", "max_aspect_ratio", "poor_threshold")
PROPERTY = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def assert_same_summary(points, quads, **kw) -> dict:
    """summary_of against summary(metrics(...)): counts equal, floats to 1e-12."""
    ref = Q.summary(Q.metrics(points, quads), **{k: v for k, v in kw.items() if k != "chunk_size"})
    got = Q.summary_of(points, quads, **kw)
    assert set(got) == set(ref)
    for key, want in ref.items():
        if key in FLOATS and want is not None:
            assert isinstance(got[key], float), key
            assert abs(got[key] - want) <= 1e-12 * max(1.0, abs(want)), (key, got[key], want)
        else:
            assert got[key] == want and type(got[key]) is type(want), (key, got[key], want)
    return got


def reference_metrics(points, quads, chunk: int = 97) -> dict[str, np.ndarray]:
    """The metrics through the reference kernel _block, chunk by chunk."""
    pts = np.asarray(points, dtype=float)
    parts: dict[str, list] = {name: [] for name in Q.METRIC_NAMES}
    with np.errstate(all="ignore"):
        for s in range(0, len(quads), chunk):
            qt = np.asarray(quads[s:s + chunk]).T
            res = Q._block(pts[:, 0][qt], pts[:, 1][qt])
            for name in parts:
                parts[name].append(res[name])
    return {k: np.concatenate(v) if v else np.empty(0) for k, v in parts.items()}


# --------------------------------------------------------------------------- #
# random quads: any four nodes, so inverted, bow-tie, collapsed and collinear
# --------------------------------------------------------------------------- #


@st.composite
def random_quads(draw):
    """Nodes on a small integer grid (many exact collinear / coincident
    corners and ties) or random floats over a wide range of scales, and quads
    of any four of them (repeats allowed)."""
    n_nodes = draw(st.integers(1, 40))
    scale = draw(st.sampled_from([1.0, 1e-3, 1e-28, 1e-40, 1e6, 1e140, 1e200]))
    if draw(st.booleans()):
        grid = draw(st.lists(st.tuples(st.integers(-3, 3), st.integers(-3, 3)),
                             min_size=n_nodes, max_size=n_nodes))
        pts = np.array(grid, dtype=float) * scale
    else:
        xy = draw(st.lists(st.floats(-1.0, 1.0, allow_subnormal=False),
                           min_size=2 * n_nodes, max_size=2 * n_nodes))
        pts = np.array(xy, dtype=float).reshape(-1, 2) * scale
    n_quads = draw(st.integers(1, 120))
    quads = np.array(draw(st.lists(st.lists(st.integers(0, n_nodes - 1), min_size=4, max_size=4),
                                   min_size=n_quads, max_size=n_quads)))
    return pts, quads.astype(draw(st.sampled_from([np.int32, np.int64])))


@PROPERTY
@given(random_quads(), st.integers(1, 130), st.sampled_from([0.2, 0.0, 0.5, 1.0, -2.0]))
def test_summary_of_equals_summary_of_metrics_on_random_quads(mesh, chunk, threshold):
    pts, quads = mesh
    assert_same_summary(pts, quads, chunk_size=chunk, poor_threshold=threshold)


@PROPERTY
@given(random_quads(), st.integers(1, 130))
def test_metrics_equal_the_reference_kernel_bit_for_bit(mesh, chunk):
    pts, quads = mesh
    got = Q.metrics(pts, quads, chunk_size=chunk).as_dict()
    want = reference_metrics(pts, quads)
    for name in Q.METRIC_NAMES:
        assert np.array_equal(got[name], want[name]), name


def test_metrics_angles_near_0_and_180_are_the_reference():
    """Slivers and flat corners take all four corners' atan2: exact."""
    pts, quads = [], []
    for i, a in enumerate([1e-9, 1e-7, 0.01, 3.0, 177.0, 179.99, 180.0 - 1e-8]):
        t = math.radians(a)
        base = np.array([3.0 * i, 0.0])
        pts += [base, base + (1.0, 0.0), base + (1.5 * math.cos(t), 1.5 * math.sin(t)),
                base + (0.5 * math.cos(t), 0.5 * math.sin(t))]
        quads.append(np.arange(4) + 4 * i)
    pts, quads = np.array(pts), np.array(quads)
    got, want = Q.metrics(pts, quads), reference_metrics(pts, quads)
    assert np.array_equal(got.min_angle, want["min_angle"])
    assert np.array_equal(got.max_angle, want["max_angle"])


@PROPERTY
@given(st.lists(st.floats(0.0, 1e-6) | st.floats(179.9999, 180.0), min_size=1, max_size=30),
       st.integers(1, 16))
def test_slivers_near_0_and_180_degrees(angles, chunk):
    """Near 0 and 180 degrees the cosine key cannot order angles: the exact
    evaluation of every near-best element must still give the reference."""
    pts, quads = [], []
    for i, a in enumerate(angles):
        t = math.radians(a)
        base = np.array([3.0 * i, 0.0])
        # a corner of angle a at node 0, and a flat fourth corner
        p = [base, base + (1.0, 0.0), base + (math.cos(t), math.sin(t)) * np.array(1.5),
             base + (0.5 * math.cos(t), 0.5 * math.sin(t))]
        quads.append(np.arange(4) + 4 * i)
        pts.extend(p)
    got = assert_same_summary(np.array(pts), np.array(quads), chunk_size=chunk)
    want = Q.metrics(np.array(pts), np.array(quads))
    assert got["min_angle"] == float(want.min_angle.min())
    assert got["max_angle"] == float(want.max_angle.max())


# --------------------------------------------------------------------------- #
# meshes
# --------------------------------------------------------------------------- #


@pytest.mark.parametrize("path", CASE_FILES, ids=[p.stem for p in CASE_FILES])
def test_bundled_cases(path):
    topo = coarse_topology(load_case(path))
    mesh = refine(topo)
    assert_same_summary(mesh.points, mesh.quads)
    assert_same_summary(mesh.points, mesh.quads, chunk_size=7)


@pytest.mark.parametrize("stem", ["annulus-16", "square-hole-ring8", "moin", "l-shape-cracked"])
@pytest.mark.parametrize("scheme", ["paper", "blocks"])
def test_smoothed_and_several_chunks(stem, scheme):
    case = load_case(CASE_FILES[0].parent / f"{stem}.yaml")
    topo = coarse_topology(case.with_divisions(case.divisions * 4))
    mesh, _ = smooth_mesh(topo, refine(topo, scheme=scheme), scheme)
    assert mesh.n_quads > 3 * 64
    for chunk in (64, 1000, Q.SUMMARY_CHUNK_SIZE):
        assert_same_summary(mesh.points, mesh.quads, chunk_size=chunk)


def test_many_chunks_keep_the_smallest_percent():
    """Enough elements that the 1% buffer is cut many times; the worst
    elements come last, so the threshold must fall as the stream goes."""
    rng = np.random.default_rng(5)
    n = 30_000
    base = np.array([(0, 0), (1, 0), (1, 1), (0, 1)], dtype=float)
    shear = np.sort(rng.uniform(0.0, 3.0, n))                      # worse and worse
    pts = np.tile(base, (n, 1)).reshape(n, 4, 2)
    pts[:, 2:, 0] += shear[:, None]
    pts[:, :, 0] += 5.0 * np.arange(n)[:, None]
    quads = np.arange(4 * n).reshape(n, 4)
    got = assert_same_summary(pts.reshape(-1, 2), quads, chunk_size=256)
    sj = Q.metrics(pts.reshape(-1, 2), quads).scaled_jacobian
    assert got["scaled_jacobian_p01"] == float(np.percentile(sj, 1.0))


def test_empty_mesh():
    got = Q.summary_of(np.zeros((0, 2)), np.zeros((0, 4), dtype=np.int32))
    assert got == Q.summary(Q.metrics(np.zeros((0, 2)), np.zeros((0, 4), dtype=np.int32)))
    assert got["n_elements"] == 0 and got["scaled_jacobian_min"] is None
    assert Q.summary_of([[0.0, 0.0]], np.zeros((0, 4), dtype=int))["n_elements"] == 0


def test_one_element_and_non_contiguous_points():
    pts = np.array([[0, 0], [2, 0], [2, 1], [0, 1]], dtype=float)
    one = assert_same_summary(pts, np.array([[0, 1, 2, 3]]))
    assert one["scaled_jacobian_p01"] == 1.0 and one["max_aspect_ratio"] == 1.5
    wide = np.zeros((4, 5))
    wide[:, 1:3] = pts
    assert Q.summary_of(wide[:, 1:3], [[0, 1, 2, 3]]) == one      # a strided view
    assert Q.summary_of(pts.astype(np.float32), [[0, 1, 2, 3]]) == one


def test_same_errors_as_metrics():
    with pytest.raises(ValueError, match="out of range|refer to node"):
        Q.summary_of(np.zeros((3, 2)), [[0, 1, 2, 3]])
    with pytest.raises(ValueError, match="NaN"):
        Q.summary_of(np.full((4, 2), np.nan), [[0, 1, 2, 3]])
    for bad in (0, -1, 1.5, True):
        with pytest.raises(ValueError, match="chunk_size"):
            Q.summary_of(np.zeros((4, 2)), [[0, 1, 2, 3]], chunk_size=bad)


# --------------------------------------------------------------------------- #
# the 1st percentile without a sort
# --------------------------------------------------------------------------- #


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(-1.0, 1.0) | st.sampled_from([0.0, 0.5, 1.0]), min_size=1, max_size=900),
       st.integers(1, 64), st.sampled_from([1.0, 0.0, 50.0, 99.0, 100.0]))
def test_streamed_percentile_is_numpys(values, chunk, q):
    """_Smallest keeps the floor((n-1) q/100) + 2 smallest of a stream and
    _percentile_of_smallest applies np.percentile's linear rule to them."""
    a = np.array(values)
    n = a.size
    keep = _Smallest_k(n, q)
    low = Q._Smallest(keep, chunk)
    for s in range(0, n, chunk):
        low.add(a[s:s + chunk])
    smallest = low.smallest()
    assert np.array_equal(smallest, np.sort(a)[:keep])
    want = float(np.percentile(a, q))
    got = Q._percentile_of_smallest(smallest, n, q)
    assert abs(got - want) <= 1e-12 * max(1.0, abs(want))


def _Smallest_k(n: int, q: float) -> int:
    return min(n, math.floor((n - 1) * (q / 100.0)) + 2)


def test_a_short_last_chunk_is_measured_like_a_full_one():
    """numpy 2.4 mis-strides in-place unary ufuncs on (4, 1) views of (4, c)
    buffers; the last, shorter chunk must not compute on such views (hypothesis
    found this: a folded quad after eight collapsed ones, chunks of 8)."""
    pts = np.zeros((11, 2))
    pts[0], pts[2] = (0.0, 1.0), (1.0, 0.0)
    quads = np.zeros((9, 4), dtype=np.int64)
    quads[8] = (0, 1, 0, 2)
    want = reference_metrics(pts, quads)
    # the mis-strided result is off by whole degrees; a tolerance keeps this
    # independent of the machine's SIMD and libm (arccos in chunk tails)
    for chunk in (1, 3, 8, 9):
        got = Q.metrics(pts, quads, chunk_size=chunk).as_dict()
        for name in Q.METRIC_NAMES:
            np.testing.assert_allclose(got[name], want[name], rtol=1e-12, atol=1e-12,
                                       err_msg=f"{chunk} {name}")
    assert abs(Q.metrics(pts, quads, chunk_size=8).max_angle[-1] - 315.0) <= 1e-9
