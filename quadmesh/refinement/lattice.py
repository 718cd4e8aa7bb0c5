"""The lattice kernel: one truncated triangular lattice, split into quads.

A patch with ``n`` divisions on its base and ``L`` layers (a triangle is
``L = n``) carries the lattice nodes ``(k, j)``, row ``k = 0..L`` from the base,
column ``j = 0..n-k`` along the row.  In area coordinates of the coarse triangle
``(n1, n2, n3)`` node ``(k, j)`` sits at ``n1 + (n2-n1) j/n + (n3-n1) k/n``; for
a patch with four given corners this is the bilinear map of
``(r, s) = (j / (n-k), k / L)``, which is the same point when the corners are the
paper's cut vertices, so one formula serves both (see :func:`bilinear_weights`).

Six-node triangles sit on the step-2 sub-lattice (paper, Fig. 6)::

    upright at (k, j), k and j even        inverted at (k, j)
        c3 (k+2, j)                        c2 (k+2, j) -- m (k+2, j+1) -- c1 (k+2, j+2)
        |   \\                                  \\                    |
      m31     m23                                  m23             m31 (k+1, j+2)
        |         \\                                   \\            |
        c1 -- m12 -- c2                                      c3 (k, j+2)

and each is split into three counter-clockwise quads
``(g, m31, c1, m12), (g, m12, c2, m23), (g, m23, c3, m31)`` around its centroid
``g`` (the mean of its three corners).

Nothing here knows about global numbering or files: a template is a function of
``(n, L)`` only and is cached.  Two views of a shape are cached:

- :func:`template`, the full description (lattice coordinates, weights,
  six-node triangles, local quads), for tests, curved boundaries and tools;
- :func:`kernel`, only what refinement needs (quads in block ranks, boundary
  slots, how to place the patch's own nodes), built straight from closed-form
  ranks in a few array passes: the mesher pays for it on every new shape, and
  a 1M-quad template took longer to build than meshing 16 patches with it.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache

import numpy as np


def lattice_node_count(n: int, layers: int) -> int:
    """Nodes of the truncated lattice: rows 0..L with n-k+1 nodes each."""
    return (layers + 1) * (n + 1) - layers * (layers + 1) // 2


def six_node_count(n: int, layers: int) -> int:
    """Six-node triangles: (n/2)^2 for a triangle, (2nL - L^2)/4 in general."""
    return (2 * n * layers - layers * layers) // 4


def quad_count(n: int, layers: int) -> int:
    """Quads of one patch: ``3(n/2)^2`` for a triangle, ``(3/4)(2nL - L^2)``."""
    return 3 * six_node_count(n, layers)


def interior_node_count(n: int, layers: int) -> int:
    """Lattice nodes strictly inside the patch (the boundary has 2n + L nodes)."""
    return lattice_node_count(n, layers) - (2 * n + layers)


@dataclass(frozen=True, eq=False)
class LatticeTemplate:
    """Local numbering of one ``(n, L)`` patch shape.

    Local node ``i < lattice_nodes`` is lattice node ``(k[i], j[i])`` in row-major
    order; local node ``lattice_nodes + t`` is the centroid of six-node triangle
    ``t``.

    Attributes
    ----------
    n, layers : int
    k, j : (nl,) int64
        Row and column of each lattice node (float64 lattice coordinates in
        a :func:`quadmesh.blocks.template`).
    weights : (nl, 4) float64
        Bilinear weights of the corners ``(N1, N2, N4, N3)`` for each node.
    corners : (4,) int64
        Local index of corners N1, N2, N4, N3 (a triangle's N4 and N3 coincide).
    sides : tuple of 4 (d_s - 1,) int64 arrays
        Local indices of the nodes strictly inside each side, in the direction
        of the patch boundary ``N1 -> N2 -> N4 -> N3 -> N1``.
    side_divisions : (4,) int64
        ``n, L, n - L, L``.
    interior : (ni,) int64
        Local indices of interior nodes, row-major.
    centroid_weights : (T, 4) float64
        Corner weights of each six-node triangle's centroid (the mean of its
        three corners' weights, so it maps to the mean of the mapped corners).
    six_node : (T, 6) int64
        ``c1, c2, c3, m12, m23, m31`` of each six-node triangle, counter-clockwise.
    quads : (3T, 4) int64
        Local node indices of the quads, counter-clockwise.
    boundary : (2n + L,) int64
        Local indices of the boundary lattice nodes: the four corners, then the
        inside of each side (``corners`` and ``sides`` concatenated).
    block_weights : (ni + T, 4) float64
        Corner weights of the patch's own nodes: interior nodes, then centroids
        (the order in which they are numbered, one block per patch).
    block_quads : (3T, 4) int32
        The quads with each node given as its rank in the patch's block; a node
        on the patch boundary holds 0 and is listed in ``boundary_slots``.
    boundary_slots, boundary_columns : (S,) int64
        Flat positions in ``block_quads`` holding a boundary node, and that
        node's column in ``boundary``.
    side_faces : tuple of 4 (d_s, 2) int64 arrays
        For each side ``N1N2, N2N4, N4N3, N3N1``: the local quad and its local
        side (``k`` runs from quad node ``k`` to ``k + 1``) along each of the
        side's ``d_s`` divisions, in the direction of the patch boundary.
    """

    n: int
    layers: int
    k: np.ndarray
    j: np.ndarray
    weights: np.ndarray
    corners: np.ndarray
    sides: tuple
    side_divisions: np.ndarray
    interior: np.ndarray
    centroid_weights: np.ndarray
    six_node: np.ndarray
    quads: np.ndarray
    boundary: np.ndarray
    block_weights: np.ndarray
    block_quads: np.ndarray
    boundary_slots: np.ndarray
    boundary_columns: np.ndarray
    side_faces: tuple

    def __post_init__(self) -> None:
        _freeze(self)

    @property
    def lattice_nodes(self) -> int:
        return int(self.k.shape[0])

    @property
    def local_nodes(self) -> int:
        return self.lattice_nodes + int(self.six_node.shape[0])


def _freeze(shape_description) -> None:
    """Make every array of a cached, shared dataclass read-only."""
    for f in fields(shape_description):
        value = getattr(shape_description, f.name)
        for arr in (value if isinstance(value, tuple) else (value,)):
            if isinstance(arr, np.ndarray):
                arr.setflags(write=False)


def bilinear_weights(n: int, layers: int, k: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Weights (nl, 4) of corners (N1, N2, N4, N3) for lattice nodes (k, j).

    Row ``k`` lies at fraction ``s = k/L`` between base and top and is divided
    uniformly: ``r = j / (n - k)`` (the apex row of a triangle has one node).
    A quad patch (``layers = 0``, :mod:`quadmesh.blocks`) has ``n + 1`` rows
    of ``n + 1`` nodes: ``s = k/n``, ``r = j/n``.
    """
    if layers == 0:
        s, r = k / n, j / n
    else:
        s = k / layers
        r = j / np.maximum(n - k, 1)
    out = np.empty((k.shape[0], 4))
    np.multiply(1 - r, 1 - s, out=out[:, 0])
    np.multiply(r, 1 - s, out=out[:, 1])
    np.multiply(r, s, out=out[:, 2])
    np.multiply(1 - r, s, out=out[:, 3])
    return out


@lru_cache(maxsize=64)
def template(n: int, layers: int) -> LatticeTemplate:
    """The cached :class:`LatticeTemplate` for ``n`` divisions and ``layers``."""
    if n < 2 or n % 2 or layers < 2 or layers % 2 or layers > n:
        raise ValueError(f"bad lattice shape n={n}, layers={layers}")
    rows = np.arange(layers + 1)
    row_len = n - rows + 1
    row_start = np.concatenate([[0], np.cumsum(row_len)[:-1]])
    k = np.repeat(rows, row_len)
    j = np.arange(k.size) - row_start[k]

    def at(kk, jj):
        return row_start[kk] + jj

    top = n - layers
    corners = np.array([at(0, 0), at(0, n), at(layers, top), at(layers, 0)])
    t_base = np.arange(1, n)
    t_side = np.arange(1, layers)
    t_top = np.arange(1, top)
    sides = (
        at(0, t_base),                       # N1 -> N2 along row 0
        at(t_side, n - t_side),              # N2 -> N4 along the right side
        at(np.full_like(t_top, layers), top - t_top),  # N4 -> N3 along row L
        at(layers - t_side, np.zeros_like(t_side)),    # N3 -> N1 along j = 0
    )
    on_boundary = np.zeros(k.size, dtype=bool)
    on_boundary[corners] = True
    for side in sides:
        on_boundary[side] = True
    interior = np.flatnonzero(~on_boundary)

    # Six-node triangles, band by band: band b spans rows 2b..2b+2 and holds
    # n/2 - b upright triangles with n/2 - b - 1 inverted ones between them.
    bands = np.arange(layers // 2)
    up_width = n // 2 - bands
    uk = 2 * np.repeat(bands, up_width)
    uj = 2 * (np.arange(uk.size) - np.repeat(np.cumsum(up_width) - up_width, up_width))
    ik = 2 * np.repeat(bands, up_width - 1)
    ij = 2 * (np.arange(ik.size)
              - np.repeat(np.cumsum(up_width - 1) - (up_width - 1), up_width - 1))
    upright = np.stack([at(uk, uj), at(uk, uj + 2), at(uk + 2, uj),
                        at(uk, uj + 1), at(uk + 1, uj + 1), at(uk + 1, uj)], axis=1)
    inverted = np.stack([at(ik + 2, ij + 2), at(ik + 2, ij), at(ik, ij + 2),
                         at(ik + 2, ij + 1), at(ik + 1, ij + 1), at(ik + 1, ij + 2)],
                        axis=1)
    # Interleave upright and inverted along each band so quads follow the rows.
    six = np.concatenate([upright, inverted])
    six = six[np.lexsort((np.concatenate([uj, ij + 1]), np.concatenate([uk, ik])))]

    g = k.size + np.arange(six.shape[0])
    c1, c2, c3, m12, m23, m31 = six.T
    quads = np.stack([
        np.stack([g, m31, c1, m12], axis=1),
        np.stack([g, m12, c2, m23], axis=1),
        np.stack([g, m23, c3, m31], axis=1),
    ], axis=1).reshape(-1, 4)

    weights = bilinear_weights(n, layers, k, j)
    # the mean of the three corners' weights (three row gathers: a (T, 3, 4)
    # gather and mean is several times slower on big templates)
    centroid_weights = weights[six[:, 0]]
    centroid_weights += weights[six[:, 1]]
    centroid_weights += weights[six[:, 2]]
    centroid_weights /= 3.0
    # Each patch numbers its own nodes as one block (interior, then centroids),
    # so most of a quad's node numbers are the block start plus a constant.
    own = np.concatenate([interior, k.size + np.arange(six.shape[0])])
    boundary, block_quads, slots, boundary_columns = block_layout(
        k.size + six.shape[0], corners, sides, own, quads)
    rows = _rows_of(slots)
    tpl = LatticeTemplate(
        n=n, layers=layers, k=k, j=j, weights=weights,
        corners=corners, sides=sides,
        side_divisions=np.array([n, layers, top, layers]),
        interior=interior, centroid_weights=centroid_weights,
        six_node=six, quads=quads, boundary=boundary,
        block_weights=np.concatenate([weights[interior], centroid_weights]),
        block_quads=block_quads, boundary_slots=slots, boundary_columns=boundary_columns,
        side_faces=_side_faces(quads[rows], rows, corners, sides),
    )
    return tpl


@dataclass(frozen=True, eq=False)
class PatchKernel:
    """What refinement needs of one ``(n, L)`` patch shape.

    A patch's own nodes (``n_own`` of them) are numbered as one block; a quad
    node is the block start plus its rank in ``block_quads``, except at the
    ``boundary_slots``, which take the patch boundary node in column
    ``boundary_columns`` of the patch's boundary row: its ``n_boundary``
    nodes are the corners ``N1, N2, N4, N3``, then the inside of each side in
    boundary direction (``side_divisions[s] - 1`` nodes, none for a collapsed
    side).

    Attributes
    ----------
    n, layers, n_own, n_boundary : int
    block_quads : (Q, 4) int32
    boundary_slots, boundary_columns : (S,) int64
        Flat positions in ``block_quads`` and their boundary columns.
    side_divisions : (4,) int64
        ``n, L, n - L, L``.
    side_faces : tuple of 4 (d_s, 2) int64 arrays
        As in :class:`LatticeTemplate`.
    own_weights_t : (4, n_own) float64 or None
        Corner weights of the own nodes (transposed, for :func:`map_nodes`);
        None for the paper's lattice, whose rows are placed in closed form.
    """

    n: int
    layers: int
    n_own: int
    n_boundary: int
    block_quads: np.ndarray
    boundary_slots: np.ndarray
    boundary_columns: np.ndarray
    side_divisions: np.ndarray
    side_faces: tuple
    own_weights_t: np.ndarray | None = None

    def __post_init__(self) -> None:
        _freeze(self)

    def place(self, vertex_xy: np.ndarray, corners: np.ndarray,
              out: np.ndarray) -> np.ndarray:
        """Coordinates of the own nodes of each patch of a group.

        vertex_xy : (V, 2) float64; corners : (G, 4) int, each patch's
        corners N1, N2, N4, N3 as rows of ``vertex_xy``; out : (G, n_own, 2)
        float64, C-contiguous (may be a view into the mesh's points).
        """
        if self.own_weights_t is None:
            _place_lattice(self.n, self.layers, vertex_xy, corners, out)
        else:
            map_nodes(self.own_weights_t, vertex_xy[corners], out=out, transposed=True)
        return out


#: Complex entries of each per-row table in :func:`_place_lattice` (512 kB).
PLACE_CHUNK = 1 << 15


@lru_cache(maxsize=64)
def kernel(n: int, layers: int) -> PatchKernel:
    """The cached :class:`PatchKernel` of the paper's ``(n, L)`` lattice.

    Equal to the block arrays of :func:`template` (the tests check it), but
    computed from closed-form ranks: interior node ``(k, j)`` has rank
    ``R[k] + j - 1`` (``R[k]``: interior nodes below row ``k``), centroid
    ``t`` rank ``interior + t``, and a boundary node is marked by its column.
    """
    if n < 2 or n % 2 or layers < 2 or layers % 2 or layers > n:
        raise ValueError(f"bad lattice shape n={n}, layers={layers}")
    L, top, width = layers, n - layers, n + 1
    rows = np.arange(L + 1)
    row_interior = np.where((rows > 0) & (rows < L), np.maximum(n - rows - 1, 0), 0)
    row_rank = np.concatenate([[0], np.cumsum(row_interior)[:-1]])
    n_interior = int(row_interior.sum())
    # code[k, j]: the rank of an interior node, -(1 + column) of a boundary one
    code = (row_rank[:, None] + np.arange(width)[None, :] - 1).astype(np.int32)
    side_start = 4 + np.concatenate([[0], np.cumsum([n - 1, L - 1, max(top - 1, 0)])])
    t_side = np.arange(1, L)
    code[0, 1:n] = -(1 + side_start[0] + np.arange(n - 1))         # base N1 -> N2
    code[t_side, n - t_side] = -(1 + side_start[1] + t_side - 1)    # N2 -> N4
    t_top = np.arange(1, top)
    code[L, top - t_top] = -(1 + side_start[2] + t_top - 1)         # N4 -> N3
    code[L - t_side, 0] = -(1 + side_start[3] + t_side - 1)         # N3 -> N1
    code[0, 0], code[0, n] = -1, -2
    code[L, 0] = -4
    code[L, top] = -3            # after N3: a triangle's apex is N4's column
    # Six-node triangles band by band, upright (even position p) and inverted
    # (odd) interleaved.  A quad's first node is its centroid (rank
    # n_interior + t); the offsets of its other three in code.ravel() from
    # (2b, p) are, for the three quads: (m31, c1, m12), (m12, c2, m23), (m23, c3, m31).
    shapes = np.array([
        [width, 0, 1, 1, 2, width + 1, width + 1, 2 * width, width],
        [width + 1, 2 * width + 1, 2 * width, 2 * width, 2 * width - 1, width, width, 1,
         width + 1],
    ], dtype=np.int32)
    bands = L // 2
    band_size = 2 * (n // 2 - np.arange(bands)) - 1
    band_first = np.concatenate([[0], np.cumsum(band_size)[:-1]])
    n_six = int(band_size.sum())

    def triangle_codes(table: np.ndarray, b: np.ndarray, p: np.ndarray) -> np.ndarray:
        out = np.empty((b.size, 3, 4), dtype=np.int32)
        out[:, :, 0] = (n_interior + band_first[b] + p)[:, None]
        out[:, :, 1:] = table[shapes[p & 1] + (2 * width * b + p)[:, None]].reshape(-1, 3, 3)
        return out

    # Away from the patch boundary every node is interior, and along a band
    # each of the twelve ranks of a triangle type steps by exactly 2 (columns
    # two apart on the same rows, centroids two apart): fill whole bands from
    # their first two triangles, as if every node were interior ...
    as_interior = (row_rank[:, None] + np.arange(width) - 1).astype(np.int32).ravel()
    first = triangle_codes(as_interior, np.repeat(np.arange(bands), 2),
                           np.tile([0, 1], bands)).reshape(bands, 2, 3, 4)
    block_quads = np.empty((n_six, 3, 4), dtype=np.int32)
    twice = 2 * np.arange(n // 2, dtype=np.int32)[:, None, None]
    for b in range(bands):                     # bands of a few thousand quads each
        m = n // 2 - b
        band_quads = block_quads[band_first[b]:band_first[b] + 2 * m - 1]
        np.add(first[b, 0], twice[:m], out=band_quads[0::2])
        np.add(first[b, 1], twice[:m - 1], out=band_quads[1::2])
    # ... then redo exactly the triangles touching the boundary: the first and
    # last bands, and the two triangles at each end of every band.
    ends = np.stack([np.zeros(bands, np.int64), np.ones(bands, np.int64),
                     band_size - 2, band_size - 1], axis=1).clip(0, (band_size - 1)[:, None])
    edge_b = np.concatenate([np.zeros(band_size[0], np.int64),
                             np.full(band_size[-1], bands - 1), np.repeat(np.arange(bands), 4)])
    edge_p = np.concatenate([np.arange(band_size[0]), np.arange(band_size[-1]), ends.ravel()])
    edge_t = np.unique(band_first[edge_b] + edge_p)
    edge_b = np.searchsorted(band_first, edge_t, side="right") - 1
    exact = triangle_codes(code.ravel(), edge_b, edge_t - band_first[edge_b])
    block_quads[edge_t] = exact
    block_quads = block_quads.reshape(-1, 4)
    marked = np.flatnonzero(exact.ravel() < 0)
    slots = edge_t[marked // 12] * 12 + marked % 12        # sorted, as edge_t is
    columns = -1 - exact.ravel()[marked].astype(np.int64)
    block_quads.ravel()[slots] = 0
    n_boundary = int(side_start[3]) + L - 1    # a triangle lists its apex twice
    # side faces from the boundary rows, in pseudo local ids: a boundary node
    # is its column, an own node n_boundary + rank
    quad_rows = _rows_of(slots)
    sub = block_quads[quad_rows].astype(np.int64) + n_boundary
    at = np.searchsorted(quad_rows, slots // 4) * 4 + slots % 4
    sub.ravel()[at] = columns
    corner_ids = np.array([0, 1, 2, 2 if top == 0 else 3])
    side_ids = tuple(np.arange(side_start[s], side_start[s] + max(d - 1, 0))
                     for s, d in enumerate((n, L, top, L)))
    return PatchKernel(
        n=n, layers=L, n_own=n_interior + n_six, n_boundary=n_boundary,
        block_quads=block_quads, boundary_slots=slots, boundary_columns=columns,
        side_divisions=np.array([n, L, top, L]),
        side_faces=_side_faces(sub, quad_rows, corner_ids, side_ids),
    )


def _place_lattice(n: int, layers: int, vertex_xy: np.ndarray, corners: np.ndarray,
                   out: np.ndarray) -> None:
    """The paper's own nodes of each patch, row by row in closed form.

    On lattice row ``k`` the bilinear map is linear in the column ``j``:
    ``P(k, j) = S_k + d_k j`` from the row's start ``S_k`` on ``N1 N3`` with
    step ``d_k`` towards its end on ``N2 N4``.  So each interior row, and each
    band's upright and inverted centroids (the mean of three row points), is
    an arithmetic progression: written straight into ``out`` one row at a
    time for all patches at once, reading no per-node table.  Points are
    complex numbers here (``x + iy``, a view of ``out``) so one operation
    covers both coordinates; multiplying by a real column index stays exact
    per coordinate.
    """
    g = corners.shape[0]
    own = out.view(np.complex128).reshape(g, -1)                # (G, n_own)
    xy = vertex_xy.view(np.complex128).ravel() if vertex_xy.flags.c_contiguous \
        else vertex_xy[:, 0] + 1j * vertex_xy[:, 1]             # (V,) x + iy
    # patches in chunks, so the corners and per-row tables (chunk, L + 1)
    # stay in cache when there are many small patches
    per_chunk = max(1, PLACE_CHUNK // (layers + 1))
    for p0 in range(0, g, per_chunk):
        chunk = slice(p0, p0 + per_chunk)
        _place_rows(n, layers, xy[corners[chunk]], own[chunk])


def _place_rows(n: int, L: int, c: np.ndarray, own: np.ndarray) -> None:
    """:func:`_place_lattice` for one chunk: corners c (G, 4) and own nodes
    (G, n_own), complex128."""
    if n == 2:          # one own node: the centroid (many small patches)
        own[:, 0] = (c[:, 0] + c[:, 1] + c[:, 3]) * (1.0 / 3.0)
        return
    s = np.arange(L + 1) / L
    start = np.multiply.outer(c[:, 0], 1 - s) + np.multiply.outer(c[:, 3], s)
    end = np.multiply.outer(c[:, 1], 1 - s) + np.multiply.outer(c[:, 2], s)
    step = (end - start) / np.maximum(n - np.arange(L + 1), 1)   # (G, L + 1)
    column = np.arange(n + 1, dtype=np.float64)
    rank = 0
    for k in range(1, L):                       # rows, vectorised over patches
        m = n - k - 1
        if m > 0:
            seg = own[:, rank:rank + m]
            np.multiply(step[:, k, None], column[None, 1:m + 1], out=seg)
            seg += start[:, k, None]
            rank += m
    third = 1.0 / 3.0
    for b in range(L // 2):                     # bands of six-node triangles
        k0, k2 = 2 * b, 2 * b + 2
        m = n // 2 - b
        s0, s2, d0, d2 = start[:, k0], start[:, k2], step[:, k0], step[:, k2]
        # upright i: corners (k0, 2i), (k0, 2i + 2), (k2, 2i)
        seg = own[:, rank:rank + 2 * m - 1:2]
        np.multiply(((4 * d0 + 2 * d2) * third)[:, None], column[None, :m], out=seg)
        seg += ((2 * s0 + s2 + 2 * d0) * third)[:, None]
        # inverted i: corners (k2, 2i + 2), (k2, 2i), (k0, 2i + 2)
        if m > 1:
            seg = own[:, rank + 1:rank + 2 * m - 1:2]
            np.multiply(((4 * d2 + 2 * d0) * third)[:, None], column[None, :m - 1],
                        out=seg)
            seg += ((2 * s2 + s0 + 2 * d2 + 2 * d0) * third)[:, None]
        rank += 2 * m - 1


def _rows_of(slots: np.ndarray) -> np.ndarray:
    """The quads (rows) holding the given flat slots (sorted) of a (Q, 4) array."""
    rows = slots // 4
    return rows[np.r_[True, rows[1:] != rows[:-1]]] if rows.size else rows


def _side_faces(sub: np.ndarray, rows: np.ndarray, corners: np.ndarray,
                sides: tuple) -> tuple:
    """(local quad, local side) of every division of each patch side.

    ``sub`` (R, 4) are the local nodes of the quads ``rows`` (R,) that touch
    the patch boundary (a big template has millions of others).  The quads
    are counter-clockwise, so the patch boundary's directed edges are quad
    edges in the same direction: look each one up among them.
    """
    size = int(sub.max()) + 1
    directed = (sub * size + np.roll(sub, -1, axis=1)).ravel()   # row 4q + k
    order = np.argsort(directed)
    out = []
    for s in range(4):
        chain = np.concatenate([[corners[s]], sides[s], [corners[(s + 1) % 4]]])
        if chain[0] == chain[-1]:                  # a triangle's collapsed top
            out.append(np.zeros((0, 2), dtype=np.int64))
            continue
        wanted = chain[:-1] * size + chain[1:]
        found = order[np.searchsorted(directed, wanted, sorter=order)]
        assert (directed[found] == wanted).all(), "side edge not in any quad"
        out.append(np.stack([rows[found // 4], found % 4], axis=1).astype(np.int64))
    return tuple(out)


def block_layout(n_local: int, corners: np.ndarray, sides, own: np.ndarray,
                 quads: np.ndarray):
    """How a template's quads read a patch whose own nodes are one numbered block.

    ``own`` lists the local indices of the patch's own nodes in block order;
    every other local node is on the patch boundary (``corners``, then the
    inside of each side).  Returns ``(boundary (B,), block_quads (Q, 4),
    boundary_slots (S,), boundary_columns (S,))``, all int64, as documented in
    :class:`LatticeTemplate`.
    """
    boundary = np.concatenate([corners, *sides])
    rank = np.full(n_local, -1, dtype=np.int64)
    rank[own] = np.arange(own.size)
    column = np.full(n_local, -1, dtype=np.int64)
    column[boundary[::-1]] = np.arange(boundary.size)[::-1]   # first column wins
    block_quads = rank[quads]
    slots = np.flatnonzero(block_quads.ravel() < 0)
    boundary_columns = column[quads.ravel()[slots]]
    block_quads[block_quads < 0] = 0
    # int32: local ranks are small, and the mesher adds them to int32 starts
    # (an int64 template would be converted on every group)
    return boundary, block_quads.astype(np.int32), slots, boundary_columns


def map_nodes(weights: np.ndarray, corners: np.ndarray,
              out: np.ndarray | None = None, block: int = 1 << 14,
              transposed: bool = False) -> np.ndarray:
    """Coordinates of template nodes in each patch of a group.

    weights : (nl, 4) float64, or (4, nl) C-contiguous when ``transposed``;
    corners : (G, 4, 2) float64 (N1, N2, N4, N3); out : (G, nl, 2) float64,
    optional (may be a view into the mesh's points).  Returns ``out``.

    Works one coordinate at a time in blocks of about ``block`` nodes: inner
    loops run along the nodes (an inner axis of length 2 would make numpy's
    loops crawl), the temporaries stay in cache and are reused (fresh large
    temporaries cost more in page faults than in arithmetic), and there is no
    BLAS (on small blocks with two OpenBLAS threads a matmul is many times slower).
    """
    w_t = weights if transposed else np.ascontiguousarray(weights.T)   # (4, nl)
    g, nl = corners.shape[0], w_t.shape[1]
    if out is None:
        out = np.empty((g, nl, 2), dtype=np.float64)
    if g == 0 or nl == 0:
        return out
    nodes_per = min(nl, block)
    patches_per = max(1, block // nodes_per)
    acc = np.empty((patches_per, nodes_per), dtype=np.float64)
    term = np.empty_like(acc)
    for p0 in range(0, g, patches_per):                   # blocks, not patches or nodes
        c = corners[p0:p0 + patches_per]
        for n0 in range(0, nl, nodes_per):
            w = w_t[:, n0:n0 + nodes_per]
            for d in range(2):
                o = out[p0:p0 + patches_per, n0:n0 + nodes_per, d]
                a, t = acc[:o.shape[0], :o.shape[1]], term[:o.shape[0], :o.shape[1]]
                np.multiply(w[0][None, :], c[:, 0, d, None], out=a)
                for k in range(1, 4):
                    np.multiply(w[k][None, :], c[:, k, d, None], out=t)
                    a += t
                o[...] = a
    return out
