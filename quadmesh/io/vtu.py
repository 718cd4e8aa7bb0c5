"""A streaming VTK XML (.vtu) writer: binary, raw appended data.

meshio's VTU writer builds the whole file's arrays in memory (points padded to
3-D, connectivity, offsets, types: several copies of a 100M-quad mesh); this
one writes each array in blocks straight from the mesh's own arrays, so the
extra memory is a few MB whatever the mesh size.  The file is the same kind
meshio writes with ``binary=True, compression=None`` (``header_type="UInt64"``,
``encoding="raw"``) and meshio, VTK and ParaView read it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import BinaryIO

import numpy as np

#: VTK cell type ids of the cells we write.
VTK_TYPES = {4: 9, 8: 23, 9: 28}      # VTK_QUAD, VTK_QUADRATIC_QUAD, VTK_BIQUADRATIC_QUAD

#: Rows per block while streaming (bounds the temporaries to a few MB).
BLOCK = 1 << 18

_VTK_NAMES = {
    np.dtype(np.float64): "Float64", np.dtype(np.float32): "Float32",
    np.dtype(np.int64): "Int64", np.dtype(np.int32): "Int32",
    np.dtype(np.int16): "Int16", np.dtype(np.int8): "Int8",
    np.dtype(np.uint8): "UInt8", np.dtype(np.uint32): "UInt32",
    np.dtype(np.uint64): "UInt64", np.dtype(np.bool_): "UInt8",
}


def write_vtu(fh: BinaryIO, points: np.ndarray, cells: np.ndarray, *,
              cell_data: Mapping[str, np.ndarray] | None = None,
              point_data: Mapping[str, np.ndarray] | None = None,
              field_data: Mapping[str, np.ndarray] | None = None,
              progress: Callable[[int], None] | None = None) -> None:
    """Write an unstructured grid of one cell kind to the binary file ``fh``.

    points : (N, 2) or (N, 3) float64 (2-D points are written with z = 0);
    cells : (M, 4), (M, 8) or (M, 9) integer node indices (quad, quad8, quad9);
    cell_data, point_data : name -> (M,) / (N,) or (M, c) / (N, c) arrays;
    field_data : name -> small integer array (K,), written inline as ASCII in
    the grid's ``<FieldData>`` (quadmesh: set name -> [physical tag, dim]);
    progress(rows) is told of every block of points and of cells written.
    """
    cell_data = dict(cell_data or {})
    point_data = dict(point_data or {})
    n, m, k = points.shape[0], cells.shape[0], cells.shape[1]
    index = np.dtype(np.int64) if cells.dtype.itemsize > 4 or m * k >= 2**31 else \
        np.dtype(np.int32)
    arrays = [  # (xml section, name, dtype, components, n_values, block writer)
        ("Points", "Points", np.dtype(np.float64), 3, n, _points_blocks(points)),
        ("Cells", "connectivity", index, 1, m * k, _array_blocks(cells, index)),
        ("Cells", "offsets", index, 1, m, _offsets_blocks(m, k, index)),
        ("Cells", "types", np.dtype(np.uint8), 1, m, _fill_blocks(m, VTK_TYPES[k])),
    ]
    for section, data, count in (("CellData", cell_data, m), ("PointData", point_data, n)):
        for name, values in data.items():
            values = np.asarray(values)
            if values.shape[0] != count:
                raise ValueError(f"{section} {name!r} has {values.shape[0]} rows, "
                                 f"expected {count}")
            dtype = np.dtype(np.uint8) if values.dtype == np.bool_ else values.dtype
            if dtype not in _VTK_NAMES:
                raise ValueError(f"{section} {name!r}: unsupported dtype {values.dtype}")
            comps = 1 if values.ndim == 1 else int(np.prod(values.shape[1:]))
            arrays.append((section, name, dtype, comps, values.shape[0],
                           _array_blocks(values.reshape(count, comps), dtype)))

    offset = 0
    xml: dict[str, list[str]] = {"Points": [], "Cells": [], "CellData": [], "PointData": []}
    for section, name, dtype, comps, rows, _ in arrays:
        xml[section].append(
            f'<DataArray type="{_VTK_NAMES[dtype]}" Name="{_escape(name)}" '
            + (f'NumberOfComponents="{comps}" ' if comps > 1 else "")
            + f'format="appended" offset="{offset}"/>')
        offset += 8 + rows * comps * dtype.itemsize
    head = ['<?xml version="1.0"?>',
            '<VTKFile type="UnstructuredGrid" version="1.0" byte_order="LittleEndian" '
            'header_type="UInt64">',
            "<UnstructuredGrid>"]
    if field_data:
        head.append("<FieldData>")
        for name, values in field_data.items():
            values = np.asarray(values, dtype=np.int64).ravel()
            head.append(f'<DataArray type="Int64" Name="{_escape(name)}" '
                        f'NumberOfTuples="{values.size}" format="ascii">'
                        + " ".join(map(str, values.tolist())) + "</DataArray>")
        head.append("</FieldData>")
    head.append(f'<Piece NumberOfPoints="{n}" NumberOfCells="{m}">')
    for section in ("Points", "Cells", "CellData", "PointData"):
        if xml[section]:
            head += [f"<{section}>", *xml[section], f"</{section}>"]
    head += ["</Piece>", "</UnstructuredGrid>", '<AppendedData encoding="raw">', "_"]
    fh.write("\n".join(head).encode("ascii"))
    for _, name, dtype, comps, rows, blocks in arrays:
        fh.write(np.uint64(rows * comps * dtype.itemsize).tobytes())
        # points and connectivity (blocks of rows) are the bulk: the progress
        bulk = progress is not None and name in ("Points", "connectivity")
        for block in blocks:
            fh.write(memoryview(np.ascontiguousarray(block)).cast("B"))
            if bulk:
                progress(len(block))
    fh.write(b"\n</AppendedData>\n</VTKFile>\n")


def _escape(text: str) -> str:
    return (text.replace("&", "&amp;").replace('"', "&quot;")
            .replace("<", "&lt;").replace(">", "&gt;"))


def _points_blocks(points: np.ndarray):
    n = points.shape[0]
    block = np.zeros((min(BLOCK, n), 3), dtype="<f8")
    for a in range(0, n, BLOCK):
        rows = points[a:a + BLOCK]
        out = block[:rows.shape[0]]
        out[:, :rows.shape[1]] = rows
        yield out


def _array_blocks(values: np.ndarray, dtype: np.dtype):
    dtype = np.dtype(dtype).newbyteorder("<")
    for a in range(0, values.shape[0], BLOCK):
        yield values[a:a + BLOCK].astype(dtype, copy=False)


def _offsets_blocks(m: int, k: int, dtype: np.dtype):
    for a in range(0, m, BLOCK):
        yield (np.arange(a + 1, min(m, a + BLOCK) + 1, dtype=np.int64) * k).astype(
            np.dtype(dtype).newbyteorder("<"), copy=False)


def _fill_blocks(m: int, value: int):
    block = np.full(min(BLOCK, m), value, dtype=np.uint8)
    for a in range(0, m, BLOCK):
        yield block[:min(BLOCK, m - a)]
