"""Mesh quality of quadmesh against Gmsh's all-quad pipelines (``make bench-quality``).

Five domains (issue 4), each at about 100k and 1M quads:

* quadmesh on the bundled case ``cases/bench-<domain>.yaml`` with the
  paper's scheme and with ``scheme="blocks"``, each without and with the
  default smoothing of ``quadmesh build --smooth``
  (:func:`quadmesh.multilevel.smooth_mesh`: level by level for blocks);
* Gmsh (the ``gmsh`` PyPI package, an optional dependency) on the exact
  domain (true circles), ``Mesh.Algorithm = 6`` + ``Mesh.SubdivisionAlgorithm
  = 1`` ("subdivision") and ``Mesh.Algorithm = 8`` + ``Mesh.RecombineAll`` +
  ``Mesh.RecombinationAlgorithm = 3`` ("blossom"), other options default;
  the mesh size is calibrated on a coarse run to give about the same number
  of quads.

Every mesh is measured by the same code, :mod:`quadmesh.quality` (Gmsh's
meshes are written to .msh and read back with :func:`quadmesh.io.read`).
Seconds are CPU seconds of this process (``time.process_time``: the machine
is shared, and every step here runs on one thread): quadmesh's build
(``refine``) and smoothing apart, Gmsh's ``generate(2)``.  Numbers go to stdout as a Markdown table and to
``--json``.

    python bench/bench_quality.py                  # both sizes, ~20 minutes
    python bench/bench_quality.py --sizes 100000   # the small size only
    python bench/bench_quality.py --no-blossom     # skip the slow pipeline
    python bench/bench_quality.py --gmsh-from out/bench-quality.json
                                                   # Gmsh's rows of an earlier run
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from gmsh_pipelines import set_pipeline  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from quadmesh import coarse_topology, io, load_case, refine  # noqa: E402
from quadmesh.improve.multilevel import smooth_mesh  # noqa: E402
from quadmesh.measure.quality import metrics, summary  # noqa: E402

DOMAINS = ("square-square-hole", "annulus", "square-hexagon-hole", "pentagon-square-hole",
           "quarter-plate")


# --------------------------------------------------------------------------
# the exact domains for Gmsh


def _gmsh_domain(gmsh, name: str) -> None:
    occ = gmsh.model.occ

    def polygon(xy):
        pts = [occ.addPoint(x, y, 0) for x, y in xy]
        lines = [occ.addLine(pts[i], pts[(i + 1) % len(pts)]) for i in range(len(pts))]
        return occ.addPlaneSurface([occ.addCurveLoop(lines)])

    if name == "square-square-hole":
        occ.cut([(2, occ.addRectangle(0, 0, 0, 1, 1))],
                [(2, occ.addRectangle(0.25, 0.25, 0, 0.5, 0.5))])
    elif name == "annulus":
        occ.cut([(2, occ.addDisk(0, 0, 0, 5, 5))], [(2, occ.addDisk(0, 0, 0, 1.25, 1.25))])
    elif name == "square-hexagon-hole":
        hexagon = [(0.5 + 0.25 * math.cos(t), 0.5 + 0.25 * math.sin(t))
                   for t in np.arange(6) * math.pi / 3]
        occ.cut([(2, occ.addRectangle(0, 0, 0, 1, 1))], [(2, polygon(hexagon))])
    elif name == "pentagon-square-hole":
        pentagon = [(math.cos(t), math.sin(t)) for t in math.pi / 2 + np.arange(5) * 0.4 * math.pi]
        occ.cut([(2, polygon(pentagon))], [(2, occ.addRectangle(-0.25, -0.25, 0, 0.5, 0.5))])
    elif name == "quarter-plate":
        occ.cut([(2, occ.addRectangle(0, 0, 0, 1, 1))], [(2, occ.addDisk(0, 0, 0, 0.3, 0.3))])
    else:
        raise ValueError(name)
    occ.synchronize()


def gmsh_mesh(name: str, pipeline: str, size: float, folder: Path):
    """(QuadMesh, seconds of generate(2)) of one Gmsh pipeline at mesh size ``size``."""
    import gmsh

    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.model.add(name)
        _gmsh_domain(gmsh, name)
        gmsh.option.setNumber("Mesh.MeshSizeMin", size)
        gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        set_pipeline(gmsh, pipeline)
        t = time.process_time()
        gmsh.model.mesh.generate(2)
        seconds = time.process_time() - t
        path = folder / f"{name}-{pipeline}.msh"
        gmsh.write(str(path))
    finally:
        gmsh.finalize()
    notes: list[str] = []
    mesh = io.read(path, notes)
    path.unlink()
    return mesh, seconds


def gmsh_size_for(name: str, pipeline: str, target: int, folder: Path) -> float:
    """A mesh size giving about ``target`` quads (quads scale as 1 / size^2)."""
    size = {"annulus": 0.5}.get(name, 0.1)
    for _ in range(2):
        mesh, _ = gmsh_mesh(name, pipeline, size, folder)
        size *= math.sqrt(mesh.n_quads / target)
    return size


# --------------------------------------------------------------------------
# measuring


def row(domain, method, mesh, seconds, extra=None):
    s = summary(metrics(mesh.points, mesh.quads))
    out = {"domain": domain, "method": method, "quads": mesh.n_quads,
           "sj_min": s["scaled_jacobian_min"], "sj_p01": s["scaled_jacobian_p01"],
           "sj_mean": s["scaled_jacobian_mean"], "angle_min": s["min_angle"],
           "angle_max": s["max_angle"], "invalid": s["n_invalid"], "seconds": seconds}
    out.update(extra or {})
    return out


def quadmesh_rows(domain: str, target: int) -> list[dict]:
    case = load_case(ROOT / "cases" / f"bench-{domain}.yaml")
    triangles = coarse_topology(case).n_patches
    n = 2 * max(1, round(math.sqrt(target / (3 * triangles))))
    topo = coarse_topology(case.with_divisions(n))
    rows = []
    for scheme in ("paper", "blocks"):
        t = time.process_time()
        mesh = refine(topo, scheme=scheme)
        build = time.process_time() - t
        rows.append(row(domain, f"quadmesh {scheme}", mesh, build, {"n": n}))
        t = time.process_time()
        smoothed, _ = smooth_mesh(topo, mesh, scheme)
        seconds = time.process_time() - t
        rows.append(row(domain, f"quadmesh {scheme} + smooth", smoothed,
                        build + seconds, {"n": n, "smooth_seconds": seconds}))
    return rows


def gmsh_rows(domain: str, target: int, blossom: bool, folder: Path) -> list[dict]:
    rows = []
    for pipeline in ("subdivision",) + (("blossom",) if blossom else ()):
        size = gmsh_size_for(domain, pipeline, target / 16, folder) / 4
        mesh, seconds = gmsh_mesh(domain, pipeline, size, folder)
        rows.append(row(domain, f"Gmsh {pipeline}", mesh, seconds, {"size": size}))
    return rows


def table(rows: list[dict]) -> str:
    head = ("| domain | method | quads | min SJ | p01 SJ | mean SJ | angles (deg) | seconds |\n"
            "|---|---|---:|---:|---:|---:|---|---:|")
    lines = [head]
    for r in rows:
        seconds = _seconds(r["seconds"])
        if "smooth_seconds" in r:
            seconds += f" ({r['smooth_seconds']:.2f} smooth)"
        lines.append(f"| {r['domain']} | {r['method']} | {r['quads']:,} | {r['sj_min']:.3f} | "
                     f"{r['sj_p01']:.3f} | {r['sj_mean']:.3f} | "
                     f"{r['angle_min']:.1f}-{r['angle_max']:.1f} | {seconds} |")
    return "\n".join(lines)


METHODS = ("quadmesh paper", "quadmesh paper + smooth", "quadmesh blocks",
           "quadmesh blocks + smooth", "Gmsh subdivision", "Gmsh blossom")


def compact(rows: list[dict], target: int) -> str:
    """One table per size: methods down, domains across, ``min / mean, seconds``."""
    near = [r for r in rows if abs(math.log(r["quads"] / target)) < 0.5]
    domains = [d for d in DOMAINS if any(r["domain"] == d for r in near)]
    lines = ["| method | " + " | ".join(domains) + " |",
             "|---|" + "---|" * len(domains)]
    for method in METHODS:
        cells = []
        for d in domains:
            r = next((r for r in near if r["domain"] == d and r["method"] == method), None)
            cells.append("" if r is None else
                         f"{r['sj_min']:.3f} / {r['sj_mean']:.3f}, {_seconds(r['seconds'])} s")
        if any(cells):
            lines.append(f"| {method} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _seconds(t: float) -> str:
    return f"{t:.3f}" if t < 0.1 else f"{t:.2f}" if t < 10 else f"{t:.0f}"


def goals(rows: list[dict]) -> list[str]:
    """The issue's goals, checked: one line each, PASS or MISS with the numbers."""
    out = []
    by = {(r["domain"], r["method"], round(r["quads"], -4)): r for r in rows}
    for (domain, method, size), r in sorted(by.items()):
        if not method.endswith("+ smooth"):
            continue
        gmsh = next((g for g in rows if g["domain"] == domain and g["method"] == "Gmsh subdivision"
                     and abs(math.log(g["quads"] / r["quads"])) < 0.5), None)
        ok_min = gmsh is None or r["sj_min"] >= gmsh["sj_min"]
        ok_mean = r["sj_mean"] >= 0.90
        fast = r["quads"] < 500_000 or r["smooth_seconds"] * 1e6 / r["quads"] <= 5.0
        verdict = "PASS" if ok_min and ok_mean and fast else "MISS"
        gmin = f"{gmsh['sj_min']:.3f}" if gmsh else "n/a"
        out.append(f"{verdict} {domain} {method} {r['quads']:,} quads: min {r['sj_min']:.3f} "
                   f"(Gmsh subdivision {gmin}), mean {r['sj_mean']:.3f} (goal 0.90), "
                   f"smoothing {r['smooth_seconds']:.2f} s")
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[100_000, 1_000_000])
    parser.add_argument("--domains", nargs="+", default=list(DOMAINS), choices=DOMAINS)
    parser.add_argument("--no-blossom", action="store_true", help="skip Gmsh's Blossom pipeline")
    parser.add_argument("--no-gmsh", action="store_true", help="quadmesh only")
    parser.add_argument("--gmsh-from", type=Path,
                        help="take the Gmsh rows from this earlier --json output")
    parser.add_argument("--json", type=Path, help="write the rows to this file")
    args = parser.parse_args()
    from quadmesh._runtime import prefer_small_pages

    prefer_small_pages()                     # as the CLI does
    old_gmsh = None
    if args.gmsh_from:
        old_gmsh = [r for r in json.loads(args.gmsh_from.read_text())
                    if r["method"].startswith("Gmsh")]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for target in args.sizes:
            for domain in args.domains:
                new = quadmesh_rows(domain, target)
                if old_gmsh is not None:
                    new += [r for r in old_gmsh if r["domain"] == domain
                            and abs(math.log(r["quads"] / target)) < 0.5]
                elif not args.no_gmsh:
                    new += gmsh_rows(domain, target, not args.no_blossom, Path(tmp))
                print("\n".join(table(new).splitlines()[2:]), file=sys.stderr, flush=True)
                rows += new
    print(table(rows))
    for target in args.sizes:
        print(f"\nAbout {target:,} quads: min / mean scaled Jacobian, CPU seconds\n")
        print(compact(rows, target))
    print()
    for line in goals(rows):
        print(line)
    if args.json:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
