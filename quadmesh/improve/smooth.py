"""Guarded smoothing: move nodes so the worst quads get better, never worse.

:func:`smooth` optimises the positions of the nodes around the worst quads of
a :class:`~quadmesh.mesh.QuadMesh` (the topology never changes) in two kinds
of moves, each a vectorised Gauss-Seidel sweep over colour classes of nodes
that share no quad:

* **condition-number Newton steps.**  Each free node takes a Newton step
  (exact 2 x 2 Hessian) on the sum of the corner condition numbers
  ``kappa = (|e1|^2 + |e2|^2) / (2 e1 x e2)`` of the corners that move with
  it (Knupp's condition-number objective: 1 for a square corner, a barrier at
  a flat corner; convex in the node's position), with a backtracking line
  search;
* **max-min steps** for the nodes of the worst quads: a step along the
  gradient of the soft minimum of the corner sines that move with the node,
  the step length searched from a third of the shortest incident edge down.

Every move passes the **guard**: it is kept only if the minimum scaled
Jacobian of the quads around the node does not drop (a max-min step must
raise it), no quad around it gets a shortest side below ``side_ratio`` of its
longest (or below what it had, where it has less: the corner sines do not see
a side shrinking, and without the floor max-min steps shrank sides to 0.0001
of their quad's longest) and, for a Newton step, the energy drops.  Nodes of one colour class
share no quad, so the guard sees exactly the quads each move changes.  The
scaled Jacobian is computed with the same floating-point operations as
:func:`quadmesh.quality.metrics`, so the guarantee holds bit for bit: after
smoothing the mesh minimum is at least the minimum before, and no quad that was
valid becomes inverted.

Nodes on the boundary are fixed, or with ``boundary="slide"`` (the default)
slide along the boundary where it is straight through them (both boundary
neighbours on one line, on opposite sides); they stay on that line exactly
(``x = x0 + s t`` for the original position ``x0`` and direction ``t``) and
between their neighbours (the guard).  Boundary nodes at the same place as
another node (the two faces of a crack) are fixed, so crack faces keep
matching node pairs; nodes are never merged.

Only the nodes within ``rings`` quads of the worst ``fraction`` of the quads
move, so the cost follows the bad part of the mesh, not its size.

On a small mesh (``JOINT_QUADS``) the sweeps are followed by the **joint
max-min step** of :mod:`quadmesh.improve.maxmin`, which moves the nodes near
the worst quads together where no single move can raise the minimum, under
the same guarantees, and by two more sweeps over what it moved.

Determinism: colour classes come from a fixed hash of the node numbers, all
reductions are ordered; the same mesh and options give the same bits.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import QuadmeshError
from ..mesh import QuadMesh
from ..measure.quality import DBL_MIN as _DBL_MIN, scaled_jacobian, side_ratio
from ..input.model import SmoothOptions
from .maxmin import raise_minimum

__all__ = ["SmoothOptions", "SmoothReport", "classify_boundary", "smooth"]

#: Knuth's multiplicative hash: a bijection of uint64, so priorities are unique.
_HASH = np.uint64(0x9E3779B97F4A7C15)
#: Newton line search and max-min step lengths (fractions of the shortest edge).
_ALPHAS = np.array([1.0, 0.5, 0.25])
_RHOS = np.array([0.3, 0.12, 0.05, 0.02])
#: Soft-minimum sharpness of the max-min direction.
_BETA = 40.0
#: A move shorter than this fraction of the node's shortest edge is not made.
_TINY = 1e-4
#: After the first sweep, Newton steps go only to nodes next to one that moved
#: at least this fraction of its shortest edge in the sweep before.
_QUIET = 1e-2
#: Max-min steps go to the nodes of quads within this of the current minimum ...
_BAND = 0.05
#: ... and to the nodes of the worst percent of the quads.
_BAND_QUANTILE = 0.01
#: Max-min sweeps after each Newton sweep (fewer when one changes nothing).
_MAXMIN_SWEEPS = 4
#: The joint max-min step (:mod:`quadmesh.improve.maxmin`) runs where the mesh
#: smoothed (the finest, in a multilevel smoothing) has at most this many
#: quads: an outline case at n = 2 or 4, where every quad touches a coarse
#: vertex.  On the bench domains at 100k quads it raised the minimum by 0.003
#: (to the 0.782 that seven triangles at a vertex allow) for 1.3 s of CPU.
JOINT_QUADS = 20_000
#: It moves the nodes of the quads within this of the minimum ...
JOINT_BAND = 0.1
#: ... grown by this many rings of quads while within this many nodes ...
JOINT_RINGS = 2
JOINT_NODES = 5_000
#: ... and is followed by this many sweeps over the nodes it moved and their
#: neighbours: it raises the worst corners and leaves the others as they fall.
JOINT_POLISH = 2


def requested(case_options: SmoothOptions | None, flag: bool | None) -> SmoothOptions | None:
    """The smoothing a build runs: the case's ``smooth:`` unless the command
    line's ``--smooth`` / ``--no-smooth`` (``flag`` True / False) says otherwise."""
    if flag is False:
        return None
    if flag and case_options is None:
        return SmoothOptions()
    return case_options

