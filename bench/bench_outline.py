"""Outline-only input against Gmsh's all-quad pipelines (not part of the tests).

The five domains of the quality benchmark, each given by its outline alone
(true circles for the annulus r = 1.25..5 and the quarter plate [0,1]^2 minus
the quarter disc r = 0.3), meshed at about the same number of quads by

- quadmesh: ``domain:`` input with the outline defaults (docs/case-format.md):
  coarse triangulation at ``n * size`` (``n`` chosen by
  ``quadmesh.decompose.auto_divisions``) -> blocks scheme -> nodes bent onto
  the circles -> multilevel smoothing; ``--scheme paper`` for the paper's
  scheme at n = 2 (smoothed too);
- Gmsh "subdivision": ``Mesh.Algorithm = 6`` + ``Mesh.SubdivisionAlgorithm = 1``;
- Gmsh "blossom": ``Mesh.Algorithm = 8`` + ``RecombineAll`` +
  ``Mesh.RecombinationAlgorithm = 3`` (Blossom full-quad);

all measured by quadmesh's own Verdict metrics.  Seconds are CPU time
(``time.process_time``: the machine is shared, wall time is noisy; every run
is single-threaded) of the meshing call(s) only: quadmesh from the outline
data to the smoothed mesh (decomposition included), Gmsh its
``generate(2)`` (no geometry set-up, no file I/O); ``wall`` is wall time.

    python bench/bench_outline.py                  # ~100k quads, every domain
    python bench/bench_outline.py --quads 1000000 --json out.json
    python bench/bench_outline.py --big            # 1M coarse triangles, n = 2
    python bench/bench_outline.py --layers         # a boundary layer on each hole, vs Gmsh
    python bench/bench_outline.py --graded         # sizes at each hole, vs Gmsh
    python bench/bench_outline.py --speed          # graded 1M quads vs uniform

``--graded`` (issue 13): the same domains with a ``sizes`` entry at each hole
(``near: hole-1``; on the quarter plate the arc, ``near: hole``: the issue's
``near: [0, 0]``, the hole's centre, asks for size/10 + 0.2 * 0.3 on the arc,
above ``size``, and refines nothing; README), size/10 and
grow 1.2 at the size of the uniform run; Gmsh's Blossom pipeline gets the
same field (a Distance field on the hole's curves, a Threshold from size/10
at distance 0 to size at distance 0.9 size / 0.2, linear, as background
field).  ``--speed``: a graded mesh of about 1M quads against a uniform one
with the same quad count, CPU seconds of the whole pipeline, min of 3.

``--layers``: a boundary layer on each hole (first = size / 20, ratio 1.2,
8 rows) at the size of the ~QUADS uniform run, against Gmsh's Blossom
recombination (``Mesh.RecombinationAlgorithm = 1``: the full-quad variant
of the other runs would split every row in two) with a ``BoundaryLayer``
field on the hole's curves (``Size`` =
first, ``Ratio``, ``NbLayers`` = 8, ``Thickness`` their sum, ``Quads`` = 1,
the element size calibrated to about the same quad count).  quadmesh's layer
is its layer quads; Gmsh's, the quads whose centroid lies within the layer's
thickness of the hole.  Gmsh's quads are measured counter-clockwise (its
boundary-layer quads come in either orientation); quadmesh's seconds are the
whole pipeline from the outline data, Gmsh's its ``generate(2)``.

``run_quadmesh(name, quads)`` and ``run_gmsh(name, quads, pipeline)`` are
importable (bench_quality.py can call them).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from gmsh_pipelines import set_pipeline  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from quadmesh import case_from_data, coarse_topology, refine  # noqa: E402
from quadmesh.improve.multilevel import smooth_mesh  # noqa: E402
from quadmesh.input.outline import domain_from_data  # noqa: E402
from quadmesh.measure.quality import metrics  # noqa: E402

_HEX = [[0.5 + 0.25 * math.cos(k * math.pi / 3), 0.5 + 0.25 * math.sin(k * math.pi / 3)]
        for k in range(6)]
_PENTAGON = [[math.cos(math.pi / 2 + 2 * math.pi * k / 5),
              math.sin(math.pi / 2 + 2 * math.pi * k / 5)] for k in range(5)]

#: The five domains, as outline input (``domain:`` of a case).
DOMAINS = {
    "square-hole": {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]],
                    "holes": [[[0.25, 0.25], [0.75, 0.25], [0.75, 0.75], [0.25, 0.75]]]},
    "annulus": {"outer": {"circle": {"center": [0, 0], "radius": 5}},
                "holes": [{"circle": {"center": [0, 0], "radius": 1.25}}]},
    "hexagon-hole": {"outer": [[0, 0], [1, 0], [1, 1], [0, 1]], "holes": [_HEX]},
    "pentagon-square-hole": {"outer": _PENTAGON,
                             "holes": [[[-0.25, -0.25], [0.25, -0.25], [0.25, 0.25],
                                        [-0.25, 0.25]]]},
    "quarter-plate": {"outer": [[1, 0], [1, 1], [0, 1],
                                {"arc": {"center": [0, 0], "radius": 0.3,
                                         "start": 90, "end": 0}, "name": "hole"}]},
}
#: What the graded runs refine: each domain's hole (the quarter plate's arc).
HOLE = {name: "hole" if name == "quarter-plate" else "hole-1" for name in DOMAINS}
#: The graded runs' entry: size / GRADED_RATIO at the hole, growing by GRADED_GROW.
GRADED_RATIO = 10.0
GRADED_GROW = 1.2


def _area(name: str) -> float:
    return domain_from_data(DOMAINS[name], 1.0).area()


def _quality(points, quads) -> dict:
    m = metrics(points, quads)
    sj = m.scaled_jacobian
    return {"quads": int(quads.shape[0]), "min_sj": float(sj.min()),
            "mean_sj": float(sj.mean()), "min_angle": float(m.min_angle.min()),
            "max_angle": float(m.max_angle.max()), "inverted": int((sj <= 0).sum())}


def uniform_size(name: str, quads: int) -> float:
    """The outline size that gives about ``quads`` quads uniformly."""
    # equilateral coarse triangles of edge n*size give 3 (n/2)^2 quads of
    # area size^2 / sqrt(3) each, whatever n
    return math.sqrt(math.sqrt(3) * _area(name) / quads)


def graded_sizes(name: str, size: float) -> list:
    """The ``sizes`` list of the graded runs."""
    return [{"near": HOLE[name], "size": size / GRADED_RATIO, "grow": GRADED_GROW}]


def run_quadmesh(name: str, quads: int, *, scheme: str = "blocks",
                 smooth: bool = True, size: float | None = None,
                 graded: bool = False) -> dict:
    """Mesh domain ``name`` from its outline with about ``quads`` quads, as
    ``quadmesh build`` does with the outline defaults (``size`` given: at
    that size; ``graded``: with :func:`graded_sizes`)."""
    size = uniform_size(name, quads) if size is None else size
    data = {"domain": DOMAINS[name], "size": size, "scheme": scheme}
    if graded:
        data["sizes"] = graded_sizes(name, size)
    if not smooth:                       # else the outline default smoothing
        data["smooth"] = False
    import scipy.spatial  # noqa: F401  (imported once, like gmsh: not timed)
    w0, t0 = time.perf_counter(), time.process_time()
    case = case_from_data(data)
    t1 = time.process_time()
    topo = coarse_topology(case)
    mesh = refine(topo)
    t2 = time.process_time()
    report = None
    if case.smooth is not None:
        mesh, report = smooth_mesh(topo, mesh, case.scheme, case.smooth)
    t3, w3 = time.process_time(), time.perf_counter()
    tool = f"quadmesh-{scheme}" + ("+smooth" if report is not None else "") \
        + ("+sizes" if graded else "")
    out = {"tool": tool, "domain": name, "size": size, "divisions": case.divisions,
           "coarse_triangles": topo.n_patches,
           "seconds_decompose": t1 - t0, "seconds_mesh": t2 - t1,
           "seconds_smooth": None if report is None else t3 - t2,
           "seconds": t3 - t0, "wall": w3 - w0}
    out.update(_quality(mesh.points, mesh.quads))
    return out


def layered_domain(name: str, size: float) -> dict:
    """Outline data of domain ``name`` with a boundary layer on its hole (the
    quarter plate's arc, named ``hole`` here): first = size / 20, ratio 1.2,
    8 rows (the issue's target: min SJ >= 0.5 in the layer)."""
    import copy

    dom = copy.deepcopy(DOMAINS[name])
    along = "hole-1"
    if name == "quarter-plate":
        dom["outer"][3] = {"arc": dom["outer"][3]["arc"], "name": "hole"}
        along = "hole"
    return {"domain": dom, "size": size,
            "boundary_layers": [{"along": along, "first": size / LAYER_FIRST,
                                 "ratio": LAYER_RATIO, "count": LAYER_COUNT}]}


def run_layers(name: str, quads: int) -> dict:
    """``run_quadmesh`` with a boundary layer on the hole (:func:`layered_domain`),
    through the pipeline; the layer's own quality and CPU time."""
    from quadmesh.refinement.mesher import counts
    from quadmesh.pipeline import pipeline
    from quadmesh.measure.quality import scaled_jacobian

    size = math.sqrt(math.sqrt(3) * _area(name) / quads)
    import scipy.spatial  # noqa: F401
    t0 = time.process_time()
    case = case_from_data(layered_domain(name, size))
    result = pipeline(case, quality=False)
    seconds = time.process_time() - t0
    mesh = result.mesh
    interior = counts(result.topology).quads
    sj = scaled_jacobian(mesh.points, mesh.quads)
    out = {"tool": "quadmesh+layers", "domain": name, "size": size,
           "divisions": case.divisions, "seconds": seconds,
           "seconds_layers": result.seconds.get("layers"),
           "layer_quads": mesh.n_quads - interior,
           "layer_min_sj": float(sj[interior:].min()),
           "layer_mean_sj": float(sj[interior:].mean())}
    out.update(_quality(mesh.points, mesh.quads))
    return out


# --------------------------------------------------------------------------
# Gmsh


def _gmsh_geometry(gmsh, name: str) -> list:
    """The outline as Gmsh geo-kernel curves (arcs cut below 180 degrees);
    returns the curve tags of the hole (:data:`HOLE`)."""
    geo = gmsh.model.geo
    loops = []
    hole = []
    for loop in domain_from_data(DOMAINS[name], 1.0).loops:
        curves = []
        first = None
        prev = None
        loop_index = len(loops)
        for s in loop.segments:
            before = len(curves)
            def point(xy):
                return geo.addPoint(float(xy[0]), float(xy[1]), 0.0)
            if prev is None:
                prev = first = point(s.start)
            if s.kind == "line":
                end = first if s is loop.segments[-1] else point(s.end)
                curves.append(geo.addLine(prev, end))
                prev = end
            else:
                pieces = max(1, math.ceil(abs(s.theta1 - s.theta0) / (math.pi / 2) - 1e-9))
                c = point(s.center)
                for k in range(1, pieces + 1):
                    last = s is loop.segments[-1] and k == pieces
                    end = first if last else point(s.at(np.array([k / pieces]))[0])
                    curves.append(geo.addCircleArc(prev, c, end))
                    prev = end
            if (s.name == HOLE[name]) or (HOLE[name] == f"hole-{loop_index}"):
                hole += curves[before:]
        loops.append(geo.addCurveLoop(curves))
    geo.addPlaneSurface(loops)
    geo.synchronize()
    return hole


def _gmsh_size_field(gmsh, hole: list, size: float) -> None:
    """quadmesh's graded field as Gmsh fields: h = min(size, size / 10 + 0.2 d)."""
    small = size / GRADED_RATIO
    f = gmsh.model.mesh.field
    dist = f.add("Distance")
    f.setNumbers(dist, "CurvesList", hole)
    f.setNumber(dist, "Sampling", 400)
    thr = f.add("Threshold")
    f.setNumber(thr, "InField", dist)
    f.setNumber(thr, "SizeMin", small)
    f.setNumber(thr, "SizeMax", size)
    f.setNumber(thr, "DistMin", 0.0)
    f.setNumber(thr, "DistMax", (size - small) / (GRADED_GROW - 1))
    f.setAsBackgroundMesh(thr)


def _gmsh_boundary_layer(gmsh, hole: list, first: float, ratio: float, count: int) -> None:
    """Gmsh's BoundaryLayer field on the hole's curves: ``count`` quad rows from
    ``first`` growing by ``ratio`` (Thickness: their sum, so Gmsh stops there)."""
    f = gmsh.model.mesh.field
    bl = f.add("BoundaryLayer")
    f.setNumbers(bl, "CurvesList", hole)
    f.setNumber(bl, "Size", first)
    f.setNumber(bl, "Ratio", ratio)
    f.setNumber(bl, "NbLayers", count)
    f.setNumber(bl, "Thickness", first * sum(ratio ** i for i in range(count)))
    f.setNumber(bl, "Quads", 1)
    f.setAsBoundaryLayer(bl)


def _gmsh_mesh(name: str, size: float, pipeline: str, graded: bool = False,
               layer: tuple | None = None):
    import gmsh

    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        gmsh.model.add(name)
        hole = _gmsh_geometry(gmsh, name)
        if layer is not None:
            _gmsh_boundary_layer(gmsh, hole, *layer)
        if graded:
            _gmsh_size_field(gmsh, hole, size)
            gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        else:
            gmsh.option.setNumber("Mesh.MeshSizeMin", size)
            gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
        gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
        gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
        set_pipeline(gmsh, pipeline)
        if layer is not None and pipeline == "blossom":
            # Blossom without the full-quad subdivision: the layer's rows as
            # the field gives them (full-quad would split every row in two)
            gmsh.option.setNumber("Mesh.RecombinationAlgorithm", 1)
        w0, t0 = time.perf_counter(), time.process_time()
        gmsh.model.mesh.generate(2)
        seconds, wall = time.process_time() - t0, time.perf_counter() - w0
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        order = np.argsort(tags)
        index = np.empty(int(tags.max()) + 1, dtype=np.int64)
        index[tags[order]] = np.arange(tags.size)
        points = xyz.reshape(-1, 3)[order, :2]
        types, _, nodes = gmsh.model.mesh.getElements(2)
        quads = [n.reshape(-1, 4) for t, n in zip(types, nodes) if t == 3]
        others = sum(n.size for t, n in zip(types, nodes) if t != 3)
        quads = index[np.concatenate(quads).astype(np.int64)] if quads else \
            np.zeros((0, 4), dtype=np.int64)
    finally:
        gmsh.finalize()
    if layer is not None:
        # Gmsh writes its boundary-layer quads in either orientation: measure
        # them counter-clockwise
        from quadmesh.mesh import signed_areas
        cw = signed_areas(points, quads) < 0
        quads[cw] = quads[cw][:, ::-1]
    return points, quads, (seconds, wall), others


def run_gmsh_graded(name: str, size: float, pipeline: str = "blossom") -> dict:
    """Gmsh's ``pipeline`` with the graded runs' field at ``size``."""
    points, q, (seconds, wall), others = _gmsh_mesh(name, size, pipeline, graded=True)
    out = {"tool": f"gmsh-{pipeline}+field", "domain": name, "size": size,
           "seconds": seconds, "wall": wall, "non_quads": int(others)}
    out.update(_quality(points, q))
    return out


#: The layer runs' rows: first = size / LAYER_FIRST, ratio, count.
LAYER_FIRST, LAYER_RATIO, LAYER_COUNT = 20.0, 1.2, 8


def distance_to_hole(name: str, xy: np.ndarray) -> np.ndarray:
    """(K,) distance of points ``xy`` (K, 2) from domain ``name``'s hole
    (:data:`HOLE`; arcs as a polyline of 0.1-degree pieces)."""
    walls = []
    for li, loop in enumerate(domain_from_data(DOMAINS[name], 1.0).loops):
        for s in loop.segments:
            if HOLE[name] in (s.name, f"hole-{li}"):
                k = 2 if s.kind == "line" else \
                    max(2, int(math.degrees(abs(s.theta1 - s.theta0)) * 10))
                walls.append(s.at(np.linspace(0, 1, k)))
    d = np.full(xy.shape[0], np.inf)
    for w in walls:                                   # a handful of walls
        a, b = w[:-1], w[1:]
        for lo in range(0, xy.shape[0], 2000):        # chunks of points
            p = xy[lo:lo + 2000, None, :]
            ab = b - a
            t = np.clip(((p - a) * ab).sum(-1) / (ab * ab).sum(-1), 0, 1)
            near = a + t[..., None] * ab
            d[lo:lo + 2000] = np.minimum(d[lo:lo + 2000],
                                         np.hypot(*(p - near).transpose(2, 0, 1)).min(1))
    return d


def run_gmsh_layers(name: str, quads: int) -> dict:
    """Gmsh's Blossom pipeline with a BoundaryLayer field on the hole, the rows
    of :func:`layered_domain` (first = size / 20, ratio 1.2, 8 rows) at the
    quadmesh run's ``size``, the element size calibrated to about ``quads``
    quads.  Its layer: the quads whose centroid is within the layer's
    thickness of the hole."""
    size = uniform_size(name, quads)
    layer = (size / LAYER_FIRST, LAYER_RATIO, LAYER_COUNT)
    guess = math.sqrt(_area(name) / quads) * 1.3
    trial = guess * math.sqrt(max(1.0, quads / 20_000))
    _, q, _, _ = _gmsh_mesh(name, trial, "blossom", layer=layer)
    h = trial * math.sqrt(q.shape[0] / quads)
    points, q, (seconds, wall), others = _gmsh_mesh(name, h, "blossom", layer=layer)
    T = layer[0] * sum(layer[1] ** i for i in range(layer[2]))
    inside = distance_to_hole(name, points[q].mean(axis=1)) < T
    from quadmesh.measure.quality import scaled_jacobian
    sj = scaled_jacobian(points, q)
    out = {"tool": "gmsh-blossom+BoundaryLayer", "domain": name, "size": h,
           "first": layer[0], "seconds": seconds, "wall": wall, "non_quads": int(others),
           "layer_quads": int(inside.sum()),
           "layer_min_sj": float(sj[inside].min()) if inside.any() else float("nan"),
           "layer_mean_sj": float(sj[inside].mean()) if inside.any() else float("nan")}
    out.update(_quality(points, q))
    return out


def speed(name: str, quads: int = 1_000_000, repeats: int = 3) -> dict:
    """CPU seconds (min of ``repeats``) of a graded build of about ``quads``
    quads against a uniform one with the same quad count."""
    trial = uniform_size(name, quads) * 3
    probe = run_quadmesh(name, quads, size=trial, graded=True)
    # quads scale as 1 / size^2 (the graded zone with them)
    size = trial * math.sqrt(probe["quads"] / quads)
    graded = [run_quadmesh(name, quads, size=size, graded=True) for _ in range(repeats)]
    # the closed form misses the uniform count by up to 15 % (boundary bands):
    # one probe, then the size rescaled to the graded count
    same = uniform_size(name, graded[0]["quads"])
    probe = run_quadmesh(name, quads, size=same)
    same *= math.sqrt(probe["quads"] / graded[0]["quads"])
    uniform = [run_quadmesh(name, quads, size=same) for _ in range(repeats)]
    g = min(graded, key=lambda r: r["seconds"])
    u = min(uniform, key=lambda r: r["seconds"])
    # a uniform count is a step function of the size (n changes with it), so
    # the counts still differ a little: the per-quad ratio compares like for like
    return {"domain": name, "graded": g, "uniform": u,
            "ratio": g["seconds"] / u["seconds"],
            "ratio_per_quad": (g["seconds"] / g["quads"]) / (u["seconds"] / u["quads"])}


def run_gmsh(name: str, quads: int, pipeline: str) -> dict:
    """Gmsh's ``pipeline`` ('subdivision' or 'blossom') at about ``quads`` quads."""
    # calibrate the element size on a coarse run (quads scale as 1 / size^2)
    guess = math.sqrt(_area(name) / quads) * (1.0 if pipeline == "subdivision" else 1.3)
    trial = guess * math.sqrt(max(1.0, quads / 20_000))
    _, q, _, _ = _gmsh_mesh(name, trial, pipeline)
    size = trial * math.sqrt(q.shape[0] / quads)
    points, q, (seconds, wall), others = _gmsh_mesh(name, size, pipeline)
    out = {"tool": f"gmsh-{pipeline}", "domain": name, "size": size,
           "seconds": seconds, "wall": wall, "non_quads": int(others)}
    out.update(_quality(points, q))
    return out


# --------------------------------------------------------------------------


def _row(r: dict) -> str:
    return (f"{r['domain']:22s} {r['tool']:18s} {r['quads']:9,d} "
            f"{r['min_sj']:7.3f} {r['mean_sj']:7.3f} "
            f"{r['min_angle']:6.1f}-{r['max_angle']:5.1f} {r['seconds']:8.2f}")


def _goal(q: dict, blossom: dict) -> str:
    """The issue's goal for one domain: min SJ >= Blossom's, mean >= 0.95, in
    less than a tenth of Blossom's time."""
    checks = [("min", q["min_sj"] >= blossom["min_sj"]), ("mean", q["mean_sj"] >= 0.95),
              ("time", 10 * q["seconds"] < blossom["seconds"])]
    return ("goal: " + ", ".join(f"{k} {'ok' if ok else 'MISSED'}" for k, ok in checks)
            + f" (time ratio {blossom['seconds'] / max(q['seconds'], 1e-9):.1f}x)")


def big(triangles: int = 1_000_000) -> dict:
    """Decompose the square-with-hole into about ``triangles`` coarse triangles
    and mesh it at n = 2: how long each stage takes."""
    area = _area("square-hole")
    size = math.sqrt(area / (math.sqrt(3) * triangles))
    t0 = time.perf_counter()
    case = case_from_data({"domain": DOMAINS["square-hole"], "size": size,
                           "scheme": "paper", "smooth": False})
    t1 = time.perf_counter()
    topo = coarse_topology(case)
    t2 = time.perf_counter()
    mesh = refine(topo)
    t3 = time.perf_counter()
    return {"coarse_triangles": topo.n_patches, "quads": mesh.n_quads,
            "seconds_decompose": t1 - t0, "seconds_topology": t2 - t1,
            "seconds_refine": t3 - t2}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quads", type=int, default=100_000)
    parser.add_argument("--domains", nargs="*", default=list(DOMAINS))
    parser.add_argument("--scheme", choices=("blocks", "paper"), default="blocks",
                        help="quadmesh's scheme (blocks: the outline default)")
    parser.add_argument("--no-smooth", action="store_true")
    parser.add_argument("--no-gmsh", action="store_true")
    parser.add_argument("--no-blossom", action="store_true")
    parser.add_argument("--big", action="store_true",
                        help="only time 1M coarse triangles at n = 2")
    parser.add_argument("--layers", action="store_true",
                        help="a boundary layer on each hole (first = size/20, ratio "
                             "1.2, 8 rows), against Gmsh Blossom with a BoundaryLayer "
                             "field of the same rows")
    parser.add_argument("--graded", action="store_true",
                        help="a sizes entry at each hole (size/10, grow 1.2), against "
                             "Gmsh Blossom with the same size field")
    parser.add_argument("--speed", action="store_true",
                        help="only time graded ~QUADS (default 1M) against uniform")
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args(argv)
    if args.layers:
        print(f"{'domain':22s} {'tool':28s} {'quads':>9s} {'layer':>7s} {'minSJ':>7s} "
              f"{'meanSJ':>7s} {'layer minSJ':>11s} {'layer mean':>10s} {'seconds':>8s} "
              f"{'non-quads':>9s} {'inverted':>8s}")
        rows = []
        for name in args.domains:
            runs = [lambda: run_layers(name, args.quads)]
            if not args.no_gmsh:
                runs.append(lambda: run_gmsh_layers(name, args.quads))
            for run in runs:
                r = run()
                rows.append(r)
                print(f"{r['domain']:22s} {r['tool']:28s} {r['quads']:9,d} "
                      f"{r['layer_quads']:7,d} {r['min_sj']:7.3f} {r['mean_sj']:7.3f} "
                      f"{r['layer_min_sj']:11.3f} {r['layer_mean_sj']:10.3f} "
                      f"{r['seconds']:8.2f} {r.get('non_quads', 0):9,d} "
                      f"{r['inverted']:8,d}", flush=True)
        if args.json:
            args.json.write_text(json.dumps(rows, indent=1))
        return 0
    if args.big:
        result = big()
        print(json.dumps(result, indent=1))
        return 0
    if args.speed:
        quads = args.quads if "--quads" in (argv or sys.argv) else 1_000_000
        results = []
        for name in args.domains:
            r = speed(name, quads)
            results.append(r)
            print(f"{name:22s} graded {r['graded']['quads']:9,d} quads "
                  f"{r['graded']['seconds']:6.2f} s (decompose "
                  f"{r['graded']['seconds_decompose']:.2f})  uniform "
                  f"{r['uniform']['quads']:9,d} quads {r['uniform']['seconds']:6.2f} s "
                  f"(decompose {r['uniform']['seconds_decompose']:.2f})  "
                  f"ratio {r['ratio']:.2f}, per quad {r['ratio_per_quad']:.2f}", flush=True)
        if args.json:
            args.json.write_text(json.dumps(results, indent=1))
        return 0
    if args.graded:
        rows = []
        print(f"{'domain':22s} {'tool':26s} {'quads':>9s} {'minSJ':>7s} {'meanSJ':>7s} "
              f"{'angles':>12s} {'seconds':>8s}  inverted")
        for name in args.domains:
            size = uniform_size(name, args.quads)
            runs = [lambda: run_quadmesh(name, args.quads, size=size, graded=True)]
            if not args.no_gmsh:
                runs.append(lambda: run_gmsh_graded(name, size))
            for run in runs:
                r = run()
                rows.append(r)
                print(_row(r).replace(f"{r['tool']:18s}", f"{r['tool']:26s}")
                      + f"  {r['inverted']}", flush=True)
            q = rows[-len(runs)]
            ok = q["min_sj"] >= 0.70 and q["mean_sj"] >= 0.95 and q["inverted"] == 0
            print(f"  goal (min SJ >= 0.70, mean >= 0.95, none inverted): "
                  f"{'ok' if ok else 'MISSED'}", flush=True)
        if args.json:
            args.json.write_text(json.dumps(rows, indent=1))
        return 0
    rows = []
    print(f"{'domain':22s} {'tool':18s} {'quads':>9s} {'minSJ':>7s} {'meanSJ':>7s} "
          f"{'angles':>12s} {'seconds':>8s}")
    for name in args.domains:
        runs = [lambda: run_quadmesh(name, args.quads, scheme=args.scheme,
                                     smooth=not args.no_smooth)]
        if not args.no_gmsh:
            runs.append(lambda: run_gmsh(name, args.quads, "subdivision"))
            if not args.no_blossom:
                runs.append(lambda: run_gmsh(name, args.quads, "blossom"))
        mine = None
        for run in runs:
            r = run()
            rows.append(r)
            print(_row(r), flush=True)
            mine = mine or r
            if r["tool"] == "gmsh-blossom":
                print("  " + _goal(mine, r), flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
