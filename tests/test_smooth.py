"""Guarded smoothing: never worse, nothing inverted, boundary kept, crack faces apart."""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from quadmesh import case_from_data, coarse_topology, load_case, refine
from quadmesh.improve import smooth as S
from quadmesh.mesh import QuadMesh
from quadmesh.improve.multilevel import _carry, levels, smooth_mesh
from quadmesh.measure.quality import metrics, scaled_jacobian, side_ratio

from invariants import check_mesh, mesh_edges
from test_mesher import UNIT_SQUARE, graded_rings
from test_cases import CASE_FILES, _coincident_groups, expectation


def boundary_nodes(quads: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(nodes, predecessor, successor) along the boundary (domain on the left)."""
    _, _, directed = mesh_edges(quads)
    key = np.sort(directed, axis=1)
    _, inverse, count = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    edges = directed[count[inverse.ravel()] == 1]
    order = np.argsort(edges[:, 0])
    succ = edges[order]
    order = np.argsort(edges[:, 1])
    pred = edges[order]
    assert np.array_equal(succ[:, 0], pred[:, 1])
    return succ[:, 0], pred[:, 0], succ[:, 1]


def check_smoothed(before: QuadMesh, after: QuadMesh, report, topo=None, holes=None,
                   scheme="paper", boundary="slide"):
    """Every promise of quadmesh.smooth, checked with quality.metrics."""
    sj0 = metrics(before.points, before.quads).scaled_jacobian
    sj1 = metrics(after.points, after.quads).scaled_jacobian
    assert sj1.min() >= sj0.min()                      # never worse, bit for bit
    # no side shrunk below the floor (or below what it was): per quad in one
    # level, the smallest over the mesh through the levels (a bound with a
    # margin for hypot against sqrt rounding)
    floor = report.options.side_ratio
    r0, r1 = side_ratio(before.points, before.quads), side_ratio(after.points, after.quads)
    if len(report.levels) <= 1:
        assert (r1 >= np.minimum(r0, floor) * (1 - 1e-12)).all()
    assert r1.min() >= min(r0.min(), floor) * (1 - 1e-12)
    assert report.min_before == sj0.min() and report.min_after == sj1.min()
    assert report.mean_after == pytest.approx(sj1.mean(), rel=1e-12)
    if (sj0 > 0).all():
        assert (sj1 > 0).all() and (after.quad_areas() > 0).all()   # nothing inverted
    assert np.array_equal(after.quads, before.quads)   # topology and numbering kept
    assert np.array_equal(after.patch, before.patch)
    assert after.area == pytest.approx(before.area, rel=1e-12)
    nodes, pred, succ = boundary_nodes(before.quads)
    p0, p1 = before.points, after.points
    moved = np.any(p1[nodes] != p0[nodes], axis=1)
    if boundary == "fixed":
        assert not moved.any()
    # a boundary node moves only along the straight line through its neighbours
    a, b, c = p0[pred[moved]], p0[nodes[moved]], p0[succ[moved]]
    d = c - a
    line = np.abs(d[:, 0] * (p1[nodes[moved]] - a)[:, 1] - d[:, 1] * (p1[nodes[moved]] - a)[:, 0])
    assert (line <= 1e-12 * (d ** 2).sum(1)).all()
    straight = np.abs(d[:, 0] * (b - a)[:, 1] - d[:, 1] * (b - a)[:, 0])
    assert (straight <= 1e-12 * (d ** 2).sum(1)).all()
    # crack faces: nodes at one place stay distinct and together
    scale = float(np.ptp(p0, axis=0).max())
    assert np.array_equal(_coincident_groups(p1, scale), _coincident_groups(p0, scale))
    if topo is not None:
        check_mesh(after, topo, holes=holes, scheme=scheme, patch_areas=False)


@pytest.mark.parametrize("scheme", ["paper", "blocks"])
def test_every_bundled_case(scheme):
    improved = 0
    for path in CASE_FILES:
        case = load_case(path)
        topo = coarse_topology(case)
        mesh = refine(topo, scheme=scheme)
        after, report = smooth_mesh(topo, mesh, scheme)          # blocks: multilevel
        check_smoothed(mesh, after, report, topo, expectation(path)["holes"], scheme)
        improved += report.min_after > report.min_before
    assert improved >= len(CASE_FILES) // 2       # it does something, not just no harm


def test_fixed_boundary_and_determinism():
    topo = coarse_topology(load_case(CASE_FILES[0].parent / "cracked-square.yaml"))
    mesh = refine(topo, scheme="blocks")
    options = S.SmoothOptions(boundary="fixed")
    a, report = S.smooth(mesh, options)
    check_smoothed(mesh, a, report, topo, 0, "blocks", boundary="fixed")
    b, _ = S.smooth(mesh, options)
    assert np.array_equal(a.points, b.points)


def test_sliding_nodes_stay_exactly_on_axis_parallel_sides():
    topo = coarse_topology(case_from_data(UNIT_SQUARE))
    mesh = refine(topo, scheme="blocks")
    after, report = S.smooth(mesh, S.SmoothOptions(fraction=1.0))
    nodes, _, _ = boundary_nodes(mesh.quads)
    p0, p1 = mesh.points[nodes], after.points[nodes]
    moved = np.any(p0 != p1, axis=1)
    assert moved.sum() > 4                              # some boundary nodes slid
    on_side = (p0 == 0) | (p0 == 1)
    assert np.array_equal(p1[on_side], p0[on_side])    # x = 0 stays 0.0 exactly
    corners = np.isin(p0, [0.0, 1.0]).all(axis=1)
    assert not moved[corners].any()
    assert report.moved_nodes > 0 and report.min_after > report.min_before


def test_inverted_input_gets_no_worse():
    topo = coarse_topology(case_from_data(UNIT_SQUARE))
    mesh = refine(topo, scheme="blocks")
    points = mesh.points.copy()
    points[4] = [0.95, 0.5]                             # the centre, pushed off: quads fold
    bad = dataclasses.replace(mesh, points=points)
    sj0 = metrics(bad.points, bad.quads).scaled_jacobian
    assert (sj0 <= 0).any()
    after, report = S.smooth(bad)
    sj1 = metrics(after.points, after.quads).scaled_jacobian
    assert sj1.min() >= sj0.min()
    assert (sj1 <= 0).sum() <= (sj0 <= 0).sum()


def test_scaled_jacobian_is_quality_bit_for_bit():
    rng = np.random.default_rng(7)
    pts = rng.normal(size=(60, 2))
    quads = rng.integers(0, 60, size=(500, 4))
    quads[:40, 1] = quads[:40, 0]                      # collapsed edges
    pts[5] = pts[6]                                    # coincident points
    assert np.array_equal(scaled_jacobian(pts, quads, chunk_size=37),
                          metrics(pts, quads).scaled_jacobian)


def _valid_star(rng):
    """A node and the a, o, b of a few counter-clockwise convex quads around it."""
    x, y = rng.normal(size=2) * 0.1
    t = rng.uniform(0, 2 * np.pi)
    a = np.array([np.cos(t), np.sin(t)]) * rng.uniform(0.5, 2)
    b = np.array([np.cos(t + 1.6), np.sin(t + 1.6)]) * rng.uniform(0.5, 2)
    o = a + b + rng.normal(size=2) * 0.1
    return x, y, *a, *o, *b


def test_kappa_and_sine_gradients_match_finite_differences():
    rng = np.random.default_rng(3)
    h = 1e-6
    for _ in range(20):
        x, y, ax, ay, ox, oy, bx, by = _valid_star(rng)
        args = [np.array([v]) for v in (ax, ay, ox, oy, bx, by)]

        def energy(px, py):
            return S._kappa(np.array([px]), np.array([py]), *args)[0][0]

        e, gx, gy, hxx, hxy, hyy = (float(v[0]) for v in
                                    S._kappa(np.array([x]), np.array([y]), *args))
        # the trial's kappa (from the corner terms) is the same energy
        p = [np.array([v]) for v in (x, y)]
        corners = [S._corner(args[4], args[5], *p, args[0], args[1]),
                   S._corner(*p, args[0], args[1], args[2], args[3]),
                   S._corner(args[2], args[3], args[4], args[5], *p)]
        trial = sum(S._condition(c[1], c[2], c[3])[0] for c in corners)
        assert trial == pytest.approx(e, rel=1e-13)
        assert gx == pytest.approx((energy(x + h, y) - energy(x - h, y)) / (2 * h), rel=1e-5, abs=1e-7)
        assert gy == pytest.approx((energy(x, y + h) - energy(x, y - h)) / (2 * h), rel=1e-5, abs=1e-7)
        def grad(px, py):
            return [float(v[0]) for v in
                    S._kappa(np.array([px]), np.array([py]), *args)[1:3]]

        (xx, yx), (xx_, yx_) = grad(x + h, y), grad(x - h, y)
        (xy, yy), (xy_, yy_) = grad(x, y + h), grad(x, y - h)
        assert hxx == pytest.approx((xx - xx_) / (2 * h), rel=1e-5, abs=1e-7)
        assert hyy == pytest.approx((yy - yy_) / (2 * h), rel=1e-5, abs=1e-7)
        assert hxy == pytest.approx((yx - yx_) / (2 * h), rel=1e-5, abs=1e-7)
        assert hxy == pytest.approx((xy - xy_) / (2 * h), rel=1e-5, abs=1e-7)
        assert hxx > 0 and hxx * hyy - hxy ** 2 > 0        # convex
        for k, (s, sx, sy) in enumerate(S._sine_gradients(np.array([x]), np.array([y]), *args)):
            def sine(px, py, k=k):
                return S._sine_gradients(np.array([px]), np.array([py]), *args)[k][0][0]
            assert sx[0] == pytest.approx((sine(x + h, y) - sine(x - h, y)) / (2 * h), abs=1e-6)
            assert sy[0] == pytest.approx((sine(x, y + h) - sine(x, y - h)) / (2 * h), abs=1e-6)


def test_options_are_checked():
    for bad in (dict(sweeps=-1), dict(fraction=0), dict(fraction=1.5), dict(rings=True),
                dict(boundary="free"), dict(side_ratio=1.0), dict(side_ratio=-0.1),
                dict(side_ratio=True)):
        with pytest.raises(ValueError):
            S.SmoothOptions(**bad)
    mesh = refine(coarse_topology(case_from_data(UNIT_SQUARE)))
    same, report = S.smooth(mesh, S.SmoothOptions(sweeps=0))
    assert same is mesh and report.moved_nodes == 0
    assert set(report.as_dict()) >= {"scaled_jacobian_min", "moved_nodes", "seconds"}


# ---------------------------------------------------------------------------
# properties: badly shaped coarse triangles, cracks, rings


@st.composite
def sliver_fans(draw):
    """A fan over a star-shaped polygon with slivers: gaps from 1 to 170 degrees.

    Open fans end where they started under another id: a crack.
    """
    k = draw(st.integers(3, 8))
    weights = np.array(draw(st.lists(st.floats(0.01, 1.0), min_size=k, max_size=k)))
    gaps = weights / weights.sum() * 2 * np.pi
    # keep every gap below 170 degrees, each at least 1 degree
    gaps = np.clip(gaps, np.radians(1), np.radians(170))
    gaps = gaps / gaps.sum() * 2 * np.pi
    if gaps.max() > np.radians(175):
        gaps = np.full(k, 2 * np.pi / k)
    angles = np.concatenate([[0.0], np.cumsum(gaps)[:-1]])
    radii = draw(st.lists(st.floats(0.05, 5.0), min_size=k, max_size=k))
    points = {i + 1: [r * math.cos(a), r * math.sin(a)] for i, (r, a) in
              enumerate(zip(radii, angles))}
    centre = k + 1
    points[centre] = [0.0, 0.0]        # every triangle then turns counter-clockwise
    loop = list(range(1, k + 1))
    cracked = draw(st.booleans())
    if cracked:
        points[k + 2] = list(points[1])
        loop.append(k + 2)
    n = 2 * draw(st.integers(1, 4))
    return {"divisions": n, "points": points,
            "fans": [{"center": centre, "loop": loop, "closed": not cracked}]}, cracked


@settings(max_examples=25, deadline=None)
@given(sliver_fans(), st.sampled_from(["paper", "blocks"]))
def test_property_slivers_never_worse(drawn, scheme):
    data, cracked = drawn
    topo = coarse_topology(case_from_data(data))
    mesh = refine(topo, scheme=scheme)
    after, report = smooth_mesh(topo, mesh, scheme)
    check_smoothed(mesh, after, report, topo, 0, scheme)


@settings(max_examples=15, deadline=None)
@given(graded_rings(), st.sampled_from(["paper", "blocks"]),
       st.sampled_from(["slide", "fixed"]))
def test_property_rings_never_worse(drawn, scheme, boundary):
    data, holes = drawn
    topo = coarse_topology(case_from_data(data))
    mesh = refine(topo, scheme=scheme)
    after, report = smooth_mesh(topo, mesh, scheme,
                                S.SmoothOptions(boundary=boundary, fraction=1.0))
    check_smoothed(mesh, after, report, topo, holes, scheme, boundary)


# ---------------------------------------------------------------------------
# multilevel smoothing of blocks meshes


def test_levels():
    bench = load_case(CASE_FILES[0].parent / "bench-square-square-hole.yaml")
    assert levels(coarse_topology(bench.with_divisions(60))) == [2, 10, 30]
    assert levels(coarse_topology(bench.with_divisions(16))) == [2, 4, 8]
    assert levels(coarse_topology(bench)) == []                     # n = 2
    # square-hole-ring4: n = 4, layers = 2: n = 2 would need layers 1
    ring = load_case(CASE_FILES[0].parent / "square-hole-ring4.yaml")
    assert levels(coarse_topology(ring.with_divisions(12))) == [4]


@pytest.mark.parametrize("name", ["bench-annulus", "square-hexagon-hole", "annulus-16"])
def test_carrying_the_unsmoothed_coarse_mesh_gives_the_fine_mesh(name):
    """The blocks scheme is nested: prolongation reproduces the finer mesh."""
    case = load_case(CASE_FILES[0].parent / f"{name}.yaml")
    coarse_topo = coarse_topology(case.with_divisions(2 * case.divisions))
    fine_topo = coarse_topology(case.with_divisions(6 * case.divisions))
    coarse = refine(coarse_topo, scheme="blocks")
    fine = refine(fine_topo, scheme="blocks")
    carried = _carry((coarse, 2 * case.divisions), fine_topo, fine)
    scale = float(np.ptp(fine.points, axis=0).max())
    np.testing.assert_allclose(carried.points, fine.points, rtol=0, atol=1e-13 * scale)


def test_multilevel_beats_one_level_on_a_fine_mesh():
    topo = coarse_topology(load_case(CASE_FILES[0].parent / "bench-square-square-hole.yaml")
                           .with_divisions(12))
    mesh = refine(topo, scheme="blocks")
    one, r1 = S.smooth(mesh)
    many, r2 = smooth_mesh(topo, mesh, "blocks")
    check_smoothed(mesh, many, r2, topo, 1, "blocks")
    assert r2.levels == (2, 6, 12) and r1.levels == ()
    assert r2.min_after >= r1.min_after and r2.mean_after > r1.mean_after


@functools.lru_cache(maxsize=None)
def _graded_outline(size=0.02):
    """A square with a square hole, sizes graded to size / 10 at the hole (issue 13)."""
    data = {"domain": {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
                       "holes": [[[0.25, 0.25], [0.75, 0.25], [0.75, 0.75], [0.25, 0.75]]]},
            "size": size, "sizes": [{"near": "hole-1", "size": size / 10, "grow": 1.2}]}
    case = case_from_data(data)
    topo = coarse_topology(case)
    return case, topo, refine(topo, scheme=case.scheme)


def test_region_budget_drops_only_the_later_rings():
    """A budget keeps the first ring always and a later ring only within it."""
    _, _, mesh = _graded_outline()
    quads = np.ascontiguousarray(mesh.quads, dtype=np.intp)
    sj, n = scaled_jacobian(mesh.points, quads), mesh.n_nodes
    one, two, three = (S._region(sj, quads, n, 0.05, r) for r in (1, 2, 3))
    assert one.sum() < two.sum() < three.sum() and not (one & ~two).any()
    assert np.array_equal(S._region(sj, quads, n, 0.05, 3, budget=0.0), one)
    assert np.array_equal(S._region(sj, quads, n, 0.05, 3, budget=1.0), three)
    # a budget between the two rings' sizes: the second ring in, the third out
    between = (two.sum() + three.sum()) / 2 / n
    assert np.array_equal(S._region(sj, quads, n, 0.05, 3, budget=between), two)
    assert np.array_equal(S._region(sj, quads, n, 1.0, 2, budget=0.0),
                          np.ones(n, dtype=bool))


def test_smoothing_within_a_region_budget_keeps_every_promise():
    _, topo, mesh = _graded_outline(0.04)
    full, r_full = S.smooth(mesh)
    small, r_small = S.smooth(mesh, region_budget=0.0)
    check_smoothed(mesh, small, r_small, topo, 1, "blocks")
    assert r_small.region_nodes < r_full.region_nodes


def test_polish_levels_smooth_within_the_region_budget(monkeypatch):
    """Levels that get ``polish`` sweeps take ``POLISH_REGION``; the others none."""
    from quadmesh.improve import multilevel as ML
    case, topo, mesh = _graded_outline()
    budgets = []
    real = ML.smooth

    def spy(*args, region_budget=None, **kwargs):
        budgets.append(region_budget)
        return real(*args, region_budget=region_budget, **kwargs)

    monkeypatch.setattr(ML, "smooth", spy)
    monkeypatch.setattr(ML, "FULL_SWEEPS_BELOW", mesh.n_quads - 1)   # only the finest polishes
    monkeypatch.setattr(ML, "SMALL_MESH", 0)
    monkeypatch.setattr(ML, "MEDIUM_MESH", 0)
    smoothed, report = ML.smooth_blocks(topo, mesh, case.smooth)
    assert budgets[:-1] == [None] * (len(budgets) - 1) and budgets[-1] == ML.POLISH_REGION
    check_smoothed(mesh, smoothed, report, topo, 1, "blocks")


def test_medium_meshes_get_more_light_sweeps(monkeypatch):
    """Between SMALL_MESH and MEDIUM_MESH quads every level gets the worst
    ``fraction`` with SMALL_MESH * SMALL_SWEEPS // quads sweeps; above, the case's."""
    from quadmesh.improve import multilevel as ML
    case, topo, mesh = _graded_outline()
    assert ML.SMALL_MESH < mesh.n_quads <= ML.MEDIUM_MESH and case.smooth.sweeps == 1
    seen = []
    real = ML.smooth

    def spy(m, options, **kwargs):
        seen.append((m.n_quads, options.sweeps, options.fraction))
        return real(m, options, **kwargs)

    monkeypatch.setattr(ML, "smooth", spy)
    smoothed, report = ML.smooth_blocks(topo, mesh, case.smooth)
    sweeps = ML.SMALL_MESH * ML.SMALL_SWEEPS // mesh.n_quads
    assert sweeps > 1 and len(seen) == len(report.levels) == 2
    assert [s[1:] for s in seen] == [(sweeps, case.smooth.fraction)] * 2
    check_smoothed(mesh, smoothed, report, topo, 1, "blocks")
    seen.clear()
    monkeypatch.setattr(ML, "MEDIUM_MESH", mesh.n_quads - 1)
    ML.smooth_blocks(topo, mesh, case.smooth)
    assert [s[1:] for s in seen] == [(1, case.smooth.fraction)] * 2


# ---------------------------------------------------------------------------
# the side floor and the joint max-min step, on random quality outlines


def _quality_outline(seed: int):
    """The coarse topology and unsmoothed n = 2 mesh of quality outline ``seed``,
    with the options the multilevel smoothing gives a mesh that small."""
    from quadmesh.input.random_outlines import star_outline
    from quadmesh.improve.multilevel import SMALL_FRACTION, SMALL_SWEEPS

    case = case_from_data(star_outline(np.random.default_rng(seed), kind="quality"))
    topo = coarse_topology(case)
    mesh = refine(topo, scheme=case.scheme)
    assert case.divisions == 2 and mesh.n_quads <= S.JOINT_QUADS
    options = dataclasses.replace(case.smooth, fraction=SMALL_FRACTION, sweeps=SMALL_SWEEPS)
    return topo, mesh, options


def test_without_the_side_floor_max_min_steps_collapse_sides():
    # seed 0: the corner sines alone drove a side to 0.0001 of its quad's
    # longest; the floor keeps every side at least a tenth (its default)
    topo, mesh, options = _quality_outline(0)
    free, _ = S.smooth(mesh, dataclasses.replace(options, side_ratio=0.0), joint=False)
    kept, report = S.smooth(mesh, options)
    assert side_ratio(free.points, free.quads).min() < 0.02
    assert side_ratio(kept.points, kept.quads).min() >= 0.1 * (1 - 1e-12)
    check_smoothed(mesh, kept, report, topo, None, "blocks")


@pytest.mark.parametrize("seed", [338, 482])
def test_the_joint_step_raises_what_single_node_moves_cannot(seed):
    # 338: a reflex hole corner whose five quads share 265 degrees as 43, 43,
    # 48, 68, 63 after the sweeps; the two worst rise only if the edges
    # between the others turn too (0.657 -> 0.713); 482: 0.696 -> 0.727
    topo, mesh, options = _quality_outline(seed)
    alone, _ = S.smooth(mesh, options, joint=False)
    joint, report = S.smooth(mesh, options, joint=True)
    low_alone = scaled_jacobian(alone.points, alone.quads).min()
    low_joint = scaled_jacobian(joint.points, joint.quads).min()
    assert low_alone < 0.70 <= low_joint
    check_smoothed(mesh, joint, report, topo, None, "blocks")
