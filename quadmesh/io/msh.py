"""Gmsh MSH files (4.1 and 2.2, binary) with physical groups, written by numpy.

meshio 5.3.5 cannot write what a solver needs here: its 4.1 writer derives the
entities from one entity per node, so boundary line elements cannot have
their own curves, an element cannot be in two physical groups, and its
writers drop ``cell_sets``.  The format is simple, so quadmesh writes it.

Physical groups (:func:`physical_groups`; the same tags everywhere)
    regions      dimension 2, tags ``1 .. R`` in order of first use;
    boundaries   dimension 1, tags ``R + 1 ..`` in set order (loops, crack
                 faces, the case's), each a set of line elements (2- or
                 3-node, matching the quads) in boundary order;
    node groups  dimension 0, tags after the boundaries: point elements.

Element tags: quads ``1 .. M`` (as in every other format), then the line
elements, then the point elements.  Node tags are ``1 .. N``.

Entities
    4.1  one surface per region; one curve per distinct combination of
         boundary sets (a side in ``outer`` and ``left`` is written once, on
         a curve carrying both physical tags, as Gmsh itself writes); one
         point per node of a node group.  All nodes are listed on surface 1
         (an entity's nodes need not be its elements' nodes).
    2.2  an element carries one physical tag, so a side in two sets is
         written twice, each copy on the elementary entity of its set (one
         entity per physical group, so Gmsh counts every group right).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import BinaryIO

import numpy as np

from ..mesh import QuadMesh

#: Gmsh element type numbers.
QUAD_TYPE = {4: 3, 8: 16, 9: 10}
LINE_TYPE = {4: 1, 8: 8, 9: 8}
POINT_TYPE = 15

_CHUNK = 1 << 16        # rows per binary write (bounds the temporaries)


@dataclass(frozen=True)
class PhysicalGroup:
    dim: int
    tag: int
    name: str


def physical_groups(mesh: QuadMesh) -> list[PhysicalGroup]:
    """Regions (dim 2), boundary sets (dim 1), node groups (dim 0), tags from 1."""
    names = [(2, n) for n in mesh.region_names] + [(1, n) for n in mesh.boundary_sets] \
        + [(0, n) for n in mesh.node_sets]
    return [PhysicalGroup(dim, tag, name) for tag, (dim, name) in enumerate(names, start=1)]


def write_msh(fh: BinaryIO, mesh: QuadMesh, version: str,
              element_data: Mapping[str, np.ndarray] | None = None,
              progress: Callable[[int], None] | None = None) -> None:
    """Write ``mesh`` as binary MSH ``version`` ("4.1" or "2.2") to ``fh``.

    ``element_data`` (name -> (M,) float64, one value per quad) become
    ``$ElementData`` views, which Gmsh shows as post-processing views and
    meshio reads as cell data; the boundary line and node-group point
    elements carry the value of a quad they belong to.  ``progress(rows)`` is
    told of every chunk of nodes and of quads written.
    """
    progress = progress or (lambda rows: None)
    groups = physical_groups(mesh)
    fh.write(f"$MeshFormat\n{version} 1 8\n".encode())
    fh.write(np.array([1], dtype=np.int32).tobytes() + b"\n$EndMeshFormat\n")
    fh.write(f"$PhysicalNames\n{len(groups)}\n".encode())
    fh.write("".join(f'{g.dim} {g.tag} "{g.name}"\n' for g in groups).encode())
    fh.write(b"$EndPhysicalNames\n")
    if version == "4.1":
        sources = _write_41(fh, mesh, groups, progress)
    elif version == "2.2":
        sources = _write_22(fh, mesh, groups, progress)
    else:  # pragma: no cover - io checks the version first
        raise ValueError(f"unknown MSH version {version!r}")
    if element_data:
        # Every element gets a value (meshio reads a view only if it covers
        # them all): a line or point element takes the value of its quad.
        lines, nodes = sources
        quad_of_node = np.empty(mesh.n_nodes, dtype=np.int64)
        quad_of_node[mesh.quads.ravel()] = np.repeat(np.arange(mesh.n_quads), 4)
        extra = np.concatenate([lines, quad_of_node[nodes]]).astype(np.int64)
        for name, values in element_data.items():
            _write_element_data(fh, name, np.concatenate([values, values[extra]]))


def _write_element_data(fh: BinaryIO, name: str, values: np.ndarray) -> None:
    """One ``$ElementData`` view: a value per element, binary (int tag, double)."""
    m = values.shape[0]
    fh.write(f'$ElementData\n1\n"{name}"\n1\n0.0\n3\n0\n1\n{m}\n'.encode())
    rows = np.empty(min(_CHUNK, m), dtype=[("tag", np.int32), ("value", np.float64)])
    for lo in range(0, m, _CHUNK):
        block = rows[:min(_CHUNK, m - lo)]
        block["tag"] = np.arange(lo + 1, lo + 1 + block.shape[0])
        block["value"] = values[lo:lo + block.shape[0]]
        fh.write(block.tobytes())
    fh.write(b"\n$EndElementData\n")


# --------------------------------------------------------------------------
# 4.1


def _write_41(fh: BinaryIO, mesh: QuadMesh, groups: list[PhysicalGroup],
              progress: Callable[[int], None]):
    """Write the 4.1 body; return the quad of each line element and the node of
    each point element, in element tag order."""
    size_t, c_int = np.dtype("<u8"), np.dtype("<i4")
    n_regions = len(mesh.region_names)
    boundary_tag = {g.name: g.tag for g in groups if g.dim == 1}
    node_tag = {g.name: g.tag for g in groups if g.dim == 0}
    curves = _curves(mesh, [boundary_tag[n] for n in mesh.boundary_sets])
    points = _point_entities(mesh, [node_tag[n] for n in mesh.node_sets])
    elements = mesh.elements
    regions = mesh.regions
    xy = mesh.points

    def bbox(nodes: np.ndarray) -> np.ndarray:
        """Bounding box of the points of ``nodes`` (any shape), in blocks:
        gathering every quad's coordinates at once would cost 64 bytes a quad."""
        flat = nodes.ravel()
        if flat.size == 0:
            return np.zeros(6)
        lo, hi = [np.inf, np.inf], [-np.inf, -np.inf]
        for a in range(0, flat.size, 16 * _CHUNK):
            block = flat[a:a + 16 * _CHUNK]
            for d in range(2):
                c = xy[block, d]
                lo[d], hi[d] = min(lo[d], c.min()), max(hi[d], c.max())
        return np.array([lo[0], lo[1], 0.0, hi[0], hi[1], 0.0])

    def whole_bbox() -> np.ndarray:
        from ..topology.geometry import bounding_box

        lo, hi = bounding_box(xy)
        return np.array([lo[0], lo[1], 0.0, hi[0], hi[1], 0.0])

    # $Entities: points, curves, surfaces (each with its physical tags)
    out = [np.array([len(points), len(curves), n_regions, 0], dtype=size_t).tobytes()]
    for tag, (node, physicals) in enumerate(points, start=1):
        out += [np.array([tag], c_int).tobytes(),
                np.array([xy[node, 0], xy[node, 1], 0.0]).tobytes(),
                np.array([len(physicals)], size_t).tobytes(),
                np.array(physicals, c_int).tobytes()]
    for tag, (sides, physicals) in enumerate(curves, start=1):
        out += [np.array([tag], c_int).tobytes(), bbox(mesh.side_nodes(sides)).tobytes(),
                np.array([len(physicals)], size_t).tobytes(),
                np.array(physicals, c_int).tobytes(), np.array([0], size_t).tobytes()]
    # One region (the usual case) is every quad: no index arrays, no copies.
    region_quads = [None] if n_regions == 1 else \
        [np.flatnonzero(regions == r) for r in range(n_regions)]
    for r in range(n_regions):
        box = whole_bbox() if n_regions == 1 else bbox(mesh.quads[region_quads[r]])
        out += [np.array([r + 1], c_int).tobytes(), box.tobytes(),
                np.array([1], size_t).tobytes(), np.array([r + 1], c_int).tobytes(),
                np.array([0], size_t).tobytes()]
    fh.write(b"$Entities\n" + b"".join(out) + b"\n$EndEntities\n")

    # $Nodes: one block on surface 1
    n = mesh.n_nodes
    fh.write(b"$Nodes\n" + np.array([1, n, 1, n], size_t).tobytes()
             + np.array([2, 1, 0], c_int).tobytes() + np.array([n], size_t).tobytes())
    tags = np.arange(1, min(_CHUNK, n) + 1, dtype=size_t)
    for lo in range(0, n, _CHUNK):
        block = tags[:min(_CHUNK, n - lo)]
        fh.write(memoryview(block + np.uint64(lo)).cast("B"))
    xyz = np.zeros((min(_CHUNK, n), 3), dtype="<f8")          # z stays 0
    for lo in range(0, n, _CHUNK):
        block = xyz[:min(_CHUNK, n - lo)]
        block[:, :2] = xy[lo:lo + _CHUNK]
        fh.write(memoryview(block).cast("B"))
        progress(block.shape[0])
    fh.write(b"\n$EndNodes\n")

    # $Elements: quads by region, then curves, then points
    npe = mesh.nodes_per_element
    blocks = [(2, r + 1, QUAD_TYPE[npe], _AllRows(elements.shape[0]) if q is None else q,
               elements if q is None else elements[q]) for r, q in enumerate(region_quads)]
    line_tag = mesh.n_quads + 1
    lines = []
    for c, (sides, _) in enumerate(curves, start=1):
        tags = np.arange(line_tag, line_tag + sides.shape[0])
        lines.append((1, c, LINE_TYPE[npe], tags - 1, mesh.side_nodes(sides)))
        line_tag += sides.shape[0]
    pts = [(0, p, POINT_TYPE, np.array([line_tag + p - 2]), np.array([[node]]))
           for p, (node, _) in enumerate(points, start=1)]
    blocks += lines + pts
    total = sum(b[3].size for b in blocks)
    fh.write(b"$Elements\n" + np.array([len(blocks), total, 1, max(total, 1)],
                                       size_t).tobytes())
    for dim, entity, etype, index, nodes in blocks:
        fh.write(np.array([dim, entity, etype], c_int).tobytes()
                 + np.array([index.size], size_t).tobytes())
        # rows (tag, node tags...) as size_t, filled in place chunk by chunk
        rows = np.empty((min(_CHUNK, index.size), 1 + nodes.shape[1]), dtype=size_t)
        first_tags = np.arange(1, rows.shape[0] + 1, dtype=size_t)
        for lo in range(0, index.size, _CHUNK):
            block = rows[:min(_CHUNK, index.size - lo)]
            # 1-based tags, each column in one pass (no second pass adding 1)
            if isinstance(index, _AllRows):
                np.add(first_tags[:block.shape[0]], np.uint64(lo), out=block[:, 0])
            else:
                np.add(index[lo:lo + _CHUNK], 1, out=block[:, 0], casting="unsafe")
            np.add(nodes[lo:lo + _CHUNK], 1, out=block[:, 1:], casting="unsafe")
            fh.write(memoryview(block).cast("B"))
            if dim == 2:
                progress(block.shape[0])
    fh.write(b"\n$EndElements\n")
    return (np.concatenate([np.zeros(0, np.int64)] + [sides[:, 0] for sides, _ in curves]),
            np.array([node for node, _ in points], dtype=np.int64))


