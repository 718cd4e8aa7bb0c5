"""Write a :class:`~quadmesh.mesh.QuadMesh` to disk (``.vtu .vtk .msh .inp .csv``)
and read quad meshes back (:func:`read`: anything meshio reads, and ``.inp``).

This is the only module that imports meshio (lazily: the CLI should not pay for
it on ``--help``), for ``.vtu`` and ``.vtk``.  ``.inp`` and ``.csv`` are
written here and ``.msh`` by :mod:`quadmesh.msh`, by numpy, because meshio
5.3.5 gets Abaqus wrong for CalculiX and drops or empties the named sets (see
``_meshio_mesh``); ``.inp`` is read here too, because meshio's Abaqus reader
rejects CPS4, CPE4 and CAX4.

Every format carries the mesh's named sets (:mod:`quadmesh.sets`): boundary
sets, node groups and regions, and 8- or 9-node quads when the mesh has them.

Every file is written atomically (:func:`atomic_output`): the new content goes
to an unnamed ``O_TMPFILE`` inode in the target folder and is linked in and
renamed over the target only once it is complete and fsynced.  A crash, a
SIGKILL or a full disk mid-write therefore leaves the old file byte-identical
and no stray file behind.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from types import MappingProxyType, ModuleType
from typing import Any, BinaryIO

import numpy as np

from . import floattext
from ..errors import MeshReadError, OutputError
from ..mesh import QuadMesh
from .msh import physical_groups, write_msh
from .vtu import write_vtu
from ..input.meshfile import read_meshio

__all__ = [
    "CELL_DATA_FORMATS",
    "ELEMENT_FAMILIES",
    "ELEMENT_TYPES",
    "ELEMENT_TYPES_8",
    "FORMATS",
    "MSH_VERSIONS",
    "MeshReadError",
    "OutputError",
    "atomic_output",
    "output_paths",
    "read",
    "supported_extensions",
    "write",
]

#: Output extension -> one-line description (the CLI can print this table).
FORMATS: Mapping[str, str] = MappingProxyType(
    {
        ".csv": "three tables <stem>.nodes.csv (id,x,y), <stem>.elements.csv "
        "(id,n1..n4|n8|n9) and <stem>.sets.csv (set,kind,id), 1-based ids, exact floats",
        ".inp": "Abaqus/CalculiX deck: *NODE (NSET=NALL), *ELEMENT (ELSET=EALL), "
        "*NSET per boundary and node group, *ELSET per region, *SURFACE per boundary",
        ".msh": "Gmsh binary MSH 4.1 (or 2.2): physical surfaces per region, "
        "physical lines per boundary, physical points per node group",
        ".vtk": "legacy VTK 4.2 binary unstructured grid, cell data 'patch' and "
        "'region', point data 0/1 per boundary and node group",
        ".vtu": "VTK XML unstructured grid, raw binary (uncompressed), cell data "
        "'patch' and 'region', point data 0/1 per boundary and node group, "
        "field data set name -> [physical tag, dim]",
    }
)

#: 4-node planar element type -> its 8-node counterpart, for ``.inp``.  All are
#: Abaqus types that CalculiX 2.20 also reads (checked with ccx; it rejects e.g.
#: CPS4I, S4R5).  A 4-node name stands for its family: with 8-node quads it is
#: written as the 8-node type.  Neither has a 9-node plane element.
ELEMENT_FAMILIES: Mapping[str, str] = MappingProxyType(
    {"CPS4": "CPS8", "CPS4R": "CPS8R", "CPE4": "CPE8", "CPE4R": "CPE8R",
     "CAX4": "CAX8", "CAX4R": "CAX8R", "S4": "S8", "S4R": "S8R",
     "M3D4": "M3D8", "M3D4R": "M3D8R"}
)
#: 4-node element types accepted for ``.inp``.
ELEMENT_TYPES: frozenset[str] = frozenset(ELEMENT_FAMILIES)
#: 8-node element types accepted for ``.inp`` (for 8-node quads).
ELEMENT_TYPES_8: frozenset[str] = frozenset(ELEMENT_FAMILIES.values())

#: Gmsh file versions accepted for ``.msh``.
MSH_VERSIONS: tuple[str, ...] = ("4.1", "2.2")

#: Output formats that carry per-element data (``cell_data`` of :func:`write`).
CELL_DATA_FORMATS: frozenset[str] = frozenset({".vtu", ".vtk", ".msh"})

# CalculiX reads only the first 20 characters of a *NODE field and silently
# drops the rest (ccx 2.20 reads '1.00000000000000000000e1' as 1.0), so no
# .inp number may be longer.
_INP_FIELD_WIDTH = 20

# Rows formatted per numpy pass: bounds the temporary memory (~10 MB) of a
# multi-million-node write without a per-row Python loop.
_CHUNK_ROWS = 1 << 16


# --------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------


def supported_extensions() -> tuple[str, ...]:
    """The output extensions :func:`write` understands, sorted, with the dot."""
    return tuple(sorted(FORMATS))


def output_paths(path: str | os.PathLike[str]) -> list[Path]:
    """The files :func:`write` creates for ``path``, without writing anything.

    ``out/mesh.csv`` gives ``[out/mesh.nodes.csv, out/mesh.elements.csv,
    out/mesh.sets.csv]``; every other format gives ``[path]``.  Raises
    :class:`OutputError` (exit code 2) for an unknown extension.
    """
    path = Path(path)
    if _extension(path) == ".csv":
        stem = path.name[: -len(".csv")]
        return [path.with_name(f"{stem}.{table}.csv") for table in ("nodes", "elements", "sets")]
    return [path]


def write(
    path: str | os.PathLike[str],
    mesh: QuadMesh,
    *,
    element_type: str = "CPS4",
    msh_version: str = "4.1",
    cell_data: Mapping[str, np.ndarray] | None = None,
    progress: Callable[[int], None] | None = None,
) -> list[Path]:
    """Write ``mesh`` in the format named by the extension of ``path``.

    Parameters
    ----------
    path : str or PathLike
        Output file; its extension (case-insensitive) picks the format, see
        :data:`FORMATS`.  Missing parent folders are created.
    mesh : QuadMesh
        ``points`` (N, 2) float64, ``elements`` (M, 4 | 8 | 9) int, corners
        counter-clockwise, 0-based, ``patch`` (M,) int, and its named sets.
    element_type : str
        ``.inp`` element type (case-insensitive): one of :data:`ELEMENT_TYPES`,
        written as its 8-node counterpart for 8-node quads, or one of
        :data:`ELEMENT_TYPES_8` for 8-node quads.
    msh_version : str
        ``.msh`` version, one of :data:`MSH_VERSIONS`.
    cell_data : mapping of str to (M,) float array, optional
        Per-element fields (e.g. the quality metrics) written beside
        ``patch`` in the formats of :data:`CELL_DATA_FORMATS` (VTK cell data,
        Gmsh ``$ElementData``); ``.inp`` and ``.csv`` have no place for them
        and are written without.
    progress : callable, optional
        Called with the number of node and element rows just written, as the
        writer streams them (``n_nodes + n_elements`` in all; for a progress
        bar); meshio's formats report everything at the end.

    Returns
    -------
    list of pathlib.Path
        The files written (three for ``.csv``), see :func:`output_paths`.

    Raises
    ------
    OutputError
        exit_code 2 for an unknown extension / element type / Gmsh version or
        an element type that does not fit the mesh, exit_code 1 when the
        operating system refuses the write.  Either way any previous file at
        the target is left byte-identical.
    ValueError
        If ``mesh`` is malformed (wrong shapes, non-finite coordinates, node
        index out of range): a bug upstream, not a user error.
    """
    path = Path(path)
    ext = _extension(path)
    _checked_msh_version(path, msh_version)
    points, elements, patch = _checked_arrays(mesh)
    fields = _checked_cell_data(cell_data, elements.shape[0])
    progress = progress or _no_progress
    if ext == ".inp":
        element_type = _checked_element_type(path, element_type, elements.shape[1])
        _write_inp(path, mesh, points, elements, element_type, progress)
    else:
        _checked_element_type(path, element_type, 4)
        if ext == ".csv":
            _write_csv(output_paths(path), mesh, points, elements, progress)
        elif ext == ".msh":
            with atomic_output(path) as staged, open(staged, "wb") as fh:
                write_msh(fh, mesh, msh_version, fields, progress=progress)
        elif ext == ".vtu":
            # Our streaming writer: meshio's holds several copies of a big mesh.
            cell_data, point_data = _vtk_data(mesh, patch, points.shape[0])
            with atomic_output(path) as staged, open(staged, "wb") as fh:
                write_vtu(fh, points, elements, cell_data={**cell_data, **fields},
                          point_data=point_data, field_data=_field_data(mesh),
                          progress=progress)
        else:
            _write_with_meshio(path, ext, mesh, points, elements, patch, fields)
            progress(points.shape[0] + elements.shape[0])
    return output_paths(path)


def _no_progress(rows: int) -> None:
    pass


def check_output(
    path: str | os.PathLike[str],
    *,
    element_type: str = "CPS4",
    msh_version: str = "4.1",
    nodes_per_element: int = 4,
) -> list[Path]:
    """Check an output request before any work; return the files it would write.

    Raises :class:`OutputError` (exit code 2) for an unknown extension, element
    type or Gmsh version, or an element type that cannot hold quads with
    ``nodes_per_element`` (4, 8 or 9) nodes.
    """
    path = Path(path)
    ext = _extension(path)
    _checked_element_type(path, element_type, nodes_per_element if ext == ".inp" else 4)
    _checked_msh_version(path, msh_version)
    return output_paths(path)


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike[str]) -> Iterator[str]:
    """Publish a file at ``path`` only if the ``with`` body completes.

    Yields a file-system path (``str``) that the body writes the *complete*
    new content to, by name: open it, write, close; it may be reopened.  On a
    normal exit the content is fsynced and atomically renamed over ``path``;
    on an exception, a crash or SIGKILL it is discarded and ``path`` is left
    byte-identical.  Missing parent folders are created first.

    How: an unnamed ``O_TMPFILE`` inode in the target folder, reachable by the
    body as ``/proc/self/fd/<fd>``, is hard-linked under a hidden temporary
    name and ``os.replace``-d over the target (the named temporary exists for
    microseconds only).  Where ``O_TMPFILE`` or ``/proc`` is unavailable the
    body writes a hidden named temporary ``.<name>.<random>.tmp`` in the same
    folder instead, removed on any exception (but not on SIGKILL).

    Any ``OSError`` (including one raised by the body) becomes an
    :class:`OutputError` with exit code 1 naming ``path``.  The new file gets
    the default mode (0o666 minus umask), and a symlink at ``path`` is
    replaced, not followed.
    """
    target = Path(path)
    try:
        folder_fd = _open_target_folder(target)
        try:
            with _staged_file(target.parent, folder_fd, target.name) as staged_path:
                yield staged_path
        finally:
            os.close(folder_fd)
    except OutputError:
        raise
    except OSError as exc:
        raise OutputError(target, f"cannot write {target}: {_reason(exc)}") from exc


# --------------------------------------------------------------------------
# Validation (everything is checked before the disk is touched)
# --------------------------------------------------------------------------


def _extension(path: Path) -> str:
    ext = path.suffix.lower()
    if ext not in FORMATS:
        known = ", ".join(supported_extensions())
        shown = f"'{ext}'" if ext else "no extension"
        message = f"cannot write {path}: unknown output format ({shown}); use one of {known}"
        raise OutputError(path, message, 2)
    return ext


def _checked_element_type(path: Path, element_type: str, nodes_per_element: int) -> str:
    """The .inp element type to write for quads with ``nodes_per_element`` nodes."""
    normalised = str(element_type).strip().upper()
    if normalised not in ELEMENT_TYPES | ELEMENT_TYPES_8:
        known = ", ".join(sorted(ELEMENT_TYPES))
        message = (f"cannot write {path}: unknown element type '{element_type}'; use one "
                   f"of {known} (or its 8-node counterpart for --order 2)")
        raise OutputError(path, message, 2)
    if nodes_per_element == 9:
        message = (f"cannot write {path}: Abaqus and CalculiX have no 9-node plane "
                   f"element (for {normalised} or any other); write 8-node quads "
                   f"(--order 2 without --quad9) to .inp")
        raise OutputError(path, message, 2)
    if nodes_per_element == 8:
        return ELEMENT_FAMILIES.get(normalised, normalised)
    if normalised in ELEMENT_TYPES_8:
        message = (f"cannot write {path}: {normalised} is an 8-node element but the mesh "
                   f"has 4-node quads; use --order 2 or a 4-node type")
        raise OutputError(path, message, 2)
    return normalised


def _checked_msh_version(path: Path, msh_version: str) -> str:
    normalised = str(msh_version).strip()
    if normalised not in MSH_VERSIONS:
        known = ", ".join(MSH_VERSIONS)
        message = f"cannot write {path}: unknown Gmsh version '{msh_version}'; use one of {known}"
        raise OutputError(path, message, 2)
    return normalised


def _checked_cell_data(cell_data, m: int) -> dict[str, np.ndarray]:
    """Per-element fields as (M,) float64 arrays, or ValueError."""
    out = {}
    for name, values in (cell_data or {}).items():
        if not isinstance(name, str) or not name or name.split() != [name]:
            raise ValueError(f"cell data name must be a word, got {name!r}")
        if name == "patch" or name.startswith("gmsh:"):
            raise ValueError(f"cell data name {name!r} is reserved")
        a = np.ascontiguousarray(values, dtype=np.float64)
        if a.shape != (m,):
            raise ValueError(f"cell data {name!r} must have shape ({m},), got {a.shape}")
        out[name] = a
    return out


def _checked_arrays(mesh: QuadMesh) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The mesh arrays in writer-ready form, or ValueError.

    Returns points (N, 2) float64 C-contiguous, elements (M, 4 | 8 | 9)
    int32/int64 C-contiguous, patch (M,) int32.  The sets are checked too.
    """
    points = np.ascontiguousarray(mesh.points, dtype=np.float64)
    quads = np.asarray(mesh.quads)
    if quads.ndim != 2 or quads.shape[1] != 4:
        raise ValueError(f"mesh.quads must have shape (M, 4), got {quads.shape}")
    if mesh.higher is not None and mesh.higher.shape not in ((quads.shape[0], 4),
                                                             (quads.shape[0], 5)):
        raise ValueError(f"mesh.higher must have shape (M, 4) or (M, 5), got "
                         f"{mesh.higher.shape}")
    elements = np.asarray(mesh.elements)
    if elements.dtype not in (np.int32, np.int64):
        elements = elements.astype(np.int64)
    elements = np.ascontiguousarray(elements)
    patch = np.ascontiguousarray(mesh.patch, dtype=np.int32)
    if points.ndim != 2 or points.shape[1] != 2:
        raise ValueError(f"mesh.points must have shape (N, 2), got {points.shape}")
    if patch.shape != (quads.shape[0],):
        raise ValueError(f"mesh.patch must have shape ({quads.shape[0]},), got {patch.shape}")
    if not np.isfinite(points).all():
        raise ValueError("mesh.points contains NaN or infinity")
    if elements.size and (elements.min() < 0 or elements.max() >= points.shape[0]):
        raise ValueError(f"mesh.quads refers to nodes outside 0..{points.shape[0] - 1}")
    regions = mesh.regions
    if regions.shape != (quads.shape[0],) or (regions.size and (
            regions.min() < 0 or regions.max() >= len(mesh.region_names))):
        raise ValueError("mesh.region must be (M,) indices into mesh.region_names")
    for name, sides in mesh.boundary_sets.items():
        if sides.ndim != 2 or sides.shape[1] != 2 or (sides.size and (
                sides[:, 0].min() < 0 or sides[:, 0].max() >= quads.shape[0]
                or sides[:, 1].min() < 0 or sides[:, 1].max() > 3)):
            raise ValueError(f"boundary set {name!r} must be (K, 2) [quad, side 0..3]")
    for name, nodes in mesh.node_sets.items():
        if nodes.ndim != 1 or (nodes.size and (nodes.min() < 0
                                               or nodes.max() >= points.shape[0])):
            raise ValueError(f"node set {name!r} must be (K,) node indices")
    return points, elements, patch


