"""Other tools' triangle meshes as cases: what ``quadmesh convert`` meshes.

A triangle mesh is exactly the paper's many-patch input: every triangle is a
coarse patch ``(n1, n2, n3)`` by node number, and the split into quads keeps
the mesh conforming because shared edges are shared node ids, never because
coordinates match.  This module reads a mesh file, checks what the coarse
topology cannot see (the cells, the plane, the node references), and builds
the :class:`~quadmesh.case.Case` straight from the arrays: one ``fans`` entry
of ``T`` triangles, no Python loop over them, and no YAML validation.
:func:`mesh_topology` then runs :func:`quadmesh.topology.coarse_topology`,
which refuses zero-area triangles, non-manifold edges, folds and overlaps
exactly as for a case file, and adds what only a mesh file needs: one
orientation for all triangles, and a hanging node named as such.

Input
    Whatever meshio reads (Gmsh ``.msh`` 2.2 and 4.1, ``.vtu``, ``.vtk``,
    ``.obj``, ``.ply``, ``.off``, ...), and Triangle's ``.node``/``.ele``
    pair, read here (meshio's ``.node``/``.ele`` is TetGen's 3-D format).
    Second-order triangles (``triangle6``) are taken by their corners.

Mixed meshes
    Quadrilaterals (``quad``; ``quad8``/``quad9`` by their corners) may come
    with the triangles, or alone: each is a coarse quad patch
    (:class:`~quadmesh.case.Entry` kind ``"quad"``) refined into an
    ``n x n`` grid (4 quads at ``n = 2``), and a side it shares with a
    triangle gets the same ``n + 1`` nodes from both, by the same numbering.
    Quad ``q`` (0-based, in file order over all quad blocks) is patch
    ``quads[q]`` in messages; its grid comes after every triangle's quads.
    A quad that is not strictly convex is refused, naming it.

Numbering
    Node ``k`` of the file (1-based, in file order) is point id ``k``; the
    nodes of no triangle are left out.  The mesh's first nodes are the
    file's nodes in their order (see :mod:`quadmesh.mesher`).  Triangle
    ``t`` (0-based, in file order over all triangle blocks) is patch
    ``triangles[t]`` in messages, and its quads come ``t``-th.

Groups
    Named cell sets (``cell_sets``: Gmsh 4.1 physical groups, other
    formats' sets) or Gmsh's ``gmsh:physical`` tags with the names in
    ``field_data`` (Gmsh 2.2), and Triangle's regional attribute, become
    quadmesh sets: triangles -> regions, line cells -> boundary sets,
    vertex cells -> node groups.  Names follow :func:`quadmesh.names.set_name`
    with the prefix ``group`` (``"Plate Steel"`` -> ``plate-steel``, tag 7
    without a name -> ``group-7``).  A line set's lines between two
    triangles (an interface) are left out with a warning: boundary sets lie
    on the boundary.

Refused, one line each (:class:`~quadmesh.errors.CaseError`, exit 2):
    a file meshio cannot read; no triangles (nor quads); polygon or 3-D
    cells; nodes out of the plane (``z`` not one value); a cell naming a node
    that does not exist; a quad naming a node twice, or not strictly convex; zero-area triangles; inverted triangles (some turn
    clockwise against the rest -- when all do, the mesh is seen from -z and
    every triangle is turned round, with one warning); a triangle in two
    regions; a line of a set that is no triangle side.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .validation import MAX_COORDINATE
from .model import Case, Entry, NamedSet
from ..errors import CaseError, MeshReadError

#: The global ``n`` of a converted mesh unless ``--divisions`` says otherwise:
#: 3 quads per triangle.
DEFAULT_DIVISIONS = 2
#: Used nodes may differ in z by this fraction of the mesh's x-y extent.
PLANAR_TOLERANCE = 1e-9
#: The prefix of a group name that does not start with a letter.
NAME_PREFIX = "group"

_TRIANGLES = ("triangle", "triangle6", "triangle7")
_QUADS = ("quad", "quad8", "quad9")
_LINES = ("line", "line3")
_VERTEX = "vertex"
#: Cell data holding one group tag per cell, and the prefix of its names.
_TAG_DATA = {"gmsh:physical": NAME_PREFIX, "triangle:attribute": "region"}


@dataclass(frozen=True, eq=False)
class ImportedMesh:
    """A validated triangle mesh read from a file.

    Attributes
    ----------
    file, name : str
        The path, and its stem (the case name).
    point_ids : (V,) int64, increasing
        1-based file numbers of the nodes the triangles use.
    point_xy : (V, 2) float64
    triangles : (T, 3) int64
        Point ids of each triangle's corners, counter-clockwise.
    regions : tuple of str
        Region names; empty when the file names none (every triangle is in
        ``domain``).
    triangle_region : (T,) int32 or None
        Index into ``regions`` of every triangle (with ``regions``).
    quads : (Q, 4) int64
        Point ids of each quadrilateral's corners in the file's order (a
        mixed mesh; ``(0, 4)`` when there are none).
    quad_region : (Q,) int32 or None
        Index into ``regions`` of every quad (with ``regions``).
    boundaries : dict of str -> (K, 2) int64
        Boundary sets: point id pairs of boundary triangle sides.
    node_groups : dict of str -> (K,) int64
        Point ids.
    warnings : list of str
    """

    file: str
    name: str
    point_ids: np.ndarray
    point_xy: np.ndarray
    triangles: np.ndarray
    regions: tuple = ()
    triangle_region: np.ndarray | None = None
    boundaries: dict = field(default_factory=dict)
    node_groups: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    quads: np.ndarray = field(default_factory=lambda: np.zeros((0, 4), dtype=np.int64))
    quad_region: np.ndarray | None = None

    def case(self, divisions: int = DEFAULT_DIVISIONS) -> Case:
        """The many-patch :class:`Case` of the mesh at global ``n = divisions``.

        Built from the arrays (the triangles' columns are the entry's
        ``n1, n2, n3``); the paper's scheme and no smoothing, as for any
        explicit case.
        """
        case = mesh_case(self)
        return case if divisions == DEFAULT_DIVISIONS else case.with_divisions(divisions)


def mesh_case(mesh: ImportedMesh) -> Case:
    """The :class:`Case` of ``mesh`` at ``n = DEFAULT_DIVISIONS`` (see :meth:`ImportedMesh.case`)."""
    n = DEFAULT_DIVISIONS
    tri = mesh.triangles
    # contiguous columns: the topology reads each one whole, a few times
    # (strided, its id look-ups take three times as long)
    n1, n2, apex = (np.ascontiguousarray(tri[:, k]) for k in range(3))
    entry = Entry(kind="fan", n1=n1, n2=n2, n3=apex, cut3=apex, cut4=apex,
                  divisions=n, layers=n, key=("triangles",), form="cells",
                  regions=mesh.regions, patch_region=mesh.triangle_region)
    entries = (entry,) if tri.shape[0] else ()
    if mesh.quads.shape[0]:
        entries += (_quad_entry(mesh, n),)
    boundaries = tuple(NamedSet(name=name, ids=ids, key=("boundaries", name))
                       for name, ids in mesh.boundaries.items())
    node_groups = tuple(NamedSet(name=name, ids=ids, key=("nodes", name))
                        for name, ids in mesh.node_groups.items())
    return Case(name=mesh.name, divisions=n, point_ids=mesh.point_ids,
                point_xy=mesh.point_xy, entries=entries, file=mesh.file,
                boundaries=boundaries, node_groups=node_groups)


def _quad_entry(mesh: ImportedMesh, n: int) -> Entry:
    """The quads of a mixed mesh as one entry of quad patches (corners
    ``n1, n2, N4, N3`` are the cell's four nodes in order)."""
    q = mesh.quads
    return Entry(kind="quad", n1=q[:, 0], n2=q[:, 1], n3=np.full(q.shape[0], -1, np.int64),
                 cut3=q[:, 3], cut4=q[:, 2], divisions=n, layers=0, key=("quads",),
                 form="cells", regions=mesh.regions, patch_region=mesh.quad_region)


def load_mesh_case(path: str | os.PathLike, divisions: int | None = None,
                   on_warning=None) -> Case:
    """Read, check and convert the triangle mesh at ``path`` into a :class:`Case`.

    ``on_warning`` is called with each warning (reoriented triangles, left
    out nodes and set members).
    """
    mesh = read_triangle_mesh(path)
    if on_warning is not None:
        for message in mesh.warnings:
            on_warning(message)
    return mesh.case(DEFAULT_DIVISIONS if divisions is None else divisions)


# --------------------------------------------------------------------------
# reading


def read_triangle_mesh(path: str | os.PathLike) -> ImportedMesh:
    """Read and check the triangle mesh at ``path`` (see the module docstring)."""
    path = Path(path)
    file = str(path)
    if path.suffix.lower() in (".node", ".ele"):
        points, blocks, groups = _read_triangle_files(path)
    else:
        points, blocks, groups = _read_meshio(path)
    return _imported(file, path.stem, points, blocks, groups)


def _read_meshio(path: Path):
    """(points, [(cell type, (K, k) cells)], groups) of a file meshio reads.

    ``groups`` lists ``(raw name, prefix, block, cell indices)``: named cell
    sets when the file has them, else the cells of each ``gmsh:physical`` tag.
    """
    from .meshfile import read_meshio

    file = str(path)
    if not path.exists():
        raise MeshReadError("no such file", file=file)
    if path.is_dir():
        raise MeshReadError("is a directory, not a mesh file", file=file)
    mesh = read_meshio(path)
    blocks = [(block.type, block.data) for block in mesh.cells]
    groups = []
    for raw, per_block in mesh.cell_sets.items():
        if raw.startswith("gmsh:"):            # meshio's own bookkeeping
            continue
        for b, cells in enumerate(per_block):
            if cells is not None and np.size(cells):
                groups.append((raw, NAME_PREFIX, b, np.asarray(cells, dtype=np.int64)))
    if not groups:
        groups = _tag_groups(mesh.cell_data, mesh.field_data, blocks)
    return mesh.points, blocks, groups


def _tag_groups(cell_data, field_data, blocks) -> list:
    """Groups from one tag per cell (``gmsh:physical``): names from ``field_data``."""
    for key, prefix in _TAG_DATA.items():
        if key not in cell_data:
            continue
        named = {}                               # (dim, tag) -> name
        for name, value in (field_data or {}).items():
            value = np.asarray(value).ravel()
            if value.size >= 2:
                named[(int(value[1]), int(value[0]))] = name
        groups = []
        for b, ((kind, _), tags) in enumerate(zip(blocks, cell_data[key])):
            tags = np.asarray(tags).ravel().astype(np.int64)
            if not tags.size:
                continue
            dim = 2 if kind in _TRIANGLES + _QUADS else 1 if kind in _LINES else 0
            # a handful of distinct tags per block: sort them, split the block
            order = np.argsort(tags, kind="stable")
            cut = np.flatnonzero(np.diff(tags[order])) + 1
            for members in np.split(order, cut):
                tag = int(tags[members[0]])
                if tag <= 0:                     # no physical group
                    continue
                groups.append((named.get((dim, tag), str(tag)), prefix, b, members))
        return groups
    return []


def _read_triangle_files(path: Path):
    """Triangle's ``.node`` and ``.ele`` pair (either name): points, blocks, groups.

    ``.node``: ``N 2 attributes markers`` then ``id x y [attributes] [marker]``;
    ``.ele``: ``T 3|6 attributes`` then ``id n1 n2 n3 [...] [attributes]``;
    ``#`` starts a comment.  Ids count from the first node's (0 or 1).  The
    first triangle attribute (``triangle -A`` regions) names regions
    ``region-<value>``.
    """
    base = path.with_suffix("")
    node_file, ele_file = base.with_suffix(".node"), base.with_suffix(".ele")
    nodes = _numbers(node_file)
    if nodes.size < 4:
        raise CaseError("the .node header needs 4 numbers (points, dimension, "
                        "attributes, markers)", file=str(node_file))
    count, dim, attributes, markers = (int(v) for v in nodes[:4])
    if dim != 2:
        raise CaseError(f"dimension {dim}: Triangle's .node files are 2-D (a TetGen "
                        f"file?)", file=str(node_file))
    width = 1 + dim + attributes + (1 if markers else 0)
    body = nodes[4:]
    if count < 0 or body.size != count * width:
        raise CaseError(f"the header announces {count} nodes of {width} numbers, but "
                        f"{body.size} numbers follow", file=str(node_file))
    body = body.reshape(count, width)
    first = int(body[0, 0]) if count else 0
    if not np.array_equal(body[:, 0], np.arange(first, first + count)):
        raise CaseError("node numbers must run consecutively from the first", file=str(node_file))
    points = np.ascontiguousarray(body[:, 1:3])
    cells = _numbers(ele_file)
    if cells.size < 3:
        raise CaseError("the .ele header needs 3 numbers (triangles, nodes per "
                        "triangle, attributes)", file=str(ele_file))
    count, per, attributes = (int(v) for v in cells[:3])
    width = 1 + per + attributes
    body = cells[3:]
    if per not in (3, 6) or count < 0 or body.size != count * width:
        raise CaseError(f"the header announces {count} triangles of {per} nodes and "
                        f"{attributes} attributes, but {body.size} numbers follow",
                        file=str(ele_file))
    body = body.reshape(count, width)
    triangles = body[:, 1:4].astype(np.int64) - first
    groups = []
    if attributes:
        tags = body[:, 1 + per]
        values, inverse = np.unique(tags, return_inverse=True)
        for k, value in enumerate(values.tolist()):       # a handful of regions
            raw = str(int(value)) if float(value).is_integer() else str(value)
            groups.append((raw, "region", 0, np.flatnonzero(inverse.ravel() == k)))
    return points, [("triangle", triangles)], groups


def _numbers(path: Path) -> np.ndarray:
    """All numbers of a text file, ``#`` comments left out, as float64."""
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except FileNotFoundError:
        raise MeshReadError("no such file (Triangle's mesh is a .node and a .ele "
                            "file of one name)", file=str(path)) from None
    except OSError as exc:
        raise MeshReadError(f"cannot read: {exc.strerror}", file=str(path)) from None
    text = re.sub(r"#[^\n]*", " ", text)
    tokens = text.split()
    try:
        return np.array(tokens, dtype=np.float64)
    except ValueError:
        bad = next(t for t in tokens if not _is_number(t))
        raise CaseError(f"{bad[:40]!r} is not a number", file=str(path)) from None


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


# --------------------------------------------------------------------------
# checking


def _imported(file: str, name: str, points, blocks, groups) -> ImportedMesh:
    """Check the cells and groups read from ``file``; see the module docstring."""
    warnings: list[str] = []

    def error(message: str, key: str | None = None) -> CaseError:
        return CaseError(message, file=file, key=key)

    kinds: dict[str, int] = {}
    for kind, cells in blocks:
        kinds[kind] = kinds.get(kind, 0) + len(cells)
    other = {k: v for k, v in kinds.items() if k not in _TRIANGLES + _QUADS + _LINES
             and k != _VERTEX}
    shown = lambda d: ", ".join(f"{v:,} {k}" for k, v in d.items())  # noqa: E731
    if other:
        raise error(f"has {shown(other)} cells: quadmesh converts planar triangle "
                    f"meshes (triangles, with lines and points for sets)")
    quad_blocks = [b for b, (kind, cells) in enumerate(blocks)
                   if kind in _QUADS and len(cells)]
    tri_blocks = [b for b, (kind, cells) in enumerate(blocks)
                  if kind in _TRIANGLES and len(cells)]
    if not tri_blocks and not quad_blocks:
        raise error(f"has no triangles or quads (cells: {shown(kinds) or 'none'})")
    if any(blocks[b][0] != "triangle" for b in tri_blocks):
        warnings.append(f"{file}: second-order triangles converted by their corners")

    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise error("node coordinates are not 2-D or 3-D points")
    n_points = points.shape[0]
    tri_parts = [np.asarray(blocks[b][1])[:, :3] for b in tri_blocks] or \
        [np.zeros((0, 3), dtype=np.int64)]
    triangles = tri_parts[0] if len(tri_parts) == 1 else np.concatenate(tri_parts)
    triangles = np.ascontiguousarray(triangles, dtype=np.int64)
    t_count = triangles.shape[0]
    quads = _quad_cells(blocks, quad_blocks, n_points, error, warnings, file)
    low, high = (int(triangles.min()), int(triangles.max())) if t_count else (0, 0)
    if low < 0 or high >= n_points:
        bad = low if low < 0 else high
        t = int(np.flatnonzero(((triangles < 0) | (triangles >= n_points)).any(axis=1))[0])
        raise error(f"refers to node {bad + 1}, but the file has {n_points:,} nodes",
                    f"triangles[{t}]")
    used = np.zeros(n_points, dtype=bool)
    used[triangles.ravel()] = True
    used[quads.ravel()] = True
    x, y = np.ascontiguousarray(points[:, 0]), np.ascontiguousarray(points[:, 1])
    every = bool(used.all())
    ux, uy = (x, y) if every else (x[used], y[used])
    for axis, values in (("x", ux), ("y", uy)):
        finite = np.isfinite(values)
        if not finite.all() or np.abs(values).max() > MAX_COORDINATE:
            node = int(np.flatnonzero(used)[np.flatnonzero(~finite | (np.abs(values)
                                                                         > MAX_COORDINATE))[0]])
            raise error(f"node {node + 1} has {axis} = {points[node, 'xy'.index(axis)]!r}: "
                        f"coordinates must be finite and at most {MAX_COORDINATE:.0e}")
    extent = max(float(np.ptp(ux)), float(np.ptp(uy)))
    if points.shape[1] == 3:
        z = points[:, 2] if every else points[used, 2]
        if not np.isfinite(z).all() or float(np.ptp(z)) > PLANAR_TOLERANCE * extent:
            top, bottom = int(np.argmax(z)), int(np.argmin(z))
            index = np.flatnonzero(used) if not every else None
            at = lambda i: i + 1 if index is None else int(index[i]) + 1  # noqa: E731
            raise error(f"nodes are out of the plane: z runs from {z[bottom]:.6g} "
                        f"(node {at(bottom)}) to {z[top]:.6g} (node {at(top)}); "
                        f"quadmesh converts planar meshes (one z)")

    regions, triangle_region, boundaries, node_groups, quad_region = _sets(
        file, blocks, groups, tri_blocks, triangles, used, warnings, quad_blocks, quads)

    if every:
        point_ids = np.arange(1, n_points + 1, dtype=np.int64)
        point_xy = points[:, :2] if points.shape[1] == 2 else np.ascontiguousarray(points[:, :2])
    else:
        kept = np.flatnonzero(used)
        point_ids = kept + 1
        point_xy = np.ascontiguousarray(points[kept, :2])
        warnings.append(f"{file}: {n_points - kept.size:,} nodes in no triangle"
                        f"{' or quad' if quads.shape[0] else ''} were left out")
    triangles += 1                                 # file numbers are the point ids
    quads += 1
    return ImportedMesh(file=file, name=name, point_ids=point_ids,
                        point_xy=np.ascontiguousarray(point_xy, dtype=np.float64),
                        triangles=triangles, regions=regions,
                        triangle_region=triangle_region, boundaries=boundaries,
                        node_groups=node_groups, warnings=warnings,
                        quads=quads, quad_region=quad_region)


def _quad_cells(blocks, quad_blocks, n_points: int, error, warnings, file) -> np.ndarray:
    """The quads (Q, 4) int64 of a mixed mesh, 0-based, their nodes checked."""
    if not quad_blocks:
        return np.zeros((0, 4), dtype=np.int64)
    if any(blocks[b][0] != "quad" for b in quad_blocks):
        warnings.append(f"{file}: second-order quads converted by their corners")
    quads = np.ascontiguousarray(np.concatenate(
        [np.asarray(blocks[b][1])[:, :4] for b in quad_blocks]), dtype=np.int64)
    bad = (quads < 0) | (quads >= n_points)
    if bad.any():
        q = int(np.flatnonzero(bad.any(axis=1))[0])
        node = int(quads[q][bad[q]][0])
        raise error(f"refers to node {node + 1}, but the file has {n_points:,} nodes",
                    f"quads[{q}]")
    repeated = np.zeros(quads.shape[0], dtype=bool)
    for i in range(4):                               # the 6 corner pairs
        for j in range(i + 1, 4):
            repeated |= quads[:, i] == quads[:, j]
    if repeated.any():
        q = int(np.flatnonzero(repeated)[0])
        raise error(f"quad with nodes {_nodes(quads[q])} names a node twice (a "
                    f"collapsed quad); give it as a triangle", f"quads[{q}]")
    return quads


def _nodes(row) -> str:
    return ", ".join(str(int(v) + 1) for v in row)


def _sets(file, blocks, groups, tri_blocks, triangles, used, warnings,
          quad_blocks=(), quads=None):
    """Regions, boundary sets and node groups from the file's groups.

    Returns ``(regions, triangle_region, boundaries, node_groups,
    quad_region)`` as in :class:`ImportedMesh`, node numbers still 0-based.
    A mixed mesh's regions number its cells triangles first, then quads.
    """
    from .names import set_names

    if not groups:
        return (), None, {}, {}, None
    # one reader, one prefix: gmsh's groups or Triangle's regions
    names = set_names([raw for raw, _, _, _ in groups], groups[0][1], what="group",
                      file=file)
    start = {}                                     # triangle block -> first triangle
    offset = 0
    for b in tri_blocks:
        start[b] = offset
        offset += len(blocks[b][1])
    for b in quad_blocks:                          # a mixed mesh: quads after them
        start[b] = offset
        offset += len(blocks[b][1])

    dims: dict[str, set] = {}
    region_cells: dict[str, list] = {}
    line_cells: dict[str, list] = {}
    vertex_cells: dict[str, list] = {}
    for raw, _, b, cells in groups:
        kind, data = blocks[b]
        if kind in _TRIANGLES + _QUADS:
            dims.setdefault(raw, set()).add(2)
            region_cells.setdefault(raw, []).append(cells + start[b])
        elif kind in _LINES:
            dims.setdefault(raw, set()).add(1)
            line_cells.setdefault(raw, []).append(np.asarray(data)[cells, :2].astype(np.int64))
        elif kind == _VERTEX:
            dims.setdefault(raw, set()).add(0)
            vertex_cells.setdefault(raw, []).append(np.asarray(data)[cells, 0].astype(np.int64))
    for raw, ds in dims.items():
        if len(ds) > 1:
            raise CaseError(f"group {raw!r} holds cells of dimensions "
                            f"{', '.join(map(str, sorted(ds)))}; a set is triangles "
                            f"or quads (a region), lines (a boundary) or points (a "
                            f"node group)",
                            file=file)

    regions: tuple = ()
    triangle_region = None
    t_count = triangles.shape[0]
    q_count = 0 if quads is None else quads.shape[0]
    quad_region = None
    if region_cells:
        triangle_region = np.full(t_count + q_count, -1, dtype=np.int32)
        order = list(region_cells)
        for k, raw in enumerate(order):
            cells = np.concatenate(region_cells[raw])
            taken = triangle_region[cells] >= 0
            if taken.any():
                t = int(cells[np.flatnonzero(taken)[0]])
                what, key = ("triangle", f"triangles[{t}]") if t < t_count else \
                    ("quad", f"quads[{t - t_count}]")
                raise CaseError(f"is in groups {order[triangle_region[t]]!r} and {raw!r}; "
                                f"a {what} belongs to one region", file=file, key=key)
            triangle_region[cells] = k
        regions = tuple(names[raw] for raw in order)
        missing = triangle_region < 0
        if missing.any():
            regions += ("domain",) if "domain" not in regions else ()
            triangle_region[missing] = regions.index("domain")
        if q_count:                                # the quads' part, then the triangles'
            quad_region = triangle_region[t_count:]
            triangle_region = triangle_region[:t_count]

    boundaries = {}
    if line_cells:
        edges = {raw: np.concatenate(parts) for raw, parts in line_cells.items()}
        counts = _side_counts(triangles, used.size, np.concatenate(list(edges.values())),
                              quads)
        at = 0
        for raw, e in edges.items():
            count = counts[at:at + e.shape[0]]
            at += e.shape[0]
            label = f"group {raw!r}" + (f" ({names[raw]})" if names[raw] != raw else "")
            missing = np.flatnonzero(count == 0)
            if missing.size:
                i = int(missing[0])
                cell = "a triangle" + (" or quad" if q_count else "")
                raise CaseError(f"{label}: line {_nodes(e[i])} is no side of {cell} "
                                f"({missing.size:,} of its {e.shape[0]:,} lines are not)",
                                file=file)
            inner = count == 2
            if inner.any():
                warnings.append(f"{file}: {label}: {int(inner.sum()):,} of its "
                                f"{e.shape[0]:,} lines lie between two "
                                f"{'cells' if q_count else 'triangles'}, not on "
                                f"the boundary; boundary sets hold boundary sides, so they "
                                f"were left out")
                e = e[~inner]
            if not e.shape[0]:
                continue
            # the same side listed twice (two curves of one group) counts once
            key = np.sort(e, axis=1)
            _, first = np.unique(key[:, 0] * used.size + key[:, 1], return_index=True)
            boundaries[names[raw]] = e[np.sort(first)] + 1

    node_groups = {}
    for raw, parts in vertex_cells.items():
        ids = np.unique(np.concatenate(parts))
        inside = used[ids]
        if not inside.all():
            warnings.append(f"{file}: group {raw!r}: {int((~inside).sum()):,} of its points "
                            f"are on no triangle{' or quad' if q_count else ''}; left out")
            ids = ids[inside]
        if ids.size:
            node_groups[names[raw]] = ids + 1
    return regions, triangle_region, boundaries, node_groups, quad_region


def _side_counts(triangles: np.ndarray, n_points: int, lines: np.ndarray,
                 quads: np.ndarray | None = None) -> np.ndarray:
    """How many triangles (and quads, (Q, 4)) have each line (L, 2) as a side, (L,) int64.

    Only the triangles with two corners on lines are looked at: the lines
    are a boundary's worth, the triangles millions.
    """
    on_line = np.zeros(n_points, dtype=np.int8)
    on_line[lines.ravel()] = 1
    marks = on_line.take(triangles)                # (T, 3): one gather, contiguous
    hits = marks[:, 0] + marks[:, 1]
    hits += marks[:, 2]
    near = triangles[hits >= 2]
    sides = np.concatenate([near[:, [0, 1]], near[:, [1, 2]], near[:, [2, 0]]])
    if quads is not None and quads.shape[0]:
        near = quads[on_line[quads].sum(axis=1) >= 2]
        sides = np.concatenate([sides] + [near[:, [k, (k + 1) % 4]] for k in range(4)])
    sides.sort(axis=1)
    keys = np.sort(sides[:, 0] * n_points + sides[:, 1])
    lines = np.sort(lines, axis=1)
    want = lines[:, 0] * n_points + lines[:, 1]
    return np.searchsorted(keys, want, side="right") - np.searchsorted(keys, want, side="left")
