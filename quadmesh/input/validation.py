"""Validation of plain data (as from YAML) with located errors: shared by every input kind."""

from __future__ import annotations

import difflib
import math
import re
from typing import Mapping

import numpy as np

from ..errors import CaseError

#: Largest accepted coordinate magnitude: areas and angles of coordinates up
#: to this are computed without overflow (a product of four stays < 1e308).
MAX_COORDINATE = 1e75


#: Largest accepted division count on one edge.
MAX_DIVISIONS = 100_000


#: A set name: a letter, then letters, digits, '_' or '-'.  The same name must
#: work as a Gmsh physical name, an Abaqus set label (80 characters, with the
#: ``_NAME_S1`` face sets of a surface) and a VTU array name.
SET_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_-]{0,63}")


#: Names quadmesh gives itself (case-insensitive): boundary loops, crack
#: faces, and the .inp sets of every node and element.
_RESERVED_NAME = re.compile(r"outer|hole-\d+|crack-\d+-[ab]|nall|eall", re.IGNORECASE)


_PLAIN_KEY = re.compile(r"[^\s.\[\]'\"]+")   # shown as is in a key path


def format_key(key: tuple) -> str:
    """``("fans", 0, "n1", 2)`` -> ``"fans[0].n1[2]"``; ``("points", 7)`` -> ``"points.7"``.

    A key that is not a plain name is quoted (``["a b\\n"]``) so that the
    error stays one line.
    """
    out = ""
    for i, part in enumerate(key):
        if isinstance(part, int) and not (i > 0 and key[i - 1] == "points"):
            out += f"[{part}]"
        elif isinstance(part, str) and not (_PLAIN_KEY.fullmatch(part) and part.isprintable()):
            out += f"[{part!r}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _located_error(message: str, key: tuple, file, marks: Mapping) -> CaseError:
    line = None
    for cut in range(len(key), -1, -1):
        if key[:cut] in marks:
            line = marks[key[:cut]]
            break
    return CaseError(message, file=file, line=line, key=format_key(key) or None)


class _Validator:
    """Turns plain data into a Case, raising located CaseErrors."""

    def __init__(self, file, marks) -> None:
        self.file = file
        self.marks = marks

    def error(self, message: str, key: tuple) -> CaseError:
        return _located_error(message, key, self.file, self.marks)

    def mapping(self, value, key: tuple, allowed: tuple, what: str) -> dict:
        if not isinstance(value, dict):
            raise self.error(f"{what} must be a mapping (key: value), got "
                             f"{_kind(value)}", key)
        for k in value:
            if k not in allowed:
                hint = difflib.get_close_matches(str(k), allowed, n=1, cutoff=0.6)
                tail = f"; did you mean {hint[0]!r}?" if hint else \
                    f"; known keys: {', '.join(allowed)}"
                raise self.error(f"unknown key {k!r}{tail}", key + (k,))
        return value

    def integer(self, value, key: tuple) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(f"must be an integer, got {_kind(value)} {value!r}", key)
        return value

    def even_count(self, value, key: tuple, what: str = "divisions") -> int:
        value = self.integer(value, key)
        _check_even(what, value, key, self.file, self.marks)
        return value

    def id_list(self, value, key: tuple) -> np.ndarray:
        if not isinstance(value, list):
            raise self.error(f"must be a list of point ids, got {_kind(value)}", key)
        if not value:
            raise self.error("must not be empty", key)
        for i, v in enumerate(value):
            self.point_id(v, key + (i,))
        return np.asarray(value, dtype=np.int64)

    def set_name(self, value, key: tuple, what: str) -> str:
        """A valid set name (see :data:`SET_NAME`), or a located error."""
        if not isinstance(value, str):
            raise self.error(f"{what} name must be a string, got {_kind(value)} "
                             f"{value!r}"[:200], key)
        if not SET_NAME.fullmatch(value):
            raise self.error(f"{what} name must start with a letter and contain only "
                             f"letters, digits, '_' and '-' (at most 64 characters), "
                             f"got {value!r}"[:200], key)
        if _RESERVED_NAME.fullmatch(value):
            raise self.error(f"{value!r} is a name quadmesh gives itself (outer, "
                             f"hole-K, crack-K-a, crack-K-b, NALL, EALL); choose "
                             f"another", key)
        return value

    def point_id(self, value, key: tuple) -> int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(f"a point id must be a positive integer, got "
                             f"{_kind(value)} {value!r}", key)
        if value <= 0 or value >= 2**62:
            raise self.error(f"a point id must be a positive integer, got {value}", key)
        return value


def _kind(value) -> str:
    return {dict: "a mapping", list: "a list", str: "a string", bool: "a boolean",
            float: "a number", int: "an integer", type(None): "nothing"}.get(
        type(value), type(value).__name__)


def _check_even(what: str, value: int, key, file, marks, option: bool = False) -> None:
    problem = None
    if value <= 0:
        problem = f"must be a positive even integer, got {value}"
    elif value % 2:
        problem = (f"must be even (each six-node triangle spans two divisions), "
                   f"got {value}")
    elif value > MAX_DIVISIONS:
        problem = f"{value} is more than the supported {MAX_DIVISIONS:,}"
    if problem:
        if option:
            raise CaseError(f"{what} {problem}")
        raise _located_error(problem, key or (), file, marks)


def _yaml11_float(text: str) -> str | None:
    """How to write ``text`` so that YAML 1.1 reads a number, or None.

    PyYAML follows YAML 1.1, where a float needs a dot and a signed exponent:
    ``1e-3`` and ``1.0e5`` are strings, ``1.0e-3`` and ``1.0e+5`` numbers.
    """
    m = re.fullmatch(r"\s*([-+]?)(\d*)(?:\.(\d*))?[eE]([-+]?)(\d+)\s*", text)
    if m is None or not (m[2] or m[3]):
        return None
    sign, whole, frac, esign, exp = m.groups()
    fixed = f"{sign}{whole or '0'}.{frac or '0'}e{esign or '+'}{exp}"
    return fixed if math.isfinite(float(fixed)) else None


def _edge_list(v: _Validator, value, key: tuple) -> np.ndarray:
    """A list of coarse edges ``[[a, b], ...]`` as (K, 2) int64 point ids."""
    if not isinstance(value, list) or not value:
        raise v.error(f"must be a non-empty list of edges [a, b] (point id pairs), "
                      f"got {_kind(value) if value != [] else 'an empty list'}", key)
    for i, edge in enumerate(value):
        if not isinstance(edge, list) or len(edge) != 2:
            raise v.error(f"an edge is a pair of point ids [a, b], got {_kind(edge)} "
                          f"{edge!r}"[:200], key + (i,))
        for j, pid in enumerate(edge):
            v.point_id(pid, key + (i, j))
        if edge[0] == edge[1]:
            raise v.error(f"an edge joins two different points, got [{edge[0]}, "
                          f"{edge[1]}]", key + (i,))
    return np.asarray(value, dtype=np.int64).reshape(-1, 2)