@dataclass(frozen=True)
class SmoothReport:
    """What :func:`smooth` did; ``as_dict()`` is JSON-ready."""

    min_before: float
    min_after: float
    mean_before: float
    mean_after: float
    region_nodes: int
    moved_nodes: int
    sweeps: int
    seconds: float
    options: SmoothOptions = field(default_factory=SmoothOptions)
    levels: tuple = ()

    def as_dict(self) -> dict:
        return {
            "scaled_jacobian_min": [self.min_before, self.min_after],
            "scaled_jacobian_mean": [self.mean_before, self.mean_after],
            "region_nodes": self.region_nodes,
            "moved_nodes": self.moved_nodes,
            "sweeps": self.sweeps,
            "levels": list(self.levels),
            "seconds": round(self.seconds, 6),
            "options": dataclasses.asdict(self.options),
        }


# --------------------------------------------------------------------------
# corner terms of one star, with the operations of quality._corner_terms


def _corner(xp, yp, x, y, xn, yn):
    """Verdict's normalised corner area at (x, y), prev -> (x, y) -> next.

    Returns ``(alpha / (|L_k| |L_{k-1}|), |L_k|, |L_{k-1}|, alpha)`` with the
    very operations of ``quality._corner_terms`` / ``quality._block``.
    """
    pex = x - xp
    pey = y - yp
    ex = xn - x
    ey = yn - y
    J = pex * ey - pey * ex
    L = np.sqrt(ex * ex + ey * ey)
    Lp = np.sqrt(pex * pex + pey * pey)
    den = L * Lp
    return J / np.where(den > 0, den, 1.0), L, Lp, J


def _condition(L, Lp, J):
    """``kappa = (|L_k|^2 + |L_{k-1}|^2) / (2 alpha)`` of corners, inf unless alpha > 0."""
    ok = J > 0
    return np.where(ok, (L * L + Lp * Lp) / (2.0 * np.where(ok, J, 1.0)), np.inf)


# --------------------------------------------------------------------------
# which nodes move, and how


def classify_boundary(points, quads, slide: bool = True):
    """How each node may move: (fixed (N,) bool, sliding nodes (S,), directions (S, 2)).

    Interior nodes move freely; boundary nodes are fixed unless ``slide`` and
    the boundary is straight through them (see the module docstring).
    """
    points = np.asarray(points, dtype=np.float64)
    quads = np.ascontiguousarray(quads)
    with np.errstate(all="ignore"):
        return _boundary(points[:, 0], points[:, 1], quads, points.shape[0], slide)


