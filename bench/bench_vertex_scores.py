"""Coarse vertex scores of random outlines: triangulation only (no refine,
no smoothing; not part of the tests).

Each coarse vertex with ``k`` triangles in an angle ``A`` caps the scaled
Jacobian of the quads there at ``sin(A / k)`` whatever the smoothing does
(:func:`quadmesh.input.triangulate._corner_scores`; at a boundary point
``A`` is the angle between the curve's tangents, 180 degrees inside a line
or an arc).  For each outline of :func:`quadmesh.random_outlines.star_outline`
this triangulates the case as ``quadmesh build`` does and reports its worst
vertex (k > 1: a sharp corner's one triangle is as good as it gets), its
kind (``straight`` / ``arc``: a boundary point inside a line or an arc,
``corner``: any other boundary point, ``interior``), ``k``, ``A`` and the
CPU seconds of :func:`quadmesh.input.triangulate.triangulate`
(``time.process_time``).

    python bench/bench_vertex_scores.py --count 600              # seeds 0-599
    python bench/bench_vertex_scores.py --graded --count 100
    python bench/bench_vertex_scores.py --seeds 307 570 --all    # every vertex below
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections import Counter
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "bench"))

from bench_random_outlines import draw  # noqa: E402

from quadmesh import case_from_data  # noqa: E402
import quadmesh.input.decompose as decompose  # noqa: E402
from quadmesh.input import triangulate as tr  # noqa: E402

#: The score bounds counted: the repair's, and two near the issue's 0.70.
BOUNDS = (("sin50", tr.REPAIR_SCORE), ("0.72", 0.72), ("0.70", 0.70))


def vertex_scores(cm):
    """Per coarse vertex (V,): score, triangle count, angle (degrees), kind."""
    bs = cm.boundary
    n, n_b = cm.points.shape[0], bs.points.shape[0]
    theta = tr._vertex_angles(tr._interior_angles(bs)[0], n)
    k = np.bincount(cm.triangles.ravel(), minlength=n)
    score = tr._corner_scores(theta, k)
    kind = np.full(n, "interior", dtype=object)
    slide = tr._slidable(bs)
    seg = bs.segment[tr._edges_at(bs)[1]]
    arc = np.array([bs.segments[s].kind == "arc" for s in seg], dtype=bool)
    kind[:n_b] = np.where(slide, np.where(arc, "arc", "straight"), "corner")
    return score, k, np.degrees(theta), kind


def coarse(kind: str, seed: int, graded: bool = False):
    """The coarse triangulation (:class:`~quadmesh.input.triangulate.CoarseMesh`)
    the outline case of ``seed`` is built from, as ``quadmesh build`` makes
    it, and the CPU seconds of its :func:`~quadmesh.input.triangulate.triangulate`."""
    made = []
    real = decompose.triangulate

    def timed(*args):
        t0 = time.process_time()
        cm = real(*args)
        made.append((cm, time.process_time() - t0))
        return cm

    decompose.triangulate = timed
    try:
        case_from_data(draw(kind, seed, graded))
    finally:
        decompose.triangulate = real
    return made[0]


def measure(kind: str, seed: int, graded: bool) -> dict:
    """Triangulate one outline, timing the triangulation; its worst vertex."""
    try:
        cm, cpu = coarse(kind, seed, graded)
    except Exception as exc:                        # a refused outline
        return {"seed": seed, "error": str(exc)[:120]}
    score, k, angle, vkind = vertex_scores(cm)
    cand = np.flatnonzero(k > 1)
    if cand.size == 0:                              # (every vertex a sharp corner's)
        return {"seed": seed, "cpu": cpu, "worst": math.inf, "kind": "-", "k": 0,
                "angle": math.nan, "vertex": -1, "below": [],
                "min_angle": float(cm.min_angles().min())}
    w = cand[np.argmin(score[cand])]
    below = [(int(v), vkind[v], int(k[v]), round(float(angle[v]), 1), round(float(score[v]), 4))
             for v in cand[score[cand] < tr.REPAIR_SCORE]]
    return {"seed": seed, "cpu": cpu, "worst": float(score[w]), "kind": vkind[w],
            "k": int(k[w]), "angle": float(angle[w]), "vertex": int(w), "below": below,
            "min_angle": float(cm.min_angles().min())}


def summary(rows: list[dict]) -> str:
    ok = [r for r in rows if "error" not in r]
    if not ok:
        return f"0 outlines ({len(rows)} refused)"
    lines = [f"{len(ok)} outlines ({len(rows) - len(ok)} refused); triangulation CPU "
             f"median {np.median([r['cpu'] for r in ok]):.4f} s, total "
             f"{sum(r['cpu'] for r in ok):.1f} s"]
    for name, bound in BOUNDS:
        low = [r for r in ok if r["worst"] < bound - 1e-12]
        what = Counter(f"{r['kind']} k={r['k']} A={round(r['angle'])}" for r in low)
        lines.append(f"worst vertex below {name}: {len(low)}  "
                     + ", ".join(f"{w} x{c}" for w, c in what.most_common()))
    worst = min(ok, key=lambda r: r["worst"])
    lines.append(f"min worst score {worst['worst']:.4f} (seed {worst['seed']}: "
                 f"{worst['kind']}, k={worst['k']}, A={worst['angle']:.1f})")
    lines.append(f"min coarse angle {min(r['min_angle'] for r in ok):.2f}")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--kind", choices=("quality", "hard"), default="quality")
    parser.add_argument("--count", type=int, default=100)
    parser.add_argument("--start", type=int, default=0)
    parser.add_argument("--seeds", type=int, nargs="*")
    parser.add_argument("--graded", action="store_true")
    parser.add_argument("--all", action="store_true", help="list every vertex below sin 50")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    seeds = args.seeds if args.seeds else range(args.start, args.start + args.count)
    rows = []
    for seed in seeds:
        row = measure(args.kind, seed, args.graded)
        rows.append(row)
        if "error" in row:
            print(f"seed {seed}: refused: {row['error']}", file=sys.stderr)
        elif args.all or row["worst"] < 0.72:
            print(f"seed {seed}: worst {row['worst']:.4f} {row['kind']} k={row['k']} "
                  f"A={row['angle']:.1f} v{row['vertex']}  cpu {row['cpu']:.3f}"
                  + (f"  below: {row['below']}" if args.all else ""), file=sys.stderr)
    print(summary(rows))
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
