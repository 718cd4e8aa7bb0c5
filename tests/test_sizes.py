"""Local sizes of outline cases (``sizes:``, issue 13): the field, the graded
coarse triangulation, the meshes built on it, and the round trip."""

from __future__ import annotations

import math

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import assume, HealthCheck, given, settings
from hypothesis import strategies as st

from quadmesh import case_from_data, coarse_topology, load_case, refine
from quadmesh.cli import main
from quadmesh.input.decompose import dump_case
from quadmesh.improve.multilevel import smooth_mesh
from quadmesh.input.outline import domain_from_data
from quadmesh.measure.quality import metrics
from quadmesh.input.sizes import SizeEntry, SizeField

from invariants import check_mesh

SQUARE_HOLE = {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
               "holes": [[[0.25, 0.25], [0.75, 0.25], [0.75, 0.75], [0.25, 0.75]]]}
PLATE = {"outer": [{"line": [[0.2, 0], [1, 0]], "name": "bottom"},
                   {"line": [[1, 0], [1, 1]], "name": "right"},
                   {"line": [[1, 1], [0, 1]], "name": "top"},
                   {"line": [[0, 1], [0, 0.2]], "name": "left"},
                   {"arc": {"center": [0, 0], "radius": 0.2, "start": 90, "end": 0},
                    "name": "hole"}]}


# --------------------------------------------------------------------------
# the field against a brute-force reference


