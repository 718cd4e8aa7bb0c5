"""Case files: YAML in, a validated :class:`Case` out.

Only this module reads case files.  YAML is composed with PyYAML's safe loader
(the C one when available) so that every value keeps its line; the node tree is
then converted by hand, which lets every later error point at ``FILE:LINE: KEY``
and refuses tags other than the standard ones (``!!python/object`` and friends).

The case format is documented in ``docs/case-format.md``.
"""

from __future__ import annotations

import math
import os
from dataclasses import replace
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from ..errors import CaseError
from .model import SmoothOptions
from .validation import (MAX_COORDINATE, _Validator, _edge_list, _kind,
    _yaml11_float, format_key)
from .model import Case, Curve, DEFAULT_REGION, Entry, NamedSet, SCHEMES

try:  # libyaml's safe loader when present: same grammar, ~10x faster
    _Loader: type = yaml.CSafeLoader
except AttributeError:  # pragma: no cover - depends on the PyYAML build
    _Loader = yaml.SafeLoader

#: A case file larger than this is refused before parsing (PyYAML needs
#: minutes and gigabytes for it; build huge cases through the library).
MAX_FILE_BYTES = 32 * 2**20
#: Values YAML aliases may add to a document, beyond the values written out
#: ("billion laughs": a few lines expanding to millions of values).
MAX_ALIAS_VALUES = 100_000
#: Deepest nesting of mappings and lists (a case needs 5; the cap keeps the
#: recursive conversion far from Python's stack limit).
MAX_YAML_DEPTH = 32

Path_ = tuple  # a key path such as ("fans", 0, "n1", 2)

_TOP_KEYS = ("name", "divisions", "points", "fans", "rings", "boundaries", "nodes",
             "domain", "size", "curves", "smooth", "scheme", "boundary_layers",
             "sizes", "auto_sizes")
#: The global ``n`` of an outline case meshed by the paper's scheme that gives
#: none (the blocks scheme chooses its own: :func:`quadmesh.decompose.auto_divisions`).
OUTLINE_DIVISIONS = 2
#: The smoothing of an outline case that says nothing: one sweep per level
#: (multilevel), which keeps quadmesh well under a tenth of Gmsh Blossom's time
#: at a mean scaled Jacobian within 0.005 of four sweeps (bench/bench_outline.py).
OUTLINE_SMOOTH = SmoothOptions(sweeps=1, polish=1)
_SMOOTH_KEYS = ("sweeps", "fraction", "rings", "boundary", "multilevel", "polish",
                "side_ratio")
_FAN_KEYS = ("n1", "n2", "n3", "divisions", "center", "loop", "closed", "region")
_RING_KEYS = ("n1", "n2", "n3", "N1", "N2", "N3", "N4", "layers", "divisions",
              "center", "loop", "cut", "closed", "region")


# --------------------------------------------------------------------------
# reading


#: File name endings of meshes (``quadmesh convert``'s input), never read as a case.
MESH_SUFFIXES = (".msh", ".vtu", ".vtk", ".obj", ".ply", ".off", ".node", ".ele", ".stl",
                 ".xdmf", ".xmf", ".inp", ".mesh", ".med", ".su2")


