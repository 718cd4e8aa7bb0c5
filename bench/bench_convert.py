"""Conversion speed and memory (``make bench`` runs it after bench.py).

``quadmesh convert`` of a Gmsh-made triangle mesh (a 2 x 1 plate with a
hole, physical groups on the surface and two curves, about 1M triangles,
binary MSH 4.1) into about 3M quads written as binary MSH 4.1 -- and of a
random one (a Delaunay triangulation of jittered grid points, nodes and
triangles shuffled) -- against

* meshio alone: ``meshio.read`` of the input plus ``meshio.write`` of the
  output quads (binary MSH 4.1) -- the goal is at most 2x this;
* Gmsh's subdivision of the same triangles: ``gmsh.open`` the input,
  ``Mesh.SubdivisionAlgorithm = 1``, ``gmsh.model.mesh.refine()`` (each
  triangle split into three quads, as the paper's n = 2), binary write.

Times are CPU seconds of one process (``time.process_time``: the machine
is shared, wall time is noise), the minimum of ``--repeat`` runs, quadmesh
and meshio interleaved in one process.  Memory is the peak RSS above the
baseline of a fresh process that converts once, against the output arrays
(points, quads, patch).  A cProfile (CPU timer) of one conversion follows.
The quality summary that ``quadmesh convert`` adds by default (without
``--no-quality``) is timed on its own, and so is the start-up of a fresh
interpreter importing ``quadmesh.cli`` (and, for scale, ``meshio``), and
the topology's numpy bound (one sort of the packed side keys and the
gathers after it, :func:`run_bound`) on the same triangles.

    python bench/bench_convert.py                  # ~1M triangles, both inputs
    python bench/bench_convert.py --input random --triangles 2e5 --repeat 3 --json c.json

The inputs are made once (Gmsh: about a minute at 1M triangles) and kept in
``out/bench-convert/``.
"""

from __future__ import annotations

import argparse
import cProfile
import io as text_io
import json
import math
import os
import pstats
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

CPU = time.process_time


def make_input(path: Path, triangles: float) -> None:
    """Mesh the plate with Gmsh into about ``triangles`` triangles (binary 4.1)."""
    import gmsh

    area = 2.0 - math.pi * 0.2 ** 2
    h = math.sqrt(area / triangles / (math.sqrt(3) / 4))
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.option.setNumber("General.NumThreads", 1)
        occ = gmsh.model.occ
        occ.cut([(2, occ.addRectangle(0, 0, 0, 2, 1))], [(2, occ.addDisk(1, 0.5, 0, 0.2, 0.2))])
        occ.synchronize()
        gmsh.model.addPhysicalGroup(2, [t for _, t in gmsh.model.getEntities(2)], name="Plate")
        hole, left = [], []
        for _, t in gmsh.model.getEntities(1):
            x, y, _ = occ.getCenterOfMass(1, t)
            if abs(x - 1) < 1e-9 and abs(y - 0.5) < 1e-9:
                hole.append(t)
            elif abs(x) < 1e-9:
                left.append(t)
        gmsh.model.addPhysicalGroup(1, hole, name="Hole")
        gmsh.model.addPhysicalGroup(1, left, name="Left")
        gmsh.option.setNumber("Mesh.MeshSizeMin", h)
        gmsh.option.setNumber("Mesh.MeshSizeMax", h)
        gmsh.option.setNumber("Mesh.Algorithm", 5)
        gmsh.model.mesh.generate(2)
        gmsh.option.setNumber("Mesh.Binary", 1)
        gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
        path.parent.mkdir(parents=True, exist_ok=True)
        temp = path.with_suffix(".part.msh")
        gmsh.write(str(temp))
        os.replace(temp, path)
    finally:
        gmsh.finalize()


