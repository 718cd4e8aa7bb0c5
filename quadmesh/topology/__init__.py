"""Coarse topology: vertices, patches, unique edges, boundary loops, sets.

- :mod:`.coarse` builds the :class:`Topology` of a case;
- :mod:`.checks` holds its geometric and topological checks (orientation,
  angle sums, overlaps, crossings), as array code;
- :mod:`.geometry` small shared geometry (areas, scales);
- :mod:`.sets` the named sets on the coarse topology;
- :mod:`.curves` which coarse boundary edges lie on which circle.
"""

from .coarse import Topology, coarse_topology

__all__ = ["Topology", "coarse_topology"]
