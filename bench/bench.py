"""Speed and memory benchmark (``make bench``); never part of the tests.

For each case and size it runs one fresh process (so peak RSS is that run's
own) which builds the mesh in memory, times every writer, and measures the
*floor*: the time numpy takes to allocate and fill arrays of the output's
size (the least any mesher must spend).  Then Gmsh's subdivision pipeline
(``Mesh.Algorithm = 6`` + ``Mesh.SubdivisionAlgorithm = 1``, the same split of
triangles into three quads) meshes the same outline at about 1M quads.

Then the writers against meshio's (``writer_rows``) on the 16-sector annulus
ring of ``bench/cases/annulus-ring.yaml`` at 1M and 5M quads: per format, our
writer alone and meshio's writer alone on the same mesh, timed in one process,
and the whole ``quadmesh build`` (a subprocess) against that meshio write.

    python bench/bench.py                 # 1M and 10M quads, Gmsh at 1M, writers
    python bench/bench.py --sizes 1e6,1e7,1e8 --writers vtu,msh
    python bench/bench.py --no-gmsh --json bench.json
    python bench/bench.py --only-writers --writer-sizes 1M
"""

from __future__ import annotations

import argparse
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import quadmesh  # noqa: E402
from gmsh_pipelines import set_pipeline  # noqa: E402
from quadmesh.input.model import Case, Entry  # noqa: E402

CASES = {
    "annulus-16": ROOT / "cases" / "annulus-16.yaml",
    "square-hole-ring8": ROOT / "cases" / "square-hole-ring8.yaml",
    "grid-n2": None,   # many patches: a square of unit cells, two triangles each, n = 2
}
WRITERS = ("vtu", "msh", "inp", "csv")


def grid_case(cells: int) -> Case:
    """``cells`` x ``cells`` unit squares split into two triangles each, n = 2."""
    m = cells + 1
    ids = np.arange(1, m * m + 1, dtype=np.int64).reshape(m, m)
    x, y = np.meshgrid(np.arange(m, dtype=float), np.arange(m, dtype=float))
    a, b = ids[:-1, :-1].ravel(), ids[:-1, 1:].ravel()
    c, d = ids[1:, 1:].ravel(), ids[1:, :-1].ravel()
    n1, n2, n3 = np.concatenate([a, a]), np.concatenate([b, c]), np.concatenate([c, d])
    entry = Entry(kind="fan", n1=n1, n2=n2, n3=n3, cut3=n3, cut4=n3, divisions=2,
                  layers=2, key=("fans", 0))
    return Case(name="grid-n2", divisions=2, point_ids=ids.ravel(),
                point_xy=np.stack([x.ravel(), y.ravel()], axis=1), entries=(entry,))


def case_at(name: str, quads: float) -> Case:
    """The named case refined to about ``quads`` quads."""
    if CASES[name] is None:
        return grid_case(max(1, round(math.sqrt(quads / 6))))
    case = quadmesh.load_case(CASES[name])
    per_n2 = quadmesh.counts(quadmesh.coarse_topology(case)).quads / case.divisions ** 2
    step = case.divisions           # keeps every scaled count even
    n = max(step, step * round(math.sqrt(quads / per_n2) / step))
    return case.with_divisions(n)


