"""From coarse topology to mesh arrays.

Global node numbering (documented, stable):

1. the coarse vertices (patch corners), by increasing point id;
2. the interior nodes of each unique coarse edge, edges sorted by their
   (low id, high id) pair, each edge's nodes running from its low id to its high;
3. patch by patch in case order, the patch's own nodes as one block: for the
   paper's scheme its interior lattice nodes (row-major from the base), then
   the centroids of its six-node triangles (in quad order); for
   ``scheme="blocks"`` its interior nodes in block-template order
   (:mod:`quadmesh.blocks`: block vertices, block-edge nodes, then each
   block's inner nodes row-major).  A quad patch (shape ``(n, 0)``, a mesh
   file's quadrilateral) is the blocks scheme's ``n x n`` grid in both
   schemes: its inner nodes row-major from ``N1 N2``.

Quads are numbered patch by patch in case order, each patch in template order
(paper: band by band from the base, three quads per six-node triangle; blocks:
block by block, row-major).

Conformity comes from this numbering alone: a node on a shared edge gets the
same number from both patches.  Nodes are never merged by coordinates, so two
ids at the same place (crack faces) stay two nodes.
"""

from __future__ import annotations

import os
import weakref
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from . import blocks, lattice
from ..input.model import SCHEMES as _SCHEMES
from ..errors import CaseError
from ..mesh import ExactPatches, QuadMesh, signed_areas
from .sets import mesh_sets
from ..topology.coarse import Topology

#: Array entries of temporaries per chunk of patches (~100 MB of them).
CHUNK_ENTRIES = 1 << 23

#: Groups with at least this many own nodes place them in a second thread.
PARALLEL_NODES = 1 << 18

#: Patches with at most this many quad entries connect column by column,
#: this many patches at a time (see :func:`_connect`).
SMALL_PATCH_ENTRIES = 64
SMALL_PATCH_CHUNK = 1 << 14

#: Refinement schemes: the paper's six-node-triangle split (the default of
#: explicit cases) and structured blocks (:mod:`quadmesh.blocks`, the default
#: of outline input).  Same boundary divisions.
SCHEMES = _SCHEMES


@dataclass(frozen=True)
class Counts:
    """Sizes a topology will produce, from the closed-form formulas."""

    nodes: int
    quads: int
    vertices: int
    edge_nodes: int
    interior_nodes: int
    centroids: int


def patch_counts(topo: Topology, scheme: str | None = None):
    """Closed-form (interior nodes, centroids, quads) of every patch, each (P,) int64.

    ``centroids`` counts the paper's six-node-triangle centroids (numbered
    after all interior lattice nodes); the blocks scheme has none.
    """
    n, L = topo.divisions, topo.layers
    if n.size and (n == n[0]).all() and (L == L[0]).all():
        # one shape (the usual case): read-only broadcasts, not P-long arrays
        one = _shape_counts(_checked_scheme(scheme, topo), n[:1], L[:1])
        return tuple(np.broadcast_to(a, n.shape) for a in one)
    return _shape_counts(_checked_scheme(scheme, topo), n, L)


def _shape_counts(scheme: str, n: np.ndarray, L: np.ndarray):
    if scheme == "paper":
        six = lattice.six_node_count(n, L)
        interior, quads = lattice.interior_node_count(n, L), 3 * six
        quad = L == 0
        if quad.any():                 # quad patches: the n x n grid of either scheme
            six = np.where(quad, 0, six)
            interior = np.where(quad, (n - 1) ** 2, interior)
            quads = np.where(quad, n * n, quads)
        return interior, six, quads
    return (blocks.interior_node_count(n, L), np.zeros_like(n),
            blocks.quad_count(n, L))


def counts(topo: Topology, scheme: str | None = None) -> Counts:
    """Closed-form node and quad counts of the mesh of ``topo``."""
    # (one count broadcast to every patch or edge: its sum is a product)
    total = lambda a: int(a[0]) * a.size if a.size and a.strides == (0,) else int(a.sum())  # noqa: E731
    interior, centroids, quads = (total(a) for a in patch_counts(topo, scheme))
    edge_nodes = total(topo.edge_divisions) - topo.edge_divisions.size
    v = int(topo.vertex_ids.size)
    return Counts(nodes=v + edge_nodes + interior + centroids,
                  quads=quads, vertices=v, edge_nodes=edge_nodes,
                  interior_nodes=interior, centroids=centroids)


