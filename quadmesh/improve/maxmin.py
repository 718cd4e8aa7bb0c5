"""The worst corners raised together: a joint max-min step after the sweeps.

The sweeps of :mod:`quadmesh.improve.smooth` move one node at a time, each
move guarded by its own star.  They stop where raising the worst corner
needs a chain of nodes to move at once: around a reflex boundary corner
whose five quads share 265 degrees as 43, 43, 48, 68 and 63, the two worst
can only rise if the edges between the others turn too, and turning one of
those alone raises nothing its own star contains.  The minimum is then a
local optimum of node-by-node moves, not of the mesh.

:func:`raise_minimum` moves all nodes near the worst quads together, by
sequential linear programming on the max-min problem

    maximise t  subject to  s_c(x + d) >= t  for the corners c near the minimum,
                            L_i(x + d) >= f_q L_j(x + d)  for the sides i, j of quad q near its floor,
                            |d_k| <= r h_k,

each round linearising the corner sines ``s_c`` and side lengths ``L`` at the
current positions (HiGHS through :func:`scipy.optimize.linprog`), in a trust
region of ``r`` times the mean length ``h_k`` of each node's sides that grows when the
step gains what the linearisation promised and shrinks when it does not.
Nodes on a straight stretch of the boundary move along it (one variable),
fixed nodes not at all.  A step is kept only if the minimum scaled Jacobian
of the quads it changes rises, no quad inverts and no quad's side ratio
falls below its floor ``f_q``; so the step keeps every promise of
:func:`~quadmesh.improve.smooth.smooth`.
"""

from __future__ import annotations

import numpy as np

from ..measure.quality import scaled_jacobian, side_ratio

__all__ = ["raise_minimum"]

#: Linear programs solved at most.
ROUNDS = 40
#: Corners within this of the minimum enter the linear program.
WINDOW = 0.05
#: Side pairs whose ratio is within this of the quad's floor enter it too.
SIDE_WINDOW = 0.1
#: Trust region: first, largest and smallest radius (fractions of the mean
#: length of each node's sides).
TRUST = 0.05
MAX_TRUST = 0.2
MIN_TRUST = 1e-4
#: A round that promises less than this rise of the minimum corner sine ends
#: the step (on ten quality outlines the same minima as 1e-9, 11 % less CPU).
MIN_GAIN = 1e-3


def raise_minimum(px: np.ndarray, py: np.ndarray, quads: np.ndarray, sj: np.ndarray,
                  fixed: np.ndarray, sliding: np.ndarray, tx: np.ndarray,
                  ty: np.ndarray, s: np.ndarray, x0: np.ndarray, y0: np.ndarray,
                  side_floor: np.ndarray, region: np.ndarray) -> np.ndarray:
    """Raise the mesh minimum by moving the nodes near the worst quads together.

    px, py : (N,) float64 node coordinates, changed in place; quads : (M, 4)
    intp counter-clockwise; sj : (M,) float64 their scaled Jacobian, updated in
    place; fixed : (N,) bool, nodes that never move; sliding : (N,) bool,
    nodes that move along ``(tx, ty)`` (N,) only, at ``(x0 + s tx, y0 + s ty)``
    with the offsets ``s`` (N,) updated in place; side_floor : (M,) float64,
    the smallest side ratio (shortest over longest side) each quad may take;
    region : (N,) bool, the nodes that may move (less the fixed ones).

    Returns the (N,) bool mask of the nodes moved.
    """
    n = px.shape[0]
    moved = np.zeros(n, dtype=bool)
    if quads.shape[0] == 0:
        return moved
    movable = region & ~fixed
    if not movable.any():
        return moved
    problem = _Problem(px, py, quads, movable, sliding, tx, ty, s, x0, y0, side_floor)
    found = problem.solve(sj[problem.touched])
    if found is None:
        return moved
    x, y, offset, after = found
    nodes = problem.nodes
    change = np.flatnonzero(problem.move & ((x != problem.X0) | (y != problem.Y0)))
    px[nodes[change]] = x[change]
    py[nodes[change]] = y[change]
    s[nodes[problem.slide_at]] = offset
    sj[problem.touched] = after
    moved[nodes[change]] = True
    return moved