# --------------------------------------------------------------------------
# Atomic publication
# --------------------------------------------------------------------------


def _reason(exc: OSError) -> str:
    """'No space left on device' rather than '[Errno 28] ...: /proc/self/fd/5'."""
    if exc.strerror:
        return exc.strerror
    # numpy's tofile() (meshio's binary writers) reports a short write without
    # errno: "271803 requested and 40436 written".
    return f"write failed, disk full or file too large? ({exc})"


def _open_target_folder(target: Path) -> int:
    """Create the folder of ``target`` if missing; return an O_DIRECTORY fd on it."""
    folder = target.parent
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        blocker = next((p for p in (folder, *folder.parents) if p.exists()), None)
        reason = _reason(exc)
        if blocker is not None and not blocker.is_dir():
            reason = f"{blocker} is not a folder"
        message = f"cannot create folder {folder} for {target}: {reason}"
        raise OutputError(target, message) from exc
    if target.is_dir():
        # Fail now rather than at the final rename, after a long write.
        raise OutputError(target, f"cannot write {target}: it is a folder")
    return os.open(folder, os.O_RDONLY | os.O_DIRECTORY | os.O_CLOEXEC)


def _hidden_temp_name(name: str) -> str:
    return f".{name}.{secrets.token_hex(6)}.tmp"


