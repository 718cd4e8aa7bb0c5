"""SVG drawings as outlines, read through svgelements.

svgelements parses the whole document -- ``path`` (with arc commands),
``rect`` (rounded too), ``circle``, ``ellipse``, ``polygon``, ``polyline``,
``line``, nested ``transform`` s, ``use``, the ``viewBox`` and CSS -- and keeps
an elliptical arc an arc (centre, radii, rotation) through any transform.  So:

- a circle, or an arc whose radii stay equal under its transforms, stays a
  true circular arc: the mesh nodes lie on it;
- an ellipse, an elliptical arc, a circle under an uneven scale and Bezier
  curves are flattened finely into curves (consecutive ones that join
  without a corner as one), which the outline cuts like any segment and the
  mesh nodes follow;
- coordinates are the root's user units (the ``viewBox`` 's), with y negated
  (SVG's y points down), so the mesh is the drawing, not its mirror image;
- an element's ``id`` names its boundary set (:func:`quadmesh.names.set_name`,
  prefix ``id``); elements without one join only the automatic sets;
- ``text`` and ``image`` elements annotate the drawing: they are left out,
  with one warning counting them (as DXF's TEXT, MTEXT and DIMENSION are).
"""

from __future__ import annotations

import math

import numpy as np

from .drawing import (DrawingError, _check_count, annotation_note, arc, build_domain,
    check_file_size, curve, line)
from .names import set_names

#: SVG's CSS pixel, in millimetres.
MM_PER_PX = 25.4 / 96
#: Fine samples per curve: the polyline the outline's curve follows.
FINE_SAMPLES = 512
#: Consecutive curves of one element that turn less than this at their joint
#: (radians) are one curve (a circle under an uneven scale is four arcs).
SMOOTH_JOINT = math.radians(1.0)


def read_svg(path, size: float, *, units: str | None = None,
             tolerance: float | None = None, file: str | None = None):
    """The :class:`~quadmesh.outline.Domain` of the SVG drawing at ``path``.

    Returns ``(domain, notes)``; raises :class:`~quadmesh.drawing.DrawingError`.
    """
    import svgelements as se

    file = file or str(path)
    check_file_size(path)
    try:
        svg = se.SVG.parse(str(path))
    except Exception as exc:            # ElementTree.ParseError, ValueError, ...
        raise DrawingError(f"not an SVG file: {' '.join(str(exc).split())[:200]}") from None
    if not isinstance(svg, se.SVG):
        raise DrawingError("not an SVG file: its root element is not <svg>")
    # svgelements maps user units to CSS pixels by the viewBox; undo that so
    # the coordinates are the ones written in the file
    view = se.Matrix(svg.viewbox_transform) if getattr(svg, "viewbox_transform", None) \
        else se.Matrix()
    unit_mm = math.sqrt(abs(view.a * view.d - view.b * view.c)) * MM_PER_PX
    factor, note = _units(unit_mm, units, file)
    to_user = ~view
    shapes, counts, ignored = [], {}, {}
    for element in svg.elements():
        if isinstance(element, (se.Text, se.Image)):
            # labels and pictures annotate a drawing, as DXF's TEXT does
            tag = "text" if isinstance(element, se.Text) else "image"
            ignored[tag] = ignored.get(tag, 0) + 1
            continue
        if isinstance(element, se.Shape):
            tag = _tag(element)
            shapes.append((element, _label(tag, element, counts)))
    ids = [e.id for e, _ in shapes if e.id]
    try:
        names = set_names(ids, "id", what="id")
    except Exception as exc:                        # CaseError: two ids clash
        raise DrawingError(getattr(exc, "message", str(exc))) from None
    local = size / factor
    pieces = []
    for element, label in shapes:
        path_ = se.Path(element) * to_user
        path_.reify()
        pieces += _pieces(path_, label, names.get(element.id) if element.id else None,
                          local, se)
        _check_count(pieces, label)
    if not pieces:
        raise DrawingError("the drawing has no paths or shapes to mesh")
    for p in pieces:
        p.start, p.end = p.start * factor, p.end * factor
        if p.center is not None:
            p.center, p.radius = p.center * factor, p.radius * factor
    notes = [note]
    if ignored:
        notes.append(annotation_note(file, ignored, "element", "elements",
                                     label=lambda tag: f"<{tag}>"))
    return build_domain(pieces, size, tolerance), notes


def _units(unit_mm: float, units: str | None, file: str) -> tuple[float, str]:
    from .dxf import MM_PER_UNIT, UNIT_CODES

    if units is None:
        return 1.0, (f"{file}: one SVG user unit is {unit_mm:.6g} mm (width, height "
                     f"and viewBox); the mesh and the size are in user units")
    factor = unit_mm / MM_PER_UNIT[UNIT_CODES[units]]
    return factor, (f"{file}: one SVG user unit is {unit_mm:.6g} mm; scaled by "
                    f"{factor:.10g} to {units}")


