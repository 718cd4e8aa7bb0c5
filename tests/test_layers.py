"""Boundary layers (issue 13 part 2): ``boundary_layers`` along outline boundaries.

Invariants of layered meshes, graded row thicknesses on straight walls, rows on
concentric circles along curved walls, corner quality on the five bench
domains, sets on the wall, the decompose round trip and the explicit form.
Bad input is in ``bad_cases/boundary-layers-*.yaml`` (test_errors.py).
"""

from __future__ import annotations

import copy
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner

from invariants import check_layered_mesh
from quadmesh import build, case_from_data, coarse_topology, load_case, refine
from quadmesh.cli import main
from quadmesh.input.decompose import dump_case
from quadmesh.improve.layers import attach, layer_counts
from quadmesh.refinement.mesher import counts
from quadmesh.improve.multilevel import smooth_mesh
from quadmesh.pipeline import pipeline
from quadmesh.measure.quality import scaled_jacobian

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))
from bench_outline import DOMAINS  # noqa: E402

#: The bench domains' sizes (about 2-4k quads each) and the boundary each
#: layer follows: the hole (the quarter plate's arc, named here).
SIZES = {"square-hole": 0.02, "annulus": 0.1, "hexagon-hole": 0.02,
         "pentagon-square-hole": 0.04, "quarter-plate": 0.02}


def bench_case(name: str, size: float | None = None, **layer):
    dom = copy.deepcopy(DOMAINS[name])
    along = "hole-1"
    if name == "quarter-plate":
        dom["outer"][3] = {"arc": dom["outer"][3]["arc"], "name": "hole"}
        dom["outer"][0] = {"line": [[0.3, 0], [1, 0]], "name": "bottom"}
        along = "hole"
    size = size or SIZES[name]
    spec = {"along": along, "first": size / 20, "ratio": 1.2, "count": 8} | layer
    return {"domain": dom, "size": size, "boundary_layers": [spec]}


def built(data, **options):
    """The mesh ``quadmesh build`` makes (the pipeline: refine, smooth, layers)."""
    case = case_from_data(data)
    result = pipeline(case, quality=False, **options)
    return case, result.topology, result.mesh


@pytest.mark.parametrize("name", list(DOMAINS))
def test_bench_domains_invariants_and_layer_quality(name):
    case, topo, mesh = built(bench_case(name))
    curved = name in ("annulus", "quarter-plate")
    # curved walls: the mesh is the polygon through its nodes on the circles
    check_layered_mesh(mesh, topo, abs(case.domain.area()),
                       area_rtol=2e-3 if curved else 1e-12)
    interior = counts(topo).quads
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[interior:].min() >= 0.5, sj[interior:].min()
    assert layer_counts(topo)[1] == mesh.n_quads - interior > 0


def _rows(mesh, topo, count):
    """Layer quads as (S, count, 4) node tables, wall row first."""
    interior = counts(topo).quads
    return mesh.quads[interior:].reshape(-1, count, 4)


def test_row_thicknesses_on_a_straight_wall():
    first, ratio, count = 0.001, 1.2, 8
    case, topo, mesh = built(bench_case("square-hole", first=first, ratio=ratio,
                                        count=count))
    q = _rows(mesh, topo, count)
    p = mesh.points
    # distance of each row's upper line from the wall line, per column: sides on
    # the hole's bottom wall y = 0.25 (the layer grows downwards there)
    wall = p[q[:, 0, 0]]
    on_bottom = (np.abs(wall[:, 1] - 0.25) < 1e-12) & (np.abs(p[q[:, 0, 1], 1] - 0.25) < 1e-12)
    assert on_bottom.sum() > 10
    lines = np.concatenate([p[q[on_bottom, :, 0], 1], p[q[on_bottom, -1:, 3], 1]], axis=1)
    thick = -np.diff(lines, axis=1)                     # (columns, count)
    expect = first * ratio ** np.arange(count)
    np.testing.assert_allclose(thick, np.broadcast_to(expect, thick.shape), rtol=1e-9)


def test_rows_on_concentric_circles_along_a_curved_wall():
    first, ratio, count = 0.005, 1.2, 8
    case, topo, mesh = built(bench_case("annulus", first=first, ratio=ratio, count=count))
    q = _rows(mesh, topo, count)
    r = np.hypot(*mesh.points[q[:, :, 0]].transpose(2, 0, 1))      # (S, count)
    expect = 1.25 + np.concatenate([[0], np.cumsum(first * ratio ** np.arange(count - 1))])
    np.testing.assert_allclose(r, np.broadcast_to(expect, r.shape), rtol=1e-12)
    # the hole's set is on the true wall circle
    ends = mesh.side_nodes(mesh.boundary_sets["hole-1"])[:, :2]
    np.testing.assert_allclose(np.hypot(*mesh.points[ends].reshape(-1, 2).T), 1.25,
                               rtol=1e-12)


def test_layer_ending_on_other_boundaries_joins_their_sets():
    case, topo, mesh = built(bench_case("quarter-plate"))
    p = mesh.points
    hole = mesh.side_nodes(mesh.boundary_sets["hole"])[:, :2]
    np.testing.assert_allclose(np.hypot(*p[hole].reshape(-1, 2).T), 0.3, rtol=1e-12)
    bottom = mesh.side_nodes(mesh.boundary_sets["bottom"])[:, :2]
    xy = p[bottom]
    np.testing.assert_allclose(xy[..., 1], 0, atol=1e-15)
    # the bottom set now starts at the wall (0.3, 0) and runs to (1, 0) unbroken
    assert np.isclose(xy[0, 0, 0], 0.3) and np.isclose(xy[-1, 1, 0], 1.0)
    assert np.array_equal(bottom[1:, 0], bottom[:-1, 1])
    # the layer's end column: count sides along y = 0 between 0.3 and 0.3 + T
    T = case.boundary_layers[0].thickness
    inside = (xy[:, 1, 0] <= 0.3 + T + 1e-12)
    assert inside.sum() == 8


def test_outline_and_decomposed_case_give_the_same_mesh(tmp_path):
    data = bench_case("quarter-plate", size=0.05)
    case, topo, mesh = built(data)
    text = dump_case(case)
    assert "boundary_layers:" in text
    path = tmp_path / "coarse.yaml"
    path.write_text(text)
    again = load_case(path)
    topo2 = coarse_topology(again)
    mesh2 = refine(topo2)
    mesh2, _ = smooth_mesh(topo2, mesh2, again.scheme, again.smooth)
    mesh2 = attach(mesh2)
    assert np.array_equal(mesh.points, mesh2.points)
    assert np.array_equal(mesh.quads, mesh2.quads)
    assert {k: v.tolist() for k, v in mesh.boundary_sets.items()} == \
        {k: v.tolist() for k, v in mesh2.boundary_sets.items()}