def make_random_input(path: Path, triangles: float, seed: int = 1) -> None:
    """A Delaunay triangulation of jittered grid points in a shuffled order
    (node and triangle numbers in no order at all), binary MSH 4.1 by meshio."""
    import meshio
    import numpy as np
    from scipy.spatial import Delaunay

    rng = np.random.default_rng(seed)
    cells = max(2, round(math.sqrt(triangles / 2)))
    x, y = np.meshgrid(np.arange(cells + 1, dtype=float), np.arange(cells + 1, dtype=float))
    inner = (x > 0) & (x < cells) & (y > 0) & (y < cells)
    x[inner] += rng.uniform(-0.3, 0.3, inner.sum())
    y[inner] += rng.uniform(-0.3, 0.3, inner.sum())
    points = np.stack([x.ravel(), y.ravel()], axis=1)[rng.permutation(x.size)]
    tri = Delaunay(points).simplices
    tri = tri[rng.permutation(tri.shape[0])]
    path.parent.mkdir(parents=True, exist_ok=True)
    temp = path.with_suffix(".part.msh")
    meshio.write(temp, meshio.Mesh(points, [("triangle", tri)]), file_format="gmsh",
                 binary=True)
    os.replace(temp, path)


def _convert(source: Path, out: Path):
    """One conversion as ``quadmesh convert SOURCE -o OUT --no-quality`` runs it:
    the CPU seconds of its three steps, and the result."""
    from quadmesh.input.convert import load_mesh_case
    from quadmesh.topology.convert import mesh_topology
    from quadmesh.pipeline import pipeline

    t0 = CPU()
    case = load_mesh_case(source)
    t1 = CPU()
    topo = mesh_topology(case)
    t2 = CPU()
    result = pipeline(topo, quality=False, outputs=[out])
    t3 = CPU()
    return {"read": t1 - t0, "topology": t2 - t1, "pipeline": t3 - t2,
            "total": t3 - t0}, result


def _quality_seconds(mesh) -> float:
    """CPU seconds of the quality summary the default ``quadmesh convert``
    (without ``--no-quality``) adds to the conversion."""
    from quadmesh.measure.quality import summary_of_mesh

    t = CPU()
    summary_of_mesh(mesh)
    return CPU() - t


def run_wall(source: Path, repeat: int, folder: Path) -> dict:
    """Wall seconds (min of ``repeat``, interleaved) of the default command's
    pipeline -- ``quadmesh convert SOURCE -o OUT``, its quality summary on
    (computed beside the write on a machine with two cores or more) -- and of
    meshio's read of the input plus write of the quads; CPU seconds of both
    too (the summary's thread adds its CPU to the process's)."""
    import meshio
    from quadmesh.pipeline import _cores, pipeline

    best: dict[str, float] = {}

    def keep(key, value):
        best[key] = min(best.get(key, math.inf), value)

    synced = os.fsync
    for _ in range(repeat):
        # the output is fsynced before it replaces the target (a crash never
        # leaves a truncated mesh); meshio does not sync, so time it both ways
        os.fsync = lambda fd: None
        try:
            t = time.perf_counter()
            pipeline(source, convert=True, outputs=[folder / "quadmesh.msh"])
            keep("quadmesh_wall_unsynced", time.perf_counter() - t)
        finally:
            os.fsync = synced
        t, c = time.perf_counter(), CPU()
        result = pipeline(source, convert=True, outputs=[folder / "quadmesh.msh"])
        keep("quadmesh_wall", time.perf_counter() - t)
        keep("quadmesh_cpu", CPU() - c)
        keep("quality_wait", result.seconds.get("quality", 0.0))
        quads_out = meshio.Mesh(result.mesh.points, [("quad", result.mesh.quads)])
        del result
        t, c = time.perf_counter(), CPU()
        meshio.read(source)
        meshio.write(folder / "meshio.msh", quads_out, file_format="gmsh", binary=True)
        keep("meshio_wall", time.perf_counter() - t)
        keep("meshio_cpu", CPU() - c)
        del quads_out
    best["ratio_wall"] = best["quadmesh_wall"] / best["meshio_wall"]
    best["ratio_wall_unsynced"] = best["quadmesh_wall_unsynced"] / best["meshio_wall"]
    best["cores"] = _cores()
    best["load"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else math.nan
    return best


def run_startup(repeat: int) -> dict:
    """CPU seconds (user + system, min of ``repeat``) of fresh interpreters
    that only import: nothing, meshio, and quadmesh's command line (both
    from compiled bytecode, as installed packages are)."""
    import resource

    from bench import installed_environment      # bench/bench.py: compiled bytecode

    env = installed_environment()
    best = {}
    for what, code in (("python", "pass"), ("meshio", "import meshio"),
                       ("quadmesh.cli", "import quadmesh.cli")):
        for _ in range(repeat):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT, env=env)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
            best[what] = min(best.get(what, math.inf), cpu)
    return best