def _curves(mesh: QuadMesh, tags: list[int]) -> list[tuple[np.ndarray, list[int]]]:
    """Group the boundary sides by the sets they are in: [(sides (K, 2), tags)].

    Curves are ordered by first appearance (sets in order, each in boundary
    order), and so are the sides on each curve.
    """
    sets = list(mesh.boundary_sets.values())
    if not sets:
        return []
    sides = np.concatenate(sets)
    which = np.repeat(np.arange(len(sets)), [len(s) for s in sets])
    key = sides[:, 0] * 4 + sides[:, 1]
    uniq, first, inverse = np.unique(key, return_index=True, return_inverse=True)
    member = np.zeros((uniq.size, len(sets)), dtype=bool)
    member[inverse.ravel(), which] = True
    if len(sets) <= 62:
        # each side's sets as the bits of one integer: a 1-D unique (the
        # rows' unique, axis=0, sorts them as opaque records, ~20x slower)
        code = member.astype(np.int64) @ (np.int64(1) << np.arange(len(sets), dtype=np.int64))
        codes, curve_of = np.unique(code, return_inverse=True)
        signatures = (codes[:, None] >> np.arange(len(sets))) & 1 == 1
    else:
        signatures, curve_of = np.unique(member, axis=0, return_inverse=True)
    curve_of = curve_of.ravel()
    # order curves, and sides on a curve, by where a side first appears
    order = np.argsort(first, kind="stable")
    seen = curve_of[order]
    _, first_curve = np.unique(seen, return_index=True)
    curve_rank = np.empty(signatures.shape[0], dtype=np.int64)
    curve_rank[np.argsort(first_curve)] = np.arange(signatures.shape[0])
    out = []
    for c in np.argsort(curve_rank):                  # curves: a handful
        rows = order[seen == c]
        out.append((sides[first[rows]], [tags[s] for s in np.flatnonzero(signatures[c])]))
    return out