def test_cli_decompose_round_trip_and_check_counts(tmp_path):
    import yaml

    src = tmp_path / "plate.yaml"
    src.write_text(yaml.safe_dump(bench_case("square-hole", size=0.05)))
    runner = CliRunner()
    r = runner.invoke(main, ["decompose", str(src), "-o", str(tmp_path / "c.yaml")])
    assert r.exit_code == 0, r.output
    outs = []
    for case_file in (src, tmp_path / "c.yaml"):
        out = tmp_path / f"{case_file.stem}.msh"
        r = runner.invoke(main, ["build", str(case_file), "-o", str(out), "--json"])
        assert r.exit_code == 0, r.output
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    import json
    built_summary = json.loads(r.stdout)
    r = runner.invoke(main, ["check", str(src), "--json"])
    checked = json.loads(r.stdout)
    assert (checked["nodes"], checked["quads"]) == (built_summary["nodes"],
                                                    built_summary["quads"])
    assert checked["area"] == pytest.approx(built_summary["area"], rel=1e-12)
    assert checked["area"] == pytest.approx(0.75, rel=1e-12)


def test_library_build_attaches_layers():
    data = bench_case("hexagon-hole", size=0.05)
    case = case_from_data(data)
    mesh = build(case)
    topo = coarse_topology(case)
    assert mesh.n_quads == counts(topo).quads + layer_counts(topo)[1]
    check_layered_mesh(mesh, mesh.coarse, case.domain.area())


def test_layer_along_the_outer_loop_convex_corners():
    data = {"domain": {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
                       "holes": [{"circle": {"center": [0.5, 0.5], "radius": 0.2}}]},
            "size": 0.04,
            "boundary_layers": [{"along": "outer", "first": 0.002, "ratio": 1.2, "count": 6},
                                {"along": "hole-1", "first": 0.002, "ratio": 1.1, "count": 4}]}
    case, topo, mesh = built(data)
    check_layered_mesh(mesh, topo, case.domain.area(), area_rtol=2e-3)
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[counts(topo).quads:].min() >= 0.5
    ends = mesh.side_nodes(mesh.boundary_sets["outer"])[:, :2]
    xy = mesh.points[ends].reshape(-1, 2)
    on_wall = np.isclose(xy, 0, atol=1e-12) | np.isclose(xy, 1, rtol=0, atol=1e-12)
    assert on_wall.any(axis=1).all()


def test_layers_with_paper_scheme_and_no_smoothing():
    data = bench_case("pentagon-square-hole", size=0.08) | {"scheme": "paper",
                                                            "smooth": False}
    case, topo, mesh = built(data)
    check_layered_mesh(mesh, topo, case.domain.area())


@pytest.mark.parametrize("seed", range(4))
def test_random_polygon_holes(seed):
    """Random convex polygon holes in a square: valid layers, SJ >= 0.5 there."""
    rng = np.random.default_rng(seed)
    k = int(rng.integers(3, 8))
    # corners spread round the circle (no sliver edges), jittered
    angles = np.linspace(0, 2 * np.pi, k, endpoint=False) + rng.uniform(0, 0.3, k)
    r = rng.uniform(0.12, 0.2)
    hole = (0.5 + r * np.stack([np.cos(angles), np.sin(angles)], axis=1)).tolist()
    size = 0.02
    data = {"domain": {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]], "holes": [hole]},
            "size": size,
            "boundary_layers": [{"along": "hole-1", "first": size / 20, "ratio": 1.2,
                                 "count": 8}]}
    case, topo, mesh = built(data)
    check_layered_mesh(mesh, topo, case.domain.area())
    sj = scaled_jacobian(mesh.points, mesh.quads)
    # a hole corner of interior angle a leaves the domain 360 - a; its miter
    # quads have corner angles (360 - a) / 2 and 180 minus that
    assert sj[counts(topo).quads:].min() >= 0.5


def test_second_order_layer_rows_follow_the_circles():
    case, topo, mesh = built(bench_case("annulus"), order=2)
    interior = counts(topo).quads
    q, hi = mesh.quads[interior:], mesh.higher[interior:]
    p = mesh.points
    for side in (0, 2):                          # the row sides (along the wall)
        r_mid = np.hypot(*p[hi[:, side]].T)
        r_end = np.hypot(*p[q[:, side]].T)
        np.testing.assert_allclose(r_mid, r_end, rtol=1e-12)
    # the radial sides are straight: midpoints
    np.testing.assert_allclose(p[hi[:, 1]], 0.5 * (p[q[:, 1]] + p[q[:, 2]]), atol=1e-15)


def test_a_named_node_at_a_corner_the_layer_moves_is_the_wall_node():
    data = bench_case("quarter-plate", size=0.05) | {"nodes": {"hole-top": [0, 0.3]}}
    case, topo, mesh = built(data)
    node = mesh.node_sets["hole-top"]
    np.testing.assert_allclose(mesh.points[node], [[0, 0.3]], atol=1e-15)
    # and the decomposed case names the same node
    again = case_from_data(__import__("yaml").safe_load(dump_case(case)))
    mesh2 = pipeline(again, quality=False).mesh
    assert np.array_equal(mesh2.node_sets["hole-top"], node)


def test_divisions_option_keeps_the_rows():
    data = bench_case("square-hole", size=0.05)
    case = case_from_data(data)
    fine = pipeline(case, divisions=2 * case.divisions, quality=False)
    check_layered_mesh(fine.mesh, fine.topology, case.domain.area())
    assert layer_counts(fine.topology)[1] == \
        2 * layer_counts(pipeline(case, quality=False).topology)[1]


# --------------------------------------------------------------------------
# random inputs of the same kind as the bench domains


from hypothesis import HealthCheck, Phase, example, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from quadmesh.errors import CaseError  # noqa: E402