def run_times(source: Path, repeat: int, folder: Path) -> dict:
    """Min CPU seconds of quadmesh's conversion and of meshio's read and write."""
    import meshio

    best: dict[str, float] = {}

    def keep(key, value):
        best[key] = min(best.get(key, math.inf), value)

    out = folder / "quadmesh.msh"
    for _ in range(repeat):
        t = CPU()
        mesh_in = meshio.read(source)
        keep("meshio_read", CPU() - t)
        del mesh_in
        seconds, result = _convert(source, out)
        for key, value in seconds.items():
            keep(key, value)
        mesh = result.mesh
        keep("quality", _quality_seconds(mesh))
        quads_out = meshio.Mesh(mesh.points, [("quad", mesh.quads)])
        t = CPU()
        meshio.write(folder / "meshio.msh", quads_out, file_format="gmsh", binary=True)
        keep("meshio_write", CPU() - t)
        facts = {"triangles": result.topology.n_patches, "quads": mesh.n_quads,
                 "nodes": mesh.n_nodes, "wall_phases": result.seconds,
                 "output_mb": out.stat().st_size / 1e6}
        del result, mesh, quads_out
    best["meshio"] = best["meshio_read"] + best["meshio_write"]
    best["ratio"] = best["total"] / best["meshio"]
    best["ratio_with_quality"] = (best["total"] + best["quality"]) / best["meshio"]
    return {**facts, "cpu": best}


def run_memory(source: Path, folder: Path) -> dict:
    """Peak RSS of one conversion in this (fresh) process, against its outputs."""
    import quadmesh.input.convert
    import quadmesh.pipeline  # noqa: F401
    import meshio  # noqa: F401

    Path("/proc/self/clear_refs").write_text("5")
    base = _status_gb("VmRSS")
    _, result = _convert(source, folder / "quadmesh.msh")
    peak = _status_gb("VmHWM") - base
    mesh = result.mesh
    out = (mesh.points.nbytes + mesh.quads.nbytes + mesh.patch.nbytes) / 1e9
    return {"peak_gb": peak, "output_gb": out, "peak_over_output": peak / out}


def run_profile(source: Path, folder: Path, top: int = 14) -> str:
    """cProfile (CPU timer) of one conversion, the top entries by own time."""
    _convert(source, folder / "quadmesh.msh")           # warm the caches
    profile = cProfile.Profile(CPU)
    profile.runcall(_convert, source, folder / "quadmesh.msh")
    text = text_io.StringIO()
    pstats.Stats(profile, stream=text).sort_stats("tottime").print_stats(top)
    lines = text.getvalue().splitlines()
    start = next(i for i, line in enumerate(lines) if "ncalls" in line)
    return "\n".join(line.replace(str(ROOT) + "/", "") for line in lines[start - 2:])


def run_bound(source: Path, repeat: int, folder: Path) -> dict:
    """The numpy bound of the topology, measured alone on the same triangles
    (CPU seconds, min of ``repeat``): the side keys packed with their payload
    and sorted once, the edge starts read off, the first and last side of
    every edge gathered and scattered into the patches' edge table, and the
    corner coordinates gathered for the areas -- what any many-patch topology
    must do, with nothing checked."""
    import numpy as np
    from quadmesh.input.convert import load_mesh_case
    from quadmesh.topology.convert import mesh_topology

    topo = mesh_topology(load_mesh_case(source))
    corners = np.ascontiguousarray(topo.corners[:, :3])
    x, y = (np.ascontiguousarray(topo.vertex_xy[:, c]) for c in (0, 1))
    n_p, n_v = corners.shape[0], topo.vertex_ids.size
    bits, side_bits = int(n_v - 1).bit_length(), int(4 * n_p - 1).bit_length()
    del topo
    best: dict[str, float] = {}
    for _ in range(repeat):
        t0 = CPU()
        keys = np.empty(3 * n_p, dtype=np.int64)
        for j, k in enumerate((0, 1, 3)):                # a triangle's real sides
            a, b = corners[:, j], corners[:, (j + 1) % 3]
            key = keys[j * n_p:(j + 1) * n_p]
            np.minimum(a, b, out=key)
            key <<= bits
            key |= np.maximum(a, b)
            key <<= side_bits
            key |= np.arange(k, 4 * n_p, 4)
        t1 = CPU()
        keys.sort()
        t2 = CPU()
        side = (keys & ((1 << side_bits) - 1)).astype(np.int32)
        keys >>= side_bits
        first = np.empty(keys.size, dtype=bool)
        first[0] = True
        np.not_equal(keys[1:], keys[:-1], out=first[1:])
        last = np.empty_like(first)
        last[:-1], last[-1] = first[1:], True
        f, l = side[first], side[last]
        table = np.empty(4 * n_p, dtype=np.int32)
        index = np.arange(f.size, dtype=np.int32)
        table[f] = index
        table[l] = index
        t3 = CPU()
        for k in range(3):
            i = corners[:, k].astype(np.intp)
            x.take(i), y.take(i)
        t4 = CPU()
        for key, value in (("keys", t1 - t0), ("sort", t2 - t1), ("edges", t3 - t2),
                           ("area_gathers", t4 - t3), ("total", t4 - t0)):
            best[key] = min(best.get(key, math.inf), value)
        del keys, side, first, last, f, l, table, index
    return best


