"""The named sets and second-order quads in every format, read back by real readers.

Gmsh (the ``gmsh`` package) must find every physical group with the right
elements; meshio and scikit-fem must find the sets in .msh 4.1; CalculiX must
load through the .inp's own surfaces; VTU/VTK and CSV carry flags and rows.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import textwrap
from pathlib import Path

import meshio
import numpy as np
import pytest
import yaml
from click.testing import CliRunner

import quadmesh
from quadmesh import io
from quadmesh.cli import main
from quadmesh.improve.highorder import elevate
from quadmesh.io.msh import physical_groups
from quadmesh.improve.renumber import rcm

CASES = Path(__file__).resolve().parent.parent / "cases"
CCX = shutil.which("ccx")

REGIONS_CASE = {
    "name": "two-regions",
    "divisions": 4,
    "points": {1: [0, 0], 2: [1, 0], 3: [1, 1], 4: [0, 1], 5: [0.5, 0.5]},
    "fans": [{"n1": [1, 2], "n2": [2, 3], "n3": 5, "region": "steel"},
             {"n1": [3, 4], "n2": [4, 1], "n3": 5}],
    "boundaries": {"left": [[4, 1]], "bottom": [[1, 2]], "right": [[2, 3]], "top": [[3, 4]],
                   "left-bottom": [[1, 2], [4, 1]]},
    "nodes": {"origin": [1], "corners": [3, 1]},
}


def sample(name: str, order: int = 1) -> quadmesh.QuadMesh:
    if name == "regions":
        mesh = quadmesh.build(quadmesh.case_from_data(REGIONS_CASE))
    else:
        mesh = quadmesh.build(quadmesh.load_case(CASES / "cracked-square.yaml"))
    return mesh if order == 1 else elevate(mesh, quad9=order == 9)


def rows(nodes: np.ndarray) -> list[tuple]:
    return sorted(map(tuple, np.asarray(nodes).tolist()))


# --------------------------------------------------------------------------
# Gmsh


def gmsh_groups(path: Path) -> tuple[dict, np.ndarray, np.ndarray]:
    """{(dim, name): (element types, node rows 0-based)}, node tags, coordinates."""
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        found = {}
        for dim, tag in gmsh.model.getPhysicalGroups():
            types, nodes = set(), []
            for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                etypes, _, enodes = gmsh.model.mesh.getElements(dim, entity)
                for etype, rows_ in zip(etypes, enodes):
                    k = gmsh.model.mesh.getElementProperties(etype)[3]
                    types.add(int(etype))
                    nodes.append(np.asarray(rows_, dtype=np.int64).reshape(-1, k) - 1)
            name = gmsh.model.getPhysicalName(dim, tag)
            found[(dim, name)] = (tag, types, np.concatenate(nodes))
        tags, coords, _ = gmsh.model.mesh.getNodes()
    finally:
        gmsh.finalize()
    return found, tags, coords.reshape(-1, 3)


@pytest.mark.parametrize("order", [1, 2, 9], ids=["quad4", "quad8", "quad9"])
@pytest.mark.parametrize("version", io.MSH_VERSIONS)
@pytest.mark.parametrize("name", ["regions", "crack"])
def test_gmsh_finds_every_physical_group(tmp_path, name, version, order):
    mesh = sample(name, order)
    target = tmp_path / "mesh.msh"
    io.write(target, mesh, msh_version=version)
    found, tags, coords = gmsh_groups(target)

    order_ = np.argsort(tags)
    np.testing.assert_array_equal(coords[order_, :2], mesh.points)
    expected = {(g.dim, g.name): g.tag for g in physical_groups(mesh)}
    assert {k: v[0] for k, v in found.items()} == expected
    quad, line = {1: (3, 1), 2: (16, 8), 9: (10, 8)}[order]
    for r, region in enumerate(mesh.region_names):
        _, types, nodes = found[(2, region)]
        assert types == {quad}
        assert rows(nodes) == rows(mesh.elements[mesh.regions == r])
    for set_name, sides in mesh.boundary_sets.items():
        _, types, nodes = found[(1, set_name)]
        assert types == {line}
        assert rows(nodes) == rows(mesh.side_nodes(sides))      # each side once
    for set_name, nodes in mesh.node_sets.items():
        _, types, got = found[(0, set_name)]
        assert types == {15} and rows(got) == rows(nodes[:, None])


def test_meshio_and_scikit_fem_read_the_sets_of_msh41(tmp_path):
    skfem = pytest.importorskip("skfem")
    mesh = sample("regions")
    io.write(tmp_path / "mesh.msh", mesh)
    back = meshio.read(tmp_path / "mesh.msh")
    for set_name, sides in mesh.boundary_sets.items():
        lines = np.concatenate([block.data[idx] for block, idx
                                in zip(back.cells, back.cell_sets[set_name])
                                if block.type == "line"])
        assert rows(np.sort(lines, axis=1)) == rows(np.sort(mesh.side_nodes(sides), axis=1))
    assert back.field_data["steel"].tolist() == [1, 2]
    # scikit-fem builds its boundaries and subdomains from the physical groups
    sk = skfem.Mesh.load(tmp_path / "mesh.msh")
    assert isinstance(sk, skfem.MeshQuad1)
    for set_name, sides in mesh.boundary_sets.items():
        facets = sk.facets[:, sk.boundaries[set_name]].T
        assert rows(np.sort(facets, axis=1)) == rows(np.sort(mesh.side_nodes(sides), axis=1))
    assert len(sk.subdomains["steel"]) == int((mesh.regions == 0).sum())


# --------------------------------------------------------------------------
# Abaqus / CalculiX


def inp_sets(path: Path) -> dict:
    """{(keyword, name): data} for *NSET/*ELSET (1-based ids) and *SURFACE rows."""
    out, key = {}, None
    for line in path.read_text().splitlines():
        if line.startswith("*"):
            words = [w.strip() for w in line.split(",")]
            params = dict(w.split("=", 1) for w in words[1:] if "=" in w)
            keyword = words[0].upper()
            name = params.get("NSET") or params.get("ELSET") or params.get("NAME")
            key = (keyword, name, "GENERATE" in words) \
                if keyword in ("*NSET", "*ELSET", "*SURFACE") else None
            if key and keyword == "*ELEMENT":
                key = None
            if key:
                out[key[:2]] = []
            continue
        if key:
            fields = [f.strip() for f in line.split(",") if f.strip()]
            if key[0] == "*SURFACE":
                out[key[:2]].append(tuple(fields))
            elif key[2]:
                a, b, step = map(int, fields)
                out[key[:2]].extend(range(a, b + 1, step))
            else:
                out[key[:2]].extend(int(f) for f in fields)
    return out


@pytest.mark.parametrize("order", [1, 2], ids=["quad4", "quad8"])
@pytest.mark.parametrize("name", ["regions", "crack"])
def test_inp_sets_and_surfaces(tmp_path, name, order):
    mesh = sample(name, order)
    io.write(tmp_path / "mesh.inp", mesh)
    text = (tmp_path / "mesh.inp").read_text()
    assert f"*ELEMENT, TYPE={'CPS4' if order == 1 else 'CPS8'}, ELSET=EALL" in text
    assert max(len(l.split(",")) for l in text.splitlines()) <= 16
    sets = inp_sets(tmp_path / "mesh.inp")
    for set_name, sides in mesh.boundary_sets.items():
        assert sets[("*NSET", set_name)] == (mesh.set_nodes(set_name) + 1).tolist()
        surface = sets[("*SURFACE", set_name)]
        faces = set()
        for elset, face in surface:
            assert elset == f"_{set_name}_{face}"
            faces |= {(e - 1, int(face[1]) - 1) for e in sets[("*ELSET", elset)]}
        assert faces == set(map(tuple, sides.tolist()))
    for set_name, nodes in mesh.node_sets.items():
        assert sets[("*NSET", set_name)] == (nodes + 1).tolist()
    for r, region in enumerate(mesh.region_names):
        assert sets[("*ELSET", region)] == (np.flatnonzero(mesh.regions == r) + 1).tolist()
    if order == 1:
        assert_meshio_reads_inp(tmp_path / "mesh.inp", mesh)


BIAXIAL = """\
*INCLUDE, INPUT=mesh.inp
*MATERIAL, NAME=STEEL
*ELASTIC
210000., 0.3
*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL
1.
*BOUNDARY
left, 1, 1
bottom, 2, 2
*STEP
*STATIC
*DSLOAD
right, P, -1.
top, P, -2.
*EL PRINT, ELSET=EALL
S
*END STEP
"""


def run_ccx(folder: Path, deck: str) -> str:
    (folder / "job.inp").write_text(deck)
    run = subprocess.run([CCX, "-i", "job"], cwd=folder, capture_output=True, text=True,
                         timeout=120, env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert run.returncode == 0, run.stdout + run.stderr
    assert "ERROR" not in run.stdout.upper(), run.stdout
    return (folder / "job.dat").read_text()


def integration_point_stresses(dat: str) -> np.ndarray:
    """(K, 6) sxx syy szz sxy sxz syz of every integration point in ``dat``."""
    values = [line.split()[2:] for line in dat.splitlines()
              if re.match(r"^\s+\d+\s+\d+\s+[-\d.]", line)]
    return np.array(values, dtype=float)


@pytest.mark.skipif(CCX is None, reason="CalculiX 'ccx' is not on PATH")
@pytest.mark.parametrize("renumbered", [False, True], ids=["", "rcm"])
@pytest.mark.parametrize("order", [1, 2], ids=["CPS4", "CPS8"])
def test_calculix_loads_the_surfaces(tmp_path, order, renumbered):
    """Pressure on the .inp's own surfaces: uniform sxx = 1, syy = 2 only if
    every element face S1..S4 is the side quadmesh says it is (and, renumbered,
    only if the node sets followed the nodes)."""
    mesh = sample("regions", order)
    if renumbered:
        mesh = rcm(mesh)[0]
    used = {int(k) for s in ("right", "top") for k in mesh.boundary_sets[s][:, 1]}
    assert len(used) >= 2                      # the test sees several face numbers
    io.write(tmp_path / "mesh.inp", mesh)
    s = integration_point_stresses(run_ccx(tmp_path, BIAXIAL))
    assert s.shape[0] and s.shape[0] % mesh.n_quads == 0    # ccx expands to 3-D
    np.testing.assert_allclose(s[:, 0], 1.0, atol=1e-9)
    np.testing.assert_allclose(s[:, 1], 2.0, atol=1e-9)
    np.testing.assert_allclose(s[:, 3], 0.0, atol=1e-9)


@pytest.mark.skipif(CCX is None, reason="CalculiX 'ccx' is not on PATH")
@pytest.mark.parametrize("element_type", sorted(io.ELEMENT_TYPES_8))
def test_calculix_runs_every_8_node_type(tmp_path, element_type):
    mesh = sample("regions", 2)
    io.write(tmp_path / "mesh.inp", mesh, element_type=element_type)
    section, thickness, fixed = {"S": ("SHELL", "0.1", "1, 6"),
                                 "M": ("MEMBRANE", "0.1", "1, 3"),
                                 "C": ("SOLID", "1.", "1, 2")}[element_type[0]]
    deck = textwrap.dedent(f"""\
        *INCLUDE, INPUT=mesh.inp
        *MATERIAL, NAME=STEEL
        *ELASTIC
        210000., 0.3
        *{section} SECTION, ELSET=EALL, MATERIAL=STEEL
        {thickness}
        *BOUNDARY
        left, {fixed}
        {'NALL, 3, 3' if section == 'MEMBRANE' else ''}
        *STEP
        *STATIC
        *CLOAD
        origin, 1, -1.
        corners, 1, 1.
        *NODE PRINT, NSET=NALL
        U
        *END STEP
        """)
    dat = run_ccx(tmp_path, deck)
    assert "displacements" in dat
    assert f"TYPE={element_type}" in (tmp_path / "mesh.inp").read_text()


#: id -> (case file, scheme, outline size): bundled cases whose .inp must read
#: in meshio 5.3.5.  The graded disc's blocks and the fine quarter plate have
#: face sets of several runs of elements (once several data lines under one
#: GENERATE, which meshio's reader refuses).
MESHIO_INP_CASES = {
    "graded-disc-blocks": ("graded-disc.yaml", "blocks", None),
    "graded-disc": ("graded-disc.yaml", None, None),
    "cracked-square": ("cracked-square.yaml", None, None),
    "square-hole-ring8-blocks": ("square-hole-ring8.yaml", "blocks", None),
    "outline-quarter-plate-0.015": ("outline-quarter-plate.yaml", None, 0.015),
    "outline-plate-two-holes": ("outline-plate-two-holes.yaml", None, None),
}


def bundled(file: str, scheme: str | None, size: float | None) -> quadmesh.QuadMesh:
    if size is None:
        case = quadmesh.load_case(CASES / file)
    else:
        data = yaml.safe_load((CASES / file).read_text())
        case = quadmesh.case_from_data({**data, "size": size})
    return quadmesh.build(case, scheme=scheme)


def assert_meshio_reads_inp(path: Path, mesh: quadmesh.QuadMesh) -> None:
    """meshio reads ``path`` with the mesh's nodes, quads and every set's size."""
    back = meshio.read(path, file_format="abaqus")
    assert back.points.shape[0] == mesh.n_nodes
    assert [(b.type, len(b.data)) for b in back.cells] == [("quad", mesh.n_quads)]
    np.testing.assert_array_equal(back.cells[0].data, mesh.quads)
    for name in mesh.boundary_sets:
        assert back.point_sets[name].size == mesh.set_nodes(name).size, name
    for name, nodes in mesh.node_sets.items():
        assert back.point_sets[name].size == nodes.size, name
    for r, name in enumerate(mesh.region_names):
        assert back.cell_sets[name][0].size == int((mesh.regions == r).sum()), name
    for name, sides in mesh.boundary_sets.items():
        for k in range(4):
            on_k = np.unique(sides[sides[:, 1] == k, 0])
            if on_k.size:
                np.testing.assert_array_equal(back.cell_sets[f"_{name}_S{k + 1}"][0], on_k)


@pytest.mark.parametrize("case_id", MESHIO_INP_CASES)
def test_meshio_reads_the_inp_of_bundled_cases(tmp_path, case_id):
    mesh = bundled(*MESHIO_INP_CASES[case_id])
    io.write(tmp_path / "mesh.inp", mesh)
    assert_meshio_reads_inp(tmp_path / "mesh.inp", mesh)
    text = (tmp_path / "mesh.inp").read_text()
    # GENERATE only for one run: exactly one 'start,end,1' line under it
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("*") and line.endswith(", GENERATE"):
            assert not lines[i + 2].strip()[:1].isdigit(), lines[i:i + 3]


def test_elset_of_several_runs_is_listed(tmp_path):
    out = tmp_path / "set.txt"
    with open(out, "wb") as fh:
        io._write_elset(fh, "one", np.arange(5, 25))
        io._write_elset(fh, "two", np.r_[1:10, 20:30])
        io._write_elset(fh, "short", np.arange(1, 4))
    lines = out.read_text().splitlines()
    assert lines[:2] == ["*ELSET, ELSET=one, GENERATE", "5,24,1"]
    assert lines[2] == "*ELSET, ELSET=two"
    listed = [int(v) for line in lines[3:5] for v in line.split(",")]
    assert listed == [*range(1, 10), *range(20, 30)]
    assert lines[5:] == ["*ELSET, ELSET=short", "1,2,3"]


def test_inp_element_type_follows_the_order(tmp_path):
    quad8 = sample("regions", 2)
    io.write(tmp_path / "a.inp", quad8, element_type="cpe4r")
    assert "TYPE=CPE8R," in (tmp_path / "a.inp").read_text()
    io.write(tmp_path / "b.inp", quad8, element_type="CAX8")
    assert "TYPE=CAX8," in (tmp_path / "b.inp").read_text()
    for mesh, kind, match in ((sample("regions"), "CPS8", "8-node element"),
                              (sample("regions", 9), "CPS4", "no 9-node")):
        with pytest.raises(io.OutputError, match=match) as info:
            io.write(tmp_path / "c.inp", mesh, element_type=kind)
        assert info.value.exit_code == 2 and not (tmp_path / "c.inp").exists()
    # other formats take 9-node quads
    io.write(tmp_path / "c.vtu", sample("regions", 9))


# --------------------------------------------------------------------------
# VTU / VTK / CSV


@pytest.mark.parametrize("order", [1, 2, 9], ids=["quad4", "quad8", "quad9"])
@pytest.mark.parametrize("ext", [".vtu", ".vtk"])
def test_vtk_region_and_set_flags(tmp_path, ext, order):
    mesh = sample("regions", order)
    for attempt in range(2):     # meshio empties sets it is given: a 2nd write must match
        io.write(tmp_path / f"mesh{attempt}{ext}", mesh)
    for attempt in range(2):
        back = meshio.read(tmp_path / f"mesh{attempt}{ext}")
        (block,) = back.cells
        assert block.type == {1: "quad", 2: "quad8", 9: "quad9"}[order]
        np.testing.assert_array_equal(block.data, mesh.elements)
        np.testing.assert_array_equal(back.cell_data["region"][0], mesh.regions + 1)
        for set_name in (*mesh.boundary_sets, *mesh.node_sets):
            flag = back.point_data[set_name]
            assert np.flatnonzero(flag).tolist() == mesh.set_nodes(set_name).tolist()
        if ext == ".vtu":      # the names of the region values, as in the .msh
            assert {k: v.tolist() for k, v in back.field_data.items()} == \
                {g.name: [g.tag, g.dim] for g in physical_groups(mesh)}


@pytest.mark.parametrize("order", [1, 2], ids=["quad4", "quad8"])
def test_csv_sets_table(tmp_path, order):
    mesh = sample("regions", order)
    nodes, elements, sets = io.write(tmp_path / "mesh.csv", mesh)
    header = elements.read_text().splitlines()[0]
    assert header == "id," + ",".join(f"n{k}" for k in range(1, mesh.nodes_per_element + 1))
    lines = sets.read_text().splitlines()
    assert lines[0] == "set,kind,id"
    table: dict = {}
    for line in lines[1:]:
        name, kind, ident = line.split(",")
        table.setdefault((name, kind), []).append(int(ident))
    for set_name, sides in mesh.boundary_sets.items():
        assert table[(set_name, "node")] == (mesh.set_nodes(set_name) + 1).tolist()
        faces = [(e - 1, int(k[1]) - 1) for k in ("S1", "S2", "S3", "S4")
                 for e in table.get((set_name, k), [])]
        assert sorted(faces) == sorted(map(tuple, sides.tolist()))
    assert table[("corners", "node")] == [3, 1]
    for r, region in enumerate(mesh.region_names):
        assert table[(region, "element")] == (np.flatnonzero(mesh.regions == r) + 1).tolist()
    # face rows are in boundary order
    face_rows = [l.split(",") for l in lines[1:] if l.startswith("left,S")]
    assert [(int(e) - 1, int(k[1]) - 1) for _, k, e in face_rows] == \
        list(map(tuple, mesh.boundary_sets["left"].tolist()))


# --------------------------------------------------------------------------
# the command line


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_cli_json_lists_the_sets(tmp_path):
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump(REGIONS_CASE))
    result = invoke("build", case, "--json")
    assert result.exit_code == 0, result.stderr
    sets = json.loads(result.stdout)["sets"]
    assert sets["boundaries"]["outer"] == {"kind": "loop", "sides": 16, "nodes": 16}
    assert sets["boundaries"]["left-bottom"] == {"kind": "case", "sides": 8, "nodes": 9}
    assert sets["nodes"] == {"origin": 1, "corners": 2}
    assert sets["regions"] == {"steel": 24, "domain": 24}
    human = invoke("build", case)
    assert "left-bottom (8 sides)" in human.stderr and "steel (24 quads)" in human.stderr


def test_cli_order_2_and_renumbering(tmp_path):
    ring = CASES / "annulus-16.yaml"
    plain = json.loads(invoke("build", ring, "--json", "-o", tmp_path / "a.csv").stdout)
    assert "bandwidth" not in plain and plain["nodes_per_element"] == 4
    # the default numbering is the library's documented one
    mesh = quadmesh.build(quadmesh.load_case(ring))
    written = np.loadtxt(tmp_path / "a.nodes.csv", delimiter=",", skiprows=1)
    np.testing.assert_array_equal(written[:, 1:], mesh.points)

    result = invoke("build", ring, "--order", "2", "--renumber", "rcm", "--json",
                    "-o", tmp_path / "b.inp", "-o", tmp_path / "b.msh")
    assert result.exit_code == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary["nodes_per_element"] == 8
    band = summary["bandwidth"]
    assert band["after"] < band["before"] / 4
    assert f"bandwidth {band['before']:,} -> {band['after']:,}" in result.stderr
    assert "TYPE=CPS8," in (tmp_path / "b.inp").read_text()
    back = meshio.read(tmp_path / "b.msh")
    elements = back.cells_dict["quad8"]
    assert int((elements.max(1) - elements.min(1)).max()) == band["after"]


@pytest.mark.parametrize("args, message", [
    (["--quad9"], "--quad9 needs --order 2"),
    (["--order", "2", "--quad9", "-o", "x.inp"], "no 9-node plane element"),
    (["--element-type", "CPS8", "-o", "x.inp"], "8-node element"),
    (["--renumber", "amd"], "Invalid value for '--renumber'"),
])
def test_cli_order_errors_before_meshing(tmp_path, args, message):
    result = CliRunner().invoke(main, ["build", str(CASES / "unit-square.yaml"), *args])
    assert result.exit_code == 2
    assert message in result.stderr
    assert not (Path("x.inp").exists())
