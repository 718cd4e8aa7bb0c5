"""Stress concentration at a hole in a plate, with CalculiX on quadmesh's .inp.

For each ``--divisions`` N the quarter plate cases/plate-hole-quarter.yaml is
meshed with 8-node quads (``--order 2``) and written to ``plate-nN.inp``
exactly as ``quadmesh build`` writes it.  A deck of a few lines includes that
file and uses only the sets in it:

    *INCLUDE, INPUT=plate-nN.inp
    *MATERIAL: E = 210000, nu = 0.3
    *SOLID SECTION, ELSET=EALL         plane stress (CPS8), thickness 0.001
    *BOUNDARY  left, 1, 1              symmetry: u_x = 0 on x = 0
               bottom, 2, 2            symmetry: u_y = 0 on y = 0
    *DSLOAD    right, P, -1.           unit tension (a negative pressure) on x = 1

CalculiX expands plane-stress elements into one layer of 3-D elements as
thick as the section; a layer as thick as the plate is wide (1) is a thick
plate, 3-D near the hole (its peak is ~1 % higher), so the layer is thin.

The result read back is sigma_xx at the top of the hole, the node group
``hole-top`` = (0, a): CalculiX's nodal stress (extrapolated from the
integration points and averaged over the elements at the node) from the
.frd file.  The applied stress is 1, so this is Kt on the gross section.

    python examples/calculix_plate_hole.py --divisions 2 4 8 --out out/plate

prints one line per mesh (``--json``: one JSON object on stdout).  Exit 1 if
ccx is missing or fails.

``--compare`` runs the true-circle plate instead (outline input with an arc:
cases/plate-hole-circle.yaml uniform at sizes 0.04 and 0.02, and
cases/plate-hole-circle-graded.yaml, graded from 0.02 at the hole to 0.1)
and prints one table: elements, DOF and the Kt error against the converged
3.3606 of the circular hole.  (The polygonal case's Kt converges to 3.111:
its 36-gon's flats lower the mid-flat stress; see the README.)

    python examples/calculix_plate_hole.py --compare --out out/plate
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import quadmesh

ROOT = Path(__file__).resolve().parent.parent
CASE = ROOT / "cases" / "plate-hole-quarter.yaml"
#: The true-circle plate (outline input), uniform and graded.
CIRCLE = ROOT / "cases" / "plate-hole-circle.yaml"
GRADED = ROOT / "cases" / "plate-hole-circle-graded.yaml"
#: Converged Kt = sigma_xx(0, a) of the circular hole (README: quadratic
#: triangles on curved meshes, sizes 0.02 .. 0.0025 at the hole, extrapolated).
KT_CIRCLE = 3.3606

DECK = """\
** Quarter plate with a central hole, unit tension (the mesh has the *HEADING)
*INCLUDE, INPUT={mesh}
*MATERIAL, NAME=STEEL
*ELASTIC
210000., 0.3
*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL
0.001
*BOUNDARY
left, 1, 1
bottom, 2, 2
*STEP
*STATIC
*DSLOAD
right, P, -1.
*NODE FILE, NSET=hole
U
*EL FILE, NSET=hole
S
*NODE PRINT, NSET=hole-top
U
*END STEP
"""


def frd_nodal_stresses(path: Path) -> dict[int, list[float]]:
    """Node id -> [sxx, syy, szz, sxy, syz, szx] from a CalculiX .frd result file."""
    lines = path.read_text().splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith(" -4  STRESS"))
    out = {}
    for line in lines[start + 1:]:
        if line.startswith(" -3"):
            break
        if line.startswith(" -1"):   # fixed columns: I10 node, 6 x E12.5 values
            out[int(line[3:13])] = [float(line[13 + 12 * k:25 + 12 * k]) for k in range(6)]
    return out


def run_ccx(mesh, name: str, out: Path, ccx: str) -> tuple[dict, int, int]:
    """Run the deck on ``name.inp`` (``mesh``, written there); the nodal
    stresses, the node id of ``hole-top`` and ccx's warning count."""
    job = f"job-{name}"
    (out / f"{job}.inp").write_text(DECK.format(mesh=f"{name}.inp"))
    run = subprocess.run([ccx, "-i", job], cwd=out, capture_output=True, text=True,
                         env={**os.environ, "OMP_NUM_THREADS": "1"})
    if run.returncode != 0 or "*ERROR" in run.stdout:
        lines = [l for l in run.stdout.splitlines() if "ERROR" in l] or [run.stdout[-500:]]
        raise RuntimeError(f"ccx failed on {job}.inp: {lines[0].strip()}")
    (top,) = mesh.node_sets["hole-top"]
    return frd_nodal_stresses(out / f"{job}.frd"), int(top), run.stdout.count("*WARNING")


