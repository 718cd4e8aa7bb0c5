"""Random outlines (quadmesh.random_outlines): every one ends, and quality holds.

Two properties over seeds of :func:`quadmesh.random_outlines.star_outline`
(derandomized under ``CI=true``, like every hypothesis test here):

- *hard* outlines (sliver holes, sharp spikes and notches, edges far below
  the size, holes far below the size) built by the real command in a child
  process with a time limit: exit 0 with a mesh that passes every invariant
  and reaches ``HARD_SHARE`` of min(0.70, sin(sharpest corner)), or exit 2
  with one located ``Error:`` line, never a hang or a crash;
- *quality* outlines (every corner at least 60 degrees, a size that
  resolves the holes) meshed with the outline defaults keep min SJ >=
  min(FLOOR, sin(sharpest corner)), and nearly all of seeds 0-19 reach the
  target min(0.70, sin(sharpest corner)).
"""

from __future__ import annotations

import json
import math
import resource
import subprocess
import sys

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from quadmesh import case_from_data, coarse_topology, refine
from quadmesh.input import triangulate
from quadmesh.cli import main
from quadmesh.improve.multilevel import smooth_mesh
from quadmesh.input.outline import domain_from_data
from quadmesh.measure.quality import scaled_jacobian, side_ratio
from quadmesh.input.random_outlines import corner_angles, sharpest_corner, star_outline

from invariants import check_mesh

#: CPU seconds a hard outline may take in its child process (they take 1-7
#: s); wall time is only a last resort against a stopped child, as the
#: machine may be shared.
CPU_LIMIT = 60
WALL_LIMIT = 900

#: Every meshed hard outline reaches this share of min(0.70, sin(sharpest
#: corner)) (bench/bench_random_outlines.py --kind hard, seeds 0-199: the
#: lowest 0.98, seed 18, beside a reflex corner; 0.08 of margin for the
#: seeds the property draws).
HARD_SHARE = 0.9

#: Once 60 s and growing past 1 GB (the coarse triangulation splitting two
#: sides of a 3-degree sliver hole against each other without end).
SLIVER_HOLES = {"domain": {
    "outer": [[-0.0183261475602, -0.318765018771], [0.392004954805, -0.728711742375],
              [0.671584523824, 0.0830514866677], [0.36624759609, 0.384219067294],
              [-0.0126383868916, 0.851806338675], [-0.460507858859, 0.224318125529],
              [-0.587713632225, -0.189302310083]],
    "holes": [[[0.428920103161, -0.417585089254], [0.419554361366, -0.429772923834],
               [0.419631764587, -0.431604440624]],
              [[-0.0536539249887, 0.204762550029], [-0.0594597624763, 0.201836480184],
               [-0.0540657866587, 0.200648573418]]]},
    "size": 0.0208858032799}


def _build(data: dict):
    case = case_from_data(data)
    topo = coarse_topology(case)
    mesh = refine(topo)
    smoothed, _ = smooth_mesh(topo, mesh, case.scheme, case.smooth)
    # no side shrunk to win corner sines: the smallest side ratio stays at
    # least the floor, or the unsmoothed mesh's (a bound, with a margin for
    # hypot against sqrt rounding)
    floor = min(case.smooth.side_ratio, float(side_ratio(mesh.points, mesh.quads).min()))
    assert side_ratio(smoothed.points, smoothed.quads).min() >= floor * (1 - 1e-12)
    return case, topo, smoothed


# --------------------------------------------------------------------------
# the generator


@pytest.mark.parametrize("kind", ["quality", "hard"])
def test_generator_is_deterministic_and_valid(kind):
    for seed in range(20):
        a = star_outline(np.random.default_rng(seed), kind=kind)
        assert a == star_outline(np.random.default_rng(seed), kind=kind)
        if kind == "quality":
            domain = domain_from_data(a["domain"], a["size"])      # valid
            assert sharpest_corner(a) >= 60.0
            assert abs(domain.area()) > 0


def test_corner_angles_of_a_square_with_a_triangle_hole():
    data = {"domain": {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
                       "holes": [[[0.4, 0.4], [0.6, 0.4], [0.5, 0.6]]]}}
    ang = corner_angles(data)
    assert np.allclose(ang[:4], 90)
    assert ang[4:].min() > 180                  # the domain wraps round a hole's corners


