"""Random valid outline cases: star polygons with circular and polygonal holes.

The five bench domains are samples; a quality or robustness claim must also
hold on random inputs of the same kind.  :func:`star_outline` draws one
outline case (the ``domain`` and ``size`` of a case, as plain data) from a
``numpy.random.Generator``, so the same seed gives the same case on any
machine (the draws are a handful of uniform numbers; the coordinates are
rounded to 12 significant digits, far above the validator's tolerances).

Two families, one function:

- ``kind="quality"``: every corner of the domain is at least ``min_corner``
  degrees (outer corners, and the domain's angle at hole corners), holes are
  kept apart from each other and from the outer loop by at least the hole's
  own radius, and the size is 1-8 % of the outline's extent but resolves
  the features: at most half the smallest hole's radius and a third of the
  shortest outer edge.  No corner forces a bad quad, so the mesher should
  reach a high minimum scaled Jacobian on every one (``tests/test_outline_random.py``,
  ``bench/bench_random_outlines.py``).
- ``kind="hard"``: the outlines that once made the coarse triangulator run
  away: sharp corners (down to 2 degrees), sliver triangle holes, boundary
  edges far shorter than the size, holes far smaller than the size, and
  narrow gaps.  The mesher must mesh each, or refuse it with a located error
  (exit 2), in bounded time and memory.

:func:`sharpest_corner` gives the smallest angle (degrees) of a drawn
domain, the bound ``sin(angle)`` a quad in that corner cannot beat.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["star_outline", "sharpest_corner", "corner_angles"]


def _round(x: float) -> float:
    return float(f"{x:.12g}")


def _polygon_angles(p: np.ndarray) -> np.ndarray:
    """Interior angles (K,) in degrees of the counter-clockwise polygon ``p`` (K, 2)."""
    u = np.roll(p, -1, axis=0) - p
    w = np.roll(p, 1, axis=0) - p
    a = np.arctan2(w[:, 1], w[:, 0]) - np.arctan2(u[:, 1], u[:, 0])
    return np.degrees(np.mod(a, 2 * np.pi))


def _star(rng, n: int, r_lo: float, gap_lo: float) -> np.ndarray:
    """A star-shaped polygon (n, 2) about the origin, counter-clockwise, radii
    in [r_lo, 1], angular gaps below half a turn."""
    gaps = rng.uniform(gap_lo, 1.0, n)
    ang = np.cumsum(gaps) / gaps.sum() * 2 * math.pi + rng.uniform(0, 2 * math.pi)
    r = rng.uniform(r_lo, 1.0, n)
    return np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1)


def _segment_distance(x: np.ndarray, p: np.ndarray) -> float:
    """Distance from point ``x`` (2,) to the closed polygon ``p`` (K, 2)."""
    a, b = p, np.roll(p, -1, axis=0)
    ab = b - a
    t = np.clip(((x - a) * ab).sum(1) / np.maximum((ab * ab).sum(1), 1e-300), 0, 1)
    return float(np.hypot(*(a + t[:, None] * ab - x).T).min())


def _inside(x: np.ndarray, p: np.ndarray) -> bool:
    a, b = p, np.roll(p, -1, axis=0)
    straddle = (a[:, 1] > x[1]) != (b[:, 1] > x[1])
    t = (x[1] - a[:, 1]) / np.where(straddle, b[:, 1] - a[:, 1], 1.0)
    return bool(((a[:, 0] + t * (b[:, 0] - a[:, 0]) > x[0]) & straddle).sum() % 2)


def _outer(rng, min_corner: float, kind: str) -> np.ndarray:
    """The outer polygon (K, 2), counter-clockwise, every corner >= min_corner."""
    for _ in range(1000):
        n = int(rng.integers(4 if kind == "quality" else 3, 13))
        p = _star(rng, n, 0.55 if kind == "quality" else 0.3, 0.35)
        if _polygon_angles(p).min() >= min_corner:
            return p
    # (not reached in practice: a regular polygon always qualifies)
    n = 8
    a = 2 * math.pi * np.arange(n) / n
    return np.stack([np.cos(a), np.sin(a)], axis=1)


def _hole_polygon(rng, min_corner: float, kind: str) -> np.ndarray:
    """A unit-size polygonal hole (m, 2) about the origin, counter-clockwise.

    The domain's angle at a hole corner is 360 degrees less the hole's
    interior angle there, so a hole's corners may be reflex up to
    ``360 - min_corner``."""
    if kind == "hard" and rng.random() < 0.5:
        # a sliver triangle: one angle of 1-12 degrees
        small = math.radians(rng.uniform(1.0, 12.0))
        other = rng.uniform(0.2, 0.8) * (math.pi - small)
        # triangle with angles small (at origin), other, pi - small - other
        third = math.pi - small - other
        b = math.sin(third) / math.sin(other)        # side lengths by the sine rule
        p = np.array([[0.0, 0.0], [1.0, 0.0], [b * math.cos(small), b * math.sin(small)]])
        p -= p.mean(axis=0)
        p /= np.hypot(*p.T).max()
        rot = rng.uniform(0, 2 * math.pi)
        c, s = math.cos(rot), math.sin(rot)
        return p @ np.array([[c, s], [-s, c]])
    for _ in range(1000):
        m = int(rng.integers(3, 8))
        p = _star(rng, m, 0.5, 0.5)
        if (360.0 - _polygon_angles(p)).min() >= min_corner:
            return p
    a = 2 * math.pi * np.arange(4) / 4
    return np.stack([np.cos(a), np.sin(a)], axis=1)


def star_outline(rng: np.random.Generator, *, kind: str = "quality",
                 min_corner: float = 60.0, max_holes: int = 3) -> dict:
    """One random outline case as plain data: ``{"domain": ..., "size": ...}``.

    ``kind`` is ``"quality"`` or ``"hard"`` (see the module doc);
    ``min_corner`` (degrees) bounds every corner of a ``"quality"`` outline.
    """
    if kind not in ("quality", "hard"):
        raise ValueError(f"kind must be 'quality' or 'hard', got {kind!r}")
    corner = min_corner if kind == "quality" else 2.0
    outer = _outer(rng, corner, kind)
    extent = float(np.ptp(outer, axis=0).max())
    size = extent * float(np.exp(rng.uniform(math.log(0.01), math.log(0.08))))
    if kind == "hard" and rng.random() < 0.3:
        # a boundary edge far shorter than the size: a vertex split in two
        i = int(rng.integers(outer.shape[0]))
        j = (i + 1) % outer.shape[0]
        short = size * float(np.exp(rng.uniform(math.log(1e-3), math.log(0.3))))
        d = outer[j] - outer[i]
        step = d / np.hypot(*d) * min(short, 0.3 * np.hypot(*d))
        outer = np.insert(outer, j, outer[i] + step, axis=0)
    if kind == "hard" and rng.random() < 0.4:
        # a spike out of an edge or a notch into the domain: a corner of 1-30
        # degrees (the domain's angle at a spike's tip, 360 less at a notch's)
        i = int(rng.integers(outer.shape[0]))
        j = (i + 1) % outer.shape[0]
        d = outer[j] - outer[i]
        length = float(np.hypot(*d))
        tip = math.radians(rng.uniform(1.0, 30.0))
        height = rng.uniform(0.05, 0.3) * extent
        width = min(2 * height * math.tan(tip / 2), 0.5 * length)
        height = 0.5 * width / math.tan(tip / 2)
        mid = outer[i] + d * rng.uniform(0.3, 0.7)
        normal = np.array([d[1], -d[0]]) / length              # outwards
        sign = 1.0 if rng.random() < 0.5 else -0.3
        u = d / length
        spike = [mid - 0.5 * width * u, mid + sign * height * normal, mid + 0.5 * width * u]
        outer = np.insert(outer, j, spike, axis=0)
    holes, placed = [], []              # placed: (centre, radius, polygon or None)
    k = int(rng.integers(0, max_holes + 1))
    for _ in range(k):
        for _attempt in range(50):
            centre = rng.uniform(outer.min(axis=0), outer.max(axis=0))
            if kind == "hard" and rng.random() < 0.3:
                r = size * float(np.exp(rng.uniform(math.log(0.01), math.log(1.0))))
            else:
                r = extent * rng.uniform(0.04, 0.15)
            # clearance to the outer loop and the other holes, in hole radii
            gap = rng.uniform(1.0, 2.0) if kind == "quality" else rng.uniform(0.05, 1.5)
            if not _inside(centre, outer) or _segment_distance(centre, outer) < r * (1 + gap):
                continue
            if any(np.hypot(*(centre - c)) < (r + rc) * (1 + gap) for c, rc, _ in placed):
                continue
            break
        else:
            continue
        if rng.random() < 0.5 and not (kind == "hard" and rng.random() < 0.5):
            holes.append({"circle": {"center": [_round(centre[0]), _round(centre[1])],
                                     "radius": _round(r)}})
            placed.append((centre, r, None))
        else:
            p = centre + r * _hole_polygon(rng, corner, kind)
            holes.append([[_round(x), _round(y)] for x, y in p])
            placed.append((centre, r, p))
    if kind == "quality":
        # a size that resolves the features: a dozen elements round the
        # smallest hole, three along the shortest outer edge
        edges = np.hypot(*(np.roll(outer, -1, axis=0) - outer).T)
        size = min([size, float(edges.min()) / 3] + [0.5 * r for _, r, _ in placed])
    domain = {"outer": [[_round(x), _round(y)] for x, y in outer]}
    if holes:
        domain["holes"] = holes
    return {"domain": domain, "size": _round(size)}


def corner_angles(data: dict) -> np.ndarray:
    """The domain's angles (degrees) at every polygon corner of a drawn case
    (outer corners, and 360 less the hole's angle at hole corners); circles
    have none."""
    dom = data["domain"]
    out = [_polygon_angles(np.array(dom["outer"], dtype=np.float64))]
    for h in dom.get("holes", []):
        if isinstance(h, list):
            p = np.array(h, dtype=np.float64)
            area = 0.5 * (p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1]).sum()
            if area < 0:
                p = p[::-1]
            out.append(360.0 - _polygon_angles(p))
    return np.concatenate(out)


def sharpest_corner(data: dict) -> float:
    """The smallest corner angle (degrees) of a drawn case's domain."""
    return float(corner_angles(data).min())
