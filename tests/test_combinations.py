"""Every option with every other: scheme x smoothing x order x renumbering x format.

Each combination is one ``quadmesh build`` (in-process, through the command
line) writing all five formats; real readers take every file back (meshio
for .vtu .vtk .msh and 4-node .inp, the ``gmsh`` package for .msh, our own
reading of the .inp and .csv set tables) and the counts must agree across
the formats and with the build's own summary: nodes, elements, and the nodes
of every named set.  CalculiX runs one linear and one quadratic deck per case
with a load on a named surface.  quad9 to .inp is refused with its message.

A new option of ``build`` joins :data:`AXES` (and the test reads it back).
"""

from __future__ import annotations

import itertools
import json
import os
import shutil
import subprocess
from pathlib import Path

import meshio
import numpy as np
import pytest
from click.testing import CliRunner

from quadmesh.cli import main

CASES = Path(__file__).resolve().parent.parent / "cases"
CCX = shutil.which("ccx")
FORMATS = (".vtu", ".vtk", ".msh", ".inp", ".csv")

#: The options every case is built with, all combinations.
AXES = {
    "scheme": ("paper", "blocks"),
    "smooth": ("--smooth", "--no-smooth"),
    "order": ("1", "2", "quad9"),
    "renumber": ("none", "rcm"),
}

#: case -> (extra build arguments, CalculiX boundary lines, load lines).
SAMPLES = {
    "square-hole-ring4": ((), "hole-1, 1, 2", "outer, P, -1."),
    "graded-disc": ((), "outer, 1, 2", "outer, P, 1."),
    "plate-hole-quarter": ((), "left, 1, 1\nbottom, 2, 2", "right, P, -1."),
    "cracked-square": ((), "crack-1-a, 1, 2", "crack-1-b, P, 1."),   # the slit opens
    "outline-quarter-plate": ((), "left, 1, 1\nbottom, 2, 2", "right, P, -1."),
    "outline-plate-two-holes": ((), "outer, 1, 2", "hole-1, P, 1.\nhole-2, P, 1."),
    "outline-quarter-plate-layers": ((), "left, 1, 1\nbottom, 2, 2", "right, P, -1."),
    # two layers meeting in a corner block (hole arc and bottom)
    "outline-quarter-plate-two-layers": ((), "left, 1, 1\nbottom, 2, 2", "right, P, -1."),
    # another tool's triangle mesh, through 'quadmesh convert' (Gmsh groups as sets)
    "plate-gmsh.msh": ((), "left-edge, 1, 2", "hole, P, 1."),
    # a mixed triangle/quad mesh (Gmsh recombined half of it): quad patches
    "plate-mixed-gmsh.msh": ((), "left-edge, 1, 2", "right-edge, P, -1.\nhole, P, 1."),
    "plate-hole-circle-graded": ((), "left, 1, 1\nbottom, 2, 2", "right, P, -1."),
    # a layer along a drawing's flattened curve (an SVG ellipse hole)
    "outline-ellipse-hole-layers": ((), "plate, 1, 2", "hole, P, 1."),
    # CAD drawings given directly (examples/drawings/make_bracket.py)
    "../examples/drawings/bracket.dxf": (("--size", "4"), "bolt-holes, 1, 2", "slot, P, 1."),
    "../examples/drawings/bracket.svg": (("--size", "4"), "bolt-1, 1, 2\nbolt-2, 1, 2",
                                         "slot, P, 1."),
}


def _source(case: str) -> Path:
    """The input file of a sample: a bundled case, a mesh or a drawing beside them."""
    return CASES / case if Path(case).suffix else CASES / f"{case}.yaml"


def _command(case: str) -> str:
    """``convert`` for a triangle mesh, ``build`` for cases and drawings."""
    return "convert" if case.endswith(".msh") else "build"

COMBINATIONS = list(itertools.product(*AXES.values()))


def _order_args(order: str) -> list[str]:
    return ["--order", "2", "--quad9"] if order == "quad9" else ["--order", order]


