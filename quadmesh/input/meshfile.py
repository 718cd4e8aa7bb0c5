"""Mesh files through meshio's readers, without meshio's exits and prints."""

from __future__ import annotations
import os
from pathlib import Path
from ..errors import MeshReadError


def read_meshio(path: str | os.PathLike[str]):
    """The ``meshio.Mesh`` of ``path`` from meshio's reader(s) for the extension.

    The format modules are called directly (``meshio.gmsh.read``, ...):
    ``meshio.read`` prints failed attempts on stdout and exits the process
    when no reader succeeds.  Raises :class:`MeshReadError` (one line) when
    no reader can read the file.
    """
    import contextlib
    import io as text_io

    import meshio

    path = Path(path)
    file = str(path)
    ext = path.suffix.lower()
    formats = sorted(meshio.extension_to_filetypes.get(ext, []), key=lambda f: f != "gmsh")
    if not formats:
        shown = f"'{ext}'" if ext else "no extension"
        raise MeshReadError(f"unknown mesh format ({shown}); quadmesh reads .inp and "
                            f"meshio's formats (.msh, .vtu, .vtk, ...)", file=file)
    reasons = []
    for name in formats:
        reader = getattr(meshio, name.split("-")[0], None)
        try:
            with contextlib.redirect_stdout(text_io.StringIO()):
                mesh = reader.read(file)
        except Exception as exc:  # noqa: BLE001 - a reader raises anything on a bad file
            reasons.append(" ".join(str(exc).split()) or f"not a valid {name} file")
            continue
        return mesh
    raise MeshReadError(f"cannot read as {' or '.join(formats)}: {reasons[0]}"[:300], file=file)
