"""Tests of quadmesh.quality: Verdict quad metrics, summary and text output."""

from __future__ import annotations

import json
import math
import re
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quadmesh.measure import quality as Q
from quadmesh.mesh import QuadMesh, signed_areas

S60 = math.sqrt(3.0) / 2.0
QUAD = np.arange(4)[None, :]

UNIT_SQUARE = [(0, 0), (1, 0), (1, 1), (0, 1)]
RHOMBUS_60 = [(0, 0), (1, 0), (1.5, S60), (0.5, S60)]  # unit sides, angles 60/120
RECT_2X1 = [(0, 0), (2, 0), (2, 1), (0, 1)]
TRAPEZOID = [(0, 0), (4, 0), (3, 2), (1, 2)]  # bottom 4, top 2, height 2
CLOCKWISE_SQUARE = [(0, 0), (0, 1), (1, 1), (1, 0)]
BOWTIE = [(0, 0), (1, 1), (1, 0), (0, 1)]
DART = [(0, 0), (2, 1), (4, 0), (2, 3)]  # non-convex, reflex corner at node 1
COLLINEAR = [(0, 0), (1, 0), (2, 0), (3, 0)]
POINT = [(2.5, -1.0)] * 4

SCALE_FREE = ("scaled_jacobian", "min_angle", "max_angle", "aspect_ratio", "skew", "taper", "condition")