# --------------------------------------------------------------------------
# part 6: every outline ends


def _cli_build(data: dict, tmp_path):
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump(data))
    out = tmp_path / "mesh.vtu"
    def limit():
        resource.setrlimit(resource.RLIMIT_CPU, (CPU_LIMIT, CPU_LIMIT + 5))
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))

    proc = subprocess.run([sys.executable, "-m", "quadmesh", "build", str(case), "-o",
                           str(out), "--json"], capture_output=True, text=True,
                          timeout=WALL_LIMIT, preexec_fn=limit)
    return case, out, proc


def _ends(data: dict, tmp_path) -> None:
    case, out, proc = _cli_build(data, tmp_path)
    assert proc.returncode in (0, 2), proc.stderr[-2000:]
    assert "Traceback" not in proc.stderr
    if proc.returncode == 2:
        lines = proc.stderr.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"Error: {case}:"), proc.stderr
        assert not out.exists()
        return
    summary = json.loads(proc.stdout)
    c, topo, mesh = _build(data)
    check_mesh(mesh, topo, holes=len(data["domain"].get("holes", [])), patch_areas=False)
    assert summary["quads"] == mesh.n_quads
    assert out.exists()
    # and well: near the target min(0.70, sin(sharpest corner)), which 199
    # of hard seeds 0-199 reach since the outline's features grade the
    # coarse triangulation (seed 18: 0.98 of it)
    target = min(0.70, math.sin(math.radians(sharpest_corner(data))))
    assert scaled_jacobian(mesh.points, mesh.quads).min() >= HARD_SHARE * target


@settings(max_examples=6, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(st.integers(0, 2**32 - 1))
def test_hard_outlines_end_meshed_or_refused(tmp_path, seed):
    _ends(star_outline(np.random.default_rng(seed), kind="hard"), tmp_path)


def test_sliver_holes_once_ran_away(tmp_path):
    _ends(SLIVER_HOLES, tmp_path)
    case, topo, mesh = _build(SLIVER_HOLES)      # and they are meshed, not refused
    assert (scaled_jacobian(mesh.points, mesh.quads) > 0).all()


@pytest.mark.parametrize("degrees", [1, 5, 20, 29, 42, 45])
def test_sharp_wedges_mesh_at_their_bound(degrees):
    a = math.radians(degrees)
    data = {"domain": {"outer": [[0, 0], [1, 0], [math.cos(a), math.sin(a)]]}, "size": 0.05}
    case, topo, mesh = _build(data)
    check_mesh(mesh, topo, holes=0, patch_areas=False)
    # no coarse angle below 30 degrees, except where an input corner is
    # below 60: there the corner bounds its own triangles (the thin ones
    # between its two sides are not refined, or refinement would not end),
    # measured down to 0.85 x the corner's angle (0.89 at 20, 0.91 at 29)
    assert _coarse_angles(topo).min() >= min(30.0, 0.8 * degrees)


def test_shells_give_both_sides_of_an_apex_the_same_radii():
    # a 5-degree wedge whose two sides have different lengths
    a = math.radians(5)
    dom = domain_from_data({"outer": [[0, 0], [1, 0], [0.7 * math.cos(a), 0.7 * math.sin(a)]]},
                           0.1)
    bs = triangulate.sample_boundary(dom, 0.3)
    apexes = triangulate._Apexes(bs)
    assert apexes.angles.min() == pytest.approx(5)       # (and 11.4 at the far corner)
    for _ in range(6):                          # split every edge at the apex, repeatedly
        at_apex = np.flatnonzero(((bs.t0 == 0) & (apexes.at_start[bs.segment] >= 0))
                                 | ((bs.t1 == 1) & (apexes.at_end[bs.segment] >= 0)))
        bs = bs.split(at_apex, apexes.split_parameters(bs, at_apex))
    r = np.hypot(*bs.points.T)
    near = np.sort(r[(r > 0) & (r < 0.05)])
    # the radii near the apex come in pairs, one on each side, all powers of two
    assert near.size >= 4 and near.size % 2 == 0
    assert np.allclose(near[::2], near[1::2], rtol=1e-12)
    assert np.allclose(np.log2(near), np.round(np.log2(near)), atol=1e-9)


def test_a_runaway_is_refused_with_a_located_error(tmp_path, monkeypatch):
    # bounds cut down so that the first refinement exceeds them: the error
    # path of every runaway (too many points, too much work, too short an edge)
    monkeypatch.setattr(triangulate, "WORK", 1)
    monkeypatch.setattr(triangulate, "MIN_WORK", 0)
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump(SLIVER_HOLES))
    out = tmp_path / "mesh.inp"
    result = CliRunner().invoke(main, ["build", str(case), "-o", str(out)])
    assert result.exit_code == 2
    assert result.stderr.startswith(f"Error: {case}:")
    assert "domain." in result.stderr and "coarse triangulation" in result.stderr
    assert result.stderr.count("\n") == 1 and not out.exists()


