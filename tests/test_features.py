"""Local sizes from the outline's own features (quadmesh.input.features):
short edges, narrow gaps and small circles grade the coarse triangulation;
corners, the outside of the domain and features the spacing meets do not."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from quadmesh import case_from_data, coarse_topology, refine
from quadmesh.improve.multilevel import smooth_mesh
from quadmesh.input.decompose import auto_divisions, decompose
from quadmesh.input.features import feature_field
from quadmesh.input.outline import domain_from_data
from quadmesh.input.random_outlines import sharpest_corner, star_outline
from quadmesh.measure.quality import scaled_jacobian

from invariants import check_mesh

SIZE = 0.05
SPACING = 2 * SIZE


def _field(outline: dict, size: float = SIZE, divisions: int = 2):
    domain = domain_from_data(outline, size)
    return feature_field(domain, divisions * size, divisions)


def _coarse_angles(topo) -> np.ndarray:
    xy = topo.vertex_xy[topo.corners[:, :3]]
    e = np.roll(xy, -1, axis=1) - xy
    f = np.roll(xy, 1, axis=1) - xy
    return np.degrees(np.arctan2(np.abs(e[..., 0] * f[..., 1] - e[..., 1] * f[..., 0]),
                                 (e * f).sum(-1)))


def test_an_outline_without_small_features_has_no_field():
    assert _field({"outer": [[0, 0], [1, 0], [1, 1], [0, 1]]}) is None
    # a circle of two spacings' radius, a spacing from the side: met as it is
    assert _field({"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
                   "holes": [{"circle": {"center": [0.5, 0.5], "radius": 0.2}}]}) is None


def test_a_short_edge_gets_its_own_length():
    short = 0.004                                   # 1/25 of the spacing
    square = {"outer": [[0, 0], [short, 0], [1, 0], [1, 1], [0, 1]]}
    field = _field(square)
    assert field is not None and field.size == pytest.approx(SPACING)
    h = field(np.array([[0.0, 0.0], [short, 0.0], [0.5, 0.5], [1.0, 1.0]]))
    assert h[0] == pytest.approx(short, rel=1e-6) and h[1] == pytest.approx(short, rel=1e-6)
    assert h[2] == pytest.approx(SPACING) and h[3] == pytest.approx(SPACING)
    # growing away at the slope of grow 1.2 at n = 2 (0.4 per unit distance)
    x = np.array([[short + 0.05, 0.0]])
    assert field(x)[0] == pytest.approx(short + 0.4 * 0.05, rel=1e-6)


def test_a_narrow_gap_gets_its_width_along_its_length():
    gap = 0.01
    plate = {"outer": [[0, 0], [2, 0], [2, 1], [0, 1]],
             "holes": [[[0.5, gap], [1.5, gap], [1.5, 0.5], [0.5, 0.5]]]}
    field = _field(plate)
    assert field is not None
    along = np.stack([np.linspace(0.55, 1.45, 19), np.zeros(19)], axis=1)
    assert (field(along) <= gap * (1 + 1e-9)).all()
    assert (field(along) >= gap * (1 - 1e-9)).all()
    # far from the gap the size is the spacing
    assert field(np.array([[1.0, 0.8]]))[0] == pytest.approx(SPACING)


def test_a_gap_outside_the_domain_is_not_a_feature():
    # a U whose arms face each other across a slot of a tenth of the spacing
    slot = 0.01
    u = {"outer": [[0, 0], [1, 0], [1, 1], [0.5 + slot / 2, 1], [0.5 + slot / 2, 0.3],
                   [0.5 - slot / 2, 0.3], [0.5 - slot / 2, 1], [0, 1]]}
    field = _field(u)
    # the slot's end (the short edge of the slot's width) is a feature ...
    assert field is not None
    assert field(np.array([[0.5, 0.3]]))[0] == pytest.approx(slot, rel=1e-6)
    # ... the slot's sides across the outside are not: up its length the
    # size grows back from its end
    up = np.array([[0.5 - slot / 2, 0.3 + t] for t in (0.2, 0.4, 0.6)])
    assert (field(up) > 0.5 * SPACING).all()


def test_a_small_circle_gets_its_radius():
    r = 0.02                                        # a fifth of the spacing
    field = _field({"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
                    "holes": [{"circle": {"center": [0.5, 0.5], "radius": r}}]})
    assert field is not None
    ring = 0.5 + r * np.stack([np.cos(np.linspace(0, 6, 7)), np.sin(np.linspace(0, 6, 7))], 1)
    # (the entries are the sampled chords: off them by the sagitta, 0.4 of it)
    assert field(ring) == pytest.approx(np.full(7, r), rel=0.01)
    assert (field(ring) >= r * (1 - 1e-9)).all()


def test_corners_are_not_features():
    # a sliver triangle of 5 degrees: its sides meet only at corners, whose
    # angles bound the quads there whatever the size
    tip = math.radians(5.0)
    sliver = {"outer": [[0, 0], [1, 0], [math.cos(tip), math.sin(tip)]]}
    assert _field(sliver, size=0.01) is None


def test_auto_sizes_false_keeps_the_uniform_triangulation():
    outline = {"outer": [[0, 0], [0.002, 0], [1, 0], [1, 1], [0, 1]]}
    on = case_from_data({"domain": outline, "size": SIZE})
    off = case_from_data({"domain": outline, "size": SIZE, "auto_sizes": False})
    assert on.domain.features and not off.domain.features
    domain = domain_from_data(outline, SIZE)
    plain = decompose(replace(domain, features=False), 2)
    assert off.entries[0].n1.size == plain.triangles
    # graded: more coarse triangles, and none below 30 degrees
    assert on.entries[0].n1.size > off.entries[0].n1.size
    assert _coarse_angles(coarse_topology(on)).min() >= 30.0


def _build(data: dict):
    case = case_from_data(data)
    topo = coarse_topology(case)
    mesh, _ = smooth_mesh(topo, refine(topo), case.scheme, case.smooth)
    check_mesh(mesh, topo, holes=len(data["domain"].get("holes", [])), patch_areas=False)
    return case, topo, mesh


#: Hard outlines (quadmesh.input.random_outlines, kind "hard") that missed
#: min(0.70, sin(sharpest corner)) before the outline's features graded the
#: coarse triangulation (bench/bench_random_outlines.py --kind hard), one of
#: each kind: a boundary edge 0.4 % of the size (14: 0.507; 29, 43, 99 alike),
#: a circle a fiftieth of it (76: 0.496), a short edge beside a 36-degree
#: corner (47: 0.337 for sin 35.9 = 0.586), a 33-degree spike beside a short
#: edge (81: 0.361 for 0.539), and a 44-degree corner (170: 0.361 for 0.697;
#: 0.671 with the features until corners from 40 degrees got a seeded triangle).
HARD_MISSED = [14, 47, 76, 81, 170]


@pytest.mark.parametrize("seed", HARD_MISSED)
def test_hard_outlines_that_missed_reach_the_target(seed):
    data = star_outline(np.random.default_rng(seed), kind="hard")
    case, topo, mesh = _build(data)
    target = min(0.70, math.sin(math.radians(sharpest_corner(data))))
    # (a quad in the sharpest corner cannot beat its sine; the smoothing
    # keeps it to rounding)
    assert scaled_jacobian(mesh.points, mesh.quads).min() >= target - 1e-6
    if sharpest_corner(data) >= 60.0:
        assert _coarse_angles(topo).min() >= 29.0


def test_a_narrow_gap_bounds_the_global_n_like_a_short_segment():
    # a hole 0.002 above the bottom side at size 0.005: n = 16 by the
    # outline's extents and segments; the gap's entries would then grade
    # down to 0.002 / 16 and multiply the elements (183k quads against 55k):
    # no larger than where a feature makes entries (a gap: half the
    # spacing), as half a segment bounds it, n = 2
    gap = {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
           "holes": [[[0.2, 0.002], [0.8, 0.002], [0.8, 0.6], [0.2, 0.6]]]}
    domain = domain_from_data(gap, 0.005)
    assert auto_divisions(replace(domain, features=False)) == 16
    assert auto_divisions(domain) == 2
    # a short segment already bounds it so
    short = {"outer": [[0, 0], [0.002, 0], [1, 0], [1, 1], [0, 1]]}
    assert auto_divisions(domain_from_data(short, SIZE)) == 2


#: Hard outlines whose graded coarse triangulation kept an interior vertex in
#: nine triangles (40 degrees a quad: min SJ 0.643) because the repair round
#: that spread it left an angle below 15 degrees after relaxing; such a round
#: is now kept down to 8 (the last pass lifts the angle again).
CROWDED_SEEDS = [18, 197]


@pytest.mark.parametrize("seed", CROWDED_SEEDS)
def test_no_interior_vertex_keeps_nine_triangles(seed):
    case = case_from_data(star_outline(np.random.default_rng(seed), kind="hard"))
    topo = coarse_topology(case)
    tri = topo.corners[:, :3]
    count = np.bincount(tri.ravel(), minlength=topo.vertex_xy.shape[0])
    edges = np.sort(np.concatenate([tri[:, [0, 1]], tri[:, [1, 2]], tri[:, [2, 0]]]), axis=1)
    unique, shared = np.unique(edges, axis=0, return_counts=True)
    boundary = np.zeros(count.size, dtype=bool)
    boundary[unique[shared == 1].ravel()] = True
    assert count[~boundary].max() <= 8
    assert _coarse_angles(topo).min() >= 29.0


def test_features_compose_with_sizes_and_boundary_layers():
    # a square with a 0.002 edge beside a corner and a hole graded by a sizes
    # entry: the field holds both (the smaller wins), and with a layer along
    # the hole the moved-in domain is graded by the same features unless
    # auto_sizes says no
    from quadmesh.input.sizes import parse_sizes
    from quadmesh.input.validation import _Validator
    from quadmesh.pipeline import pipeline
    from invariants import check_layered_mesh

    outline = {"outer": [[0, 0], [0.002, 0], [1, 0], [1, 1], [0, 1]],
               "holes": [{"circle": {"center": [0.5, 0.5], "radius": 0.15}, "name": "hole"}]}
    domain = domain_from_data(outline, SIZE)
    sizes, _ = parse_sizes(_Validator(None, {}), [{"near": "hole", "size": SIZE / 4}], domain)
    field = feature_field(domain, SPACING, 2, sizes.coarse(2))
    assert len(field.entries) > len(sizes.entries)
    h = field(np.array([[0.0, 0.0], [0.05, 0.0], [0.65, 0.5]]))
    assert h[0] == pytest.approx(0.002, rel=1e-6)          # the feature ...
    assert h[1] == pytest.approx(0.002 + 0.4 * 0.048, rel=1e-6)   # ... graded
    assert h[2] == pytest.approx(2 * SIZE / 4, rel=1e-6)    # the entry, coarse
    layered = {"domain": outline, "size": SIZE,
               "boundary_layers": [{"along": "hole", "first": 0.005, "ratio": 1.2, "count": 3}]}
    coarse = []
    for auto in (True, False):
        case = case_from_data(dict(layered, auto_sizes=auto))
        result = pipeline(case, quality=False)
        check_layered_mesh(result.mesh, result.topology, abs(case.domain.area()),
                           area_rtol=1e-3)
        coarse.append(result.topology)
    assert coarse[0].vertex_xy.shape != coarse[1].vertex_xy.shape
    assert _coarse_angles(coarse[0]).min() >= 30.0
