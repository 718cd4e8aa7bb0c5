"""Random outlines through the outline defaults: the distribution of min SJ,
and that every outline ends (not part of the tests).

Each outline of :func:`quadmesh.random_outlines.star_outline` (seeds
``0 .. count-1``) is meshed in a child process of its own, as ``quadmesh
build`` does with the outline defaults (coarse triangulation, blocks scheme,
nodes on the circles, multilevel smoothing), under a CPU-time limit (60 s) and an
address-space limit (2 GB); the child reports CPU seconds (``time.process_time``),
its peak RSS and the mesh quality, or the error it was refused with.

    python bench/bench_random_outlines.py                      # 100 quality outlines
    python bench/bench_random_outlines.py --kind hard --count 100
    python bench/bench_random_outlines.py --json out.json --seeds 3 17
    python bench/bench_random_outlines.py --graded             # sizes at each hole

``--graded`` adds the bench's graded entry to each outline: size / 10, grow
1.2, near each hole (near the outer loop where there is none).  Each row
also gives the smallest coarse triangle angle (issue 13 item 1: at least 30
degrees where no corner is below 60).

The quality target (issue 13 part 3): every outline whose corners are all
at least 60 degrees reaches min SJ >= 0.70; every outline reaches
min(0.70, sin(sharpest corner)).
"""

from __future__ import annotations

import argparse
import json
import math
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from quadmesh.input.random_outlines import sharpest_corner, star_outline  # noqa: E402

#: Per-outline limits of the child process: CPU seconds (the machine may be
#: shared, so wall time says little), wall seconds, address space.
CPU_LIMIT = 60
TIMEOUT = 900.0
MEMORY = 2 << 30


def draw(kind: str, seed: int, graded: bool = False) -> dict:
    data = star_outline(np.random.default_rng(seed), kind=kind)
    if graded:
        holes = len(data["domain"].get("holes", []))
        near = [f"hole-{i + 1}" for i in range(holes)] or ["outer"]
        data["sizes"] = [{"near": n, "size": data["size"] / 10, "grow": 1.2} for n in near]
    return data


def coarse_min_angle(topo) -> float:
    """The smallest angle (degrees) of the coarse triangles."""
    xy = topo.vertex_xy[topo.corners[:, :3]]
    e = np.roll(xy, -1, axis=1) - xy
    f = np.roll(xy, 1, axis=1) - xy
    return float(np.degrees(np.arctan2(np.abs(e[..., 0] * f[..., 1] - e[..., 1] * f[..., 0]),
                                       (e * f).sum(-1))).min())


def mesh_one(data: dict) -> dict:
    """Mesh one outline case (plain data) with the outline defaults."""
    from quadmesh import CaseError, case_from_data, coarse_topology, refine
    from quadmesh.improve.multilevel import smooth_mesh
    from quadmesh.measure.quality import scaled_jacobian, side_ratio

    t0 = time.process_time()
    try:
        case = case_from_data(data)
        topo = coarse_topology(case)
        mesh = refine(topo)
        t1 = time.process_time()
        mesh, _ = smooth_mesh(topo, mesh, case.scheme, case.smooth)
    except CaseError as exc:
        return {"status": "refused", "error": str(exc), "seconds": time.process_time() - t0}
    t2 = time.process_time()
    sj = scaled_jacobian(mesh.points, mesh.quads)
    return {"status": "meshed", "quads": int(mesh.n_quads), "coarse": int(topo.n_patches),
            "min_side_ratio": float(side_ratio(mesh.points, mesh.quads).min()),
            "coarse_min_angle": coarse_min_angle(topo),
            "divisions": int(case.divisions), "min_sj": float(sj.min()),
            "mean_sj": float(sj.mean()), "inverted": int((sj <= 0).sum()),
            "seconds_mesh": t1 - t0, "seconds": t2 - t0}