def _status_gb(field: str) -> float:
    """A memory figure of this process from /proc (VmRSS, VmHWM), in GB."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) * 1024 / 1e9
    return math.nan


def _reset_peak() -> float:
    """Restart the peak-RSS count (Linux clear_refs 5); return the RSS now."""
    Path("/proc/self/clear_refs").write_text("5")
    return _status_gb("VmRSS")


def floor_seconds(mesh) -> float:
    """Best of three: fill fresh arrays shaped like the mesh's outputs.

    Each try allocates new arrays and keeps the earlier ones alive, so every
    fill pays the first-touch page faults the mesher pays for its outputs
    (refilling freed memory would be several times faster and unfair).
    """
    best, keep = math.inf, []
    for _ in range(3):
        t = time.perf_counter()
        arrays = [np.empty_like(like) for like in (mesh.points, mesh.quads, mesh.patch)]
        for a in arrays:
            a.fill(1)
        best = min(best, time.perf_counter() - t)
        keep.append(arrays)
    return best


def run_one(name: str, quads: float, writers: list[str], folder: Path) -> dict:
    """One measurement (in its own process, see ``--one``)."""
    case = case_at(name, quads)
    base = _reset_peak()
    t0 = time.perf_counter()
    topo = quadmesh.coarse_topology(case)
    t1 = time.perf_counter()
    mesh = quadmesh.refine(topo, max_quads=int(4e8))
    t2 = time.perf_counter()
    mesh_peak = _status_gb("VmHWM") - base
    out_bytes = mesh.points.nbytes + mesh.quads.nbytes + mesh.patch.nbytes
    row = {
        "case": name, "divisions": case.divisions, "patches": topo.n_patches,
        "quads": mesh.n_quads, "nodes": mesh.n_nodes,
        "seconds_topology": t1 - t0, "seconds_refine": t2 - t1,
        "seconds_mesh": t2 - t0, "quads_per_second": mesh.n_quads / (t2 - t0),
        "output_gb": out_bytes / 1e9,
        "peak_mesh_gb": mesh_peak, "writers": {},
    }
    for ext in writers:
        path = folder / f"bench.{ext}"
        t = time.perf_counter()
        quadmesh.write(path, mesh)
        row["writers"][ext] = time.perf_counter() - t
        for p in folder.iterdir():
            p.unlink()
    row["peak_total_gb"] = _status_gb("VmHWM") - base
    row["floor_seconds"] = floor_seconds(mesh)
    row["ratio_to_floor"] = row["seconds_mesh"] / row["floor_seconds"]
    row["refine_ratio_to_floor"] = row["seconds_refine"] / row["floor_seconds"]
    row["peak_over_output"] = mesh_peak / row["output_gb"]
    return row


def gmsh_subdivision(name: str, quads: float) -> dict | None:
    """Gmsh's all-quad subdivision of the same outline, about ``quads`` quads."""
    try:
        import gmsh
    except ImportError:
        return None
    case = case_at(name, 1e4)
    topo = quadmesh.coarse_topology(case)
    loops = _boundary_polygons(topo)
    area = float(topo.patch_areas().sum())
    # triangles of side h: area sqrt(3)/4 h^2 each, three quads per triangle
    h = math.sqrt(3 * area / (quads / 3) / (math.sqrt(3) / 4) / 3)
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        tags = []
        for loop in loops:
            pts = [gmsh.model.geo.addPoint(x, y, 0, h) for x, y in loop]
            lines = [gmsh.model.geo.addLine(pts[i], pts[(i + 1) % len(pts)])
                     for i in range(len(pts))]
            tags.append(gmsh.model.geo.addCurveLoop(lines))
        gmsh.model.geo.addPlaneSurface(tags)
        gmsh.model.geo.synchronize()
        set_pipeline(gmsh, "subdivision")
        t = time.perf_counter()
        gmsh.model.mesh.generate(2)
        seconds = time.perf_counter() - t
        types, elems, _ = gmsh.model.mesh.getElements(2)
        n_quads = sum(len(e) for ty, e in zip(types, elems) if ty == 3)
    finally:
        gmsh.finalize()
    return {"case": name, "quads": n_quads, "seconds": seconds,
            "quads_per_second": n_quads / seconds}


def _boundary_polygons(topo) -> list[list[tuple[float, float]]]:
    """Boundary loops as coordinate lists, the loop with the largest area first."""
    nxt = {int(a): int(b) for a, b in topo.boundary_edges}
    loops, seen = [], set()
    for start in nxt:                      # bench code: a handful of loops
        if start in seen:
            continue
        loop, v = [], start
        while v not in seen:
            seen.add(v)
            loop.append(tuple(topo.vertex_xy[v]))
            v = nxt[v]
        loops.append(loop)

    def area(loop):
        x, y = np.array(loop).T
        return 0.5 * (x * np.roll(y, -1) - np.roll(x, -1) * y).sum()

    return sorted(loops, key=lambda lp: -abs(area(lp)))


# --------------------------------------------------------------------------
# Writers against meshio (issue 15): the ring at 1M and 5M quads

WRITER_CASE = ROOT / "bench" / "cases" / "annulus-ring.yaml"
#: label -> divisions of the ring (layers 3n/4): 985,680 and 4,960,080 quads.
WRITER_SIZES = {"1M": 296, "5M": 664}
#: meshio's writer each of our formats is held against (``.csv``: its Abaqus).
MESHIO_WRITERS = {
    "vtu": ("vtu", {"binary": True, "compression": None}, "binary VTU, uncompressed"),
    "msh": ("gmsh", {"binary": True}, "gmsh 4.1 binary"),
    "inp": ("abaqus", {}, "Abaqus"),
}
WRITER_TARGETS = {"vtu": 1.0, "msh": 2.0, "inp": 0.33, "csv": 0.33}


def _timed(action, reps: int) -> tuple[float, float]:
    """(CPU seconds of this process, wall seconds): the least of ``reps`` runs."""
    cpu = wall = math.inf
    for _ in range(reps):
        c, w = time.process_time(), time.perf_counter()
        action()
        cpu, wall = min(cpu, time.process_time() - c), min(wall, time.perf_counter() - w)
    return cpu, wall


