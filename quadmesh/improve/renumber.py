"""Node renumbering for banded solvers: reverse Cuthill-McKee.

The default numbering (see :mod:`quadmesh.build`) is documented and stable but
not banded: coarse vertices first, then edges, then patch interiors.  A
skyline or band solver (CalculiX's SPOOLES and PARDISO reorder themselves;
older codes and many teaching codes do not) wants neighbouring nodes to have
close numbers.

The *bandwidth* reported here is the largest difference between two node
numbers of one element, ``max over elements of (max node - min node)``: the
half-bandwidth of the assembled matrix with one unknown per node.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..mesh import QuadMesh


def bandwidth(mesh: QuadMesh) -> int:
    """``max(max(element) - min(element))`` over the elements (0 for no elements)."""
    elements = mesh.elements
    if elements.shape[0] == 0:
        return 0
    return int((elements.max(axis=1).astype(np.int64) - elements.min(axis=1)).max())


def rcm_permutation(mesh: QuadMesh) -> np.ndarray:
    """Reverse Cuthill-McKee order (N,) int64: new node ``k`` is old node ``perm[k]``.

    The graph joins every two nodes of an element (the matrix's sparsity).
    """
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import reverse_cuthill_mckee

    elements = mesh.elements
    k = elements.shape[1]
    rows = np.repeat(elements, k, axis=1).ravel()
    cols = np.tile(elements, (1, k)).ravel()
    n = mesh.n_nodes
    graph = coo_matrix((np.ones(rows.size, dtype=np.int8), (rows, cols)), shape=(n, n))
    return reverse_cuthill_mckee(graph.tocsr(), symmetric_mode=True).astype(np.int64)


def renumber(mesh: QuadMesh, perm: np.ndarray) -> QuadMesh:
    """The mesh with node ``perm[k]`` renamed ``k`` (elements and sets follow)."""
    n = mesh.n_nodes
    new = np.empty(n, dtype=np.int64)
    new[perm] = np.arange(n)
    index = mesh.quads.dtype

    def mapped(nodes):
        return None if nodes is None else new[nodes].astype(index)

    return replace(mesh, points=mesh.points[perm], quads=mapped(mesh.quads),
                   higher=mapped(mesh.higher),
                   node_sets={name: new[v] for name, v in mesh.node_sets.items()},
                   curved=None if mesh.curved is None else mesh.curved.renamed(new))


def rcm(mesh: QuadMesh) -> tuple[QuadMesh, int, int]:
    """Renumber by reverse Cuthill-McKee: (mesh, bandwidth before, after)."""
    before = bandwidth(mesh)
    out = renumber(mesh, rcm_permutation(mesh))
    return out, before, bandwidth(out)
