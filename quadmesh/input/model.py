"""The validated case: the value every later stage starts from."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Mapping

import numpy as np

from ..errors import CaseError
from .validation import _check_even, _located_error, format_key

#: Refinement schemes (:mod:`quadmesh.mesher`): the paper's six-node-triangle
#: split and structured blocks.
SCHEMES = ("paper", "blocks")


#: The region of a patch whose entry names none.
DEFAULT_REGION = "domain"


@dataclass(frozen=True, eq=False)
class Entry:
    """One ``fans`` or ``rings`` entry, or a mesh file's quads: patches sharing counts.

    Attributes
    ----------
    kind : {"fan", "ring", "quad"}
        ``"quad"``: four-corner patches with ``divisions`` on every side, each
        refined into a structured ``n x n`` grid in either scheme (the quads
        of a mixed mesh file, :mod:`quadmesh.input.convert`).
    n1, n2, n3 : (K,) int64
        Coarse triangle vertex ids; ``n3`` is the apex.  For a ring ``n3`` may
        be -1 when both cut vertices have coordinates of their own; a quad's
        is -1.
    cut3, cut4 : (K,) int64
        Ring cut vertex ids ``N3`` (on n1 -> n3) and ``N4`` (on n2 -> n3);
        for a fan they repeat ``n3``.  A quad's corners are ``n1, n2, cut4,
        cut3`` in boundary order.
    divisions : int
        Divisions of the base ``n1 -> n2`` (and every edge of a fan or a quad).
    layers : int
        Divisions of a ring's sides; equals ``divisions`` for a fan; 0 for a
        quad (the shape ``(n, 0)``, whose four sides all have ``n``).
    key : tuple
        Key path of the entry in the case file, e.g. ``("rings", 0)``.
    form : str
        ``"lists"`` for the paper's n1/n2/n3 form, ``"loop"`` for the shorthand,
        ``"cells"`` for the triangles of a mesh file (patch ``i`` is located
        as ``key[i]``, e.g. ``triangles[17]``).
    region : str
        The region (material) of the entry's patches; ``"domain"`` by default.
    regions : tuple of str
        When not empty, the patches' regions one by one: patch ``i`` is in
        ``regions[patch_region[i]]`` (a mesh file's physical groups), and
        ``region`` is not used.
    patch_region : (K,) int32 or None
        Index into ``regions`` of every patch (with ``regions``).
    """

    kind: str
    n1: np.ndarray
    n2: np.ndarray
    n3: np.ndarray
    cut3: np.ndarray
    cut4: np.ndarray
    divisions: int
    layers: int
    key: tuple = ()
    form: str = "lists"
    region: str = DEFAULT_REGION
    regions: tuple = ()
    patch_region: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.n1.shape[0])

    @property
    def label(self) -> str:
        return format_key(self.key)

    def patch_key(self, i: int) -> tuple:
        """Key path that best locates patch ``i`` of this entry."""
        if self.form == "cells":
            return self.key + (i,)
        return self.key + (("loop", i) if self.form == "loop" else ("n1", i))


@dataclass(frozen=True, eq=False)
class NamedSet:
    """A named boundary or node group as the case file gives it.

    Attributes
    ----------
    name : str
    ids : (K, 2) int64 for a boundary (coarse edges as point id pairs, in the
        file's order and direction), (K,) int64 for a node group (point ids).
    key : tuple
        Key path in the case file, e.g. ``("boundaries", "left")``.
    """

    name: str
    ids: np.ndarray
    key: tuple = ()


@dataclass(frozen=True, eq=False)
class Curve:
    """Coarse boundary edges that lie on one circle (``curves:`` in a case).

    Attributes
    ----------
    center : (2,) float64
    radius : float
    edges : (K, 2) int64
        Point id pairs; each is a coarse boundary edge whose mesh nodes go on
        the shorter arc of the circle between its two ends.
    key : tuple
        Key path of the entry, e.g. ``("curves", 0)``.
    """

    center: np.ndarray
    radius: float
    edges: np.ndarray
    key: tuple = ()


@dataclass(frozen=True, eq=False)
class Case:
    """A validated case: points and patch entries, not yet topology-checked.

    Attributes
    ----------
    name : str
    divisions : int
        The global ``n``: even, >= 2.
    point_ids : (P,) int64, strictly increasing
    point_xy : (P, 2) float64, finite
    entries : tuple of Entry
    file : str or None
        The case file, for error messages.
    marks : mapping of key path -> 1-based line
    boundaries : tuple of NamedSet
        The ``boundaries`` section: named sets of coarse boundary edges
        (checked against the topology by :func:`quadmesh.sets.coarse_sets`).
    node_groups : tuple of NamedSet
        The ``nodes`` section: named sets of coarse points.
    curves : tuple of Curve
        Coarse boundary edges whose nodes are placed on circles.
    domain : quadmesh.outline.Domain or None
        The outline a ``domain`` case was decomposed from (its named outline
        segments are its ``boundaries``, in boundary order).
    smooth : SmoothOptions or None
        The case's ``smooth:`` request (``None``: no smoothing unless asked);
        an outline case smooths unless it says ``smooth: false``.
    scheme : {"paper", "blocks"}
        The case's ``scheme:``: the paper's for explicit cases unless given,
        ``blocks`` for outline input.
    warnings : tuple of str
        Notes for stderr made while reading (a drawing's units, a ``sizes``
        region outside the domain); the coarse topology's warnings start
        with them.
    boundary_layers : tuple of quadmesh.layers.BoundaryLayer
        Graded rows of quads grown out of coarse boundary edges after
        refinement and smoothing (``boundary_layers:``; an outline case's are
        resolved to the coarse edges of its layers' outer edges).
    """

    name: str
    divisions: int
    point_ids: np.ndarray
    point_xy: np.ndarray
    entries: tuple[Entry, ...]
    file: str | None = None
    marks: Mapping[tuple, int] = field(default_factory=dict)
    boundaries: tuple[NamedSet, ...] = ()
    node_groups: tuple[NamedSet, ...] = ()
    curves: tuple[Curve, ...] = ()
    domain: Any = None
    smooth: SmoothOptions | None = None
    scheme: str = "paper"
    warnings: tuple[str, ...] = ()
    boundary_layers: tuple = ()

    def error(self, message: str, key: tuple = ()) -> CaseError:
        """A :class:`CaseError` located at ``key`` (its nearest marked prefix)."""
        return _located_error(message, key, self.file, self.marks)

    def with_divisions(self, divisions: int) -> "Case":
        """The same case with global ``n = divisions``.

        Every other count (per-entry divisions, layers) scales by
        ``divisions / self.divisions`` so geometry and grading are kept; a count
        that would not be an even integer is a :class:`CaseError` naming it.
        """
        if isinstance(divisions, bool) or not isinstance(divisions, (int, np.integer)):
            raise CaseError(f"--divisions must be an integer, got {divisions!r}")
        divisions = int(divisions)
        _check_even("--divisions", divisions, None, self.file, self.marks, option=True)
        old = self.divisions
        entries = []
        for e in self.entries:
            counts = {}
            for name, value in (("divisions", e.divisions), ("layers", e.layers)):
                if name == "layers" and e.kind == "quad":
                    counts[name] = 0             # a quad has no layers
                    continue
                scaled, rem = divmod(value * divisions, old)
                if rem or scaled % 2 or scaled <= 0:
                    exact = value * divisions / old
                    raise self.error(
                        f"{value} scaled by --divisions {divisions}/{old} gives "
                        f"{exact:g}, not an even integer; choose --divisions so "
                        f"that every count stays even",
                        e.key + (name,),
                    )
                counts[name] = scaled
            entries.append(replace(e, divisions=counts["divisions"],
                                   layers=counts["layers"]))
        return replace(self, divisions=divisions, entries=tuple(entries))


@dataclass(frozen=True)
class SmoothOptions:
    """What :func:`smooth` does.

    Attributes
    ----------
    sweeps : int
        Newton sweeps over the region (each followed by max-min sweeps); it
        stops earlier when a sweep moves nothing.
    fraction : float in (0, 1]
        The region is the nodes of the worst ``fraction`` of the quads by
        scaled Jacobian, grown by ``rings`` layers of quads; 1 smooths every
        free node.
    rings : int
        Layers of quads added around the worst quads.
    boundary : {"slide", "fixed"}
        Boundary nodes slide along straight stretches of the boundary, or stay.
    multilevel : bool
        For a blocks-scheme mesh, smooth the coarser nested meshes first
        (:mod:`quadmesh.multilevel`); ignored for the paper's scheme.
    polish : int
        Sweeps on each finer level of more than 100k quads in the multilevel
        smoothing (at most ``sweeps``; smaller levels get ``sweeps``), which
        starts from the carried coarse positions.
    side_ratio : float in [0, 1)
        No move makes a quad's shortest side shorter than this share of its
        longest (or shorter than it was, where it already is).  The scaled
        Jacobian does not see a side shrinking (a quad with one side 1 % of
        the others keeps corner sines of 0.7), so without it the max-min
        steps shrink sides to win the last hundredths of a corner sine.  The
        default 0.1 is an aspect ratio (longest over shortest side, as
        Abaqus's mesh check measures it) of at most 10.
    """

    sweeps: int = 4
    fraction: float = 0.05
    rings: int = 2
    boundary: str = "slide"
    multilevel: bool = True
    polish: int = 2
    side_ratio: float = 0.1

    def __post_init__(self) -> None:
        for name in ("sweeps", "rings", "polish"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise ValueError(f"{name} must be a non-negative integer, got {value!r}")
        if not isinstance(self.multilevel, bool):
            raise ValueError(f"multilevel must be true or false, got {self.multilevel!r}")
        if not (isinstance(self.fraction, (int, float)) and not isinstance(self.fraction, bool)
                and 0 < self.fraction <= 1):
            raise ValueError(f"fraction must be a number in (0, 1], got {self.fraction!r}")
        if self.boundary not in ("slide", "fixed"):
            raise ValueError(f"boundary must be 'slide' or 'fixed', got {self.boundary!r}")
        if not (isinstance(self.side_ratio, (int, float)) and not isinstance(self.side_ratio, bool)
                and 0 <= self.side_ratio < 1):
            raise ValueError(f"side_ratio must be a number in [0, 1), got {self.side_ratio!r}")
