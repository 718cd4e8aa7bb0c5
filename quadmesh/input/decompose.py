"""From an outline to the paper's explicit form: coarse fans, curves, names.

:func:`decompose` triangulates a :class:`~quadmesh.outline.Domain`
(:mod:`quadmesh.triangulate`) and returns the parts of an explicit case:
points, one ``fans`` entry in the paper's ``n1, n2, n3`` lists, the coarse
boundary edges on each circle (``curves``) and the coarse boundary edges of
each named outline segment (``boundaries``).  :func:`dump_case` writes any
case in that explicit YAML form; loading it back gives the same mesh, bit for
bit (coordinates are written with Python's shortest round-trip repr).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .model import Case, Curve, Entry, NamedSet
from .outline import Domain
from .features import feature_field, largest_spacing
from .triangulate import triangulate


#: Outlines that would need more coarse triangles than this are refused.
MAX_COARSE_TRIANGLES = 20_000_000
#: The largest global ``n`` :func:`auto_divisions` chooses.
MAX_AUTO_DIVISIONS = 64
#: ... with local sizes: the elements grade by at most
#: ``quadmesh.sizes.COARSE_GRADE / n`` per unit distance, so a larger ``n``
#: multiplies the graded part's elements (as ``n**2``) for a mean scaled
#: Jacobian already above 0.95 at 16 (bench/bench_outline.py --graded).
MAX_GRADED_DIVISIONS = 16


def auto_divisions(domain: Domain) -> int:
    """The global ``n`` of an outline case meshed by the blocks scheme.

    ``size`` stays the element edge length on the boundary; ``n`` says how
    many elements one coarse edge carries, so the coarse triangulation is made
    at ``n * size``.  The blocks scheme puts its irregular nodes only at the
    coarse vertices and centroids, so the coarser the triangulation the
    better the mean quality -- as long as it still follows the outline: the
    coarse spacing stays below an eighth of the outer loop's extent, a
    quarter of each hole's, half of the shortest outline segment and (with
    ``auto_sizes``) the spacing from which the outline's features would make
    entries (:func:`quadmesh.input.features.largest_spacing`).
    ``n`` is the largest power of two (2 .. :data:`MAX_AUTO_DIVISIONS`) that
    fits, so the multilevel smoothing (:mod:`quadmesh.multilevel`) halves it
    level by level.
    """
    def extent(loop) -> float:
        return float(np.ptp(loop.polyline(), axis=0).max())

    if domain.sizes is not None:
        return _graded_divisions(domain, extent)
    feature = min([extent(domain.outer) / 8]
                  + [extent(h) / 4 for h in domain.holes]
                  + [s.length / 2 for loop in domain.loops for s in loop.segments])
    if domain.features and feature >= 4 * domain.size:
        # no larger than where the outline's features would make entries
        # (which grade down to a feature with n elements on every coarse
        # edge: quadmesh.input.features)
        feature = largest_spacing(domain, feature)
    n = 2
    while 2 * n <= MAX_AUTO_DIVISIONS and 2 * n * domain.size <= feature:
        n *= 2
    return n


def _graded_divisions(domain: Domain, extent) -> int:
    """:func:`auto_divisions` with local sizes: each feature measured at the
    largest size on it (a loop), or by its element count (a segment: at
    least two coarse edges, ``n <= (integral of ds / h) / 2``); at most
    :data:`MAX_GRADED_DIVISIONS`."""
    field = domain.sizes
    limit = []                                   # largest n each feature allows
    for i, loop in enumerate(domain.loops):
        h = float(field(loop.polyline()).max())
        limit.append(extent(loop) / (8 if i == 0 else 4) / h)
        for s in loop.segments:                  # a handful of segments
            t = np.linspace(0.0, 1.0, 257)
            inv = 1.0 / field(s.at(t))
            limit.append(0.5 * s.length * float(np.mean(0.5 * (inv[1:] + inv[:-1]))))
    n = 2
    while 2 * n <= MAX_GRADED_DIVISIONS and 2 * n <= min(limit):
        n *= 2
    return n


@dataclass(frozen=True, eq=False)
class Decomposition:
    """The explicit parts of an outline case (see the module docstring)."""

    point_ids: np.ndarray
    point_xy: np.ndarray
    entry: Entry
    curves: tuple
    boundaries: tuple
    triangles: int
    #: (K, 2) int64 coarse boundary edges (point id pairs, boundary direction,
    #: in order along it) of every segment of ``domain.loops``, by segment index.
    segment_edges: tuple = ()


def decompose(domain: Domain, divisions: int, *, error=None) -> Decomposition:
    """Coarse fans for ``domain`` with edges of about ``divisions * size``.

    ``error(message, key)`` makes the located error raised when the outline
    cannot be triangulated (default: ValueError).
    """
    spacing = divisions * domain.size
    area = abs(domain.area())
    perimeter = sum(s.length for loop in domain.loops for s in loop.segments)
    estimate = area / (0.25 * 3 ** 0.5 * spacing ** 2) + perimeter / spacing
    field = None if domain.sizes is None else domain.sizes.coarse(divisions)
    if domain.features and estimate <= MAX_COARSE_TRIANGLES:
        field = feature_field(domain, spacing, divisions, field)
    if field is not None:
        estimate += field.estimate(area)
    if not estimate <= MAX_COARSE_TRIANGLES:
        message = (f"size {domain.size:g} would make about {estimate:.3g} coarse "
                   f"triangles, more than {MAX_COARSE_TRIANGLES:,}; use a larger size "
                   f"(and --divisions to refine)")
        if error is None:
            raise ValueError(message)
        raise error(message, ("size",))
    try:
        cm = triangulate(domain, spacing, field)
    except ValueError as exc:
        if error is None:
            raise
        raise error(str(exc), getattr(exc, "key", ("domain",))) from None
    v = cm.points.shape[0]
    ids = np.arange(1, v + 1, dtype=np.int64)
    tri = cm.triangles + 1
    entry = Entry(kind="fan", n1=tri[:, 0].copy(), n2=tri[:, 1].copy(),
                  n3=tri[:, 2].copy(), cut3=tri[:, 2].copy(), cut4=tri[:, 2].copy(),
                  divisions=divisions, layers=divisions, key=("domain",), form="lists")
    bs = cm.boundary
    order = np.lexsort((bs.t0, bs.segment))          # loop order, then along segments
    pairs = bs.edges[order] + 1
    seg = bs.segment[order]
    curves: list[Curve] = []
    circles: dict = {}
    for s, segment in enumerate(bs.segments):        # a handful of segments
        if segment.kind != "arc":
            continue
        k = (float(segment.center[0]), float(segment.center[1]), float(segment.radius))
        if k not in circles:
            circles[k] = (segment, [])
        circles[k][1].append(pairs[seg == s])
    for s, segment in enumerate(bs.segments):        # a handful of segments
        if segment.kind == "curve":
            sel = seg == s
            for circle, edges in _curve_circles(segment, bs.t0[order][sel],
                                                bs.t1[order][sel], pairs[sel]):
                circles.setdefault(circle, (segment, []))[1].append(edges)
    for (cx, cy, r), (segment, parts) in circles.items():
        curves.append(Curve(center=np.array([cx, cy]), radius=r,
                            edges=np.concatenate(parts), key=segment.key))
    named: dict = {}
    for s, segment in enumerate(bs.segments):
        if segment.name is not None:
            named.setdefault(segment.name, (segment.key, []))[1].append(pairs[seg == s])
    boundaries = tuple(NamedSet(name=k, ids=np.concatenate(parts), key=key)
                       for k, (key, parts) in named.items())
    segment_edges = tuple(pairs[seg == s] for s in range(len(bs.segments)))
    return Decomposition(point_ids=ids, point_xy=cm.points, entry=entry,
                         curves=tuple(curves), boundaries=boundaries,
                         triangles=int(tri.shape[0]), segment_edges=segment_edges)


def _curve_circles(segment, t0: np.ndarray, t1: np.ndarray, pairs: np.ndarray):
    """``((cx, cy, r), edges (1, 2))`` for each coarse edge of a curve
    (parameters ``t0``, ``t1`` (K,)): the circle through its two ends and the
    curve's point midway, which the mesh nodes of the edge then follow (an
    edge the curve leaves straight, to 1e-9 of its length, stays a chord)."""
    p0, pm, p1 = (segment.at(t) for t in (t0, 0.5 * (t0 + t1), t1))
    u, w = p1 - p0, pm - p0
    cross = u[:, 0] * w[:, 1] - u[:, 1] * w[:, 0]
    chord = np.hypot(u[:, 0], u[:, 1])
    bent = np.abs(cross) > 1e-9 * chord * chord
    uu, ww = (u * u).sum(axis=1), (w * w).sum(axis=1)
    den = np.where(bent, 2.0 * cross, 1.0)
    # the circumcentre of p0, p1, pm relative to p0
    cx = (w[:, 1] * uu - u[:, 1] * ww) / den
    cy = (u[:, 0] * ww - w[:, 0] * uu) / den
    center = p0 + np.stack([cx, cy], axis=1)
    radius = np.hypot(cx, cy)
    for k in np.flatnonzero(bent).tolist():
        yield ((float(center[k, 0]), float(center[k, 1]), float(radius[k])),
               pairs[k:k + 1])


# --------------------------------------------------------------------------
# writing the explicit form


def _num(x: float) -> str:
    """Shortest round-trip text that YAML 1.1 reads back as the same float."""
    x = float(x)
    if x == 0:
        return "0.0"
    text = repr(x)
    if "e" in text and "." not in text.split("e")[0]:
        mantissa, exp = text.split("e")
        text = f"{mantissa}.0e{exp}"
    return text


def _flow(values, indent: int, width: int = 96) -> str:
    """A YAML flow list of short items, wrapped at ``width``."""
    lines, line = [], "["
    for i, item in enumerate(values):
        piece = item + (", " if i < len(values) - 1 else "")
        if len(line) + len(piece) > width and line != "[":
            lines.append(line.rstrip())
            line = " " * (indent + 1)
        line += piece
    lines.append(line + "]")
    return "\n".join(lines)


def dump_case(case: Case, header: str = "") -> str:
    """The explicit YAML text of ``case`` (points, fans/rings, boundaries, curves).

    Every entry is written in the paper's list form.  ``header`` lines are
    written first as comments.
    """
    out = [f"# {line}".rstrip() for line in header.splitlines()]
    out.append(f"name: {_quote(case.name)}")
    out.append(f"divisions: {case.divisions}")
    if case.scheme != "paper":
        out.append(f"scheme: {case.scheme}")
    if case.smooth is not None:
        out.append("smooth: " + _smooth_text(case.smooth))
    out.append("points:")
    for pid, (x, y) in zip(case.point_ids.tolist(), case.point_xy.tolist()):
        out.append(f"  {pid}: [{_num(x)}, {_num(y)}]")
    for kind, section in (("fan", "fans"), ("ring", "rings")):
        entries = [e for e in case.entries if e.kind == kind]
        if not entries:
            continue
        out.append(f"{section}:")
        for e in entries:
            lists = [("n1", e.n1), ("n2", e.n2), ("n3", e.n3)]
            if kind == "ring":
                lists += [("N3", e.cut3), ("N4", e.cut4)]
                if (e.n3 < 0).any():
                    lists = [item for item in lists if item[0] != "n3"]
            first = True
            for k, arr in lists:
                lead = "  - " if first else "    "
                first = False
                out.append(f"{lead}{k}: " + _flow([str(i) for i in arr.tolist()],
                                                  len(lead) + len(k) + 2))
            if e.divisions != case.divisions:
                out.append(f"    divisions: {e.divisions}")
            if kind == "ring":
                out.append(f"    layers: {e.layers}")
    if case.boundaries:
        out.append("boundaries:")
        for named in case.boundaries:
            items = [f"[{a}, {b}]" for a, b in named.ids.tolist()]
            out.append(f"  {named.name}: " + _flow(items, 4 + len(named.name)))
    if case.node_groups:
        out.append("nodes:")
        for named in case.node_groups:
            out.append(f"  {named.name}: " + _flow([str(i) for i in named.ids.tolist()],
                                                   4 + len(named.name)))
    if case.curves:
        out.append("curves:")
        for c in case.curves:
            out.append(f"  - circle: {{center: [{_num(c.center[0])}, {_num(c.center[1])}], "
                       f"radius: {_num(c.radius)}}}")
            items = [f"[{a}, {b}]" for a, b in c.edges.tolist()]
            out.append("    edges: " + _flow(items, 11))
    if case.boundary_layers:
        out.append("boundary_layers:")
        for layer in case.boundary_layers:
            out.append(f"  - first: {_num(layer.first)}")
            out.append(f"    ratio: {_num(layer.ratio)}")
            out.append(f"    count: {layer.count}")
            items = [f"[{a}, {b}]" for a, b in layer.edges.tolist()]
            out.append("    edges: " + _flow(items, 11))
    return "\n".join(out) + "\n"


def _smooth_text(options) -> str:
    """``true`` for the default smoothing, else the options as a flow mapping."""
    import dataclasses

    from .model import SmoothOptions

    if options == SmoothOptions():
        return "true"
    items = []
    for k, v in dataclasses.asdict(options).items():
        items.append(f"{k}: {str(v).lower() if isinstance(v, bool) else v}")
    return "{" + ", ".join(items) + "}"


def _quote(text: str) -> str:
    """A YAML scalar for ``text``: plain when safe, else double-quoted."""
    import yaml

    plain = yaml.safe_dump(text, default_flow_style=True).strip()
    if plain.endswith("..."):
        plain = plain[:-3].strip()
    return plain


def describe(case: Case) -> str:
    """One paragraph saying where a decomposed case came from."""
    d = case.domain
    holes = len(d.holes)
    return (f"Coarse decomposition of {case.file or case.name} by `quadmesh decompose`:\n"
            f"{case.point_ids.size} points, {len(case.entries[0])} coarse triangles, "
            f"{holes} hole{'s' if holes != 1 else ''}; size {_num(d.size)}, "
            f"divisions {case.divisions} (coarse edges about "
            f"{_num(case.divisions * d.size)}).\n"
            f"Boundary edges on circles are listed under curves: their mesh nodes "
            f"go on the circle.\n"
            + (f"The fans stop at the boundary layers' outer edges: boundary_layers "
               f"grows their rows out of the listed edges, to the walls.\n"
               if case.boundary_layers else "")
            + "Edit freely; `quadmesh build` meshes this file as it is.")


__all__ = ["Decomposition", "auto_divisions", "decompose", "dump_case", "describe"]
