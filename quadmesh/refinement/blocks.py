"""The ``blocks`` refinement: each coarse piece split once into structured grids.

The paper's scheme (:mod:`quadmesh.lattice`) makes every six-node triangle a
scaled copy of its coarse triangle, so every interior lattice node has six
quads around it and every centroid three: whatever the node positions, the
corner angles at a lattice node average 60 degrees, and the mean scaled
Jacobian of the mesh cannot exceed ``sin 60 = 0.866`` (see
``docs/quality.md``).  This scheme keeps the same coarse patches and the same
boundary divisions but puts the irregular nodes only where they must be:

* a **triangle** (divisions ``n``) is split once into its three quads around
  the centroid ``G`` (corners ``n_i``, edge midpoints ``M_ij``), and each
  quad is a structured ``(n/2) x (n/2)`` grid::

          n3
          | \\
        M31   M23          blocks [n1, M12, G, M31], [n2, M23, G, M12],
          |  G  \\                 [n3, M31, G, M23]
          n1 - M12 - n2

* a **trapezium** (base ``n``, sides ``L``, top ``t = n - L``) is a
  ``(t/2) x L`` parallelogram, a triangle with ``L`` divisions on every side
  (split as above) and a second ``(t/2) x L`` parallelogram::

        N3 ---- T ---- N4
        |      / \\      \\
        |     /   \\      \\
        N1 - B1 --- B2 --- N2          (B1 B2 T: the middle triangle)

* a **quad** (shape ``(n, 0)``: a mesh file's quadrilateral, ``n`` divisions
  on every side) is one structured ``n x n`` block, in this scheme and in the
  paper's (which has no split of its own for a quadrilateral)::

        N3 ------- N4
        |          |          block [N1, N2, N4, N3]
        N1 ------- N2

Only the coarse vertices (as many quads as coarse patches there) and the
triangle centroids (three) are irregular.  A triangle gives ``3 (n/2)^2``
quads, as in the paper; a trapezium gives ``t L + 3 L^2 / 4``.

Everything is laid out in the lattice coordinates ``(k, j)`` of
:mod:`quadmesh.lattice` (row ``k`` from the base, column ``j`` along it) and
mapped to the plane with the same corner weights, so a block template plugs
into :func:`quadmesh.mesher.refine` exactly where a lattice template does.
Block sides are straight in lattice coordinates and uniformly divided; each
block's interior is the bilinear interpolation of its corners.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from .lattice import (LatticeTemplate, PatchKernel, _rows_of, _side_faces, bilinear_weights,
    block_layout)


def quad_count(n, layers):
    """Quads of one patch: ``3 (n/2)^2`` for a triangle (``L = n``), ``n^2`` for a
    quad (``L = 0``), else ``tL + 3L^2/4``."""
    n = np.asarray(n)
    layers = np.asarray(layers)
    tri = 3 * (n // 2) ** 2
    trap = (n - layers) * layers + 3 * (layers // 2) ** 2
    return np.where(layers == n, tri, np.where(layers == 0, n * n, trap))


def interior_node_count(n, layers):
    """Nodes strictly inside one patch: ``1 + quads - boundary/2`` (a disk).

    The boundary has ``3n`` edges for a triangle, ``4n`` for a quad and
    ``2n + L`` for a trapezium; Euler's formula for a quad-meshed disk gives
    the rest (``(n - 1)^2`` for a quad).
    """
    n = np.asarray(n)
    layers = np.asarray(layers)
    boundary = np.where(layers == n, 3 * n, np.where(layers == 0, 4 * n, 2 * n + layers))
    return 1 + quad_count(n, layers) - boundary // 2


class _Layout:
    """Block vertices, block edges and blocks, numbered as they are added."""

    def __init__(self) -> None:
        self.kj: list[tuple[float, float]] = []
        self.edges: dict[tuple[int, int], int] = {}   # (a, b) a < b -> divisions
        self.blocks: list[tuple[list[list[int]], int, int]] = []

    def vertex(self, k: float, j: float) -> int:
        self.kj.append((float(k), float(j)))
        return len(self.kj) - 1

    def chain(self, *vertices: int, divisions: int) -> list[int]:
        """A straight block side through ``vertices``, split evenly between them."""
        parts = len(vertices) - 1
        for a, b in zip(vertices[:-1], vertices[1:]):
            d = divisions // parts
            key = (min(a, b), max(a, b))
            if self.edges.setdefault(key, d) != d:
                raise AssertionError("block edge with two division counts")
        return list(vertices)

    def block(self, bottom: list[int], right: list[int], top: list[int],
              left: list[int], du: int, dv: int) -> None:
        """A structured ``du x dv`` block; sides as chains, counter-clockwise."""
        self.blocks.append(([bottom, right, top, left], du, dv))


def _triangle(lay: _Layout, p1: int, p2: int, p3: int, m12: int, m23: int,
              m31: int, h: int) -> None:
    """The three ``h x h`` blocks of a triangle, given its corners and midpoints."""
    k = (lay.kj[p1][0] + lay.kj[p2][0] + lay.kj[p3][0]) / 3
    j = (lay.kj[p1][1] + lay.kj[p2][1] + lay.kj[p3][1]) / 3
    g = lay.vertex(k, j)
    for c, m_next, m_prev in ((p1, m12, m31), (p2, m23, m12), (p3, m31, m23)):
        lay.block(lay.chain(c, m_next, divisions=h), lay.chain(m_next, g, divisions=h),
                  lay.chain(g, m_prev, divisions=h), lay.chain(m_prev, c, divisions=h),
                  h, h)


def _layout(n: int, layers: int) -> tuple[_Layout, list[list[int]]]:
    """The blocks of one patch and its four sides as vertex chains."""
    lay = _Layout()
    if layers == 0:                                  # a quad: one n x n block
        n1, n2, n4, n3 = (lay.vertex(k, j) for k, j in ((0, 0), (0, n), (n, n), (n, 0)))
        lay.block(lay.chain(n1, n2, divisions=n), lay.chain(n2, n4, divisions=n),
                  lay.chain(n4, n3, divisions=n), lay.chain(n3, n1, divisions=n), n, n)
        return lay, [[n1, n2], [n2, n4], [n4, n3], [n3, n1]]
    if layers == n:
        h = n // 2
        p1, p2, p3 = lay.vertex(0, 0), lay.vertex(0, n), lay.vertex(n, 0)
        m12, m23, m31 = lay.vertex(0, h), lay.vertex(h, h), lay.vertex(h, 0)
        _triangle(lay, p1, p2, p3, m12, m23, m31, h)
        sides = [[p1, m12, p2], [p2, m23, p3], [], [p3, m31, p1]]
        return lay, sides
    L, a, l = layers, (n - layers) // 2, layers // 2
    n1, n2 = lay.vertex(0, 0), lay.vertex(0, n)
    n4, n3 = lay.vertex(L, n - L), lay.vertex(L, 0)
    b1, bm, b2 = lay.vertex(0, a), lay.vertex(0, a + l), lay.vertex(0, a + L)
    top = lay.vertex(L, a)
    s, r = lay.vertex(l, a), lay.vertex(l, a + l)    # middle triangle's side midpoints
    # left parallelogram N1 B1 T N3, right parallelogram B2 N2 N4 T
    lay.block(lay.chain(n1, b1, divisions=a), lay.chain(b1, s, top, divisions=L),
              lay.chain(top, n3, divisions=a), lay.chain(n3, n1, divisions=L), a, L)
    lay.block(lay.chain(b2, n2, divisions=a), lay.chain(n2, n4, divisions=L),
              lay.chain(n4, top, divisions=a), lay.chain(top, r, b2, divisions=L), a, L)
    _triangle(lay, b1, b2, top, bm, r, s, l)
    sides = [[n1, b1, bm, b2, n2], [n2, n4], [n4, top, n3], [n3, n1]]
    return lay, sides


def _edge_ids(lay: _Layout, first: dict, a: int, b: int) -> np.ndarray:
    """Local ids of the nodes strictly inside block edge ``a -> b``, in that direction."""
    key = (min(a, b), max(a, b))
    d = lay.edges[key]
    ids = first[key] + np.arange(d - 1)
    return ids if a < b else ids[::-1]


def _chain_ids(lay: _Layout, first: dict, chain: list[int]) -> np.ndarray:
    """Local ids along a chain, both end vertices included."""
    parts = [np.array([chain[0]])]
    for a, b in zip(chain[:-1], chain[1:]):
        parts += [_edge_ids(lay, first, a, b), np.array([b])]
    return np.concatenate(parts).astype(np.int64)


@lru_cache(maxsize=64)
def _blocks(n: int, layers: int):
    """Lattice coordinates (nl, 2) of the local nodes, the block grids (tuple of
    (dv + 1, du + 1) local-id arrays, ``grid[q, p]``), the corners (4,) and sides."""
    if n < 2 or n % 2 or (layers < 2 and layers != 0) or layers % 2 or layers > n:
        raise ValueError(f"bad patch shape n={n}, layers={layers}")
    lay, side_chains = _layout(n, layers)
    kj = [np.array(lay.kj, dtype=np.float64)]
    count = len(lay.kj)
    first = {}
    for (a, b), d in lay.edges.items():     # a handful of block edges
        first[(a, b)] = count
        t = (np.arange(1, d) / d)[:, None]
        kj.append(kj[0][a] + (kj[0][b] - kj[0][a]) * t)
        count += d - 1
    grids = []
    for sides, du, dv in lay.blocks:         # at most five blocks
        bottom, right, top, left = (_chain_ids(lay, first, c) for c in sides)
        grid = np.empty((dv + 1, du + 1), dtype=np.int64)
        grid[0, :] = bottom
        grid[:, du] = right
        grid[dv, :] = top[::-1]
        grid[:, 0] = left[::-1]
        inner = (du - 1) * (dv - 1)
        grid[1:dv, 1:du] = (count + np.arange(inner)).reshape(dv - 1, du - 1)
        count += inner
        c = kj[0][[sides[0][0], sides[1][0], sides[2][0], sides[3][0]]]
        u = (np.arange(1, du) / du)[None, :, None]
        v = (np.arange(1, dv) / dv)[:, None, None]
        inside = ((1 - u) * (1 - v) * c[0] + u * (1 - v) * c[1] + u * v * c[2]
                  + (1 - u) * v * c[3])
        kj.append(inside.reshape(-1, 2))
        grid.setflags(write=False)
        grids.append(grid)
    corners = np.array([side_chains[0][0], side_chains[1][0], side_chains[1][-1],
                        side_chains[3][0]], dtype=np.int64)
    sides = tuple(_chain_ids(lay, first, c)[1:-1] if c else np.zeros(0, np.int64)
                  for c in side_chains)
    return np.concatenate(kj), tuple(grids), corners, sides


def side_divisions(n: int, layers: int) -> np.ndarray:
    """Divisions (4,) of sides ``N1N2, N2N4, N4N3, N3N1`` of an ``(n, L)`` patch:
    ``n, L, n - L, L``, and ``n`` on every side of a quad (``L = 0``)."""
    if layers == 0:
        return np.array([n, n, n, n])
    return np.array([n, layers, n - layers, layers])


@lru_cache(maxsize=64)
def template(n: int, layers: int) -> LatticeTemplate:
    """The cached template of one ``(n, L)`` patch in the blocks scheme.

    A :class:`~quadmesh.lattice.LatticeTemplate` with no six-node triangles:
    ``k, j`` are the (float) lattice coordinates of every local node, which
    come as the block vertices (patch corners, edge points, centroids), then
    the inner nodes of each block edge, then each block's inner nodes
    row-major; the patch's own nodes (``block_weights``, ``block_quads``) are
    its ``interior`` nodes in that order.
    """
    kj, grids, corners, sides = _blocks(n, layers)
    k, j = kj[:, 0], kj[:, 1]
    quads = np.concatenate([np.stack([g[:-1, :-1], g[:-1, 1:], g[1:, 1:], g[1:, :-1]],
                                     axis=-1).reshape(-1, 4) for g in grids])
    on_boundary = np.zeros(k.size, dtype=bool)
    on_boundary[corners] = True
    for side in sides:
        on_boundary[side] = True
    interior = np.flatnonzero(~on_boundary)
    weights = bilinear_weights(n, layers, k, j)
    boundary, block_quads, slots, columns = block_layout(k.size, corners, sides,
                                                         interior, quads)
    rows = _rows_of(slots)
    return LatticeTemplate(
        n=n, layers=layers, k=k, j=j, weights=weights, corners=corners, sides=sides,
        side_divisions=side_divisions(n, layers), interior=interior,
        centroid_weights=np.zeros((0, 4)), six_node=np.zeros((0, 6), dtype=np.int64),
        quads=quads, boundary=boundary, block_weights=weights[interior],
        block_quads=block_quads, boundary_slots=slots, boundary_columns=columns,
        side_faces=_side_faces(quads[rows], rows, corners, sides),
    )


@lru_cache(maxsize=64)
def kernel(n: int, layers: int) -> PatchKernel:
    """What refinement needs of the blocks ``(n, L)`` template (see
    :class:`~quadmesh.lattice.PatchKernel`); own nodes placed by their weights."""
    tpl = template(n, layers)
    return PatchKernel(
        n=n, layers=layers, n_own=int(tpl.interior.size), n_boundary=int(tpl.boundary.size),
        block_quads=tpl.block_quads, boundary_slots=tpl.boundary_slots,
        boundary_columns=tpl.boundary_columns, side_divisions=tpl.side_divisions,
        side_faces=tpl.side_faces,
        own_weights_t=np.ascontiguousarray(tpl.block_weights.T),
    )


@lru_cache(maxsize=16)
def prolongation(n: int, layers: int, ratio: int) -> tuple[np.ndarray, np.ndarray]:
    """The ``(n, L)`` template's nodes as points of the ``(n/r, L/r)`` template's cells.

    The blocks scheme is nested: with ``r`` times the divisions, every block
    grid is its coarse grid with each cell cut into ``r x r``.  Returns
    ``nodes`` (nl, 4) int64, the coarse local nodes of the cell each fine
    local node lies in, and ``weights`` (nl, 4) float64, its bilinear weights
    there: a fine node's position is the weighted sum of those coarse nodes.
    """
    if ratio < 1 or n % ratio or layers % ratio:
        raise ValueError(f"ratio {ratio} does not divide n={n}, layers={layers}")
    _, fine, _, _ = _blocks(n, layers)
    _, coarse, _, _ = _blocks(n // ratio, layers // ratio)
    nl = template(n, layers).lattice_nodes
    nodes = np.zeros((nl, 4), dtype=np.int64)
    weights = np.zeros((nl, 4))
    for f, c in zip(fine, coarse):           # the same blocks, in the same order
        dv, du = (np.array(c.shape) - 1)
        q, p = np.meshgrid(np.arange(f.shape[0]), np.arange(f.shape[1]), indexing="ij")
        cp = np.minimum(p // ratio, du - 1)
        cq = np.minimum(q // ratio, dv - 1)
        u = p / ratio - cp
        v = q / ratio - cq
        ids = f.ravel()
        nodes[ids] = np.stack([c[cq, cp], c[cq, cp + 1], c[cq + 1, cp + 1],
                               c[cq + 1, cp]], axis=-1).reshape(-1, 4)
        weights[ids] = np.stack([(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v],
                                axis=-1).reshape(-1, 4)
    nodes.setflags(write=False)
    weights.setflags(write=False)
    return nodes, weights