@contextlib.contextmanager
def _staged_file(folder: Path, folder_fd: int, name: str) -> Iterator[str]:
    """Yield a path to write; on success publish it as ``folder/name``."""
    fd = _open_unnamed(folder)
    if fd is None:
        with _staged_named_file(folder, folder_fd, name) as staged_path:
            yield staged_path
        return
    try:
        # The body reopens the inode by this name: meshio only takes paths.
        yield f"/proc/self/fd/{fd}"
        os.fsync(fd)
        temp = _hidden_temp_name(name)
        try:
            # Plain os.link(src, dst) calls link(2), which links the /proc symlink
            # itself and fails with EXDEV; with dst_dir_fd CPython calls
            # linkat(..., AT_SYMLINK_FOLLOW), which links the open inode.
            os.link(f"/proc/self/fd/{fd}", temp, dst_dir_fd=folder_fd, follow_symlinks=True)
            _publish(folder_fd, temp, name)
        except BaseException:
            # A KeyboardInterrupt between the link and the rename must not
            # leave the named temporary behind.
            with contextlib.suppress(FileNotFoundError):
                os.unlink(temp, dir_fd=folder_fd)
            raise
    finally:
        os.close(fd)


@contextlib.contextmanager
def _staged_named_file(folder: Path, folder_fd: int, name: str) -> Iterator[str]:
    """Fallback without O_TMPFILE: a hidden named temporary, removed on error."""
    temp = _hidden_temp_name(name)
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC
    fd = os.open(temp, flags, 0o666, dir_fd=folder_fd)
    try:
        try:
            yield str(folder / temp)
            os.fsync(fd)
        finally:
            os.close(fd)
        _publish(folder_fd, temp, name)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temp, dir_fd=folder_fd)
        raise


