"""The named sets expanded to mesh element sides, nodes and per-quad regions."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Mapping

import numpy as np

from .lattice import kernel

if TYPE_CHECKING:  # pragma: no cover
    from .coarse import Topology


@dataclass(frozen=True, eq=False)
class MeshSets:
    """The sets on the mesh (what :class:`~quadmesh.mesh.QuadMesh` carries)."""

    boundary_sets: Mapping[str, np.ndarray]
    boundary_kinds: Mapping[str, str]
    node_sets: Mapping[str, np.ndarray]
    region: np.ndarray | None          # (M,) int32; None: one region
    region_names: tuple[str, ...]


def mesh_sets(topo: "Topology", quad_start: np.ndarray, patch: np.ndarray,
              kernel=kernel) -> MeshSets:
    """Expand ``topo.sets`` to mesh element sides, nodes and per-quad regions.

    quad_start : (P,) int, index of each patch's first quad; patch : (M,).
    ``kernel(n, L)`` is the refinement's patch kernel (the paper's lattice,
    :func:`quadmesh.lattice.kernel`, or :func:`quadmesh.blocks.kernel`).
    Element sides are ``[quad, k]``, side ``k`` from quad node ``k`` to ``k + 1``.
    """
    sets = topo.sets
    sides, offset, count = _boundary_faces(topo, quad_start, kernel)
    boundary_sets = {}
    for name, chosen in sets.boundaries.items():
        rows = np.repeat(offset[chosen] - np.cumsum(count[chosen]) + count[chosen],
                         count[chosen]) + np.arange(int(count[chosen].sum()))
        boundary_sets[name] = sides[rows]
    return MeshSets(boundary_sets=boundary_sets, boundary_kinds=dict(sets.kinds),
                    node_sets={k: v.copy() for k, v in sets.nodes.items()},
                    # one region (the usual case) needs no per-quad array
                    region=(sets.patch_region[patch] if len(sets.region_names) > 1 else None),
                    region_names=sets.region_names)


def _boundary_faces(topo, quad_start, kernel):
    """Element sides of every boundary edge: (S, 2) int64 sides, and per boundary
    edge (B,) its first row and its division count."""
    patch, side = topo.boundary_sides[:, 0], topo.boundary_sides[:, 1]
    edge = topo.patch_edges[patch, side]
    count = topo.edge_divisions[edge]
    offset = np.zeros(count.size, dtype=np.int64)
    np.cumsum(count[:-1], out=offset[1:])
    out = np.empty((int(count.sum()), 2), dtype=np.int64)
    shape = np.stack([topo.divisions[patch], topo.layers[patch], side], axis=1)
    groups, group_of = np.unique(shape, axis=0, return_inverse=True)
    group_of = group_of.ravel()
    for g, (n, layers, s) in enumerate(groups.tolist()):   # a handful of shapes
        members = np.flatnonzero(group_of == g)
        local = kernel(n, layers).side_faces[s]             # (d, 2)
        rows = offset[members][:, None] + np.arange(local.shape[0])
        out[rows, 0] = quad_start[patch[members]][:, None] + local[:, 0]
        out[rows, 1] = local[:, 1]
    return out, offset, count