def _boundary(px, py, quads, n_nodes, slide):
    """Classify nodes: (fixed (N,) bool, sliding node ids (S,), directions (S, 2)).

    A node is on the boundary when the nodes following it in its quads are not
    the nodes preceding it (an interior node's star closes).  Equal sums of
    the node ids suffice: inside, the two multisets are equal; on the boundary
    they differ by the successor and the predecessor on the boundary.
    """
    flat = quads.ravel()
    nxt = np.roll(quads, -1, axis=1).ravel()
    prv = np.roll(quads, 1, axis=1).ravel()
    s_next = np.bincount(flat, weights=nxt, minlength=n_nodes)
    s_prev = np.bincount(flat, weights=prv, minlength=n_nodes)
    on_boundary = s_next != s_prev
    fixed = on_boundary.copy()
    empty = np.zeros(0, dtype=np.int64), np.zeros((0, 2))
    if not slide or not on_boundary.any():
        return fixed, *empty
    # successor / predecessor of each boundary node along the boundary
    at = np.flatnonzero(on_boundary[flat])
    n = np.int64(n_nodes)
    key_next = flat[at].astype(np.int64) * n + nxt[at]
    key_prev = flat[at].astype(np.int64) * n + prv[at]
    succ_key = np.setdiff1d(key_next, key_prev)
    pred_key = np.setdiff1d(key_prev, key_next)
    nodes = succ_key // n
    if not np.array_equal(nodes, pred_key // n) or np.any(np.diff(nodes) == 0):
        return fixed, *empty          # the boundary pinches: keep it all fixed
    succ, pred = succ_key % n, pred_key % n
    ux, uy = px[succ] - px[nodes], py[succ] - py[nodes]
    vx, vy = px[pred] - px[nodes], py[pred] - py[nodes]
    cross = ux * vy - uy * vx
    straight = ((np.abs(cross) <= 1e-12 * np.hypot(ux, uy) * np.hypot(vx, vy))
                & (ux * vx + uy * vy < 0))
    straight &= ~_coincident(px[nodes], py[nodes])
    s = nodes[straight]
    d = np.stack([px[succ[straight]] - px[pred[straight]],
                  py[succ[straight]] - py[pred[straight]]], axis=1)
    d /= np.linalg.norm(d, axis=1)[:, None]
    fixed[s] = False
    return fixed, s, d


def pin_curved(classified, curved):
    """``classified`` with the nodes of curved boundary sides fixed: they lie on
    their circle, and a move along a chord would leave it."""
    if curved is None or curved.size == 0:
        return classified
    fixed, slide_nodes, slide_dirs = classified
    on_curve = np.unique(curved.nodes)
    fixed = fixed.copy()
    fixed[on_curve] = True
    keep = ~np.isin(slide_nodes, on_curve)
    return fixed, slide_nodes[keep], slide_dirs[keep]


def _coincident(x, y):
    """(B,) bool: points that share their place with another (to 1e-9 of the extent)."""
    scale = max(float(np.ptp(x)), float(np.ptp(y)), np.finfo(float).tiny) * 1e-9
    out = np.zeros(x.shape[0], dtype=bool)
    for offset in (0.0, 0.5):       # two staggered grids: no pair escapes by rounding
        key = np.stack([np.floor(x / scale + offset), np.floor(y / scale + offset)], axis=1)
        _, inverse, count = np.unique(key, axis=0, return_inverse=True, return_counts=True)
        out |= count[inverse.ravel()] > 1
    return out


def _any4(flags):
    """(Q,) bool: whether any of the four entries of each row of ``flags`` is set.

    ``flags`` is a C-contiguous (Q, 4) bool array; its rows are read as one
    uint32 each, since ``any(axis=1)`` over a length-4 axis costs ~100 times
    more (numpy's per-row reduction overhead).
    """
    return flags.view(np.uint32)[:, 0] != 0


def _dilate(mask, quads, rings):
    for _ in range(rings):
        mask[quads[_any4(mask[quads])]] = True
    return mask


def _colour(quads, region, n_nodes):
    """Classes of region nodes, no two in one quad: Luby rounds of local maxima.

    A region node joins the round's class when it has the highest priority of
    the nodes still left in every quad around it.  The rounds work on the
    nodes of the quads touching the region, renumbered 0..T-1, so their cost
    follows the region, not the mesh.  Returns the classes, global node ids
    ascending.
    """
    touch = quads[_any4(region[quads])]
    mark = np.zeros(n_nodes, dtype=bool)
    mark[touch] = True
    nodes = np.flatnonzero(mark)                     # (T,)
    local = np.empty(n_nodes, dtype=np.intp)
    local[nodes] = np.arange(nodes.size)
    active = local[touch]                            # (A, 4), quads with a node left
    prio = nodes.astype(np.uint64) * _HASH           # 0 only for node 0: no tie
    left = region[nodes]
    classes = []
    while active.shape[0]:
        p = np.where(left[active], prio[active], np.uint64(0))
        top = np.maximum(np.maximum(p[:, 0], p[:, 1]), np.maximum(p[:, 2], p[:, 3]))
        beaten = np.zeros(nodes.size, dtype=bool)
        beaten[active[p < top[:, None]]] = True
        chosen = np.flatnonzero(left & ~beaten)
        classes.append(nodes[chosen])
        left[chosen] = False
        active = active[_any4(left[active])]
    return classes


class _Class:
    """One colour class: its nodes and their incidences, grouped by node.

    For incidence ``i`` of node ``node[seg[i]]`` the quad ``quad[i]`` reads
    ``node, a[i], o[i], b[i]`` counter-clockwise.
    """

    def __init__(self, nodes, quads, flat_positions, degree):
        self.nodes = nodes
        count = degree[nodes]
        self.seg = np.repeat(np.arange(nodes.size), count)
        pos = flat_positions                       # (sum count,) positions in quads.ravel()
        quad = pos >> 2
        slot = pos & 3
        flat = quads.ravel()
        self.quad = quad
        self.a = flat[(quad << 2) + ((slot + 1) & 3)]
        self.o = flat[(quad << 2) + ((slot + 2) & 3)]
        self.b = flat[(quad << 2) + ((slot + 3) & 3)]


def _classes(quads, region, n_nodes):
    classes = _colour(quads, region, n_nodes)
    flat = quads.ravel()
    at = np.flatnonzero(region[flat])
    at = at[np.argsort(flat[at], kind="stable")]   # region incidences by node
    degree = np.bincount(flat[at], minlength=n_nodes)
    first = np.zeros(n_nodes + 1, dtype=np.int64)
    np.cumsum(degree, out=first[1:])
    out = []
    for nodes in classes:                          # a few dozen classes
        count = degree[nodes]
        start = np.repeat(first[nodes] - np.concatenate([[0], np.cumsum(count)[:-1]]), count)
        out.append(_Class(nodes, quads, at[start + np.arange(count.sum())], degree))
    return out


# --------------------------------------------------------------------------
# the moves


class _State:
    """Coordinates, the scaled Jacobian of every quad and the sliding frames."""

    def __init__(self, points, quads, slide_nodes, slide_dirs, sj=None, side_floor=0.0):
        self.px = np.ascontiguousarray(points[:, 0], dtype=np.float64).copy()
        self.py = np.ascontiguousarray(points[:, 1], dtype=np.float64).copy()
        self.quads = quads
        # updated in place as nodes move: a copy of a given one
        self.sj = scaled_jacobian(points, quads) if sj is None else np.array(sj, dtype=np.float64)
        n = self.px.shape[0]
        self.tx = np.zeros(n)
        self.ty = np.zeros(n)
        self.tx[slide_nodes] = slide_dirs[:, 0]
        self.ty[slide_nodes] = slide_dirs[:, 1]
        self.sliding = np.zeros(n, dtype=bool)
        self.sliding[slide_nodes] = True
        # a sliding node is x0 + s t: it stays on its line to the last bit
        self.x0 = self.px.copy()
        self.y0 = self.py.copy()
        self.s = np.zeros(n)
        self.allow_invalid = bool((self.sj <= 0).any())
        # no move may shrink a quad's shortest side below this share of its longest
        self.side_floor = np.minimum(side_ratio(points, quads), side_floor)


class _Star:
    """The coordinates one class's moves need, gathered once per sweep."""

    def __init__(self, st: _State, cl: _Class, pick=None):
        seg, a, o, b, quad = cl.seg, cl.a, cl.o, cl.b, cl.quad
        nodes = cl.nodes
        if pick is not None:                       # a subset of the class's nodes
            keep = pick[seg]
            index = np.cumsum(pick) - 1
            seg, a, o, b, quad = index[seg[keep]], a[keep], o[keep], b[keep], quad[keep]
            nodes = nodes[pick]
        self.nodes, self.seg, self.quad, self.k = nodes, seg, quad, nodes.size
        px, py = st.px, st.py
        self.X, self.Y = px[nodes], py[nodes]
        self.ax, self.ay = px[a], py[a]
        self.ox, self.oy = px[o], py[o]
        self.bx, self.by = px[b], py[b]
        # the corner opposite the node does not move with it
        self.so, l_ob, l_ao, _ = _corner(self.ax, self.ay, self.ox, self.oy, self.bx, self.by)
        self.l_ob, self.l_ao = l_ob, l_ao
        self.side_floor = st.side_floor[quad]
        self.short = (l_ob < _DBL_MIN) | (l_ao < _DBL_MIN)
        self.m0 = self.node_min(st.sj[quad])
        self.tx, self.ty = st.tx[nodes], st.ty[nodes]
        self.sliding = st.sliding[nodes]
        self.x0, self.y0, self.s = st.x0[nodes], st.y0[nodes], st.s[nodes]
        self.invalid0 = (self.node_count(st.sj[quad] <= 0) if st.allow_invalid else None)

    def node_min(self, values):
        out = np.full(self.k, np.inf)
        np.minimum.at(out, self.seg, values)
        return out

    def node_sum(self, values):
        return np.bincount(self.seg, weights=values, minlength=self.k)

    def node_count(self, flags):
        return np.bincount(self.seg[flags], minlength=self.k)

    def trial(self, pick, nx, ny, energy=False):
        """The picked nodes moved to each of R candidate places (nx, ny) (R, K).

        Returns (incidence indices (I,), their quads' new scaled Jacobian
        (R, I), and with ``energy`` the node sums (R, K) of the moving
        corners' kappa).
        """
        if pick.all():
            ii = slice(None)
            s = self.seg
        else:
            ii = np.flatnonzero(pick[self.seg])
            s = self.seg[ii]
        x = nx[:, s]
        y = ny[:, s]
        ax, ay, ox, oy, bx, by = (v[ii] for v in (self.ax, self.ay, self.ox, self.oy,
                                                   self.bx, self.by))
        c_x, l_xa, l_bx, j_x = _corner(bx, by, x, y, ax, ay)
        c_a, l_ao, _, j_a = _corner(x, y, ax, ay, ox, oy)
        c_b, _, l_ob, j_b = _corner(ox, oy, bx, by, x, y)
        sj = np.minimum(np.minimum(c_x, c_a), np.minimum(c_b, self.so[ii]))
        short = (l_xa < _DBL_MIN) | (l_bx < _DBL_MIN) | self.short[ii]
        sj = np.where(short, 0.0, np.clip(sj, -1.0, 1.0))
        # a move that collapses a side fails every guard: the corner sines do
        # not see a side shrinking to nothing (a quad with a side 1 % of the
        # others keeps sines of 0.7), a finite element does
        l_ao, l_ob = self.l_ao[ii], self.l_ob[ii]
        shortest = np.minimum(np.minimum(l_xa, l_bx), np.minimum(l_ao, l_ob))
        longest = np.maximum(np.maximum(l_xa, l_bx), np.maximum(l_ao, l_ob))
        ratio = shortest / np.where(longest > 0, longest, 1.0)
        sj = np.where(ratio >= self.side_floor[ii], sj, -np.inf)
        if not energy:
            return ii, sj
        kappa = (_condition(l_xa, l_bx, j_x) + _condition(l_ao, l_xa, j_a)
                 + _condition(l_bx, l_ob, j_b))
        sums = np.bincount(self.bins(s, nx.shape[0]), weights=kappa.ravel(),
                           minlength=nx.size)
        return ii, sj, sums.reshape(nx.shape)

    def bins(self, seg, rows):
        """Flat (rows * I,) indices into (rows, K) of the incidences ``seg`` (I,) in every row."""
        return (np.arange(rows)[:, None] * self.k + seg).ravel()

    def guard(self, pick, ii, sj, strict):
        """(R, K): picked nodes whose move keeps (or, strict, raises) their star minimum."""
        rows = sj.shape[0]
        bins = self.bins(self.seg[ii], rows)
        m1 = np.full(rows * self.k, np.inf)
        np.minimum.at(m1, bins, sj.ravel())
        m1 = m1.reshape(rows, self.k)
        ok = pick & ((m1 > self.m0) if strict else (m1 >= self.m0))
        if self.invalid0 is not None:
            inv = np.bincount(bins[sj.ravel() <= 0], minlength=rows * self.k)
            ok &= inv.reshape(rows, self.k) <= self.invalid0
        return ok

    def target(self, dx, dy):
        """Positions (x, y) (R, K) after moving by (dx, dy) (R, K), and sliding offsets (R, K).

        A sliding node moves by the component along its line and lands exactly
        on ``x0 + s t``, the position :func:`_apply` will give it.
        """
        along = dx * self.tx + dy * self.ty
        s = self.s + along
        x = np.where(self.sliding, self.x0 + s * self.tx, self.X + dx)
        y = np.where(self.sliding, self.y0 + s * self.ty, self.Y + dy)
        return x, y, s


def _kappa(x, y, ax, ay, ox, oy, bx, by):
    """Condition numbers of the three corners moving with (x, y), summed.

    The corners are at the node (neighbours a next, b previous), at a (o
    next, the node previous) and at b (the node next, o previous).  With
    ``e1`` to the next and ``e2`` to the previous neighbour, ``A = e1 x e2``
    and ``N = |e1|^2 + |e2|^2``, ``kappa = N / (2A)``; ``A`` is linear and
    ``N`` quadratic in the node, so ``kappa`` is convex for ``A > 0`` and

        g = grad N / (2A) - N grad A / (2A^2)
        H = (hess N) / (2A) - (grad A g^T + g grad A^T) / A.

    Returns energy (K,) (inf if a corner is flat or inverted) and the gradient
    and Hessian terms gx, gy, hxx, hxy, hyy (K,).
    """
    e = [(ax - x, ay - y, bx - x, by - y),      # at the node: e1 = a - x, e2 = b - x
         (ox - ax, oy - ay, x - ax, y - ay),    # at a: e1 = o - a, e2 = x - a
         (x - bx, y - by, ox - bx, oy - by)]    # at b: e1 = x - b, e2 = o - b
    # grad N, hess N / 2 and grad A for the three corners
    grads = [(-2 * (e[0][0] + e[0][2]), -2 * (e[0][1] + e[0][3]), 2.0, ay - by, bx - ax),
             (2 * e[1][2], 2 * e[1][3], 1.0, -e[1][1], e[1][0]),
             (2 * e[2][0], 2 * e[2][1], 1.0, e[2][3], -e[2][2])]
    energy = 0.0
    bad = None
    gx = gy = hxx = hxy = hyy = 0.0
    for (e1x, e1y, e2x, e2y), (gnx, gny, hn, gax, gay) in zip(e, grads):
        area = e1x * e2y - e1y * e2x
        norm = e1x * e1x + e1y * e1y + e2x * e2x + e2y * e2y
        ok = area > 0
        bad = ~ok if bad is None else bad | ~ok
        inv = 1.0 / np.where(ok, area, 1.0)
        half = 0.5 * inv
        f = norm * half
        energy = energy + f
        cx = half * gnx - f * inv * gax
        cy = half * gny - f * inv * gay
        gx = gx + cx
        gy = gy + cy
        hxx = hxx + hn * inv - 2 * inv * gax * cx
        hyy = hyy + hn * inv - 2 * inv * gay * cy
        hxy = hxy - inv * (gay * cx + gax * cy)
    energy = np.where(bad, np.inf, energy)
    return energy, gx, gy, hxx, hxy, hyy


def _apply(st: _State, star: _Star, moved, r, x, y, s, ii, sj):
    """Make the accepted moves: node k takes candidate ``r[k]`` of (x, y, s)
    (R, K); positions, sliding offsets and the quads' scaled Jacobian (R, I)."""
    k = np.flatnonzero(moved)
    nodes = star.nodes[k]
    st.px[nodes] = x[r[k], k]
    st.py[nodes] = y[r[k], k]
    st.s[nodes] = s[r[k], k]
    seg = star.seg[ii]
    keep = np.flatnonzero(moved[seg])
    st.sj[star.quad[ii][keep]] = sj[r[seg[keep]], keep]


def _first_accepted(st: _State, star: _Star, pending, dx, dy, e0=None, rounds=(slice(None),)):
    """Try the moves (dx, dy) (R, K) of the pending nodes, the R step lengths
    longest first, and make each node's first one that passes the guard.

    Nodes of a class share no quad, so no node's move changes another's
    trial: trying lengths together and keeping the first that passes makes
    the moves of trying them in turn, in fewer array calls.  ``rounds``
    slices the lengths tried together, in turn.  With energies ``e0`` (K,)
    a move is a Newton step (guard not strict, energy must drop), else a
    max-min step (strict guard).  Returns (moved (K,) bool, index (K,) of
    the length taken).
    """
    moved = np.zeros(star.k, dtype=bool)
    r = np.zeros(star.k, dtype=np.intp)
    for rows in rounds:
        nx, ny, ns = star.target(dx[rows], dy[rows])
        if e0 is None:
            ii, sj = star.trial(pending, nx, ny)
            accept = star.guard(pending, ii, sj, strict=True)
        else:
            ii, sj, e1 = star.trial(pending, nx, ny, energy=True)
            accept = star.guard(pending, ii, sj, strict=False) & (e1 < e0)
        now = accept.any(axis=0)
        if now.any():
            first = np.argmax(accept, axis=0)
            _apply(st, star, now, first, nx, ny, ns, ii, sj)
            r[now] = first[now] + (rows.start or 0)
            moved |= now
        pending = pending & ~now
        if not pending.any():
            break
    return moved, r


def _lengths(star: _Star):
    """Shortest edge at each node, (K,)."""
    h = np.full(star.k, np.inf)
    np.minimum.at(h, star.seg, np.hypot(star.ax - star.X[star.seg], star.ay - star.Y[star.seg]))
    return h


def _newton(st: _State, cl: _Class, pick=None):
    """One guarded Newton step on kappa for the (picked) nodes of a class.

    Returns class-local masks of the nodes that moved and of those that moved
    by at least ``_QUIET`` of their shortest edge.
    """
    star = _Star(st, cl, pick)
    seg = star.seg
    energy, gx, gy, hxx, hxy, hyy = _kappa(star.X[seg], star.Y[seg], star.ax, star.ay,
                                           star.ox, star.oy, star.bx, star.by)
    e0 = star.node_sum(energy)
    gx, gy = star.node_sum(gx), star.node_sum(gy)
    hxx, hxy, hyy = star.node_sum(hxx), star.node_sum(hxy), star.node_sum(hyy)
    det = hxx * hyy - hxy * hxy
    ok = (det > 0) & np.isfinite(det) & np.isfinite(e0)
    det = np.where(ok, det, 1.0)
    dx = np.where(ok, (hxy * gy - hyy * gx) / det, 0.0)
    dy = np.where(ok, (hxy * gx - hxx * gy) / det, 0.0)
    # a sliding node: the 1-D Newton step along its line
    g_t = gx * star.tx + gy * star.ty
    h_t = hxx * star.tx ** 2 + 2 * hxy * star.tx * star.ty + hyy * star.ty ** 2
    s_t = np.where(h_t > 0, -g_t / np.where(h_t > 0, h_t, 1.0), 0.0)
    dx = np.where(star.sliding, s_t * star.tx, dx)
    dy = np.where(star.sliding, s_t * star.ty, dy)
    h = _lengths(star)
    step = np.hypot(dx, dy) / h
    pending = ok & (step > _TINY)
    if not pending.any():
        return _expand(pending, pick), _expand(pending, pick)
    # most nodes take the full step: it alone first, so the shorter ones
    # cost work only for the nodes that need them
    moved, r = _first_accepted(st, star, pending, _ALPHAS[:, None] * dx,
                               _ALPHAS[:, None] * dy, e0, (slice(0, 1), slice(1, None)))
    big = moved & (_ALPHAS[r] * step >= _QUIET)
    return _expand(moved, pick), _expand(big, pick)


def _maxmin(st: _State, cl: _Class, pick=None) -> np.ndarray:
    """One guarded step up the soft-min of the moving corner sines."""
    star = _Star(st, cl, pick)
    seg = star.seg
    x, y = star.X[seg], star.Y[seg]
    base = star.m0[seg]
    wx = np.zeros(seg.size)
    wy = np.zeros(seg.size)
    for s, gx, gy in _sine_gradients(x, y, star.ax, star.ay, star.ox, star.oy,
                                     star.bx, star.by):
        w = np.exp(-_BETA * np.maximum(s - base, 0.0))
        wx += w * gx
        wy += w * gy
    dx, dy = star.node_sum(wx), star.node_sum(wy)
    along = dx * star.tx + dy * star.ty
    dx = np.where(star.sliding, along * star.tx, dx)
    dy = np.where(star.sliding, along * star.ty, dy)
    norm = np.hypot(dx, dy)
    ok = norm > 0
    if not ok.any():
        return _expand(ok, pick)
    norm = np.where(ok, norm, 1.0)
    ux, uy = dx / norm, dy / norm
    step = _RHOS[:, None] * _lengths(star)
    moved, _ = _first_accepted(st, star, ok, step * ux, step * uy)
    return _expand(moved, pick)


def _expand(moved, pick):
    if pick is None:
        return moved
    out = np.zeros(pick.shape[0], dtype=bool)
    out[pick] = moved
    return out


def _sine_gradients(x, y, ax, ay, ox, oy, bx, by):
    """(sine, d sine/dx, d sine/dy) of the three corners moving with (x, y).

    With ``e1`` to the next and ``e2`` to the previous neighbour,
    ``s = (e1 x e2) / (|e1| |e2|)``; ``perp(w) = (-w_y, w_x)``:

    * at the node (``e1 = a - x``, ``e2 = b - x``):
      ``grad s = perp(b - a) / (|e1||e2|) + s (e1/|e1|^2 + e2/|e2|^2)``;
    * at a (``e2 = x - a``): ``grad s = perp(o - a) / (|e1||e2|) - s e2/|e2|^2``;
    * at b (``e1 = x - b``): ``grad s = -perp(o - b) / (|e1||e2|) - s e1/|e1|^2``.
    """
    out = []
    for which in range(3):
        if which == 0:
            e1x, e1y, e2x, e2y = ax - x, ay - y, bx - x, by - y
        elif which == 1:
            e1x, e1y, e2x, e2y = ox - ax, oy - ay, x - ax, y - ay
        else:
            e1x, e1y, e2x, e2y = x - bx, y - by, ox - bx, oy - by
        l1 = e1x * e1x + e1y * e1y
        l2 = e2x * e2x + e2y * e2y
        ll = np.sqrt(l1 * l2)
        good = (l1 > 0) & (l2 > 0)
        ll = np.where(good, ll, np.inf)
        l1 = np.where(good, l1, np.inf)
        l2 = np.where(good, l2, np.inf)
        s = (e1x * e2y - e1y * e2x) / ll
        if which == 0:
            gx = (ay - by) / ll + s * (e1x / l1 + e2x / l2)
            gy = (bx - ax) / ll + s * (e1y / l1 + e2y / l2)
        elif which == 1:
            gx = -e1y / ll - s * e2x / l2
            gy = e1x / ll - s * e2y / l2
        else:
            gx = e2y / ll - s * e1x / l1
            gy = -e2x / ll - s * e1y / l1
        out.append((s, gx, gy))
    return out


# --------------------------------------------------------------------------
# the driver


def smooth(mesh: QuadMesh, options: SmoothOptions | None = None, *,
           classified=None, sj=None, region_budget: float | None = None,
           joint: bool | None = None) -> tuple[QuadMesh, SmoothReport]:
    """Smoothed copy of ``mesh`` and a report (see the module docstring).

    The topology, numbering and patches are unchanged; only ``points`` differ.
    Guarantees: the minimum scaled Jacobian does not drop, no valid quad is
    inverted, boundary nodes stay on the boundary (fixed or on their straight
    line), and the result is deterministic.  ``classified`` may pass
    :func:`classify_boundary` of the mesh (with ``options.boundary``) and
    ``sj`` its :func:`~quadmesh.quality.scaled_jacobian` (M,) if they are at
    hand.  ``region_budget`` (a fraction of the nodes) bounds the region:
    the rings after the first are added only while the region stays within
    it (:func:`_region`).  ``joint`` says whether the joint max-min step runs
    (default: when the mesh has at most ``JOINT_QUADS`` quads; a multilevel
    smoothing decides by its finest mesh).
    """
    options = options or SmoothOptions()
    if mesh.higher is not None:
        raise QuadmeshError("smooth the 4-node mesh, then elevate it: smoothing moves "
                            "corners, and the mid-side nodes would stay behind")
    t0 = time.perf_counter()
    # intp indices: gathers with int32 ones cost ~3 times more
    quads = np.ascontiguousarray(mesh.quads, dtype=np.intp)
    n = mesh.n_nodes
    points = np.asarray(mesh.points, dtype=np.float64)
    with np.errstate(all="ignore"):
        if classified is None:
            classified = _boundary(points[:, 0], points[:, 1], quads, n,
                                   options.boundary == "slide")
        fixed, slide_nodes, slide_dirs = pin_curved(classified, mesh.curved)
        st = _State(points, quads, slide_nodes, slide_dirs, sj, options.side_ratio)
        sj0 = st.sj.copy()
        region, moved_any, sweeps = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool), 0
        if quads.shape[0] and options.sweeps:
            if joint is None:
                joint = quads.shape[0] <= JOINT_QUADS
            region, moved_any, sweeps = _run(st, fixed, options, region_budget, joint)
    after = replace(mesh, points=np.stack([st.px, st.py], axis=1)) if moved_any.any() else mesh
    empty = sj0.size == 0
    report = SmoothReport(
        min_before=math.nan if empty else float(sj0.min()),
        min_after=math.nan if empty else float(st.sj.min()),
        mean_before=math.nan if empty else float(sj0.mean()),
        mean_after=math.nan if empty else float(st.sj.mean()),
        region_nodes=int(region.sum()), moved_nodes=int(moved_any.sum()),
        sweeps=sweeps, seconds=time.perf_counter() - t0, options=options)
    return after, report