def writers_one(label: str, formats: list[str], reps: int, abaqus_reps: int,
                folder: Path) -> dict:
    """Our writer and meshio's, alone, on the ring's mesh, in this process."""
    import meshio

    result = quadmesh.pipeline(WRITER_CASE, divisions=WRITER_SIZES[label], quality=False)
    mesh = result.mesh
    # meshio gets the bare mesh (3-D points, one quad block, no sets): less
    # than our files carry.  Building it is not timed.
    plain = meshio.Mesh(np.column_stack([mesh.points, np.zeros(mesh.n_nodes)]),
                        [("quad", mesh.quads)])
    row = {"label": label, "quads": mesh.n_quads, "nodes": mesh.n_nodes, "ours": {},
           "meshio": {}}
    for ext in formats:
        path = folder / f"ours.{ext}"
        row["ours"][ext] = _timed(lambda: quadmesh.write(path, mesh), reps)
        row[f"bytes_{ext}"] = sum(p.stat().st_size for p in folder.glob("ours.*"))
        for p in folder.iterdir():
            p.unlink()
    for ext in dict.fromkeys({"csv": "inp"}.get(e, e) for e in formats):
        file_format, options, _ = MESHIO_WRITERS[ext]
        path = folder / f"meshio.{ext}"
        n = abaqus_reps if ext == "inp" else reps
        row["meshio"][ext] = _timed(
            lambda: meshio.write(path, plain, file_format=file_format, **options), n)
        path.unlink()
    return row


def installed_environment() -> dict:
    """The environment of a ``quadmesh`` command as a user runs it: an
    installed package has its bytecode compiled (pip compiles it; here
    ``compileall`` does), and it is read even where PYTHONDONTWRITEBYTECODE is
    set, as on this project's machines, which would otherwise recompile every
    module in every child process (~0.3 s of each command)."""
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(ROOT / "quadmesh")],
                   check=True, env={k: v for k, v in os.environ.items()
                                    if k != "PYTHONDONTWRITEBYTECODE"})
    return {**os.environ, "OMP_NUM_THREADS": "1"}


def whole_build(label: str, ext: str, reps: int, folder: Path) -> dict:
    """``quadmesh build`` of the ring to ``.ext`` in a subprocess: the least wall
    time and CPU time (user + system) of ``reps`` runs, and its --json seconds."""
    env = installed_environment()
    command = [sys.executable, "-m", "quadmesh", "build", str(WRITER_CASE),
               "--divisions", str(WRITER_SIZES[label]), "-o", str(folder / f"build.{ext}"),
               "--json"]
    best = {"wall": math.inf, "cpu": math.inf}
    for _ in range(reps):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t = time.perf_counter()
        proc = subprocess.run(command, capture_output=True, text=True, cwd=ROOT, env=env)
        wall = time.perf_counter() - t
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if proc.returncode:
            raise RuntimeError(f"quadmesh build failed:\n{proc.stderr}")
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        if wall < best["wall"]:
            best["seconds"] = json.loads(proc.stdout)["seconds"]
        best["wall"], best["cpu"] = min(best["wall"], wall), min(best["cpu"], cpu)
        for p in folder.iterdir():
            p.unlink()
    return best


def writer_rows(labels: list[str], formats: list[str], reps: int) -> list[dict]:
    """One fresh process per size for the writers alone, then the builds."""
    rows = []
    for label in labels:
        big = WRITER_SIZES[label] > 400
        abaqus_reps = 1 if big else reps         # meshio's Abaqus: ~10 s a 1M quads
        proc = subprocess.run([sys.executable, __file__, "--writers-one", label,
                               ",".join(formats), str(reps), str(abaqus_reps)],
                              capture_output=True, text=True,
                              env={**os.environ, "OMP_NUM_THREADS": "1"})
        if proc.returncode:
            print(f"writers at {label}: failed\n{proc.stderr}", file=sys.stderr)
            continue
        row = json.loads(proc.stdout)
        row["abaqus_reps"], row["reps"] = abaqus_reps, reps
        with tempfile.TemporaryDirectory(dir=ROOT) as folder:
            row["build"] = {ext: whole_build(label, ext, 1 if big else reps, Path(folder))
                            for ext in formats}
        row["build_reps"] = 1 if big else reps
        rows.append(row)
        print(_writer_text(row), flush=True)
    return rows