def _open_unnamed(folder: Path) -> int | None:
    """An O_TMPFILE fd in ``folder``, or None where the system lacks it."""
    if not _tmpfile_supported():
        return None
    try:
        return os.open(folder, os.O_TMPFILE | os.O_RDWR | os.O_CLOEXEC, 0o666)
    except OSError as exc:
        # EOPNOTSUPP: file system without O_TMPFILE; EISDIR/EINVAL: old kernel.
        if exc.errno in (errno.EOPNOTSUPP, errno.EISDIR, errno.EINVAL):
            return None
        raise


def _tmpfile_supported() -> bool:
    """O_TMPFILE exists and its inode can be named via /proc/self/fd (Linux)."""
    return hasattr(os, "O_TMPFILE") and os.path.isdir("/proc/self/fd")


def _publish(folder_fd: int, temp: str, name: str) -> None:
    """Atomically rename ``temp`` over ``name``; never leave ``temp`` behind."""
    try:
        os.replace(temp, name, src_dir_fd=folder_fd, dst_dir_fd=folder_fd)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(temp, dir_fd=folder_fd)
        raise
    # Make the rename durable too; some file systems cannot fsync a folder.
    with contextlib.suppress(OSError):
        os.fsync(folder_fd)


# --------------------------------------------------------------------------
# meshio formats: .vtu .vtk .msh
# --------------------------------------------------------------------------


def _write_with_meshio(
    path: Path,
    ext: str,
    mesh: QuadMesh,
    points: np.ndarray,
    elements: np.ndarray,
    patch: np.ndarray,
    fields: Mapping[str, np.ndarray] | None = None,
) -> None:
    import meshio  # lazy: ~0.1 s of imports (rich, ...) the CLI rarely needs

    file_format, data, options = _meshio_mesh(meshio, ext, mesh, points, elements, patch)
    for name, values in (fields or {}).items():
        data.cell_data[name] = [values]
    with atomic_output(path) as staged:
        meshio.write(staged, data, file_format=file_format, **options)


#: meshio cell type of quads with 4, 8, 9 nodes (VTK_QUAD, VTK_QUADRATIC_QUAD,
#: VTK_BIQUADRATIC_QUAD: corners, mid-sides, centre, as ours).
_MESHIO_QUAD = {4: "quad", 8: "quad8", 9: "quad9"}


def _meshio_mesh(
    meshio: ModuleType,
    ext: str,
    mesh: QuadMesh,
    points: np.ndarray,
    elements: np.ndarray,
    patch: np.ndarray,
) -> tuple[str, Any, dict[str, Any]]:
    """(file_format, meshio.Mesh, writer options) for ``.vtk`` (``.vtu`` has
    its own streaming writer, :mod:`quadmesh.vtu`, with the same data).

    points (N, 2) float64, elements (M, 4 | 8 | 9) int32/int64, patch (M,) int32.

    Cell data ``patch`` (coarse patch index) and ``region`` (the region's
    physical tag, as in the .msh: regions are 1, 2, ... in order of first
    use); point data one uint8 array per boundary set and node group, named
    by the set, 1 on its nodes (see :func:`_vtk_data`).

    All workarounds for meshio 5.3.5 live here:

    * ``file_format`` is always explicit: the staged path (``/proc/self/fd/N``)
      has no extension.
    * Points are padded to 3-D: the VTU/VTK writers print a "VTK requires 3D
      points" warning on stderr for 2-D points.  meshio's warnings are rich
      console prints, not ``warnings.warn``, so ``-W error`` does not see them.
    * No ``point_sets``/``cell_sets``: the VTU/VTK writers turn them into data
      arrays and *empty them on the mesh object*; the sets are written as
      point data arrays instead, on a fresh ``meshio.Mesh`` per write.
    * No ``field_data``: meshio's VTK writer drops it (the VTU writer of
      :mod:`quadmesh.vtu` writes the set names as field data).
    * Gmsh files are not written by meshio (see :mod:`quadmesh.msh`) and
      neither is Abaqus (CAX4P elements, 22-character numbers that CalculiX
      truncates at 20): see :func:`_write_inp`.
    """
    points3 = np.column_stack([points, np.zeros(points.shape[0])])
    cell_data, point_data = _vtk_data(mesh, patch, points.shape[0])
    data = meshio.Mesh(points3, [(_MESHIO_QUAD[elements.shape[1]], elements)],
                       point_data=point_data,
                       cell_data={k: [v] for k, v in cell_data.items()})
    # "vtk" would be DataFile 5.1, which VTK < 9 / ParaView < 5.9 cannot read.
    return "vtk42", data, {"binary": True}


def _vtk_data(mesh: QuadMesh, patch: np.ndarray, n_points: int) -> tuple[dict, dict]:
    """VTU/VTK cell data (``patch``, ``region``: the region's physical tag) and
    point data (uint8 0/1 per boundary set and node group, named by the set)."""
    point_data = {}
    for name in (*mesh.boundary_sets, *mesh.node_sets):
        flag = np.zeros(n_points, dtype=np.uint8)
        flag[mesh.set_nodes(name)] = 1
        point_data[name] = flag
    return {"patch": patch, "region": (mesh.regions + 1).astype(np.int32)}, point_data


def _field_data(mesh: QuadMesh) -> dict[str, np.ndarray]:
    """Set name -> [physical tag, dimension], as Gmsh's physical names (meshio's
    ``field_data``): the names of the VTU ``region`` values."""
    return {g.name: np.array([g.tag, g.dim]) for g in physical_groups(mesh)}


# --------------------------------------------------------------------------
# Our own text formats: .inp .csv
# --------------------------------------------------------------------------

#: Abaqus data lines hold at most 16 entries.
_IDS_PER_LINE = 16


