"""Drawing files as outlines: which reader a file needs, and the case keys
``domain: {file:, dxf_layers:, units:, tolerance:}``.

The readers (:mod:`quadmesh.dxf`, :mod:`quadmesh.svg`) turn entities into
pieces; :mod:`quadmesh.drawing` joins the pieces into loops.
"""

from __future__ import annotations

from pathlib import Path

from .drawing import DrawingError
from .outline import Domain


#: File name endings read as drawings.
DRAWING_SUFFIXES = (".dxf", ".svg")
#: Keys of ``domain: {file: ...}``.
FILE_KEYS = ("file", "dxf_layers", "units", "tolerance")


def read_drawing(path, size: float, *, layers=None, units=None, tolerance=None,
                 file: str | None = None) -> Domain:
    """The :class:`Domain` of a DXF or SVG drawing (by its ending), with its notes.

    Raises :class:`DrawingError`.
    """
    from dataclasses import replace

    suffix = Path(path).suffix.lower()
    if suffix == ".dxf":
        from .dxf import read_dxf
        domain, notes = read_dxf(path, size, layers=layers, units=units,
                                 tolerance=tolerance, file=file)
    elif suffix == ".svg":
        from .svg import read_svg
        domain, notes = read_svg(path, size, units=units, tolerance=tolerance, file=file)
    else:
        raise DrawingError(f"not a DXF or SVG drawing (the name ends in "
                           f"{suffix or 'nothing'!r}; drawings end in "
                           f"{' or '.join(DRAWING_SUFFIXES)})")
    return replace(domain, notes=tuple(notes))


def _readable(path: Path) -> str | None:
    if not path.exists():
        return "no such file"
    if path.is_dir():
        return "is a directory, not a drawing"
    return None


def parse_file_domain(v, value: dict, size_value, key=("domain",)) -> Domain:
    """``domain: {file: part.dxf, dxf_layers: [...], units: mm, tolerance: 1.0e-6}``.

    The path is relative to the case file; errors are located in the case.
    """
    from .outline import _kind, _positive

    item = v.mapping(value, key, FILE_KEYS, "a drawing domain")
    name = item["file"]
    if not isinstance(name, str) or not name:
        raise v.error(f"must be the drawing's file name, got {_kind(name)} "
                      f"{name!r}"[:200], key + ("file",))
    size = _positive(v, size_value, ("size",), "size")
    base = Path(v.file).parent if v.file else Path.cwd()
    path = base / name
    suffix = path.suffix.lower()
    if suffix not in DRAWING_SUFFIXES:
        raise v.error(f"{name}: not a DXF or SVG drawing (the name ends in "
                      f"{suffix or 'nothing'!r}; drawings end in "
                      f"{' or '.join(DRAWING_SUFFIXES)})", key + ("file",))
    layers = None
    if "dxf_layers" in item:
        layers = item["dxf_layers"]
        lkey = key + ("dxf_layers",)
        if suffix != ".dxf":
            raise v.error("dxf_layers chooses the layers of a DXF drawing; this is an "
                          "SVG", lkey)
        if not isinstance(layers, list) or not layers:
            raise v.error(f"must be a non-empty list of layer names, got "
                          f"{_kind(layers)}", lkey)
        for i, layer in enumerate(layers):
            if isinstance(layer, bool) or not isinstance(layer, (str, int)):
                raise v.error(f"a layer name is text, got {_kind(layer)} {layer!r}"[:200],
                              lkey + (i,))
        layers = [str(layer) for layer in layers]
    units = None
    if "units" in item:
        from .dxf import UNIT_CODES
        units = item["units"]
        if units not in UNIT_CODES:
            raise v.error(f"must be one of {', '.join(UNIT_CODES)}, got {_kind(units)} "
                          f"{units!r}"[:200], key + ("units",))
    tolerance = None
    if "tolerance" in item:
        tolerance = _positive(v, item["tolerance"], key + ("tolerance",), "tolerance")
    problem = _readable(path)             # after the keys: their errors need no file
    if problem:
        raise v.error(f"{path}: {problem}", key + ("file",))
    try:
        return read_drawing(path, size, layers=layers, units=units, tolerance=tolerance,
                            file=str(path))
    except DrawingError as exc:
        item_index = getattr(exc, "item", None)
        if item_index is not None:
            raise v.error(exc.message, key + ("dxf_layers", item_index)) from None
        where = f"{path}: {exc.entity}: " if exc.entity else f"{path}: "
        raise v.error(where + exc.message, key + ("file",)) from None