def _child(kind: str, seed: int, graded: bool = False) -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))
    resource.setrlimit(resource.RLIMIT_CPU, (CPU_LIMIT, CPU_LIMIT + 5))
    out = mesh_one(draw(kind, seed, graded))
    out["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(json.dumps(out))


def run(kind: str, seed: int, timeout: float = TIMEOUT, graded: bool = False) -> dict:
    data = draw(kind, seed, graded)
    row = {"seed": seed, "sharpest": sharpest_corner(data), "size": data["size"],
           "holes": len(data["domain"].get("holes", []))}
    w0 = time.perf_counter()
    try:
        p = subprocess.run([sys.executable, __file__, "--child", kind, str(seed)]
                           + (["--graded"] if graded else []),
                           capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        row.update(status="timeout")
        return row
    row["wall"] = time.perf_counter() - w0
    if p.returncode in (-9, -24):                   # SIGKILL, SIGXCPU: the CPU limit
        row.update(status="timeout")
        return row
    if p.returncode != 0:
        last = (p.stderr.strip().splitlines() or ["?"])[-1]
        row.update(status="crashed", error=last[:300])
        return row
    row.update(json.loads(p.stdout.strip().splitlines()[-1]))
    return row


def target(row: dict) -> float:
    return min(0.70, math.sin(math.radians(min(row["sharpest"], 90.0))))


def summary(rows: list[dict]) -> str:
    meshed = [r for r in rows if r["status"] == "meshed"]
    lines = [f"{len(rows)} outlines: {len(meshed)} meshed, "
             + ", ".join(f"{sum(r['status'] == s for r in rows)} {s}"
                         for s in ("refused", "timeout", "crashed"))]
    if meshed:
        sj = np.array([r["min_sj"] for r in meshed])
        hit = sum(r["min_sj"] >= target(r) - 1e-9 for r in meshed)
        q = np.percentile(sj, [0, 5, 25, 50, 75, 100])
        lines.append("min SJ: " + " ".join(f"p{p}={v:.3f}" for p, v in
                                           zip((0, 5, 25, 50, 75, 100), q)))
        low = sum(r["coarse_min_angle"] < 30.0 for r in meshed)
        lines.append(f"coarse angle below 30: {low} / {len(meshed)} (smallest "
                     f"{min(r['coarse_min_angle'] for r in meshed):.1f})")
        lines.append(f">= 0.70: {(sj >= 0.70).sum()} / {len(meshed)}; "
                     f"target min(0.70, sin(sharpest)): {hit} / {len(meshed)}")
        sides = np.array([r["min_side_ratio"] for r in meshed])
        lines.append("min side ratio: " + " ".join(
            f"p{p}={v:.3f}" for p, v in zip((0, 5, 25, 50), np.percentile(sides, [0, 5, 25, 50]))))
        secs = np.array([r["seconds"] for r in meshed])
        lines.append(f"CPU s: median {np.median(secs):.2f} max {secs.max():.2f}; "
                     f"peak RSS max {max(r['peak_mb'] for r in meshed):.0f} MB")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", choices=("quality", "hard"), default="quality")
    parser.add_argument("--count", type=int, default=100)
    parser.add_argument("--seeds", type=int, nargs="*", default=None)
    parser.add_argument("--timeout", type=float, default=TIMEOUT)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--graded", action="store_true",
                        help="a sizes entry at each hole (size/10, grow 1.2)")
    parser.add_argument("--child", nargs=2, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        _child(args.child[0], int(args.child[1]), args.graded)
        return 0
    seeds = args.seeds if args.seeds is not None else range(args.count)
    rows = []
    for seed in seeds:
        row = run(args.kind, seed, args.timeout, args.graded)
        rows.append(row)
        extra = (f"min_sj {row['min_sj']:.3f} mean {row['mean_sj']:.3f} "
                 f"sides {row['min_side_ratio']:.3f} "
                 f"angle {row['coarse_min_angle']:.1f} quads "
                 f"{row['quads']} cpu {row['seconds']:.2f}s peak {row['peak_mb']:.0f}MB"
                 if row["status"] == "meshed" else row.get("error", ""))
        print(f"seed {seed:3d} sharpest {row['sharpest']:6.1f} holes {row['holes']} "
              f"{row['status']:8s} {extra}", flush=True)
    print(summary(rows))
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
