"""Improvement: smoothing, second order and renumbering (may use measurement).

- :mod:`.smooth` guarded node smoothing; :mod:`.multilevel` level by level for
  blocks meshes;
- :mod:`.highorder` 8- and 9-node quads (mid-sides on curved boundaries);
- :mod:`.renumber` reverse Cuthill-McKee.
"""

from .highorder import elevate
from .multilevel import smooth_mesh
from .renumber import bandwidth, rcm

# (not the function smooth: quadmesh.improve.smooth is the module)
__all__ = ["bandwidth", "elevate", "rcm", "smooth_mesh"]
