"""DXF drawings as outlines, read through ezdxf.

Model-space entities become :class:`~quadmesh.drawing.Piece` s:

- LINE; ARC and CIRCLE (true circular arcs: the mesh nodes lie on them);
- LWPOLYLINE and 2-D POLYLINE, whose bulges are true arcs; 3-D POLYLINE;
- SPLINE and ELLIPSE, flattened finely (a sagitta of :data:`FINE` times the
  size) into one curve each, which the outline cuts like any segment and the
  mesh nodes follow.

Block references (INSERT, MINSERT) are expanded as ezdxf's
``virtual_entities`` places them (the insert's position, rotation, scales and
mirroring; nested blocks too; an arc under an uneven scale becomes an
ellipse), and an entity on layer ``0`` inside a block takes the layer of the
INSERT that places it, as AutoCAD draws it.

Each layer is a boundary set named by :func:`quadmesh.names.set_name` (the
default layer ``0`` is ``layer-0``); ``layers`` keeps only the layers named
(case-insensitively, as CAD programs compare them).  Annotation
(:data:`ANNOTATION`: dimensions, text, hatches, points, leaders, ...) is not
geometry: it is left out, with one note counting it by kind.  Any other
entity kind on a kept layer (3DFACE, MESH, REGION, ...) is an error naming
it (``MESH #2C on layer 'parts'``): leave its layer out.  ``$INSUNITS`` is
reported, and with ``units`` the drawing is scaled from its units into those.
"""

from __future__ import annotations

import math

import numpy as np

from .drawing import (MAX_CHORDS, DrawingError, _check_count, annotation_note, arc, bulge_arc,
    build_domain, check_file_size, curve, line, polyline)
from .names import set_names

SUPPORTED = ("LINE", "ARC", "CIRCLE", "LWPOLYLINE", "POLYLINE", "SPLINE", "ELLIPSE")
#: Entity kinds that annotate a drawing rather than bound its part: left out,
#: counted in one note.  (XLINE and RAY are infinite construction lines.)
ANNOTATION = frozenset({
    "DIMENSION", "ARC_DIMENSION", "LARGE_RADIAL_DIMENSION", "LEADER", "MULTILEADER",
    "MLEADER", "TOLERANCE", "TEXT", "MTEXT", "ATTRIB", "ATTDEF", "SHAPE", "ACAD_TABLE",
    "HATCH", "MPOLYGON", "WIPEOUT", "POINT", "IMAGE", "PDFUNDERLAY", "DWFUNDERLAY",
    "DGNUNDERLAY", "OLE2FRAME", "VIEWPORT", "XLINE", "RAY"})
#: Deepest nesting of block references expanded (a bound, and a guard against
#: a block that inserts itself).
MAX_BLOCK_DEPTH = 32
#: Length units by the name a case gives (``units:``), as $INSUNITS codes.
UNIT_CODES = {"mm": 4, "cm": 5, "dm": 14, "m": 6, "km": 7, "um": 13, "in": 1, "ft": 2,
              "yd": 10, "mi": 3}
#: Millimetres per unit, by $INSUNITS code.
MM_PER_UNIT = {1: 25.4, 2: 304.8, 3: 1_609_344.0, 4: 1.0, 5: 10.0, 6: 1000.0,
               7: 1e6, 8: 25.4e-6, 9: 0.0254, 10: 914.4, 11: 1e-7, 12: 1e-6, 13: 1e-3,
               14: 100.0, 15: 1e4, 16: 1e5, 17: 1e12, 18: 1.495978707e14,
               19: 9.4607304725808e18, 20: 3.0856775814913673e19}
#: Fine flattening of splines and ellipses (their sagitta, as a fraction of the
#: size): the polyline the outline's curve follows.
FINE = 1e-3


def unit_scale(code: int, units: str | None, file: str) -> tuple[float, str]:
    """(factor from the drawing's units to ``units``, a note saying so)."""
    from ezdxf.units import unit_name

    name = unit_name(code) if code in MM_PER_UNIT else "unitless"
    if code not in MM_PER_UNIT:
        tail = (f"units: {units} taken as its unit" if units else
                "coordinates are used as drawn")
        return 1.0, f"{file}: the drawing has no units ($INSUNITS {code}); {tail}"
    if units is None:
        return 1.0, (f"{file}: drawing units are {name.lower()} ($INSUNITS {code}); "
                     f"the mesh and the size are in {name.lower()}")
    factor = MM_PER_UNIT[code] / MM_PER_UNIT[UNIT_CODES[units]]
    return factor, (f"{file}: drawing units are {name.lower()} ($INSUNITS {code}); "
                    f"scaled by {factor:.10g} to {units}")