def scheme_kernel(scheme: str):
    """``kernel(n, L)`` of ``scheme``: :func:`quadmesh.lattice.kernel` or
    :func:`quadmesh.blocks.kernel`, and the blocks grid for a quad patch
    (``L = 0``) in both."""
    if scheme == "blocks":
        return blocks.kernel
    return _paper_kernel


def scheme_template(scheme: str):
    """``template(n, L)`` of ``scheme``, as :func:`scheme_kernel` picks kernels."""
    if scheme == "blocks":
        return blocks.template
    return _paper_template


def _paper_kernel(n: int, layers: int):
    return blocks.kernel(n, 0) if layers == 0 else lattice.kernel(n, layers)


def _paper_template(n: int, layers: int):
    return blocks.template(n, 0) if layers == 0 else lattice.template(n, layers)


def _checked_scheme(scheme: str | None, topo: Topology) -> str:
    """``scheme``, or the case's (``Case.scheme``) when None; checked."""
    if scheme is None:
        scheme = topo.case.scheme
    if scheme not in SCHEMES:
        raise CaseError(f"unknown scheme {scheme!r}; use one of {', '.join(SCHEMES)}")
    return scheme


def refine(topo: Topology, *, max_quads: int | None = None,
           scheme: str | None = None) -> QuadMesh:
    """The all-quad mesh of a validated topology (see the module docstring).

    ``scheme`` defaults to the case's (:attr:`quadmesh.case.Case.scheme`).
    """
    scheme = _checked_scheme(scheme, topo)
    size = counts(topo, scheme)
    if max_quads is not None and size.quads > max_quads:
        raise CaseError(f"the mesh would have {size.quads:,} quads, more than "
                        f"--max-quads {max_quads:,}; lower the divisions or raise "
                        f"the limit", file=topo.case.file, key="divisions")
    index = np.int32 if size.nodes < 2**31 - 1 else np.int64
    n, L = topo.divisions, topo.layers
    n_v = topo.vertex_ids.size

    interior, centroids, patch_quads = patch_counts(topo, scheme)
    kernel = scheme_kernel(scheme)
    quad_dtype = np.int32 if size.quads < 2**31 else np.int64
    # every patch one six-node triangle (a converted mesh at n = 2)?
    split = scheme == "paper" and _split_triangles(topo)
    if split:
        quad_start = np.arange(0, size.quads, 3, dtype=quad_dtype)
    else:
        # node and quad numbers in the outputs' index dtype (int32 up to 2^31):
        # these tables are alive, next to the topology, while the outputs fill
        edge_start = _exclusive_cumsum(topo.edge_divisions - 1, n_v, index)
        block_start = _exclusive_cumsum(interior + centroids, n_v + size.edge_nodes, index)
        quad_start = _exclusive_cumsum(patch_quads, dtype=quad_dtype)

    points = np.empty((size.nodes, 2), dtype=np.float64)
    points[:n_v] = topo.vertex_xy
    quads = np.empty((size.quads, 4), dtype=index)
    patch = np.empty(size.quads, dtype=np.int32)
    if split:
        _fill_split(topo, points, quads, patch)
    else:
        _edge_nodes(topo, edge_start, points)

    for n_s, l_s, members in [] if split else _shape_groups(n, L):  # one pass per shape
        kern = kernel(n_s, l_s)
        # consecutive patches write straight into the outputs: only their
        # boundary tables are temporaries; others assemble first, then scatter
        together = int(members[-1]) - int(members[0]) + 1 == members.size
        # (8: the corners' coordinates the nodes are placed from, float64)
        temporary = kern.n_boundary + 8 + (0 if together else 4 * kern.block_quads.size)
        per_chunk = max(1, CHUNK_ENTRIES // temporary)
        for lo in range(0, members.size, per_chunk):
            group = members[lo:lo + per_chunk]
            _fill_group(topo, kern, group, edge_start, block_start, quad_start,
                        points, quads, patch)
    curved = None
    if topo.curved is not None:
        from .curved import bend, mesh_curved_sides
        bend(topo, points, quads, patch, quad_start, scheme_template(scheme))
        curved = mesh_curved_sides(topo)
    sets = mesh_sets(topo, quad_start, patch, kernel)
    mesh = QuadMesh(points=points, quads=quads, patch=patch, name=topo.case.name,
                    coarse=topo,
                    boundary_sets=sets.boundary_sets, boundary_kinds=sets.boundary_kinds,
                    node_sets=sets.node_sets, region=sets.region,
                    region_names=sets.region_names, curved=curved,
                    exact=(_exact_patches(topo, quad_start, patch_quads, points, quads)
                           if scheme == "paper" and topo.curved is None else None))
    _check_positive(topo, mesh)
    return mesh


#: A patch is taken as affine when its top side differs from the template's
#: image by at most this, relative to its size: the bilinear map's departure
#: from affine then changes each quad's metrics by about as much, far below
#: the summary's 1e-12.
_AFFINE_TOL = 1e-14


def _exact_patches(topo: Topology, quad_start: np.ndarray, patch_quads: np.ndarray,
                   points: np.ndarray, quads: np.ndarray) -> ExactPatches:
    """The paper-scheme patches that are affine images of their template.

    A patch's nodes are the bilinear map of corners ``N1, N2, N4, N3``
    (:func:`quadmesh.lattice.bilinear_weights`); it is affine exactly when
    ``N4 - N3 = (N2 - N1) (n - L) / n`` (a triangle: ``N3 = N4``, ``L = n``).
    Derived cut vertices satisfy it to rounding; given ones are tested.
    Only straight-sided meshes come here (bent patches are not affine).
    """
    all_triangles = bool((topo.layers == topo.divisions).all())
    if all_triangles:
        # only triangles (a converted mesh, fans): each is affine, N3 = N4
        # and L = n make the gap below exactly 0 -- no (P, 4, 2) gather
        exact = patch_quads > 0
    else:
        xy = topo.vertex_xy[topo.corners].astype(np.float64)       # (P, 4, 2)
        n = topo.divisions.astype(np.float64)
        L = topo.layers.astype(np.float64)
        base = xy[:, 1] - xy[:, 0]
        gap = (xy[:, 2] - xy[:, 3]) - base * ((n - L) / n)[:, None]
        size = np.maximum(np.abs(base).max(axis=1), np.abs(xy[:, 3] - xy[:, 0]).max(axis=1))
        exact = np.abs(gap).max(axis=1) <= _AFFINE_TOL * size
        del xy, base, gap, size
        exact &= patch_quads > 0
        exact &= L > 0                  # a quad patch is a grid, not the paper's split
    n = topo.divisions
    if all_triangles and n.size and (int(n[0]) == 2 if n.strides == (0,) else bool((n == 2).all())):
        # every patch a triangle split at n = 2: its quads are determined by
        # its corners alone (split_nodes), quads 3 p .. 3 p + 2; its apex is
        # N4 = N3 (the centroid is placed from N3, the last quad reads N4)
        if np.array_equal(topo.corners[:, 2], topo.corners[:, 3]):
            triangles = topo.corners[:, :3]
            # each quad its own representative, of weight 1 (no gathers)
            m = 3 * triangles.shape[0]
            return ExactPatches(representatives=np.arange(m, dtype=np.int64),
                                weights=np.broadcast_to(np.int64(1), (m,)),
                                rest=np.zeros((0, 2), dtype=np.int64),
                                points_ref=weakref.ref(points), quads_ref=weakref.ref(quads),
                                triangles=triangles)
    ids = np.flatnonzero(exact)
    start = quad_start.astype(np.int64)
    stop = start + patch_quads.astype(np.int64)
    reps = (start[ids][:, None] + np.arange(3)).ravel()
    if patch_quads.strides == (0,):             # one shape: one weight, broadcast
        weights = np.broadcast_to(np.int64(patch_quads[0] // 3) if patch_quads.size
                                  else np.int64(0), reps.shape)
    else:
        weights = np.repeat(patch_quads[ids].astype(np.int64) // 3, 3)
    # uncovered quads as ranges (consecutive non-exact patches merged)
    other = np.flatnonzero(~exact)
    if other.size:
        breaks = np.flatnonzero(np.diff(other) != 1) + 1
        first = np.concatenate([[0], breaks])
        last = np.concatenate([breaks, [other.size]]) - 1
        rest = np.stack([start[other[first]], stop[other[last]]], axis=1)
    else:
        rest = np.zeros((0, 2), dtype=np.int64)
    return ExactPatches(representatives=reps, weights=weights, rest=rest,
                        points_ref=weakref.ref(points), quads_ref=weakref.ref(quads))


@lru_cache(maxsize=1)
def split_quads() -> np.ndarray:
    """(3, 4) int64: the three quads of a triangle split at ``n = 2``, in
    refine's quad and node order, as rows of :func:`split_nodes`'s nodes
    (read from the lattice kernel that connects them)."""
    kern = lattice.kernel(2, 2)
    assert kern.n_own == 1 and kern.n_boundary == 7
    # kernel columns: corners N1, N2, N4, N3 (= N4), then the nodes inside
    # sides N1 N2, N2 N4 and N3 N1; the one own node is the centroid
    role_of_column = np.array([0, 1, 2, 2, 3, 4, 5])
    roles = np.full(kern.block_quads.size, 6, dtype=np.int64)
    roles[kern.boundary_slots] = role_of_column[kern.boundary_columns]
    roles = roles.reshape(kern.block_quads.shape)
    roles.flags.writeable = False
    return roles


def split_nodes(z: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """The seven nodes of each triangle split at ``n = 2``, with refine's
    arithmetic, so they equal the mesh's points bit for bit.

    z : (V,) complex128, the coarse vertices as ``x + iy`` (the mesh's first
    points, as refine numbers them); triangles : (k, 3) int, their ids of
    the corners ``N1, N2, N3``.  Returns (7, k) complex128: the corners, the
    midpoints of ``N1 N2``, ``N2 N3``, ``N3 N1`` and the centroid.  A
    midpoint is :func:`_edge_nodes`'s ``a + (b - a) * 0.5`` per coordinate
    from the lower id ``a``; the centroid :func:`lattice._place_rows`'s
    ``(N1 + N2 + N3) * (1 / 3)`` in complex arithmetic.
    """
    k = triangles.shape[0]
    ids = np.ascontiguousarray(triangles.T, dtype=np.intp)
    out = np.empty((7, k), dtype=np.complex128)
    for j in range(3):
        np.take(z, ids[j], out=out[j])
    np.add(out[0], out[1], out=out[6])
    np.add(out[6], out[2], out=out[6])
    np.multiply(out[6], 1.0 / 3.0, out=out[6])
    real = out.view(np.float64)                  # (7, 2k): x, y interleaved
    for m, (i, j) in enumerate(((0, 1), (1, 2), (2, 0))):
        first = ids[i] < ids[j]
        lo = np.where(first, out[i], out[j]).view(np.float64)
        mid = real[3 + m]
        np.subtract(np.where(first, out[j], out[i]).view(np.float64), lo, out=mid)
        np.multiply(mid, 0.5, out=mid)
        np.add(mid, lo, out=mid)
    return out


#: Patches per chunk of :func:`_fill_split` (its tables stay in cache).
SPLIT_CHUNK = 1 << 14


def _split_triangles(topo: Topology) -> bool:
    """Whether every patch of ``topo`` is a triangle at ``n = 2`` (its
    corners ``n1, n2, n3, n3``): one six-node triangle, split into 3 quads."""
    n, L = topo.divisions, topo.layers
    if not n.size:
        return False
    if n.strides == (0,) and L.strides == (0,):        # one shape (broadcasts)
        if not (int(n[0]) == 2 and int(L[0]) == 2):
            return False
    elif not ((n == 2).all() and (L == 2).all()):
        return False
    return bool(np.array_equal(topo.corners[:, 2], topo.corners[:, 3]))


def _fill_split(topo: Topology, points: np.ndarray, quads: np.ndarray,
                patch: np.ndarray) -> None:
    """:func:`refine`'s nodes and quads when every patch is a triangle at
    ``n = 2`` (:func:`_split_triangles`), straight into the outputs.

    The same numbers and the same arithmetic as the general path (the
    tests compare them bit for bit): edge ``e``'s midpoint is node
    ``V + e``, ``a + (b - a) * 0.5`` per coordinate from its low id ``a``
    (:func:`_edge_nodes` at ``d = 2``); patch ``p``'s centroid is node
    ``V + E + p``, ``(N1 + N2 + N3) * (1 / 3)`` in complex arithmetic
    (:func:`quadmesh.refinement.lattice._place_rows`); its quads are
    ``3 p .. 3 p + 2``, :func:`split_quads`'s rows of the corners, the
    midpoints of sides ``N1 N2``, ``N2 N3``, ``N3 N1`` and the centroid.
    Each quad entry is one column copy a chunk of patches at a time: no
    boundary table and no scatter.
    """
    n_v, n_e, n_p = topo.vertex_ids.size, topo.edges.shape[0], topo.corners.shape[0]
    z = points[:n_v].view(np.complex128).ravel()            # the corners, x + iy
    # edge midpoints, from the low id, one (2 k,) real pass per operation
    mids = points[n_v:n_v + n_e].reshape(-1)
    edges = topo.edges
    for lo in range(0, n_e, 4 * SPLIT_CHUNK):
        ends = edges[lo:lo + 4 * SPLIT_CHUNK]
        a = z.take(ends[:, 0]).view(np.float64)
        out = mids[2 * lo:2 * (lo + ends.shape[0])]
        np.subtract(z.take(ends[:, 1]).view(np.float64), a, out=out)
        np.multiply(out, 0.5, out=out)
        np.add(out, a, out=out)
    # centroids, and the quads as 12 columns of each patch's 7 nodes
    centroids = points[n_v + n_e:n_v + n_e + n_p].view(np.complex128).ravel()
    roles = split_quads().ravel().tolist()
    flat = quads.reshape(n_p, 12)
    corners, sides = topo.corners, topo.patch_edges
    index = quads.dtype
    first_own = n_v + n_e
    for lo in range(0, n_p, SPLIT_CHUNK):
        hi = min(n_p, lo + SPLIT_CHUNK)
        c = corners[lo:hi]
        np.add(z.take(c[:, 0]), z.take(c[:, 1]), out=centroids[lo:hi])
        centroids[lo:hi] += z.take(c[:, 3])
        np.multiply(centroids[lo:hi], 1.0 / 3.0, out=centroids[lo:hi])
        s = sides[lo:hi]
        nodes = (c[:, 0], c[:, 1], c[:, 2], s[:, 0] + index.type(n_v),
                 s[:, 1] + index.type(n_v), s[:, 3] + index.type(n_v),
                 np.arange(first_own + lo, first_own + hi, dtype=index))
        d = flat[lo:hi]
        for e, r in enumerate(roles):
            d[:, e] = nodes[r]
    patch.reshape(n_p, 3)[:] = np.arange(n_p, dtype=patch.dtype)[:, None]


def _shape_groups(n: np.ndarray, L: np.ndarray):
    """Yield ``(n, L, patch indices)`` for each distinct patch shape."""
    key = n * (int(n.max()) + 1) + L
    if (key == key[0]).all():                 # the usual case: one shape
        yield int(n[0]), int(L[0]), np.arange(key.size)
        return
    order = np.argsort(key, kind="stable")
    bounds = np.flatnonzero(np.diff(key[order])) + 1
    for members in np.split(order, bounds):   # a handful of shapes
        yield int(n[members[0]]), int(L[members[0]]), members


def _exclusive_cumsum(values: np.ndarray, start: int = 0, dtype=np.int64) -> np.ndarray:
    """``start`` plus the sums of the values before each, as ``dtype`` (the sums must fit)."""
    out = np.empty(values.shape[0], dtype=dtype)
    out[:1] = start
    np.cumsum(values[:-1], out=out[1:])
    out[1:] += start
    return out


def _edge_nodes(topo: Topology, edge_start: np.ndarray, points: np.ndarray) -> None:
    """Uniform nodes inside each coarse edge, from its low id to its high id.

    Edges are taken by division count (a handful of counts): node ``t`` of an
    edge with ``d`` divisions is ``a + (b - a) * (t / d)``, one coordinate at a
    time (an inner axis of length 2 crawls), in chunks of edges.  When every
    edge has the same count, the nodes are written straight into ``points``.
    """
    divisions = topo.edge_divisions
    if not divisions.size or int(divisions.max()) < 2:
        return
    uniform = int(divisions.min()) == int(divisions.max())
    x, y = (np.ascontiguousarray(topo.vertex_xy[:, c]) for c in (0, 1))
    # (np.unique of millions of counts would hash them)
    for d in [int(divisions[0])] if uniform else np.unique(divisions).tolist():
        if d < 2:
            continue
        edges = None if uniform else np.flatnonzero(divisions == d)
        count = divisions.size if uniform else edges.size
        frac = np.arange(1, d) / d
        per_chunk = max(1, CHUNK_ENTRIES // (4 * (d - 1)))
        for lo in range(0, count, per_chunk):
            rows = slice(lo, min(count, lo + per_chunk)) if uniform else \
                edges[lo:lo + per_chunk]
            ends = topo.edges[rows]
            if uniform:
                first = int(edge_start[0]) + (d - 1) * lo
                out = points[first:first + ends.shape[0] * (d - 1)].reshape(-1, d - 1, 2)
            else:
                out = np.empty((ends.shape[0], d - 1, 2))
            for c, coord in enumerate((x, y)):
                a, b = coord[ends[:, 0]], coord[ends[:, 1]]
                b -= a
                np.multiply(b[:, None], frac, out=out[..., c])
                out[..., c] += a[:, None]
            if not uniform:
                points[edge_start[rows][:, None] + np.arange(d - 1)] = out


def _fill_group(topo, kern, group, edge_start, block_start, quad_start,
                points, quads, patch) -> None:
    """Number, place and connect all patches of one shape at once.

    A patch's own nodes (interior, then centroids) are one block of the global
    numbering, so a quad's node is ``block_start + rank`` except on the patch
    boundary, where a small table of corner and edge node numbers fills in.
    When the group's patches are consecutive (the common case) their blocks
    and quads are consecutive too, and everything is written straight into the
    output arrays; otherwise through a scatter.
    """
    g = group.size
    index = quads.dtype
    consecutive = int(group[-1]) - int(group[0]) + 1 == g
    rows = slice(int(group[0]), int(group[-1]) + 1) if consecutive else group
    boundary = np.empty((g, kern.n_boundary), dtype=index)
    boundary[:, :4] = topo.corners[rows]
    col = 4
    for side in range(4):
        d = int(kern.side_divisions[side])
        if d < 2:
            continue
        t = np.arange(1, d)
        edge = topo.patch_edges[rows, side]
        fwd = topo.patch_edge_forward[rows, side][:, None]
        boundary[:, col:col + d - 1] = (edge_start[edge][:, None]
                                        + np.where(fwd, t - 1, d - 1 - t))
        col += d - 1

    nb, per = kern.n_own, kern.block_quads.shape[0]
    corner_ids = topo.corners[rows]
    start = block_start[rows].astype(index)
    placing = None
    if consecutive:
        first = int(block_start[group[0]])
        own = points[first:first + g * nb].reshape(g, nb, 2)
        if g * nb >= PARALLEL_NODES:
            # nodes and quads are independent outputs: place the nodes on the
            # second core (numpy releases the GIL in its loops)
            placing = _worker().submit(kern.place, topo.vertex_xy, corner_ids, own)
        else:
            kern.place(topo.vertex_xy, corner_ids, own)
        q0 = int(quad_start[group[0]])
        dest = quads[q0:q0 + g * per].reshape(g, per, 4)
    else:
        points[block_start[group][:, None] + np.arange(nb)] = kern.place(
            topo.vertex_xy, corner_ids, np.empty((g, nb, 2)))
        dest = np.empty((g, per, 4), dtype=index)
    _connect(kern, start, boundary, dest)
    if consecutive:
        patch[q0:q0 + g * per].reshape(g, per)[:] = group[:, None]
        if placing is not None:
            placing.result()
    else:
        at = quad_start[group][:, None] + np.arange(per)
        quads[at] = dest
        patch[at] = group[:, None]


def _connect(kern, start: np.ndarray, boundary: np.ndarray, dest: np.ndarray) -> None:
    """Quads (G, per, 4) of a group: block start + rank, boundary nodes at the slots.

    start : (G,) first own node of each patch; boundary : (G, n_boundary).
    """
    g = start.size
    entries = kern.block_quads.size
    if entries > SMALL_PATCH_ENTRIES:
        np.add(kern.block_quads[None], start[:, None, None], out=dest)
        dest.reshape(g, entries)[:, kern.boundary_slots] = boundary[:, kern.boundary_columns]
        return
    # Small patches (n = 2 has three quads, nine of twelve entries on the
    # boundary): one column per entry, chunks of patches kept in cache, is
    # three times faster than broadcasting and a fancy-indexed scatter.
    flat = dest.reshape(g, entries)
    rank = kern.block_quads.ravel().tolist()
    column = dict(zip(kern.boundary_slots.tolist(), kern.boundary_columns.tolist()))
    for p0 in range(0, g, SMALL_PATCH_CHUNK):
        d, b = flat[p0:p0 + SMALL_PATCH_CHUNK], boundary[p0:p0 + SMALL_PATCH_CHUNK]
        s = start[p0:p0 + SMALL_PATCH_CHUNK]
        for e in range(entries):
            if e in column:
                d[:, e] = b[:, column[e]]
            else:
                np.add(s, rank[e], out=d[:, e])


_WORKER: ThreadPoolExecutor | None = None


def _worker() -> ThreadPoolExecutor:
    """One background thread, made on first use."""
    global _WORKER
    if _WORKER is None:
        _WORKER = ThreadPoolExecutor(max_workers=1, thread_name_prefix="quadmesh")
    return _WORKER


def _forget_worker() -> None:
    # a forked child (sweep --jobs) has no copy of the thread: make its own
    global _WORKER
    _WORKER = None


os.register_at_fork(after_in_child=_forget_worker)


def _check_positive(topo: Topology, mesh: QuadMesh) -> None:
    """A distorted four-corner ring can fold its lattice: refuse, naming it.

    Triangles and rings with derived cut vertices are affine images of the
    paper's lattice and cannot fold, nor can the grid of a strictly convex
    quad patch; only rings with given cut vertices are checked.
    """
    case = topo.case
    # (a quad patch was checked strictly convex: its bilinear grid cannot fold)
    given = ~topo.is_triangle & ~topo.is_quad
    ring = np.flatnonzero(given)
    if not ring.size:                 # only triangles (the many-patch case)
        return
    cut = topo.vertex_ids[topo.corners[ring, 2:]]
    given[ring] = ~np.isin(cut, topo.derived_ids).all(axis=1)
    if not given.any():
        return
    suspect = np.flatnonzero(given[mesh.patch])
    area = signed_areas(mesh.points, mesh.quads[suspect])
    bad = suspect[area <= 0]
    if bad.size:
        p = int(mesh.patch[bad[0]])
        entry = case.entries[int(topo.patch_entry[p])]
        raise case.error(
            f"{bad.size} quads of {topo.patch_label(p)} would be inverted or "
            f"flat; the patch is too distorted for its divisions (make its "
            f"shape closer to a trapezium or refine)",
            entry.patch_key(int(topo.patch_position[p])))
