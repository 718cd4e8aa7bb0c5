"""Per-element quality metrics of quadrilateral meshes, after Verdict.

The definitions are those of the Verdict library:

    C. J. Stimpson, C. D. Ernst, P. Knupp, P. P. Pébay, D. Thompson,
    "The Verdict Geometric Quality Library", Sandia report SAND2007-1751
    (2007), chapter "Quadrilateral Quality Metrics",

as implemented in Verdict's ``V_QuadMetric.cpp``, which VTK's
``vtkMeshQuality`` and ParaView use.  This module refers to the manual's
sections by title (for example "[Verdict, Quad: Scaled Jacobian]"), and to the
C++ function that implements each metric (``quad_scaled_jacobian``, ...).

Notation (the manual's, for a quad ``P0 P1 P2 P3``)::

    L_i   = P_{i+1} - P_i   edge vectors (indices mod 4), lengths |L_i|
    N_k   = L_{k-1} x L_k   corner normal at P_k (N_0 = L_3 x L_0, ...)
    alpha_k = n . N_k       signed corner area (corner Jacobian) at P_k
    X_1   = (P1 - P0) + (P2 - P3)     principal axes
    X_2   = (P2 - P1) + (P3 - P0)
    X_12  = (P0 - P1) + (P2 - P3)     cross derivative

Orientation convention (differs from Verdict for clockwise quads)
------------------------------------------------------------------
Verdict works in 3-D and takes ``n`` to be the unit "centre normal"
``X_1 x X_2 / |X_1 x X_2|``, so it cannot tell a clockwise quad from its
mirror image.  A planar mesh has an orientation: quadmesh quads are
counter-clockwise.  Here ``n`` is always ``+z``, so ``alpha_k`` is the 2-D
cross product ``L_{k-1} x L_k`` and a clockwise (inverted) quad has negative
corner areas, a negative scaled Jacobian and a negative area.  For
counter-clockwise quads the two choices agree.  In 2-D, ``X_1 x X_2`` is four
times the signed area, so "counter-clockwise" means "positive signed area".

Degenerate elements: the Verdict sentinels
------------------------------------------
No metric is ever NaN or infinite, and the computation raises no numpy
warnings.  Where a formula's denominator vanishes, the value is the one
Verdict returns, with ``VERDICT_DBL_MIN = 1e-30`` and
``VERDICT_DBL_MAX = 1e30`` (``verdict.h``):

================  ===================================  ==============
metric            condition                            value
================  ===================================  ==============
scaled_jacobian   an edge shorter than ``DBL_MIN``     ``0``
min_angle         an edge shorter than ``DBL_MIN``     ``360``
max_angle         an edge shorter than ``DBL_MIN``     ``0``
aspect_ratio      ``|N_1| + |N_3| < DBL_MIN``          ``DBL_MAX``
skew              ``|X_1|`` or ``|X_2| < DBL_MIN``     ``0``
taper             ``min(|X_1|, |X_2|) < DBL_MIN``      ``DBL_MAX``
condition         any ``alpha_k < DBL_MIN``            ``DBL_MAX``
================  ===================================  ==============

Finite results are clamped to ``[-DBL_MAX, DBL_MAX]`` as Verdict does.  The
angle sentinels (360 and 0) are Verdict's.  They never set a mesh's
minimum or maximum angle, but the same elements have a scaled Jacobian of 0,
so :func:`summary` counts them in ``n_invalid``.  The thresholds are absolute, as
in Verdict, so an element smaller than about 1e-30 units counts as
degenerate.

Deliberate deviation: no triangle fallback.  Verdict's ``is_collapsed_quad``
treats a quad with ``P3 == P2`` (the usual way to store a triangle as a
quad) as the triangle ``P0 P1 P2`` and reports *triangle* metrics for the scaled
Jacobian, the angles and the condition number.  A quadmesh quad is never a
triangle.  The fallback would report a collapsed quad as a good element
(scaled Jacobian up to 1), and it applies to only one of the four edges.  So
here every collapsed quad gets the quad sentinels above, whichever edge is
collapsed.  Every metric is invariant under a cyclic relabelling of the
nodes.

Numerics: the angles use ``atan2(|cross|, dot)``, which equals Verdict's
``acos(dot / (|a||b|))`` and stays accurate near 0 and 180 degrees.  Rounding
can push the scaled Jacobian past +-1 or the skew past 1 in the last bit, so
both are clipped to their ranges.  Coordinates must be finite.  Elements
larger than about 1e154 overflow in the squared lengths; the results are
still finite (clamped, or the degenerate value).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields

import numpy as np

__all__ = [
    "DBL_MAX",
    "DBL_MIN",
    "DEFAULT_CHUNK_SIZE",
    "METRIC_NAMES",
    "QualityMetrics",
    "corner_angles",
    "format_summary",
    "histogram",
    "histogram_text",
    "metrics",
    "scaled_jacobian",
    "side_ratio",
    "summary",
    "summary_of",
]

#: ``VERDICT_DBL_MIN`` of ``verdict.h``: lengths / areas below it are degenerate.
DBL_MIN = 1.0e-30
#: ``VERDICT_DBL_MAX`` of ``verdict.h``: the clamp and the "infinitely bad" value.
DBL_MAX = 1.0e30

# Edges at least this long could overflow a product: such chunks take the
# reference formulas (all four corners' atan2; in summary_of, _block), whose
# overflow guard gives Verdict's values.
_HUGE_EDGE = 1e150

#: Default number of elements processed at once.  The reference kernel's
#: temporaries take about 60 float64 values (~480 bytes) per element, ~4 MB
#: for 2**13 elements; small chunks stay in cache and are faster than large
#: ones (measured: 10M quads take 3.4 s with 2**15, 3.8 s with 2**16, 5.8 s
#: with 2**20; on a 2 MB-L2 machine 110k quads take 19 ms with 2**13, 39 ms
#: with 2**16 for :func:`metrics` and 13 ms against 27 ms for
#: :func:`scaled_jacobian`; below 2**12 the per-chunk calls start to cost more
#: than the cache saves).  :func:`metrics` now reuses about 45 values of
#: buffers per element (_ChunkTerms): 2M quads, CPU seconds, min of 3 on a
#: shared machine: 0.68 with 2**11, 0.59 with 2**12, 0.56 with 2**13, 0.54
#: with 2**14.
DEFAULT_CHUNK_SIZE = 1 << 13

METRIC_NAMES = (
    "scaled_jacobian",
    "min_angle",
    "max_angle",
    "aspect_ratio",
    "skew",
    "taper",
    "condition",
    "area",
)

_NEXT = np.array([1, 2, 3, 0])  # P_{i+1}
_PREV = np.array([3, 0, 1, 2])  # P_{i-1}


@dataclass(frozen=True, eq=False)
class QualityMetrics:
    """Verdict quality metrics of every quad: eight read-only (M,) float64 arrays.

    Attributes
    ----------
    scaled_jacobian
        ``min_k alpha_k / (|L_k| |L_{k-1}|)`` [Verdict, Quad: Scaled
        Jacobian; ``quad_scaled_jacobian``].  1 for a rectangle, ``sin(theta)``
        for a parallelogram with angle ``theta``.  It is at most 0 for inverted,
        non-convex or degenerate quads.  Range [-1, 1].
    min_angle, max_angle
        Smallest / largest interior angle in degrees [Verdict, Quad: Minimum
        Angle / Maximum Angle; ``quad_minimum_angle``, ``quad_maximum_angle``].
        Corner angles are the unsigned angles between the two edges.  If any
        ``alpha_k < 0`` the maximum is replaced by ``360 - max``, Verdict's
        correction, which gives the reflex angle of a non-convex quad.
    aspect_ratio
        ``L_max (|L_0| + |L_1| + |L_2| + |L_3|) / (2 (|N_1| + |N_3|))``,
        which is ``L_max * perimeter / (4 * area)`` for a convex quad
        [Verdict, Quad: Aspect Ratio; ``quad_aspect_ratio``].  1 for a
        square, ``(1 + r) / 2`` for an ``r x 1`` rectangle.
    skew
        ``|X_1 . X_2| / (|X_1| |X_2|)``, the |cosine| of the angle between the
        principal axes [Verdict, Quad: Skew; ``quad_skew``].  Range [0, 1].
    taper
        ``|X_12| / min(|X_1|, |X_2|)`` [Verdict, Quad: Taper; ``quad_taper``].
        0 for a parallelogram.
    condition
        ``max_k (|L_k|^2 + |L_{k-1}|^2) / (2 alpha_k)``, the largest condition
        number of the corner Jacobians [Verdict, Quad: Condition;
        ``quad_condition``].  1 for a square; ``DBL_MAX`` if any corner is
        inverted or degenerate.
    area
        ``(alpha_0 + alpha_1 + alpha_2 + alpha_3) / 4`` [Verdict, Quad: Area;
        ``quad_area``].  For a planar quad this is the signed shoelace area,
        negative for clockwise quads (see the module docstring).
    """

    scaled_jacobian: np.ndarray
    min_angle: np.ndarray
    max_angle: np.ndarray
    aspect_ratio: np.ndarray
    skew: np.ndarray
    taper: np.ndarray
    condition: np.ndarray
    area: np.ndarray

    def __post_init__(self) -> None:
        n = None
        for f in fields(self):
            a = np.asarray(getattr(self, f.name), dtype=np.float64)
            if a.ndim != 1 or (n is not None and a.shape[0] != n):
                want = "(M,)" if n is None else f"({n},)"
                raise ValueError(f"QualityMetrics.{f.name}: expected shape {want}, got {a.shape}")
            n = a.shape[0]
            if a.flags.writeable:
                a = a.view()  # read-only view: no copy of (M,) data
                a.flags.writeable = False
            object.__setattr__(self, f.name, a)

    def __len__(self) -> int:
        return int(self.scaled_jacobian.shape[0])

    @property
    def n_elements(self) -> int:
        return len(self)

    def as_dict(self) -> dict[str, np.ndarray]:
        """The metrics as a ``{name: (M,) array}`` dict, in :data:`METRIC_NAMES` order."""
        return {name: getattr(self, name) for name in METRIC_NAMES}


# --------------------------------------------------------------------------- #
# computation
# --------------------------------------------------------------------------- #


def _check(points, quads) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(points, dtype=np.float64)
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {pts.shape}")
    q = np.asarray(quads)
    if q.ndim != 2 or q.shape[1] != 4:
        raise ValueError(f"quads must have shape (M, 4), got {q.shape}")
    if q.dtype.kind not in "iu":
        if q.size == 0:
            q = q.astype(np.int64)
        else:
            raise ValueError(f"quads must be an integer array, got dtype {q.dtype}")
    if q.size:
        lo, hi = int(q.min()), int(q.max())
        if lo < 0 or hi >= pts.shape[0]:
            raise ValueError(
                f"quads refer to node {lo if lo < 0 else hi}, but there are {pts.shape[0]} nodes"
            )
    if not np.isfinite(pts).all():
        raise ValueError("points contain NaN or infinite coordinates")
    return pts, q


def _div(num: np.ndarray, den: np.ndarray, ok: np.ndarray) -> np.ndarray:
    """``num / den`` where ``ok``, else 0; never divides by a bad denominator."""
    return num / np.where(ok, den, 1.0)


def _corner_terms(x: np.ndarray, y: np.ndarray):
    """Edge and corner quantities of a (4, c) block of quads.

    Returns ``(L2, L, Lp, J, D)``, all (4, c): the squared lengths and
    lengths of the edges ``L_i = P_{i+1} - P_i``, the previous lengths
    ``|L_{i-1}|``, the corner areas ``alpha_i = L_{i-1} x L_i`` (+z normal)
    and ``D_i = (P_{i+1} - P_i) . (P_{i-1} - P_i) = -L_{i-1} . L_i``.
    ``sqrt(x*x + y*y)`` is used rather than ``np.hypot``, which is several
    times slower; it only overflows for edges longer than about 1e154.
    """
    ex = x[_NEXT] - x
    ey = y[_NEXT] - y
    pex = ex[_PREV]
    pey = ey[_PREV]
    L2 = ex * ex + ey * ey
    L = np.sqrt(L2)
    Lp = L[_PREV]
    J = pex * ey - pey * ex
    D = -(pex * ex + pey * ey)
    return L2, L, Lp, J, D


def _norm(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.sqrt(a * a + b * b)


def _scaled_jacobian(L, Lp, J, short) -> np.ndarray:
    """[Verdict, Quad: Scaled Jacobian]: min_k alpha_k / (|L_k||L_{k-1}|), 0 if short."""
    den = L * Lp
    sj = _div(J, den, den > 0).min(axis=0)
    return np.where(short, 0.0, np.clip(sj, -1.0, 1.0))


def _block(x: np.ndarray, y: np.ndarray) -> dict[str, np.ndarray]:
    """All metrics of a (4, c) block of node coordinates (see QualityMetrics)."""
    L2, L, Lp, J, D = _corner_terms(x, y)
    short = (L < DBL_MIN).any(axis=0)  # Verdict: length[i] < VERDICT_DBL_MIN

    sj = _scaled_jacobian(L, Lp, J, short)

    # Angles [Verdict, Quad: Minimum / Maximum Angle], degrees.
    theta = np.degrees(np.arctan2(np.abs(J), D))
    min_angle = theta.min(axis=0)
    max_angle = theta.max(axis=0)
    max_angle = np.where((J < 0).any(axis=0), 360.0 - max_angle, max_angle)
    min_angle = np.where(short, 360.0, min_angle)
    max_angle = np.where(short, 0.0, max_angle)
    del theta

    # Aspect ratio [Verdict, Quad: Aspect Ratio]: .5 Lmax (sum L) / (|L0 x L1| + |L2 x L3|).
    den = np.abs(J[1]) + np.abs(J[3])
    ok = den >= DBL_MIN
    ar = _div(0.5 * L.max(axis=0) * L.sum(axis=0), den, ok)
    ar = np.where(ok, np.minimum(ar, DBL_MAX), DBL_MAX)

    # Condition [Verdict, Quad: Condition]: max_k (|L_k|^2 + |L_{k-1}|^2) / (2 alpha_k).
    ratio = np.full_like(J, DBL_MAX)
    np.divide(L2 + L2[_PREV], J, out=ratio, where=J >= DBL_MIN)
    cond = ratio.max(axis=0)
    cond = np.where(cond >= DBL_MAX, DBL_MAX, 0.5 * cond)

    # Area [Verdict, Quad: Area]: mean of the signed corner areas.
    area = np.clip(0.25 * J.sum(axis=0), -DBL_MAX, DBL_MAX)
    del L2, L, Lp, J, D, den, ok, ratio

    # Principal axes and cross derivative [Verdict, Quad chapter notation].
    x1 = (x[1] - x[0]) + (x[2] - x[3])
    y1 = (y[1] - y[0]) + (y[2] - y[3])
    x2 = (x[2] - x[1]) + (x[3] - x[0])
    y2 = (y[2] - y[1]) + (y[3] - y[0])
    n1 = _norm(x1, y1)
    n2 = _norm(x2, y2)

    # Skew [Verdict, Quad: Skew]: |X1^ . X2^|, 0 if an axis is shorter than DBL_MIN.
    ok = (n1 >= DBL_MIN) & (n2 >= DBL_MIN)
    skew = np.abs(_div(x1, n1, ok) * _div(x2, n2, ok) + _div(y1, n1, ok) * _div(y2, n2, ok))
    skew = np.where(ok, np.minimum(skew, 1.0), 0.0)

    # Taper [Verdict, Quad: Taper]: |X12| / min(|X1|, |X2|).
    nmin = np.minimum(n1, n2)
    ok = nmin >= DBL_MIN
    taper = _div(_norm((x[0] - x[1]) + (x[2] - x[3]), (y[0] - y[1]) + (y[2] - y[3])), nmin, ok)
    taper = np.where(ok, np.minimum(taper, DBL_MAX), DBL_MAX)

    out = {
        "scaled_jacobian": sj,
        "min_angle": min_angle,
        "max_angle": max_angle,
        "aspect_ratio": ar,
        "skew": skew,
        "taper": taper,
        "condition": cond,
        "area": area,
    }
    # Overflow guard: elements larger than ~1e150 can make inf - inf.  Replace
    # such values by each metric's degenerate value / the clamp.
    for name, fill in _NAN_FILL.items():
        a = out[name]
        if not np.isfinite(a).all():
            np.nan_to_num(a, copy=False, nan=fill, posinf=DBL_MAX, neginf=-DBL_MAX)
    return out


_NAN_FILL = {
    "scaled_jacobian": 0.0,
    "min_angle": 360.0,
    "max_angle": 0.0,
    "aspect_ratio": DBL_MAX,
    "skew": 0.0,
    "taper": DBL_MAX,
    "condition": DBL_MAX,
    "area": 0.0,
}



def _as_complex(pts: np.ndarray) -> np.ndarray:
    """(N,) complex128 ``x + iy`` of (N, 2) float64 points: a view when the
    rows are contiguous aligned pairs (a mesh's points are), else a copy."""
    if pts.shape[0] == 0:
        return np.empty(0, dtype=np.complex128)
    if pts.strides != (16, 8) or pts.ctypes.data % 16:
        pts = np.array(pts, dtype=np.float64, order="C")
    return pts.view(np.complex128).reshape(-1)


class _ChunkTerms:
    """The edge and corner terms of a chunk of quads, in reused buffers.

    One gather per corner (the node as one complex ``x + iy``) and no
    temporaries: every array is a buffer made once for chunks of ``c``
    quads.  Each (5, c) buffer holds the four corners / edges in rows 0..3
    plus one row repeated so that the neighbours are views, not copies:
    ``Z`` (corners) repeats corner 0 in row 4; ``EX``, ``EY`` (edges
    ``L_i = P_{i+1} - P_i`` in rows 1..4), ``L2`` and ``L`` repeat edge 3 in
    row 0, so ``ex = EX[1:]`` and ``pex = EX[:4]`` are ``L_i`` and ``L_{i-1}``.
    Every value is computed with the same operations, in the same order, as
    :func:`_corner_terms`, so the results equal the reference bit for bit.

    After :meth:`load`, (4, k) views: ``ex, ey, pex, pey`` (edge components),
    ``l2`` (``|L_i|^2``), ``lp2`` (``|L_{i-1}|^2``), ``l``, ``lp``, ``J``
    (``alpha_i = L_{i-1} x L_i``), ``dot`` (``L_{i-1} . L_i = -D_i``),
    ``den`` (``|L_i| |L_{i-1}|``) and a scratch ``tmp``; (k,) scratch
    ``e1, e2, e3``.
    """

    def __init__(self, c: int) -> None:
        self.c = c
        self._buffers = self._made(c)
        #: make ``dot`` on load (else :meth:`make_dot` or :meth:`corner_dot`)
        self.with_dot = True

    @staticmethod
    def _made(c: int) -> dict[str, np.ndarray]:
        return {
            "idx": np.empty((4, c), dtype=np.intp),
            "Z": np.empty((5, c), dtype=np.complex128),
            "E": np.empty((5, c), dtype=np.complex128),
            **{name: np.empty((5, c)) for name in ("EX", "EY", "L2", "L")},
            **{name: np.empty((4, c)) for name in ("J", "dot", "den", "tmp")},
            **{name: np.empty(c) for name in ("e1", "e2", "e3")},
        }

    def load(self, z: np.ndarray, quads: np.ndarray) -> None:
        """Fill the terms of ``quads`` ((k, 4) int, k <= c) on nodes ``z``."""
        k = quads.shape[0]
        # a shorter last chunk gets buffers of its own, not (rows, :k) views of
        # the full ones: numpy 2.4's in-place unary ufuncs (np.negative(a,
        # out=a)) mis-stride a (4, 1) view of a (4, c) buffer
        b = self._buffers if k == self.c else self._made(k)
        np.copyto(b["idx"], quads.T)
        np.take(z, b["idx"], out=b["Z"][:4])
        Z, E, EX, EY = b["Z"], b["E"], b["EX"], b["EY"]
        Z[4] = Z[0]
        np.subtract(Z[1:], Z[:4], out=E[1:])    # both real differences, bit for bit
        E[0] = E[4]
        np.copyto(EX, E.real)
        np.copyto(EY, E.imag)
        self.Z = Z
        self._derive(b, k)

    def _derive(self, b: dict, k: int) -> None:
        """The terms from the edges in ``EX``, ``EY`` (rows 1..4, row 0 = row 4)."""
        EX, EY, L2, L = b["EX"], b["EY"], b["L2"], b["L"]
        ex, ey, pex, pey = EX[1:], EY[1:], EX[:4], EY[:4]
        J, dot, den, tmp = b["J"], b["dot"], b["den"], b["tmp"]
        np.multiply(ex, ex, out=tmp)
        np.multiply(ey, ey, out=den)
        np.add(tmp, den, out=L2[1:])
        L2[0] = L2[4]
        np.sqrt(L2[1:], out=L[1:])
        L[0] = L[4]
        np.multiply(pex, ey, out=J)
        np.multiply(pey, ex, out=tmp)
        np.subtract(J, tmp, out=J)
        np.multiply(L[1:], L[:4], out=den)
        self.k = k
        self.ex, self.ey, self.pex, self.pey = ex, ey, pex, pey
        self.l2, self.lp2, self.l, self.lp = L2[1:], L2[:4], L[1:], L[:4]
        self.J, self.dot, self.den, self.tmp = J, dot, den, tmp
        self.e1, self.e2, self.e3 = b["e1"], b["e2"], b["e3"]
        self.dot_made = False
        if self.with_dot:
            self.make_dot()

    def make_dot(self) -> None:
        """``dot`` (``L_{i-1} . L_i``) of every corner of the loaded chunk."""
        if not self.dot_made:
            np.multiply(self.pex, self.ex, out=self.dot)
            np.multiply(self.pey, self.ey, out=self.tmp)
            np.add(self.dot, self.tmp, out=self.dot)
            self.dot_made = True

    def element_dot(self, e: np.ndarray) -> np.ndarray:
        """(4, len(e)) ``dot`` of the corners of elements ``e`` (the same
        operations as :meth:`make_dot`)."""
        dot = self.pex[:, e] * self.ex[:, e]
        dot += self.pey[:, e] * self.ey[:, e]
        return dot

    def corners(self) -> tuple[np.ndarray, np.ndarray]:
        """(4, k) x and y of the corners (copies), for :func:`_block`."""
        return self.Z[:4].real.copy(), self.Z[:4].imag.copy()


class _SplitTerms(_ChunkTerms):
    """:class:`_ChunkTerms` of the quads of elements given by their nodes:
    each edge one subtraction of two node rows, no gather and no copy of
    the corners (they are made only for :meth:`corners`)."""

    def load_split(self, nodes: np.ndarray, roles: np.ndarray) -> None:
        """Load the ``r t`` quads of ``t`` elements: node ``roles[j, i]`` of
        ``nodes`` ((R', t) complex128) is corner ``i`` of element ``e``'s
        quad ``j``, which is column ``j t + e`` (``roles`` (r, 4) int)."""
        x, y = nodes.real, nodes.imag
        t = x.shape[1]
        k = roles.shape[0] * t
        b = self._buffers if k == self.c else self._made(k)
        EX, EY = b["EX"], b["EY"]
        for j, quad in enumerate(roles.tolist()):
            cols = slice(j * t, (j + 1) * t)
            for i in range(4):
                a, nxt = quad[i], quad[(i + 1) % 4]
                np.subtract(x[nxt], x[a], out=EX[i + 1, cols])
                np.subtract(y[nxt], y[a], out=EY[i + 1, cols])
        EX[0] = EX[4]
        EY[0] = EY[4]
        self._nodes, self._roles = (x, y), roles
        self._derive(b, k)

    def corners(self) -> tuple[np.ndarray, np.ndarray]:
        x, y = self._nodes
        return tuple(np.ascontiguousarray(c[self._roles].transpose(1, 0, 2).reshape(4, -1))
                     for c in (x, y))


def _metrics_into(t: _ChunkTerms, out: dict[str, np.ndarray]) -> None:
    """All metrics of the loaded chunk into the (k,) arrays ``out``: the
    operations of :func:`_block`, on the terms ``t`` (same values, bit for bit)."""
    J, l, lp, tmp = t.J, t.l, t.lp, t.tmp
    short = np.minimum.reduce(l, axis=0) < DBL_MIN
    anyneg = np.minimum.reduce(J, axis=0) < 0.0
    # scaled Jacobian: den > 0 except in short elements, which get 0
    np.divide(J, t.den, out=tmp)
    sj = out["scaled_jacobian"]
    np.minimum.reduce(tmp, axis=0, out=sj)
    np.clip(sj, -1.0, 1.0, out=sj)
    sj[short] = 0.0
    # angles: degrees(atan2(|alpha|, D)), D = -dot, at every corner (atan2 is
    # most of the cost, but choosing two corners by key would break the
    # exact min / max of corner_angles on ties, e.g. every kite's pair)
    np.abs(J, out=tmp)
    np.negative(t.dot, out=t.dot)
    np.arctan2(tmp, t.dot, out=tmp)
    np.degrees(tmp, out=tmp)
    mn, mx = out["min_angle"], out["max_angle"]
    np.minimum.reduce(tmp, axis=0, out=mn)
    np.maximum.reduce(tmp, axis=0, out=mx)
    np.subtract(360.0, mx, out=mx, where=anyneg)
    mn[short] = 360.0
    mx[short] = 0.0
    # aspect ratio: .5 Lmax (sum L) / (|J_1| + |J_3|)
    e1, e2, e3 = t.e1, t.e2, t.e3
    np.maximum.reduce(l, axis=0, out=e1)
    np.multiply(0.5, e1, out=e1)
    np.add.reduce(l, axis=0, out=e2)
    np.multiply(e1, e2, out=e1)
    np.abs(J[1], out=e2)
    np.abs(J[3], out=e3)
    np.add(e2, e3, out=e2)
    ok = e2 >= DBL_MIN
    ar = out["aspect_ratio"]
    np.divide(e1, e2, out=ar)
    np.minimum(ar, DBL_MAX, out=ar)
    ar[~ok] = DBL_MAX
    # condition: max_k (|L_k|^2 + |L_{k-1}|^2) / (2 alpha_k), DBL_MAX if some alpha_k < DBL_MIN
    np.add(t.l2, t.lp2, out=tmp)
    np.divide(tmp, J, out=tmp)
    tmp[J < DBL_MIN] = DBL_MAX
    cond = out["condition"]
    np.maximum.reduce(tmp, axis=0, out=cond)
    big = cond >= DBL_MAX
    np.multiply(0.5, cond, out=cond)
    cond[big] = DBL_MAX
    # area: mean of the corner areas
    area = out["area"]
    np.add.reduce(J, axis=0, out=area)
    np.multiply(0.25, area, out=area)
    np.clip(area, -DBL_MAX, DBL_MAX, out=area)
    # principal axes X1 = L_0 - L_2, X2 = L_1 - L_3, cross derivative -(L_0 + L_2)
    ex, ey = t.ex, t.ey
    x1, y1 = ex[0] - ex[2], ey[0] - ey[2]
    x2, y2 = ex[1] - ex[3], ey[1] - ey[3]
    n1, n2 = _norm(x1, y1), _norm(x2, y2)
    ok = (n1 >= DBL_MIN) & (n2 >= DBL_MIN)
    skew = out["skew"]
    np.abs(_div(x1, n1, ok) * _div(x2, n2, ok) + _div(y1, n1, ok) * _div(y2, n2, ok), out=skew)
    np.minimum(skew, 1.0, out=skew)
    skew[~ok] = 0.0
    nmin = np.minimum(n1, n2)
    ok = nmin >= DBL_MIN
    taper = out["taper"]
    np.divide(_norm(-(ex[0] + ex[2]), -(ey[0] + ey[2])), np.where(ok, nmin, 1.0), out=taper)
    np.minimum(taper, DBL_MAX, out=taper)
    taper[~ok] = DBL_MAX
    for name, fill in _NAN_FILL.items():
        a = out[name]
        if not np.isfinite(a).all():
            np.nan_to_num(a, copy=False, nan=fill, posinf=DBL_MAX, neginf=-DBL_MAX)


def metrics(points, quads, *, chunk_size: int = DEFAULT_CHUNK_SIZE) -> QualityMetrics:
    """Verdict quality metrics of every quad.

    Parameters
    ----------
    points : (N, 2) array_like of float
        Node coordinates (finite).
    quads : (M, 4) array_like of int
        0-based node indices, counter-clockwise (as in :class:`QuadMesh`).
    chunk_size : int
        Elements processed at once.  Only the (M,) results are held for the
        whole mesh: 64 bytes per element, 640 MB for 10M quads.  The
        chunk's reused buffers take about 360 bytes per element of a chunk
        (no (N,) copies of the coordinates).  The result does not depend on
        ``chunk_size``, and equals the reference kernel's bit for bit.
        For the summary alone, :func:`summary_of` holds no (M,) arrays.

    Returns
    -------
    QualityMetrics
        See its docstring for the definitions and the module docstring for
        the degenerate / inverted conventions.

    Raises
    ------
    ValueError
        On wrong shapes, non-integer quads, out-of-range node indices or
        non-finite coordinates.
    """
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise ValueError(f"chunk_size must be a positive integer, got {chunk_size!r}")
    pts, q = _check(points, quads)
    m = q.shape[0]
    out = {name: np.empty(m, dtype=np.float64) for name in METRIC_NAMES}
    c = min(int(chunk_size), max(m, 1))
    z = _as_complex(pts)
    terms = _ChunkTerms(c)
    with np.errstate(all="ignore"):
        for s in range(0, m, c):
            terms.load(z, q[s : s + c])
            _metrics_into(terms, {name: a[s : s + terms.k] for name, a in out.items()})
    return QualityMetrics(**out)


def scaled_jacobian(points, quads, *, chunk_size: int = DEFAULT_CHUNK_SIZE) -> np.ndarray:
    """The scaled Jacobian alone, (M,) float64: ``metrics(...).scaled_jacobian``
    bit for bit, at a fraction of the cost (one metric instead of eight).

    Same arguments and errors as :func:`metrics`.
    """
    pts, q = _check(points, quads)
    px = np.ascontiguousarray(pts[:, 0])
    py = np.ascontiguousarray(pts[:, 1])
    out = np.empty(q.shape[0], dtype=np.float64)
    with np.errstate(all="ignore"):
        for s in range(0, q.shape[0], int(chunk_size)):
            qt = q[s : s + int(chunk_size)].T
            _, L, Lp, J, _ = _corner_terms(px[qt], py[qt])
            out[s : s + qt.shape[1]] = _scaled_jacobian(L, Lp, J, (L < DBL_MIN).any(axis=0))
    return out


def side_ratio(points, quads) -> np.ndarray:
    """(M,) float64: each quad's shortest side over its longest (1 for a
    square, 0 for a collapsed side; 0 for a quad with all sides zero).

    The scaled Jacobian does not see a side shrinking: a quad whose one side
    is 1 % of the others can keep corner sines of 0.7.
    """
    p = np.asarray(points, dtype=np.float64)[np.asarray(quads)]
    d = np.roll(p, -1, axis=1) - p
    side = np.hypot(d[..., 0], d[..., 1])
    longest = side.max(axis=1)
    return np.where(longest > 0, side.min(axis=1) / np.where(longest > 0, longest, 1.0), 0.0)


def corner_angles(points, quads) -> np.ndarray:
    """Unsigned interior angle at each corner, degrees, shape (M, 4).

    This is Verdict's corner angle ``acos(-L_{k-1} . L_k / (|L_{k-1}| |L_k|))``,
    in [0, 180], computed as ``atan2(|alpha_k|, -L_{k-1} . L_k)``.  A corner
    next to a zero-length edge gets 0.  For a convex counter-clockwise quad
    the four angles sum to 360.  :attr:`QualityMetrics.min_angle` is their
    minimum.  :attr:`QualityMetrics.max_angle` is their maximum, with
    Verdict's ``360 - max`` correction when a corner area is negative.
    """
    pts, q = _check(points, quads)
    qt = q.T
    with np.errstate(all="ignore"):
        _, _, _, J, D = _corner_terms(pts[:, 0][qt], pts[:, 1][qt])
        ang = np.degrees(np.arctan2(np.abs(J), D))
    return np.ascontiguousarray(ang.T)


# --------------------------------------------------------------------------- #
# reporting
# --------------------------------------------------------------------------- #


def _field(m, name: str) -> np.ndarray:
    a = getattr(m, name) if isinstance(m, QualityMetrics) else m[name]
    return np.asarray(a, dtype=np.float64).ravel()


def summary(m: QualityMetrics | Mapping[str, np.ndarray], *, poor_threshold: float = 0.2) -> dict:
    """Mesh-level quality statistics, as a JSON-serialisable dict.

    ``m`` is a :class:`QualityMetrics` or a mapping with at least the keys
    ``scaled_jacobian``, ``min_angle``, ``max_angle`` and ``aspect_ratio``.

    Keys:

    ``n_elements`` (int)
        Number of quads.
    ``scaled_jacobian_min``, ``scaled_jacobian_p01``, ``scaled_jacobian_mean``
        Minimum, 1st percentile (linear interpolation) and mean of the scaled Jacobian.
    ``min_angle``, ``max_angle``
        Smallest / largest interior angle of the mesh, degrees.
    ``max_aspect_ratio``
        Largest Verdict aspect ratio.
    ``poor_threshold`` (float), ``n_poor`` (int)
        Number of quads with scaled Jacobian ``< poor_threshold`` (default 0.2).
    ``n_invalid`` (int)
        Number of quads with scaled Jacobian ``<= 0``: inverted, non-convex or
        degenerate (collapsed edge).

    With no elements the float statistics are ``None`` and the counts are 0.
    """
    sj = _field(m, "scaled_jacobian")
    n = int(sj.size)
    out: dict = {
        "n_elements": n,
        "scaled_jacobian_min": None,
        "scaled_jacobian_p01": None,
        "scaled_jacobian_mean": None,
        "min_angle": None,
        "max_angle": None,
        "max_aspect_ratio": None,
        "poor_threshold": float(poor_threshold),
        "n_poor": 0,
        "n_invalid": 0,
    }
    if n == 0:
        return out
    out.update(
        scaled_jacobian_min=float(sj.min()),
        scaled_jacobian_p01=float(np.percentile(sj, 1.0)),
        scaled_jacobian_mean=float(sj.mean()),
        min_angle=float(_field(m, "min_angle").min()),
        max_angle=float(_field(m, "max_angle").max()),
        max_aspect_ratio=float(_field(m, "aspect_ratio").max()),
        n_poor=int(np.count_nonzero(sj < poor_threshold)),
        n_invalid=int(np.count_nonzero(sj <= 0.0)),
    )
    return out


def _fmt(v, spec: str) -> str:
    if v is None:
        return "n/a"
    if abs(v) >= DBL_MAX:
        return "inf (degenerate)"
    return format(v, spec)


def format_summary(s: Mapping) -> str:
    """A multi-line human-readable rendering of :func:`summary`'s dict."""
    n = int(s["n_elements"])

    def count(k: str) -> str:
        c = int(s[k])
        pct = f" ({100.0 * c / n:.2f}%)" if n else ""
        return f"{c:,}{pct}"

    thr = float(s.get("poor_threshold", 0.2))
    rows = [
        ("elements", f"{n:,}"),
        (
            "scaled Jacobian",
            f"min {_fmt(s['scaled_jacobian_min'], '.4f')}   "
            f"p01 {_fmt(s['scaled_jacobian_p01'], '.4f')}   "
            f"mean {_fmt(s['scaled_jacobian_mean'], '.4f')}",
        ),
        (
            "interior angle",
            f"min {_fmt(s['min_angle'], '.2f')} deg   max {_fmt(s['max_angle'], '.2f')} deg",
        ),
        ("max aspect ratio", _fmt(s["max_aspect_ratio"], ".4g")),
        (f"scaled Jacobian < {thr:g}", count("n_poor")),
        ("scaled Jacobian <= 0", count("n_invalid")),
    ]
    w = max(len(k) for k, _ in rows)
    return "\n".join(f"{k:<{w}} : {v}" for k, v in rows)


def histogram(values, bins: int = 10, *,
              range: tuple[float, float] | None = None):  # noqa: A002 - as np.histogram
    """Counts (bins,) int64 and edges (bins + 1,) float64 of ``values``, NaNs ignored.

    The default range is :func:`histogram_text`'s: ``[-1, 1]`` when a value
    is negative, else ``[min, 1]`` with ``min`` rounded down to 0.01 (raised
    above 1 if a value is larger).
    """
    v = np.asarray(values, dtype=np.float64).ravel()
    v = v[~np.isnan(v)]
    if range is None:
        vmin, vmax = (float(v.min()), float(v.max())) if v.size else (0.0, 1.0)
        hi = max(1.0, vmax)
        lo = -1.0 if vmin < 0 else math.floor(vmin * 100.0) / 100.0
        if vmin < -1.0:
            lo = vmin
        if lo >= hi:
            lo = hi - 1.0
    else:
        lo, hi = float(range[0]), float(range[1])
        if not lo < hi:
            raise ValueError(f"histogram range must have lo < hi, got {range!r}")
    return np.histogram(v, bins=bins, range=(lo, hi))


def histogram_text(
    values,
    bins: int = 10,
    width: int = 40,
    *,
    range: tuple[float, float] | None = None,  # noqa: A002 - mirrors np.histogram
    label: str = "scaled Jacobian",
) -> str:
    """A text histogram, one line per bin, for a terminal.

    ``values`` is usually the scaled Jacobian.  The default range is
    ``[-1, 1]`` when a value is negative, and otherwise ``[min, 1]``, with
    ``min`` rounded down to 0.01, so a good mesh still shows detail.  The
    upper end is raised above 1 if a value is larger.  ``range=(lo, hi)``
    overrides it; values outside are counted on an extra line.  Bar lengths
    are proportional to the count, with the fullest bin ``width`` characters
    long.  A non-empty bin always shows at least one ``#``, so a few bad
    elements stay visible.  NaNs are ignored.
    """
    if bins < 1 or width < 1:
        raise ValueError("bins and width must be positive")
    v = np.asarray(values, dtype=np.float64).ravel()
    v = v[~np.isnan(v)]
    n = int(v.size)
    if n == 0:
        return f"{label}: no elements"
    counts, edges = histogram(v, bins, range=range)
    lo, hi = float(edges[0]), float(edges[-1])
    outside = n - int(counts.sum())
    peak = int(counts.max()) or 1
    cw = max(len(f"{int(c):,}") for c in counts)
    decimals = 2 if (hi - lo) / bins >= 0.01 else 4
    ew = max(len(f"{e:.{decimals}f}") for e in edges)
    lines = [f"{label} histogram ({n:,} elements)"]
    for i, c in enumerate(counts):
        c = int(c)
        bar = "#" * (max(1, round(width * c / peak)) if c else 0)
        close = "]" if i == bins - 1 else ")"
        lines.append(
            f"[{edges[i]:>{ew}.{decimals}f}, {edges[i + 1]:>{ew}.{decimals}f}{close} "
            f"{c:>{cw},} {100.0 * c / n:5.1f}% |{bar}"
        )
    if outside:
        lines.append(f"outside [{lo:g}, {hi:g}]: {outside:,}")
    return "\n".join(lines)



# --------------------------------------------------------------------------- #
# the fused summary: summary(metrics(...)) in one chunked pass
# --------------------------------------------------------------------------- #

#: Elements per chunk of :func:`summary_of`; its buffers take about 40 float64
#: values per element (2.6 MB).  Measured at 10M quads (CPU time, min of 3):
#: 1.15 s with 2**13, 1.22 s with 2**14, 1.32 s with 2**12, 2.6 s with 2**10.
SUMMARY_CHUNK_SIZE = 1 << 13

#: Quads per chunk of the split path (:func:`_split_part`), whose chunks
#: cost less memory traffic a quad (no gathers of 12 nodes): there the
#: per-chunk calls weigh more.  Measured on 3.4M quads (CPU, min of 3, one
#: process): 0.34-0.35 s with 2**13, 0.31 s with 2**14, 0.33 s with 1.5 * 2**14.
SPLIT_CHUNK_SIZE = 1 << 14

# Corner-angle keys within this of the best are evaluated exactly where the
# key is ill-conditioned (see _AngleExtreme).
_KEY_SLACK = 1e-12


class _AngleExtreme:
    """The smallest (or largest) per-element angle of a mesh, found by key.

    ``atan2`` on every corner would dominate the pass, so each element gets a
    cheap *key* that is monotone in its angle: ``-cos`` (``dot / (|L||Lp|)``)
    of its extreme corner, shifted by 4 for an inverted element's maximum
    (``360 - max``).  Only an element that sets a new best key is evaluated,
    with the reference kernel (:func:`_block`), so the value is always an
    element's reference value.  Keys carry a rounding error of a few ulp:
    where ``|cos| <= 0.98`` (angles from 11.5 to 168.5 degrees) two elements
    whose keys tie or swap differ in angle by less than 12 ulp / sin, under
    4e-13 degrees.  Nearer 0 or 180 degrees ``acos`` is ill-conditioned, so
    there every element whose key is within ``_KEY_SLACK`` of the chunk's
    best is evaluated and the exact values are compared: the result is the
    reference value itself.
    """

    def __init__(self, sign: float, name: str, initial: float) -> None:
        self.sign = sign            # +1: smallest key wins; -1: largest
        self.name = name            # the _block field evaluated exactly
        self.best_key = math.inf    # sign * key of the best element so far
        self.value = initial

    def _take(self, values: np.ndarray) -> None:
        pick = float(values.min() if self.sign > 0 else values.max())
        self.value = min(self.value, pick) if self.sign > 0 else max(self.value, pick)

    def may_improve(self, key: np.ndarray) -> bool:
        """Whether a chunk with these (c,) keys (+-inf where an element cannot
        win) may hold a better element; if so, call :meth:`offer`."""
        best = float(key.min() if self.sign > 0 else -key.max())
        # an all-short chunk (every key inf) holds only the initial value
        return best < math.inf and best <= self.best_key + _KEY_SLACK

    def offer(self, key: np.ndarray, terms: _ChunkTerms) -> None:
        k = key if self.sign > 0 else -key
        i = int(np.argmin(k))
        best = float(k[i])
        cos = abs(best) if abs(best) <= 2.0 else abs(abs(best) - 4.0)
        if cos <= 0.98:
            if best < self.best_key:
                x, y = terms.corners()
                self._take(_block(x[:, i:i + 1], y[:, i:i + 1])[self.name])
        else:
            idx = np.flatnonzero(k <= best + _KEY_SLACK)
            x, y = terms.corners()
            self._take(_block(x[:, idx], y[:, idx])[self.name])
        self.best_key = min(self.best_key, best)

    def offer_values(self, values: np.ndarray) -> None:
        """Reference values of a whole chunk (the overflow fallback)."""
        if values.size:
            self._take(values)


#: Angles (degrees) and sines within these of the limits in
#: :func:`_sine_limit`: far above the rounding of a corner's sine (a few
#: ulp of 1) and of the angle keys' ties (``_KEY_SLACK``).
_ANGLE_MARGIN = 1e-6
_SINE_MARGIN = 1e-12


def _sine_limit(smallest: float, largest: float) -> float:
    """The sine at or below which a convex corner's angle may be within
    :data:`_ANGLE_MARGIN` of, or beyond, ``smallest`` (the smallest angle
    so far, degrees) or ``largest`` (the largest): an acute angle is above
    ``smallest`` when its sine is above ``sin(smallest)``, an obtuse one below
    ``largest`` when its sine is above ``sin(largest)``."""
    low = math.radians(min(smallest + _ANGLE_MARGIN, 90.0))
    high = math.radians(max(largest - _ANGLE_MARGIN, 90.0))
    return max(math.sin(low), math.sin(high)) + _SINE_MARGIN


class _Smallest:
    """The ``k`` smallest values of a stream, in O(k) memory (no full sort).

    Holds every value at most ``threshold``, the k-th smallest so far; when
    the held values reach ``2 k`` (plus a chunk), they are partitioned and
    cut back to ``k``, so the total work is linear in the stream.
    """

    def __init__(self, k: int, chunk: int) -> None:
        self.k, self.limit = k, 2 * k + chunk
        self.threshold = math.inf
        self.parts: list[np.ndarray] = []
        self.held = 0

    def add(self, values: np.ndarray) -> None:
        if self.threshold < math.inf:
            values = values[values <= self.threshold]
        else:
            values = values.copy()
        self.parts.append(values)
        self.held += values.size
        if self.held >= self.limit:
            self._cut()

    def _cut(self) -> np.ndarray:
        buf = np.concatenate(self.parts) if len(self.parts) > 1 else self.parts[0]
        if buf.size > self.k:
            buf.partition(self.k - 1)
            buf = buf[: self.k].copy()
        if buf.size == self.k:
            self.threshold = float(buf.max())
        self.parts, self.held = [buf], buf.size
        return buf

    def smallest(self) -> np.ndarray:
        """The ``k`` smallest values (all, if fewer came), sorted."""
        return np.sort(self._cut()) if self.parts else np.empty(0)


def _percentile_of_smallest(smallest: np.ndarray, n: int, q: float) -> float:
    """``np.percentile(a, q)`` (method ``linear``) of ``n`` values, from the
    sorted ``floor((n - 1) q / 100) + 2`` smallest of them (all, if fewer),
    with numpy's virtual index and ``_lerp`` rounding."""
    vi = (n - 1) * (q / 100.0)
    if vi >= n - 1:
        return float(smallest[n - 1])
    lo = math.floor(vi)
    a, b = np.float64(smallest[lo]), np.float64(smallest[lo + 1])
    t = np.float64(vi - lo)
    diff = b - a
    return float(b - diff * (1 - t) if t >= 0.5 else a + diff * t)


def summary_of(points, quads, *, poor_threshold: float = 0.2,
               chunk_size: int = SUMMARY_CHUNK_SIZE) -> dict:
    """``summary(metrics(points, quads))``, in one fused chunked pass.

    The same dict, at a fraction of the time and memory: no (M,) array is
    made.  The pass computes only what the summary needs (the scaled
    Jacobian, the aspect ratio and angle keys) with the operations of
    :func:`metrics`, so the scaled Jacobian, its minimum, 1st percentile and
    counts and the largest aspect ratio are the reference values; the mean
    sums chunk by chunk (equal to rounding, about 1e-16 relative).  The
    extreme angles are reference values of the elements found by key
    (:class:`_AngleExtreme`; equal to under 4e-13 degrees, exact near 0 and
    180).  The 1st percentile keeps only the ``0.01 M + 2`` smallest scaled
    Jacobians (:class:`_Smallest`): no sort of all M.

    Memory: the chunk's buffers (about 2.6 MB) and the kept smallest values
    (8 bytes for 1 % to 2 % of the elements).

    Parameters
    ----------
    points : (N, 2) array_like of float
    quads : (M, 4) array_like of int
    poor_threshold : float
        As in :func:`summary`.
    chunk_size : int
        Elements processed at once; only the mean's last bits depend on it.

    Raises
    ------
    ValueError
        As :func:`metrics`.
    """
    _check_chunk(chunk_size)
    pts, q = _check(points, quads)
    m = q.shape[0]
    out = _empty_summary(poor_threshold)
    if m == 0:
        return out
    part = _fused_part(pts, q, _kept(m), float(poor_threshold), int(chunk_size))
    return _finish(out, [part], m)


def _check_chunk(chunk_size) -> None:
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, (int, np.integer)) or chunk_size < 1:
        raise ValueError(f"chunk_size must be a positive integer, got {chunk_size!r}")