def load_case(path: str | os.PathLike, *, size: float | None = None) -> Case:
    """Read, parse and validate a case file, or a drawing (.dxf, .svg) meshed at ``size``.

    Raises :class:`CaseError` (one message, with file, line and key) on any
    problem: unreadable file, malformed YAML, unsafe tags, wrong types or values;
    for a drawing, the entity and what is wrong with it.
    """
    from .drawings import DRAWING_SUFFIXES

    path = Path(path)
    file = str(path)
    if path.suffix.lower() in DRAWING_SUFFIXES:
        return drawing_case(path, size)
    if path.suffix.lower() in MESH_SUFFIXES:
        raise CaseError(f"a mesh file, not a case: `quadmesh convert {file} -o OUT` makes "
                        f"an all-quad mesh of a triangle or mixed mesh", file=file)
    if size is not None:
        raise CaseError(f"--size is for drawings ({', '.join(DRAWING_SUFFIXES)}); a "
                        f"case file gives its own size", file=file)
    try:
        with open(path, "rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise CaseError("no such file", file=file) from None
    except IsADirectoryError:
        raise CaseError("is a directory, not a case file", file=file) from None
    except OSError as exc:
        raise CaseError(f"cannot read: {exc.strerror}", file=file) from None
    if len(raw) > MAX_FILE_BYTES:
        raise CaseError(
            f"file is larger than {MAX_FILE_BYTES // 2**20} MiB; cases that big "
            f"are built through the library (quadmesh.Case)", file=file)
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        raise CaseError(f"not valid UTF-8 text (byte 0x{raw[exc.start]:02x} at "
                        f"offset {exc.start})", file=file, line=line) from None
    data, marks = parse_yaml(text, file)
    return case_from_data(data, file=file, marks=marks, default_name=path.stem)


def drawing_case(path, size):
    """The outline case of a drawing given directly (``quadmesh build part.dxf --size S``)."""
    from .drawing import DrawingError
    from .drawings import _readable, read_drawing
    from .outline import _number

    path = Path(path)
    file = str(path)
    if size is None:
        raise CaseError("a drawing needs the mesh size: give --size (the element edge "
                        "length, in the drawing's units), or a case file with "
                        "domain: {file: ...} and size:", file=file)
    v = _Validator(file, {})

    def error(message, key):        # --size errors name the option, not a case key
        return CaseError(message, file=file,
                         key="--size" if tuple(key[:1]) == ("size",) else None)

    v.error = error
    size = _number(v, size, ("size",), "a positive number")
    if not size > 0:
        raise CaseError(f"must be positive, got {size:g}", file=file, key="--size")
    problem = _readable(path)
    if problem:
        raise CaseError(problem, file=file)
    try:
        domain = read_drawing(path, size, file=file)
    except DrawingError as exc:
        raise CaseError(exc.message, file=file, key=exc.entity) from None
    return _outline_case(v, {"size": size}, file, {}, path.stem, domain=domain)


def parse_yaml(text: str, file: str | None = None) -> tuple[Any, dict]:
    """Compose YAML safely; return (plain data, {key path: line})."""
    if text.startswith("\ufeff"):
        text = text[1:]
    try:
        node = yaml.compose(text, Loader=_Loader)
    except RecursionError:  # the pure-Python composer recurses per nesting level
        raise CaseError(f"YAML is nested deeper than {MAX_YAML_DEPTH} levels",
                        file=file) from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = exc.problem or exc.context or "malformed YAML"
        start = exc.context_mark
        if exc.problem and exc.context and start is not None and mark is not None \
                and start.line != mark.line:
            problem += f" ({exc.context} that starts on line {start.line + 1})"
        raise CaseError(f"malformed YAML: {problem}", file=file, line=line) from None
    except yaml.reader.ReaderError as exc:  # a character YAML does not allow
        line = text[: exc.position].count("\n") + 1
        code = exc.character if isinstance(exc.character, int) else ord(exc.character[:1] or " ")
        raise CaseError(f"malformed YAML: {exc.reason} (U+{code:04X})", file=file,
                        line=line) from None
    except yaml.YAMLError as exc:
        raise CaseError("malformed YAML: " + " ".join(str(exc).split()), file=file) from None
    if node is None:
        raise CaseError("the file is empty; a case needs at least divisions, "
                        "points and fans or rings", file=file)
    expanded, written = _expanded_size(node, file)
    if expanded - written > MAX_ALIAS_VALUES:
        raise CaseError(f"YAML aliases expand {written:,} values to {expanded:,}, more than "
                        f"{MAX_ALIAS_VALUES:,} extra (an alias bomb?)", file=file)
    marks: dict = {}
    data = _construct(node, (), marks, file)
    return data, marks


def _expanded_size(node: yaml.Node, file) -> tuple[int, int]:
    """(values with every alias copied, values written) of ``node``; linear.

    Iterative, so that no document can exhaust the Python stack: a nesting
    deeper than :data:`MAX_YAML_DEPTH` or an alias inside its own anchor
    (``&a [*a]``, an infinite document) is a :class:`CaseError`.  Only
    mappings and lists are visited one by one (scalars count 1 each, an alias
    to a scalar as a written value).
    """
    size: dict = {}           # id(collection) -> expanded values, once finished
    height: dict = {}         # id(collection) -> nesting below it, once finished
    open_: set = set()        # collections on the current path: an alias to one is a cycle
    written = 0
    stack = [node]
    while stack:
        current = stack[-1]
        key = id(current)
        if key in size:
            stack.pop()
            continue
        children = _children(current)
        if key not in open_:  # first visit: queue the unfinished collections below
            open_.add(key)
            for child in children:
                if id(child) in open_:
                    raise CaseError("YAML alias refers to a mapping or list that "
                                    "contains it (an infinitely deep document)", file=file,
                                    line=child.start_mark.line + 1)
                if isinstance(child, yaml.CollectionNode) and id(child) not in size:
                    stack.append(child)
            continue
        total, below, scalars = 1, 0, 0
        for child in children:
            if isinstance(child, yaml.CollectionNode):
                total += size[id(child)]
                below = max(below, height[id(child)])
            else:
                scalars += 1
        size[key] = total + scalars
        height[key] = 1 + max(below, 1 if scalars else 0)
        written += 1 + scalars
        open_.discard(key)
        stack.pop()
        if height[key] > MAX_YAML_DEPTH:
            raise CaseError(f"YAML is nested deeper than {MAX_YAML_DEPTH} levels "
                            f"(a case needs 5)", file=file, line=current.start_mark.line + 1)
    if not isinstance(node, yaml.CollectionNode):
        return 1, 1
    return size[id(node)], written


def _children(node: yaml.Node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [n for pair in node.value for n in pair]
    return node.value  # a SequenceNode


_STD_TAGS = {
    "map": "tag:yaml.org,2002:map",
    "seq": "tag:yaml.org,2002:seq",
}
_scalar_constructor = yaml.SafeLoader("")  # a constructor for single scalars
#: The safe constructors of the scalar tags, called directly: going through
#: construct_object would keep every node in the constructor's memo for good.
_SCALAR_TAGS = {tag: build for tag, build in
                yaml.constructor.SafeConstructor.yaml_constructors.items()
                if tag in {f"tag:yaml.org,2002:{name}" for name in
                           ("null", "bool", "int", "float", "binary", "timestamp", "str")}}


def _construct(node: yaml.Node, key: tuple, marks: dict, file) -> Any:
    marks.setdefault(key, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        if node.tag != _STD_TAGS["map"]:
            raise _tag_error(node, key, file)
        out: dict = {}
        for knode, vnode in node.value:
            if not isinstance(knode, yaml.ScalarNode):
                raise CaseError("mapping keys must be plain scalars", file=file,
                                line=knode.start_mark.line + 1, key=format_key(key) or None)
            k = _scalar(knode, key, file)
            if isinstance(k, (list, dict)) or k is None:
                raise CaseError("mapping keys must be plain scalars", file=file,
                                line=knode.start_mark.line + 1, key=format_key(key) or None)
            if k in out:
                raise CaseError(f"duplicate key (first given on line {marks[key + (k,)]})",
                                file=file, line=knode.start_mark.line + 1,
                                key=format_key(key + (k,)))
            marks[key + (k,)] = knode.start_mark.line + 1
            out[k] = _construct(vnode, key + (k,), marks, file)
        return out
    if isinstance(node, yaml.SequenceNode):
        if node.tag != _STD_TAGS["seq"]:
            raise _tag_error(node, key, file)
        return [_construct(v, key + (i,), marks, file)
                for i, v in enumerate(node.value)]
    return _scalar(node, key, file)


def _scalar(node: yaml.ScalarNode, key: tuple, file) -> Any:
    build = _SCALAR_TAGS.get(node.tag)
    if build is None:
        raise _tag_error(node, key, file)
    try:
        return build(_scalar_constructor, node)
    except (ValueError, OverflowError, yaml.constructor.ConstructorError) as exc:
        # e.g. a malformed !!int or !!binary
        reason = exc.problem if isinstance(exc, yaml.MarkedYAMLError) else exc
        raise CaseError("bad scalar: " + " ".join(str(reason).split()), file=file,
                        line=node.start_mark.line + 1, key=format_key(key) or None) from None


def _tag_error(node: yaml.Node, key: tuple, file) -> CaseError:
    return CaseError(f"YAML tag {node.tag!r} is not allowed (only plain data: "
                     f"mappings, lists, numbers, strings)", file=file,
                     line=node.start_mark.line + 1, key=format_key(key) or None)


# --------------------------------------------------------------------------
# validation


def case_from_data(data: Any, *, file: str | None = None, marks: Mapping | None = None,
                   default_name: str = "case") -> Case:
    """Validate plain data (as from YAML) into a :class:`Case`."""
    v = _Validator(file, marks or {})
    top = v.mapping(data, (), _TOP_KEYS, "the top level of a case")
    if "domain" in top:
        return _outline_case(v, top, file, marks, default_name)
    if "size" in top:
        raise v.error("'size' belongs to outline input (domain:); a case with "
                      "points and patches has its sizes in its divisions", ("size",))
    for outline_only in ("sizes", "auto_sizes"):
        if outline_only in top:
            raise v.error(f"{outline_only!r} belongs to outline input (domain:); a case "
                          f"with points and patches has its sizes in its divisions",
                          (outline_only,))
    for required in ("divisions", "points"):
        if required not in top:
            raise v.error(f"missing key {required!r}", ())
    if "fans" not in top and "rings" not in top:
        raise v.error("missing key 'fans' or 'rings': a case needs patches (or give "
                      "'domain', its outline)", ())
    name = _case_name(v, top, default_name)
    divisions = v.even_count(top["divisions"], ("divisions",))
    point_ids, point_xy = _points(v, top["points"])
    entries: list[Entry] = []
    for kind, section in (("fan", "fans"), ("ring", "rings")):
        if section not in top:
            continue
        items = top[section]
        if not isinstance(items, list):
            raise v.error(f"must be a list of entries, got {_kind(items)}", (section,))
        for i, item in enumerate(items):
            entries.append(_entry(v, kind, item, (section, i), divisions))
    if not entries:
        raise v.error("no patches: fans and rings are empty",
                      ("fans",) if "fans" in top else ("rings",))
    # Ring cut vertices without coordinates are points too (derived later).
    known = np.union1d(point_ids, np.concatenate(
        [np.concatenate([e.cut3, e.cut4]) for e in entries if e.kind == "ring"] + [[]])
        .astype(np.int64))
    boundaries = _named_sets(v, top, "boundaries", known)
    node_groups = _named_sets(v, top, "nodes", known)
    _check_set_names(v, entries, boundaries, node_groups)
    curves = _curves(v, top["curves"]) if "curves" in top else ()
    layers = ()
    if "boundary_layers" in top:
        from .layers import parse_layers
        layers = parse_layers(v, top["boundary_layers"], outline=False)
    return Case(name=name, divisions=divisions, point_ids=point_ids,
                point_xy=point_xy, entries=tuple(entries), file=file,
                marks=dict(marks or {}), boundaries=boundaries,
                node_groups=node_groups, curves=curves,
                smooth=_smooth(v, top.get("smooth")), scheme=_scheme(v, top, "paper"),
                boundary_layers=layers)


def _case_name(v: _Validator, top: dict, default_name: str) -> str:
    name = top.get("name", default_name)
    if not isinstance(name, (str, int, float)) or isinstance(name, bool) or str(name) == "":
        raise v.error("must be a non-empty string", ("name",))
    if not str(name).isprintable():   # it titles outputs and summary lines
        raise v.error(f"must be printable text on one line, got {str(name)!r}"[:200],
                      ("name",))
    return str(name)


def _outline_case(v: _Validator, top: dict, file, marks, default_name,
                  domain=None) -> Case:
    """A ``domain`` case: validate the outline and decompose it into fans
    (``domain``: the outline already read, from a drawing)."""
    from .decompose import decompose
    from .outline import parse_domain

    for other in ("points", "fans", "rings", "curves", "boundaries"):
        if other in top:
            raise v.error(f"{other!r} cannot be mixed with 'domain': an outline case "
                          f"is decomposed automatically (run 'quadmesh decompose' "
                          f"to get the explicit case, then edit that)", (other,))
    if "size" not in top:
        raise v.error("missing key 'size' (target element edge length) for the "
                      "domain", ("domain",))
    from .decompose import auto_divisions

    name = _case_name(v, top, default_name)
    scheme = _scheme(v, top, "blocks")
    if domain is None and isinstance(top["domain"], dict) and "file" in top["domain"]:
        from .drawings import parse_file_domain
        domain = parse_file_domain(v, top["domain"], top["size"])
    if domain is None:
        domain = parse_domain(v, top["domain"], top["size"])
    warnings = tuple(domain.notes)
    field = None
    if "sizes" in top:
        from .sizes import parse_sizes

        field, found = parse_sizes(v, top["sizes"], domain)
        warnings += tuple(str(v.error(m, k)) for m, k in found)
        if field.uniform:               # (entries no smaller than size change nothing)
            field = None
        else:
            domain = replace(domain, sizes=field)
    if "auto_sizes" in top:
        auto = top["auto_sizes"]
        if not isinstance(auto, bool):
            raise v.error(f"must be true or false (grade the coarse triangles to the "
                          f"outline's short edges, narrow gaps and small arcs), got "
                          f"{_kind(auto)} {auto!r}"[:200], ("auto_sizes",))
        domain = replace(domain, features=auto)
    meshed, layers = domain, ()
    if "boundary_layers" in top:
        # the layers' walls move in by their thickness; the rest is meshed
        # from the layers' outer edges (quadmesh.layers)
        from .layers import offset_domain, parse_layers
        layers = parse_layers(v, top["boundary_layers"], outline=True)
        meshed, layer_segments = offset_domain(v, domain, layers)
        if field is not None:           # the moved-in domain is meshed to the same field
            meshed = replace(meshed, sizes=field)
    if "divisions" in top:
        divisions = v.even_count(top["divisions"], ("divisions",))
    else:
        divisions = OUTLINE_DIVISIONS if scheme == "paper" else auto_divisions(meshed)
    parts = decompose(meshed, divisions, error=v.error)
    if layers:
        from .layers import with_edges
        layers = with_edges(layers, layer_segments, parts.segment_edges)
    node_groups = _outline_nodes(v, top.get("nodes"), domain, parts, meshed)
    _check_set_names(v, (parts.entry,), parts.boundaries, node_groups)
    # outline input smooths unless told not to: the user gave no coarse
    # decomposition to be kept exactly, only the outline and the size
    smooth = _smooth(v, top["smooth"]) if "smooth" in top else OUTLINE_SMOOTH
    return Case(name=name, divisions=divisions, point_ids=parts.point_ids,
                point_xy=parts.point_xy, entries=(parts.entry,), file=file,
                marks=dict(marks or {}), boundaries=parts.boundaries,
                node_groups=node_groups, curves=parts.curves, domain=domain,
                smooth=smooth, scheme=scheme, warnings=warnings,
                boundary_layers=layers)


def _outline_nodes(v: _Validator, value, domain, parts,
                   meshed=None) -> tuple[NamedSet, ...]:
    """An outline case's ``nodes: {name: [x, y]}``: each names the mesh node at
    a point where segments or arcs of the outline meet (a loop's vertex), so
    that a solver script can find it (e.g. the stress concentration point)."""
    if value is None:
        return ()
    from .outline import _xy

    if not isinstance(value, dict):
        raise v.error(f"must be a mapping of name -> [x, y] (a point where outline "
                      f"segments meet), got {_kind(value)}", ("nodes",))
    ends = np.array([s.start for loop in domain.loops for s in loop.segments])
    tol = 1e-9 * max(domain.extent(), np.finfo(float).tiny)
    out = []
    for name, point in value.items():
        key = ("nodes", name)
        v.set_name(name, key, "a node group")
        xy = np.asarray(_xy(v, point, key), dtype=np.float64)
        if not (np.abs(ends - xy).max(axis=1) <= tol).any():
            nearest = ends[np.argmin(np.hypot(*(ends - xy).T))]
            raise v.error(f"[{xy[0]:.12g}, {xy[1]:.12g}] is not where two outline "
                          f"segments meet (the nearest such point is "
                          f"[{nearest[0]:.12g}, {nearest[1]:.12g}]); split a segment "
                          f"there to name the node", key)
        if meshed is not None and meshed is not domain:
            # a corner a boundary layer moved: the coarse point is the moved
            # one (quadmesh.layers.attach names the wall node below it)
            moved = np.array([s.start for loop in meshed.loops for s in loop.segments])
            xy = moved[int(np.argmin(np.abs(ends - xy).max(axis=1)))]
        distance = np.abs(parts.point_xy - xy).max(axis=1)
        pid = parts.point_ids[int(np.argmin(distance))]
        out.append(NamedSet(name=str(name), ids=np.array([pid], dtype=np.int64), key=key))
    return tuple(out)


def _scheme(v: _Validator, top: dict, default: str) -> str:
    """``scheme: paper | blocks`` (``default`` when absent)."""
    value = top.get("scheme", default)
    if not isinstance(value, str) or value not in SCHEMES:
        raise v.error(f"must be one of {', '.join(SCHEMES)}, got {_kind(value)} "
                      f"{value!r}"[:200], ("scheme",))
    return value


_CURVE_KEYS = ("circle", "edges")


def _curves(v: _Validator, value) -> tuple[Curve, ...]:
    """The ``curves`` section: circles and the coarse boundary edges on them."""
    from .outline import _positive, _xy

    if not isinstance(value, list):
        raise v.error(f"must be a list of curves, got {_kind(value)}", ("curves",))
    out = []
    for i, item in enumerate(value):
        key = ("curves", i)
        item = v.mapping(item, key, _CURVE_KEYS, "a curve")
        for k in _CURVE_KEYS:
            if k not in item:
                raise v.error(f"missing key {k!r} (a curve is {{circle: {{center, "
                              f"radius}}, edges: [[id, id], ...]}})", key)
        c = v.mapping(item["circle"], key + ("circle",), ("center", "radius"), "circle")
        for k in ("center", "radius"):
            if k not in c:
                raise v.error(f"missing key {k!r}", key + ("circle",))
        center = _xy(v, c["center"], key + ("circle", "center"))
        radius = _positive(v, c["radius"], key + ("circle", "radius"), "radius")
        out.append(Curve(center=center, radius=radius,
                         edges=_edge_list(v, item["edges"], key + ("edges",)), key=key))
    return tuple(out)


def _smooth(v: _Validator, value) -> SmoothOptions | None:
    """``smooth: true | false | {sweeps, fraction, rings, boundary, multilevel, polish,
    side_ratio}``."""
    key = ("smooth",)
    if value is None or value is False:
        return None
    if value is True:
        return SmoothOptions()
    if not isinstance(value, dict):
        raise v.error(f"must be true, false or a mapping of options "
                      f"({', '.join(_SMOOTH_KEYS)}), got {_kind(value)}", key)
    v.mapping(value, key, _SMOOTH_KEYS, "smooth")
    options = {}
    for name in ("sweeps", "rings", "polish"):
        if name in value:
            n = v.integer(value[name], key + (name,))
            if n < 0:
                raise v.error(f"must be at least 0, got {n}", key + (name,))
            options[name] = n
    if "fraction" in value:
        f = value["fraction"]
        if isinstance(f, bool) or not isinstance(f, (int, float)) or not 0 < f <= 1:
            raise v.error(f"must be a number in (0, 1], got {f!r}", key + ("fraction",))
        options["fraction"] = float(f)
    if "side_ratio" in value:
        r = value["side_ratio"]
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not 0 <= r < 1:
            raise v.error(f"must be a number in [0, 1), got {r!r}", key + ("side_ratio",))
        options["side_ratio"] = float(r)
    if "multilevel" in value:
        m = value["multilevel"]
        if not isinstance(m, bool):
            raise v.error(f"must be true or false, got {_kind(m)} {m!r}", key + ("multilevel",))
        options["multilevel"] = m
    if "boundary" in value:
        b = value["boundary"]
        if b not in ("slide", "fixed"):
            raise v.error(f"must be slide or fixed, got {b!r}", key + ("boundary",))
        options["boundary"] = b
    return SmoothOptions(**options)


def _points(v: _Validator, value) -> tuple[np.ndarray, np.ndarray]:
    key = ("points",)
    if not isinstance(value, dict):
        raise v.error(f"must be a mapping of point id -> [x, y], got {_kind(value)}", key)
    if not value:
        raise v.error("must not be empty", key)
    ids = np.empty(len(value), dtype=np.int64)
    xy = np.empty((len(value), 2), dtype=np.float64)
    for i, (pid, coords) in enumerate(value.items()):
        ids[i] = v.point_id(pid, key + (pid,))
        ckey = key + (pid,)
        if (not isinstance(coords, list) or len(coords) != 2):
            raise v.error(f"must be [x, y], got {_kind(coords)} "
                          f"{coords!r}"[:200], ckey)
        for c in coords:
            if isinstance(c, bool) or not isinstance(c, (int, float)):
                fixed = _yaml11_float(c) if isinstance(c, str) else None
                hint = f" (YAML 1.1 reads {c} as text: write {fixed})" if fixed else ""
                raise v.error(f"coordinates must be numbers, got {_kind(c)} "
                              f"{c!r}"[:200] + hint, ckey)
            if isinstance(c, int):
                if abs(c) > MAX_COORDINATE:
                    digits = int(c.bit_length() * 0.30103) + 1   # str() refuses > 4300 digits
                    raise v.error(f"coordinate of {digits} digits is larger than "
                                  f"{MAX_COORDINATE:.0e} in magnitude", ckey)
            elif not math.isfinite(c):
                raise v.error(f"coordinates must be finite, got {c}", ckey)
            elif abs(c) > MAX_COORDINATE:
                raise v.error(f"coordinate {c:g} is larger than {MAX_COORDINATE:.0e} "
                              f"in magnitude", ckey)
        xy[i] = coords
    order = np.argsort(ids, kind="stable")
    return ids[order], xy[order]


def _entry(v: _Validator, kind: str, item, key: tuple, global_n: int) -> Entry:
    allowed = _FAN_KEYS if kind == "fan" else _RING_KEYS
    what = "a fans entry" if kind == "fan" else "a rings entry"
    item = v.mapping(item, key, allowed, what)
    n = v.even_count(item["divisions"], key + ("divisions",)) if "divisions" in item \
        else global_n
    shorthand = "loop" in item or "center" in item
    if shorthand:
        n1, n2, n3, c3, c4 = _loop_form(v, kind, item, key)
    else:
        n1, n2, n3, c3, c4 = _list_form(v, kind, item, key)
    if kind == "fan":
        layers = n
        c3 = c4 = n3
    else:
        if "layers" not in item:
            raise v.error("missing key 'layers' (divisions along the ring's sides)", key)
        layers = v.even_count(item["layers"], key + ("layers",), "layers")
        if layers >= n:
            raise v.error(f"layers must be less than the ring's divisions ({n}): "
                          f"got {layers}; a ring with layers = divisions is a "
                          f"triangle (use fans)", key + ("layers",))
    region = DEFAULT_REGION
    if "region" in item:
        region = v.set_name(item["region"], key + ("region",), "a region")
    return Entry(kind=kind, n1=n1, n2=n2, n3=n3, cut3=c3, cut4=c4, divisions=n,
                 layers=layers, key=key, form="loop" if shorthand else "lists",
                 region=region)


def _list_form(v: _Validator, kind: str, item: dict, key: tuple):
    for bad in ("center", "loop", "cut", "closed"):
        if bad in item:
            raise v.error(f"{bad!r} belongs to the loop shorthand; do not mix it "
                          f"with n1/n2/n3", key + (bad,))
    needed = ("n1", "n2", "n3") if kind == "fan" else ("n1", "n2", "N3", "N4")
    for k in needed:
        if k not in item:
            raise v.error(f"missing key {k!r}", key)
    n1 = v.id_list(item["n1"], key + ("n1",))
    size = len(n1)
    lists = {"n1": n1}
    for k in ("n2", "n3", "N1", "N2", "N3", "N4"):
        if k not in item:
            continue
        value = item[k]
        if k == "n3" and isinstance(value, int) and not isinstance(value, bool):
            lists[k] = np.full(size, v.point_id(value, key + (k,)), dtype=np.int64)
            continue
        arr = v.id_list(value, key + (k,))
        if len(arr) != size:
            raise v.error(f"has {len(arr)} ids but n1 has {size}; the lists of an "
                          f"entry pair up one patch per position", key + (k,))
        lists[k] = arr
    n2 = lists["n2"]
    if kind == "fan":
        return n1, n2, lists["n3"], None, None
    for big, small in (("N1", "n1"), ("N2", "n2")):
        if big in lists:
            bad = np.flatnonzero(lists[big] != lists[small])
            if bad.size:
                i = int(bad[0])
                raise v.error(f"{big}[{i}] is {lists[big][i]} but {small}[{i}] is "
                              f"{lists[small][i]}: a trapezium's base is its "
                              f"triangle's base ({big} must equal {small})",
                              key + (big, i))
    n3 = lists.get("n3", np.full(size, -1, dtype=np.int64))
    c3, c4 = lists["N3"], lists["N4"]
    _check_cuts(v, n1, n2, n3, c3, c4, key, ("N3", "N4"))
    return n1, n2, n3, c3, c4


def _check_cuts(v, n1, n2, n3, c3, c4, key, names) -> None:
    for name, cut in zip(names, (c3, c4)):
        same = np.flatnonzero(cut == n3)
        if same.size:
            i = int(same[0])
            raise v.error(
                f"cut vertex id {cut[i]} is the id of its apex n3; the paper reuses "
                f"the apex's number (n3 = 5, N3 = [5; 6; ...]) but here ids are one "
                f"namespace: give each cut vertex an id of its own",
                key + ((name, i) if name != "cut" else ("cut",)))
        for base_name, base in (("n1", n1), ("n2", n2)):
            same = np.flatnonzero(cut == base)
            if same.size:
                i = int(same[0])
                raise v.error(f"cut vertex id {cut[i]} equals {base_name}[{i}]: a "
                              f"trapezium needs four distinct corners",
                              key + ((name, i) if name != "cut" else ("cut",)))


def _loop_form(v: _Validator, kind: str, item: dict, key: tuple):
    for bad in ("n1", "n2", "n3", "N1", "N2", "N3", "N4"):
        if bad in item:
            raise v.error(f"{bad!r} belongs to the paper's list form; do not mix it "
                          f"with center/loop", key + (bad,))
    for k in ("center", "loop") + (("cut",) if kind == "ring" else ()):
        if k not in item:
            raise v.error(f"missing key {k!r} (the loop shorthand needs center, "
                          f"loop{', cut' if kind == 'ring' else ''})", key)
    center = v.point_id(item["center"], key + ("center",))
    loop = v.id_list(item["loop"], key + ("loop",))
    closed = item.get("closed", True)
    if not isinstance(closed, bool):
        raise v.error(f"must be true or false, got {_kind(closed)} {closed!r}",
                      key + ("closed",))
    if len(loop) < (3 if closed else 2):
        raise v.error(f"a {'closed' if closed else 'open'} loop needs at least "
                      f"{3 if closed else 2} ids, got {len(loop)}", key + ("loop",))
    nxt = np.roll(loop, -1)
    count = len(loop) if closed else len(loop) - 1
    n1, n2 = loop[:count], nxt[:count]
    n3 = np.full(count, center, dtype=np.int64)
    if kind == "fan":
        return n1, n2, n3, None, None
    cut = v.id_list(item["cut"], key + ("cut",))
    if len(cut) != len(loop):
        raise v.error(f"has {len(cut)} ids but loop has {len(loop)}: one cut vertex "
                      f"per loop vertex", key + ("cut",))
    c3, c4 = cut[:count], np.roll(cut, -1)[:count]
    _check_cuts(v, n1, n2, n3, c3, c4, key, ("cut", "cut"))
    return n1, n2, n3, c3, c4


def _named_sets(v: _Validator, top: dict, section: str,
                point_ids: np.ndarray) -> tuple[NamedSet, ...]:
    """The ``boundaries`` (edges: id pairs) or ``nodes`` (ids) section.

    ``point_ids`` are the known ids: the points and the rings' cut vertices.
    """
    if section not in top:
        return ()
    what = "a boundary" if section == "boundaries" else "a node group"
    items = top[section]
    if not isinstance(items, dict):
        raise v.error(f"must be a mapping of name -> list of "
                      f"{'edges [a, b]' if section == 'boundaries' else 'point ids'}, "
                      f"got {_kind(items)}", (section,))
    out = []
    for name, value in items.items():
        key = (section, name)
        v.set_name(name, key, what)
        if section == "boundaries":
            ids = _edge_list(v, value, key)
            unique = np.sort(ids, axis=1)
        else:
            ids = v.id_list(value, key)
            unique = ids
        _, first, inverse = np.unique(unique, axis=0, return_index=True,
                                      return_inverse=True)
        again = np.flatnonzero(first[inverse.ravel()] != np.arange(len(ids)))
        if again.size:
            i = int(again[0])
            shown = f"edge ({ids[i, 0]}, {ids[i, 1]})" if ids.ndim == 2 else \
                f"point {ids[i]}"
            raise v.error(f"{shown} is listed twice (also at position "
                          f"{int(first[inverse.ravel()[i]])})", key + (i,))
        unknown = np.flatnonzero(~np.isin(ids, point_ids).reshape(len(ids), -1)
                                 .all(axis=1))
        if unknown.size:
            i = int(unknown[0])
            row = np.atleast_1d(ids[i])
            j = int(np.flatnonzero(~np.isin(row, point_ids))[0])
            raise v.error(f"unknown point id {row[j]}",
                          key + ((i, j) if ids.ndim == 2 else (i,)))
        out.append(NamedSet(name=name, ids=ids, key=key))
    return tuple(out)


def _check_set_names(v: _Validator, entries, boundaries, node_groups) -> None:
    """Set names are one namespace, compared case-insensitively.

    Gmsh physical names, meshio's field data and VTU arrays are keyed by name,
    and Abaqus labels are case-insensitive, so ``Left`` and ``left`` (or a
    region and a boundary both called ``steel``) would collide in some format.
    """
    seen: dict[str, tuple[str, str]] = {}
    named = [(e.region, e.key + ("region",),
              f"the region of {e.label}" if e.region != DEFAULT_REGION
              else f"the default region of {e.label}") for e in entries]
    named += [(s.name, s.key, format_key(s.key)) for s in boundaries + node_groups]
    for name, key, label in named:
        folded = name.casefold()
        if folded in seen:
            other, other_label = seen[folded]
            if other == name and key[-1] == "region" and other_label.startswith("the "):
                continue    # several entries make one region
            raise v.error(f"set name {name!r} is already used by {other_label}"
                          f"{' (names are compared ignoring case)' if other != name else ''}"
                          f"; boundaries, node groups and regions need distinct names",
                          key)
        seen[folded] = (name, label)
