"""Smoothing a blocks mesh level by level: the coarse mesh first, then finer.

Node-by-node smoothing (:mod:`quadmesh.smooth`) moves information about one
layer of quads per sweep, so on a fine mesh the worst quads, at the coarse
vertices, cannot reach the shape their neighbourhood allows before the sweeps
run out.  The blocks scheme is nested: the mesh of ``r n`` divisions is the mesh
of ``n`` with every quad cut into ``r x r`` (:func:`quadmesh.blocks.prolongation`).
So :func:`smooth_blocks` smooths the coarsest mesh the case allows, carries
the node positions to the next finer mesh by bilinear interpolation in the
smoothed coarse quads, and polishes there, up to the requested mesh.

A fine quad inside a coarse one is a cell of the bilinear map of that quad,
whose grid lines are straight; its corner angles are crossing angles of the
map's grid lines, which vary monotonically between the coarse quad's corner
angles.  So no fine quad is worse than the coarse quad it lies in, and the
carried positions keep the coarse level's minimum.  They are still checked:
if they lower the minimum scaled Jacobian of the unsmoothed fine mesh (a
trapezium with given cut vertices is not exactly nested), the fine level
starts from its own positions.  The polish of every level is the guarded
:func:`quadmesh.smooth.smooth`, so the result keeps all its promises.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from ..refinement import blocks
from ..errors import CaseError
from ..mesh import QuadMesh
from ..refinement.mesher import _exclusive_cumsum, _shape_groups, patch_counts, refine
from ..measure.quality import scaled_jacobian, side_ratio
from ..input.model import SmoothOptions
from .smooth import JOINT_QUADS, SmoothReport, classify_boundary, pin_curved, smooth
from ..topology.coarse import Topology, coarse_topology

__all__ = ["levels", "smooth_blocks", "smooth_mesh"]

#: Levels with at most this many quads get all ``sweeps``, larger ones ``polish``.
FULL_SWEEPS_BELOW = 100_000
#: A mesh of at most this many quads (a coarse outline case at n = 2 or 4,
#: where every quad touches a coarse vertex or centroid) is smoothed harder:
#: every level over ``SMALL_FRACTION`` of its quads with at least
#: ``SMALL_SWEEPS`` sweeps (when smoothing at all).  The worst 5 % and one
#: sweep leave its minimum near where its coarse triangles put it (0.53-0.78
#: on 100 random outlines, 41 reaching 0.70; smoothed harder 0.69-0.78, 99
#: reaching 0.70: bench/bench_random_outlines.py), and harder costs about
#: 0.6 s of CPU at 2,000 quads (median over those outlines, 0.86 s at
#: 19,500), which a mesh this small can afford.  Larger meshes are unchanged.
#: On the levels that get ``polish`` sweeps, the smoothed region's rings after
#: the first stop at this fraction of the nodes (``smooth(region_budget=)``).
#: Uniform meshes stay under it (0.15 of the nodes at 1M quads on the
#: square with a hole); a graded one's many small clusters of worst quads
#: would take 0.47 with two rings, 0.26 with one, at no cost to the minimum.
POLISH_REGION = 0.25
SMALL_MESH = 20_000
SMALL_FRACTION = 1.0
SMALL_SWEEPS = 12
#: Above ``SMALL_MESH`` and up to this many quads, the light smoothing (the
#: worst ``fraction``) gets more sweeps, as many as keep sweeps x quads at
#: ``SMALL_MESH * SMALL_SWEEPS`` (9 at 25k quads, 6 at 40k, 2 at 100k):
#: with one sweep the minimum dipped there (10 random quality outlines at
#: 40k: one below 0.70, at 0.644; with 6 sweeps none, the worst 0.713; 2 and
#: 3 sweeps left it at 0.689 and 0.696; README).
MEDIUM_MESH = 100_000


def levels(topo: Topology) -> list[int]:
    """Global divisions of the coarser nested meshes of ``topo``, coarsest first.

    Each level divides the next by its smallest factor that keeps every count
    of the case an even integer (``Case.with_divisions``), down to the
    smallest such ``n``.
    """
    case = topo.case
    n = case.divisions
    out = []
    while True:
        for p in _factors(n // 2):
            try:
                case.with_divisions(n // p)
            except CaseError:
                continue
            n //= p
            out.append(n)
            break
        else:
            return out[::-1]


def _factors(m: int) -> list[int]:
    """Prime factors of m, smallest first, each once."""
    out, p = [], 2
    while p * p <= m:
        if m % p == 0:
            out.append(p)
            while m % p == 0:
                m //= p
        p += 1
    if m > 1:
        out.append(m)
    return out


def smooth_mesh(topo: Topology, mesh: QuadMesh, scheme: str,
                options: SmoothOptions | None = None) -> tuple[QuadMesh, SmoothReport]:
    """Smooth a mesh built from ``topo``: level by level for a blocks mesh when
    ``options.multilevel``, else :func:`quadmesh.smooth.smooth` directly."""
    options = options or SmoothOptions()
    if scheme == "blocks" and options.multilevel:
        return smooth_blocks(topo, mesh, options)
    return smooth(mesh, options)


def smooth_blocks(topo: Topology, mesh: QuadMesh | None = None,
                  options: SmoothOptions | None = None) -> tuple[QuadMesh, SmoothReport]:
    """Smooth the blocks mesh of ``topo`` level by level (see the module docstring).

    ``mesh`` is ``refine(topo, scheme="blocks")`` if given (to save building it
    again).  Returns the smoothed mesh and the report of the finest level,
    whose ``min_before`` / ``mean_before`` are those of the unsmoothed mesh and
    whose ``levels`` lists the divisions of every level smoothed.
    """
    t0 = time.perf_counter()
    options = options or SmoothOptions()
    if mesh is None:
        mesh = refine(topo, scheme="blocks")
    chain = levels(topo) + [topo.case.divisions]
    joint = mesh.n_quads <= JOINT_QUADS        # by the finest mesh: see smooth.JOINT_QUADS
    sj0 = scaled_jacobian(mesh.points, mesh.quads)
    previous = None
    for n in chain:
        last = n == chain[-1]
        level_topo = topo if last else coarse_topology(topo.case.with_divisions(n))
        level_mesh = mesh if last else refine(level_topo, scheme="blocks")
        start, level_options, budget = level_mesh, options, None
        start_sj = sj0 if last else None
        classified = pin_curved(classify_boundary(level_mesh.points, level_mesh.quads,
                                                  options.boundary == "slide"),
                                level_mesh.curved)
        if previous is not None:
            carried = _carry(previous, level_topo, level_mesh, classified)
            if start_sj is None:
                start_sj = scaled_jacobian(level_mesh.points, level_mesh.quads)
            carried_sj = scaled_jacobian(carried.points, carried.quads)
            if _no_worse(start_sj, carried_sj) and _sides_kept(level_mesh, carried,
                                                               options.side_ratio):
                start, start_sj = carried, carried_sj
                if level_mesh.n_quads > FULL_SWEEPS_BELOW:
                    level_options = replace(options, sweeps=min(options.sweeps, options.polish))
                    budget = POLISH_REGION
        if mesh.n_quads <= SMALL_MESH and level_options.sweeps > 0:
            level_options = replace(level_options,
                                    fraction=max(level_options.fraction, SMALL_FRACTION),
                                    sweeps=max(level_options.sweeps, SMALL_SWEEPS))
        elif mesh.n_quads <= MEDIUM_MESH and level_options.sweeps > 0:
            level_options = replace(level_options, sweeps=max(
                level_options.sweeps, SMALL_MESH * SMALL_SWEEPS // mesh.n_quads))
        smoothed, report = smooth(start, level_options, classified=classified, sj=start_sj,
                                  region_budget=budget, joint=joint)
        previous = (smoothed, n)
    moved = np.any(smoothed.points != mesh.points, axis=1)
    report = replace(report, min_before=float(sj0.min()), mean_before=float(sj0.mean()),
                     moved_nodes=int(moved.sum()), seconds=time.perf_counter() - t0,
                     levels=tuple(chain), options=options)
    return smoothed, report


def _sides_kept(before: QuadMesh, after: QuadMesh, floor: float) -> bool:
    """Whether the smallest side ratio of ``after`` is at least that of
    ``before`` or ``floor``, whichever is smaller: with the per-move floor of
    :func:`quadmesh.improve.smooth.smooth`, the smoothed mesh's smallest side
    ratio then never falls below ``min(floor, the unsmoothed mesh's)``."""
    return bool(side_ratio(after.points, after.quads).min()
                >= min(floor, side_ratio(before.points, before.quads).min()))


def _no_worse(before: np.ndarray, after: np.ndarray) -> bool:
    """Whether scaled Jacobians ``after`` (M,) keep the minimum and the valid quads of ``before`` (M,)."""
    return bool(after.min() >= before.min()
                and np.count_nonzero(after <= 0) <= np.count_nonzero(before <= 0))


def _carry(previous, topo: Topology, mesh: QuadMesh, classified=None) -> QuadMesh:
    """``mesh`` with every node placed in the smoothed coarse quad it lies in.

    Nodes that the coarse level could not have moved (fixed on the boundary)
    keep their exact positions; a node on a straight stretch of the boundary
    is put back on its line.
    """
    coarse, n_coarse = previous
    ratio = topo.case.divisions // n_coarse
    fine_start = _exclusive_cumsum(patch_counts(topo, "blocks")[2])
    coarse_start = _exclusive_cumsum(patch_counts(coarse.coarse, "blocks")[2])
    points = mesh.points.copy()
    for n, layers, members in _shape_groups(topo.divisions, topo.layers):
        tpl = blocks.template(n, layers)
        ctpl = blocks.template(n // ratio, layers // ratio)
        nodes, weights = blocks.prolongation(n, layers, ratio)
        fine = _tables(mesh, tpl, fine_start[members])
        rough = _tables(coarse, ctpl, coarse_start[members])
        corners = rough[:, nodes]                                # (g, nl, 4)
        # the weighted sum over the cell's four corners, one coordinate at a
        # time: a quarter of einsum's time on the (g, nl, 4, 2) gather
        for d in (0, 1):
            c = coarse.points[:, d][corners]
            points[fine, d] = ((weights[:, 0] * c[..., 0] + weights[:, 1] * c[..., 1])
                               + weights[:, 2] * c[..., 2]) + weights[:, 3] * c[..., 3]
    if classified is None:
        classified = classify_boundary(mesh.points, mesh.quads)
    fixed, sliding, directions = classified
    points[fixed] = mesh.points[fixed]
    # back onto the exact line through the node's own position
    s = ((points[sliding] - mesh.points[sliding]) * directions).sum(axis=1)
    points[sliding] = mesh.points[sliding] + s[:, None] * directions
    return replace(mesh, points=points)


def _tables(mesh: QuadMesh, tpl, quad_start: np.ndarray) -> np.ndarray:
    """Global node of every template node, for the patches starting at these quads.

    A patch's quads are its template's quads in order, and every template
    node is in a quad, so the quads give the whole table.  (G, nl) int64.
    """
    per = tpl.quads.shape[0]
    rows = quad_start[:, None] + np.arange(per)
    table = np.empty((quad_start.size, tpl.lattice_nodes), dtype=np.int64)
    table[:, tpl.quads] = mesh.quads[rows]
    return table