def read_dxf(path, size: float, *, layers=None, units: str | None = None,
             tolerance: float | None = None, file: str | None = None):
    """The :class:`~quadmesh.outline.Domain` of the DXF drawing at ``path``.

    ``size`` is the mesh size in the mesh's units (``units``, else the
    drawing's); ``layers`` the layer names to keep (None: all); ``tolerance``
    the end-point tolerance in the mesh's units.  Returns ``(domain, notes)``,
    notes being lines for stderr.  Raises
    :class:`~quadmesh.drawing.DrawingError` (``item`` is set to the index
    into ``layers`` of a layer the drawing does not have).
    """
    import ezdxf

    file = file or str(path)
    check_file_size(path)
    try:
        doc = ezdxf.readfile(str(path))
    except ezdxf.DXFError as exc:
        raise DrawingError(f"not a DXF file that ezdxf can read: {_one_line(exc)}") from None
    except (OSError, UnicodeError, ValueError) as exc:
        raise DrawingError(f"not a DXF file: {_one_line(exc)}") from None
    code = int(doc.header.get("$INSUNITS", 0) or 0)
    factor, note = unit_scale(code, units, file)
    table = {layer.dxf.name.casefold(): layer.dxf.name for layer in doc.layers}
    drawn = _expanded(doc.modelspace())       # (entity, layer, where)
    for _, layer, _ in drawn:   # entities on layers missing from the table are still on one
        table.setdefault(layer.casefold(), layer)
    keep = None
    if layers is not None:
        keep = set()
        for i, name in enumerate(layers):
            if str(name).casefold() not in table:
                err = DrawingError(f"the drawing has no layer {name!r} (its layers: "
                                   f"{', '.join(sorted(table.values()))})")
                err.item = i
                raise err
            keep.add(str(name).casefold())
    kept = [d for d in drawn if keep is None or d[1].casefold() in keep]
    ignored: dict = {}
    entities = []
    for d in kept:
        kind = d[0].dxftype()
        if kind in ANNOTATION:
            ignored[kind] = ignored.get(kind, 0) + 1
        else:
            entities.append(d)
    notes = [note]
    if ignored:
        notes.append(annotation_note(file, ignored, "entity", "entities"))
    try:
        names = set_names(sorted({table[layer.casefold()] for _, layer, _ in entities}),
                          "layer", what="layer")
    except Exception as exc:                                # CaseError: two layers clash
        raise DrawingError(getattr(exc, "message", str(exc))) from None
    local = size / factor
    pieces = []
    for e, layer, where in entities:
        layer = table[layer.casefold()]
        label = f"{e.dxftype()} #{e.dxf.handle} on layer {layer!r}" if where is None else \
            f"{e.dxftype()} on layer {layer!r} {where}"
        pieces += _pieces(e, label, names[layer], local)
        _check_count(pieces, label)
    if not pieces:
        chosen = "" if keep is None else f" on the layers {', '.join(map(str, layers))}"
        raise DrawingError(f"the drawing has no lines, arcs or curves{chosen} to mesh")
    if factor != 1.0:
        for p in pieces:
            p.start, p.end = p.start * factor, p.end * factor
            if p.center is not None:
                p.center, p.radius = p.center * factor, p.radius * factor
    return build_domain(pieces, size, tolerance), notes


def _expanded(msp) -> list:
    """Model-space entities with block references replaced by what they place:
    ``(entity, layer, where)``, ``where`` None for a model-space entity, else
    ``"in block 'B' (INSERT #2A)"`` (the block it is drawn in, the model-space
    INSERT that places it).  Layer ``0`` in a block is the INSERT's layer."""
    from .drawing import MAX_PIECES

    out = []

    def walk(entities, parent_layer, anchor, depth):
        for e in entities:
            layer = e.dxf.layer
            if parent_layer is not None and layer == "0":
                layer = parent_layer
            if e.dxftype() != "INSERT":
                where = None if anchor is None else f"in block {anchor[1]!r} (INSERT #{anchor[0]})"
                out.append((e, layer, where))
                if len(out) > MAX_PIECES:
                    raise DrawingError(f"the drawing places more than {MAX_PIECES:,} "
                                       f"entities (block references expanded)")
                continue
            top = anchor[0] if anchor is not None else e.dxf.handle
            label = f"INSERT #{top} on layer {layer!r}"
            if depth >= MAX_BLOCK_DEPTH:
                raise DrawingError(f"nests block references more than {MAX_BLOCK_DEPTH} "
                                   f"deep (does block {e.dxf.name!r} insert itself?)", label)
            for placed in (e.multi_insert() if e.mcount > 1 else (e,)):
                walk(_placed(placed, label), layer, (top, e.dxf.name), depth + 1)

    walk(msp, None, None, 0)
    return out


def _placed(insert, label: str) -> list:
    """The entities an INSERT places (ezdxf's virtual entities); an entity
    ezdxf cannot place is an error naming the INSERT."""
    import ezdxf

    skipped = []
    try:
        placed = list(insert.virtual_entities(
            skipped_entity_callback=lambda e, why: skipped.append((e.dxftype(), why))))
        skipped = [(kind, why) for kind, why in skipped if kind not in ANNOTATION]
    except ezdxf.DXFError as exc:
        raise DrawingError(f"block {insert.dxf.name!r}: {_one_line(exc)}", label) from None
    if skipped:
        kind, why = skipped[0]
        raise DrawingError(f"cannot place the {kind} of block {insert.dxf.name!r} "
                           f"({why})", label)
    return placed