class _Problem:
    """The nodes that move, the quads they touch (renumbered locally) and the
    variables: two per free node, one per sliding node, in units of the mean
    length of the node's sides."""

    def __init__(self, px, py, quads, movable, sliding, tx, ty, s, x0, y0, side_floor):
        self.touched = np.flatnonzero(movable[quads].any(axis=1))
        nodes, inverse = np.unique(quads[self.touched], return_inverse=True)
        self.nodes = nodes
        self.quads = inverse.reshape(-1, 4)
        self.floor = side_floor[self.touched]
        self.move = movable[nodes]
        slide = self.move & sliding[nodes]
        self.free_at = np.flatnonzero(self.move & ~slide)
        self.slide_at = np.flatnonzero(slide)
        self.X0, self.Y0 = px[nodes], py[nodes]
        self.T = np.stack([tx[nodes], ty[nodes]], axis=1)
        self.S0 = s[nodes]
        self.base_x, self.base_y = x0[nodes], y0[nodes]
        self.h = _mean_sides(self.X0, self.Y0, self.quads, nodes.size)
        # each variable's unit of move: x then y of the free nodes, the
        # sliding nodes' offsets
        f, sl = self.free_at, self.slide_at
        self.n_var = 2 * f.size + sl.size
        self.var_x = np.concatenate([self.h[f], np.zeros(f.size), self.h[sl] * self.T[sl, 0]])
        self.var_y = np.concatenate([np.zeros(f.size), self.h[f], self.h[sl] * self.T[sl, 1]])
        # the variables of each local node, padded with -1: (nodes, 2)
        self.node_vars = np.full((nodes.size, 2), -1, dtype=np.int64)
        self.node_vars[f, 0] = np.arange(f.size)
        self.node_vars[f, 1] = f.size + np.arange(f.size)
        self.node_vars[sl, 0] = 2 * f.size + np.arange(sl.size)

    def place(self, z):
        """Positions (x, y) (nodes,) and sliding offsets for variables ``z``."""
        f, sl, nf = self.free_at, self.slide_at, self.free_at.size
        x, y = self.X0.copy(), self.Y0.copy()
        x[f] += self.h[f] * z[:nf]
        y[f] += self.h[f] * z[nf:2 * nf]
        offset = self.S0[sl] + self.h[sl] * z[2 * nf:]
        x[sl] = self.base_x[sl] + offset * self.T[sl, 0]
        y[sl] = self.base_y[sl] + offset * self.T[sl, 1]
        return x, y, offset

    def rows(self, node, dx, dy):
        """Sparse rows of d(value)/d(variables) for values whose gradient is
        (dx, dy) (R, P) at local nodes ``node`` (R, P): (row, column, coefficient)."""
        r = np.broadcast_to(np.arange(node.shape[0])[:, None], node.shape)
        out_r, out_c, out_v = [], [], []
        for slot in (0, 1):
            var = self.node_vars[node, slot]
            keep = var >= 0
            v = var[keep]
            out_r.append(r[keep])
            out_c.append(v)
            out_v.append(dx[keep] * self.var_x[v] + dy[keep] * self.var_y[v])
        return np.concatenate(out_r), np.concatenate(out_c), np.concatenate(out_v)

    def solve(self, before):
        """Sequential linear programming (module docstring); the best
        positions found ``(x, y, offsets, scaled Jacobian of the touched
        quads)`` or None."""
        from scipy.optimize import linprog
        from scipy.sparse import csr_matrix

        n_var = self.n_var
        if n_var == 0:
            return None
        z = np.zeros(n_var)
        x, y, offset = self.place(z)
        current = float(before.min())
        radius = TRUST
        best = None
        for _ in range(ROUNDS):
            sine, node, gx, gy = _corner_sines(x, y, self.quads)
            act = np.flatnonzero(sine <= sine.min() + WINDOW)
            r1, c1, v1 = self.rows(node[act], gx[act], gy[act])
            # max t:  t - grad s . d <= s   (corners)
            #         f grad L_j . d - grad L_i . d <= L_i - f L_j   (sides)
            # how far each node can move in this round: a free node's box
            # diagonal, a sliding node its one coordinate, a fixed one not at all
            reach = np.zeros(self.nodes.size)
            reach[self.free_at] = np.sqrt(2.0) * radius * self.h[self.free_at]
            reach[self.slide_at] = radius * self.h[self.slide_at]
            pair, rhs, node2, gx2, gy2 = _side_rows(x, y, self.quads, self.floor, SIDE_WINDOW,
                                                    reach)
            r2, c2, v2 = self.rows(node2, gx2, gy2)
            m1, m2 = act.size, pair
            # only the variables some row reads enter the program (the rest
            # of the region would be free boxed columns: work for nothing)
            used, local = np.unique(np.concatenate([c1, c2]), return_inverse=True)
            k = used.size
            rows = np.concatenate([r1, m1 + r2, np.arange(m1)])
            cols = np.concatenate([local, np.full(m1, k)])
            vals = np.concatenate([-v1, v2, np.ones(m1)])
            A = csr_matrix((vals, (rows, cols)), shape=(m1 + m2, k + 1))
            b = np.concatenate([sine[act], rhs])
            c = np.zeros(k + 1)
            c[-1] = -1.0
            bounds = np.zeros((k + 1, 2))
            bounds[:k, 0], bounds[:k, 1] = -radius, radius
            bounds[-1] = (-1.0, 1.0)
            if not (np.isfinite(b).all() and np.isfinite(vals).all()):
                break                           # (coordinates near overflow)
            with np.errstate(all="ignore"):
                result = linprog(c, A_ub=A, b_ub=b, bounds=bounds, method="highs")
            if result.status == 2:              # the side floors' margins: a shorter step
                radius *= 0.5
                if radius < MIN_TRUST:
                    break
                continue
            if result.status != 0:
                break
            predicted = result.x[-1] - sine.min()
            if not predicted > MIN_GAIN:
                break
            trial = z.copy()
            trial[used] += result.x[:k]
            tx_, ty_, t_off = self.place(trial)
            xy = np.stack([tx_, ty_], axis=1)
            after = scaled_jacobian(xy, self.quads)
            gain = float(after.min()) - current
            keeps = (gain > 0.25 * predicted and _valid(before, after)
                     and bool((side_ratio(xy, self.quads) >= self.floor).all()))
            if keeps:
                z, x, y, offset, current = trial, tx_, ty_, t_off, float(after.min())
                best = (x, y, offset, after)
                if gain > 0.75 * predicted:
                    radius = min(2 * radius, MAX_TRUST)
            else:
                radius *= 0.5
                if radius < MIN_TRUST:
                    break
        return best


