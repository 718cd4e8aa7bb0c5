"""Set names from other tools' names: DXF layers, SVG ids, Gmsh groups.

A quadmesh set name is a letter followed by letters, digits, ``_`` or ``-``
(:data:`quadmesh.case.SET_NAME`).  Names that come from a drawing or another
mesh are mapped onto that form by one rule, :func:`set_name`:

- letters are lower-cased; ASCII letters, digits, ``_`` and ``-`` are kept and
  every other character becomes ``-`` (``"Pin Hole"`` -> ``"pin-hole"``);
- a name that does not then start with a letter, or that is one quadmesh gives
  itself (``outer``, ``hole-K``, ``crack-K-a``/``-b``, ``nall``, ``eall``), gets
  the prefix and a ``-`` in front (DXF's default layer ``0`` -> ``layer-0``,
  a layer ``OUTER`` -> ``layer-outer``);
- the result is cut to 64 characters.

Two source names that map to one set name are an error naming both
(:func:`set_names`): ``Left`` and ``left``, or ``a b`` and ``a-b``.
"""

from __future__ import annotations

import re

from ..errors import CaseError

#: Longest set name (:data:`quadmesh.case.SET_NAME`).
MAX_NAME = 64
_OTHER = re.compile(r"[^a-z0-9_-]")
#: Names quadmesh gives itself (lower case; see ``quadmesh.case._RESERVED_NAME``).
_RESERVED = re.compile(r"outer|hole-\d+|crack-\d+-[ab]|nall|eall")


def set_name(raw: str, prefix: str = "set") -> str:
    """The set name for the outside name ``raw`` (see the module docstring).

    ``prefix`` is what the name is (``"layer"`` for DXF layers, ``"id"`` for
    SVG ids, ``"group"`` for Gmsh physical groups); it must itself be a valid
    set name starting with a letter.

    >>> set_name("0", "layer"), set_name("Pin Hole"), set_name("OUTER", "layer")
    ('layer-0', 'pin-hole', 'layer-outer')
    """
    name = _OTHER.sub("-", str(raw).lower())
    if not name[:1].isalpha() or _RESERVED.fullmatch(name):
        name = f"{prefix}-{name}" if name else prefix
    return name[:MAX_NAME]


def set_names(raws, prefix: str = "set", *, what: str = "name",
              file: str | None = None) -> dict[str, str]:
    """``{raw: set_name(raw, prefix)}`` for distinct ``raws``, in their order.

    Two different raw names mapping to one set name raise a
    :class:`~quadmesh.errors.CaseError` naming both (``what`` says what they
    are: ``"layer"``, ``"id"``), located in ``file``.
    """
    out: dict[str, str] = {}
    taken: dict[str, str] = {}
    for raw in raws:
        raw = str(raw)
        if raw in out:
            continue
        name = set_name(raw, prefix)
        if name in taken:
            raise CaseError(f"{what}s {taken[name]!r} and {raw!r} both map to the set "
                            f"name {name!r}; rename one of them", file=file)
        taken[name] = raw
        out[raw] = name
    return out
