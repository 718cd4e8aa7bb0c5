"""Coarse topology: patches, their corners, unique edges and boundary loops.

From a :class:`~quadmesh.case.Case` this module derives the cut vertices,
orients every patch counter-clockwise, finds the unique coarse edges with their
division counts and checks that the patches fit together: every edge in at most
two patches, on opposite sides, with the same divisions from both; the boundary
a set of closed loops.  Everything is array code over all patches at once.

Patch corners are kept as ``N1, N2, N4, N3`` (the counter-clockwise boundary
order of a trapezium); a triangle is the trapezium with ``L = n`` whose top side
has collapsed to the apex: ``n1, n2, n3, n3``.  A quad patch (a mesh file's
quadrilateral) has four given corners like a ring with its cut vertices, and
``n`` divisions on every side: its shape is ``(n, L = 0)``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from ..input.model import Case
from .geometry import (_index_dtype,
    _polygon_areas)
from .checks import _Checker


@dataclass(frozen=True, eq=False)
class Topology:
    """The validated coarse decomposition.

    Attributes
    ----------
    case : Case
        The case it came from (for labels and error locations).
    vertex_ids : (V,) int64, increasing
        Ids of the coarse points that are mesh nodes (patch corners).
    vertex_xy : (V, 2) float64
    corners : (P, 4) int32 (int64 from 2^31 vertices)
        Vertex indices of each patch's ``N1, N2, N4, N3``, counter-clockwise.
    divisions, layers : (P,) int64
        Base divisions ``n`` and side divisions ``L`` (``L = n`` for a triangle,
        ``L = 0`` for a quad patch, whose four sides all have ``n``).
    patch_entry, patch_position : (P,) int32 (int64 from 2^31 patches)
        Which case entry, and which position in it, each patch comes from.
    reoriented : (P,) bool
        Patches given clockwise and turned round.
    edges : (E, 2) int32 (int64 from 2^31 vertices)
        Unique coarse edges as vertex index pairs, low id first, sorted.
    edge_divisions : (E,) int64
        A read-only broadcast of one count when every patch is the same triangle.
    patch_edges : (P, 4) int32 (int64 from 2^29 patches)
        Edge index of each side ``N1N2, N2N4, N4N3, N3N1`` (-1 for a collapsed side).
    patch_edge_forward : (P, 4) bool
        Whether the side runs from the edge's low id to its high id.
    boundary_edges : (B, 2), the dtype of ``corners``
        Boundary edges as vertex index pairs in boundary direction (domain on the left).
    boundary_loop : (B,) int64
        Loop index of each boundary edge, loops numbered by first appearance.
    boundary_sides : (B, 2) int64
        The patch and side (0..3 as in ``patch_edges``) each boundary edge is.
    n_loops, n_components, n_holes : int
    derived_ids : (D,) int64
        Ids of cut vertices whose coordinates were derived.
    warnings : list of str
    sets : quadmesh.sets.CoarseSets
        Boundary loops, crack faces, the case's boundaries, node groups and
        regions (see :mod:`quadmesh.sets`).
    curved : quadmesh.curved.CurvedEdges or None
        The boundary edges whose nodes go on circles (the case's ``curves``).
    """

    case: Case
    vertex_ids: np.ndarray
    vertex_xy: np.ndarray
    corners: np.ndarray
    divisions: np.ndarray
    layers: np.ndarray
    patch_entry: np.ndarray
    patch_position: np.ndarray
    reoriented: np.ndarray
    edges: np.ndarray
    edge_divisions: np.ndarray
    patch_edges: np.ndarray
    patch_edge_forward: np.ndarray
    boundary_edges: np.ndarray
    boundary_loop: np.ndarray
    boundary_sides: np.ndarray
    n_loops: int
    n_components: int
    n_holes: int
    derived_ids: np.ndarray
    warnings: list = field(default_factory=list)
    sets: Any = None
    curved: Any = None

    @property
    def n_patches(self) -> int:
        return int(self.corners.shape[0])

    @property
    def is_triangle(self) -> np.ndarray:
        return self.layers == self.divisions

    @property
    def is_quad(self) -> np.ndarray:
        """Quad patches (shape ``(n, 0)``: an ``n x n`` grid), (P,) bool."""
        return self.layers == 0

    def patch_label(self, p: int) -> str:
        entry = self.case.entries[int(self.patch_entry[p])]
        return f"{entry.label}[{int(self.patch_position[p])}]"

    def patch_labels(self) -> "PatchLabels":
        """A lazy sequence of patch labels (millions of patches make no strings)."""
        return PatchLabels(self)

    def patch_areas(self) -> np.ndarray:
        """Area of every patch, (P,) float64.

        A patch with a curved side is measured with that side as the polygon
        through its mesh nodes on the circle (what the mesh covers).
        """
        area = _polygon_areas(self.vertex_xy[self.corners])
        if self.curved is not None:
            from .curves import area_change
            area = area + area_change(self)
        return area


class PatchLabels(Sequence):
    """``labels[p]`` is where patch ``p`` comes from, e.g. ``"fans[0][2]"``."""

    def __init__(self, topo: Topology) -> None:
        self._topo = topo

    def __len__(self) -> int:
        return self._topo.n_patches

    def __getitem__(self, p):
        if isinstance(p, slice):
            return [self[i] for i in range(*p.indices(len(self)))]
        if not -len(self) <= p < len(self):
            raise IndexError(p)
        return self._topo.patch_label(int(p) % len(self))


#: Entry kinds whose patches have four corners of their own.
_FOUR_CORNERS = ("ring", "quad")


class _Patches:
    """All patches of a case as flat arrays (before validation).

    ``is_ring`` marks the four-corner patches (rings and quads), ``is_quad``
    the quads among them.
    """

    def __init__(self, case: Case) -> None:
        entries = case.entries
        sizes = np.array([len(e) for e in entries], dtype=np.int64)
        if len(entries) == 1:
            # The usual many-patch case: the entry's arrays as they are, and
            # its counts as read-only broadcasts (no memory for P copies).
            (e,), p = entries, int(sizes[0])
            index = _index_dtype(p)
            self.entry = np.broadcast_to(index(0), (p,))
            self.position = np.arange(p, dtype=index)
            self.n1, self.n2, self.n3, self.c3, self.c4 = e.n1, e.n2, e.n3, e.cut3, e.cut4
            self.divisions = np.broadcast_to(np.int64(e.divisions), (p,))
            self.layers = np.broadcast_to(np.int64(e.layers), (p,))
            # (a quad has four given corners, as a ring with its cut vertices)
            self.is_ring = np.broadcast_to(e.kind in _FOUR_CORNERS, (p,))
            self.is_quad = np.broadcast_to(e.kind == "quad", (p,))
            return
        index = _index_dtype(int(sizes.sum()))
        self.entry = np.repeat(np.arange(len(entries), dtype=index), sizes)
        self.position = np.arange(sizes.sum(), dtype=index) - np.repeat(
            (np.cumsum(sizes) - sizes).astype(index), sizes)
        cat = np.concatenate
        self.n1 = cat([e.n1 for e in entries])
        self.n2 = cat([e.n2 for e in entries])
        self.n3 = cat([e.n3 for e in entries])
        self.c3 = cat([e.cut3 for e in entries])
        self.c4 = cat([e.cut4 for e in entries])
        self.divisions = np.repeat([e.divisions for e in entries], sizes).astype(np.int64)
        self.layers = np.repeat([e.layers for e in entries], sizes).astype(np.int64)
        self.is_ring = np.repeat([e.kind in _FOUR_CORNERS for e in entries], sizes)
        self.is_quad = np.repeat([e.kind == "quad" for e in entries], sizes)


class _IdLookup:
    """Index of point ids among the sorted, unique ``ids``; -1 for an unknown id.

    Dense ids (the usual 1..N) use a table, one gather per id; others a binary
    search, whose every step misses the cache when the ids come in no order
    (an automatic triangulation's).
    """

    def __init__(self, ids: np.ndarray) -> None:
        self.ids, self.table = ids, None
        self.all_known = False
        self.dtype = _index_dtype(ids.size)
        if ids.size:
            low, high = int(ids[0]), int(ids[-1])
            # |low| <= 2^62: an id minus low then wraps, if at all, outside the table
            if high - low < 4 * ids.size + 4096 and max(-low, high) <= 2**62:
                self.low, self.span = low, high - low + 1
                self.table = np.full(self.span + 1, -1, dtype=self.dtype)  # last: unknown
                self.table[ids - low] = np.arange(ids.size)

    def __call__(self, values: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """Indices (``self.dtype``, shaped like ``values``), into ``out`` if given.

        Sets ``all_known``: True when every value was found (no -1).
        """
        self.all_known = False
        if self.table is not None and self.span == self.ids.size and np.size(values) \
                and self.low <= int(values.min()) and int(values.max()) < self.low + self.span:
            # consecutive ids (a mesh file's 1..N) and every value one of them:
            # the index is the offset, no table to gather from
            self.all_known = True
            if out is None:
                out = np.empty(np.shape(values), dtype=self.dtype)
            np.subtract(values, self.low, out=out, casting="unsafe")
            return out
        if self.table is not None:
            offset = np.subtract(values, self.low, dtype=np.int64)
            np.clip(offset, -1, self.span, out=offset)        # -1: the last entry too
            return np.take(self.table, offset, out=out)
        if not self.ids.size:
            found = np.full(np.shape(values), -1, dtype=self.dtype)
        else:
            at = np.searchsorted(self.ids, values)
            np.minimum(at, self.ids.size - 1, out=at)
            found = np.where(self.ids[at] == values, at, -1).astype(self.dtype, copy=False)
        if out is None:
            return found
        out[...] = found
        return out


def coarse_topology(case: Case) -> Topology:
    """Validate the coarse decomposition of ``case`` and index its topology.

    Raises :class:`CaseError` naming the entry, the ids and the problem.
    """
    pt = _Patches(case)
    checker = _Checker(case, pt)
    ids, xy, derived = checker.derive_cut_vertices()
    lookup = _IdLookup(ids)
    point_of_corner, apex = checker.check_known(lookup)
    point_of_corner, geometry = checker.orient(point_of_corner, ids, xy)
    reoriented = checker.reoriented

    # Mesh vertices: the corners only (a ring's apex is a construction point).
    # A mask over the sorted ids, not np.unique: unique hashes, ~50x slower here.
    used = np.zeros(ids.size, dtype=bool)
    used[point_of_corner.ravel()] = True
    if used.all():                  # no apex and no spare point: indices stay
        vertex_ids, vertex_xy, corners = ids, xy, point_of_corner
    else:
        vertex_ids, vertex_xy = ids[used], xy[used]
        corners = (np.cumsum(used, dtype=_index_dtype(vertex_ids.size)) - 1)[point_of_corner]
    warnings = checker.warnings
    referenced = used.copy()
    if pt.is_ring.any():                # (fans only: every apex is a corner)
        referenced[apex[pt.is_ring & (pt.n3 >= 0)]] = True
    unused = ids[~referenced]
    if unused.size:
        shown = ", ".join(map(str, unused[:10].tolist())) + (" ..." if unused.size > 10 else "")
        warnings.append(f"{unused.size} point{'s' if unused.size > 1 else ''} not used "
                        f"by any patch: {shown}")

    edges, edge_div, patch_edges, forward, counts, single = checker.unique_edges(
        corners, vertex_ids)
    boundary, loop, n_loops, boundary_sides = checker.boundary_loops(
        corners, single, vertex_ids)
    # one counter-clockwise loop, all loops simple and apart: no fold, no overlap
    once = checker.covers_once(vertex_xy, boundary, loop, n_loops, vertex_ids)
    checker.check_angle_sums(corners, vertex_xy, boundary, vertex_ids, geometry,
                             covered_once=once)
    checker.check_overlaps(corners, vertex_xy, boundary, boundary_sides[:, 0], vertex_ids,
                           geometry, covered_once=once)
    del geometry

    curved = None
    if case.curves:
        from .curves import index_curves
        curved = index_curves(case, vertex_ids, vertex_xy, edges, patch_edges, counts)

    euler = vertex_ids.size - edges.shape[0] + corners.shape[0]
    n_components = (n_loops + euler) // 2
    n_holes = (n_loops - euler) // 2
    topo = Topology(
        case=case, vertex_ids=vertex_ids, vertex_xy=vertex_xy, corners=corners,
        divisions=pt.divisions, layers=pt.layers, patch_entry=pt.entry,
        patch_position=pt.position, reoriented=reoriented, edges=edges,
        edge_divisions=edge_div, patch_edges=patch_edges, patch_edge_forward=forward,
        boundary_edges=boundary, boundary_loop=loop, boundary_sides=boundary_sides,
        n_loops=n_loops,
        n_components=int(n_components), n_holes=int(n_holes), derived_ids=derived,
        warnings=list(case.warnings) + warnings, curved=curved,
    )
    from .sets import coarse_sets  # sets walks a finished topology

    return replace(topo, sets=coarse_sets(topo))