def _empty_summary(poor_threshold: float) -> dict:
    empty = np.empty(0)
    return summary({"scaled_jacobian": empty, "min_angle": empty, "max_angle": empty,
                    "aspect_ratio": empty}, poor_threshold=poor_threshold)


def _kept(m: int) -> int:
    """How many smallest scaled Jacobians of ``m`` values the 1st percentile needs."""
    return min(m, math.floor((m - 1) * 0.01) + 2)


def _finish(out: dict, parts: list[dict], m: int) -> dict:
    """The summary of ``m`` quads from the statistics of disjoint parts.

    Each part holds ``sum`` (list of floats), ``min``, ``ar_max``,
    ``min_angle``, ``max_angle``, ``n_poor``, ``n_invalid`` and ``low``
    (values, weights): sorted candidates for the smallest scaled Jacobians,
    each standing for ``weights`` quads, covering at least the part's
    :func:`_kept` (m) smallest.  The 1st percentile is numpy's linear one of
    the expanded array: the values at ranks ``floor(vi)`` and ``+1``.
    """
    values = np.concatenate([p["low"][0] for p in parts])
    weights = np.concatenate([p["low"][1] for p in parts])
    order = np.argsort(values, kind="stable")
    values, cum = values[order], np.cumsum(weights[order])

    def rank(r: int) -> np.float64:
        return np.float64(values[int(np.searchsorted(cum, r, side="right"))])

    vi = (m - 1) * 0.01
    if vi >= m - 1:
        p01 = float(rank(m - 1))
    else:
        lo = math.floor(vi)
        a, b = rank(lo), rank(lo + 1)
        t = np.float64(vi - lo)
        diff = b - a
        p01 = float(b - diff * (1 - t) if t >= 0.5 else a + diff * t)
    out.update(
        n_elements=m,
        scaled_jacobian_min=min(p["min"] for p in parts),
        scaled_jacobian_p01=p01,
        scaled_jacobian_mean=math.fsum(x for p in parts for x in p["sum"]) / m,
        min_angle=min(p["min_angle"] for p in parts),
        max_angle=max(p["max_angle"] for p in parts),
        max_aspect_ratio=max(p["ar_max"] for p in parts),
        n_poor=sum(p["n_poor"] for p in parts),
        n_invalid=sum(p["n_invalid"] for p in parts),
    )
    return out


