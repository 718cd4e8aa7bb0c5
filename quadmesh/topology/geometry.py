"""Small geometric helpers of the coarse topology (areas, scales, side geometry)."""

from __future__ import annotations

import numpy as np

#: Derived cut vertices agree when closer than this fraction of the domain size;
#: boundary points closer than this to each other or to an edge touch it.
COINCIDENT = 1e-9


def _index_dtype(count: int) -> type:
    """int32 for indices below ``count`` when they fit, else int64.

    Halves the (P, 4) and (E, 2) index tables of millions of patches, which
    set the memory peak next to the mesh itself.
    """
    return np.int32 if count < 2**31 else np.int64


def _polygon_areas(xy: np.ndarray) -> np.ndarray:
    """Signed shoelace areas of polygons given as (P, K, 2) coordinates."""
    x, y = xy[..., 0], xy[..., 1]
    return 0.5 * (x * np.roll(y, -1, axis=-1) - np.roll(x, -1, axis=-1) * y).sum(axis=-1)


class _Geometry:
    """The corner coordinates of all patches, one (P,) float64 array per corner and axis.

    Columns, not a (P, 4, 2) gather: numpy's loops along an axis of length 2
    or 4 crawl, and every check reads whole columns.  Sides (``side(k)``:
    from corner k to corner k + 1) are made once, when first asked for.
    """

    def __init__(self, xy: np.ndarray, corners: np.ndarray) -> None:
        x, y = np.ascontiguousarray(xy[:, 0]), np.ascontiguousarray(xy[:, 1])
        self.triangle = corners[:, 2] == corners[:, 3]
        self.all_triangles = bool(self.triangle.all())
        # a triangle's N3 is its N4: only triangles, and the column is shared
        used = 3 if self.all_triangles else 4
        self.x, self.y = [], []
        for k in range(used):
            # one intp copy of the (strided, int32) column serves both gathers
            index = corners[:, k].astype(np.intp)
            self.x.append(x.take(index))
            self.y.append(y.take(index))
        del index
        if self.all_triangles:
            self.x.append(self.x[2])
            self.y.append(self.y[2])
        # no product of two coordinates overflows (nor is nan)
        self.moderate = bool(np.abs(xy).max() < 1e150) if xy.size else True
        self._sides: dict[int, tuple[np.ndarray, np.ndarray]] = {}

    def areas(self) -> np.ndarray:
        """Signed areas (P,), the same sums in the same order as :func:`_polygon_areas`.

        For triangles the N4 -> N3 term is x2 y2 - x2 y2 = +0 exactly (unless
        the products overflow), which adding leaves the sum as it is (but for
        the sign of a zero sum, which no test below can see): it is skipped.
        """
        x, y = self.x, self.y
        total = x[0] * y[1] - x[1] * y[0]
        skip = self.all_triangles and self.moderate
        for k in ((1, 3) if skip else (1, 2, 3)):
            j = (k + 1) % 4
            total += x[k] * y[j] - x[j] * y[k]
        total *= 0.5
        return total

    def turn(self, which: np.ndarray) -> None:
        """Reverse patches ``which`` (P,) bool as N1 N2 N4 N3 -> N2 N1 N3 N4 does."""
        for c in (self.x, self.y):
            for i, j in ((0, 1), (2, 3)):
                c[i], c[j] = np.where(which, c[j], c[i]), np.where(which, c[i], c[j])
        self._sides.clear()

    def corner_xy(self, rows: np.ndarray) -> np.ndarray:
        """Corners of patches ``rows`` as (R, 4, 2)."""
        return np.stack([np.stack([self.x[k][rows], self.y[k][rows]], axis=1)
                         for k in range(4)], axis=1)

    def side(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """(dx, dy) of side k of every patch, as ``xy[next corner] - xy[corner]``."""
        if k not in self._sides:
            j = (k + 1) % 4
            self._sides[k] = (self.x[j] - self.x[k], self.y[j] - self.y[k])
        return self._sides[k]

    def release_sides(self) -> None:
        """Drop the sides made so far (up to 8 (P,) float64 arrays)."""
        self._sides.clear()

    def release(self) -> None:
        """Drop the coordinates and sides (a few hundred MB for millions of patches)."""
        self.x, self.y = [], []
        self._sides.clear()

    def boxes(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounding boxes (lo, hi), (P, 2) each."""
        n = self.x[0].size
        lo, hi = np.empty((n, 2)), np.empty((n, 2))
        # a triangle's N3 repeats its N4
        used = 3 if self.all_triangles else 4
        for axis, c in enumerate((self.x, self.y)):
            np.minimum(c[0], c[1], out=lo[:, axis])
            np.maximum(c[0], c[1], out=hi[:, axis])
            for k in range(2, used):
                np.minimum(lo[:, axis], c[k], out=lo[:, axis])
                np.maximum(hi[:, axis], c[k], out=hi[:, axis])
        return lo, hi

    def first_short_side(self, corners: np.ndarray, tol: float,
                         rows: np.ndarray | None = None):
        """``(p, k, length)`` of the first side, row by row, at most ``tol`` long, or None.

        A triangle's collapsed top side (N4 = N3, the same id) has length 0 by
        design and is skipped.  Lengths are np.hypot's; a side with a
        coordinate difference over 2 tol is longer than tol whatever the
        rounding, and needs none.  ``rows`` (increasing), when given, are
        the only patches that may have a short side.
        """
        found = []
        for k in range(4):
            if k == 2 and self.all_triangles:
                continue
            if rows is None:
                dx, dy = self.side(k)
            else:
                j = (k + 1) % 4
                dx = self.x[j][rows] - self.x[k][rows]
                dy = self.y[j][rows] - self.y[k][rows]
            maybe = np.flatnonzero(~(np.maximum(np.abs(dx), np.abs(dy)) > 2 * tol))
            at = maybe if rows is None else rows[maybe]
            keep = corners[at, (k + 1) % 4] != corners[at, k]
            maybe, at = maybe[keep], at[keep]
            length = np.hypot(dx[maybe], dy[maybe])
            short = np.flatnonzero(length <= tol)
            if short.size:
                found.append((int(at[short[0]]), k, float(length[short[0]])))
        return min(found) if found else None


def bounding_box(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The corners ``(lo, hi)``, each (2,) float64, of (N, 2) C-contiguous
    points, N > 0: ``xy.min(axis=0), xy.max(axis=0)``, the same values.

    A reduction over an axis of length 2 crawls and a strided column is
    read twice: rows of 512 points reduce along axis 0 in one contiguous
    pass for the minima and one for the maxima, then 512 candidates per
    coordinate.
    """
    k = 512
    body = xy[:xy.shape[0] // k * k].reshape(-1, 2 * k)
    lo, hi = xy[body.size // 2:], xy[body.size // 2:]
    if body.size:
        lo = np.concatenate([np.minimum.reduce(body, axis=0).reshape(k, 2), lo])
        hi = np.concatenate([np.maximum.reduce(body, axis=0).reshape(k, 2), hi])
    return lo.min(axis=0), hi.max(axis=0)


def _extents(xy: np.ndarray) -> tuple[float, float]:
    """``(np.ptp(x), np.ptp(y))`` of (N, 2) points, N > 0."""
    lo, hi = bounding_box(xy)
    return float(hi[0] - lo[0]), float(hi[1] - lo[1])


def _domain_size(xy: np.ndarray) -> float:
    return max(_extents(xy)) if xy.shape[0] else 0.0


def _fmt_xy(p) -> str:
    return f"({p[0]:.6g}, {p[1]:.6g})"