# --------------------------------------------------------------------------
# part 3: quality that generalises


#: What every quality outline reaches after the outline defaults, whatever
#: the seed.  The target, min(0.70, sin(sharpest corner)), held on 293 of
#: seeds 0-299 before the triangulator's last angle pass (worst 0.595, seed
#: 141, at a coarse triangle of 17 degrees beside a small circular hole) and
#: holds on all but five after (worst 0.688, seed 146; 141: 0.691, n = 2,
#: a hole boundary point with two coarse triangles beside an interior one
#: with seven) and all but one since that vertex is split (146: 0.698,
#: bench/bench_random_outlines.py); 0.04 of margin below that.  With the
#: side floor and the joint max-min step every one of seeds 0-599 reaches
#: 0.713 or more (their sides at least a tenth of their quad's longest).
FLOOR = 0.68


def _coarse_angles(topo) -> np.ndarray:
    """Every angle (T, 3) of the coarse triangles, degrees."""
    return _triangle_angles(topo.vertex_xy, topo.corners[:, :3])


def _triangle_angles(points, tri) -> np.ndarray:
    """Every angle (T, 3) of triangles ``tri`` (T, 3) of ``points``, degrees."""
    xy = points[tri]
    e = np.roll(xy, -1, axis=1) - xy
    f = np.roll(xy, 1, axis=1) - xy
    return np.degrees(np.arctan2(np.abs(e[..., 0] * f[..., 1] - e[..., 1] * f[..., 0]),
                                 (e * f).sum(-1)))


def _graded(data: dict) -> dict:
    """``data`` with the bench's graded entry (size / 10, grow 1.2) at each
    hole, or along the outer loop where there is none."""
    holes = len(data["domain"].get("holes", []))
    near = [f"hole-{i + 1}" for i in range(holes)] or ["outer"]
    return dict(data, sizes=[{"near": n, "size": data["size"] / 10, "grow": 1.2}
                             for n in near])


#: Seeds whose coarse triangles had angles of 15.7 (36), 22.8 (6), 16.8 and
#: 19.5 degrees (141, 159: beside a small circular hole) before the
#: triangulator's last angle pass; 112 of seeds 0-299 had one below 30.
ANGLE_SEEDS = [6, 36, 141, 159]


@pytest.mark.parametrize("seed", ANGLE_SEEDS + [0, 1, 2, 3])
@pytest.mark.parametrize("graded", [False, True], ids=["uniform", "graded"])
def test_random_outlines_have_no_coarse_angle_below_30(seed, graded):
    # every corner of a quality outline is at least 60 degrees, so no
    # triangle is exempt (issue 13 item 1; 128 of seeds 0-149 graded had one
    # below 30 before, down to 16.4)
    data = star_outline(np.random.default_rng(seed), kind="quality")
    if graded:
        data = _graded(data)
    topo = coarse_topology(case_from_data(data))
    assert _coarse_angles(topo).min() >= 30.0


#: Seeds that kept a coarse angle below 30 through the last angle pass:
#: uniform 386 (16.4: refinement split both edges of a seeded corner, and the
#: corner's old guard circle kept it from the triangle of three boundary
#: points left between the old and the new chord) and graded 88 (28.0: an
#: interior vertex in seven triangles over two short boundary edges, held
#: there by boundary points the pass could not move).
STUCK_ANGLE_SEEDS = [(386, False), (88, True)]


