"""Second-order quads: 8-node (serendipity) and 9-node (Lagrange).

Every side of the mesh gets one mid-side node, shared by the two quads on it;
a 9-node quad also gets a centre node.  Sides are straight, so a mid-side node
is the midpoint of its side and a centre the mean of the four corners (the
bilinear map's centre): the quadratic map of every element is then the
bilinear one, and a solver's geometry is exactly the 4-node mesh's.  The
exception is a side on a curved boundary (``mesh.curved``, from a case's
``curves``): its mid-side node is on the circle, halfway in angle between the
side's corners as they are now (after any smoothing), and a 9-node quad with such a side
has its centre at ``mid-sides / 2 - corners / 4``.

Numbering (documented, stable): the nodes of the 4-node mesh keep their
numbers; the mid-side nodes follow, sides ordered by their (low, high) corner
node pair; the centres come last, in quad order.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import QuadmeshError
from ..mesh import QuadMesh


def _on_curves(mesh: QuadMesh, sides: np.ndarray, mid: np.ndarray) -> np.ndarray:
    """Put the mid-side nodes of sides on curved boundaries on their circle.

    ``sides`` (E,) are the sorted ``low * N + high`` keys of the mesh's sides,
    ``mid`` (E, 2) their mid-side points (changed in place).  Returns the
    indices into ``sides`` moved.  The curved sides come from the mesh itself
    (``mesh.curved``), so smoothing and renumbering before do not matter.
    """
    curved = mesh.curved
    if curved is None or curved.size == 0:
        return np.zeros(0, dtype=np.int64)
    n = np.int64(mesh.n_nodes)
    pairs = curved.nodes.astype(np.int64)
    key = pairs.min(axis=1) * n + pairs.max(axis=1)
    pos = np.minimum(np.searchsorted(sides, key), sides.size - 1)
    if not np.array_equal(sides[pos], key):
        raise QuadmeshError("the mesh's curved sides are not sides of its quads: "
                            "its 'curved' data does not belong to it")
    mid[pos] = curved.midpoints(mesh.points)
    return pos


def elevate(mesh: QuadMesh, *, quad9: bool = False) -> QuadMesh:
    """The same mesh with 8-node quads (or 9-node with ``quad9``).

    Returns a new :class:`QuadMesh` whose ``higher`` is (M, 4) mid-side nodes
    of sides 0..3 (side ``k`` from corner ``k`` to ``k + 1``), plus a fifth
    column of centres for ``quad9``; its points gain the new nodes at the end.
    The sets are unchanged (they are element sides and corner nodes).
    """
    if mesh.higher is not None:
        raise QuadmeshError("the mesh is already second order: elevate a 4-node mesh once")
    quads = mesh.quads
    n, m = mesh.n_nodes, mesh.n_quads
    a = quads.astype(np.int64)
    b = np.roll(a, -1, axis=1)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    sides, inverse = np.unique((lo * n + hi).ravel(), return_inverse=True)
    e = sides.size
    total = n + e + (m if quad9 else 0)
    index = np.int32 if total < 2**31 - 1 else np.int64
    points = np.empty((total, 2), dtype=np.float64)
    points[:n] = mesh.points
    low, high = sides // n, sides % n
    np.add(mesh.points[low], mesh.points[high], out=points[n:n + e])
    points[n:n + e] *= 0.5
    higher = np.empty((m, 5 if quad9 else 4), dtype=index)
    higher[:, :4] = (n + inverse).reshape(m, 4)
    bent = _on_curves(mesh, sides, points[n:n + e])
    if quad9:
        points[n + e:] = mesh.points[quads].mean(axis=1)
        higher[:, 4] = n + e + np.arange(m)
        if bent.size:
            # a quad with a curved side: the centre of its quadratic (serendipity
            # consistent) map, mid-sides / 2 - corners / 4, not the corners' mean
            q = np.flatnonzero(np.isin(higher[:, :4] - n, bent).any(axis=1))
            points[n + e + q] = (0.5 * points[higher[q, :4]].sum(axis=1)
                                 - 0.25 * mesh.points[quads[q]].sum(axis=1))
    return replace(mesh, points=points, quads=quads.astype(index, copy=False),
                   higher=higher)