def one(pts) -> dict[str, float]:
    """Metrics of a single quad, failing on any warning."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = Q.metrics(np.asarray(pts, dtype=float), QUAD)
    return {k: float(v[0]) for k, v in m.as_dict().items()}


def strict_block(pts) -> dict[str, float]:
    """The kernel on a single quad with numpy errors raised, not hidden.

    ``metrics`` runs under ``np.errstate(all="ignore")``; this checks that the
    explicit guards, not the errstate, keep the computation free of divisions
    by zero, invalid operations and overflow.
    """
    p = np.asarray(pts, dtype=float)
    with np.errstate(divide="raise", invalid="raise", over="raise"):
        res = Q._block(p[:, 0][:, None].copy(), p[:, 1][:, None].copy())
    return {k: float(v[0]) for k, v in res.items()}


def check_finite(m: dict[str, float]) -> None:
    for k, v in m.items():
        assert math.isfinite(v), (k, v)
        assert -Q.DBL_MAX <= v <= Q.DBL_MAX, (k, v)


# --------------------------------------------------------------------------- #
# exact values
# --------------------------------------------------------------------------- #


def test_unit_square():
    m = one(UNIT_SQUARE)
    assert m == {
        "scaled_jacobian": 1.0,
        "min_angle": 90.0,
        "max_angle": 90.0,
        "aspect_ratio": 1.0,
        "skew": 0.0,
        "taper": 0.0,
        "condition": 1.0,
        "area": 1.0,
    }


def test_rhombus_60_120():
    m = one(RHOMBUS_60)
    assert m["scaled_jacobian"] == pytest.approx(S60, rel=1e-14)  # sin 60
    assert m["min_angle"] == pytest.approx(60.0, rel=1e-13)
    assert m["max_angle"] == pytest.approx(120.0, rel=1e-13)
    # L_max * perimeter / (4 A) = 1 * 4 / (4 sin 60)
    assert m["aspect_ratio"] == pytest.approx(1.0 / S60, rel=1e-14)
    # principal axes (2, 0) and (1, sqrt 3): |cos| of the 60 degrees between them
    assert m["skew"] == pytest.approx(0.5, rel=1e-14)
    assert m["taper"] == pytest.approx(0.0, abs=1e-15)  # parallelogram
    # (1 + 1) / (2 sin 60) at every corner
    assert m["condition"] == pytest.approx(1.0 / S60, rel=1e-14)
    assert m["area"] == pytest.approx(S60, rel=1e-14)


def test_rectangle_2x1():
    m = one(RECT_2X1)
    assert m["scaled_jacobian"] == 1.0
    assert m["min_angle"] == m["max_angle"] == 90.0
    # Verdict quad aspect ratio: L_max * perimeter / (4 A) = 2 * 6 / 8
    assert m["aspect_ratio"] == 1.5
    # (|L_k|^2 + |L_{k-1}|^2) / (2 alpha_k) = (4 + 1) / (2 * 2)
    assert m["condition"] == 1.25
    assert m["skew"] == 0.0
    assert m["taper"] == 0.0
    assert m["area"] == 2.0


@pytest.mark.parametrize("r", [1.0, 1.5, 3.0, 10.0, 1000.0])
def test_rectangle_family(r):
    m = one([(0, 0), (r, 0), (r, 1), (0, 1)])
    assert m["aspect_ratio"] == pytest.approx((1.0 + r) / 2.0, rel=1e-14)
    assert m["condition"] == pytest.approx((r * r + 1.0) / (2.0 * r), rel=1e-14)
    assert m["scaled_jacobian"] == 1.0
    assert m["skew"] == 0.0 and m["taper"] == 0.0


def test_trapezoid_taper():
    m = one(TRAPEZOID)
    # X1 = (6, 0), X2 = (0, 4), X12 = (-2, 0): taper = 2 / min(6, 4)
    assert m["taper"] == pytest.approx(0.5, rel=1e-14)
    assert m["skew"] == 0.0
    assert m["area"] == pytest.approx(6.0, rel=1e-14)
    base = math.degrees(math.atan2(2.0, 1.0))  # 63.43 degrees at the long base
    assert m["min_angle"] == pytest.approx(base, rel=1e-13)
    assert m["max_angle"] == pytest.approx(180.0 - base, rel=1e-13)
    assert m["scaled_jacobian"] == pytest.approx(2.0 / math.sqrt(5.0), rel=1e-14)
    # corner 0: (16 + 5) / (2 * 8)
    assert m["condition"] == pytest.approx(21.0 / 16.0, rel=1e-14)
    perimeter = 6.0 + 2.0 * math.sqrt(5.0)
    assert m["aspect_ratio"] == pytest.approx(4.0 * perimeter / (4.0 * 6.0), rel=1e-14)


# --------------------------------------------------------------------------- #
# degenerate and inverted elements
# --------------------------------------------------------------------------- #


@pytest.mark.parametrize("k", [0, 1, 2, 3])
def test_collapsed_edge_is_finite_and_flagged(k):
    """Collapse edge k (node k+1 moved onto node k) of the unit square."""
    pts = [list(p) for p in UNIT_SQUARE]
    pts[(k + 1) % 4] = list(pts[k])
    m = one(pts)
    check_finite(m)
    assert m == strict_block(pts)
    # Verdict's zero-length-edge sentinels (the same for all four edges:
    # no triangle fallback, see the module docstring)
    assert m["scaled_jacobian"] == 0.0
    assert m["min_angle"] == 360.0
    assert m["max_angle"] == 0.0
    assert m["condition"] == Q.DBL_MAX
    assert m["area"] == pytest.approx(0.5)
    assert 1.0 <= m["aspect_ratio"] < Q.DBL_MAX


def test_collapsed_edge_same_for_every_edge():
    results = []
    for k in range(4):
        pts = [list(p) for p in UNIT_SQUARE]
        pts[(k + 1) % 4] = list(pts[k])
        results.append(one(pts))
    for r in results[1:]:
        for name in Q.METRIC_NAMES:
            assert r[name] == pytest.approx(results[0][name], rel=1e-14, abs=1e-15)


def test_all_nodes_coincident():
    m = one(POINT)
    check_finite(m)
    assert m == strict_block(POINT)
    assert m == {
        "scaled_jacobian": 0.0,
        "min_angle": 360.0,
        "max_angle": 0.0,
        "aspect_ratio": Q.DBL_MAX,
        "skew": 0.0,
        "taper": Q.DBL_MAX,
        "condition": Q.DBL_MAX,
        "area": 0.0,
    }


def test_collinear_nodes():
    m = one(COLLINEAR)
    check_finite(m)
    assert m == strict_block(COLLINEAR)
    assert m["scaled_jacobian"] == 0.0
    assert m["min_angle"] == 0.0 and m["max_angle"] == 180.0
    assert m["aspect_ratio"] == Q.DBL_MAX  # zero area
    assert m["condition"] == Q.DBL_MAX
    assert m["taper"] == Q.DBL_MAX  # X1 = 0
    assert m["skew"] == 0.0
    assert m["area"] == 0.0


def test_tiny_element_below_verdict_dbl_min_is_degenerate():
    m = one([(x * 1e-31, y * 1e-31) for x, y in UNIT_SQUARE])
    assert m["scaled_jacobian"] == 0.0 and m["condition"] == Q.DBL_MAX


def test_clockwise_square_is_inverted():
    m = one(CLOCKWISE_SQUARE)
    check_finite(m)
    assert m == strict_block(CLOCKWISE_SQUARE)
    assert m["scaled_jacobian"] == -1.0
    assert m["area"] == -1.0
    assert m["condition"] == Q.DBL_MAX  # every corner area is negative
    assert m["min_angle"] == 90.0
    assert m["max_angle"] == 270.0  # Verdict's 360 - max when a corner area < 0
    # the orientation-free metrics are those of the square
    assert m["aspect_ratio"] == 1.0 and m["skew"] == 0.0 and m["taper"] == 0.0


def test_bowtie_is_inverted():
    m = one(BOWTIE)
    check_finite(m)
    assert m == strict_block(BOWTIE)
    assert m["scaled_jacobian"] == pytest.approx(-1.0 / math.sqrt(2.0), rel=1e-14)
    assert m["area"] == 0.0
    assert m["condition"] == Q.DBL_MAX
    assert m["taper"] == Q.DBL_MAX  # X1 = 0


def test_nonconvex_dart():
    m = one(DART)
    assert m["scaled_jacobian"] < 0.0
    assert m["area"] == pytest.approx(4.0)
    angles = Q.corner_angles(np.asarray(DART, float), QUAD)[0]
    reflex = 360.0 - angles[1]
    assert m["max_angle"] == pytest.approx(reflex, rel=1e-13)
    assert m["min_angle"] == pytest.approx(angles.min(), rel=1e-13)
    # the true interior angles still sum to 360
    assert reflex + angles[0] + angles[2] + angles[3] == pytest.approx(360.0, rel=1e-13)


def test_huge_coordinates_stay_finite():
    m = one([(x * 1e200, y * 1e200) for x, y in UNIT_SQUARE])
    check_finite(m)


def test_mixed_bad_mesh_no_warnings_no_nan():
    pts, quads = _mixed_mesh()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = Q.metrics(pts, quads)
    for name, a in m.as_dict().items():
        assert a.dtype == np.float64 and a.shape == (len(quads),), name
        assert np.isfinite(a).all(), name
        assert (np.abs(a) <= Q.DBL_MAX).all(), name
    assert (m.scaled_jacobian >= -1).all() and (m.scaled_jacobian <= 1).all()
    assert (m.skew >= 0).all() and (m.skew <= 1).all()


# --------------------------------------------------------------------------- #
# independent reference: a plain transliteration of Verdict's V_QuadMetric.cpp
# (with the +z reference normal and without the P3 == P2 triangle fallback)
# --------------------------------------------------------------------------- #


def _verdict_reference(P) -> dict[str, float]:
    P = [tuple(map(float, p)) for p in P]
    sub = lambda a, b: (a[0] - b[0], a[1] - b[1])  # noqa: E731
    cross = lambda a, b: a[0] * b[1] - a[1] * b[0]  # noqa: E731
    dot = lambda a, b: a[0] * b[0] + a[1] * b[1]  # noqa: E731
    norm = lambda a: math.sqrt(dot(a, a))  # noqa: E731
    E = [sub(P[(i + 1) % 4], P[i]) for i in range(4)]
    L = [norm(e) for e in E]
    area = [cross(E[i - 1], E[i]) for i in range(4)]  # alpha_i, i-1 wraps to 3
    out = {}
    if min(L) < Q.DBL_MIN:
        out["scaled_jacobian"], out["min_angle"], out["max_angle"] = 0.0, 360.0, 0.0
    else:
        out["scaled_jacobian"] = min(area[i] / (L[i] * L[i - 1]) for i in range(4))
        ang = []
        for i in range(4):
            c = -dot(E[i - 1], E[i]) / (L[i - 1] * L[i])
            ang.append(math.degrees(math.acos(max(-1.0, min(1.0, c)))))
        out["min_angle"] = min(ang)
        mx = max(ang)
        out["max_angle"] = 360.0 - mx if min(area) < 0 else mx
    den = abs(cross(E[0], E[1])) + abs(cross(E[2], E[3]))
    out["aspect_ratio"] = Q.DBL_MAX if den < Q.DBL_MIN else min(0.5 * max(L) * sum(L) / den, Q.DBL_MAX)
    X1 = (P[1][0] + P[2][0] - P[0][0] - P[3][0], P[1][1] + P[2][1] - P[0][1] - P[3][1])
    X2 = (P[2][0] + P[3][0] - P[0][0] - P[1][0], P[2][1] + P[3][1] - P[0][1] - P[1][1])
    X12 = (P[0][0] + P[2][0] - P[1][0] - P[3][0], P[0][1] + P[2][1] - P[1][1] - P[3][1])
    n1, n2 = norm(X1), norm(X2)
    out["skew"] = 0.0 if n1 < Q.DBL_MIN or n2 < Q.DBL_MIN else abs(dot(X1, X2) / (n1 * n2))
    nmin = min(n1, n2)
    out["taper"] = Q.DBL_MAX if nmin < Q.DBL_MIN else min(norm(X12) / nmin, Q.DBL_MAX)
    cmax = 0.0
    for i in range(4):
        c = Q.DBL_MAX if area[i] < Q.DBL_MIN else (L[i] ** 2 + L[i - 1] ** 2) / area[i]
        cmax = max(cmax, c)
    out["condition"] = Q.DBL_MAX if cmax >= Q.DBL_MAX else cmax / 2.0
    out["area"] = 0.25 * sum(area)
    return out


def _mixed_mesh(n: int = 400, seed: int = 7):
    """Random quads of every kind, plus the named special cases."""
    rng = np.random.default_rng(seed)
    special = [UNIT_SQUARE, RHOMBUS_60, RECT_2X1, TRAPEZOID, CLOCKWISE_SQUARE, BOWTIE, DART, COLLINEAR, POINT]
    collapsed = [[UNIT_SQUARE[0], UNIT_SQUARE[0], UNIT_SQUARE[2], UNIT_SQUARE[3]]]
    rand = rng.normal(size=(n, 4, 2))
    # a few with exactly repeated nodes, at random positions
    for i in range(0, n, 37):
        j = rng.integers(4)
        rand[i, (j + 1) % 4] = rand[i, j]
    blocks = np.concatenate([np.asarray(special + collapsed, dtype=float), rand])
    pts = blocks.reshape(-1, 2)
    quads = np.arange(pts.shape[0]).reshape(-1, 4)
    return pts, quads


def test_matches_scalar_verdict_reference():
    pts, quads = _mixed_mesh()
    m = Q.metrics(pts, quads).as_dict()
    for e, q in enumerate(quads):
        ref = _verdict_reference(pts[q])
        for name, want in ref.items():
            got = m[name][e]
            tol = 1e-6 if name.endswith("angle") else 1e-9  # acos is less accurate
            assert got == pytest.approx(want, rel=1e-9, abs=tol), (e, name, pts[q].tolist())


def test_area_matches_shoelace():
    rng = np.random.default_rng(3)
    n = 30
    xs = np.linspace(0.0, 3.0, n)
    X, Y = np.meshgrid(xs, xs)
    pts = np.column_stack([X.ravel(), Y.ravel()]) + rng.uniform(-0.02, 0.02, (n * n, 2))
    p0 = (np.arange(n - 1)[None, :] + n * np.arange(n - 1)[:, None]).ravel()
    quads = np.column_stack([p0, p0 + 1, p0 + 1 + n, p0 + n]).astype(np.int32)
    mesh = QuadMesh(points=pts, quads=quads, patch=np.zeros(len(quads), np.int32))
    m = Q.metrics(mesh.points, mesh.quads)
    np.testing.assert_allclose(m.area, signed_areas(pts, quads), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(m.area, mesh.quad_areas(), rtol=1e-12, atol=1e-15)
    assert m.area.sum() == pytest.approx(mesh.area, rel=1e-12)
    assert (m.scaled_jacobian > 0.5).all()  # jitter <= 0.02 on a 0.103 spacing


# --------------------------------------------------------------------------- #
# properties over random convex quads
# --------------------------------------------------------------------------- #


@st.composite
def convex_quads(draw):
    """Every strictly convex quad: diagonals crossing at an interior point.

    P0 = -a u, P2 = c u, P1 = -b v, P3 = d v with u = (1, 0), v at angle phi
    in (0, pi) gives a counter-clockwise convex quad; then rotate and move it.
    """
    a, b, c, d = (draw(st.floats(0.05, 20.0)) for _ in range(4))
    phi = draw(st.floats(0.05, math.pi - 0.05))
    rot = draw(st.floats(0.0, 2.0 * math.pi))
    tx, ty = draw(st.floats(-100.0, 100.0)), draw(st.floats(-100.0, 100.0))
    v = (math.cos(phi), math.sin(phi))
    P = np.array([(-a, 0.0), (-b * v[0], -b * v[1]), (c, 0.0), (d * v[0], d * v[1])])
    R = np.array([[math.cos(rot), -math.sin(rot)], [math.sin(rot), math.cos(rot)]])
    return P @ R.T + (tx, ty)


def _quiet_metrics(P) -> dict[str, float]:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = Q.metrics(P, QUAD)
    return {k: float(v[0]) for k, v in m.as_dict().items()}


PROPERTY = settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@PROPERTY
@given(convex_quads())
def test_convex_quad_ranges(P):
    m = _quiet_metrics(P)
    check_finite(m)
    assert 0.0 < m["scaled_jacobian"] <= 1.0
    angles = Q.corner_angles(P, QUAD)[0]
    assert angles.sum() == pytest.approx(360.0, rel=1e-10)
    assert m["min_angle"] == angles.min()
    assert m["max_angle"] == angles.max()
    assert 0.0 < m["min_angle"] <= 90.0 + 1e-9 <= m["max_angle"] + 2e-9 < 180.0 + 1e-9
    assert m["aspect_ratio"] >= 1.0 - 1e-12
    assert m["condition"] >= 1.0 - 1e-12
    assert 0.0 <= m["skew"] <= 1.0
    assert m["taper"] >= 0.0
    assert m["area"] > 0.0
    assert m["area"] == pytest.approx(float(signed_areas(P, QUAD)[0]), rel=1e-9)


@PROPERTY
@given(
    convex_quads(),
    st.floats(0.0, 2.0 * math.pi),
    st.floats(1e-3, 1e3),
    st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)),
)
def test_similarity_invariance(P, rot, scale, shift):
    R = np.array([[math.cos(rot), -math.sin(rot)], [math.sin(rot), math.cos(rot)]])
    base = _quiet_metrics(P)
    moved = _quiet_metrics(scale * (P @ R.T) + shift)
    # relative precision lost to the translation: |shift| / element size
    size = float(np.ptp(P, axis=0).max())
    slack = 1e-13 * (1.0 + (np.abs(P).max() + max(map(abs, shift)) / scale) / size)
    for name in SCALE_FREE:
        want = base[name]
        tol = max(1e-9, 1e3 * slack) * (180.0 if name.endswith("angle") else 1.0)
        assert moved[name] == pytest.approx(want, rel=tol, abs=tol), name
    assert moved["area"] == pytest.approx(scale * scale * base["area"], rel=max(1e-9, 1e3 * slack))


@PROPERTY
@given(convex_quads(), st.integers(1, 3))
def test_cyclic_relabelling_and_mirror_invariance(P, k):
    base = _quiet_metrics(P)
    rolled = _quiet_metrics(np.roll(P, k, axis=0))
    # mirror image with the node order reversed is counter-clockwise again
    mirrored = _quiet_metrics((P * (-1.0, 1.0))[::-1].copy())
    for other in (rolled, mirrored):
        for name in Q.METRIC_NAMES:
            assert other[name] == pytest.approx(base[name], rel=1e-9, abs=1e-9), name


@PROPERTY
@given(convex_quads())
def test_reversed_order_is_inverted(P):
    m = _quiet_metrics(P[::-1].copy())
    assert m["scaled_jacobian"] < 0.0
    assert m["area"] < 0.0
    assert m["condition"] == Q.DBL_MAX


# --------------------------------------------------------------------------- #
# chunking and API
# --------------------------------------------------------------------------- #


@pytest.mark.parametrize("chunk", [1, 3, 7, 64, 1000, 10**7])
def test_chunked_equals_unchunked(chunk):
    pts, quads = _mixed_mesh(n=2000, seed=11)
    whole = Q.metrics(pts, quads, chunk_size=len(quads))
    part = Q.metrics(pts, quads, chunk_size=chunk)
    for name in Q.METRIC_NAMES:
        np.testing.assert_array_equal(getattr(part, name), getattr(whole, name), err_msg=name)


def test_default_chunking_on_more_than_one_chunk():
    pts, quads = _mixed_mesh(n=2000, seed=5)
    big = np.tile(quads, (Q.DEFAULT_CHUNK_SIZE // len(quads) + 2, 1))
    m = Q.metrics(pts, big)
    one_chunk = Q.metrics(pts, big, chunk_size=len(big))
    assert len(big) > Q.DEFAULT_CHUNK_SIZE
    for name in Q.METRIC_NAMES:
        np.testing.assert_array_equal(getattr(m, name), getattr(one_chunk, name), err_msg=name)


def test_quality_metrics_container():
    pts, quads = _mixed_mesh(n=10)
    m = Q.metrics(pts, quads)
    assert len(m) == m.n_elements == len(quads)
    assert list(m.as_dict()) == list(Q.METRIC_NAMES)
    with pytest.raises(ValueError):
        m.scaled_jacobian[0] = 2.0
    with pytest.raises(AttributeError):
        m.area = np.zeros(len(quads))  # frozen


def test_empty_and_int_dtypes():
    pts = np.asarray(UNIT_SQUARE, float)
    empty = Q.metrics(pts, np.zeros((0, 4), dtype=np.int64))
    assert len(empty) == 0 and empty.area.dtype == np.float64
    for dt in (np.int32, np.int64, np.uint32):
        assert Q.metrics(pts, QUAD.astype(dt)).scaled_jacobian[0] == 1.0
    assert Q.metrics(UNIT_SQUARE, [[0, 1, 2, 3]]).condition[0] == 1.0  # lists are fine


@pytest.mark.parametrize(
    "points, quads",
    [
        (np.zeros((4, 3)), QUAD),  # 3-D points
        (np.zeros((4, 2)), np.arange(3)[None]),  # triangles
        (np.zeros((4, 2)), QUAD.astype(float)),  # float indices
        (np.zeros((4, 2)), QUAD + 1),  # index out of range
        (np.zeros((4, 2)), QUAD - 1),  # negative index
        (np.array([[0, 0], [1, 0], [1, np.nan], [0, 1]]), QUAD),  # NaN coordinate
        (np.array([[0, 0], [1, 0], [1, np.inf], [0, 1]]), QUAD),  # inf coordinate
    ],
)
def test_invalid_input(points, quads):
    with pytest.raises(ValueError):
        Q.metrics(points, quads)


@pytest.mark.parametrize("chunk", [0, -1, 1.5, True])
def test_invalid_chunk_size(chunk):
    with pytest.raises(ValueError):
        Q.metrics(np.asarray(UNIT_SQUARE, float), QUAD, chunk_size=chunk)


# --------------------------------------------------------------------------- #
# summary, format_summary, histogram_text
# --------------------------------------------------------------------------- #


def _small_mesh_metrics():
    shapes = [UNIT_SQUARE, RHOMBUS_60, RECT_2X1, TRAPEZOID, CLOCKWISE_SQUARE]
    pts = np.asarray(shapes, float).reshape(-1, 2)
    return Q.metrics(pts, np.arange(len(pts)).reshape(-1, 4))


def test_summary_values():
    m = _small_mesh_metrics()
    s = Q.summary(m)
    sj = m.scaled_jacobian
    assert s["n_elements"] == 5
    assert s["scaled_jacobian_min"] == -1.0
    assert s["scaled_jacobian_p01"] == pytest.approx(float(np.percentile(sj, 1)))
    assert s["scaled_jacobian_mean"] == pytest.approx(float(sj.mean()))
    assert s["min_angle"] == pytest.approx(60.0)
    assert s["max_angle"] == 270.0  # the inverted square
    assert s["max_aspect_ratio"] == pytest.approx(m.aspect_ratio.max())
    assert s["poor_threshold"] == 0.2
    assert s["n_poor"] == 1 and s["n_invalid"] == 1
    assert Q.summary(m, poor_threshold=0.9)["n_poor"] == 3  # + rhombus 0.866, trapezoid 0.894


def test_summary_is_json_and_plain_types():
    s = Q.summary(_small_mesh_metrics())
    text = json.dumps(s, allow_nan=False)
    assert json.loads(text) == s
    for k, v in s.items():
        assert type(v) in (int, float), (k, type(v))
    for k in ("n_elements", "n_poor", "n_invalid"):
        assert type(s[k]) is int


def test_summary_accepts_mapping():
    m = _small_mesh_metrics()
    assert Q.summary(m.as_dict()) == Q.summary(m)


def test_summary_counts_degenerate_as_invalid():
    pts = np.asarray([UNIT_SQUARE, POINT, COLLINEAR], float).reshape(-1, 2)
    s = Q.summary(Q.metrics(pts, np.arange(12).reshape(3, 4)))
    assert s["n_invalid"] == 2 and s["n_poor"] == 2


def test_summary_empty():
    s = Q.summary(Q.metrics(np.zeros((0, 2)), np.zeros((0, 4), np.int32)))
    assert s["n_elements"] == 0 and s["n_poor"] == 0 and s["n_invalid"] == 0
    assert s["scaled_jacobian_min"] is None and s["max_aspect_ratio"] is None
    json.dumps(s, allow_nan=False)
    text = Q.format_summary(s)
    assert "n/a" in text and "0" in text


def test_format_summary():
    s = Q.summary(_small_mesh_metrics())
    text = Q.format_summary(s)
    lines = text.splitlines()
    assert len(lines) == 6
    assert lines[0].split(":")[1].strip() == "5"
    assert "scaled Jacobian" in text and "-1.0000" in text
    assert "60.00" in text and "270.00" in text
    assert "< 0.2" in text and "<= 0" in text and "1 (20.00%)" in text
    # the Verdict DBL_MAX sentinel is shown as such, not as 1e+30
    pts = np.asarray([UNIT_SQUARE, POINT], float).reshape(-1, 2)
    deg = Q.format_summary(Q.summary(Q.metrics(pts, np.arange(8).reshape(2, 4))))
    assert "inf (degenerate)" in deg


def _bar_counts(text: str) -> list[int]:
    """The count column of every bin line of a histogram_text output."""
    rows = [line for line in text.splitlines()[1:] if line.startswith("[")]
    return [int(re.split(r"[)\]]", row, maxsplit=2)[-1].split()[0].replace(",", "")) for row in rows]


def test_histogram_text_negative_values_use_full_range():
    v = np.array([-1.0, -0.5, 0.1, 0.95, 1.0, 1.0])
    text = Q.histogram_text(v, bins=10, width=20)
    lines = text.splitlines()
    assert lines[0] == "scaled Jacobian histogram (6 elements)"
    assert len(lines) == 11
    assert lines[1].startswith("[-1.00, -0.80)")
    assert lines[-1].startswith("[ 0.80,  1.00]")
    assert _bar_counts(text) == [1, 0, 1, 0, 0, 1, 0, 0, 0, 3]
    bars = [line.split("|")[1] for line in lines[1:]]
    assert max(len(b) for b in bars) == 20
    assert set("".join(bars)) == {"#"}
    assert all((len(b) > 0) == (c > 0) for b, c in zip(bars, _bar_counts(text)))


def test_histogram_text_positive_values_use_min_to_one():
    v = np.linspace(0.734, 1.0, 50)
    text = Q.histogram_text(v, bins=5)
    lines = text.splitlines()
    assert lines[1].startswith("[0.73, 0.78)")
    assert lines[-1].endswith("#") and "1.00]" in lines[-1]
    assert sum(_bar_counts(text)) == 50


def test_histogram_text_edge_cases():
    assert Q.histogram_text([]) == "scaled Jacobian: no elements"
    ones = Q.histogram_text(np.ones(7), bins=4)
    assert sum(_bar_counts(ones)) == 7 and "1.00]" in ones.splitlines()[-1]
    out = Q.histogram_text([-2.0, 0.5, 3.0], range=(0.0, 1.0), bins=2)
    assert _bar_counts(out)[:2] == [0, 1] and out.splitlines()[-1] == "outside [0, 1]: 2"
    with pytest.raises(ValueError):
        Q.histogram_text([0.5], range=(1.0, 0.0))
    with pytest.raises(ValueError):
        Q.histogram_text([0.5], bins=0)


def test_histogram_of_mesh_metrics():
    pts, quads = _mixed_mesh()
    m = Q.metrics(pts, quads)
    text = Q.histogram_text(m.scaled_jacobian)
    assert sum(_bar_counts(text)) == len(quads)
    assert text.splitlines()[1].startswith("[-1.00")