def _point_entities(mesh: QuadMesh, tags: list[int]) -> list[tuple[int, list[int]]]:
    """One point entity per node of a node group: [(node, physical tags)]."""
    out: dict[int, list[int]] = {}
    for tag, nodes in zip(tags, mesh.node_sets.values()):
        for node in nodes.tolist():                   # coarse points: a handful
            out.setdefault(node, []).append(tag)
    return list(out.items())


# --------------------------------------------------------------------------
# 2.2


class _AllRows:
    """Stands for ``np.arange(n)`` in an element block without allocating it."""

    def __init__(self, n: int) -> None:
        self.size = n

    def __getitem__(self, rows: slice) -> np.ndarray:
        return np.arange(*rows.indices(self.size))


def _write_22(fh: BinaryIO, mesh: QuadMesh, groups: list[PhysicalGroup],
              progress: Callable[[int], None]):
    """Write the 2.2 body; return as :func:`_write_41` does."""
    c_int = np.dtype("<i4")
    n = mesh.n_nodes
    if n >= 2**31 or mesh.n_quads >= 2**31:
        raise ValueError("MSH 2.2 numbers nodes and elements with 32-bit ints")
    node_row = np.dtype([("tag", "<i4"), ("xyz", "<f8", (3,))])   # packed: 28 bytes
    fh.write(f"$Nodes\n{n}\n".encode())
    for lo in range(0, n, _CHUNK):
        block = mesh.points[lo:lo + _CHUNK]
        rows = np.empty(block.shape[0], dtype=node_row)
        rows["tag"] = np.arange(lo + 1, lo + 1 + block.shape[0])
        rows["xyz"][:, :2] = block
        rows["xyz"][:, 2] = 0.0
        fh.write(rows.tobytes())
        progress(block.shape[0])
    fh.write(b"\n$EndNodes\n")

    npe = mesh.nodes_per_element
    regions = mesh.regions
    boundary_tag = {g.name: g.tag for g in groups if g.dim == 1}
    node_tag = {g.name: g.tag for g in groups if g.dim == 0}
    # (element type, physical, elementary, node rows (K, k)) per block
    blocks = [(QUAD_TYPE[npe], regions + 1, regions + 1, mesh.elements)]
    for entity, (name, sides) in enumerate(mesh.boundary_sets.items(), start=1):
        k = sides.shape[0]
        blocks.append((LINE_TYPE[npe], np.full(k, boundary_tag[name]), np.full(k, entity),
                       mesh.side_nodes(sides)))
    entity = 0
    for name, nodes in mesh.node_sets.items():
        k = nodes.size
        blocks.append((POINT_TYPE, np.full(k, node_tag[name]),
                       entity + 1 + np.arange(k), nodes[:, None]))
        entity += k
    total = sum(b[3].shape[0] for b in blocks)
    fh.write(f"$Elements\n{total}\n".encode())
    tag = 1
    for etype, physical, elementary, nodes in blocks:
        k = nodes.shape[0]
        fh.write(np.array([etype, k, 2], c_int).tobytes())
        for lo in range(0, k, _CHUNK):
            hi = min(lo + _CHUNK, k)
            rows = np.column_stack([np.arange(tag + lo, tag + hi), physical[lo:hi],
                                    elementary[lo:hi], nodes[lo:hi].astype(np.int64) + 1])
            fh.write(rows.astype(c_int).tobytes())
            if etype == QUAD_TYPE[npe]:
                progress(hi - lo)
        tag += k
    fh.write(b"\n$EndElements\n")
    return (np.concatenate([np.zeros(0, np.int64)]
                           + [sides[:, 0] for sides in mesh.boundary_sets.values()]),
            np.concatenate([np.zeros(0, np.int64)]
                           + [np.asarray(v, np.int64) for v in mesh.node_sets.values()]))