def build(tmp: Path, case: str, scheme: str, smooth: str, order: str, renumber: str,
          formats=FORMATS):
    extra = SAMPLES[case][0]
    outs = [tmp / f"mesh{ext}" for ext in formats]
    args = [_command(case), str(_source(case)), *extra, "--scheme", scheme, smooth,
            *_order_args(order), "--renumber", renumber, "--json",
            # both Gmsh versions: 2.2 with the renumbered half of the combinations
            "--msh-version", "2.2" if renumber == "rcm" else "4.1"]
    for out in outs:
        args += ["-o", str(out)]
    result = CliRunner().invoke(main, args)
    return result, outs


# --------------------------------------------------------------------------
# reading back


def _inp_tables(path: Path) -> tuple[int, int, dict[str, int]]:
    """(nodes, elements, {set name: node count}) of our .inp, read as text."""
    nodes = elements = 0
    sets: dict[str, set] = {}
    block = current = None
    generate = False
    for line in path.read_text().splitlines():
        if line.startswith("*"):
            words = [w.strip() for w in line.split(",")]
            keyword = words[0].upper()
            params = dict(w.split("=", 1) for w in words[1:] if "=" in w)
            generate = "GENERATE" in (w.upper() for w in words)
            block, current = keyword, params.get("NSET")
            if keyword == "*NSET":
                sets.setdefault(current, set())
            continue
        if block == "*NODE":
            nodes += 1
        elif block == "*ELEMENT":
            elements += 1
        elif block == "*NSET":
            fields = [int(f) for f in line.split(",") if f.strip()]
            if generate:
                a, b, step = fields
                sets[current].update(range(a, b + 1, step))
            else:
                sets[current].update(fields)
    return nodes, elements, {name: len(ids) for name, ids in sets.items()}


def _csv_tables(paths) -> tuple[int, int, dict[str, int]]:
    nodes_csv, elements_csv, sets_csv = paths
    nodes = len(nodes_csv.read_text().splitlines()) - 1
    elements = len(elements_csv.read_text().splitlines()) - 1
    counts: dict[str, set] = {}
    for line in sets_csv.read_text().splitlines()[1:]:
        name, kind, ident = line.split(",")
        if kind == "node":
            counts.setdefault(name, set()).add(int(ident))
    return nodes, elements, {name: len(ids) for name, ids in counts.items()}


def _vtk_tables(path: Path, cell_type: str, names) -> tuple[int, int, dict[str, int]]:
    back = meshio.read(path)
    (block,) = back.cells
    assert block.type == cell_type
    return (back.points.shape[0], block.data.shape[0],
            {name: int(np.count_nonzero(back.point_data[name])) for name in names})


def _msh_tables(path: Path, cell_type: str) -> tuple[int, int, dict[str, int]]:
    """Read by meshio (the quads) and by the gmsh package (the groups)."""
    back = meshio.read(path)
    quads = sum(b.data.shape[0] for b in back.cells if b.type == cell_type)
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        tags, _, _ = gmsh.model.mesh.getNodes()
        counts = {}
        for dim, tag in gmsh.model.getPhysicalGroups():
            name = gmsh.model.getPhysicalName(dim, tag)
            if dim < 2:
                nodes, _ = gmsh.model.mesh.getNodesForPhysicalGroup(dim, tag)
                counts[name] = int(np.unique(nodes).size)
    finally:
        gmsh.finalize()
    return back.points.shape[0], quads, counts


def _meshio_inp(path: Path) -> tuple[int, int, dict[str, int]]:
    back = meshio.read(path)
    (block,) = [b for b in back.cells if b.type == "quad"]
    return (back.points.shape[0], block.data.shape[0],
            {name: int(np.unique(ids).size) for name, ids in back.point_sets.items()})


# --------------------------------------------------------------------------
# the combinations