def solve(divisions: int, out: Path, ccx: str) -> dict:
    """Mesh, write, run ccx; return the mesh size and Kt at the top of the hole."""
    name = f"plate-n{divisions}"
    mesh = quadmesh.pipeline(CASE, divisions=divisions, order=2, quality=False,
                             outputs=[out / f"{name}.inp"], element_type="CPS8").mesh
    stress, top, warnings = run_ccx(mesh, name, out, ccx)
    hole = mesh.set_nodes("hole")
    return {"divisions": divisions, "elements": mesh.n_quads, "nodes": mesh.n_nodes,
            "point": mesh.points[top].tolist(), "kt": stress[top + 1][0],
            "hole_max_sxx": max(stress[int(i) + 1][0] for i in hole),
            "warnings": warnings}


def compare(out: Path, ccx: str) -> list[dict]:
    """The true-circle plate: uniform sizes 0.04 and 0.02 against the graded case."""
    results = []
    for label, path, size in (("uniform size 0.04", CIRCLE, 0.04),
                              ("uniform size 0.02", CIRCLE, 0.02),
                              ("graded 0.02 at the hole .. 0.1", GRADED, None)):
        case = quadmesh.load_case(path)
        if size is not None and size != case.domain.size:
            from quadmesh.input.case import parse_yaml
            data, marks = parse_yaml(path.read_text(), str(path))
            data["size"] = size
            case = quadmesh.case_from_data(data, file=str(path), marks=marks)
        name = path.stem + ("" if size is None else f"-{size:g}")
        mesh = quadmesh.pipeline(case, order=2, quality=False, outputs=[out / f"{name}.inp"],
                        element_type="CPS8").mesh
        stress, top, warnings = run_ccx(mesh, name, out, ccx)
        kt = stress[top + 1][0]
        r = {"mesh": label, "case": path.name, "divisions": case.divisions,
             "elements": mesh.n_quads, "nodes": mesh.n_nodes, "dof": 2 * mesh.n_nodes,
             "point": mesh.points[top].tolist(), "kt": kt, "error": kt / KT_CIRCLE - 1,
             "warnings": warnings}
        results.append(r)
    return results


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--divisions", type=int, nargs="+", default=[2, 4, 8])
    parser.add_argument("--out", type=Path, default=Path("out") / "plate")
    parser.add_argument("--json", action="store_true", help="one JSON object on stdout")
    parser.add_argument("--compare", action="store_true",
                        help="the true-circle plate, uniform against graded, in one table")
    args = parser.parse_args(argv)
    ccx = shutil.which("ccx")
    if ccx is None:
        print("Error: CalculiX 'ccx' is not on PATH (Debian: calculix-ccx)", file=sys.stderr)
        return 1
    args.out.mkdir(parents=True, exist_ok=True)
    if args.compare:
        try:
            results = compare(args.out, ccx)
        except RuntimeError as exc:
            print(f"Error: {exc}", file=sys.stderr)
            return 1
        print("| mesh | CPS8 elements | DOF | Kt = sigma_xx(0, a) | error vs 3.3606 |",
              file=sys.stderr)
        print("| --- | ---: | ---: | ---: | ---: |", file=sys.stderr)
        for r in results:
            print(f"| {r['mesh']} | {r['elements']:,} | {r['dof']:,} | {r['kt']:.5f} | "
                  f"{100 * r['error']:+.2f} % |", file=sys.stderr)
        if args.json:
            print(json.dumps({"results": results}))
        return 0
    results = []
    try:
        for n in args.divisions:
            results.append(solve(n, args.out, ccx))
            r = results[-1]
            change = f"{r['kt'] - results[-2]['kt']:+.5f}" if len(results) > 1 else ""
            print(f"n={n:<3d} {r['elements']:6d} CPS8 {r['nodes']:7d} nodes  "
                  f"Kt = sigma_xx(0, a) = {r['kt']:.5f} {change}", file=sys.stderr)
    except RuntimeError as exc:
        print(f"Error: {exc}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps({"results": results}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