@pytest.mark.parametrize("seed, graded", STUCK_ANGLE_SEEDS,
                         ids=[f"{s}-{'graded' if g else 'uniform'}" for s, g in STUCK_ANGLE_SEEDS])
def test_coarse_angles_once_stuck_below_30(seed, graded):
    data = star_outline(np.random.default_rng(seed), kind="quality")
    assert sharpest_corner(data) >= 60.0          # so the 30-degree bound applies
    if graded:
        data = _graded(data)
    topo = coarse_topology(case_from_data(data))
    assert _coarse_angles(topo).min() >= 30.0


def test_slid_boundary_points_stay_on_their_segments(monkeypatch):
    # graded seed 88 slides boundary points along its outline's lines: the
    # coarse mesh's boundary points are still the sample's, on the outline at
    # their edges' parameters, and none passes a neighbour
    import quadmesh.input.decompose as decompose

    made = []

    def keep(*args):
        made.append(triangulate.triangulate(*args))
        return made[-1]

    monkeypatch.setattr(decompose, "triangulate", keep)
    slid = []
    real_slid = triangulate._slid
    monkeypatch.setattr(triangulate, "_slid",
                        lambda bs, v, *a: slid.append(v.size) or real_slid(bs, v, *a))
    case_from_data(_graded(star_outline(np.random.default_rng(88), kind="quality")))
    cm, = made
    assert sum(slid) > 0                          # else this tests nothing
    bs = cm.boundary
    assert np.array_equal(cm.points[:bs.points.shape[0]], bs.points)
    for s, segment in enumerate(bs.segments):
        on = bs.segment == s
        np.testing.assert_allclose(segment.at(bs.t0[on]), bs.points[bs.edges[on, 0]],
                                   atol=1e-12)
        np.testing.assert_allclose(segment.at(bs.t1[on]), bs.points[bs.edges[on, 1]],
                                   atol=1e-12)
        step = np.sign(bs.t1[on] - bs.t0[on])
        assert (step != 0).all() and (step == step[0]).all()


def _min_sj_and_target(seed: int):
    data = star_outline(np.random.default_rng(seed), kind="quality")
    case, topo, mesh = _build(data)
    check_mesh(mesh, topo, holes=len(data["domain"].get("holes", [])), patch_areas=False)
    # (every corner >= 60 degrees; one of seeds 0-137 keeps 29.7 degrees, a
    # vertex with seven triangles between two boundary points with two, where
    # the only flip that lifts it would give a neighbour eight: seed 104)
    assert _coarse_angles(topo).min() >= 29.0
    target = min(0.70, math.sin(math.radians(min(sharpest_corner(data), 90.0))))
    return float(scaled_jacobian(mesh.points, mesh.quads).min()), target


@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2**32 - 1))
@example(58)      # the worst of seeds 0-99 before (0.53, no corner below 87 degrees)
def test_random_outlines_keep_the_floor(seed):
    low, target = _min_sj_and_target(seed)
    assert low >= min(FLOOR, target)


#: Seeds of 0-299 that missed the target before the triangulator's last angle
#: pass (0.621, 0.675, 0.686; now 0.706, 0.703, 0.702), and three that still
#: missed it after (0.691, 0.698, 0.687) before the crowded vertices beside
#: them were split (:func:`quadmesh.input.triangulate._split_crowded`):
#: 141 and 77 now 0.744 and 0.703, 146 still 0.698 (0.754 since an arc
#: edge turns at most 20 degrees, :data:`quadmesh.input.outline.ARC_STEP`).
MISSED_BEFORE = [159, 260, 269, 141, 77, 146]
#: Of those, the seeds with a boundary point in two triangles (each taking
#: 90 or 104 degrees of its angle) beside an interior vertex in seven.
SPLIT_SEEDS = [141, 146, 77]



def _quality_coarse(seed: int):
    """The coarse triangulation of quality outline ``seed`` at the outline's
    own spacing (divisions x size)."""
    data = star_outline(np.random.default_rng(seed), kind="quality")
    case = case_from_data(data)
    domain = domain_from_data(data["domain"], data["size"])
    return triangulate.triangulate(domain, case.divisions * domain.size)

