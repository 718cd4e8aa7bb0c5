"""Input: case files, outlines, drawings and meshes -> a validated :class:`Case`.

- :mod:`.case` reads a YAML case (line marks kept for errors) and validates it;
- :mod:`.model` holds the validated value (:class:`Case`, :class:`Entry`, ...);
- :mod:`.validation` the located checks every input kind shares;
- :mod:`.outline` parses an outline (``domain:``), :mod:`.triangulate` makes its
  coarse triangles and :mod:`.decompose` turns them into an explicit case.
"""

from .case import case_from_data, load_case
from .model import Case, Entry

__all__ = ["Case", "Entry", "case_from_data", "load_case"]
