"""Named sets: boundary loops, crack faces, the case's boundaries, node groups, regions.

A solver needs names to put loads and supports on: this module finds them on
the coarse topology (:func:`coarse_sets`) and carries them to the mesh
(:func:`mesh_sets`).  Every set is made of coarse pieces, so the mesh sets come
straight from the global numbering, never from a search through the mesh.

Boundary order
    Loops come outer first, then holes, each group by the lowest point id on
    the loop.  A loop starts with the edge leaving its lowest point id and
    runs with the domain on its left (outer loops counter-clockwise, holes
    clockwise).  Every boundary set lists its edges in this order.

Automatic boundary sets
    ``outer``     every loop of positive signed area (one per connected
                  component: with several components, their union);
    ``hole-K``    the other loops (negative signed area, or zero for an inner
                  slit), ``K = 1, 2, ...`` by the lowest point id on each loop;
    ``crack-K-a``, ``crack-K-b``  the two faces of crack ``K`` (see below).

Cracks
    A boundary edge ``a -> b`` is a *crack edge* when another boundary edge
    runs ``c -> d`` with ``c`` at the place of ``b`` and ``d`` at the place of
    ``a`` (coincident to :data:`~quadmesh.topology.COINCIDENT` of the domain
    size): the two sides of a slit made with distinct ids at one place.  A
    crack *face* is a maximal run of consecutive crack edges along a loop
    whose partners run consecutively the other way; a run is cut at the crack
    tip, where an edge meets its own partner.  The two faces of one crack
    are partners.  Cracks are numbered by the lowest point id on either face;
    face ``a`` is the one holding the lowest point id not on both faces.
    Crack faces also belong to their loop's set (``outer`` or ``hole-K``).

The case's ``boundaries`` (coarse edges, either direction) and ``nodes``
(coarse points) become sets of the same names; a patch's region is its
entry's ``region`` (default ``domain``), regions numbered by first use.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping

import numpy as np


if TYPE_CHECKING:  # pragma: no cover
    from .coarse import Topology


@dataclass(frozen=True, eq=False)
class CoarseSets:
    """Every named set on the coarse topology.

    Attributes
    ----------
    boundary_order : (B,) int64
        Indices into the topology's ``boundary_*`` arrays in boundary order.
    boundaries : mapping of str -> (K,) int64
        Boundary set name -> indices into ``boundary_*``, in boundary order:
        ``outer``, ``hole-K``, ``crack-K-a/b``, then the case's, in file order.
    kinds : mapping of str -> str
        ``"loop"``, ``"crack"`` or ``"case"`` for each boundary set.
    nodes : mapping of str -> (K,) int64
        Node group name -> coarse vertex indices (= mesh node indices), in the
        case file's order.
    region_names : tuple of str
        Region names in order of first use by the case's entries.
    patch_region : (P,) int32
        Region index of every patch.
    crack_edge : (B,) bool
        Whether each boundary edge is a crack edge.
    """

    boundary_order: np.ndarray
    boundaries: Mapping[str, np.ndarray]
    kinds: Mapping[str, str]
    nodes: Mapping[str, np.ndarray]
    region_names: tuple[str, ...]
    patch_region: np.ndarray
    crack_edge: np.ndarray


def coarse_sets(topo: "Topology") -> CoarseSets:
    """Find the automatic sets and check the case's against ``topo``.

    Raises :class:`~quadmesh.errors.CaseError` located at the offending entry
    of ``boundaries`` or ``nodes``.
    """
    from .geometry import COINCIDENT, _domain_size, _polygon_areas

    edges = topo.boundary_edges
    n_b = edges.shape[0]
    succ, pred = _successors(edges, topo.vertex_ids.size)

    # Loops: signed area tells outer from hole, lowest vertex orders them.
    xy = topo.vertex_xy
    a, b = xy[edges[:, 0]], xy[edges[:, 1]]
    area = np.bincount(topo.boundary_loop, weights=0.5 * (a[:, 0] * b[:, 1] - b[:, 0] * a[:, 1]),
                       minlength=topo.n_loops)
    low = np.full(topo.n_loops, np.iinfo(np.int64).max)
    np.minimum.at(low, topo.boundary_loop, edges[:, 0])
    # An outer loop encloses at least the patches along it; a hole encloses
    # no area (negative, or zero for a slit), whatever the rounding.
    along = np.unique(topo.boundary_sides[:, 0])
    smallest = np.abs(_polygon_areas(xy[topo.corners[along]])).min()
    is_hole = area < 0.5 * smallest
    loop_rank = np.lexsort((low, is_hole))              # outer loops first
    rank_of_loop = np.empty_like(loop_rank)
    rank_of_loop[loop_rank] = np.arange(loop_rank.size)

    # Position along the loop from the edge leaving its lowest vertex.
    head = edges[:, 0] == low[topo.boundary_loop]
    step = _steps_from_head(pred, head)
    order = np.lexsort((step, rank_of_loop[topo.boundary_loop]))
    rank = np.empty(n_b, dtype=np.int64)
    rank[order] = np.arange(n_b)

    # ``order`` runs loop by loop: outer loops, then hole 1, hole 2, ...
    sizes = np.bincount(topo.boundary_loop, minlength=topo.n_loops)[loop_rank]
    n_outer = int(np.count_nonzero(~is_hole))
    pieces = np.split(order, np.cumsum(sizes)[:-1])
    boundaries: dict[str, np.ndarray] = {"outer": np.concatenate(pieces[:n_outer])}
    kinds = {"outer": "loop"}
    for k, piece in enumerate(pieces[n_outer:], start=1):
        boundaries[f"hole-{k}"] = piece
        kinds[f"hole-{k}"] = "loop"

    tol = COINCIDENT * max(_domain_size(xy), np.finfo(float).tiny)
    partner = _crack_partners(edges, xy, tol)
    for name, face in _crack_faces(topo, partner, succ, pred, rank).items():
        boundaries[name] = face
        kinds[name] = "crack"

    case = topo.case
    for named in case.boundaries:
        boundaries[named.name] = _case_boundary(topo, named, rank)
        kinds[named.name] = "case"
    nodes = {named.name: _vertex_indices(topo, named.ids, named.key)
             for named in case.node_groups}

    region_names, patch_region = _patch_regions(case, topo)
    return CoarseSets(boundary_order=order, boundaries=boundaries, kinds=kinds,
                      nodes=nodes, region_names=region_names,
                      patch_region=patch_region, crack_edge=partner >= 0)


def _patch_regions(case, topo) -> tuple[tuple[str, ...], np.ndarray]:
    """Region names in order of first use, and every patch's region index (P,) int32.

    An entry's patches share its ``region`` unless it names them one by one
    (``regions`` and ``patch_region``: the physical groups of a mesh file).
    """
    region_names = tuple(dict.fromkeys(
        name for e in case.entries for name in (e.regions or (e.region,))))
    if not any(e.regions for e in case.entries):
        entry_region = np.array([region_names.index(e.region) for e in case.entries],
                                dtype=np.int32)
        return region_names, entry_region[topo.patch_entry]
    parts = []
    for e in case.entries:
        if e.regions:
            index = np.array([region_names.index(r) for r in e.regions], dtype=np.int32)
            parts.append(index[e.patch_region])
        else:
            parts.append(np.full(len(e), region_names.index(e.region), dtype=np.int32))
    return region_names, np.concatenate(parts) if len(parts) > 1 else parts[0]


# --------------------------------------------------------------------------
# boundary walking


def _successors(edges: np.ndarray, n_vertices: int) -> tuple[np.ndarray, np.ndarray]:
    """Next and previous boundary edge of each boundary edge (B,), (B,)."""
    leaving = np.full(n_vertices, -1, dtype=np.int64)
    leaving[edges[:, 0]] = np.arange(edges.shape[0])
    succ = leaving[edges[:, 1]]
    pred = np.empty_like(succ)
    pred[succ] = np.arange(edges.shape[0])
    return succ, pred


def _steps_from_head(pred: np.ndarray, head: np.ndarray) -> np.ndarray:
    """Steps from its loop's head to every edge (list ranking by pointer jumping)."""
    link = np.where(head, np.arange(pred.size), pred)
    dist = np.where(head, 0, 1).astype(np.int64)
    for _ in range(int(np.ceil(np.log2(max(pred.size, 2)))) + 1):
        dist = dist + dist[link]
        link = link[link]
    return dist