@st.composite
def layered_plates(draw):
    """A rectangle with one circular or convex polygonal hole (corners jittered
    round a circle) and layers of random grading on the hole, the outer loop
    or both."""
    width = draw(st.floats(1.0, 2.0))
    cx = draw(st.floats(0.35, width - 0.35))
    cy = draw(st.floats(0.35, 0.65))
    r = draw(st.floats(0.08, 0.22))
    sides = draw(st.sampled_from([0, 3, 4, 5, 6, 8]))
    if sides:
        turn = draw(st.floats(0, 2 * math.pi))
        jitter = draw(st.lists(st.floats(0, 0.3), min_size=sides, max_size=sides))
        a = turn + np.linspace(0, 2 * np.pi, sides, endpoint=False) + \
            np.array(jitter) * (2 * np.pi / sides)
        hole = (np.array([cx, cy]) + r * np.stack([np.cos(a), np.sin(a)], axis=1)).tolist()
    else:
        hole = {"circle": {"center": [cx, cy], "radius": r}}
    size = draw(st.floats(0.015, 0.04))
    where = draw(st.sampled_from([["hole-1"], ["outer"], ["outer", "hole-1"]]))
    layers = [{"along": name, "first": size * draw(st.floats(0.02, 0.2)),
               "ratio": draw(st.floats(1.0, 1.3)), "count": draw(st.integers(1, 10))}
              for name in where]
    return {"domain": {"outer": [[0, 0], [width, 0], [width, 1], [0, 1]],
                       "holes": [hole]}, "size": size, "boundary_layers": layers}


def _corner_bound(data) -> float:
    """sin(a / 2) for the sharpest corner ``a`` of the domain (the hole's
    corners leave the domain 360 - a): what a miter quad there reaches."""
    hole = data["domain"]["holes"][0]
    bound = math.sin(math.radians(45))                 # the rectangle's corners
    if isinstance(hole, list):
        p = np.array(hole)
        u, w = np.roll(p, 1, axis=0) - p, np.roll(p, -1, axis=0) - p
        a = np.arccos(np.clip((u * w).sum(1) / np.hypot(*u.T) / np.hypot(*w.T), -1, 1))
        bound = min(bound, float(np.sin(a / 2).min()))
    return bound


@settings(max_examples=12, deadline=None, phases=[Phase.explicit, Phase.generate],
          suppress_health_check=[HealthCheck.too_slow])
@given(layered_plates())
def test_random_layered_plates_mesh_validly_or_refuse(data):
    """Valid, or refused as too thick; the layer's quads reach min(0.5,
    sin(a / 2)) at the sharpest corner ``a`` (0.5 whenever no corner is below
    60 degrees)."""
    try:
        case, topo, mesh = built(data)
    except CaseError as exc:       # a layer too thick for its place: said so
        assert any(w in str(exc) for w in ("thicker", "overlaps", "folds")), str(exc)
        return
    curved = not isinstance(data["domain"]["holes"][0], list)
    check_layered_mesh(mesh, topo, case.domain.area(), area_rtol=2e-3 if curved else 1e-12)
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[counts(topo).quads:].min() >= min(0.5, _corner_bound(data)) - 1e-9


QUARTER_PLATE = {"outer": [{"line": [[0.3, 0], [1, 0]], "name": "bottom"},
                           {"line": [[1, 0], [1, 1]], "name": "right"},
                           {"line": [[1, 1], [0, 1]], "name": "top"},
                           {"line": [[0, 1], [0, 0.3]], "name": "left"},
                           {"arc": {"center": [0, 0], "radius": 0.3, "start": 90, "end": 0},
                            "name": "hole"}]}


@pytest.mark.parametrize("along", [["outer"], ["bottom"], ["left", "hole", "bottom"]],
                         ids=["outer", "bottom-ends-on-the-arc", "three-segments"])
def test_corners_with_arcs_and_ends_on_arcs(along):
    first, ratio, count = 0.001, 1.2, 8
    data = {"domain": QUARTER_PLATE, "size": 0.02,
            "boundary_layers": [{"along": along, "first": first, "ratio": ratio,
                                 "count": count}]}
    case, topo, mesh = built(data, order=2)
    interior = counts(topo).quads
    p = mesh.points
    lin = replace_higher(mesh)
    check_layered_mesh(lin, topo, case.domain.area(), area_rtol=2e-3)
    sj = scaled_jacobian(p, mesh.quads)
    assert sj[interior:].min() >= 0.5
    # the hole's set (with the end column of a layer ending on the arc) and
    # its mid-side nodes are on the true circle
    sides = mesh.boundary_sets["hole"]
    on_hole = np.concatenate([mesh.side_nodes(sides)[:, :2].ravel(),
                              mesh.higher[sides[:, 0], sides[:, 1]]])
    np.testing.assert_allclose(np.hypot(*p[on_hole].T), 0.3, rtol=1e-12)
    # the bottom wall: its set on y = 0 from x = 0.3 to 1, and rows at the
    # graded distances above it (columns away from the corners)
    bottom = mesh.side_nodes(mesh.boundary_sets["bottom"])[:, :2]
    assert np.abs(p[bottom, 1]).max() == 0
    assert np.isclose(p[bottom, 0].min(), 0.3) and np.isclose(p[bottom, 0].max(), 1.0)
    q = mesh.quads[interior:interior + _column_quads(topo)]   # not the corner blocks
    wall = (p[q[:, 0], 1] == 0) & (p[q[:, 1], 1] == 0)
    expect = np.concatenate([[0], np.cumsum(first * ratio ** np.arange(count))])
    assert wall.sum() > 10
    rows = p[q[np.flatnonzero(wall)[:, None] + np.arange(count)][:, :, 3], 1]
    np.testing.assert_allclose(rows, np.broadcast_to(expect[1:], rows.shape), rtol=1e-9)


def _column_quads(topo) -> int:
    """How many layer quads are in columns (the rest, after them, in corner blocks)."""
    from quadmesh.improve.layers import _plan

    groups, _ = _plan(topo)
    layers = topo.case.boundary_layers
    return sum(g.keys.shape[0] * layers[g.layers[0]].count for g in groups)


def replace_higher(mesh):
    """The 4-node mesh under a second-order one (for the corner invariants)."""
    from dataclasses import replace
    used = np.unique(mesh.quads)
    assert np.array_equal(used, np.arange(used.size))
    return replace(mesh, points=mesh.points[:used.size], higher=None)


