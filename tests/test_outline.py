"""Outline input: decomposition, curved boundaries, validation, round trips."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from quadmesh import case_from_data, coarse_topology, load_case, refine
from quadmesh.input.case import parse_yaml
from quadmesh.cli import main
from quadmesh.topology.curves import _sweep
from quadmesh.input.decompose import dump_case
from quadmesh.input.features import feature_field
from quadmesh.measure.quality import metrics

from invariants import check_mesh

CASES = Path(__file__).resolve().parent.parent / "cases"
#: (cases with boundary layers mesh an offset domain and add the layers after
#: refinement: tests/test_layers.py, test_cases.py and test_combinations.py)
OUTLINE_CASES = sorted(p for p in CASES.glob("outline-*.yaml")
                       if not load_case(p).boundary_layers)
CURVED = [p for p in OUTLINE_CASES if load_case(p).curves]


#: The unit square with the hole [0.25, 0.75]^2 (the bench's square-hole domain).
SQUARE_HOLE = {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
               "holes": [[[0.25, 0.25], [0.75, 0.25], [0.75, 0.75], [0.25, 0.75]]]}


def _mesh(case):
    topo = coarse_topology(case)
    return topo, refine(topo)


def test_outline_cases_exist():
    assert len(OUTLINE_CASES) >= 5 and len(CURVED) >= 3


# --------------------------------------------------------------------------
# curved boundaries


def _curved_nodes(topo):
    """Global ids (K,) of every mesh node on a curved edge, with centre and radius."""
    c = topo.curved
    n_v = topo.vertex_ids.size
    inner = topo.edge_divisions - 1
    start = n_v + np.concatenate([[0], np.cumsum(inner)[:-1]])
    ids, centre, radius = [], [], []
    for k in range(c.edge.size):        # test code: plain loops are clearest
        e = c.edge[k]
        nodes = [topo.edges[e, 0], topo.edges[e, 1]] + list(range(start[e], start[e] + inner[e]))
        ids += nodes
        centre += [c.center[k]] * len(nodes)
        radius += [c.radius[k]] * len(nodes)
    return np.array(ids), np.array(centre), np.array(radius)


def _chord_error(topo):
    """(signed mesh-minus-true area from the chords, bound on its size)."""
    c = topo.curved
    a = topo.vertex_xy[topo.corners[c.patch, c.side]]
    b = topo.vertex_xy[topo.corners[c.patch, (c.side + 1) % 4]]
    sweep = _sweep(a - c.center, b - c.center)       # in boundary direction
    d = topo.edge_divisions[c.edge]
    delta = np.abs(sweep) / d
    seg = 0.5 * c.radius ** 2 * (delta - np.sin(delta)) * d
    # an arc turning clockwise along the boundary has the domain outside the
    # circle: the chords add the segments to the mesh, else they cut them off
    return float((np.where(sweep < 0, 1, -1) * seg).sum()), float(seg.sum())


@pytest.mark.parametrize("factor", [1, 2, 3])
@pytest.mark.parametrize("path", CURVED, ids=lambda p: p.stem)
def test_curved_nodes_on_the_true_curve(path, factor):
    case = load_case(path)
    case = case.with_divisions(factor * case.divisions)
    topo, mesh = _mesh(case)
    check_mesh(mesh, topo)
    ids, centre, radius = _curved_nodes(topo)
    r = np.hypot(*(mesh.points[ids] - centre).T)
    assert np.abs(r / radius - 1).max() <= 1e-12
    # equal angles between a curved edge's nodes: chords of one edge agree
    true = case.domain.area()
    signed, bound = _chord_error(topo)
    assert abs(mesh.area - true) <= bound * (1 + 1e-9) + 1e-13 * true
    assert mesh.area - true == pytest.approx(signed, rel=1e-6, abs=1e-13 * true)
    assert (mesh.quad_areas() > 0).all()


def test_chord_error_shrinks_with_divisions():
    case = load_case(CASES / "outline-quarter-plate.yaml")
    true = case.domain.area()
    errors = [abs(refine(coarse_topology(case.with_divisions(n))).area - true)
              for n in (2, 4, 8)]
    assert errors[0] > 3.9 * errors[1] > 3.9 * 3.9 * errors[2] > 0   # O(h^2)


def test_bending_moves_only_curved_patches():
    case = load_case(CASES / "outline-quarter-plate.yaml")
    topo = coarse_topology(case)
    bent = refine(topo)
    import dataclasses
    straight = refine(dataclasses.replace(topo, curved=None))
    moved = np.flatnonzero(np.abs(bent.points - straight.points).max(axis=1) > 0)
    curved_patches = set(topo.curved.patch.tolist())
    touching = set(np.unique(bent.patch[np.isin(bent.quads, moved).any(axis=1)]).tolist())
    assert moved.size and touching <= curved_patches


def test_curves_in_an_explicit_case():
    """A hand-written fan of an octagon, its rim on the circle of radius 1."""
    ring = [[math.cos(k * math.pi / 4), math.sin(k * math.pi / 4)] for k in range(8)]
    data = {"divisions": 4, "points": {i + 1: p for i, p in enumerate(ring)} | {9: [0, 0]},
            "fans": [{"center": 9, "loop": list(range(1, 9))}],
            "curves": [{"circle": {"center": [0, 0], "radius": 1},
                        "edges": [[k, k % 8 + 1] for k in range(1, 9)]}],
            "boundaries": {"rim": [[k, k % 8 + 1] for k in range(1, 9)]}}
    case = case_from_data(data)
    topo, mesh = _mesh(case)
    check_mesh(mesh, topo, holes=0)
    on_rim = np.abs(np.hypot(*mesh.points.T) - 1) < 1e-3
    assert on_rim.sum() == 32
    assert np.abs(np.hypot(*mesh.points[on_rim].T) - 1).max() <= 1e-15
    signed, bound = _chord_error(topo)
    assert mesh.area - math.pi == pytest.approx(signed, rel=1e-9)
    assert topo.sets.boundaries["rim"].size == 8


# --------------------------------------------------------------------------
# decomposition


@pytest.mark.parametrize("path", OUTLINE_CASES, ids=lambda p: p.stem)
def test_decompose_round_trip_meshes_identically(path, tmp_path):
    out = tmp_path / "coarse.yaml"
    result = CliRunner().invoke(main, ["decompose", str(path), "-o", str(out), "--json"])
    assert result.exit_code == 0, result.output
    case, explicit = load_case(path), load_case(out)
    assert explicit.domain is None and "fans" in out.read_text()
    a, b = refine(coarse_topology(case)), refine(coarse_topology(explicit))
    assert np.array_equal(a.points, b.points) and np.array_equal(a.quads, b.quads)
    assert [b.name for b in explicit.boundaries] == [b.name for b in case.boundaries]
    for b, c in zip(explicit.boundaries, case.boundaries):
        assert np.array_equal(b.ids, c.ids)
    # and the writer reproduces itself
    assert dump_case(explicit) == dump_case(case)


@pytest.mark.parametrize("path", OUTLINE_CASES, ids=lambda p: p.stem)
def test_coarse_triangles_are_well_shaped(path):
    case = load_case(path)
    topo = coarse_topology(case)
    xy = topo.vertex_xy[topo.corners[:, :3]]
    e = np.roll(xy, -1, axis=1) - xy
    f = np.roll(xy, 1, axis=1) - xy
    ang = np.degrees(np.arctan2(np.abs(e[..., 0] * f[..., 1] - e[..., 1] * f[..., 0]),
                                (e * f).sum(-1)))
    assert ang.min() >= 30.0                          # issue 13: no angle below 30
    assert np.median(ang.min(axis=1)) >= 50.0         # mostly the lattice's own
    edge = np.hypot(*(topo.vertex_xy[topo.edges[:, 1]] - topo.vertex_xy[topo.edges[:, 0]]).T)
    target = case.divisions * case.domain.size
    if feature_field(case.domain, target, case.divisions) is None:
        # (where the outline's small features grade it, most edges are theirs)
        assert 0.5 * target < np.median(edge) < 1.5 * target
    mesh = refine(topo)
    assert (metrics(mesh.points, mesh.quads).scaled_jacobian > 0.3).all()


def test_named_segments_become_boundary_sets():
    case = load_case(CASES / "outline-quarter-plate.yaml")
    topo = coarse_topology(case)
    sets = topo.sets.boundaries
    named = {"bottom", "right", "top", "left", "hole"}
    assert named <= set(sets) and {topo.sets.kinds[k] for k in named} == {"case"}
    xy = lambda name: topo.vertex_xy[topo.boundary_edges[sets[name]]]  # noqa: E731
    assert np.allclose(xy("bottom")[..., 1], 0)
    assert np.allclose(xy("right")[..., 0], 1)
    assert np.allclose(xy("top")[..., 1], 1)
    assert np.allclose(xy("left")[..., 0], 0)
    assert np.allclose(np.hypot(*xy("hole").transpose(2, 0, 1)), 0.3)
    # together the named sets are the whole boundary, each edge once
    all_named = np.concatenate([sets[k] for k in named])
    assert np.array_equal(np.sort(all_named), np.arange(topo.boundary_edges.shape[0]))
    # and they reach the mesh as element sides
    mesh = refine(topo)
    assert mesh.boundary_sets["hole"].shape[0] == case.divisions * sets["hole"].size


def test_divisions_key_sets_the_coarse_size():
    data, marks = parse_yaml((CASES / "outline-quarter-plate.yaml").read_text())
    two = case_from_data(data)
    data["divisions"] = 4
    four = case_from_data(data)
    # coarse edges twice as long, the same element size
    assert len(four.entries[0]) < 0.4 * len(two.entries[0])
    m2, m4 = refine(coarse_topology(two)), refine(coarse_topology(four))
    assert 0.7 < m4.n_quads / m2.n_quads < 1.4


# --------------------------------------------------------------------------
# generated valid outlines


@st.composite
def outlines(draw):
    """A star-shaped polygon or a circle, with up to two disjoint circular or
    polygonal holes well inside it, and a size."""
    n = draw(st.integers(3, 9))
    # gaps below half a turn keep the origin inside (the polygon is star-shaped)
    gaps = np.array(draw(st.lists(st.floats(0.6, 1.0), min_size=n, max_size=n)))
    ang = np.cumsum(gaps) / gaps.sum() * 2 * math.pi
    radii = np.array(draw(st.lists(st.floats(0.8, 1.2), min_size=n, max_size=n)))
    if draw(st.booleans()):
        outer = {"circle": {"center": [0.0, 0.0], "radius": 1.0}}
        r_in = 0.7
    else:
        outer = [[float(r * math.cos(a)), float(r * math.sin(a))] for r, a in zip(radii, ang)]
        # the inscribed radius of a star polygon with these vertices
        p = np.array(outer)
        q = np.roll(p, -1, axis=0)
        r_in = float((np.abs(p[:, 0] * q[:, 1] - p[:, 1] * q[:, 0])
                      / np.hypot(*(q - p).T)).min())
    holes = []
    k = draw(st.integers(0, 2))
    for i in range(k):
        cx = (-0.3 if k == 2 else 0.0) + 0.6 * i
        r = draw(st.floats(0.08, 0.2)) * r_in
        if draw(st.booleans()):
            holes.append({"circle": {"center": [cx * r_in, 0.0], "radius": r}})
        else:
            m = draw(st.integers(3, 6))
            holes.append([[cx * r_in + r * math.cos(2 * math.pi * j / m),
                           r * math.sin(2 * math.pi * j / m)] for j in range(m)])
    size = draw(st.floats(0.03, 0.1))
    return {"domain": {"outer": outer, "holes": holes}, "size": size}


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(outlines())
def test_generated_outlines_mesh_with_every_invariant(data):
    case = case_from_data(data)
    holes = len(data["domain"]["holes"])
    for n in (case.divisions, 2 * case.divisions):
        topo, mesh = _mesh(case.with_divisions(n))
        check_mesh(mesh, topo, holes=holes)
        true = case.domain.area()
        if topo.curved is None:
            assert mesh.area == pytest.approx(true, rel=1e-12)
        else:
            signed, bound = _chord_error(topo)
            assert abs(mesh.area - true) <= bound * (1 + 1e-9) + 1e-13 * true
            ids, centre, radius = _curved_nodes(topo)
            r = np.hypot(*(mesh.points[ids] - centre).T)
            assert np.abs(r / radius - 1).max() <= 1e-12


# --------------------------------------------------------------------------
# bad outlines: tests/bad_cases/outline-*.yaml and curve-*.yaml (test_errors.py)


def test_decompose_refuses_an_explicit_case(tmp_path):
    out = tmp_path / "c.yaml"
    result = CliRunner().invoke(main, ["decompose", str(CASES / "unit-square.yaml"),
                                       "-o", str(out)])
    assert result.exit_code == 2 and "has no domain" in result.stderr
    assert not out.exists()


# --------------------------------------------------------------------------
# hard outlines: sizes far from the features, sharp corners

HARD = [
    # (name, domain, size, smallest coarse angle expected)
    ("hole-far-below-size", {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
                             "holes": [{"circle": {"center": [0.3, 0.3], "radius": 0.005}}]},
     0.05, 30.0),
    ("size-above-hole", {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
                         "holes": [{"circle": {"center": [0.5, 0.5], "radius": 0.1}}]},
     0.5, 30.0),
    ("size-above-domain", {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]]}, 10.0, 40.0),
    # (a corner below 60 degrees bounds its own triangles: 0.8 x 20 here)
    ("wedge-20-degrees", {"outer": [[0, 0], [1, 0], [math.cos(math.radians(20)),
                                                      math.sin(math.radians(20))]]},
     0.05, 16.0),
    ("hole-near-the-edge", {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
                            "holes": [{"circle": {"center": [0.5, 0.12], "radius": 0.1}}]},
     0.03, 30.0),
    ("thin-strip", {"outer": [[0, 0], [1, 0], [1, 0.02], [0, 0.02]]}, 0.05, 30.0),
]


@pytest.mark.parametrize("name, domain, size, min_angle", HARD, ids=[h[0] for h in HARD])
def test_hard_outlines(name, domain, size, min_angle):
    case = case_from_data({"domain": domain, "size": size})
    topo, mesh = _mesh(case)
    check_mesh(mesh, topo, holes=len(domain.get("holes", [])))
    xy = topo.vertex_xy[topo.corners[:, :3]]
    e = np.roll(xy, -1, axis=1) - xy
    f = np.roll(xy, 1, axis=1) - xy
    ang = np.degrees(np.arctan2(np.abs(e[..., 0] * f[..., 1] - e[..., 1] * f[..., 0]),
                                (e * f).sum(-1)))
    assert ang.min() >= min_angle
    if topo.curved is not None:
        signed, bound = _chord_error(topo)
        assert abs(mesh.area - case.domain.area()) <= bound * (1 + 1e-9)
    else:
        assert mesh.area == pytest.approx(case.domain.area(), rel=1e-12)


@pytest.mark.parametrize("quad9", [False, True])
def test_second_order_nodes_on_the_curve(quad9):
    from quadmesh.improve.highorder import elevate
    from quadmesh.refinement.curved import curved_sides

    case = load_case(CASES / "outline-annulus.yaml")
    topo, mesh = _mesh(case)
    high = elevate(mesh, quad9=quad9)
    pairs, _ = curved_sides(topo)
    # every side on a circle has its mid-side node on that circle
    n = mesh.n_nodes
    mids = high.higher[:, :4]
    corner_a = high.quads
    corner_b = np.roll(high.quads, -1, axis=1)
    key = np.minimum(corner_a, corner_b).astype(np.int64) * n + np.maximum(corner_a, corner_b)
    want = pairs.min(axis=1) * n + pairs.max(axis=1)
    on = np.isin(key, want)
    assert on.sum() == pairs.shape[0]               # each boundary side in one quad
    r = np.hypot(*high.points[mids[on]].T)
    assert np.all((np.abs(r / 5 - 1) <= 1e-12) | (np.abs(r / 1.25 - 1) <= 1e-12))
    # straight sides keep their midpoints
    off = mids[~on]
    mid = 0.5 * (high.points[corner_a[~on]] + high.points[corner_b[~on]])
    assert np.array_equal(high.points[off], mid)
    if quad9:
        # the quadratic map of each element stays positive at its centre
        c = high.points[high.higher[:, 4]]
        assert np.isfinite(c).all()
        bent = on.any(axis=1)
        corners = high.points[high.quads[bent]]
        assert np.allclose(c[bent], 0.5 * high.points[mids[bent]].sum(1)
                           - 0.25 * corners.sum(1))
    # the curved sides travel on the mesh: renumbering first changes nothing
    from quadmesh.improve.renumber import rcm
    renumbered, _, _ = rcm(mesh)
    assert not np.array_equal(renumbered.points[:topo.vertex_ids.size], topo.vertex_xy)
    late = elevate(renumbered, quad9=quad9)
    assert np.array_equal(np.sort(late.points, axis=0), np.sort(high.points, axis=0))


# --------------------------------------------------------------------------
# a solver sees the true circles


def _annulus_poisson_error(mesh) -> float:
    """Max nodal error of bilinear elements for -lap u = 1 on 1.25 < r < 5, u = 0
    on both circles (exact u = (b^2 - r^2)/4 + c ln(r / b))."""
    skfem = pytest.importorskip("skfem")
    from skfem.helpers import dot, grad

    a, b = 1.25, 5.0
    c = (b * b - a * a) / (4 * math.log(b / a))
    m = skfem.MeshQuad1(np.ascontiguousarray(mesh.points.T),
                        np.ascontiguousarray(mesh.quads.T, dtype=np.int64))
    basis = skfem.Basis(m, skfem.ElementQuad1())
    laplace = skfem.BilinearForm(lambda u, v, w: dot(grad(u), grad(v)))
    unit = skfem.LinearForm(lambda v, w: v)
    u = skfem.solve(*skfem.condense(laplace.assemble(basis), unit.assemble(basis),
                                    D=m.boundary_nodes()))
    r = np.hypot(*mesh.points.T)
    return float(np.abs(u - ((b * b - r * r) / 4 + c * np.log(r / b))).max())


def test_poisson_on_the_true_annulus_converges():
    """With nodes on the circles the error falls as h^2 under --divisions; left on
    the coarse chords it stalls at the chords' geometry error."""
    import dataclasses

    case = case_from_data({"domain": {"outer": {"circle": {"center": [0, 0], "radius": 5}},
                                      "holes": [{"circle": {"center": [0, 0],
                                                            "radius": 1.25}}]},
                           "size": 0.8})
    bent, chords = [], []
    for n in (4, 8, 16):
        topo = coarse_topology(case.with_divisions(n))
        # the paper's scheme: its nodal error is superconvergent everywhere
        # (the blocks scheme's is largest at its valence-7 coarse vertices,
        # far from the circles, and converges there at a lower rate)
        bent.append(_annulus_poisson_error(refine(topo, scheme="paper")))
        chords.append(_annulus_poisson_error(refine(dataclasses.replace(topo, curved=None),
                                                    scheme="paper")))
    rates = np.log2(np.array(bent[:-1]) / np.array(bent[1:]))
    # second order, approached from below (measured 1.71, 1.82 and, at n = 32,
    # 1.88 with 18 coarse edges round the hole; 12 edges had given 1.85 at 16)
    assert rates.min() >= 1.7 and rates[-1] >= 1.8 and rates[-1] >= rates[0], (bent, rates)
    assert chords[-1] > 10 * bent[-1]                   # the chords' error stays
    assert chords[-2] / chords[-1] < 1.5