def run_gmsh(source: Path, repeat: int, folder: Path) -> dict | None:
    """Gmsh's subdivision of the same triangles: open, refine, binary write."""
    try:
        import gmsh
    except ImportError:
        return None
    best: dict[str, float] = {}
    for _ in range(repeat):
        gmsh.initialize()
        try:
            gmsh.option.setNumber("General.Terminal", 0)
            gmsh.option.setNumber("General.NumThreads", 1)
            t0 = CPU()
            gmsh.open(str(source))
            t1 = CPU()
            gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1)
            gmsh.model.mesh.refine()
            t2 = CPU()
            gmsh.option.setNumber("Mesh.Binary", 1)
            gmsh.option.setNumber("Mesh.MshFileVersion", 4.1)
            gmsh.write(str(folder / "gmsh.msh"))
            t3 = CPU()
            types, elements, _ = gmsh.model.mesh.getElements(2)
            quads = sum(len(e) for ty, e in zip(types, elements) if ty == 3)
        finally:
            gmsh.finalize()
        for key, value in (("read", t1 - t0), ("refine", t2 - t1), ("write", t3 - t2),
                           ("total", t3 - t0)):
            best[key] = min(best.get(key, math.inf), value)
    return {"quads": quads, "cpu": best}


def _status_gb(field: str) -> float:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1]) * 1024 / 1e9
    return math.nan


def _child(what: str, source: Path, repeat: int) -> dict | str:
    proc = subprocess.run([sys.executable, __file__, "--one", what, str(source), str(repeat)],
                          capture_output=True, text=True,
                          env={**os.environ, "OMP_NUM_THREADS": "1"})
    if proc.returncode:
        raise SystemExit(f"bench_convert {what} failed:\n{proc.stderr}")
    return json.loads(proc.stdout)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--triangles", type=float, default=1e6)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--input", choices=("plate", "random", "both"), default="both",
                        help="the Gmsh-made plate, a shuffled random Delaunay mesh, or both")
    parser.add_argument("--no-gmsh", action="store_true")
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--one", nargs=3, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.one:
        what, source, repeat = args.one
        from quadmesh._runtime import prefer_small_pages

        prefer_small_pages()                 # as the CLI does
        with tempfile.TemporaryDirectory(dir=ROOT) as folder:
            run = {"times": run_times, "gmsh": run_gmsh, "bound": run_bound,
                   "wall": run_wall}.get(what)
            if run is not None:
                out = run(Path(source), int(repeat), Path(folder))
            elif what == "memory":
                out = run_memory(Path(source), Path(folder))
            else:
                out = run_profile(Path(source), Path(folder))
        print(json.dumps(out))
        return 0

    report = {}
    for kind in ("plate", "random") if args.input == "both" else (args.input,):
        source = ROOT / "out" / "bench-convert" / f"{kind}-{args.triangles:.0e}.msh"
        if not source.exists():
            print(f"making {source.name} ...", flush=True)
            (make_input if kind == "plate" else make_random_input)(source, args.triangles)
        report[kind] = _report(source, args, gmsh=kind == "plate" and not args.no_gmsh)
    report["startup"] = _report_startup(args.repeat)
    if args.json:
        args.json.write_text(json.dumps(report, indent=1))
    return 0


