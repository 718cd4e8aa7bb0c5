"""Mesh every bundled case: write VTU and Abaqus files and a picture of each.

Run by ``make demo``; ``python examples/demo.py --out DIR [--cases DIR]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import quadmesh
from quadmesh.plot import plot_mesh

ROOT = Path(__file__).resolve().parent.parent


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out"))
    parser.add_argument("--cases", type=Path, default=ROOT / "cases")
    args = parser.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    cases = sorted(args.cases.glob("*.yaml"))
    start = time.perf_counter()
    for path in cases:
        stem = args.out / path.stem
        result = quadmesh.pipeline(path, quality=False, outputs=[stem.with_suffix(".vtu"),
                                                                 stem.with_suffix(".inp")])
        mesh = result.mesh
        plot_mesh(mesh, stem.with_suffix(".png"), coarse=True)   # with the coarse patches
        print(f"{path.name:40s} n={result.case.divisions:<3d} {mesh.n_nodes:6d} nodes "
              f"{mesh.n_quads:6d} quads -> {stem}.{{vtu,inp,png}}", file=sys.stderr)
    print(f"meshed {len(cases)} cases into {args.out}/ in "
          f"{time.perf_counter() - start:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
