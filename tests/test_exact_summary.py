"""The quality summary from refine's exact affine patches (quality.summary_of_mesh).

A straight-sided paper-scheme patch is an affine image of its template, so
its quads take three shapes up to rigid motion and the summary evaluates
three quads per patch.  It must give ``summary(metrics(points, quads))``:
every float to 1e-12 relative, the counts exactly; and any stage that moves
nodes (or a mesh refine did not lay out affinely) must fall back to the
fused pass and still agree.  Where the representatives would stand for
too few quads each (``Q.EXACT_MIN_WEIGHT``: at n = 2 every quad is one) the
fused pass runs instead; the tests of the exact path force it
(:func:`forced_exact`) so that it is checked at every size.
"""

from __future__ import annotations

import math
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quadmesh import case_from_data, coarse_topology, load_case, refine
from quadmesh.measure import quality as Q
from quadmesh.improve.highorder import elevate
from quadmesh.pipeline import pipeline
from quadmesh.improve.renumber import rcm

CASES = Path(__file__).resolve().parent.parent / "cases"
CASE_FILES = sorted(CASES.glob("*.yaml"))
FLOATS = ("scaled_jacobian_min", "scaled_jacobian_p01", "scaled_jacobian_mean",
          "min_angle", "max_angle", "max_aspect_ratio", "poor_threshold")
PROPERTY = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