def _places(xy: np.ndarray, tol: float) -> np.ndarray:
    """A place id per point (V,): points within ``tol`` of each other share one."""
    key = np.round(xy / tol) + 0.0                    # + 0.0: -0.0 -> 0.0
    _, place = np.unique(key, axis=0, return_inverse=True)
    return place.ravel()


def _crack_partners(edges: np.ndarray, xy: np.ndarray, tol: float) -> np.ndarray:
    """For each boundary edge a -> b, the boundary edge from b's place to a's (or -1)."""
    on_boundary, local = np.unique(edges, return_inverse=True)
    place = _places(xy[on_boundary], tol)[local.reshape(edges.shape)]
    n = int(place.max()) + 1
    forward = place[:, 0] * n + place[:, 1]
    backward = place[:, 1] * n + place[:, 0]
    order = np.argsort(forward)
    at = np.minimum(np.searchsorted(forward, backward, sorter=order), edges.shape[0] - 1)
    found = order[at]
    return np.where(forward[found] == backward, found, -1)


def _crack_faces(topo, partner, succ, pred, rank) -> dict[str, np.ndarray]:
    """``crack-K-a``/``crack-K-b`` -> boundary edge indices, in boundary order."""
    crack = partner >= 0
    if not crack.any():
        return {}
    # e -> succ[e] continue one face when their partners run the other way
    # (succ[partner[succ[e]]] == partner[e]), except at the tip, where the
    # partner of e is succ[e] itself.
    p_next = partner[succ]
    joined = crack & (p_next >= 0) & (partner == succ[np.maximum(p_next, 0)]) \
        & (partner != succ)
    starts = crack & ~joined[pred]
    edges = np.flatnonzero(crack)
    loop = topo.boundary_loop
    # A loop whose crack edges all continue each other (no tip) gets a start.
    first = np.full(topo.n_loops, crack.size, dtype=np.int64)
    np.minimum.at(first, loop[edges], rank[edges])
    unstarted = np.setdiff1d(loop[edges], loop[starts])
    if unstarted.size:
        starts[np.isin(rank, first[unstarted])] = True
    # Each crack edge belongs to the face of the nearest start behind it.
    face_head = np.where(starts, np.arange(crack.size), pred)
    for _ in range(int(np.ceil(np.log2(max(crack.size, 2)))) + 1):
        face_head = np.where(starts[face_head], face_head, face_head[face_head])
    heads, face_of = np.unique(face_head[edges], return_inverse=True)
    face_of = face_of.ravel()
    face_partner = face_of[np.searchsorted(edges, partner[heads])]

    ids = topo.vertex_ids
    members = [edges[face_of == f] for f in range(heads.size)]      # a handful
    vertex_sets = [set(ids[topo.boundary_edges[m]].ravel().tolist()) for m in members]
    cracks, used = [], set()
    for f in range(heads.size):                         # faces: a handful
        if f in used:
            continue
        g = int(face_partner[f])
        pair = [f] if g == f or g in used else [f, g]
        used.update(pair)
        shared = set.intersection(*(vertex_sets[i] for i in pair))
        own = [min(vertex_sets[i] - shared, default=min(vertex_sets[i])) for i in pair]
        pair = [i for _, i in sorted(zip(own, pair))]
        cracks.append((min(min(vertex_sets[i]) for i in pair), min(own), pair))
    out = {}
    for k, (_, _, pair) in enumerate(sorted(cracks), start=1):
        for letter, f in zip("ab", pair):
            out[f"crack-{k}-{letter}"] = members[f][np.argsort(rank[members[f]])]
    return out


