"""quadmesh: all-quadrilateral meshes of planar multiply connected regions.

>>> import quadmesh
>>> case = quadmesh.load_case("cases/unit-square.yaml")
>>> mesh = quadmesh.build(case)            # QuadMesh: points (N, 2), quads (M, 4)
>>> result = quadmesh.pipeline(case, order=2, renumber="rcm", outputs=["out/s.inp"])
>>> result.quality, result.seconds         # what `quadmesh build --json` prints
>>> quadmesh.write("out/square.vtu", mesh)
>>> mesh.boundary_sets["outer"]            # (K, 2) [quad, side] in boundary order
>>> quad8 = quadmesh.elevate(mesh)         # 8-node quads (quad9=True: 9-node)
>>> banded, before, after = quadmesh.rcm(quad8)
"""

import importlib
import importlib.abc
import importlib.util
import sys

from ._version import __version__
from .refinement import blocks
from .refinement.mesher import SCHEMES, counts, refine
from .pipeline import Result, build, pipeline
from .input.model import Case, Entry
from .input.case import case_from_data, load_case
from .errors import CaseError, OutputError, QuadmeshError
from .improve.highorder import elevate
from .mesh import QuadMesh
from .improve.renumber import bandwidth, rcm
from .topology.coarse import Topology, coarse_topology


def write(path, mesh, **options):
    """Write ``mesh`` to ``path`` (format from the extension); see :mod:`quadmesh.io`."""
    from .io import write as _write

    return _write(path, mesh, **options)

# Modules that moved into their stage's folder (docs/architecture.md) stay
# importable by their old names: quadmesh.blocks is quadmesh.refinement.blocks.
# They are resolved when first asked for, so a command imports only the stages
# it runs (start-up is part of every command's time).
_OLD_NAMES = {
    "quality": "measure.quality",
    "blocks": "refinement.blocks",
    "case": "input.case",
    "outline": "input.outline",
    "decompose": "input.decompose",
    "multilevel": "improve.multilevel",
    "highorder": "improve.highorder",
    "smooth": "improve.smooth",
    "renumber": "improve.renumber",
    "lattice": "refinement.lattice",
    "mesher": "refinement.mesher",
    "triangulate": "input.triangulate",
    "msh": "io.msh",
    "vtu": "io.vtu",
    "convert": "input.convert",
    "layers": "improve.layers",
    "names": "input.names",
    "drawing": "input.drawing",
}


class _OldNames(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds ``quadmesh.<old>`` as the module it moved to."""

    def find_spec(self, fullname, path=None, target=None):
        package, _, old = fullname.rpartition(".")
        if package != __name__ or old not in _OLD_NAMES:
            return None
        return importlib.util.spec_from_loader(fullname, self)

    def create_module(self, spec):
        return importlib.import_module(f"{__name__}.{_OLD_NAMES[spec.name.rpartition('.')[2]]}")

    def exec_module(self, module):
        pass


def __getattr__(name: str):
    if name in _OLD_NAMES:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


sys.meta_path.append(_OldNames())


__all__ = [
    "__version__", "SCHEMES", "blocks", "build", "counts", "refine", "Case", "Entry",
    "case_from_data", "load_case", "CaseError", "OutputError", "QuadmeshError", "QuadMesh",
    "Topology", "coarse_topology", "write", "elevate", "rcm", "bandwidth",
    "pipeline", "Result",
]
