"""Refinement: every coarse patch -> quads, conforming by the numbering.

- :mod:`.lattice` the paper's six-node-triangle split (closed-form kernel);
- :mod:`.blocks` the structured-blocks scheme;
- :mod:`.mesher` places the nodes and quads of all patches (:func:`refine`);
- :mod:`.curved` bends patches onto their circles;
- :mod:`.sets` expands the named sets to element sides and nodes.
"""

from .mesher import SCHEMES, counts, refine

__all__ = ["SCHEMES", "counts", "refine"]