def test_hole_names_follow_the_domain_order():
    data = {"domain": {"outer": [[0, 0], [2, 0], [2, 1], [0, 1]],
                       "holes": [{"circle": {"center": [0.5, 0.5], "radius": 0.2}},
                                 [[1.3, 0.3], [1.7, 0.3], [1.7, 0.7], [1.3, 0.7]]]},
            "size": 0.04,
            "boundary_layers": [{"along": "hole-2", "first": 0.002, "ratio": 1.2,
                                 "count": 5}]}
    case, topo, mesh = built(data)
    check_layered_mesh(mesh, topo, case.domain.area(), area_rtol=2e-3)
    wall = mesh.points[mesh.side_nodes(mesh.boundary_sets["hole-2"])[:, :2]].reshape(-1, 2)
    # the square hole's wall, exactly where the outline puts it
    on_square = np.isclose(wall[:, 0], 1.3) | np.isclose(wall[:, 0], 1.7) | \
        np.isclose(wall[:, 1], 0.3) | np.isclose(wall[:, 1], 0.7)
    assert on_square.all() and wall[:, 0].min() >= 1.3 - 1e-12
    assert mesh.n_quads - counts(topo).quads == layer_counts(topo)[1] > 0


def test_the_layers_phase_is_timed_in_order():
    from quadmesh.pipeline import PHASES

    result = pipeline(ROOT / "cases" / "outline-quarter-plate-layers.yaml", order=2)
    assert list(result.seconds) == [p for p in PHASES if p in result.seconds]
    assert {"smooth", "layers", "elevate"} <= set(result.seconds)
    assert result.summary()["quads"] == result.mesh.n_quads


# --------------------------------------------------------------------------
# layers that meet at corners, and sharp corners (corner blocks)


def _round_trip_same(case, mesh, **options):
    """``quadmesh decompose``'s explicit case meshes to the same mesh and sets."""
    import yaml

    again = case_from_data(yaml.safe_load(dump_case(case)))
    mesh2 = pipeline(again, quality=False, **options).mesh
    assert np.array_equal(mesh.points, mesh2.points)
    assert np.array_equal(mesh.quads, mesh2.quads)
    assert {k: v.tolist() for k, v in mesh.boundary_sets.items()} == \
        {k: v.tolist() for k, v in mesh2.boundary_sets.items()}


def _has_points(points, want, tol=1e-12):
    d = np.hypot(*(points[None, :, :] - want[:, None, :]).transpose(2, 0, 1))
    return d.min(axis=1) <= tol


def test_two_layers_meet_at_a_convex_corner_in_a_block():
    """``along: wall-a`` and ``along: wall-b`` with different first, ratio and
    count meet at a right angle: a corner block of count_a x count_b
    rectangles on the grid of both layers' row lines."""
    a = {"first": 0.002, "ratio": 1.2, "count": 6}
    b = {"first": 0.003, "ratio": 1.1, "count": 4}
    data = {"domain": {"outer": [{"line": [[0, 0], [1, 0]], "name": "wall-a"},
                                 {"line": [[1, 0], [1, 1]], "name": "wall-b"},
                                 [1, 1], [0, 1]]},
            "size": 0.05,
            "boundary_layers": [{"along": "wall-a"} | a, {"along": "wall-b"} | b]}
    case, topo, mesh = built(data)
    check_layered_mesh(mesh, topo, 1.0)
    interior = counts(topo).quads
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[interior:].min() >= 0.5
    la, lb = case.boundary_layers
    p = mesh.points
    # the block: the last count_a * count_b quads, rectangles on the grid
    # x = 1 - D_b[i], y = D_a[j]
    block = mesh.quads[-a["count"] * b["count"]:]
    assert sj[-block.shape[0]:].min() > 1 - 1e-9
    gx, gy = np.meshgrid(1 - lb.offsets(), la.offsets())
    grid = np.stack([gx.ravel(), gy.ravel()], axis=1)
    assert _has_points(p[np.unique(block)], grid).all()
    assert _has_points(grid, p[np.unique(block)]).all()
    # one quad at the wall corner (1, 0)
    corner = np.flatnonzero(np.hypot(p[:, 0] - 1, p[:, 1]) == 0)
    assert corner.size == 1 and np.isin(mesh.quads, corner).any(axis=1).sum() == 1
    # rows on each wall away from the corner: the layer's own thicknesses
    for name, layer, axis, wall in (("wall-a", la, 1, 0.0), ("wall-b", lb, 0, 1.0)):
        ends = mesh.side_nodes(mesh.boundary_sets[name])[:, :2]
        xy = p[ends]
        np.testing.assert_array_equal(xy[..., axis], wall)
        assert np.array_equal(ends[1:, 0], ends[:-1, 1])         # one unbroken run
        lines = np.unique(np.round(np.abs(p[:, axis] - wall), 12))
        for d in layer.offsets()[1:]:
            assert np.isclose(lines, d, rtol=1e-9, atol=0).any()
    np.testing.assert_allclose(p[mesh.side_nodes(mesh.boundary_sets["wall-a"])[[0, -1]],
                                 0][[0, 1], [0, 1]], [0, 1])
    _round_trip_same(case, mesh)


L_SHAPE = [[0, 0], [2, 0], {"line": [[2, 1], [1, 1]], "name": "step"},
           {"line": [[1, 1], [1, 2]], "name": "riser"}, [0, 2]]


def test_two_layers_meet_at_a_concave_corner_in_one_miter_column():
    """At the L's inner corner (270 degrees) two layers of one count and
    different first and ratio share the miter column: its row ``j`` node is
    where their row lines ``j`` cross."""
    data = {"domain": {"outer": L_SHAPE}, "size": 0.05,
            "boundary_layers": [{"along": "step", "first": 0.002, "ratio": 1.2, "count": 6},
                                {"along": "riser", "first": 0.003, "ratio": 1.1, "count": 6}]}
    case, topo, mesh = built(data)
    check_layered_mesh(mesh, topo, 3.0)
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[counts(topo).quads:].min() >= 0.5
    la, lb = case.boundary_layers
    column = np.stack([1 - lb.offsets(), 1 - la.offsets()], axis=1)
    assert _has_points(mesh.points, column).all()
    assert mesh.n_quads - counts(topo).quads == layer_counts(topo)[1]
    _round_trip_same(case, mesh)


def test_a_layer_turning_corners_meets_another_in_a_block():
    """One entry along the L's step and riser (a miter at 270 degrees) meets
    the layer along its bottom and end (a block at the right angle (2, 1));
    the same segment in two entries stays an error."""
    outer = copy.deepcopy(L_SHAPE)
    data = {"domain": {"outer": outer}, "size": 0.05,
            "boundary_layers": [{"along": ["step", "riser"], "first": 0.002, "ratio": 1.2,
                                 "count": 6},
                                {"along": "outer", "first": 0.003, "ratio": 1.1,
                                 "count": 4}]}
    with pytest.raises(CaseError, match="overlaps"):
        built(data)
    outer[0] = {"line": [[0, 0], [2, 0]], "name": "bottom"}
    outer[1] = {"line": [[2, 0], [2, 1]], "name": "end"}
    data["boundary_layers"][1]["along"] = ["bottom", "end"]
    case, topo, mesh = built(data)
    check_layered_mesh(mesh, topo, 3.0)
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[counts(topo).quads:].min() >= 0.7        # right angles: blocks; 270: miter
    _round_trip_same(case, mesh)