def _one_line(exc) -> str:
    return " ".join(str(exc).split())[:200] or type(exc).__name__


def _planar(e, label):
    """The entity's OCS, refused unless its plane is the XY plane."""
    ocs = e.ocs()
    z = ocs.uz
    if abs(z.x) > 1e-12 or abs(z.y) > 1e-12:
        raise DrawingError(f"lies outside the XY plane (extrusion {tuple(z)}); only "
                           f"flat drawings are meshed", label)
    return ocs, (1.0 if z.z > 0 else -1.0)


def _xy(v) -> np.ndarray:
    return np.array([v[0], v[1]], dtype=np.float64)


def _pieces(e, label: str, name: str, size: float) -> list:
    kind = e.dxftype()
    if kind == "LINE":
        return [line(_xy(e.dxf.start), _xy(e.dxf.end), label, name)]
    if kind in ("ARC", "CIRCLE"):
        ocs, flip = _planar(e, label)
        center = _xy(ocs.to_wcs(e.dxf.center))
        r = float(e.dxf.radius)
        if not r > 0:
            raise DrawingError(f"has radius {r:g}", label)
        if kind == "CIRCLE":
            return [arc(center, r, 0.0, 2 * math.pi, label, name)]
        a0, a1 = math.radians(e.dxf.start_angle), math.radians(e.dxf.end_angle)
        sweep = (a1 - a0) % (2 * math.pi) or 2 * math.pi      # counter-clockwise in the OCS
        if flip < 0:        # seen from +z the OCS is mirrored in x: angle t -> pi - t
            a0, sweep = math.pi - a0, -sweep
        return [arc(center, r, a0, a0 + sweep, label, name)]
    if kind == "LWPOLYLINE":
        ocs, flip = _planar(e, label)
        rows = list(e.get_points("xyb"))
        pts = [_xy(ocs.to_wcs((x, y, 0.0))) for x, y, _ in rows]
        bulges = [flip * b for _, _, b in rows]
        return _bulged(pts, bulges, bool(e.closed), label, name)
    if kind == "POLYLINE":
        if e.is_2d_polyline:
            ocs, flip = _planar(e, label)
            vs = [v for v in e.vertices if not v.dxf.flags & 16]   # not a spline frame
            pts = [_xy(ocs.to_wcs(v.dxf.location)) for v in vs]
            bulges = [flip * v.dxf.bulge for v in vs]
            return _bulged(pts, bulges, bool(e.is_closed), label, name)
        if e.is_3d_polyline:
            pts = [_xy(v.dxf.location) for v in e.vertices if not v.dxf.flags & 16]
            return _bulged(pts, [0.0] * len(pts), bool(e.is_closed), label, name)
        raise DrawingError("a polyface or polygon-mesh POLYLINE is a surface, not an "
                           "outline", label)
    if kind in ("SPLINE", "ELLIPSE"):
        if kind == "ELLIPSE":
            _planar(e, label)
        tool = e.construction_tool()
        # its length first, from chords of about the size: refuse a curve
        # that would need too many before flattening it finely
        rough = np.array([_xy(p) for p in tool.flattening(size)])
        rough_length = float(np.hypot(*np.diff(rough, axis=0).T).sum()) if len(rough) > 1 \
            else 0.0
        if rough_length / size > MAX_CHORDS:
            raise DrawingError(f"flattening this curve of length about {rough_length:.6g} "
                               f"to the size {size:g} takes more than {MAX_CHORDS:,} "
                               f"chords; give a larger size", label)
        fine = np.array([_xy(p) for p in tool.flattening(FINE * size)])
        if fine.shape[0] < 2:
            raise DrawingError("has no extent", label)
        closed = bool(np.abs(fine[0] - fine[-1]).max() <= 1e-9 * np.ptp(fine, axis=0).max())
        return [curve(fine, size, label, name, closed=closed)]
    raise DrawingError(f"{kind} entities are not supported (only "
                       f"{', '.join(SUPPORTED)}); leave its layer out with "
                       f"dxf_layers:", label)


def _bulged(pts, bulges, closed: bool, label: str, name: str) -> list:
    """Lines and arcs of a polyline's vertices; ``bulges[i]`` bends the segment i -> i+1."""
    if len(pts) < 2:
        raise DrawingError(f"a polyline with {len(pts)} vertex has no segments", label)
    if closed and len(pts) > 2 and np.array_equal(pts[0], pts[-1]):
        pts, bulges = pts[:-1], bulges[:-1]
    count = len(pts) if closed else len(pts) - 1
    out = []
    for i in range(count):
        a, b = pts[i], pts[(i + 1) % len(pts)]
        if bulges[i]:
            out.append(bulge_arc(a, b, bulges[i], label, name))
        else:
            out.extend(polyline([a, b], False, label, name))
    return out
