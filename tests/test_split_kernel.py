"""refine's n = 2 triangle kernel (mesher._fill_split) against the general path.

When every patch is a triangle at n = 2 (a converted mesh's default),
refine fills the outputs with one column copy per quad entry instead of the
general group fill; the mesh must be the general path's bit for bit: the
same node numbering, coordinates (to the last bit: the same arithmetic),
quads, patch array, sets and exact patches.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quadmesh import coarse_topology, load_case
from quadmesh.refinement import mesher

CASES = Path(__file__).resolve().parent.parent / "cases"
PROPERTY = settings(max_examples=80, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


def _both(topo, scheme="paper"):
    """(split kernel's mesh, general path's mesh) of ``topo``."""
    fast = mesher.refine(topo, scheme=scheme)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(mesher, "_split_triangles", lambda t: False)
        slow = mesher.refine(topo, scheme=scheme)
    return fast, slow


def assert_identical(fast, slow) -> None:
    for name in ("points", "quads", "patch"):
        a, b = getattr(fast, name), getattr(slow, name)
        assert a.dtype == b.dtype and a.shape == b.shape, name
        assert np.array_equal(a.view(np.uint8), b.view(np.uint8)), name   # every bit
    assert fast.boundary_sets.keys() == slow.boundary_sets.keys()
    for key in slow.boundary_sets:
        assert np.array_equal(fast.boundary_sets[key], slow.boundary_sets[key]), key
    assert fast.node_sets.keys() == slow.node_sets.keys()
    assert (fast.region is None) == (slow.region is None)
    if slow.region is not None:
        assert np.array_equal(fast.region, slow.region)
    ef, es = fast.exact, slow.exact
    assert (ef is None) == (es is None)
    if es is None:                               # curved sides: no exact patches
        return
    assert np.array_equal(ef.representatives, es.representatives)
    assert np.array_equal(ef.weights, es.weights) and np.array_equal(ef.rest, es.rest)
    assert np.array_equal(ef.triangles, es.triangles)


@st.composite
def triangle_meshes(draw):
    """A Delaunay triangulation of random points, scaled and moved, point
    ids shuffled (midpoints from either end), corners rotated, triangles in
    any order, some with a region each."""
    from scipy.spatial import Delaunay
    from quadmesh.input.convert import ImportedMesh
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    k = draw(st.integers(4, 150))
    pts = rng.random((k, 2)) * draw(st.floats(1e-3, 1e4)) + np.array(
        [draw(st.floats(-1e3, 1e3)), draw(st.floats(-1e3, 1e3))])
    tri = Delaunay(pts).simplices.astype(np.int64)
    a = pts[tri]
    cross = ((a[:, 1, 0] - a[:, 0, 0]) * (a[:, 2, 1] - a[:, 0, 1])
             - (a[:, 1, 1] - a[:, 0, 1]) * (a[:, 2, 0] - a[:, 0, 0]))
    tri[cross < 0] = tri[cross < 0][:, [0, 2, 1]]
    tri = tri[np.abs(cross) > 1e-9 * np.abs(cross).max()]
    tri = np.take_along_axis(tri, (np.arange(3) + rng.integers(0, 3, (tri.shape[0], 1))) % 3,
                             axis=1)[rng.permutation(tri.shape[0])]
    used = np.unique(tri)
    renumber = np.full(k, -1)
    renumber[used] = rng.permutation(used.size)
    points = np.empty((used.size, 2))
    points[renumber[used]] = pts[used]
    ids = np.arange(1, used.size + 1)
    regions = {}
    if draw(st.booleans()):
        regions = {"regions": ("left", "right"),
                   "triangle_region": (points[renumber[tri]][:, :, 0].mean(axis=1)
                                       > np.median(points[:, 0])).astype(np.int32)}
    return ImportedMesh(file="random.msh", name="random", point_ids=ids, point_xy=points,
                        triangles=ids[renumber[tri]], **regions)


@PROPERTY
@given(triangle_meshes())
def test_split_kernel_is_the_general_path_on_random_meshes(imported):
    from quadmesh.errors import QuadmeshError
    from quadmesh.topology.convert import mesh_topology
    try:
        topo = mesh_topology(imported.case())
    except QuadmeshError:                     # e.g. a sliver the topology refuses
        return
    assert mesher._split_triangles(topo)
    fast, slow = _both(topo)
    assert_identical(fast, slow)


FAN_CASES = [p for p in sorted(CASES.glob("*.yaml"))
             if all(e.kind == "fan" for e in load_case(p).entries)]


@pytest.mark.parametrize("path", FAN_CASES, ids=lambda p: p.stem)
def test_split_kernel_on_fan_cases(path):
    topo = coarse_topology(load_case(path).with_divisions(2))
    assert mesher._split_triangles(topo) == bool((topo.divisions == 2).all())
    fast, slow = _both(topo)
    assert_identical(fast, slow)


def test_split_kernel_only_for_triangles_at_two_divisions():
    ring = [p for p in sorted(CASES.glob("*.yaml"))
            if any(e.kind == "ring" for e in load_case(p).entries)][0]
    assert not mesher._split_triangles(coarse_topology(load_case(ring)))
    fan = FAN_CASES[0]
    assert not mesher._split_triangles(coarse_topology(load_case(fan).with_divisions(4)))
    topo = coarse_topology(load_case(fan).with_divisions(2))
    assert mesher._split_triangles(topo)
    # the blocks scheme meshes the same triangles otherwise
    blocks = mesher.refine(topo, scheme="blocks")
    assert blocks.n_quads == 3 * topo.n_patches and blocks.exact is None


# --------------------------------------------------------------------------- #
# the topology's edge sort: keys with direction and payload packed, or argsorted
# --------------------------------------------------------------------------- #

BAD = Path(__file__).resolve().parent / "bad_cases"


@PROPERTY
@given(triangle_meshes())
def test_packed_and_argsorted_edge_keys_give_one_topology(imported):
    from quadmesh.errors import QuadmeshError
    from quadmesh.topology import checks
    from quadmesh.topology.convert import mesh_topology
    try:
        packed = mesh_topology(imported.case())
    except QuadmeshError:
        return
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(checks, "PACKED_KEY_BITS", 0)
        sorted_ = mesh_topology(imported.case())
    for name in ("edges", "edge_divisions", "patch_edges", "patch_edge_forward",
                 "boundary_edges", "boundary_loop", "boundary_sides"):
        a, b = getattr(packed, name), getattr(sorted_, name)
        assert a.dtype == b.dtype and np.array_equal(a, b), name


@pytest.mark.parametrize("name", ["same-side-of-edge", "edge-in-three-patches"])
@pytest.mark.parametrize("bits", [64, 0])
def test_edge_errors_on_both_key_paths(name, bits):
    from quadmesh.errors import CaseError
    from quadmesh.topology import checks
    case = load_case(BAD / f"{name}.yaml")
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(checks, "PACKED_KEY_BITS", bits)
        with pytest.raises(CaseError) as info:
            coarse_topology(case)
    want = "same side of edge (1, 2)" if name == "same-side-of-edge" else "is used by 3 patches"
    assert want in str(info.value)


# --------------------------------------------------------------------------- #
# the .msh writer's curves: boundary sides grouped by the sets they are in
# --------------------------------------------------------------------------- #

@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 5))
def test_msh_curves_group_sides_by_their_sets(seed, n_sets):
    from types import SimpleNamespace
    from quadmesh.io.msh import _curves
    rng = np.random.default_rng(seed)
    pool = np.stack([rng.permutation(40)[:30], rng.integers(0, 4, 30)], axis=1)
    sets = {f"s{i}": pool[np.sort(rng.choice(30, rng.integers(1, 30), replace=False))]
            for i in range(n_sets)}
    tags = [10 + i for i in range(n_sets)]
    curves = _curves(SimpleNamespace(boundary_sets=sets), tags)
    # brute force: each side's sets, sides in order of first appearance
    seen, member = [], {}
    for i, sides in enumerate(sets.values()):
        for side in map(tuple, sides.tolist()):
            if side not in member:
                seen.append(side)
            member.setdefault(side, set()).add(tags[i])
    groups = {}
    for side in seen:
        groups.setdefault(frozenset(member[side]), []).append(side)
    want = [(sides, sorted(key)) for key, sides in groups.items()]
    got = [(list(map(tuple, sides.tolist())), sorted(t)) for sides, t in curves]
    assert got == want


# --------------------------------------------------------------------------- #
# the fused summary's convex-chunk branch: angle keys only at small sines
# --------------------------------------------------------------------------- #

@settings(max_examples=120, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 40), st.floats(0.0, 0.49),
       st.sampled_from([1e-3, 1.0, 1e4]))
def test_fused_summary_of_convex_quads_in_many_chunks(seed, chunk, jitter, scale):
    """Jittered grids (every quad convex, so every chunk takes the branch
    without masks): the summary is summary(metrics) -- the extreme angles
    found although most chunks make no angle keys."""
    from quadmesh.measure import quality as Q
    rng = np.random.default_rng(seed)
    k = int(rng.integers(3, 12))
    x, y = np.meshgrid(np.arange(k, dtype=float), np.arange(k, dtype=float))
    pts = np.stack([x.ravel(), y.ravel()], axis=1)
    pts += rng.uniform(-jitter, jitter, pts.shape) * rng.uniform(0, 1, (pts.shape[0], 1))
    pts = pts * scale + rng.uniform(-10, 10, 2)
    i, j = np.meshgrid(np.arange(k - 1), np.arange(k - 1))
    a = (j * k + i).ravel()
    quads = np.stack([a, a + 1, a + k + 1, a + k], axis=1)[rng.permutation(a.size)]
    quads = np.roll(quads, int(rng.integers(0, 4)), axis=1)     # any first corner
    ref = Q.summary(Q.metrics(pts, quads))
    got = Q.summary_of(pts, quads, chunk_size=chunk)
    for key, want in ref.items():
        if isinstance(want, float):
            assert abs(got[key] - want) <= 1e-12 * abs(want), (key, got[key], want)
        else:
            assert got[key] == want, key


# --------------------------------------------------------------------------- #
# short sides looked for only in triangles of small area
# --------------------------------------------------------------------------- #

@settings(max_examples=100, deadline=None)
@given(triangle_meshes(), st.floats(0.05, 40.0), st.integers(0, 2**16))
def test_short_sides_by_area_find_what_the_full_check_finds(imported, factor, pick):
    """One point moved to about ``factor`` times the tolerance from a
    neighbour: the shortcut reports the same side (or the same other error,
    or none) as the check of every side."""
    from dataclasses import replace as with_
    from quadmesh.errors import QuadmeshError
    from quadmesh.topology import checks
    from quadmesh.topology.convert import mesh_topology
    from quadmesh.topology.geometry import COINCIDENT
    xy = imported.point_xy.copy()
    tri = imported.triangles - 1
    t = tri[pick % tri.shape[0]]
    a, b = int(t[0]), int(t[1])
    size = max(float(np.ptp(xy[:, 0])), float(np.ptp(xy[:, 1])))
    direction = (xy[b] - xy[a]) / np.hypot(*(xy[b] - xy[a]))
    xy[b] = xy[a] + direction * factor * COINCIDENT * size
    moved = with_(imported, point_xy=xy)

    def outcome():
        try:
            mesh_topology(moved.case())
        except QuadmeshError as exc:
            return str(exc)
        return None

    fast = outcome()
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(checks, "SHORT_SIDES_BY_AREA", False)
        assert outcome() == fast


@settings(max_examples=40, deadline=None)
@given(st.integers(1, 3000), st.integers(0, 2**32 - 1))
def test_bounding_box_is_min_and_max(n, seed):
    """The blocked bounding box (the MSH writer's and the topology's extents)
    is exactly ``min`` and ``max`` over the points: no arithmetic, so equal bits."""
    from quadmesh.topology.geometry import bounding_box

    rng = np.random.default_rng(seed)
    xy = rng.normal(size=(n, 2)) * rng.uniform(1e-3, 1e3) + rng.uniform(-1e6, 1e6, 2)
    lo, hi = bounding_box(xy)
    assert np.array_equal(lo, xy.min(axis=0)) and np.array_equal(hi, xy.max(axis=0))