@pytest.mark.parametrize("case", sorted(SAMPLES))
def test_every_combination(tmp_path, case):
    for scheme, smooth, order, renumber in COMBINATIONS:
        label = f"{case} {scheme} {smooth} {order} {renumber}"
        folder = tmp_path / "-".join((scheme, smooth.strip("-"), order, renumber))
        formats = tuple(f for f in FORMATS if not (order == "quad9" and f == ".inp"))
        result, outs = build(folder, case, scheme, smooth, order, renumber, formats)
        assert result.exit_code == 0, (label, result.stderr)
        summary = json.loads(result.stdout)
        nodes, quads = summary["nodes"], summary["quads"]
        per_element = {"1": 4, "2": 8, "quad9": 9}[order]
        assert summary["nodes_per_element"] == per_element, label
        cell_type = {4: "quad", 8: "quad8", 9: "quad9"}[per_element]
        sets = {name: v["nodes"] for name, v in summary["sets"]["boundaries"].items()}
        sets.update(summary["sets"]["nodes"])
        assert sets, label
        assert (renumber == "rcm") == ("bandwidth" in summary), label
        tables = {}
        for ext, out in zip(formats, outs):
            if ext in (".vtu", ".vtk"):
                tables[ext] = _vtk_tables(out, cell_type, sets)
            elif ext == ".msh":
                tables[ext] = _msh_tables(out, cell_type)
            elif ext == ".inp":
                tables[ext] = _inp_tables(out)
                if per_element == 4:       # meshio 5.3.5 reads no CPS8
                    tables["meshio .inp"] = _meshio_inp(out)
            else:
                stem = out.with_suffix("")
                tables[ext] = _csv_tables([Path(f"{stem}.{t}.csv")
                                           for t in ("nodes", "elements", "sets")])
        for kind, (n, m, counts) in tables.items():
            assert (n, m) == (nodes, quads), (label, kind)
            assert {k: counts[k] for k in sets} == sets, (label, kind)


@pytest.mark.parametrize("case", sorted(SAMPLES))
def test_quad9_to_inp_is_refused(tmp_path, case):
    result, outs = build(tmp_path, case, "paper", "--no-smooth", "quad9", "none",
                         formats=(".vtu", ".inp"))
    assert result.exit_code == 2
    assert result.stderr.count("Error:") == 1
    assert "Abaqus and CalculiX have no 9-node plane element" in result.stderr
    assert not any(out.exists() for out in outs)     # refused before any work


def _deck(boundary: str, load: str) -> str:
    return ("*INCLUDE, INPUT=mesh.inp\n*MATERIAL, NAME=STEEL\n*ELASTIC\n210000., 0.3\n"
            "*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL\n1.\n"
            f"*BOUNDARY\n{boundary}\n*STEP\n*STATIC\n*DSLOAD\n{load}\n"
            "*NODE PRINT, NSET=NALL\nU\n*END STEP\n")


@pytest.mark.skipif(CCX is None, reason="CalculiX 'ccx' is not on PATH")
@pytest.mark.parametrize("order", ["1", "2"], ids=["CPS4", "CPS8"])
@pytest.mark.parametrize("case", sorted(SAMPLES))
def test_calculix_runs_a_loaded_deck(tmp_path, case, order):
    """The default scheme and smoothing of the case, renumbered for order 2."""
    renumber = "rcm" if order == "2" else "none"
    extra, boundary, load = SAMPLES[case]
    out = tmp_path / "mesh.inp"
    result = CliRunner().invoke(main, [_command(case), str(_source(case)), *extra,
                                       "--order", order, "--renumber", renumber,
                                       "-o", str(out), "--json"])
    assert result.exit_code == 0, result.stderr
    (tmp_path / "job.inp").write_text(_deck(boundary, load))
    run = subprocess.run([CCX, "-i", "job"], cwd=tmp_path, capture_output=True, text=True,
                         timeout=300, env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert run.returncode == 0, run.stdout + run.stderr
    assert "ERROR" not in run.stdout.upper(), run.stdout
    rows = [line.split() for line in (tmp_path / "job.dat").read_text().splitlines()]
    u = np.array([r[1:3] for r in rows if len(r) >= 3 and r[0].isdigit()], dtype=float)
    assert u.shape[0] >= json.loads(result.stdout)["nodes"]
    assert np.isfinite(u).all()
    if case != "graded-disc":          # its wall is fixed where it is loaded
        assert np.abs(u).max() > 0