def _fused_part(pts: np.ndarray, q: np.ndarray, k: int, thr: float, chunk_size: int) -> dict:
    """Statistics (as :func:`_finish` takes) of the quads ``q`` (M > 0), in
    one chunked pass, keeping the ``k`` smallest scaled Jacobians."""
    m = q.shape[0]
    c = min(chunk_size, m)
    z = _as_complex(pts)
    t = _ChunkTerms(c)

    def loads():
        for s in range(0, m, c):
            t.load(z, q[s:s + c])
            yield

    return _fused_stats(t, loads(), m, k, thr, c)


def _split_part(pts: np.ndarray, triangles: np.ndarray, k: int, thr: float,
                chunk_size: int) -> dict:
    """:func:`_fused_part` of the 3 P quads of P triangles split at ``n = 2``
    (:attr:`quadmesh.mesh.ExactPatches.triangles`), their nodes recomputed
    from the triangles' corners (3 gathers of P points, not 12 of 3 P)."""
    from ..refinement.mesher import split_nodes, split_quads
    roles = split_quads()
    p = triangles.shape[0]
    per = max(1, min(chunk_size // roles.shape[0], p))
    z = _as_complex(pts)
    t = _SplitTerms(roles.shape[0] * per)

    def loads():
        for s in range(0, p, per):
            t.load_split(split_nodes(z, triangles[s:s + per]), roles)
            yield

    return _fused_stats(t, loads(), roles.shape[0] * p, k, thr, t.c)


def _fused_stats(t: _ChunkTerms, loads, m: int, k: int, thr: float, c: int) -> dict:
    """The statistics of :func:`_fused_part` over ``m`` quads, each step of
    ``loads`` having loaded the next chunk into ``t``."""
    low = _Smallest(min(m, k), c)
    sums: list[float] = []
    n_poor = n_invalid = 0
    sj_min, ar_max = math.inf, -math.inf
    min_angle = _AngleExtreme(+1.0, "min_angle", 360.0)
    max_angle = _AngleExtreme(-1.0, "max_angle", 0.0)
    t.with_dot = False                      # made where the angle keys need it

    with np.errstate(all="ignore"):
        for _ in loads:
            J, l, tmp, e1, e2, e3 = t.J, t.l, t.tmp, t.e1, t.e2, t.e3
            np.maximum.reduce(l, axis=0, out=e1)                 # L_max
            if float(e1.max()) >= _HUGE_EDGE:
                res = _block(*t.corners())
                sj = res["scaled_jacobian"]
                min_angle.offer_values(res["min_angle"])
                max_angle.offer_values(res["max_angle"])
                ar_max = max(ar_max, float(res["aspect_ratio"].max()))
            elif float(l.min()) >= DBL_MIN and float(J.min()) >= DBL_MIN:
                # the usual chunk: no short edge, every corner area positive
                # -- the branch below without its masks (the same values)
                np.multiply(0.5, e1, out=e1)
                np.add.reduce(l, axis=0, out=e2)
                np.multiply(e1, e2, out=e1)
                np.add(J[1], J[3], out=e2)                       # both positive
                np.divide(e1, e2, out=e1)
                ar_max = max(ar_max, min(float(e1.max()), DBL_MAX))
                np.divide(J, t.den, out=tmp)                     # corner sines
                sj = e3
                np.minimum.reduce(tmp, axis=0, out=sj)
                # the angle keys (-cos) only of elements with a corner whose
                # sine is small enough for its angle to be the mesh's smallest
                # or largest so far (every corner is convex here: 0 < angle < 180)
                limit = _sine_limit(min_angle.value, max_angle.value)
                if float(sj.min()) <= limit:
                    e = np.flatnonzero(sj <= limit)
                    key = t.element_dot(e)
                    key /= t.den[:, e]
                    e1.fill(np.inf)
                    e1[e] = np.minimum.reduce(key, axis=0)
                    if min_angle.may_improve(e1):
                        min_angle.offer(e1, t)
                    e1.fill(-np.inf)
                    e1[e] = np.maximum.reduce(key, axis=0)
                    if max_angle.may_improve(e1):
                        max_angle.offer(e1, t)
                np.clip(sj, -1.0, 1.0, out=sj)
            else:
                t.make_dot()
                short = np.minimum.reduce(l, axis=0) < DBL_MIN
                anyneg = np.minimum.reduce(J, axis=0) < 0.0      # some alpha_i < 0
                # aspect ratio, as _block: .5 Lmax (sum L) / (|J_1| + |J_3|)
                np.multiply(0.5, e1, out=e1)
                np.add.reduce(l, axis=0, out=e2)
                np.multiply(e1, e2, out=e1)
                np.abs(J[1], out=e2)
                np.abs(J[3], out=e3)
                np.add(e2, e3, out=e2)
                ok = e2 >= DBL_MIN
                np.divide(e1, e2, out=e1)
                ar = float(np.minimum(e1, DBL_MAX, out=e1, where=ok).max(initial=-math.inf, where=ok))
                ar_max = max(ar_max, ar if ok.all() else DBL_MAX)
                # the angle keys: -cos of each corner, min / max per element
                np.divide(t.dot, t.den, out=tmp)
                np.minimum.reduce(tmp, axis=0, out=e1)
                e1[short] = np.inf
                if min_angle.may_improve(e1):
                    min_angle.offer(e1, t)
                np.maximum.reduce(tmp, axis=0, out=e1)
                np.subtract(4.0, e1, out=e1, where=anyneg)
                e1[short] = -np.inf
                if max_angle.may_improve(e1):
                    max_angle.offer(e1, t)
                # scaled Jacobian, as _scaled_jacobian (den > 0 unless short)
                np.divide(J, t.den, out=tmp)
                sj = e3
                np.minimum.reduce(tmp, axis=0, out=sj)
                np.clip(sj, -1.0, 1.0, out=sj)
                sj[short] = 0.0
            sums.append(float(np.add.reduce(sj)))
            sj_min = min(sj_min, float(sj.min()))
            n_poor += int(np.count_nonzero(sj < thr))
            n_invalid += int(np.count_nonzero(sj <= 0.0))
            low.add(sj)

    smallest = low.smallest()
    return {"sum": sums, "min": sj_min, "ar_max": ar_max, "min_angle": min_angle.value,
            "max_angle": max_angle.value, "n_poor": n_poor, "n_invalid": n_invalid,
            "low": (smallest, np.ones(smallest.size, dtype=np.int64))}


#: The exact path evaluates each representative with the reference kernel
#: (:func:`_block`, unchunked) and keeps it as a 1st-percentile candidate, at
#: about seven times the CPU time the fused pass spends on one quad (0.7M
#: representatives: 1.0 us against 0.14 us).  It pays only when the
#: representatives stand for at least this many quads each on average: not
#: at ``n = 2``, where a triangle's three quads are its three representatives
#: and the fused pass is six times faster (``make bench`` converts at n = 2).
EXACT_MIN_WEIGHT = 8


#: Whether a mesh of triangles split at ``n = 2`` (a converted mesh) takes
#: the split path (:func:`_split_part`): the fused pass's arithmetic on its
#: quads, their nodes recomputed from the triangles' corners instead of
#: gathered (1.1M triangles: 0.39-0.42 s against the fused pass's 0.51-0.56 s, CPU,
#: min of 7).  The tests turn it off to check the other paths on such meshes.
SPLIT_TRIANGLES = True


def summary_path(mesh) -> str:
    """Which path :func:`summary_of_mesh` takes for ``mesh``: ``"split"``
    (every patch a triangle split at ``n = 2``: the quads' nodes from the
    triangles' corners), ``"exact"`` (every quad is covered by refine's
    exact patches), ``"mixed"`` (some are) or ``"fused"`` (none, the mesh's
    arrays are no longer refine's, or the exact patches' representatives
    stand for fewer than :data:`EXACT_MIN_WEIGHT` quads each)."""
    ex = getattr(mesh, "exact", None)
    if ex is None or not ex.valid_for(mesh) or ex.representatives.size == 0:
        return "fused"
    if SPLIT_TRIANGLES and getattr(ex, "triangles", None) is not None:
        return "split"
    if int(ex.weights.sum()) < EXACT_MIN_WEIGHT * ex.representatives.size:
        return "fused"
    return "mixed" if ex.rest.size else "exact"


def summary_of_mesh(mesh, *, poor_threshold: float = 0.2,
                    chunk_size: int | None = None) -> dict:
    """``summary(metrics(mesh.points, mesh.quads))`` of a :class:`QuadMesh`,
    using what refine knows.

    The quads of a patch refine placed as an exact affine image of its
    template (:class:`quadmesh.mesh.ExactPatches`) take only three shapes up
    to rigid motion, so that patch costs three quad evaluations (with the
    reference kernel) weighted by its six-node triangle count: O(patches),
    not O(quads).  Every other quad goes through the fused pass of
    :func:`summary_of`, and both parts' statistics combine exactly (the 1st
    percentile as numpy's linear interpolation over the expanded array).
    Values equal :func:`summary_of`'s to rounding (the translates of a quad
    differ only in their coordinates' last bits); counts are equal unless a
    quad's scaled Jacobian lies within rounding of ``poor_threshold`` or 0.
    A mesh whose every patch is a triangle split at ``n = 2`` (a converted
    mesh) takes the fused pass's arithmetic on its quads, their nodes
    recomputed bit for bit from the triangles' corners (3 gathers of P
    points, not 12 of 3 P): the same values as :func:`summary_of` but the
    mean's last bits.  Which path ran: :func:`summary_path`.  ``chunk_size``
    (quads per chunk) defaults to :data:`SPLIT_CHUNK_SIZE` on the split
    path, :data:`SUMMARY_CHUNK_SIZE` on the others.
    """
    path = summary_path(mesh)
    if chunk_size is None:
        chunk_size = SPLIT_CHUNK_SIZE if path == "split" else SUMMARY_CHUNK_SIZE
    if path == "fused":
        return summary_of(mesh.points, mesh.quads, poor_threshold=poor_threshold,
                          chunk_size=chunk_size)
    _check_chunk(chunk_size)
    # refine's own arrays (identity checked): valid by construction, so no
    # O(M) check here; the fused part checks its quads
    pts, q = mesh.points, mesh.quads
    m = q.shape[0]
    thr = float(poor_threshold)
    ex = mesh.exact
    if path == "split":
        part = _split_part(pts, ex.triangles, _kept(m), thr, int(chunk_size))
        return _finish(_empty_summary(poor_threshold), [part], m)
    reps, w = ex.representatives, ex.weights
    x, y = pts[q[reps]].astype(np.float64).transpose(2, 1, 0)   # (4, R) each
    with np.errstate(all="ignore"):
        r = _block(np.ascontiguousarray(x), np.ascontiguousarray(y))
    sj = r["scaled_jacobian"]
    parts = [{"sum": (sj * w).tolist(), "min": float(sj.min()),
              "ar_max": float(r["aspect_ratio"].max()),
              "min_angle": float(r["min_angle"].min()),
              "max_angle": float(r["max_angle"].max()),
              "n_poor": int(w[sj < thr].sum()), "n_invalid": int(w[sj <= 0.0].sum()),
              "low": (sj, w)}]
    if path == "mixed":
        a, b = ex.rest[:, 0], ex.rest[:, 1]
        size = b - a
        rest = np.arange(int(size.sum()), dtype=np.int64) + np.repeat(a - (np.cumsum(size) - size), size)
        pts_rest, q_rest = _check(pts, q[rest])
        parts.append(_fused_part(pts_rest, q_rest, _kept(m), thr, int(chunk_size)))
    return _finish(_empty_summary(poor_threshold), parts, m)