def _sharp_triangle():
    """A triangle with corners of 45 (at the origin), 60 (at (1, 0)) and 75 degrees."""
    x = math.sqrt(3) / (1 + math.sqrt(3))
    return [[0, 0], [1, 0], [x, x]]


@pytest.mark.parametrize("size", [0.04, 0.02])
def test_sharp_corners_get_blocks_not_miters(size, monkeypatch):
    """A miter splits a corner of angle a between two quads of angle a / 2
    (scaled Jacobian sin(a / 2): 0.38 at 45 degrees); a corner block leaves
    one parallelogram of angle a there (sin a: 0.71)."""
    import quadmesh.input.layers as input_layers

    data = {"domain": {"outer": _sharp_triangle()}, "size": size,
            "boundary_layers": [{"along": "outer", "first": size / 20, "ratio": 1.2,
                                 "count": 8}]}
    case, topo, mesh = built(data)
    area = 0.5 * _sharp_triangle()[2][1]
    check_layered_mesh(mesh, topo, area)
    sj = scaled_jacobian(mesh.points, mesh.quads)
    layer = sj[counts(topo).quads:]
    assert layer.min() >= math.sin(math.radians(45)) - 1e-9
    # three blocks of 8 x 8 quads, the sharpest a parallelogram grid of 45 degrees
    assert mesh.n_quads - counts(topo).quads - _column_quads(topo) == 3 * 64
    # one quad at each wall corner
    for xy in _sharp_triangle():
        at = np.flatnonzero(np.hypot(*(mesh.points - xy).T) < 1e-12)
        assert at.size == 1 and np.isin(mesh.quads, at).any(axis=1).sum() == 1
    _round_trip_same(case, mesh)
    # the same layer with miters everywhere: sin(22.5 degrees) at the 45
    monkeypatch.setattr(input_layers, "BLOCK_BELOW", 0.0)
    case, topo, mesh = built(data)
    check_layered_mesh(mesh, topo, area)
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[counts(topo).quads:].min() < math.sin(math.radians(22.5)) + 1e-3


def test_blocks_on_arcs_keep_the_rows_on_the_circles():
    """The quarter plate's hole and bottom layers meet at (0.3, 0), a right
    angle between an arc and a line: the block's sides along the hole's rows
    are on their circles, second-order mid-side nodes too."""
    data = {"domain": QUARTER_PLATE, "size": 0.04,
            "boundary_layers": [{"along": "hole", "first": 0.002, "ratio": 1.2, "count": 8},
                                {"along": "bottom", "first": 0.001, "ratio": 1.3,
                                 "count": 5}]}
    case, topo, mesh = built(data, order=2)
    check_layered_mesh(replace_higher(mesh), topo, case.domain.area(), area_rtol=2e-3)
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[counts(topo).quads:].min() >= 0.9
    hole = case.boundary_layers[0]
    block = mesh.quads[-40:]
    r = np.hypot(*mesh.points[np.unique(block)].T)
    radii = 0.3 + hole.offsets()
    assert np.isclose(r[:, None], radii[None, :], rtol=1e-12, atol=0).any(axis=1).all()
    sides = mesh.boundary_sets["hole"]
    on_hole = np.concatenate([mesh.side_nodes(sides)[:, :2].ravel(),
                              mesh.higher[sides[:, 0], sides[:, 1]]])
    np.testing.assert_allclose(np.hypot(*mesh.points[on_hole].T), 0.3, rtol=1e-12)
    _round_trip_same(case, mesh, order=2)


@st.composite
def layered_convex_polygons(draw):
    """A convex polygon (corners spread round a circle, jittered; none below
    25 degrees, no side shorter than 0.3) with one layer along its boundary or
    two that alternate side by side (every corner a joint of both)."""
    k = draw(st.integers(3, 6))
    jitter = np.array(draw(st.lists(st.floats(0, 0.5), min_size=k, max_size=k)))
    a = np.linspace(0, 2 * np.pi, k, endpoint=False) + jitter * 2 * np.pi / k
    p = np.stack([np.cos(a), np.sin(a)], axis=1)
    size = draw(st.floats(0.03, 0.08))

    def layer(along):
        return {"along": along, "first": size * draw(st.floats(0.02, 0.1)),
                "ratio": draw(st.floats(1.0, 1.3)), "count": draw(st.integers(1, 8))}

    outer = [{"line": [p[i].tolist(), p[(i + 1) % k].tolist()], "name": f"side-{i}"}
             for i in range(k)]
    if k % 2 == 0 and draw(st.booleans()):
        layers = [layer([f"side-{i}" for i in range(0, k, 2)]),
                  layer([f"side-{i}" for i in range(1, k, 2)])]
    else:
        layers = [layer("outer")]
    return {"domain": {"outer": outer}, "size": size, "boundary_layers": layers}


def _corner_angles(outer) -> np.ndarray:
    p = np.array([s["line"][0] for s in outer])
    u, w = np.roll(p, 1, axis=0) - p, np.roll(p, -1, axis=0) - p
    return np.degrees(np.arccos(np.clip((u * w).sum(1) / np.hypot(*u.T) / np.hypot(*w.T),
                                        -1, 1)))


def _bent_miter_bound(p_in, p, p_out, rows_in, rows_out) -> float:
    """What the quads beside a miter column reach at corner ``p`` of a convex
    polygon (walls ``p_in -> p`` and ``p -> p_out``, row lines at ``rows_in``
    and ``rows_out`` from them): the column's node ``j`` is where the row
    lines ``j`` cross; each piece of the column makes with each wall's rows
    (parallel to the wall) an angle whose sine its trapezium's corners have.
    ``-inf`` when the counts differ."""
    if len(rows_in) != len(rows_out):
        return -math.inf
    t_in, t_out = p - p_in, p_out - p
    t_in, t_out = t_in / np.hypot(*t_in), t_out / np.hypot(*t_out)

    def node(d, g):                   # on the row line d of the entering wall
        n_in, n_out = np.array([-t_in[1], t_in[0]]), np.array([-t_out[1], t_out[0]])
        a = p + d * n_in              # a point on that row line, along t_in
        s = (g - (a - p) @ n_out) / (t_in @ n_out)
        return a + s * t_in

    nodes = np.array([node(d, g) for d, g in zip(rows_in, rows_out)])
    e = np.diff(nodes, axis=0)
    length = np.hypot(*e.T)
    sines = [np.abs(e[:, 0] * t[1] - e[:, 1] * t[0]) / length for t in (t_in, t_out)]
    return float(np.minimum(*sines).min())