# --------------------------------------------------------------------------
# the case's sets


def _vertex_indices(topo, ids: np.ndarray, key: tuple) -> np.ndarray:
    """Coarse vertex indices of point ``ids``; a located error for a non-corner."""
    flat = ids.ravel()
    where = np.minimum(np.searchsorted(topo.vertex_ids, flat), topo.vertex_ids.size - 1)
    bad = np.flatnonzero(topo.vertex_ids[where] != flat)
    if bad.size:
        i = int(bad[0])
        pos = np.unravel_index(i, ids.shape)
        raise topo.case.error(f"point {flat[i]} is not a corner of any patch (a ring's "
                              f"apex is only a construction point), so it is no mesh "
                              f"node", key + tuple(int(p) for p in pos))
    return where.reshape(ids.shape).astype(np.int64)


def _case_boundary(topo, named, rank: np.ndarray) -> np.ndarray:
    """Boundary edge indices of a ``boundaries`` entry, in boundary order."""
    ends = _vertex_indices(topo, named.ids, named.key)
    n_v = topo.vertex_ids.size
    lo, hi = ends.min(axis=1), ends.max(axis=1)
    key = lo * n_v + hi
    # int64: the vertex indices may be int32, their keys need not fit
    bnd = topo.boundary_edges
    bnd_keys = bnd.min(axis=1).astype(np.int64) * n_v + bnd.max(axis=1)
    order = np.argsort(bnd_keys)
    found = order[np.minimum(np.searchsorted(bnd_keys, key, sorter=order), bnd.shape[0] - 1)]
    inside = np.flatnonzero(bnd_keys[found] != key)
    if inside.size:
        # (only then all the edges' keys: millions for a converted mesh)
        edge_keys = topo.edges[:, 0].astype(np.int64) * n_v + topo.edges[:, 1]
        at = np.minimum(np.searchsorted(edge_keys, key), edge_keys.size - 1)
        missing = np.flatnonzero(edge_keys[at] != key)
        if missing.size:
            i = int(missing[0])
            a, b = named.ids[i].tolist()
            raise topo.case.error(f"no coarse edge joins points {a} and {b} (an edge is a "
                                  f"side of a patch)", named.key + (i,))
        i = int(inside[0])
        a, b = named.ids[i].tolist()
        patches = np.flatnonzero((topo.patch_edges == at[i]).any(axis=1))
        users = " and ".join(topo.patch_label(int(p)) for p in patches)
        raise topo.case.error(f"edge ({a}, {b}) is inside the domain (a side of {users}), "
                              f"not on its boundary", named.key + (i,))
    return found[np.argsort(rank[found])]


# --------------------------------------------------------------------------
# mesh level