def _writer_text(row: dict) -> str:
    lines = [f"writers, annulus ring, {row['quads']:,} quads, {row['nodes']:,} nodes "
             f"(CPU s, least of {row['reps']} runs; meshio's Abaqus {row['abaqus_reps']}, "
             f"whole build {row['build_reps']}; wall s in brackets)",
             f"  {'format':6s} {'ours alone':>17s} {'meshio alone':>17s} {'ratio':>6s}  "
             f"{'whole build':>17s} {'ratio (wall)':>13s} {'goal':>5s}  against  "
             f"| build phases (wall s)"]
    for ext, (cpu, wall) in row["ours"].items():
        against = {"csv": "inp"}.get(ext, ext)
        m_cpu, m_wall = row["meshio"][against]
        b = row["build"][ext]
        phases = " ".join(f"{k} {v:.2f}" for k, v in b["seconds"].items())
        lines.append(
            f"  .{ext:5s} {cpu:8.2f} ({wall:6.2f}) {m_cpu:8.2f} ({m_wall:6.2f}) "
            f"{cpu / m_cpu:6.2f}  {b['cpu']:8.2f} ({b['wall']:6.2f}) {b['cpu'] / m_cpu:6.2f} "
            f"({b['wall'] / m_wall:5.2f}) "
            f"{WRITER_TARGETS[ext]:5.2f}  meshio {MESHIO_WRITERS[against][2]} | {phases}")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", default=",".join(CASES))
    parser.add_argument("--sizes", default="1e6,1e7")
    parser.add_argument("--writers", default=",".join(WRITERS))
    parser.add_argument("--no-gmsh", action="store_true")
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--one", nargs=3, metavar=("CASE", "QUADS", "WRITERS"),
                        help=argparse.SUPPRESS)
    parser.add_argument("--writer-sizes", default=",".join(WRITER_SIZES),
                        help="writers against meshio at these sizes (1M, 5M; '' for none)")
    parser.add_argument("--writer-reps", type=int, default=2)
    parser.add_argument("--only-writers", action="store_true")
    parser.add_argument("--writers-one", nargs=4, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.writers_one:
        from quadmesh._runtime import prefer_small_pages

        prefer_small_pages()                 # as the CLI does
        label, formats, reps, abaqus_reps = args.writers_one
        with tempfile.TemporaryDirectory(dir=ROOT) as folder:
            row = writers_one(label, formats.split(","), int(reps), int(abaqus_reps),
                              Path(folder))
        print(json.dumps(row))
        return 0
    if args.one:
        from quadmesh._runtime import prefer_small_pages

        prefer_small_pages()                 # as the CLI does
        name, quads, writers = args.one
        with tempfile.TemporaryDirectory(dir=ROOT) as folder:
            row = run_one(name, float(quads), [w for w in writers.split(",") if w],
                          Path(folder))
        print(json.dumps(row))
        return 0

    rows, gmsh_rows = [], []
    for name in ([] if args.only_writers else args.cases.split(",")):
        for size in args.sizes.split(","):
            writers = args.writers if float(size) <= 1e7 else "vtu,msh"
            proc = subprocess.run([sys.executable, __file__, "--one", name, size, writers],
                                  capture_output=True, text=True,
                                  env={**os.environ, "OMP_NUM_THREADS": "1"})
            if proc.returncode:
                print(f"{name} at {size}: failed\n{proc.stderr}", file=sys.stderr)
                continue
            row = json.loads(proc.stdout)
            rows.append(row)
            print(_row_text(row), flush=True)
        if not args.no_gmsh:
            g = gmsh_subdivision(name, 1e6)
            if g is not None:
                gmsh_rows.append(g)
                ours = next((r for r in rows if r["case"] == name
                             and 5e5 <= r["quads"] <= 2e6), None)
                speedup = (ours["quads_per_second"] / g["quads_per_second"]) if ours else None
                g["speedup"] = speedup
                print(f"  gmsh subdivision {name}: {g['quads']:,} quads in "
                      f"{g['seconds']:.2f} s ({g['quads_per_second']:,.0f} quads/s)"
                      + (f"; quadmesh is {speedup:,.0f}x faster" if speedup else ""),
                      flush=True)
    labels = [w for w in args.writer_sizes.split(",") if w]
    writers = writer_rows(labels, [w for w in WRITERS if w in args.writers.split(",")],
                          args.writer_reps)
    if args.json:
        args.json.write_text(json.dumps({"quadmesh": rows, "gmsh": gmsh_rows,
                                         "writers": writers}, indent=1))
    return 0


def _row_text(r: dict) -> str:
    writers = " ".join(f"{k} {v:.2f}s" for k, v in r["writers"].items())
    return (f"{r['case']:18s} n={r['divisions']:<5d} {r['quads']:>12,} quads  "
            f"mesh {r['seconds_mesh']:.3f}s (topology {r['seconds_topology']:.3f}s) "
            f"{r['quads_per_second'] / 1e6:.1f}M quads/s  floor {r['floor_seconds']:.3f}s "
            f"ratio {r['ratio_to_floor']:.1f} (refine {r['refine_ratio_to_floor']:.1f})  "
            f"peak {r['peak_mesh_gb']:.2f}GB = {r['peak_over_output']:.2f}x output  "
            f"| {writers} | peak with writers {r['peak_total_gb']:.2f}GB")


if __name__ == "__main__":
    sys.exit(main())
