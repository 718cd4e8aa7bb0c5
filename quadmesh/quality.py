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
    "summary",
]

#: ``VERDICT_DBL_MIN`` of ``verdict.h``: lengths / areas below it are degenerate.
DBL_MIN = 1.0e-30
#: ``VERDICT_DBL_MAX`` of ``verdict.h``: the clamp and the "infinitely bad" value.
DBL_MAX = 1.0e30

#: Default number of elements processed at once.  The temporaries take about
#: 60 float64 values (~480 bytes) per element, ~4 MB for 2**13 elements;
#: small chunks stay in cache and are faster than large ones (measured:
#: 10M quads take 3.4 s with 2**15, 3.8 s with 2**16, 5.8 s with 2**20; on a
#: 2 MB-L2 machine 110k quads take 19 ms with 2**13, 39 ms with 2**16 for
#: :func:`metrics` and 13 ms against 27 ms for :func:`scaled_jacobian`; below
#: 2**12 the per-chunk calls start to cost more than the cache saves).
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
        temporaries take about 480 bytes per element of a chunk.  The result
        does not depend on ``chunk_size``.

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
    px = np.ascontiguousarray(pts[:, 0])
    py = np.ascontiguousarray(pts[:, 1])
    out = {name: np.empty(m, dtype=np.float64) for name in METRIC_NAMES}
    with np.errstate(all="ignore"):
        for s in range(0, m, int(chunk_size)):
            qt = q[s : s + int(chunk_size)].T  # (4, c): one row per corner
            res = _block(px[qt], py[qt])
            for name in METRIC_NAMES:
                out[name][s : s + qt.shape[1]] = res[name]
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