def _corner_bounds(data, case) -> np.ndarray:
    """Per corner of the polygon, what the layer reaches there (the README's
    "Corners"): the same rows, sin a below 120 degrees (a block) and
    sin(a / 2) above (a miter); rows that differ, the better of a block's
    sin a and the bent miter's :func:`_bent_miter_bound`."""
    outer = data["domain"]["outer"]
    p = np.array([s["line"][0] for s in outer])
    a = np.radians(_corner_angles(outer))
    same = np.where(a < np.radians(120), np.sin(a), np.sin(a / 2))
    layers = case.boundary_layers
    if len(layers) == 1:
        return same
    k = len(p)
    out = same.copy()
    for i in range(k):                 # corner i: side i - 1 enters, side i leaves
        r_in, r_out = layers[(i - 1) % 2].offsets(), layers[i % 2].offsets()
        if r_in.shape == r_out.shape and np.allclose(r_in, r_out, rtol=1e-12, atol=0):
            continue
        out[i] = max(math.sin(a[i]), _bent_miter_bound(p[i - 1], p[i], p[(i + 1) % k],
                                                       r_in, r_out))
    return out


def _alternating_polygon(p, size, layer_a, layer_b):
    k = len(p)
    outer = [{"line": [list(map(float, p[i])), list(map(float, p[(i + 1) % k]))],
              "name": f"side-{i}"} for i in range(k)]
    return {"domain": {"outer": outer}, "size": size, "boundary_layers": [
        {"along": [f"side-{i}" for i in range(0, k, 2)]} | layer_a,
        {"along": [f"side-{i}" for i in range(1, k, 2)]} | layer_b]}


def _regular(k):
    t = np.linspace(0, 2 * np.pi, k, endpoint=False)
    return np.stack([np.cos(t), np.sin(t)], axis=1)


#: Found by hypothesis (issue 13): different rows meeting at 120 degrees bent
#: the miter column (layer min 0.5 against the block's sin 120 = 0.866).
HEXAGON_ROWS = _alternating_polygon(_regular(6), 0.0625,
                                    {"first": 0.00390625, "ratio": 1.0, "count": 1},
                                    {"first": 0.001953125, "ratio": 1.0, "count": 1})
#: Rows that differ by 0.5 %: at the flattened hexagon's corners of 139
#: degrees the bent miter (0.935) beats a block (sin 139 = 0.656) and stays.
NEAR_ROWS = _alternating_polygon(_regular(6) * [1.0, 0.5], 0.05,
                                 {"first": 0.002, "ratio": 1.2, "count": 4},
                                 {"first": 0.00201, "ratio": 1.2, "count": 4})


@settings(max_examples=10, deadline=None, phases=[Phase.explicit, Phase.generate],
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(layered_convex_polygons())
@example(HEXAGON_ROWS)
@example(NEAR_ROWS)
def test_random_convex_polygons_reach_the_corner_bound(data):
    """Every corner of angle a gives the layer sin(a) below 120 degrees (a
    block) and sin(a / 2) above (a miter) where the two walls' rows are the
    same; where they differ, the better of sin a (a block) and the bent miter
    column's bound (:func:`_bent_miter_bound`). The layer's minimum is the
    smallest of those, or the input is refused for a stated reason."""
    angles = _corner_angles(data["domain"]["outer"])
    p = np.array([s["line"][0] for s in data["domain"]["outer"]])
    from hypothesis import assume
    assume(angles.min() >= 25)
    assume(np.hypot(*(np.roll(p, -1, axis=0) - p).T).min() >= 0.3)
    try:
        case, topo, mesh = built(data)
    except CaseError as exc:
        counts_differ = len(data["boundary_layers"]) == 2 and \
            len({layer["count"] for layer in data["boundary_layers"]}) == 2
        reasons = ("thicker", "folds") + (("the same count",) if counts_differ else ())
        assert any(w in str(exc) for w in reasons), str(exc)
        return
    check_layered_mesh(mesh, topo, abs(case.domain.area()))
    bound = _corner_bounds(data, case).min()
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[counts(topo).quads:].min() >= bound - 1e-6


def _quads_at(mesh, xy) -> int:
    at = np.flatnonzero(np.hypot(*(mesh.points - xy).T) < 1e-12)
    assert at.size == 1
    return int(np.isin(mesh.quads, at).any(axis=1).sum())


@pytest.mark.parametrize("name", ["hexagon", "rhombus-45", "rhombus-10"])
def test_differing_rows_at_obtuse_corners_get_blocks(name):
    """Two entries whose rows differ, at corners of 120 degrees and more: a
    miter column would bend to where the rows cross (the hexagon: 0.5; a
    45/135 rhombus with the rows hypothesis found, 0.353 at 135 degrees), a
    block keeps sin a there (0.866, 0.707). Blocks at every corner: one quad
    at each wall corner, the walls' sets unbroken, the counts, the explicit
    form's mesh bit for bit."""
    if name == "hexagon":
        data = HEXAGON_ROWS
    else:
        a = math.radians(int(name.split("-")[1]))
        rhombus = np.array([[0, 0], [1, 0], [1 + math.cos(a), math.sin(a)],
                            [math.cos(a), math.sin(a)]])
        data = _alternating_polygon(rhombus, 0.05,
                                    {"first": 0.008, "ratio": 1.05, "count": 4},
                                    {"first": 0.0031, "ratio": 1.29, "count": 4})
    case, topo, mesh = built(data)
    check_layered_mesh(mesh, topo, abs(case.domain.area()))
    bounds = _corner_bounds(data, case)
    angles = _corner_angles(data["domain"]["outer"])
    np.testing.assert_allclose(bounds, np.sin(np.radians(angles)), rtol=1e-12)
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[counts(topo).quads:].min() >= bounds.min() - 1e-6
    assert mesh.n_quads - counts(topo).quads == layer_counts(topo)[1]
    la, lb = case.boundary_layers
    k = len(data["domain"]["outer"])
    assert layer_counts(topo)[1] == _column_quads(topo) + k * la.count * lb.count
    p = np.array([s["line"][0] for s in data["domain"]["outer"]])
    for i in range(k):
        assert _quads_at(mesh, p[i]) == 1                 # a block's corner quad
        ends = mesh.side_nodes(mesh.boundary_sets[f"side-{i}"])[:, :2]
        assert np.array_equal(ends[1:, 0], ends[:-1, 1])  # one unbroken run
        np.testing.assert_allclose(mesh.points[[ends[0, 0], ends[-1, 1]]],
                                   p[[i, (i + 1) % k]], atol=1e-12)
    _round_trip_same(case, mesh)


def test_nearly_equal_rows_keep_the_bent_miter_where_it_is_better():
    """Rows 0.5 % apart: at the flattened hexagon's four corners of 139
    degrees the bent miter (two quads at the wall corner; 0.935, below the
    straight miter's sin 69.6 = 0.937) beats a block (0.656), and the layer
    reaches the bent miter's bound there; at the two corners of 82 degrees,
    blocks."""
    case, topo, mesh = built(NEAR_ROWS)
    check_layered_mesh(mesh, topo, abs(case.domain.area()))
    outer = NEAR_ROWS["domain"]["outer"]
    p = np.array([s["line"][0] for s in outer])
    angles = _corner_angles(outer)
    bounds = _corner_bounds(NEAR_ROWS, case)
    miter = bounds > np.sin(np.radians(angles)) + 1e-9
    assert miter.sum() == 4 and (angles[miter] > 120).all()
    assert (bounds[miter] < np.sin(np.radians(angles[miter]) / 2)).all()   # bent
    for i in range(len(p)):
        assert _quads_at(mesh, p[i]) == (2 if miter[i] else 1)
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[counts(topo).quads:].min() >= bounds.min() - 1e-6
    _round_trip_same(case, mesh)


# --------------------------------------------------------------------------
# layers along a drawing's flattened curves (issue 13 x 14): the curve's fine
# polyline moves in along its normals, so the wall nodes stay on the curve

ELLIPSE_PART = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 60">'
                '<rect id="plate" x="0" y="0" width="100" height="60"/>'
                '<ellipse id="hole" cx="50" cy="30" rx="20" ry="10"/></svg>')
