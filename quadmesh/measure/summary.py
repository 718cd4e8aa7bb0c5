"""The mesh summary every command prints: counts, area and set sizes.

Everything here comes from what the mesher already knows, so it costs
O(coarse patches + boundary sides), not O(quads): the counts are array
shapes, the area is the shoelace of the boundary loops
(:func:`quadmesh.mesh.total_area`, exact for any node positions), a set's
size is its length, a region's size comes from the one-region shortcut or
one ``bincount`` of the per-quad region array (only with several regions).
The quality summary is separate (:func:`quadmesh.quality.summary_of`).
"""

from __future__ import annotations

import numpy as np

from ..mesh import QuadMesh

__all__ = ["mesh_summary", "set_sizes"]


def set_sizes(mesh: QuadMesh) -> dict:
    """Every named set and its size: ``{"boundaries": {name: {"kind", "sides",
    "nodes"}}, "nodes": {name: count}, "regions": {name: quads}}``."""
    if mesh.region is None:      # one region: every quad
        regions = {name: (mesh.n_quads if i == 0 else 0)
                   for i, name in enumerate(mesh.region_names)}
    else:
        regions = dict(zip(mesh.region_names, np.bincount(
            mesh.region, minlength=len(mesh.region_names)).tolist()))
    return {
        "boundaries": {name: {"kind": mesh.boundary_kinds.get(name, "case"),
                              "sides": int(sides.shape[0]),
                              "nodes": int(mesh.set_nodes(name).size)}
                       for name, sides in mesh.boundary_sets.items()},
        "nodes": {name: int(nodes.size) for name, nodes in mesh.node_sets.items()},
        "regions": regions,
    }


def mesh_summary(mesh: QuadMesh) -> dict:
    """The summary of ``mesh`` as the CLI's ``--json`` prints it (without the
    case's ``divisions`` and ``scheme``, the quality, smoothing and timings).

    Keys: ``name`` (str); ``patches``, ``holes`` (int, or None for a mesh
    without its coarse topology); ``nodes``, ``quads``,
    ``nodes_per_element`` (int); ``area`` (float, the signed quad areas'
    sum); ``sets`` (:func:`set_sizes`).  JSON-serialisable.
    """
    coarse = mesh.coarse
    return {
        "name": mesh.name,
        "patches": None if coarse is None else int(coarse.n_patches),
        "holes": None if coarse is None else int(coarse.n_holes),
        "nodes": mesh.n_nodes,
        "quads": mesh.n_quads,
        "nodes_per_element": mesh.nodes_per_element,
        "area": mesh.area,
        "sets": set_sizes(mesh),
    }