def _region(sj, quads, n_nodes, fraction, rings, budget=None):
    """(N,) bool: the nodes of the worst ``fraction`` of the quads by ``sj``,
    grown by ``rings`` layers of quads.

    With a ``budget`` (a fraction of the ``n_nodes``), a ring after the
    first is added only if the region stays within ``budget * n_nodes``
    nodes.  On a graded mesh the worst quads lie in many small clusters (one
    at each of its many coarse vertices), and each ring grows the region by
    the clusters' perimeter: two rings take 0.47 of the nodes of the graded
    square-hole mesh of 1M quads against 0.15 of the uniform one.
    """
    if fraction >= 1:
        worst = np.ones(quads.shape[0], dtype=bool)
    else:
        worst = sj <= np.quantile(sj, fraction)
    region = np.zeros(n_nodes, dtype=bool)
    region[quads[worst]] = True
    for ring in range(rings):
        grown = _dilate(region.copy(), quads, 1)
        if ring and budget is not None and np.count_nonzero(grown) > budget * n_nodes:
            break
        region = grown
    return region


def _run(st: _State, fixed: np.ndarray, options: SmoothOptions, budget=None, joint=False):
    """The sweeps: Newton steps over the region, then max-min steps on the
    worst; with ``joint`` then the joint max-min
    step (:func:`quadmesh.improve.maxmin.raise_minimum`) and, where it moved
    nodes, two more sweeps to even out the shapes it left behind.

    Returns (region (N,) bool, moved (N,) bool, sweeps made).
    """
    quads, n = st.quads, st.px.shape[0]
    region = _region(st.sj, quads, n, options.fraction, options.rings, budget) & ~fixed
    classes = _classes(quads, region, n)
    moved_any = np.zeros(n, dtype=bool)
    sweeps = _sweeps(st, classes, region, region, options.sweeps, moved_any)
    if joint:
        joint = raise_minimum(st.px, st.py, quads, st.sj, fixed, st.sliding, st.tx, st.ty,
                              st.s, st.x0, st.y0, st.side_floor, _joint_region(st.sj, quads, n))
        if joint.any():
            moved_any |= joint
            sweeps += _sweeps(st, classes, region, _dilate(joint, quads, 1) & region,
                              JOINT_POLISH, moved_any)
    return region, moved_any, sweeps