@contextmanager
def forced_exact():
    """The exact path whenever refine made exact patches (any weight, and
    triangles split at n = 2 too)."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(Q, "EXACT_MIN_WEIGHT", 1)
        patch.setattr(Q, "SPLIT_TRIANGLES", False)
        yield


def assert_same(got: dict, mesh) -> None:
    ref = Q.summary(Q.metrics(mesh.points, mesh.quads))
    assert set(got) == set(ref)
    for key, want in ref.items():
        if key in FLOATS and want is not None:
            assert isinstance(got[key], float), key
            assert abs(got[key] - want) <= 1e-12 * abs(want) + 1e-300, (key, got[key], want)
        else:
            assert got[key] == want and type(got[key]) is type(want), (key, got[key], want)


def paper_mesh(case, divisions: int):
    topo = coarse_topology(case.with_divisions(divisions))
    return topo, refine(topo, scheme="paper")


@pytest.mark.parametrize("path", CASE_FILES, ids=lambda p: p.stem)
@pytest.mark.parametrize("scale", [1, 2])
def test_every_case_at_two_divisions(path, scale):
    case = load_case(path)
    topo, mesh = paper_mesh(case, case.divisions * scale)
    assert_same(Q.summary_of_mesh(mesh), mesh)
    with forced_exact():
        got = Q.summary_of_mesh(mesh)
        which = Q.summary_path(mesh)
    assert_same(got, mesh)
    if topo.curved is not None:
        assert mesh.exact is None and which == "fused"      # bent patches are not affine
    else:
        assert which in ("exact", "mixed")


@pytest.mark.parametrize("name", ["annulus-16", "square-hole-ring8", "unit-square",
                                  "square-duct"])
def test_lattice_cases_take_the_exact_path(name):
    case = load_case(CASES / f"{name}.yaml")
    _, mesh = paper_mesh(case, 2 * case.divisions)
    assert mesh.exact.representatives.size == 3 * mesh.coarse.n_patches
    assert int(mesh.exact.weights.sum()) == mesh.n_quads
    with forced_exact():
        assert Q.summary_path(mesh) == "exact"
        # and the pipeline's quality phase is the exact one
        res = pipeline(case, divisions=2 * case.divisions, smooth=False)
        assert Q.summary_path(res.mesh) == "exact"
    assert_same(res.quality, res.mesh)


def test_few_quads_per_representative_take_the_fused_pass():
    """At n = 2 a triangle's three quads are its three representatives: the
    exact path would evaluate every quad with the slower reference kernel,
    so the split path runs (or, without it, the fused pass), and agrees
    with the exact path."""
    data = {"divisions": 2, "points": _star([0.1, -0.3, 0.5, 0.0, 0.2], [1, 2, 1.5, 1, 2.5],
                                            (0.5, -1.0)),
            "fans": [{"n1": [1, 2, 3, 4, 5], "n2": [2, 3, 4, 5, 1], "n3": [6] * 5}]}
    mesh = refine(coarse_topology(case_from_data(data)), scheme="paper")
    assert mesh.exact.representatives.size == mesh.n_quads
    assert Q.summary_path(mesh) == "split"
    assert_same(Q.summary_of_mesh(mesh), mesh)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(Q, "SPLIT_TRIANGLES", False)
        assert Q.summary_path(mesh) == "fused"
        assert_same(Q.summary_of_mesh(mesh), mesh)
    with forced_exact():
        assert Q.summary_path(mesh) == "exact"
        assert_same(Q.summary_of_mesh(mesh), mesh)
    # four quads per representative (n = 4): still the fused pass; 16 (n = 8): exact
    for n, which in ((4, "fused"), (8, "exact")):
        mesh = refine(coarse_topology(case_from_data({**data, "divisions": n})), scheme="paper")
        assert Q.summary_path(mesh) == which
        assert_same(Q.summary_of_mesh(mesh), mesh)


def test_the_exact_path_reads_only_the_representatives():
    """Spoiling a non-representative quad's node (in place, which no stage
    does) is invisible to the exact path: proof that it ran, and that it is
    O(patches)."""
    case = load_case(CASES / "square-hole-ring8.yaml")
    _, mesh = paper_mesh(case, 16)
    before = Q.summary_of_mesh(mesh)
    reps = mesh.exact.representatives
    others = np.setdiff1d(np.unique(mesh.quads), np.unique(mesh.quads[reps]))
    mesh.points[others[0]] += 1e-3
    assert Q.summary_of_mesh(mesh) == before
    assert Q.summary_of(mesh.points, mesh.quads) != before


def _star(rng_angles, radii, centre):
    k = len(radii)
    ang = [2 * math.pi * (i + 0.2 * u) / k for i, u in enumerate(rng_angles)]
    pts = {i + 1: [centre[0] + r * math.cos(a), centre[1] + r * math.sin(a)]
           for i, (a, r) in enumerate(zip(ang, radii))}
    pts[k + 1] = list(centre)
    return pts


@st.composite
def star_case(draw):
    k = draw(st.integers(3, 7))
    jitter = draw(st.lists(st.floats(-1, 1), min_size=k, max_size=k))
    radii = draw(st.lists(st.floats(0.3, 3.0), min_size=k, max_size=k))
    centre = (draw(st.floats(-5, 5)), draw(st.floats(-5, 5)))
    n = 2 * draw(st.integers(1, 6))
    pts = _star(jitter, radii, centre)
    n1, n2, c = list(range(1, k + 1)), [(i + 1) % k + 1 for i in range(k)], [k + 1] * k
    kind = draw(st.sampled_from(["fan", "derived", "given", "perturbed"]))
    if kind == "fan":
        return {"divisions": n, "points": pts, "fans": [{"n1": n1, "n2": n2, "n3": c}]}, kind
    layers = 2 * draw(st.integers(1, n // 2 - 1)) if n > 2 else 2
    if layers >= n:
        return {"divisions": n, "points": pts, "fans": [{"n1": n1, "n2": n2, "n3": c}]}, "fan"
    cut = [k + 2 + i for i in range(k)]
    ring = {"n1": n1, "n2": n2, "n3": c, "N1": n1, "N2": n2, "N3": cut,
            "N4": [cut[(i + 1) % k] for i in range(k)], "layers": layers}
    if kind != "derived":
        f = layers / n
        cx, cy = centre
        for i in range(k):
            x, y = pts[i + 1]
            pts[cut[i]] = [x + (cx - x) * f, y + (cy - y) * f]
        if kind == "perturbed":
            pts[cut[0]] = [pts[cut[0]][0] + 1e-3 * radii[0], pts[cut[0]][1]]
    return {"divisions": n, "points": pts, "rings": [ring]}, kind


@PROPERTY
@given(star_case())
def test_random_fans_and_rings(data_kind):
    data, kind = data_kind
    topo = coarse_topology(case_from_data(data))
    mesh = refine(topo, scheme="paper")
    assert_same(Q.summary_of_mesh(mesh), mesh)
    with forced_exact():
        assert_same(Q.summary_of_mesh(mesh), mesh)
        which = Q.summary_path(mesh)
    if kind in ("fan", "derived"):
        assert which == "exact"
    if kind == "fan":
        assert (Q.summary_path(mesh) == "split") == (data["divisions"] == 2)
    elif kind == "perturbed":
        assert which == "mixed"          # the two patches at the moved vertex


def test_later_stages_fall_back_and_agree():
    case = load_case(CASES / "square-hole-ring8.yaml").with_divisions(8)
    topo = coarse_topology(case)
    mesh = refine(topo, scheme="paper")
    assert Q.summary_path(mesh) == "exact"
    for moved in (elevate(mesh), elevate(mesh, quad9=True), rcm(mesh)[0]):
        assert Q.summary_path(moved) == "fused"
        assert_same(Q.summary_of_mesh(moved), moved)
    smoothed = pipeline(case, smooth=True).mesh
    assert smoothed.points is not mesh.points
    assert Q.summary_path(smoothed) == "fused"
    assert_same(Q.summary_of_mesh(smoothed), smoothed)
    blocks = refine(topo, scheme="blocks")
    assert blocks.exact is None and Q.summary_path(blocks) == "fused"
    assert_same(Q.summary_of_mesh(blocks), blocks)


@pytest.mark.parametrize("scheme", ["paper", "blocks"])
def test_layered_and_bent_meshes_fall_back(scheme):
    res = pipeline(CASES / "outline-quarter-plate-layers.yaml", scheme=scheme)
    assert Q.summary_path(res.mesh) == "fused"
    assert_same(res.quality, res.mesh)
    topo = coarse_topology(load_case(CASES / "outline-annulus.yaml"))
    bent = refine(topo, scheme=scheme)
    assert bent.exact is None and Q.summary_path(bent) == "fused"
    assert_same(Q.summary_of_mesh(bent), bent)


def test_a_freed_points_array_invalidates():
    import dataclasses
    case = load_case(CASES / "unit-square.yaml")
    _, mesh = paper_mesh(case, 8)
    copy = dataclasses.replace(mesh, points=mesh.points.copy())
    assert copy.exact is mesh.exact and Q.summary_path(copy) == "fused"
    del mesh
    assert copy.exact.points_ref() is None
    assert Q.summary_path(copy) == "fused"
    assert_same(Q.summary_of_mesh(copy), copy)


# --------------------------------------------------------------------------- #
# the split path: triangles split at n = 2 (converted meshes)
# --------------------------------------------------------------------------- #

def _imported_mesh(points, triangles, quads=None):
    from quadmesh.input.convert import ImportedMesh
    ids = np.arange(1, points.shape[0] + 1)
    extra = {} if quads is None else {"quads": ids[quads]}
    return ImportedMesh(file="random.msh", name="random", point_ids=ids, point_xy=points,
                        triangles=ids[triangles], **extra)


def _converted(imported, divisions=2, scheme="paper"):
    from quadmesh.topology.convert import mesh_topology
    return refine(mesh_topology(imported.case(divisions)), scheme=scheme)


@st.composite
def triangle_mesh(draw):
    """A Delaunay triangulation of random points (some nearly collinear:
    slivers), counter-clockwise, scaled and moved, its corners rotated and its
    point ids shuffled (so midpoints run from either end)."""
    from scipy.spatial import Delaunay
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    k = draw(st.integers(4, 120))
    pts = rng.random((k, 2))
    if draw(st.booleans()):
        pts[:, 1] *= draw(st.sampled_from([1e-3, 1e-6, 1.0]))     # flat: slivers
    pts = pts * draw(st.floats(1e-3, 1e4)) + np.array([draw(st.floats(-1e3, 1e3)),
                                                       draw(st.floats(-1e3, 1e3))])
    pts = pts[rng.permutation(k)]
    tri = Delaunay(pts).simplices.astype(np.int64)
    a = pts[tri]
    cross = ((a[:, 1, 0] - a[:, 0, 0]) * (a[:, 2, 1] - a[:, 0, 1])
             - (a[:, 1, 1] - a[:, 0, 1]) * (a[:, 2, 0] - a[:, 0, 0]))
    tri[cross < 0] = tri[cross < 0][:, [0, 2, 1]]
    tri = np.take_along_axis(tri, (np.arange(3) + rng.integers(0, 3, (tri.shape[0], 1))) % 3,
                             axis=1)
    keep = np.abs(cross) > 1e-9 * np.abs(cross).max()   # the converter refuses zero areas
    used = np.unique(tri[keep])
    renumber = np.full(k, -1)
    renumber[used] = np.arange(used.size)
    return pts[used], renumber[tri[keep]][rng.permutation(int(keep.sum()))]


@PROPERTY
@given(triangle_mesh())
def test_split_path_on_random_triangle_meshes(points_triangles):
    from quadmesh.errors import QuadmeshError
    from quadmesh.refinement.mesher import split_nodes, split_quads
    points, triangles = points_triangles
    try:
        mesh = _converted(_imported_mesh(points, triangles))
    except QuadmeshError:               # e.g. a sliver the converter refuses
        return
    assert Q.summary_path(mesh) == "split"
    got = Q.summary_of_mesh(mesh)
    assert_same(got, mesh)
    # the recomputed nodes are the mesh's (refine's arithmetic, to the last bit
    # on one machine; a margin of an ulp or so of the domain's size here)
    nodes = split_nodes(Q._as_complex(mesh.points), mesh.exact.triangles)
    p = mesh.exact.triangles.shape[0]
    placed = Q._as_complex(mesh.points)[mesh.quads].reshape(p, 3, 4)
    again = nodes[split_quads()].transpose(2, 0, 1)
    scale = float(np.abs(mesh.points).max())
    assert np.abs(placed - again).max() <= 1e-15 * scale
    # small chunks: several loads and a short last one; the same summary
    assert_same(Q.summary_of_mesh(mesh, chunk_size=7), mesh)
    with forced_exact():
        assert Q.summary_path(mesh) == "exact"
        assert_same(Q.summary_of_mesh(mesh), mesh)


def _spread_grid(k=9):
    x, y = np.meshgrid(np.linspace(0, 2, k), np.linspace(0, 1, k))
    pts = np.column_stack([x.ravel() + 0.03 * np.sin(7 * y.ravel()), y.ravel()])
    from scipy.spatial import Delaunay
    tri = Delaunay(pts).simplices.astype(np.int64)
    a = pts[tri]
    cross = ((a[:, 1, 0] - a[:, 0, 0]) * (a[:, 2, 1] - a[:, 0, 1])
             - (a[:, 1, 1] - a[:, 0, 1]) * (a[:, 2, 0] - a[:, 0, 0]))
    tri[cross < 0] = tri[cross < 0][:, [0, 2, 1]]
    return pts, tri


def test_split_path_needs_every_patch_a_triangle_at_two_divisions():
    pts, tri = _spread_grid()
    imported = _imported_mesh(pts, tri)
    assert Q.summary_path(_converted(imported)) == "split"
    for n, scheme in ((4, "paper"), (2, "blocks")):
        mesh = _converted(imported, n, scheme)
        assert Q.summary_path(mesh) != "split"
        assert_same(Q.summary_of_mesh(mesh), mesh)
    # a mixed triangle/quad mesh: the quads are grids, not split triangles
    k = 4
    x, y = np.meshgrid(np.arange(k, dtype=float), np.arange(k, dtype=float) * 0.7)
    grid = np.column_stack([x.ravel() + 0.1 * y.ravel() ** 2, y.ravel()])
    cells = [(i + k * j, i + 1 + k * j, i + 1 + k * (j + 1), i + k * (j + 1))
             for j in range(k - 1) for i in range(k - 1)]
    quads = np.array(cells[:3])
    tris = np.array([t for a, b, c, d in cells[3:] for t in ((a, b, c), (a, c, d))])
    mesh = _converted(_imported_mesh(grid, tris, quads=quads))
    assert mesh.n_quads == 4 * 3 + 3 * tris.shape[0]
    assert mesh.exact.triangles is None and Q.summary_path(mesh) != "split"
    assert_same(Q.summary_of_mesh(mesh), mesh)


def test_split_path_falls_back_after_later_stages():
    pts, tri = _spread_grid()
    mesh = _converted(_imported_mesh(pts, tri))
    assert Q.summary_path(mesh) == "split"
    for moved in (elevate(mesh), rcm(mesh)[0]):
        assert Q.summary_path(moved) == "fused"
        assert_same(Q.summary_of_mesh(moved), moved)


def test_split_path_on_a_converted_gmsh_mesh():
    path = CASES / "plate-gmsh.msh"          # Gmsh's triangles of a plate with a hole
    res = pipeline(path, convert=True)
    assert Q.summary_path(res.mesh) == "split"
    assert_same(res.quality, res.mesh)
    smoothed = pipeline(path, convert=True, smooth=True)
    assert Q.summary_path(smoothed.mesh) == "fused"
    assert_same(smoothed.quality, smoothed.mesh)
    renumbered = pipeline(path, convert=True, renumber="rcm")
    assert Q.summary_path(renumbered.mesh) == "fused"
    assert_same(renumbered.quality, renumbered.mesh)