def _reference_distance(x, y, entry_geometry) -> float:
    """Plain-Python distance from (x, y) to points, segments, arcs, a circle
    region and a box region (test code: loops are clearest)."""
    best = math.inf
    for px, py in entry_geometry.get("points", []):
        best = min(best, math.hypot(x - px, y - py))
    for (ax, ay), (bx, by) in entry_geometry.get("lines", []):
        dx, dy = bx - ax, by - ay
        t = ((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy)
        t = min(1.0, max(0.0, t))
        best = min(best, math.hypot(x - ax - t * dx, y - ay - t * dy))
    for cx, cy, r, start, sweep in entry_geometry.get("arcs", []):
        # sample the arc finely and refine around the nearest sample
        ts = [start + sweep * k / 20000 for k in range(20001)]
        best = min(best, min(math.hypot(x - cx - r * math.cos(t), y - cy - r * math.sin(t))
                             for t in ts))
    if "circle" in entry_geometry:
        cx, cy, r = entry_geometry["circle"]
        best = min(best, max(0.0, math.hypot(x - cx, y - cy) - r))
    if "box" in entry_geometry:
        (x0, y0), (x1, y1) = entry_geometry["box"]
        dx = max(x0 - x, 0.0, x - x1)
        dy = max(y0 - y, 0.0, y - y1)
        best = min(best, math.hypot(dx, dy))
    return best


def _random_polyline(rng, count):
    angles = np.sort(rng.uniform(0, 2 * np.pi, count))
    radii = rng.uniform(0.2, 1.0, count)
    pts = np.stack([radii * np.cos(angles), radii * np.sin(angles)], 1)
    return [(tuple(pts[i]), tuple(pts[(i + 1) % count])) for i in range(count)]


@pytest.mark.parametrize("segments", [5, 200])      # brute force and k-d tree paths
def test_field_matches_brute_force_reference(segments):
    rng = np.random.default_rng(13 + segments)
    geometries = [
        {"lines": _random_polyline(rng, segments)},
        {"points": [tuple(rng.uniform(-1, 1, 2))]},
        {"arcs": [(0.1, -0.2, 0.5, 0.3, 2.0)]},
        {"circle": (0.4, 0.4, 0.3)},
        {"box": ((-0.5, -0.2), (0.1, 0.3))},
    ]
    entries = []
    for g, (size, grow) in zip(geometries, [(0.01, 1.2), (0.02, 1.1), (0.005, 1.5),
                                            (0.03, 1.0), (0.015, 1.3)]):
        kw = {}
        if "lines" in g:
            kw["lines"] = np.array(g["lines"], dtype=float)
        if "points" in g:
            kw["points"] = np.array(g["points"], dtype=float)
        if "arcs" in g:
            kw["arcs"] = np.array(g["arcs"], dtype=float)
        if "circle" in g:
            kw["circle"] = np.array(g["circle"], dtype=float)
        if "box" in g:
            kw["box"] = np.array(g["box"], dtype=float)
        entries.append(SizeEntry(size=size, grow=grow, **kw))
    field = SizeField.of(0.2, entries)
    xy = rng.uniform(-1.5, 1.5, (300, 2))
    got = field(xy)
    for i, (x, y) in enumerate(xy.tolist()):
        want = min([0.2] + [e.size + (e.grow - 1) * _reference_distance(x, y, g)
                            for e, g in zip(entries, geometries)])
        # the arc reference is sampled (1e-4 of its length): a loose tolerance
        assert got[i] == pytest.approx(want, abs=1e-5), (x, y)
    # each entry's own distance too
    for e, g in zip(entries, geometries):
        d = e.distance(xy)
        want = [_reference_distance(x, y, g) for x, y in xy.tolist()]
        assert np.allclose(d, want, atol=1e-4 if "arcs" in g else 1e-12)


def test_field_is_clamped_and_reach_is_where_it_drops():
    e = SizeEntry(size=0.01, grow=1.2, points=np.array([[0.0, 0.0]]))
    field = SizeField.of(0.1, [e])
    x = np.array([[0.0, 0.0], [0.2, 0.0], [0.45, 0.0], [1.0, 0.0]])
    assert np.allclose(field(x), [0.01, 0.05, 0.1, 0.1])
    # the size reaches 0.1 at distance (0.1 - 0.01) / 0.2 = 0.45
    assert np.allclose(field.reach(x), [0.0, 0.0, 0.0, 0.55])
    coarse = field.coarse(8)
    assert coarse.size == pytest.approx(0.8)
    assert coarse.slopes[0] == pytest.approx(0.5)    # 8 * 0.2 = 1.6, capped


def test_near_names_a_segment_a_loop_or_a_point():
    base = {"domain": {**PLATE}, "size": 0.1}
    xy = np.array([[0.0, 0.25], [0.9, 0.9]])
    for near, at_hole in (("hole", 0.01), ("left", 0.01), ("outer", 0.01)):
        case = case_from_data({**base, "sizes": [{"near": near, "size": 0.01}]})
        h = case.domain.sizes(xy)
        assert h[0] == pytest.approx(at_hole + 0.2 * 0.05 if near == "hole" else at_hole)
    holed = {"domain": SQUARE_HOLE, "size": 0.1,
             "sizes": [{"near": "hole-1", "size": 0.01}]}
    field = case_from_data(holed).domain.sizes
    assert field(np.array([[0.25, 0.5], [0.1, 0.5]])) == pytest.approx([0.01, 0.04])


# --------------------------------------------------------------------------
# graded coarse triangulations


def _coarse(case):
    topo = coarse_topology(case)
    return topo, topo.vertex_xy[topo.corners[:, :3]]


def _angles_deg(xy):
    e = np.roll(xy, -1, axis=1) - xy
    f = np.roll(xy, 1, axis=1) - xy
    return np.degrees(np.arctan2(np.abs(e[..., 0] * f[..., 1] - e[..., 1] * f[..., 0]),
                                 (e * f).sum(-1)))


GRADED = [
    ("square-hole", {"domain": SQUARE_HOLE, "size": 0.02,
                     "sizes": [{"near": "hole-1", "size": 0.002}]}),
    ("plate-arc", {"domain": PLATE, "size": 0.05,
                   "sizes": [{"near": "hole", "size": 0.005}]}),
    ("point-and-box", {"domain": SQUARE_HOLE, "size": 0.03,
                       "sizes": [{"near": [0.1, 0.1], "size": 0.003, "grow": 1.3},
                                 {"inside": {"box": [[0.8, 0.3], [0.95, 0.7]]},
                                  "size": 0.006}]}),
]


@pytest.mark.parametrize("name,data", GRADED, ids=[g[0] for g in GRADED])
def test_graded_coarse_triangles_follow_the_field_with_good_angles(name, data):
    case = case_from_data(data)
    topo, xy = _coarse(case)
    uniform = case_from_data({k: v for k, v in data.items() if k != "sizes"})
    assert topo.n_patches > 1.5 * coarse_topology(uniform).n_patches   # it refined
    ang = _angles_deg(xy)
    # no angle below 30 (issue 13): the refinement's bound, and what the last
    # pass of the triangulator lifts the corner flips and the valence repair
    # back to (measured 34.7-37.1 here; 21.6-29.8 before that pass)
    assert ang.min() >= 30.0
    assert np.median(ang.min(axis=1)) >= 40.0
    # coarse edges follow n * h: hardly any triangle coarser than the field
    # at its centre (refinement stops at circumradius 0.8 n h); the corner
    # guard circles are not refined, so an entry beside a corner (the point
    # entry here, 0.14 from the corner) keeps the corner's triangles: up to
    # 2.7x (the 99th percentile, 1.9x); 3.0x since the triangulator's last
    # angle pass moves the vertices there (the corner seeds too) to lift angles
    field = case.domain.sizes.coarse(case.divisions)
    length = np.hypot(*(np.roll(xy, -1, axis=1) - xy).transpose(2, 0, 1)).mean(axis=1)
    ratio = length / field(xy.mean(axis=1))
    assert np.percentile(ratio, 95) < 1.5 and ratio.max() < 3.5
    assert np.median(ratio) > 0.5
    # grading: coarse triangles sharing an edge differ in size by a bounded factor
    tri_edges = np.stack([topo.corners[:, [0, 1]], topo.corners[:, [1, 2]],
                          topo.corners[:, [2, 0]]], 1).reshape(-1, 2)
    k = np.sort(tri_edges, axis=1)
    k = k[:, 0] * topo.vertex_xy.shape[0] + k[:, 1]
    order = np.argsort(k, kind="stable")
    pair = np.flatnonzero(k[order][1:] == k[order][:-1])
    a, b = order[pair] // 3, order[pair + 1] // 3
    u, w = xy[:, 1] - xy[:, 0], xy[:, 2] - xy[:, 0]
    area = 0.5 * np.abs(u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    grade = np.sqrt(np.maximum(area[a], area[b]) / np.minimum(area[a], area[b]))
    assert grade.max() < 2.5


@pytest.mark.parametrize("name,data", GRADED, ids=[g[0] for g in GRADED])
def test_graded_meshes_keep_every_invariant_and_quality(name, data):
    case = case_from_data(data)
    topo = coarse_topology(case)
    mesh = refine(topo)
    check_mesh(mesh, topo, holes=len(data["domain"].get("holes", [])))
    smoothed, _ = smooth_mesh(topo, mesh, case.scheme, case.smooth)
    check_mesh(smoothed, topo, holes=len(data["domain"].get("holes", [])),
               patch_areas=False)
    sj = metrics(smoothed.points, smoothed.quads).scaled_jacobian
    # (min >= 0.70 and mean >= 0.95 need n >= 16: bench/bench_outline.py
    # --graded at 100k quads; these small cases have n = 2 or 4, where
    # uniform meshes reach 0.72 / 0.86)
    assert sj.min() >= 0.60 and sj.mean() >= 0.80
    # elements are finer near the entries: the smallest quads sit where h is small
    area = np.abs(metrics(smoothed.points, smoothed.quads).area) \
        if hasattr(metrics(smoothed.points, smoothed.quads), "area") else None
    centre = smoothed.points[smoothed.quads].mean(axis=1)
    h = case.domain.sizes(centre)
    edge = np.hypot(*(smoothed.points[smoothed.quads[:, 1]]
                      - smoothed.points[smoothed.quads[:, 0]]).T)
    # hardly coarser than the field asks (to the kernels' spread of edge
    # lengths; beside a corner's guard, see above, up to 1.6x)
    assert np.percentile(edge / h, 95) < 1.4     # (measured up to 1.30)
    del area


def test_graded_curved_nodes_stay_on_the_circle():
    case = case_from_data({"domain": PLATE, "size": 0.05,
                           "sizes": [{"near": "hole", "size": 0.005}]})
    topo = coarse_topology(case)
    mesh = refine(topo)
    hole = mesh.set_nodes("hole")
    r = np.hypot(*mesh.points[hole].T)
    assert np.allclose(r, 0.2, atol=1e-12)


def test_decompose_round_trip_of_a_graded_case(tmp_path):
    case_file = tmp_path / "graded.yaml"
    case_file.write_text(
        "domain:\n"
        "  outer: [[0, 0], [1, 0], [1, 1], [0, 1]]\n"
        "  holes: [{circle: {center: [0.5, 0.5], radius: 0.15}, name: pin}]\n"
        "size: 0.05\n"
        "sizes:\n"
        "  - {near: pin, size: 0.005}\n"
        "  - {inside: {box: [[0, 0], [0.2, 0.2]]}, size: 0.01, grow: 1.1}\n")
    out = tmp_path / "coarse.yaml"
    result = CliRunner().invoke(main, ["decompose", str(case_file), "-o", str(out)])
    assert result.exit_code == 0, result.output
    case, explicit = load_case(case_file), load_case(out)
    assert explicit.domain is None
    a, b = refine(coarse_topology(case)), refine(coarse_topology(explicit))
    assert np.array_equal(a.points, b.points) and np.array_equal(a.quads, b.quads)
    assert dump_case(explicit) == dump_case(case)


def test_an_entry_larger_than_the_size_changes_nothing():
    plain = case_from_data({"domain": SQUARE_HOLE, "size": 0.05})
    big = case_from_data({"domain": SQUARE_HOLE, "size": 0.05,
                          "sizes": [{"near": "hole-1", "size": 0.5}]})
    assert big.domain.sizes is None
    assert np.array_equal(plain.point_xy, big.point_xy)


@settings(max_examples=8, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(x=st.floats(0.05, 0.95), y=st.floats(0.05, 0.95),
       ratio=st.sampled_from([3.0, 10.0]), grow=st.sampled_from([1.1, 1.2, 1.5]),
       kind=st.sampled_from(["point", "circle", "hole"]))
def test_random_graded_cases_give_valid_meshes(x, y, ratio, grow, kind):
    size = 0.04
    if kind == "point":
        entry = {"near": [x, y]}
    elif kind == "circle":
        entry = {"inside": {"circle": {"center": [x, y], "radius": 0.05}}}
    else:
        entry = {"near": "hole-1"}
    entry.update(size=size / ratio, grow=grow)
    case = case_from_data({"domain": SQUARE_HOLE, "size": size, "sizes": [entry]})
    topo = coarse_topology(case)
    mesh = refine(topo)
    check_mesh(mesh, topo, holes=1)
    smoothed, _ = smooth_mesh(topo, mesh, case.scheme, case.smooth)
    sj = metrics(smoothed.points, smoothed.quads).scaled_jacobian
    assert sj.min() > 0.5
    assert abs(np.abs(domain_from_data(SQUARE_HOLE, size).area()) - 0.75) < 1e-12


# --------------------------------------------------------------------------
# the triangulator's speed parts: points put into the present triangulation


def _vertex_sets(tri) -> set:
    return set(map(tuple, np.sort(tri, axis=1).tolist()))


@settings(max_examples=25, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(1, 80),
       spread=st.sampled_from([0.02, 0.1, 0.4]))
def test_points_put_into_a_delaunay_triangulation_give_the_fresh_one(seed, count, spread):
    """:func:`_delaunay_with` (the refinement's insertion of a round's points
    by re-triangulating their cavities) gives the Delaunay triangulation of
    all points (random points: no four cocircular), clustered new points
    (one cavity) or spread ones (many) alike; the kept triangles come first,
    in order."""
    from quadmesh.input.triangulate import _delaunay, _delaunay_with

    rng = np.random.default_rng(seed)
    old = np.concatenate([[[0, 0], [1, 0], [1, 1], [0, 1]], rng.uniform(0, 1, (300, 2))])
    new = rng.uniform(0.5 - spread, 0.5 + spread, (count, 2))
    pts = np.concatenate([old, new])
    tri = _delaunay(old)
    got = _delaunay_with(pts, tri, np.arange(old.shape[0], pts.shape[0]))
    assert got is not None
    out, kept = got
    assert _vertex_sets(out) == _vertex_sets(_delaunay(pts)) and out.shape[0] == len(_vertex_sets(out))
    assert np.array_equal(out[:int(kept.sum())], tri[kept])
    # and it reads only the cavities: most triangles are kept as they were
    assert kept.sum() >= tri.shape[0] - 12 * count


@settings(max_examples=15, deadline=None, derandomize=True)
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(1, 40))
def test_points_put_into_a_domain_triangulation_keep_it_conforming(seed, count):
    """Into the domain's part of a triangulation (the triangles outside the
    outline dropped) the new points go without losing a boundary edge: the
    result tiles the domain (counter-clockwise, the same area, each interior
    edge in two triangles, each boundary edge in one), or is None (the
    caller triangulates afresh)."""
    from quadmesh.input.outline import sample_boundary
    from quadmesh.input.triangulate import (_delaunay, _delaunay_with, _inside_triangles,
                                            _signed, boundary_distance, inside)

    domain = domain_from_data(SQUARE_HOLE, 0.05)
    bs = sample_boundary(domain, 0.05)
    rng = np.random.default_rng(seed)
    cand = rng.uniform(0, 1, (4000, 2))
    dist, local = boundary_distance(bs, cand)
    cand = cand[inside(bs, cand) & (dist > 0.3 * local)]
    old, new = cand[:150], cand[150:150 + count]
    pts = np.concatenate([bs.points, old, new])
    n_old = bs.points.shape[0] + old.shape[0]
    tri = _inside_triangles(bs, pts[:n_old], _delaunay(pts[:n_old]))
    got = _delaunay_with(pts, tri, np.arange(n_old, pts.shape[0]))
    assume(got is not None)             # a cavity that does not tile: the caller re-triangulates
    out = got[0]
    assert (_signed(pts, out) > 0).all()
    assert abs(_signed(pts, out).sum() - _signed(pts, tri).sum()) < 1e-12
    assert abs(_signed(pts, out).sum() - 0.75) < 1e-12
    assert set(np.unique(out)) == set(range(pts.shape[0]))
    e = np.concatenate([out[:, [0, 1]], out[:, [1, 2]], out[:, [2, 0]]])
    n = pts.shape[0]
    key = e[:, 0] * n + e[:, 1]
    assert np.unique(key).size == key.size                  # no edge twice one way
    twin = np.isin(key, e[:, 1] * n + e[:, 0])
    wall = bs.edges[:, 0] * n + bs.edges[:, 1]
    assert set(key[~twin]) == set(wall)                     # the rim is the boundary


@settings(max_examples=10, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(x=st.floats(0.05, 0.95), y=st.floats(0.05, 0.95),
       ratio=st.sampled_from([4.0, 10.0, 20.0]), grow=st.sampled_from([1.1, 1.2, 1.5]),
       kind=st.sampled_from(["point", "hole"]))
def test_random_graded_coarse_triangulations_are_valid_and_follow_the_field(
        x, y, ratio, grow, kind):
    """The graded coarse triangulation (refinement by insertion into the
    present triangulation, corner flips by rings) ends, tiles the domain,
    keeps every angle at 30 degrees or more (the square hole has no corner
    below 60) and follows the field within the refinement's bounds."""
    size = 0.04
    entry = {"near": [x, y]} if kind == "point" else {"near": "hole-1"}
    entry.update(size=size / ratio, grow=grow)
    case = case_from_data({"domain": SQUARE_HOLE, "size": size, "sizes": [entry]})
    topo, xy = _coarse(case)
    u, w = xy[:, 1] - xy[:, 0], xy[:, 2] - xy[:, 0]
    area = 0.5 * (u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0])
    assert (area > 0).all() and abs(area.sum() - 0.75) < 1e-9
    tri = topo.corners[:, :3]
    e = np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]])
    k = np.sort(e, axis=1)
    _, count = np.unique(k[:, 0] * topo.vertex_xy.shape[0] + k[:, 1], return_counts=True)
    assert count.max() == 2                                 # a manifold
    assert _angles_deg(xy).min() >= 30.0
    field = case.domain.sizes.coarse(case.divisions)
    length = np.hypot(*(np.roll(xy, -1, axis=1) - xy).transpose(2, 0, 1)).mean(axis=1)
    r = length / field(xy.mean(axis=1))
    assert np.percentile(r, 95) < 1.5 and np.median(r) > 0.5