def _write_inp(
    path: Path, mesh: QuadMesh, points: np.ndarray, elements: np.ndarray, element_type: str,
    progress: Callable[[int], None] = _no_progress,
) -> None:
    """Abaqus/CalculiX deck: nodes 1..N in NSET=NALL, elements 1..M in ELSET=EALL,
    then the sets.

    points (N, 2) float64, elements (M, 4 | 8) int 0-based.  For each boundary
    set ``B``: ``*NSET, NSET=B`` (its nodes, mid-side nodes included),
    ``*ELSET, ELSET=_B_Sk`` (its elements whose side k is on it) and
    ``*SURFACE, NAME=B, TYPE=ELEMENT`` over those, so ``*DSLOAD`` / ``*DLOAD``
    work on ``B``; for each node group ``*NSET``; for each region
    ``*ELSET``.  Names are written as given (Abaqus and CalculiX read labels
    case-insensitively).  No timestamp: the same mesh always gives the same
    bytes.
    """
    # One printable line that cannot start with '*' (it would be a keyword).
    title = " ".join(str(mesh.name).split())[:60].encode("ascii", "replace").decode()
    counts = f"{points.shape[0]} nodes, {elements.shape[0]} {element_type} elements"
    head = f"*HEADING\nquadmesh mesh {title}: {counts}\n*NODE, NSET=NALL\n"
    with atomic_output(path) as staged, open(staged, "wb") as fh:
        fh.write(head.encode("ascii"))
        _write_node_rows(fh, points, _INP_FIELD_WIDTH, progress)
        fh.write(f"*ELEMENT, TYPE={element_type}, ELSET=EALL\n".encode("ascii"))
        _write_element_rows(fh, elements, progress)
        for name, sides in mesh.boundary_sets.items():
            fh.write(f"*NSET, NSET={name}\n".encode("ascii"))
            _write_id_lines(fh, mesh.set_nodes(name) + 1)
        for name, nodes in mesh.node_sets.items():
            fh.write(f"*NSET, NSET={name}\n".encode("ascii"))
            _write_id_lines(fh, nodes + 1)
        regions = mesh.regions
        for r, name in enumerate(mesh.region_names):
            _write_elset(fh, name, np.flatnonzero(regions == r) + 1)
        for name, sides in mesh.boundary_sets.items():
            faces = []
            for k in range(4):
                on_k = np.unique(sides[sides[:, 1] == k, 0])
                if on_k.size:
                    _write_elset(fh, f"_{name}_S{k + 1}", on_k + 1)
                    faces.append(f"_{name}_S{k + 1}, S{k + 1}\n")
            fh.write((f"*SURFACE, NAME={name}, TYPE=ELEMENT\n" + "".join(faces))
                     .encode("ascii"))


def _write_elset(fh: BinaryIO, name: str, ids: np.ndarray) -> None:
    """``*ELSET`` of sorted 1-based ``ids`` (K,): ``GENERATE`` when they are one
    run ``a..b`` of more than three ids (e.g. a region of a single patch), else
    the ids listed.

    Abaqus allows several ``start, end, step`` lines under one ``GENERATE``,
    but meshio 5.3.5's reader takes exactly one, and repeating the keyword
    with the same name adds to the set in Abaqus but replaces it in meshio;
    so a set of several runs is listed id by id.
    """
    one_run = ids.size > 3 and int(ids[-1]) - int(ids[0]) == ids.size - 1
    if one_run:
        fh.write(f"*ELSET, ELSET={name}, GENERATE\n{int(ids[0])},{int(ids[-1])},1\n"
                 .encode("ascii"))
    else:
        fh.write(f"*ELSET, ELSET={name}\n".encode("ascii"))
        _write_id_lines(fh, ids)


def _write_id_lines(fh: BinaryIO, ids: np.ndarray) -> None:
    """1-based ids (K,), 16 to a line (the Abaqus limit), chunk by chunk."""
    ids = np.asarray(ids, dtype=np.int64)
    per = _IDS_PER_LINE
    full = ids.size - ids.size % per
    for start in range(0, full, _CHUNK_ROWS * per):
        block = ids[start:min(start + _CHUNK_ROWS * per, full)].reshape(-1, per)
        fh.write(_join_rows([_int_field(block[:, j]) for j in range(per)]))
    if full < ids.size:
        rest = ids[None, full:]            # the last, shorter line
        fh.write(_join_rows([_int_field(rest[:, j]) for j in range(rest.shape[1])]))


def _write_csv(paths: list[Path], mesh: QuadMesh, points: np.ndarray,
               elements: np.ndarray, progress: Callable[[int], None] = _no_progress) -> None:
    """``<stem>.nodes.csv``, ``<stem>.elements.csv``, ``<stem>.sets.csv``, published
    together.

    All three are staged before any is published, so a failure while writing
    leaves the old files in place (only a failure between the renames,
    microseconds apart, can pair new and old tables).

    ``sets.csv`` has one row per member: ``set,kind,id`` with kind ``node``
    (a node id: a boundary set's nodes sorted, a node group's in its order),
    ``element`` (a region's elements) or ``S1``..``S4`` (an element id whose
    face k, from its node k to node k+1, is on the boundary set; in boundary
    order).  Sets come as in the mesh: boundary sets, node groups, regions.
    """
    nodes_path, elements_path, sets_path = paths
    columns = ",".join(f"n{k + 1}" for k in range(elements.shape[1]))
    with atomic_output(sets_path) as staged_sets:
        with atomic_output(elements_path) as staged_elements:
            with atomic_output(nodes_path) as staged_nodes:
                with open(staged_nodes, "wb") as fh:
                    fh.write(b"id,x,y\n")
                    _write_node_rows(fh, points, None, progress)
                with open(staged_elements, "wb") as fh:
                    fh.write(f"id,{columns}\n".encode("ascii"))
                    _write_element_rows(fh, elements, progress)
                with open(staged_sets, "wb") as fh:
                    fh.write(b"set,kind,id\n")
                    _write_set_rows(fh, mesh)
            # nodes published here, elements and sets on leaving the outer blocks


def _write_set_rows(fh: BinaryIO, mesh: QuadMesh) -> None:
    faces = np.frombuffer(b"S1S2S3S4", dtype=np.uint8).reshape(4, 2)
    regions = mesh.regions
    tables = []                      # (set name, kind: bytes or face (K,), 1-based ids)
    for name, sides in mesh.boundary_sets.items():
        nodes = mesh.set_nodes(name)
        tables += [(name, b"node", nodes + 1), (name, sides[:, 1], sides[:, 0] + 1)]
    for name, nodes in mesh.node_sets.items():
        tables.append((name, b"node", nodes + 1))
    for r, name in enumerate(mesh.region_names):
        tables.append((name, b"element", np.flatnonzero(regions == r) + 1))
    for name, kind, ids in tables:
        for start in range(0, ids.size, _CHUNK_ROWS):
            stop = start + _CHUNK_ROWS
            block = ids[start:stop].astype(np.int64)
            k = block.size
            kind_field = _constant_field(kind, k) if isinstance(kind, bytes) else \
                (faces[kind[start:stop]], np.ones((k, 2), dtype=bool))
            fh.write(_join_rows([_constant_field(name.encode("ascii"), k), kind_field,
                                 _int_field(block)]))