def _tag(element) -> str:
    import svgelements as se

    for cls, tag in ((se.Rect, "rect"), (se.Circle, "circle"), (se.Ellipse, "ellipse"),
                     (se.Polygon, "polygon"), (se.Polyline, "polyline"),
                     (se.SimpleLine, "line"), (se.Path, "path")):
        if isinstance(element, cls):
            return tag
    return type(element).__name__.lower()


def _label(tag: str, element, counts: dict) -> str:
    counts[tag] = counts.get(tag, 0) + 1
    if getattr(element, "id", None):
        return f"<{tag} id={element.id!r}>"
    return f"<{tag}> number {counts[tag]} (no id)"


def _xy(p) -> np.ndarray:
    return np.array([float(p[0]), 0.0 - float(p[1])])    # y up (and no -0)


def _pieces(path, label: str, name, size: float, se) -> list:
    out = []
    start = None
    box = path.bbox()
    # a Z that returns to the start from a curve's end computed a rounding away
    # is no segment (at most this far)
    closing = 1e-9 * (max(box[2] - box[0], box[3] - box[1]) if box else 0.0)
    for seg in path:
        if isinstance(seg, se.Move):
            start = seg.end
            continue
        if seg.start is None:
            continue
        if isinstance(seg, (se.Line, se.Close)):
            end = seg.end if seg.end is not None else start
            a, b = _xy(seg.start), _xy(end)
            if isinstance(seg, se.Close) and np.abs(a - b).max() <= closing:
                continue                    # Z after returning to the start
            out.append(line(a, b, label, name))
        elif isinstance(seg, se.Arc) and _circular(seg):
            c = _xy(seg.center)
            a, b = _xy(seg.start), _xy(seg.end)
            r = 0.5 * (abs(seg.rx) + abs(seg.ry))
            t0 = math.atan2(a[1] - c[1], a[0] - c[0])
            piece = arc(c, r, t0, t0 - float(seg.sweep), label, name)   # y flip: -sweep
            if piece.kind == "arc":
                piece.start, piece.end = a, b
            out.append(piece)
        else:                               # elliptical arcs, Bezier curves
            t = np.linspace(0.0, 1.0, FINE_SAMPLES + 1)
            fine = np.array(seg.npoint(t), dtype=np.float64)
            fine[:, 1] = 0.0 - fine[:, 1]               # y up (and no -0)
            fine[0], fine[-1] = _xy(seg.start), _xy(seg.end)
            if not np.hypot(*np.diff(fine, axis=0).T).sum() > 0.0:
                raise DrawingError(f"has a curve of zero length at {tuple(_xy(seg.start))}",
                                   label)
            out.append(curve(fine, size, label, name))
    return _merged_curves(_merged_arcs(out), size)


def _merged_curves(pieces: list, size: float) -> list:
    """Consecutive curves that join without a corner as one curve (closed
    when it returns to its start)."""
    out = []
    for p in pieces:
        q = out[-1] if out else None
        if q is not None and p.kind == q.kind == "curve" and \
                np.array_equal(q.end, p.start) and _smooth(q.points, p.points):
            out[-1] = curve(np.concatenate([q.points, p.points[1:]]), size, q.entity, q.name)
            continue
        out.append(p)
    for i, q in enumerate(out):
        if q.kind == "curve" and np.abs(q.start - q.end).max() <= \
                1e-9 * float(np.ptp(q.points, axis=0).max()):
            out[i] = curve(q.points, size, q.entity, q.name, closed=True)
    return out


def _smooth(a: np.ndarray, b: np.ndarray) -> bool:
    """Whether the polyline ``a`` runs on into ``b`` without a corner."""
    u, w = a[-1] - a[-2], b[1] - b[0]
    turn = math.atan2(u[0] * w[1] - u[1] * w[0], u[0] * w[0] + u[1] * w[1])
    return abs(turn) <= SMOOTH_JOINT


def _merged_arcs(pieces: list) -> list:
    """Consecutive arcs of one circle turning the same way as one arc (a
    ``<circle>`` is four quarter arcs to svgelements; it is one circle)."""
    out = []
    for p in pieces:
        q = out[-1] if out else None
        if q is not None and p.kind == q.kind == "arc" and \
                abs(p.radius - q.radius) <= 1e-9 * q.radius and \
                np.abs(p.center - q.center).max() <= 1e-9 * q.radius and \
                np.abs(p.start - q.end).max() <= 1e-9 * q.radius and \
                (p.theta1 - p.theta0) * (q.theta1 - q.theta0) > 0:
            total = (q.theta1 - q.theta0) + (p.theta1 - p.theta0)
            merged = arc(q.center, q.radius, q.theta0, q.theta0 + total, q.entity, q.name)
            if merged.kind == "arc":
                merged.start, merged.end = q.start, p.end
            out[-1] = merged
            continue
        out.append(p)
    return out


def _circular(seg) -> bool:
    rx, ry = abs(seg.rx), abs(seg.ry)
    return abs(rx - ry) <= 1e-9 * max(rx, ry)