#: The ellipse in the mesh's coordinates (SVG's y runs down: the reader flips it).
ELL_C, ELL_A, ELL_B = np.array([50.0, -30.0]), 20.0, 10.0


def _ellipse_case(tmp_path, size, layer=None, svg=ELLIPSE_PART, name="case.yaml"):
    (tmp_path / "part.svg").write_text(svg)
    spec = {"along": "hole", "first": 0.2, "ratio": 1.2, "count": 5} | (layer or {})
    path = tmp_path / name
    path.write_text(f"domain: {{file: part.svg}}\nsize: {size}\nboundary_layers:\n"
                    f"  - {spec}\n".replace("'", ""))
    return path


def _ellipse_gap(xy):
    """Distance (K,) of points (K, 2) from the ellipse (to 1e-9: a fine sampling)."""
    from scipy.spatial import cKDTree
    th = np.linspace(0, 2 * np.pi, 600_001)
    fine = ELL_C + np.stack([ELL_A * np.cos(th), ELL_B * np.sin(th)], axis=1)
    return cKDTree(fine).query(xy)[0]


#: The ellipse's largest curvature (at the ends of its major axis).
ELL_KAPPA = ELL_A / ELL_B ** 2


def test_layer_along_an_svg_ellipse_hole(tmp_path):
    """The wall nodes lie on the ellipse (as the coarse edges' circles put an
    unlayered curve's nodes: within CURVE_FIT of an element's sagitta), the
    area is within the chord error of the exact area and falls with the
    size, each row has its thickness along the ellipse's normal, the layer's
    quads are near-rectangles.  (Curves had become chords of the size: at
    size 4 the wall strayed 0.34 from the ellipse and the area error doubled.)"""
    from quadmesh.input.outline import CURVE_FIT

    exact = 6000 - math.pi * ELL_A * ELL_B
    errors = []
    for size in (4, 2, 1):
        case = load_case(_ellipse_case(tmp_path, size))
        result = pipeline(case, quality=False)
        topo, mesh = result.topology, result.mesh
        assert [s.kind for s in case.domain.holes[0].segments] == ["curve"]
        check_layered_mesh(mesh, topo, exact, area_rtol=2e-3)
        layer = case.boundary_layers[0]
        interior = counts(topo).quads
        q = _rows(mesh, topo, layer.count)
        p = mesh.points
        wall, top = p[q[:, 0, 0]], p[q[:, -1, 3]]          # row 0 and the interior's
        bound = CURVE_FIT * size ** 2 * ELL_KAPPA / 8
        gap = _ellipse_gap(wall)
        assert gap.max() <= bound, (size, gap.max(), bound)
        # the hole's set is the wall
        hole = mesh.side_nodes(mesh.boundary_sets["hole"])[:, :2]
        assert np.array_equal(np.unique(hole), np.unique(q[:, 0, :2]))
        # the layer's outer row (the interior's boundary) is the ellipse moved out by T
        np.testing.assert_allclose(_ellipse_gap(top), layer.thickness, rtol=0,
                                   atol=bound + 1e-9)
        # rows: first * ratio**j thick, along the ellipse's normal at the wall
        thick = np.hypot(*(p[q[:, :, 3]] - p[q[:, :, 0]]).transpose(2, 0, 1))
        np.testing.assert_allclose(thick, np.broadcast_to(
            layer.first * layer.ratio ** np.arange(layer.count), thick.shape), rtol=1e-3)
        ray = top - wall
        normal = (wall - ELL_C) / np.array([ELL_A ** 2, ELL_B ** 2])
        cos = (ray * normal).sum(1) / np.hypot(*ray.T) / np.hypot(*normal.T)
        assert cos.min() >= math.cos(math.radians(2.0))
        sj = scaled_jacobian(p, mesh.quads)
        assert sj[interior:].min() >= 0.95
        # the area: the polygon through the wall nodes, within its chords' error
        a, b = p[hole[:, 0]], p[hole[:, 1]]
        chord = np.hypot(*(b - a).T)
        error = mesh.area - exact
        assert abs(error) <= float((chord ** 3 * ELL_KAPPA / 12).sum()
                                   + chord.sum() * gap.max())
        errors.append(abs(error))
    assert errors[1] < errors[0] / 3 and errors[2] < errors[1] / 3, errors