def _constant_field(text: bytes, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The same ASCII ``text`` on each of ``k`` rows, as a field (K, W)."""
    chars = np.frombuffer(text, dtype=np.uint8)[None, :]
    return (np.broadcast_to(chars, (k, chars.shape[1])),
            np.ones((k, chars.shape[1]), dtype=bool))


def _write_node_rows(fh: BinaryIO, points: np.ndarray, max_width: int | None,
                     progress: Callable[[int], None] = _no_progress) -> None:
    """Rows ``id,x,y`` (1-based ids) for points (N, 2) float64, chunk by chunk."""
    for start in range(0, points.shape[0], _CHUNK_ROWS):
        xy = points[start : start + _CHUNK_ROWS]
        ids = np.arange(start + 1, start + 1 + xy.shape[0], dtype=np.int64)
        chars, keep = _real_field(xy.ravel(), max_width)
        chars, keep = chars.reshape(*xy.shape, -1), keep.reshape(*xy.shape, -1)
        fields = [_int_field(ids), (chars[:, 0], keep[:, 0]), (chars[:, 1], keep[:, 1])]
        fh.write(_join_rows(fields))
        progress(xy.shape[0])


def _write_element_rows(fh: BinaryIO, elements: np.ndarray,
                        progress: Callable[[int], None] = _no_progress) -> None:
    """Rows ``id,n1,...,nk`` (all 1-based) for elements (M, k) int, chunk by chunk."""
    for start in range(0, elements.shape[0], _CHUNK_ROWS):
        block = elements[start : start + _CHUNK_ROWS].astype(np.int64) + 1
        ids = np.arange(start + 1, start + 1 + block.shape[0], dtype=np.int64)
        fields = [_int_field(ids)] + [_int_field(block[:, j]) for j in range(block.shape[1])]
        fh.write(_join_rows(fields))
        progress(block.shape[0])


# --------------------------------------------------------------------------
# Vectorised number formatting
#
# A field is (chars, keep): chars (K, W) uint8 right- or left-aligned text,
# keep (K, W) bool marking the characters that belong to the text.  Rows are
# assembled by concatenating fields with ',' / '\n' columns and keeping the
# marked characters: one boolean-index pass, no per-row Python.
# --------------------------------------------------------------------------


def _int_field(values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Decimal digits of non-negative ints (K,) as a field (K, W) (see above)."""
    top = int(values.max()) if values.size else 0
    # uint32 division by a scalar is several times faster than int64 division.
    rest = values.astype(np.uint32 if top < 2**32 else np.uint64)
    width = len(str(top))
    chars = np.empty((values.shape[0], width), dtype=np.uint8)
    keep = np.empty((values.shape[0], width), dtype=bool)
    for column in range(width - 1, -1, -1):  # least significant digit first
        keep[:, column] = rest > 0  # False on leading zeros
        quotient = rest // 10
        chars[:, column] = rest - quotient * 10 + ord("0")
        rest = quotient
    keep[:, -1] = True  # 0 is written "0"
    return chars, keep


def _text_field(texts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """ASCII strings (K,) object as a field (K, W); NUL padding is dropped."""
    fixed = texts.astype(np.bytes_)  # (K,) |S W, NUL padded on the right
    chars = fixed.view(np.uint8).reshape(fixed.shape[0], fixed.dtype.itemsize)
    return chars, chars != 0


def _join_rows(fields: list[tuple[np.ndarray, np.ndarray]]) -> bytes:
    """Rows ``f1,f2,...,fk\\n`` from fields of equal length K."""
    n_rows = fields[0][0].shape[0]
    chars, keeps = [], []
    for j, (c, k) in enumerate(fields):
        sep = ord("\n") if j == len(fields) - 1 else ord(",")
        chars += [c, np.full((n_rows, 1), sep, dtype=np.uint8)]
        keeps += [k, np.ones((n_rows, 1), dtype=bool)]
    return np.hstack(chars)[np.hstack(keeps)].tobytes()


def _real_field(values: np.ndarray, max_width: int | None) -> tuple[np.ndarray, np.ndarray]:
    """The texts of :func:`_real_texts` for float64 ``values`` (K,) as a field.

    The same bytes, faster: :func:`quadmesh.floattext.repr_field` computes
    ``repr`` for the whole array by integer arithmetic (about 3x faster than
    ``repr`` itself); the few values it leaves (|x| < 1e-4 or >= 2**49, zero
    excepted) and, with ``max_width``, the texts longer than that (only
    0 < |x| < 0.1 can be, in its range) go through :func:`_real_texts`.
    """
    chars, keep, done = floattext.repr_field(values)
    redo = ~done
    if max_width is not None:
        small = np.flatnonzero(done & (np.abs(values) < 0.1))
        redo[small[keep[small].sum(axis=1) > max_width]] = True
    redo = np.flatnonzero(redo)
    if redo.size:
        texts, text_keep = _text_field(_real_texts(values[redo], max_width))
        width = texts.shape[1]
        if width > chars.shape[1]:
            pad = width - chars.shape[1]
            chars = np.pad(chars, ((0, 0), (0, pad)))
            keep = np.pad(keep, ((0, 0), (0, pad)))
        chars[redo, :width], keep[redo, :width] = texts, text_keep
        keep[redo, width:] = False
    return chars, keep


def _real_texts(values: np.ndarray, max_width: int | None) -> np.ndarray:
    """Decimal text (K,) object of float64 values (K,), exact when it can be.

    Each text is Python's ``repr``: the shortest string that reads back as
    exactly the same double.  With ``max_width`` (for CalculiX) a text that is
    too long first loses the leading zero of ``0.xxx`` (``-.0476...``: Fortran
    reads it), then falls back to the most precise ``%.Pg`` text that fits.
    The result is exact whenever any text of that width is, in particular for
    every value with ``0.01 <= |x| < 1e16`` at width 20.  Otherwise it is the
    nearest text that fits: relative error < 5e-16 for ``1e-3 <= |x| < 0.01``,
    < 5e-15 for ``1e-5 <= |x| < 1e100``, < 5e-13 for any double.
    """
    if not values.size:
        return np.empty(0, dtype=object)
    # str(list) runs float.__repr__ in C for the whole chunk: the fastest way
    # to the shortest round-trip text (a map/listcomp is ~20 % slower).
    texts = np.array(str(values.tolist())[1:-1].split(", "), dtype=object)
    if max_width is not None:
        too_long = np.flatnonzero(_lengths(texts) > max_width)
        if too_long.size:
            texts[too_long] = _fitted_texts(values[too_long], texts[too_long], max_width)
    return texts


def _fitted_texts(values: np.ndarray, texts: np.ndarray, max_width: int) -> np.ndarray:
    """Texts (K,) object for values (K,) whose repr ``texts`` exceed max_width.

    Candidates in order of precision: the repr itself, then ``%.16g`` down to
    ``%.1g`` (``-5e-324``, 7 characters, always fits); each value takes the
    first that fits.  Usually one or two passes over a small subset.
    """
    fitted = np.empty(values.shape[0], dtype=object)
    todo = np.arange(values.shape[0])
    for precision in (None, *range(16, 0, -1)):
        subset = values[todo]
        candidates = texts[todo] if precision is None else _g_texts(subset, precision)
        candidates = _without_leading_zero(subset, candidates)
        fits = _lengths(candidates) <= max_width
        # Rounding up just below DBL_MAX would read back as infinity.
        fits[fits] = np.isfinite(candidates[fits].astype(np.float64))
        fitted[todo[fits]] = candidates[fits]
        todo = todo[~fits]
        if not todo.size:
            break
    return fitted


def _g_texts(values: np.ndarray, precision: int) -> np.ndarray:
    """``%.{precision}g`` texts (K,) object of values (K,), exponents compacted."""
    joined = (f"%.{precision}g\n" * values.size) % tuple(values.tolist())
    return np.array(_compact_exponents(joined).split("\n")[:-1], dtype=object)


def _without_leading_zero(values: np.ndarray, texts: np.ndarray) -> np.ndarray:
    """``0.25`` -> ``.25``, ``-0.25`` -> ``-.25`` for |value| < 1 (fixed notation)."""
    below_one = np.abs(values) < 1
    if not below_one.any():
        return texts
    out = texts.copy()
    # For |x| < 1 the first "0." is the leading one; scientific texts have none.
    shortened = np.char.replace(texts[below_one].astype(str), "0.", ".", count=1)
    out[below_one] = shortened.astype(object)
    return out


def _compact_exponents(text: str) -> str:
    """``1e+16`` -> ``1e16``, ``1e-05`` -> ``1e-5`` (Fortran and Python read both)."""
    return text.replace("e+", "e").replace("e0", "e").replace("e-0", "e-")


def _lengths(texts: np.ndarray) -> np.ndarray:
    return np.fromiter(map(len, texts), dtype=np.int64, count=texts.size)


# --------------------------------------------------------------------------
# Reading quad meshes: meshio's formats and Abaqus .inp
# --------------------------------------------------------------------------

#: meshio cell types read as quads (corners first: quad8 / quad9 by their corners).
_QUAD_TYPES = ("quad", "quad8", "quad9")
#: Cell types skipped without a note (boundary lines and points of a 2-D mesh).
_LOWER_TYPES = ("vertex", "line", "line3", "line4")
#: Abaqus 2-D element families; the digit after the family is the node count
#: (4, 8, 9: quads; 3, 6: triangles).  Longest names first.
_INP_FAMILIES = ("CPEG", "CGAX", "SFM3D", "DCAX", "DC2D", "CPE", "CPS", "CAX", "M3D",
                 "R3D", "DS", "S")
#: Abaqus line elements (trusses, beams), skipped without a note.
_INP_LINE_FAMILIES = ("T2D", "T3D", "B21", "B22", "B23", "B31", "B32", "B33")


def read(path: str | os.PathLike[str], notes: list[str] | None = None) -> QuadMesh:
    """Read the quadrilaterals of a planar mesh file.

    Abaqus / CalculiX ``.inp`` (``*NODE`` and ``*ELEMENT`` blocks, any 2-D
    quad type: CPS4, CPE8R, CAX4, S4R, M3D9, ...) is read here; every other
    extension goes to ``meshio.read`` (Gmsh ``.msh``, ``.vtu``, ``.vtk``, ...).
    Eight- and nine-node quads are read by their four corners.  Lines and
    points are skipped; triangles and other cells are skipped with a note.

    The mesh must be planar (``z`` constant).  If the quads turn clockwise as
    a whole (a mesh seen from -z), each is reversed, with a note, so that
    the metrics measure shape rather than the file's orientation; quads that
    turn against the rest stay as they are (inverted).

    Parameters
    ----------
    path : str or PathLike
    notes : list of str, optional
        Receives one line per thing the reader skipped or changed.

    Returns
    -------
    QuadMesh
        ``points`` (N, 2) float64, ``quads`` (M, 4) int64, ``name`` the file's
        stem, and ``patch`` (M,) int32: the file's ``patch`` cell data when
        every quad block has it (quadmesh's own .vtu/.vtk), else the index of
        each quad's cell block (a Gmsh surface, an ``*ELEMENT`` block).

    Raises
    ------
    MeshReadError
        One line naming the file and the problem: missing, unreadable, not a
        mesh, no quads, not planar, bad node references.
    """
    path = Path(path)
    file = str(path)
    if not path.exists():
        raise MeshReadError("no such file", file=file)
    if path.is_dir():
        raise MeshReadError("is a directory, not a mesh file", file=file)
    notes = [] if notes is None else notes
    if path.suffix.lower() == ".inp":
        points, blocks = _read_inp(path)
    else:
        points, blocks = _read_with_meshio(path)
    quads, patches = [], []
    skipped: dict[str, int] = {}
    for kind, cells, patch in blocks:
        if kind in _QUAD_TYPES:
            quads.append(np.asarray(cells)[:, :4].astype(np.int64))
            patches.append(patch if patch is not None and np.size(patch) == len(cells)
                           else None)
        elif kind not in _LOWER_TYPES:
            skipped[kind] = skipped.get(kind, 0) + len(cells)
    if skipped:
        what = ", ".join(f"{count:,} {kind}" for kind, count in skipped.items())
        notes.append(f"{file}: skipped {what} cells (only quadrilaterals are measured)")
    if not quads or not sum(q.shape[0] for q in quads):
        found = ", ".join(sorted(skipped)) or "none"
        raise MeshReadError(f"no quadrilateral cells (other cells: {found})", file=file)
    if all(p is not None for p in patches):
        patch = np.concatenate([np.asarray(p).reshape(-1) for p in patches])
    else:
        patch = np.repeat(np.arange(len(quads)), [q.shape[0] for q in quads])
    quads = np.concatenate(quads)
    points = np.asarray(points, dtype=np.float64)
    if points.ndim != 2 or points.shape[1] not in (2, 3) or not np.isfinite(points).all():
        raise MeshReadError("node coordinates are not finite 2-D or 3-D points", file=file)
    if points.shape[1] == 3:
        z = points[:, 2][np.unique(quads)]
        extent = float(np.ptp(points[:, :2], axis=0).max()) if points.size else 0.0
        if z.size and float(np.ptp(z)) > 1e-9 * max(extent, 1e-300):
            raise MeshReadError(f"not a planar mesh: z runs from {z.min():.6g} to "
                                f"{z.max():.6g}", file=file)
        points = points[:, :2]
    if quads.min() < 0 or quads.max() >= points.shape[0]:
        raise MeshReadError("a cell refers to a node that does not exist", file=file)
    points = np.ascontiguousarray(points)
    x, y = points[:, 0][quads], points[:, 1][quads]
    area = 0.5 * (x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum()
    if area < 0:
        quads = quads[:, ::-1].copy()
        notes.append(f"{file}: the quads turn clockwise; measured with their node order "
                     f"reversed")
    return QuadMesh(points=points, quads=np.ascontiguousarray(quads),
                    patch=patch.astype(np.int32), name=path.stem)


def _read_with_meshio(path: Path):
    """(points, [(cell type, cells, patch)]) from :func:`read_meshio`."""
    mesh = read_meshio(path)
    patch = mesh.cell_data.get("patch", [None] * len(mesh.cells))
    return mesh.points, [(block.type, block.data, p) for block, p in zip(mesh.cells, patch)]


def _read_inp(path: Path):
    """Nodes and elements of an Abaqus deck: (points (N, 3), [(meshio type, (K, k))])."""
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise MeshReadError(f"cannot read: {exc.strerror}", file=str(path)) from None
    file = str(path)
    node_ids, node_xyz, blocks = [], [], []
    lines = text.splitlines()
    keyword_at = [i for i, line in enumerate(lines) if line.lstrip().startswith("*")
                  and not line.lstrip().startswith("**")]
    if not keyword_at:
        raise MeshReadError("not an Abaqus input deck (no *KEYWORD lines)", file=file)
    for start, end in zip(keyword_at, keyword_at[1:] + [len(lines)]):   # the blocks
        words = [w.strip() for w in lines[start].lstrip()[1:].split(",")]
        keyword = words[0].upper()
        params = {k.strip().upper(): v.strip() for k, _, v in
                  (w.partition("=") for w in words[1:])}
        if keyword not in ("NODE", "ELEMENT"):
            continue
        body = [(number + 1, line) for number, line in enumerate(lines[start + 1:end], start + 1)
                if line.strip() and not line.lstrip().startswith("**")]
        if keyword == "NODE":
            rows = _inp_rows(body, None, file)
            node_ids.append(rows[:, 0])
            node_xyz.append(np.pad(rows[:, 1:], ((0, 0), (0, 4 - rows.shape[1]))))
            continue
        etype = params.get("TYPE", "").upper()
        if etype.startswith(_INP_LINE_FAMILIES):
            continue                       # trusses and beams: a 2-D mesh's edges
        nodes = _inp_nodes_per_element(etype)
        if nodes is None:
            blocks.append((f"Abaqus {etype or 'untyped'}", body, None))
            continue
        rows = _inp_rows(body, nodes + 1, file)
        if (rows != np.round(rows)).any():
            raise MeshReadError(f"*ELEMENT, TYPE={etype}: ids must be integers",
                                file=file, line=start + 1)
        kind = {4: "quad", 8: "quad8", 9: "quad9", 3: "triangle", 6: "triangle6"}[nodes]
        blocks.append((kind, rows[:, 1:].astype(np.int64), None))
    if not node_ids:
        raise MeshReadError("no *NODE data", file=file)
    ids = np.concatenate(node_ids)
    xyz = np.concatenate(node_xyz)
    if ids.size and (ids != np.round(ids)).any():
        raise MeshReadError("node ids must be integers", file=file)
    order = np.argsort(ids, kind="stable")
    ids = ids[order]
    if (np.diff(ids) == 0).any():
        raise MeshReadError(f"node {int(ids[np.flatnonzero(np.diff(ids) == 0)[0]])} "
                            f"is defined twice", file=file)
    xyz = xyz[order]
    out = []
    for kind, cells, _ in blocks:
        if not isinstance(cells, np.ndarray):
            out.append((kind, cells, None))
            continue
        where = np.searchsorted(ids, cells)
        where = np.minimum(where, ids.size - 1)
        missing = ids[where] != cells
        if missing.any():
            raise MeshReadError(f"an element refers to node {int(cells[missing][0])}, "
                                f"which no *NODE block defines", file=file)
        out.append((kind, where, None))
    return xyz, out


def _inp_nodes_per_element(etype: str) -> int | None:
    for family in _INP_FAMILIES:
        if etype.startswith(family):
            rest = etype[len(family):]
            if rest[:1] in ("3", "4", "6", "8", "9") and (len(rest) == 1 or not rest[1].isdigit()):
                return int(rest[0])
            return None
    return None


def _inp_rows(body: list[tuple[int, str]], width: int | None, file: str) -> np.ndarray:
    """The numbers of a data block (``(line number, text)`` pairs) as float rows.

    Elements: ``width`` numbers per row, which may wrap onto the next line.
    Nodes (``width=None``): one row per line, all ``id, x, y`` or all
    ``id, x, y, z``.
    """
    if not body:
        return np.zeros((0, width or 3))
    tokens = [line.replace(",", " ").split() for _, line in body]
    try:
        values = np.array([t for row in tokens for t in row], dtype=np.float64)
    except ValueError:
        for (number, _), row in zip(body, tokens):     # error path only: find the line
            for token in row:
                try:
                    float(token)
                except ValueError:
                    raise MeshReadError(f"not a number: {token!r}", file=file,
                                        line=number) from None
        raise
    if width is None:
        sizes = {len(row) for row in tokens}
        if len(sizes) > 1 or not sizes <= {3, 4}:
            bad = next(number for (number, _), row in zip(body, tokens)
                       if len(row) != len(tokens[0]) or len(row) not in (3, 4))
            raise MeshReadError("*NODE lines must all read id, x, y or all id, x, y, z",
                                file=file, line=bad)
        width = len(tokens[0])
    elif values.size % width:
        raise MeshReadError(f"element data does not come in rows of {width} numbers "
                            f"(id and {width - 1} nodes)", file=file, line=body[0][0])
    return values.reshape(-1, width)