def _joint_region(sj, quads, n_nodes):
    """(N,) bool: the nodes the joint max-min step moves: those of the quads
    within ``JOINT_BAND`` of the minimum (at most ``JOINT_NODES / 4`` of the
    worst), grown by up to ``JOINT_RINGS`` rings while within ``JOINT_NODES``."""
    order = np.argsort(sj, kind="stable")
    count = int(np.searchsorted(sj[order], sj[order[0]] + JOINT_BAND, side="right"))
    region = np.zeros(n_nodes, dtype=bool)
    region[quads[order[:max(1, min(count, JOINT_NODES // 4))]]] = True
    for _ in range(JOINT_RINGS):
        grown = _dilate(region.copy(), quads, 1)
        if np.count_nonzero(grown) > JOINT_NODES:
            break
        region = grown
    return region


def _sweeps(st: _State, classes, region, active, count, moved_any) -> int:
    """Up to ``count`` sweeps, the first over the ``active`` nodes of
    ``region``, each later one over the nodes next to those that moved far;
    marks the nodes moved in ``moved_any`` (N,) and returns the sweeps made."""
    quads, n = st.quads, st.px.shape[0]
    sweeps = 0
    for _ in range(count):
        sweeps += 1
        last = sweeps == count
        moved = False
        busy = np.zeros(n, dtype=bool)
        for cl in classes:
            pick = active[cl.nodes]
            if not pick.any():
                continue
            m, big = _newton(st, cl, None if pick.all() else pick)
            moved_any[cl.nodes[m]] = True
            busy[cl.nodes[big]] = True
            moved |= bool(m.any())
        if not last:                # the next Newton sweep's nodes
            active = _dilate(busy, quads, 1) & region
        worst_percent = float(np.quantile(st.sj, _BAND_QUANTILE))
        for _ in range(_MAXMIN_SWEEPS):
            band = np.zeros(n, dtype=bool)
            band[quads[st.sj < max(st.sj.min() + _BAND, worst_percent)]] = True
            improved = False
            for cl in classes:
                pick = band[cl.nodes]
                if pick.any():
                    m = _maxmin(st, cl, pick)
                    moved_any[cl.nodes[m]] = True
                    improved |= bool(m.any())
            moved |= improved
            if not improved:
                break
        if not moved:
            break
    return sweeps