@pytest.mark.parametrize("path", OUTLINE_CASES, ids=lambda p: p.stem)
def test_outline_meshing_is_deterministic(path):
    a = refine(coarse_topology(load_case(path)))
    b = refine(coarse_topology(load_case(path)))
    for name in ("points", "quads", "patch"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name


# --------------------------------------------------------------------------
# the blocks scheme on curves, and the outline defaults


@pytest.mark.parametrize("path", CURVED, ids=lambda p: p.stem)
def test_blocks_on_curves(path):
    """Blocks grids bent onto the circles keep every invariant and put every
    boundary node (and second-order mid-side node) on its circle."""
    from quadmesh.refinement.curved import curved_sides
    from quadmesh.improve.highorder import elevate

    case = load_case(path)
    case = case.with_divisions(4 * case.divisions)
    topo = coarse_topology(case)
    mesh = refine(topo, scheme="blocks")
    check_mesh(mesh, topo, scheme="blocks")
    ids, centre, radius = _curved_nodes(topo)
    assert np.abs(np.hypot(*(mesh.points[ids] - centre).T) / radius - 1).max() <= 1e-12
    signed, bound = _chord_error(topo)
    if case.domain is not None:
        true = case.domain.area()
        assert abs(mesh.area - true) <= bound * (1 + 1e-9) + 1e-13 * true
    paper = refine(topo, scheme="paper")
    # the same boundary nodes, so the same bent area
    assert mesh.area == pytest.approx(paper.area, rel=1e-12)
    shared = topo.vertex_ids.size + int((topo.edge_divisions - 1).sum())
    assert np.array_equal(mesh.points[:shared], paper.points[:shared])
    # curved sides are sides of the blocks mesh; their mid-side nodes on the circle
    pairs, mid = curved_sides(topo)
    high = elevate(mesh)
    a, b = high.quads, np.roll(high.quads, -1, axis=1)
    n = mesh.n_nodes
    key = np.minimum(a, b).astype(np.int64) * n + np.maximum(a, b)
    on = np.isin(key, pairs.min(axis=1) * n + pairs.max(axis=1))
    assert on.sum() == pairs.shape[0]
    got = high.points[high.higher[:, :4][on]]
    assert np.allclose(np.sort(got, axis=0), np.sort(mid, axis=0), rtol=0, atol=1e-12)
    assert {k: v.shape for k, v in mesh.boundary_sets.items()} == \
        {k: v.shape for k, v in paper.boundary_sets.items()}


def test_bent_blocks_refuse_inversion_with_a_located_error():
    """An arc of 170 degrees bulging past the apex folds both schemes' quads."""
    from quadmesh import CaseError

    a = [1.0, 0.0]
    b = [math.cos(math.radians(170)), math.sin(math.radians(170))]
    data = {"divisions": 4, "points": {1: a, 2: [0.0, 0.3], 3: b},
            "fans": [{"n1": [1], "n2": [2], "n3": [3]}],
            "curves": [{"circle": {"center": [0, 0], "radius": 1}, "edges": [[3, 1]]}]}
    topo = coarse_topology(case_from_data(data, file="c.yaml", marks={("fans", 0): 3}))
    for scheme in ("paper", "blocks"):
        with pytest.raises(CaseError, match=r"c\.yaml:3: fans\[0\].*would be inverted"):
            refine(topo, scheme=scheme)
    data["points"][2] = [0.0, -0.3]           # the apex beyond the chord: no fold
    check_mesh(refine(coarse_topology(case_from_data(data)), scheme="blocks"),
               coarse_topology(case_from_data(data)), scheme="blocks")


def test_outline_defaults_and_scheme_key():
    from quadmesh import CaseError
    from quadmesh.input.case import OUTLINE_SMOOTH
    from quadmesh.input.decompose import MAX_AUTO_DIVISIONS

    domain = {"outer": [[0, 0], [4, 0], [4, 4], [0, 4]],
              "holes": [{"circle": {"center": [2, 2], "radius": 0.5}}]}
    case = case_from_data({"domain": domain, "size": 0.04})
    assert case.scheme == "blocks" and case.smooth == OUTLINE_SMOOTH
    # the largest power of two with n * size within a quarter of the hole
    assert case.divisions == 4 and 2 * 4 * 0.04 > 1.0 / 4 >= 4 * 0.04
    assert case_from_data({"domain": domain, "size": 0.0039}).divisions == MAX_AUTO_DIVISIONS
    paper = case_from_data({"domain": domain, "size": 0.04, "scheme": "paper",
                            "smooth": False})
    assert (paper.scheme, paper.divisions, paper.smooth) == ("paper", 2, None)
    given = case_from_data({"domain": domain, "size": 0.04, "divisions": 6})
    assert given.divisions == 6
    # size keeps its meaning: the boundary element edge, whatever n
    for c in (case, paper, given):
        topo = coarse_topology(c)
        mesh = refine(topo)
        check_mesh(mesh, topo)
        side = mesh.boundary_sets["outer"]
        a = mesh.points[mesh.quads[side[:, 0], side[:, 1]]]
        b = mesh.points[mesh.quads[side[:, 0], (side[:, 1] + 1) % 4]]
        assert np.hypot(*(a - b).T).mean() == pytest.approx(0.04, rel=0.05)
    explicit = load_case(CASES / "unit-square.yaml")
    assert explicit.scheme == "paper" and explicit.smooth is None
    with pytest.raises(CaseError, match=r"scheme: must be one of paper, blocks"):
        case_from_data({"domain": domain, "size": 0.04, "scheme": "pave"})


def test_cli_outline_defaults_and_overrides():
    path = str(CASES / "outline-quarter-plate.yaml")
    runner = CliRunner()

    def build(*args):
        result = runner.invoke(main, ["build", path, "--json", *args])
        assert result.exit_code == 0, result.output
        import json
        return json.loads(result.stdout)

    default = build()
    assert default["scheme"] == "blocks" and default["smooth"] is not None
    sm = default["smooth"]
    assert sm["scaled_jacobian_min"][1] >= sm["scaled_jacobian_min"][0]
    plain = build("--scheme", "paper", "--no-smooth")
    assert plain["scheme"] == "paper" and plain["smooth"] is None
    assert plain["quads"] == default["quads"]          # same coarse triangles, n
    check = runner.invoke(main, ["check", path, "--json"])
    import json
    assert json.loads(check.stdout)["scheme"] == "blocks"


def test_tangent_turn_gives_the_curve_angle():
    """Inside an arc the chords meet at 180 degrees minus the edge's turn; the
    correction restores the tangents' 180 degrees, on the outer loop and on holes."""
    from quadmesh.input.outline import domain_from_data, sample_boundary
    from quadmesh.input.triangulate import _interior_angles, _tangent_turn

    d = domain_from_data({"outer": {"circle": {"center": [0, 0], "radius": 5}},
                          "holes": [{"circle": {"center": [0, 0], "radius": 1.25}}]}, 0.5)
    bs = sample_boundary(d, 0.5)
    theta = _interior_angles(bs)[0]
    chord = theta - _tangent_turn(bs)
    assert np.allclose(theta, np.pi, atol=1e-12)
    loop = np.empty(bs.points.shape[0], dtype=np.int64)
    loop[bs.edges[:, 0]] = bs.loop                   # each point's loop
    assert (chord[loop == 0] < np.pi).all()
    # polygons: 90 degrees at the outer corners, 270 at a hole's, 180 between
    d = domain_from_data(SQUARE_HOLE, 0.125)
    bs = sample_boundary(d, 0.125)
    theta = np.degrees(_interior_angles(bs)[0])
    x, y = bs.points.T
    x, y = np.round(x, 9), np.round(y, 9)
    corner = (np.isin(x, [0, 1]) & np.isin(y, [0, 1])) \
        | (np.isin(x, [0.25, 0.75]) & np.isin(y, [0.25, 0.75]))
    hole = np.zeros(bs.points.shape[0], dtype=bool)
    hole[bs.edges[:, 0]] = bs.loop == 1
    assert np.allclose(theta[corner & ~hole], 90) and np.allclose(theta[corner & hole], 270)
    assert np.allclose(theta[~corner], 180)


def test_delaunay_without_points_matches_a_fresh_delaunay():
    """Taking points out of a Delaunay triangulation by re-triangulating their
    stars gives the Delaunay triangulation of the rest (random points, so no
    four are cocircular), neighbouring removed points included."""
    from quadmesh.input.triangulate import _delaunay, _delaunay_without

    rng = np.random.default_rng(7)
    pts = rng.uniform(0.0, 1.0, (400, 2))
    tri = _delaunay(pts)
    # away from the hull (a hull point's star is no closed hole)
    order = np.linalg.norm(pts - 0.5, axis=1).argsort()
    gone = np.zeros(400, dtype=bool)
    gone[order[:3]] = True              # the middle three: a chain of neighbours
    gone[rng.choice(order[3:200], 30, replace=False)] = True
    got = _delaunay_without(pts, tri, gone)
    keep = np.flatnonzero(~gone)
    want = keep[_delaunay(pts[keep])]

    def rows(t):
        t = np.sort(t, axis=1)                               # as vertex sets
        return set(map(tuple, t.tolist()))
    assert got is not None and not gone[got].any()
    assert rows(got) == rows(want) and got.shape == want.shape


def test_coarse_outline_hands_boundary_surplus_inwards():
    """The annulus's coarse triangulation leaves no arc point with four
    triangles (45 degree quads); the lattice's surplus goes to the interior."""
    from quadmesh.input.outline import domain_from_data
    from quadmesh.input.triangulate import triangulate

    d = domain_from_data({"outer": {"circle": {"center": [0, 0], "radius": 5}},
                          "holes": [{"circle": {"center": [0, 0], "radius": 1.25}}]}, 0.434)
    cm = triangulate(d, 0.434)
    k = np.bincount(cm.triangles.ravel(), minlength=cm.points.shape[0])
    assert k[:cm.boundary.points.shape[0]].max() <= 3


def test_corner_seeds_take_corners_at_the_angle_limits():
    """A parallelogram with 80 and 100 degree corners (100 = CORNER_MAX_ANGLE):
    its corner angles, computed from the coordinates, come out a few ulps off,
    and every corner still gets its seed, on every one of a range of lengths."""
    from quadmesh.input.outline import domain_from_data, sample_boundary
    from quadmesh.input.triangulate import _corner_seeds, _interior_angles, _lattice

    a = math.radians(80.0)
    off = 0.0
    for length in np.linspace(1.0, 2.0, 20):
        outer = [[0, 0], [length, 0], [length + math.cos(a), math.sin(a)],
                 [math.cos(a), math.sin(a)]]
        bs = sample_boundary(domain_from_data({"outer": outer}, 0.1), 0.1)
        theta = np.degrees(_interior_angles(bs)[0])
        corners = np.flatnonzero(np.abs(theta - 180) > 1)
        assert np.allclose(theta[corners], [80, 100, 80, 100])
        off = max(off, float(np.abs(theta[corners] - [80, 100, 80, 100]).max()))
        seeds, _, _, seeded = _corner_seeds(bs, _lattice(bs, 0.1)[1])
        assert seeds.shape == (4, 2) and sorted(seeded.tolist()) == corners.tolist()
    assert off > 0                      # the limit really is met only to rounding


# --------------------------------------------------------------------------
# corners: valence of the coarse triangulation, and what it costs the quads


def _rectangle_with_hole(width, spacing, hw, hh, fx, fy):
    """The rectangle ``width`` x 1 with a rectangular hole at least three coarse
    spacings from the outer edges (room for each corner to get its own
    triangles); ``hw``, ``hh`` (hole size), ``fx``, ``fy`` (its place) are
    fractions in [0, 1] of the room left, so every value is valid."""
    margin = 3 * spacing
    hw = 2 * spacing + hw * (width - 2 * margin - 2 * spacing)
    hh = 2 * spacing + hh * (1.0 - 2 * margin - 2 * spacing)
    x0 = margin + fx * (width - 2 * margin - hw)
    y0 = margin + fy * (1.0 - 2 * margin - hh)
    hole = [[x0, y0], [x0 + hw, y0], [x0 + hw, y0 + hh], [x0, y0 + hh]]
    return {"outer": [[0, 0], [width, 0], [width, 1], [0, 1]], "holes": [hole]}


@st.composite
def rectangles_with_holes(draw):
    """A rectangle of random aspect with a rectangular hole of random aspect,
    size and place (:func:`_rectangle_with_hole`), and the coarse spacing."""
    width = draw(st.floats(1.0, 2.5))
    spacing = draw(st.floats(0.07, 0.11))
    fractions = draw(st.tuples(*[st.floats(0.0, 1.0)] * 4))
    return _rectangle_with_hole(width, spacing, *fractions), spacing


def _corner_caps(domain, spacing):
    """The coarse triangulation's boundary vertex scores ``sin(A / d)`` (B,)
    for ``d`` triangles in an angle ``A``, and its interior valences (V - B,)."""
    from quadmesh.input.outline import domain_from_data
    from quadmesh.input.triangulate import _interior_angles, triangulate

    cm = triangulate(domain_from_data(domain, spacing), spacing)
    n_b = cm.boundary.points.shape[0]
    d = np.bincount(cm.triangles.ravel(), minlength=cm.points.shape[0])
    theta = _interior_angles(cm.boundary)[0]
    return np.sin(theta / d[:n_b]), d[n_b:]


#: A straight-edge point three spacings from a corner kept four triangles here
#: while repair flips had to keep 8 degrees (its one flip inwards made 7.9).
FOUR_ON_A_LINE = ({"outer": [[0, 0], [1.16027691103561, 0], [1.16027691103561, 1], [0, 1]],
                   "holes": [[[0.3822839241675544, 0.4221054040776687],
                              [0.7587604600525264, 0.4221054040776687],
                              [0.7587604600525264, 0.7448888854320752],
                              [0.3822839241675544, 0.7448888854320752]]]},
                  0.08031819835043962)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(rectangles_with_holes())
@example(FOUR_ON_A_LINE)
def test_rectangle_outlines_have_no_valence_defects(data):
    """In the blocks scheme a coarse vertex with ``d`` triangles in an angle ``A``
    caps the quads there at ``sin(A / d)``: no boundary vertex goes below
    sin 45 degrees (at most one triangle at a 90-degree corner, four on a
    straight edge, six at a hole's 270-degree corner) and no interior vertex
    has more than eight triangles.  (The sharper goal, sin 50 degrees and
    seven, is met on nearly all: see the next test.)"""
    score, valence = _corner_caps(*data)
    assert score.min() >= math.sin(math.radians(45)) - 1e-12
    assert valence.max() <= 8


def test_rectangle_outlines_nearly_all_meet_the_sin_50_cap():
    """On 300 seeded rectangles with holes, at least 99% keep every boundary
    vertex at sin 50 degrees or more (at most three triangles on a straight
    edge) and every interior vertex at seven triangles or fewer.

    Known misses (0.4% of 1000 draws): a straight-edge point near a corner
    keeps a fourth triangle when no chain of three flips can hand it inwards
    without a triangle below REPAIR_MIN_ANGLE, or a repair round is undone
    because the relaxed mesh keeps an angle below REPAIR_KEEP_ANGLE; and,
    rarely, an interior vertex keeps eight."""
    rng = np.random.default_rng(2024)
    met = 0
    for _ in range(300):
        width, spacing = rng.uniform(1.0, 2.5), rng.uniform(0.07, 0.11)
        domain = _rectangle_with_hole(width, spacing, *rng.uniform(0.0, 1.0, 4))
        score, valence = _corner_caps(domain, spacing)
        met += bool(score.min() >= math.sin(math.radians(50)) - 1e-12 and valence.max() <= 7)
    assert met >= 297


@pytest.mark.parametrize("size", [
    0.0125,                  # n = 8, coarse spacing 0.1: ~7.6k quads
    0.005625,                # n = 16, coarse spacing 0.09: ~38k quads
    # n = 8, coarse spacing 0.08: a corner's neighbour kept a fourth triangle
    # (0.704) while repair flips had to keep 8 degrees
    0.01,
])
def test_square_hole_quads_beat_the_corner_cap(size):
    """With one coarse triangle per corner and no straight boundary vertex with
    four, the default outline pipeline (blocks + multilevel smoothing) gets the
    square plate with a square hole above the old 0.707 = sin 45 cap."""
    from quadmesh.improve.multilevel import smooth_mesh

    case = case_from_data({"domain": SQUARE_HOLE, "size": size})
    topo, mesh = _mesh(case)
    mesh, _ = smooth_mesh(topo, mesh, case.scheme, case.smooth)
    # (smoothed: interior nodes have left their patches' straight lines)
    check_mesh(mesh, topo, holes=1, scheme=case.scheme, patch_areas=False)
    assert metrics(mesh.points, mesh.quads).scaled_jacobian.min() >= 0.75