def _report(source: Path, args, gmsh: bool) -> dict:
    """Measure and print one input's rows."""
    times = _child("times", source, args.repeat)
    memory = _child("memory", source, 1)
    c = times["cpu"]
    print(f"convert {source.name}: {times['triangles']:,} triangles -> {times['quads']:,} "
          f"quads, {times['nodes']:,} nodes (binary MSH 4.1, {times['output_mb']:.0f} MB)")
    print(f"  CPU seconds, min of {args.repeat} (time.process_time, one process):")
    print(f"    quadmesh  read+check {c['read']:.3f}  topology {c['topology']:.3f}  "
          f"refine+summary+write {c['pipeline']:.3f}  = {c['total']:.3f} s  "
          f"({times['quads'] / c['total'] / 1e6:.2f}M quads/s)")
    print(f"    meshio    read {c['meshio_read']:.3f}  write {c['meshio_write']:.3f}  "
          f"= {c['meshio']:.3f} s")
    print(f"    quadmesh / meshio = {c['ratio']:.2f}  (goal <= 2)")
    print(f"    + quality summary {c['quality']:.3f} s (the default; --no-quality skips it): "
          f"{c['total'] + c['quality']:.3f} s = {c['ratio_with_quality']:.2f}x meshio")
    w = _child("wall", source, args.repeat)
    print(f"  wall seconds of the default command's pipeline (quality on), min of "
          f"{args.repeat}, interleaved ({w['cores']} cores, load {w['load']:.1f}): quadmesh "
          f"{w['quadmesh_wall']:.3f} (CPU {w['quadmesh_cpu']:.3f}; the summary beside the "
          f"write, {w['quality_wait']:.3f} s left to wait for), meshio read+write "
          f"{w['meshio_wall']:.3f} = {w['ratio_wall']:.2f}x  (goal <= 2); without the "
          f"fsync before the output replaces its target (meshio does not sync): "
          f"{w['quadmesh_wall_unsynced']:.3f} = {w['ratio_wall_unsynced']:.2f}x")
    print(f"  peak memory {memory['peak_gb']:.3f} GB = {memory['peak_over_output']:.2f}x the "
          f"output arrays ({memory['output_gb']:.3f} GB; goal <= 3)")
    bound = _child("bound", source, args.repeat)
    print(f"  topology's numpy bound, alone (CPU, min of {args.repeat}): side keys "
          f"{bound['keys']:.3f} + one sort {bound['sort']:.3f} + edges and their "
          f"gathers {bound['edges']:.3f} + area gathers {bound['area_gathers']:.3f} = "
          f"{bound['total']:.3f} s (topology {c['topology']:.3f} s = "
          f"{c['topology'] / bound['total']:.1f}x it)")
    gmsh_row = _child("gmsh", source, max(1, min(3, args.repeat))) if gmsh else None
    if gmsh_row:
        g = gmsh_row["cpu"]
        print(f"    gmsh      open {g['read']:.3f}  subdivision refine {g['refine']:.3f}  "
              f"write {g['write']:.3f}  = {g['total']:.3f} s -> {gmsh_row['quads']:,} quads; "
              f"quadmesh is {g['total'] / c['total']:.1f}x faster end to end, "
              f"{(g['refine'] + g['write']) / (c['topology'] + c['pipeline']):.1f}x "
              f"after reading")
    profile = _child("profile", source, 1)
    print("  cProfile of one conversion (CPU timer, by own time):")
    print("\n".join("    " + line for line in profile.splitlines()))
    return {"times": times, "wall": w, "memory": memory, "bound": bound, "gmsh": gmsh_row,
            "profile": profile}


def _report_startup(repeat: int) -> dict:
    """Start-up of the whole command, apart from the pipeline's phases."""
    s = run_startup(repeat)
    print(f"start-up, CPU seconds of a fresh interpreter (user + system, min of {repeat}): "
          f"python {s['python']:.3f}, import meshio {s['meshio']:.3f}, "
          f"import quadmesh.cli {s['quadmesh.cli']:.3f} (the command pays this once, "
          f"on top of the conversion above)")
    return s


if __name__ == "__main__":
    sys.exit(main())
