"""The mesh value every later stage (quality, writers, plotting) consumes."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np


@dataclass(frozen=True, eq=False)
class QuadMesh:
    """An all-quadrilateral planar mesh.

    Node order of a quad is counter-clockwise::

        3 ----- 2
        |       |
        |       |
        0 ----- 1

    Attributes
    ----------
    points : (N, 2) float64
        Node coordinates.  Node ``i`` has id ``i + 1`` in 1-based formats.
    quads : (M, 4) int32 or int64
        Node indices (0-based) of each quad, counter-clockwise, positive area.
        int32 whenever ``N < 2**31``.
    patch : (M,) int32
        Index of the coarse patch (triangle or trapezium, in case order) each
        quad comes from.
    name : str
        The case name, used in titles and default file names.
    coarse : Topology or None
        The coarse decomposition the mesh was built from (None for a mesh read
        from a file).  ``patch_corners`` and ``patch_labels`` derive from it.
    boundary_sets : mapping of str -> (K, 2) int64
        Named boundary sets as element sides ``[quad, k]`` in boundary order;
        side ``k`` runs from quad node ``k`` to node ``k + 1`` (Abaqus face
        ``S{k+1}``).  See :mod:`quadmesh.sets` for the names and the order.
    boundary_kinds : mapping of str -> str
        ``"loop"``, ``"crack"`` or ``"case"`` for each boundary set.
    node_sets : mapping of str -> (K,) int64
        Named node groups (node indices).
    region : (M,) int32 or None
        Region index of every quad into ``region_names`` (None: all 0).
    region_names : tuple of str
    higher : (M, 4) or (M, 5) int or None
        Second-order nodes of every quad: the mid-side nodes of sides 0..3
        (quad8), then the centre (quad9); None for 4-node quads.
    exact : ExactPatches or None
        Set by refine: the patches whose quads are an exact affine image of
        the paper's template, so the quality summary evaluates 3 quads per
        patch (see :class:`ExactPatches`); valid only while ``points`` and
        ``quads`` are the very arrays refine made.
    curved : CurvedSides or None
        The mesh sides that lie on circular boundaries, with their circles
        (None: every side is straight).  Later stages read it instead of the
        coarse topology: smoothing keeps these nodes fixed, elevation puts
        their mid-side nodes on the circle, renumbering renames their nodes.
    """

    points: np.ndarray
    quads: np.ndarray
    patch: np.ndarray
    name: str = "mesh"
    coarse: Any = field(default=None, repr=False)
    boundary_sets: Mapping[str, np.ndarray] = field(default_factory=dict)
    boundary_kinds: Mapping[str, str] = field(default_factory=dict)
    node_sets: Mapping[str, np.ndarray] = field(default_factory=dict)
    region: np.ndarray | None = None
    region_names: tuple[str, ...] = ("domain",)
    higher: np.ndarray | None = None
    curved: "CurvedSides | None" = None
    exact: "ExactPatches | None" = field(default=None, repr=False)

    @property
    def patch_corners(self) -> np.ndarray:
        """(P, 4, 2) float64 corners ``N1, N2, N4, N3`` of every coarse patch,
        counter-clockwise (a triangle repeats its apex: ``n1, n2, n3, n3``)."""
        if self.coarse is None:
            return np.zeros((0, 4, 2))
        return self.coarse.vertex_xy[self.coarse.corners]

    @property
    def patch_labels(self) -> Sequence[str]:
        """Where each patch comes from in the case file, e.g. ``"fans[0][2]"``."""
        return () if self.coarse is None else self.coarse.patch_labels()

    @property
    def n_nodes(self) -> int:
        return int(self.points.shape[0])

    @property
    def n_quads(self) -> int:
        return int(self.quads.shape[0])

    def quad_areas(self) -> np.ndarray:
        """Signed area of every quad (shoelace), shape (M,), float64."""
        return signed_areas(self.points, self.quads)

    @property
    def area(self) -> float:
        """Total signed area, ``quad_areas().sum()`` to rounding, without an
        (M,) array: see :func:`total_area`."""
        return total_area(self)

    @property
    def nodes_per_element(self) -> int:
        """4, 8 or 9."""
        return 4 + (0 if self.higher is None else int(self.higher.shape[1]))

    @property
    def elements(self) -> np.ndarray:
        """Connectivity (M, 4 | 8 | 9): corners counter-clockwise, then the
        mid-sides of sides 0..3, then the centre (Gmsh, VTK and Abaqus order)."""
        if self.higher is None:
            return self.quads
        return np.hstack([self.quads, self.higher.astype(self.quads.dtype)])

    @property
    def regions(self) -> np.ndarray:
        """Region index of every quad, (M,) int32."""
        if self.region is None:
            return np.zeros(self.n_quads, dtype=np.int32)
        return self.region

    def side_nodes(self, sides: np.ndarray) -> np.ndarray:
        """Nodes of element sides ``[quad, k]`` (K, 2): (K, 2) start and end, or
        (K, 3) start, end, middle for second-order quads (Gmsh line3 order)."""
        q, k = sides[:, 0], sides[:, 1]
        ends = np.stack([self.quads[q, k], self.quads[q, (k + 1) % 4]], axis=1)
        if self.higher is None:
            return ends
        return np.column_stack([ends, self.higher[q, k]])

    def set_nodes(self, name: str) -> np.ndarray:
        """Sorted unique node indices of a boundary set or node group."""
        if name in self.node_sets:
            return np.unique(self.node_sets[name])
        return np.unique(self.side_nodes(self.boundary_sets[name]))


@dataclass(frozen=True, eq=False)
class ExactPatches:
    """Patches whose quads take only three shapes, up to rigid motion.

    A paper-scheme patch with straight sides is the affine image of its
    ``(n, L)`` template (a trapezium when its top corners sit at fraction
    ``L / n`` of a triangle's sides).  Its six-node triangles are translates of
    the first (upright) one or its point reflections (inverted), and each
    splits into three quads in the same order, so local quad ``i`` has the
    scaled Jacobian, angles and aspect ratio of local quad ``i % 3``, to
    rounding.  Written by :func:`quadmesh.mesher.refine`; read by
    :func:`quadmesh.quality.summary_of_mesh`.

    Attributes
    ----------
    representatives : (R,) int64
        Quad indices: the first three quads of every exact patch.
    weights : (R,) int64
        How many quads of the mesh each representative stands for (the
        patch's six-node triangle count); a read-only broadcast when every patch has
        one shape).
    rest : (K, 2) int64
        ``[start, stop)`` ranges of the quads not covered (other patches).
    triangles : (P, 3) int or None
        Set when every patch is a triangle split at ``n = 2`` (a converted
        mesh): the point ids of each triangle's corners ``N1, N2, N3`` (the
        coarse vertices are the first points), patch ``p``'s quads being
        ``3 p .. 3 p + 2`` and their nodes the corners, the edge midpoints
        and the centroid as :func:`quadmesh.refinement.mesher.split_nodes`
        recomputes them from the corners alone (refine's arithmetic).

    Validity is by identity, through weak references: the summary takes this
    path only when ``mesh.points`` and ``mesh.quads`` are the arrays refine
    made.  A stage that moves nodes (smoothing, layers, elevation,
    renumbering) returns new arrays, so its mesh falls back to the full pass;
    nothing may write into a mesh's ``points`` in place.
    """

    representatives: np.ndarray
    weights: np.ndarray
    rest: np.ndarray
    points_ref: Any = field(repr=False)
    quads_ref: Any = field(repr=False)
    triangles: np.ndarray | None = field(default=None, repr=False)

    def valid_for(self, mesh: "QuadMesh") -> bool:
        return self.points_ref() is mesh.points and self.quads_ref() is mesh.quads


@dataclass(frozen=True, eq=False)
class CurvedSides:
    """Mesh sides on circular boundaries.

    Attributes
    ----------
    nodes : (S, 2) int64
        The two corner nodes of each side (mesh node indices, either order).
    center : (S, 2) float64
        The centre of the circle each side lies on.
    radius : (S,) float64
        Its radius.
    """

    nodes: np.ndarray
    center: np.ndarray
    radius: np.ndarray

    @property
    def size(self) -> int:
        return int(self.nodes.shape[0])

    def renamed(self, new: np.ndarray) -> "CurvedSides":
        """The same sides with node ``i`` renamed ``new[i]``."""
        return CurvedSides(nodes=new[self.nodes], center=self.center, radius=self.radius)

    def midpoints(self, points: np.ndarray) -> np.ndarray:
        """(S, 2) float64: the point of each side's circle halfway (in angle)
        between its two nodes at ``points`` (N, 2), on the shorter arc."""
        a = points[self.nodes[:, 0]] - self.center
        b = points[self.nodes[:, 1]] - self.center
        half = a + b
        length = np.hypot(half[:, 0], half[:, 1])
        # a side spans far less than half its circle, so the chord's midpoint
        # is never at the centre; guard anyway against a zero division
        length[length == 0] = 1.0
        return self.center + half * (self.radius / length)[:, None]


def signed_areas(points: np.ndarray, polygons: np.ndarray) -> np.ndarray:
    """Signed shoelace area of each polygon.

    points : (N, 2) float; polygons : (M, K) int node indices.
    Returns (M,) float64, positive for counter-clockwise polygons.
    """
    # A chunk of polygons at a time, corners gathered as (x, y) pairs (one
    # cache line for both), terms by column (an axis of length K crawls):
    # x_k y_k+1 - x_k+1 y_k added in order k = 0, 1, ... as the row sum did,
    # so the same bits.  (M, K) gathers of x and y with rolled copies were
    # the pipeline summary's memory peak.
    pts = np.ascontiguousarray(points, dtype=np.float64)
    m, k = polygons.shape
    out = np.empty(m)
    for lo in range(0, m, _AREA_CHUNK):
        rows = polygons[lo:lo + _AREA_CHUNK]
        corner = np.take(pts, rows, axis=0)              # (R, K, 2)
        x, y = corner[..., 0], corner[..., 1]
        total = out[lo:lo + rows.shape[0]]
        for c in range(k):
            n = (c + 1) % k
            term = x[:, c] * y[:, n]
            term -= x[:, n] * y[:, c]
            if c:
                total += term
            else:
                total[:] = term
        total *= 0.5
    return out


#: Polygons per pass in :func:`signed_areas` (temporaries stay in cache).
_AREA_CHUNK = 1 << 15


def total_area(mesh: QuadMesh) -> float:
    """The sum of the signed quad areas, from the boundary when the mesh has it.

    The quads' shoelace terms over their interior edges cancel in pairs (each
    interior edge is run once each way), so the sum of the signed quad areas
    *is* the shoelace of the boundary chain, for any node positions: after
    smoothing, curved edges, inverted quads.  The ``"loop"`` boundary sets
    (``outer`` and ``hole-K``, see :mod:`quadmesh.sets`) are that chain:
    every boundary side once, the domain on its left.  So a mesh from the
    mesher costs O(boundary sides); one without loop sets (read from a file)
    takes :func:`quad_area_sum`, one pass over the quads.  So does a mesh
    whose loop sets do not close (every start node an end node) or lack a
    loop its ``boundary_kinds`` names: they are not the whole boundary.
    """
    names = [name for name, kind in mesh.boundary_kinds.items() if kind == "loop"]
    if not names or mesh.n_quads == 0 or any(n not in mesh.boundary_sets for n in names):
        return quad_area_sum(mesh.points, mesh.quads)
    sides = np.concatenate([np.asarray(mesh.boundary_sets[n]).reshape(-1, 2) for n in names])
    q, k = sides[:, 0], sides[:, 1]
    a, b = mesh.quads[q, k], mesh.quads[q, (k + 1) % 4]
    if not np.array_equal(np.sort(a), np.sort(b)):
        return quad_area_sum(mesh.points, mesh.quads)
    origin = mesh.points[mesh.quads[0, 0]]       # a nearby origin: less cancellation
    start, end = mesh.points[a] - origin, mesh.points[b] - origin
    return 0.5 * float(np.sum(start[:, 0] * end[:, 1] - end[:, 0] * start[:, 1]))


#: Quads per chunk of :func:`quad_area_sum` (buffers of about 200 kB).
AREA_CHUNK_SIZE = 1 << 13


def quad_area_sum(points: np.ndarray, quads: np.ndarray, *,
                  chunk_size: int = AREA_CHUNK_SIZE) -> float:
    """Sum of the signed areas of (M, 4) quads, ``signed_areas(...).sum()`` to
    rounding, in one chunked pass with no (M,) or (M, 4, 2) temporaries.

    A quad's area is half the cross product of its diagonals,
    ``(P2 - P0) x (P3 - P1) / 2``: one complex gather per corner, two
    differences and a cross product per quad.
    """
    pts = np.asarray(points, dtype=np.float64)
    m = int(quads.shape[0])
    if m == 0:
        return 0.0
    if pts.strides != (16, 8) or pts.ctypes.data % 16:
        pts = np.array(pts, dtype=np.float64, order="C")
    z = pts.view(np.complex128).reshape(-1)
    c = min(int(chunk_size), m)
    idx = np.empty((4, c), dtype=np.intp)
    corner = np.empty((4, c), dtype=np.complex128)
    d1, d2 = np.empty(c, dtype=np.complex128), np.empty(c, dtype=np.complex128)
    cross, tmp = np.empty(c), np.empty(c)
    total = []
    for s in range(0, m, c):
        k = min(c, m - s)
        if k < c:       # the last chunk: contiguous buffers of its own (see quality)
            idx, corner = np.empty((4, k), dtype=np.intp), np.empty((4, k), dtype=np.complex128)
            d1, d2, cross, tmp = d1[:k], d2[:k], cross[:k], tmp[:k]
        np.copyto(idx, quads[s:s + k].T)
        np.take(z, idx, out=corner)
        np.subtract(corner[2], corner[0], out=d1)
        np.subtract(corner[3], corner[1], out=d2)
        # d1 x d2 in real products: numpy's complex product may fuse a
        # multiply-add, which leaves rounding noise where the cross is 0
        np.multiply(d1.real, d2.imag, out=cross)
        np.multiply(d1.imag, d2.real, out=tmp)
        np.subtract(cross, tmp, out=cross)
        total.append(float(cross.sum()))
    return 0.5 * math.fsum(total)
