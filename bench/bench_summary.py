"""Mesh summary and quality summary against the mesh time (``make bench-summary``).

For each lattice case and size, one fresh process (so its peak RSS is its own):

* **CPU seconds** (``time.process_time``, all threads of the process, min of
  ``--repeat`` runs; the machine is shared, so wall time would measure the
  neighbours): the mesh (coarse topology + refine), the mesh summary
  (:func:`quadmesh.summary.mesh_summary`: area, counts, set sizes), the
  quality summary by the fused pass (:func:`quadmesh.quality.summary_of`) and
  from refine's exact patches (:func:`quadmesh.quality.summary_of_mesh`, the
  pipeline's default), and, up to
  ``--before-max`` quads, what they replaced: ``QuadMesh.area`` as the
  shoelace over (M, 4, 2) gathers, ``summary(metrics(...))``, and the eight
  metrics with the previous kernel (``_block`` on fancy-indexed chunks)
  against today's :func:`quadmesh.quality.metrics`.
* **Peak**: the peak RSS growth of the whole build with the quality summary
  (:func:`quadmesh.pipeline.pipeline`, nothing written), and of the quality
  summary alone on a built mesh, against the output arrays (points, quads,
  patch).

    python bench/bench_summary.py                      # 10M and 20M quads
    python bench/bench_summary.py --sizes 1e6 --repeat 5 --json out.json
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import quadmesh  # noqa: E402
from quadmesh.measure import quality as Q  # noqa: E402
from quadmesh.mesh import signed_areas  # noqa: E402
from quadmesh.pipeline import pipeline  # noqa: E402
from quadmesh.measure.summary import mesh_summary  # noqa: E402

CASES = {name: ROOT / "cases" / f"{name}.yaml" for name in ("annulus-16", "square-hole-ring8")}


def case_at(name: str, quads: float):
    """The named case refined to about ``quads`` quads (as bench/bench.py)."""
    case = quadmesh.load_case(CASES[name])
    per_n2 = quadmesh.counts(quadmesh.coarse_topology(case)).quads / case.divisions ** 2
    step = case.divisions
    n = max(step, step * round(math.sqrt(quads / per_n2) / step))
    return case.with_divisions(n)


def _status_gb(field: str) -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) * 1024 / 1e9
    return math.nan


def _reset_peak() -> float:
    """Restart the peak-RSS count (Linux clear_refs 5); return the RSS now."""
    Path("/proc/self/clear_refs").write_text("5")
    return _status_gb("VmRSS")


def cpu(f, repeat: int):
    """Min CPU seconds of ``repeat`` calls of ``f`` and its last result."""
    best, out = math.inf, None
    for _ in range(repeat):
        t = time.process_time()
        out = f()
        best = min(best, time.process_time() - t)
    return best, out


def metrics_before(points, quads, chunk: int = Q.DEFAULT_CHUNK_SIZE) -> dict:
    """The eight metrics as quality.metrics computed them before this change."""
    px, py = np.ascontiguousarray(points[:, 0]), np.ascontiguousarray(points[:, 1])
    out = {name: np.empty(len(quads)) for name in Q.METRIC_NAMES}
    with np.errstate(all="ignore"):
        for s in range(0, len(quads), chunk):
            qt = quads[s:s + chunk].T
            res = Q._block(px[qt], py[qt])
            for name in Q.METRIC_NAMES:
                out[name][s:s + qt.shape[1]] = res[name]
    return out


def run_one(name: str, quads: float, repeat: int, before_max: float) -> dict:
    case = case_at(name, quads)
    # the peak of the whole build with the quality summary, first, on a fresh process
    base = _reset_peak()
    result = pipeline(case, max_quads=int(4e8))
    peak_build = _status_gb("VmHWM") - base
    mesh = result.mesh
    out_gb = (mesh.points.nbytes + mesh.quads.nbytes + mesh.patch.nbytes) / 1e9
    row = {"case": name, "divisions": case.divisions, "quads": mesh.n_quads,
           "nodes": mesh.n_nodes, "output_gb": out_gb,
           "pipeline_wall_seconds": result.seconds,
           "peak_build_over_output": peak_build / out_gb}
    del result
    base = _reset_peak()
    Q.summary_of(mesh.points, mesh.quads)
    row["peak_quality_gb"] = _status_gb("VmHWM") - base
    row["peak_quality_over_output"] = row["peak_quality_gb"] / out_gb

    row["cpu_mesh"], _ = cpu(lambda: quadmesh.refine(quadmesh.coarse_topology(case),
                                                     max_quads=int(4e8)), repeat)
    row["cpu_summary"], _ = cpu(lambda: mesh_summary(mesh), repeat)
    row["cpu_quality"], s = cpu(lambda: Q.summary_of(mesh.points, mesh.quads), repeat)
    row["quality_path"] = Q.summary_path(mesh)
    row["cpu_quality_exact"], fast = cpu(lambda: Q.summary_of_mesh(mesh), repeat)
    row["exact_over_mesh"] = row["cpu_quality_exact"] / row["cpu_mesh"]
    row["exact_max_rel_diff"] = max(abs(fast[k] - s[k]) / abs(s[k]) for k in s
                                    if isinstance(s[k], float) and s[k])
    row["exact_counts_equal"] = all(fast[k] == s[k] for k in ("n_elements", "n_poor",
                                                              "n_invalid"))
    row["summary_over_mesh"] = row["cpu_summary"] / row["cpu_mesh"]
    row["quality_over_mesh"] = row["cpu_quality"] / row["cpu_mesh"]
    if mesh.n_quads <= before_max:
        row["cpu_area_before"], area = cpu(
            lambda: float(signed_areas(mesh.points, mesh.quads).sum()), 1)
        row["area_rel_diff"] = abs(mesh.area - area) / abs(area)
        t, m = cpu(lambda: metrics_before(mesh.points, mesh.quads), 1)
        row["cpu_metrics_before"] = t
        t2, ref = cpu(lambda: Q.summary({k: m[k] for k in m}), 1)
        row["cpu_quality_before"] = t + t2        # summary(metrics(...)) before
        del m
        row["quality_max_rel_diff"] = max(
            abs(s[k] - ref[k]) / max(1.0, abs(ref[k])) for k in s
            if isinstance(ref[k], float)) if ref["n_elements"] else 0.0
        row["quality_counts_equal"] = all(s[k] == ref[k] for k in ("n_elements", "n_poor",
                                                                   "n_invalid"))
        row["cpu_metrics"], _ = cpu(lambda: Q.metrics(mesh.points, mesh.quads), 1)
    return row


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--sizes", default="1e7,2e7")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--before-max", type=float, default=1.2e7,
                    help="time the replaced code up to this many quads")
    ap.add_argument("--json", type=Path)
    ap.add_argument("--one", nargs=2, metavar=("CASE", "QUADS"), help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    if args.one:
        print(json.dumps(run_one(args.one[0], float(args.one[1]), args.repeat, args.before_max)))
        return 0
    rows = []
    for name in args.cases.split(","):
        for size in args.sizes.split(","):
            out = subprocess.run([sys.executable, __file__, "--one", name, size,
                                  "--repeat", str(args.repeat), "--before-max",
                                  str(args.before_max)],
                                 capture_output=True, text=True, check=True)
            rows.append(json.loads(out.stdout.splitlines()[-1]))
            print(f"# {name} {size}: done", file=sys.stderr)
    print("CPU seconds (time.process_time, min of", args.repeat, "runs; before: 1 run)\n")
    print("| case | quads | mesh | summary (x mesh) | quality summary (x mesh) | "
          "exact-patch quality summary (x mesh) | "
          "quality before | metrics before / now | area before | peak build / output | "
          "quality peak / output |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for r in rows:
        before = (f"{r['cpu_quality_before']:.2f}" if "cpu_quality_before" in r else "")
        mets = (f"{r['cpu_metrics_before']:.2f} / {r['cpu_metrics']:.2f}"
                if "cpu_metrics" in r else "")
        area = f"{r['cpu_area_before']:.2f}" if "cpu_area_before" in r else ""
        print(f"| {r['case']} | {r['quads']:,} | {r['cpu_mesh']:.3f} | "
              f"{r['cpu_summary']:.4f} ({r['summary_over_mesh']:.3f}x) | "
              f"{r['cpu_quality']:.3f} ({r['quality_over_mesh']:.1f}x) | "
              f"{r['cpu_quality_exact']:.5f} ({r['exact_over_mesh']:.4f}x, "
              f"{r['quality_path']}) | {before} | {mets} | "
              f"{area} | {r['peak_build_over_output']:.2f} | "
              f"{r['peak_quality_over_output']:.3f} |")
    for r in rows:
        print(f"\n{r['case']} {r['quads']:,}: summary_of_mesh ({r['quality_path']}) against "
              f"summary_of: max relative difference {r['exact_max_rel_diff']:.1e}, counts "
              f"equal: {r['exact_counts_equal']}")
        if "quality_max_rel_diff" in r:
            print(f"\n{r['case']} {r['quads']:,}: summary_of against summary(metrics(...)): "
                  f"max relative difference {r['quality_max_rel_diff']:.1e}, counts equal: "
                  f"{r['quality_counts_equal']}; area against the shoelace sum: "
                  f"{r['area_rel_diff']:.1e}")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