def _valid(before: np.ndarray, after: np.ndarray) -> bool:
    """Whether ``after`` inverts no quad that ``before`` has valid."""
    return bool(np.count_nonzero(after <= 0) <= np.count_nonzero(before <= 0)
                and not ((after <= 0) & (before > 0)).any())


def _mean_sides(x, y, quads, n):
    """(n,) float64: the mean length of each node's quad sides (1 where it has none)."""
    a = quads.ravel()
    b = np.roll(quads, -1, axis=1).ravel()
    length = np.hypot(x[b] - x[a], y[b] - y[a])
    total = np.bincount(a, weights=length, minlength=n) + np.bincount(b, weights=length, minlength=n)
    count = np.bincount(a, minlength=n) + np.bincount(b, minlength=n)
    h = total / np.maximum(count, 1)
    return np.where(h > 0, h, 1.0)


def _corner_sines(x, y, quads):
    """Every corner's sine and its gradient with respect to its three nodes.

    At node ``i`` with ``e1`` to the next and ``e2`` to the previous node,
    ``s = (e1 x e2) / (|e1| |e2|)``,
    ``ds/de1 = (e2_y, -e2_x) / (|e1||e2|) - s e1 / |e1|^2``,
    ``ds/de2 = (-e1_y, e1_x) / (|e1||e2|) - s e2 / |e2|^2``, and the node
    itself takes minus their sum.  Returns sines (4M,) and, for the corner's
    node, next and previous node, nodes (4M, 3) with d/dx and d/dy (4M, 3).
    """
    i = quads.ravel()
    j = np.roll(quads, -1, axis=1).ravel()
    p = np.roll(quads, 1, axis=1).ravel()
    e1x, e1y = x[j] - x[i], y[j] - y[i]
    e2x, e2y = x[p] - x[i], y[p] - y[i]
    l1 = e1x * e1x + e1y * e1y
    l2 = e2x * e2x + e2y * e2y
    good = (l1 > 0) & (l2 > 0)
    l1 = np.where(good, l1, 1.0)
    l2 = np.where(good, l2, 1.0)
    ll = np.sqrt(l1 * l2)
    sine = np.where(good, (e1x * e2y - e1y * e2x) / ll, -1.0)
    d1x = e2y / ll - sine * e1x / l1
    d1y = -e2x / ll - sine * e1y / l1
    d2x = -e1y / ll - sine * e2x / l2
    d2y = e1x / ll - sine * e2y / l2
    node = np.stack([i, j, p], axis=1)
    gx = np.stack([-(d1x + d2x), d1x, d2x], axis=1)
    gy = np.stack([-(d1y + d2y), d1y, d2y], axis=1)
    return sine, node, gx, gy