def test_ellipse_layer_round_trips_smooths_and_elevates(tmp_path):
    """``quadmesh decompose`` writes the layer's moved curve as circles of its
    coarse edges: the explicit case meshes to the same mesh, smoothed and
    second order; smoothing leaves the wall on the ellipse; the wall's
    mid-side nodes lie on it as an unlayered curve's do."""
    from quadmesh.input.outline import CURVE_FIT

    size = 4
    bound = CURVE_FIT * size ** 2 * ELL_KAPPA / 8
    case = load_case(_ellipse_case(tmp_path, size))
    for smooth in (True, False):
        mesh = pipeline(case, quality=False, order=2, smooth=smooth).mesh
        _round_trip_same(case, mesh, order=2, smooth=smooth)
        sides = mesh.boundary_sets["hole"]
        ends = mesh.side_nodes(sides)[:, :2].ravel()
        mids = mesh.higher[sides[:, 0], sides[:, 1]]
        assert _ellipse_gap(mesh.points[ends]).max() <= bound
        assert _ellipse_gap(mesh.points[mids]).max() <= bound


def _curve_gap(case, xy):
    """Distance (K,) of points from the domain's curves' fine polylines, whether
    each is on a line or an arc of it instead (K,) bool, and the curves'
    largest curvature."""
    from scipy.spatial import cKDTree
    from quadmesh.input.layers import curve_radii

    segments = [s for loop in case.domain.loops for s in loop.segments]
    curves = [s for s in segments if s.kind == "curve"]
    f = np.linspace(0, 1, 41)[:, None, None]
    fine = np.concatenate([(s.points[:-1] + f * np.diff(s.points, axis=0)).reshape(-1, 2)
                           for s in curves])
    kappa = max(float(np.max(1 / np.abs(curve_radii(s.points, s.closed)))) for s in curves)
    on_other = np.zeros(xy.shape[0], dtype=bool)
    for s in segments:
        if s.kind == "line":
            d = s.end - s.start
            t = np.clip(((xy - s.start) @ d) / (d @ d), 0, 1)
            gap = np.hypot(*(s.start + t[:, None] * d - xy).T)
        elif s.kind == "arc":
            gap = np.abs(np.hypot(*(xy - s.center).T) - s.radius)   # (these arcs: < 90)
            ang = np.arctan2(*(xy - s.center).T[::-1])
            lo, hi = sorted((s.theta0, s.theta1))
            inside = ((ang - lo) % (2 * np.pi)) <= hi - lo + 1e-9
            gap = np.where(inside, gap, np.inf)
        else:
            continue
        on_other |= gap <= 1e-9 * 100
    return cKDTree(fine).query(xy)[0], on_other, kappa


#: Outlines whose curves meet lines and arcs: a Bezier tangent to both lines
#: at a rounded corner, one meeting the bottom at a sharp convex corner (a
#: corner block), one bending into the domain between an arc and a line.
CORNER_OUTLINES = {
    "tangent": '<path id="rim" d="M0 0 H100 V40 C100 55 85 60 70 60 H0 Z"/>'
               '<circle id="pin" cx="40" cy="30" r="8"/>',
    "sharp": '<path id="rim" d="M0 0 H100 V60 C 60 50 30 30 0 0 Z"/>',
    "concave-and-arc": '<path id="rim" d="M0 0 H100 V30 A 30 30 0 0 1 70 60 '
                       'C 50 50 30 60 0 60 Z"/>',
}


@pytest.mark.parametrize("name", list(CORNER_OUTLINES))
def test_layers_along_curves_turn_corners(tmp_path, name):
    """A layer along a whole outline of lines, arcs and curves: valid, its wall
    on the outline (the curves: within CURVE_FIT of an element's sagitta), the
    corner blocks and miters as on lines and arcs."""
    from quadmesh.input.outline import CURVE_FIT

    size = 4
    svg = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 60">'
           + CORNER_OUTLINES[name] + '</svg>')
    case = load_case(_ellipse_case(tmp_path, size, {"along": "outer", "count": 4}, svg))
    result = pipeline(case, quality=False)
    topo, mesh = result.topology, result.mesh
    check_layered_mesh(mesh, topo, case.domain.area(), area_rtol=2e-3)
    sides = mesh.boundary_sets["outer"]
    wall = mesh.points[np.unique(mesh.side_nodes(sides)[:, :2])]
    gap, on_other, kappa = _curve_gap(case, wall)
    assert (~on_other).sum() >= 6
    assert gap[~on_other].max() <= CURVE_FIT * size ** 2 * kappa / 8, gap[~on_other].max()
    sj = scaled_jacobian(mesh.points, mesh.quads)
    # the sharp corner (about 45 degrees) gets a block: sin(a) = 0.70
    assert sj[counts(topo).quads:].min() >= (0.65 if name == "sharp" else 0.9)
    _round_trip_same(case, mesh)


def test_a_layer_too_thick_for_a_curve_is_one_located_error(tmp_path):
    """Inside an ellipse (radius of curvature 5 at the ends of its major axis) a
    layer 5.37 thick would fold: one located line, exit 2.  Outside it (a
    hole) the same layer is fine."""
    oval = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 60">'
            '<ellipse id="hole" cx="50" cy="30" rx="20" ry="10"/></svg>')
    path = _ellipse_case(tmp_path, 2, {"first": 1, "count": 4}, oval)
    result = CliRunner().invoke(main, ["build", str(path), "-o", str(tmp_path / "m.vtu")])
    assert result.exit_code == 2
    lines = [line for line in result.stderr.splitlines() if line.startswith("Error")]
    assert len(lines) == 1 and "Traceback" not in result.stderr
    assert lines[0].startswith(f"Error: {path}:4: boundary_layers[0]: the layer (thickness "
                               f"5.368) is thicker than the curve it follows allows")
    assert "radius of 5" in lines[0]
    assert not (tmp_path / "m.vtu").exists()
    thin = _ellipse_case(tmp_path, 2, {"first": 0.2, "count": 4}, oval, name="thin.yaml")
    case = load_case(thin)
    result = pipeline(case, quality=False)
    check_layered_mesh(result.mesh, result.topology, case.domain.area(), area_rtol=5e-3)
    hole = _ellipse_case(tmp_path, 4, {"first": 1, "count": 4}, name="hole.yaml")
    case = load_case(hole)
    result = pipeline(case, quality=False)
    check_layered_mesh(result.mesh, result.topology, case.domain.area(), area_rtol=2e-3)