@pytest.mark.parametrize("seed", SPLIT_SEEDS)
def test_no_boundary_point_is_starved_beside_a_crowded_vertex(seed):
    cm = _quality_coarse(seed)
    n_b = cm.boundary.points.shape[0]
    theta = triangulate._interior_angles(cm.boundary)[0]
    k = np.bincount(cm.triangles.ravel(), minlength=cm.points.shape[0])
    starved = np.degrees(theta) / k[:n_b] >= triangulate.SPLIT_ANGLE
    beside = cm.triangles[(np.where(cm.triangles < n_b,
                                    starved[np.minimum(cm.triangles, n_b - 1)],
                                    False)).any(axis=1)]
    crowded = (beside >= n_b) & (k[beside] >= triangulate.SPLIT_VALENCE)
    assert not crowded.any(), cm.points[beside[crowded]]


def _tangent_angles(cm) -> np.ndarray:
    """The coarse triangles' angles (T, 3) degrees as their quads take them:
    at the ends of an edge on a hole's circle, half the edge's turn less
    than the chord angle (the mesh's nodes lie on the circle)."""
    bs = cm.boundary
    n_b = bs.points.shape[0]
    turn = np.zeros(bs.edges.shape[0])
    for s, segment in enumerate(bs.segments):
        if segment.kind == "arc":
            sel = (bs.segment == s) & (bs.loop > 0)            # (holes bend inwards)
            turn[sel] = np.degrees(np.abs((bs.t1[sel] - bs.t0[sel])
                                          * (segment.theta1 - segment.theta0)))
    half = {tuple(sorted(e)): 0.5 * t for e, t in zip(bs.edges.tolist(), turn)
            if t > 0}
    angles = _triangle_angles(cm.points, cm.triangles)
    for i, t in enumerate(cm.triangles.tolist()):
        for c in range(3):
            for d in (1, 2):
                e = tuple(sorted((t[c], t[(c + d) % 3])))
                if e[1] < n_b and e in half:
                    angles[i, c] -= half[e]
    return angles


def test_a_small_circle_turns_at_most_20_degrees_an_edge():
    # a hole of a tenth of the spacing's radius: 18 edges (12 at 30 degrees)
    d = domain_from_data({"outer": [[-2, -2], [2, -2], [2, 2], [-2, 2]],
                          "holes": [{"circle": {"center": [0, 0], "radius": 0.1}}]}, 1.0)
    bs = triangulate.sample_boundary(d, 1.0)
    hole = bs.loop == 1
    assert hole.sum() == 18
    assert np.allclose(360.0 * (bs.t1[hole] - bs.t0[hole]), 20.0)


#: Seeds of the fresh sample 300-599 whose worst quads sat at a small
#: circle's edge triangle (chord angles 34-41 degrees, 19-20 at the tangents
#: the quads take: min SJ 0.670, 0.693 while a circle's edge turned up to 30
#: degrees; at 20: 0.76, 0.72; smallest tangent angle now 35), and 146
#: (21 degrees, 0.698 -> 0.754).
TANGENT_SEEDS = [450, 440, 146]


@pytest.mark.parametrize("seed", TANGENT_SEEDS)
def test_small_circles_edge_triangles_keep_their_tangent_angles(seed):
    cm = _quality_coarse(seed)
    assert _tangent_angles(cm).min() >= 30.0


#: The four of seeds 0-599 below 0.70 at the last session's end (0.676,
#: 0.690, 0.694, 0.666), themselves reached partly by collapsed sides: with
#: the side floor and the joint max-min step, and a boundary point beside
#: each straight one in four triangles, 0.725, 0.713, 0.730, 0.725.
MISSED_LAST = [307, 338, 482, 570]


def test_random_outlines_all_reach_the_target():
    # seeds 0-19 and every seed that once missed it; all 600 of seeds 0-599
    # reach it (the lowest 0.713; bench/bench_random_outlines.py): no margin
    # for another machine's rounding is needed
    missed = []
    for seed in list(range(20)) + MISSED_BEFORE + TANGENT_SEEDS + MISSED_LAST:
        low, target = _min_sj_and_target(seed)
        if low < target:
            missed.append((seed, round(low, 3)))
    assert not missed, missed