def _side_rows(x, y, quads, floor, window, reach):
    """Linearised side-floor constraints ``L_i >= f L_j`` of the side pairs
    within ``window`` of their quad's floor ``f`` (M,).

    A side's length is convex in its ends, so the linearisation of ``L_i``
    never overstates it, but that of ``f L_j`` may understate it: by at most
    ``f w^2 / (2 L_j)`` when its ends move by ``w`` relative to each other
    (``|e + d| <= L + u.d + |d|^2 / (2 L)``).
    ``reach`` (nodes,) bounds how far each node may move; the right-hand side
    keeps that margin, so a step the linear program allows keeps the floor.

    Returns (rows K, right-hand sides (K,), nodes (K, 4) and the gradient of
    ``f L_j - L_i`` at them, d/dx and d/dy (K, 4)).
    """
    a = quads
    b = np.roll(quads, -1, axis=1)
    ex, ey = x[b] - x[a], y[b] - y[a]
    length = np.hypot(ex, ey)                                    # (M, 4)
    safe = np.where(length > 0, length, 1.0)
    ux, uy = ex / safe, ey / safe
    i, j = np.meshgrid(np.arange(4), np.arange(4), indexing="ij")
    off = i != j
    i, j = i[off], j[off]                                        # 12 ordered pairs
    li, lj = length[:, i], length[:, j]                          # (M, 12)
    near = li < (floor[:, None] + window) * lj
    q, k = np.nonzero(near)
    si, sj_ = i[k], j[k]
    f = floor[q]
    w = reach[a[q, sj_]] + reach[b[q, sj_]]
    rhs = length[q, si] - f * length[q, sj_] - f * w * w / (2.0 * safe[q, sj_])
    # d L / d(end) = u, d L / d(start) = -u
    node = np.stack([a[q, sj_], b[q, sj_], a[q, si], b[q, si]], axis=1)
    gx = np.stack([-f * ux[q, sj_], f * ux[q, sj_], ux[q, si], -ux[q, si]], axis=1)
    gy = np.stack([-f * uy[q, sj_], f * uy[q, sj_], uy[q, si], -uy[q, si]], axis=1)
    return q.size, rhs, node, gx, gy
