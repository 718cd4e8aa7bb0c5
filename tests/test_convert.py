"""quadmesh convert: other tools' triangle meshes to all-quad meshes (issue 14).

The meshes come from the gmsh package (a plate with a hole and physical
groups; the same plate half triangles, half recombined quads), from meshio
(the same triangles in every format it writes), by hand (Triangle's
.node/.ele, mixed triangle/quad meshes, and every bad mesh), and from
hypothesis (Delaunay triangulations of random points).
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import meshio

from quadmesh.topology.convert import mesh_topology
from quadmesh.input.convert import read_triangle_mesh
from quadmesh.errors import QuadmeshError
from quadmesh.refinement.mesher import refine
from quadmesh import io

from invariants import check_mesh

gmsh = pytest.importorskip("gmsh")


def _plate(path, version: str) -> None:
    """A 2 x 1 plate with a hole of radius 0.2, meshed by Gmsh into triangles,
    with a surface group 'Plate Steel' and curve groups 'Left Edge' and 'Hole'."""
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        occ = gmsh.model.occ
        rect = occ.addRectangle(0, 0, 0, 2, 1)
        disk = occ.addDisk(1, 0.5, 0, 0.2, 0.2)
        occ.cut([(2, rect)], [(2, disk)])
        occ.synchronize()
        gmsh.model.addPhysicalGroup(2, [t for _, t in gmsh.model.getEntities(2)],
                                    name="Plate Steel")
        left, hole = [], []
        for _, t in gmsh.model.getEntities(1):
            x, y, _ = occ.getCenterOfMass(1, t)
            if abs(x - 1) < 1e-9 and abs(y - 0.5) < 1e-9:
                hole.append(t)
            elif abs(x) < 1e-9:
                left.append(t)
        gmsh.model.addPhysicalGroup(1, left, name="Left Edge")
        gmsh.model.addPhysicalGroup(1, hole, name="Hole")
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.15)
        gmsh.model.mesh.generate(2)
        gmsh.option.setNumber("Mesh.MshFileVersion", float(version))
        gmsh.write(str(path))
    finally:
        gmsh.finalize()


def _in_both_versions(tmp_path_factory, stem: str, make) -> dict:
    """``make(path, version)`` for Gmsh 4.1 and 2.2: {version: path}."""
    folder = tmp_path_factory.mktemp(stem)
    out = {}
    for version in ("4.1", "2.2"):
        out[version] = folder / f"{stem}-{version}.msh"
        make(out[version], version)
    return out


@pytest.fixture(scope="module")
def plates(tmp_path_factory):
    return _in_both_versions(tmp_path_factory, "plate", _plate)


def _convert(path, divisions=2, scheme=None):
    case = read_triangle_mesh(path).case(divisions)
    topo = mesh_topology(case)
    return case, topo, refine(topo, scheme=scheme)


def _gmsh_groups(path) -> dict:
    """{(dim, name): element count} of a .msh file, as the gmsh package reads it."""
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        out = {}
        for dim, tag in gmsh.model.getPhysicalGroups():
            name = gmsh.model.getPhysicalName(dim, tag)
            count = 0
            for entity in gmsh.model.getEntitiesForPhysicalGroup(dim, tag):
                _, elements, _ = gmsh.model.mesh.getElements(dim, entity)
                count += sum(len(e) for e in elements)
            out[(dim, name)] = count
        return out
    finally:
        gmsh.finalize()


@pytest.mark.parametrize("version", ["4.1", "2.2"])
@pytest.mark.parametrize("out_version", ["4.1", "2.2"])
def test_gmsh_groups_survive(plates, version, out_version, tmp_path):
    src = meshio.read(plates[version])
    triangles = sum(len(b.data) for b in src.cells if b.type == "triangle")
    source = _gmsh_groups(plates[version])
    case, topo, mesh = _convert(plates[version])
    check_mesh(mesh, topo, holes=1)
    assert mesh.n_quads == 3 * triangles
    assert mesh.region_names == ("plate-steel",)
    out = tmp_path / "quads.msh"
    io.write(out, mesh, msh_version=out_version)
    back = _gmsh_groups(out)
    # every triangle edge of a boundary group is two sides of the quads
    assert back[(1, "left-edge")] == 2 * source[(1, "Left Edge")] > 0
    assert back[(1, "hole")] == 2 * source[(1, "Hole")] > 0
    assert back[(2, "plate-steel")] == 3 * source[(2, "Plate Steel")] == mesh.n_quads
    assert back[(1, "outer")] > 0 and back[(1, "hole-1")] == back[(1, "hole")]


def test_counts_scale_with_divisions(plates):
    triangles = read_triangle_mesh(plates["4.1"]).triangles.shape[0]
    for n, per in ((2, 3), (4, 12), (6, 27)):
        _, topo, mesh = _convert(plates["4.1"], n)
        assert mesh.n_quads == per * triangles
        check_mesh(mesh, topo, holes=1)


def test_blocks_scheme(plates):
    _, topo, mesh = _convert(plates["4.1"], 4, scheme="blocks")
    check_mesh(mesh, topo, holes=1, scheme="blocks")


def test_first_nodes_are_the_files(plates):
    src = meshio.read(plates["4.1"])
    _, _, mesh = _convert(plates["4.1"])
    used = np.unique(np.concatenate([b.data.ravel() for b in src.cells
                                     if b.type == "triangle"]))
    assert np.array_equal(mesh.points[:used.size], src.points[used, :2])


@pytest.mark.parametrize("ext", [".vtu", ".vtk", ".obj", ".ply", ".off"])
def test_meshio_formats(plates, tmp_path, ext):
    src = meshio.read(plates["4.1"])
    tri = np.concatenate([b.data for b in src.cells if b.type == "triangle"])
    path = tmp_path / f"plate{ext}"
    meshio.write(path, meshio.Mesh(src.points, [("triangle", tri)]))
    _, topo, mesh = _convert(path)
    _, topo_msh, mesh_msh = _convert(plates["4.1"])
    assert mesh.n_quads == 3 * tri.shape[0]
    check_mesh(mesh, topo, holes=1)
    np.testing.assert_allclose(mesh.area, mesh_msh.area, rtol=1e-9)


def _write_triangle_files(base, points, triangles, first=1, regions=None):
    attrs = 0 if regions is None else 1
    with open(f"{base}.node", "w") as fh:
        fh.write(f"# written by hand\n{len(points)} 2 0 1\n")
        for i, (x, y) in enumerate(points):
            fh.write(f"{i + first} {float(x)!r} {float(y)!r} 0  # node\n")
    with open(f"{base}.ele", "w") as fh:
        fh.write(f"{len(triangles)} 3 {attrs}\n")
        for i, t in enumerate(triangles):
            extra = "" if regions is None else f" {regions[i]}"
            fh.write(f"{i + first} {t[0] + first} {t[1] + first} {t[2] + first}{extra}\n")


SQUARE = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0.5]], dtype=float)
FAN = np.array([[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]])


@pytest.mark.parametrize("first", [0, 1])
def test_triangle_files(tmp_path, first):
    base = tmp_path / "square"
    _write_triangle_files(base, SQUARE, FAN, first=first, regions=[1, 1, 2, 2])
    for name in ("square.node", "square.ele"):
        _, topo, mesh = _convert(tmp_path / name)
        check_mesh(mesh, topo, holes=0)
        assert mesh.region_names == ("region-1", "region-2")
        assert np.bincount(mesh.region).tolist() == [6, 6]


def _msh(tmp_path, points, cells, name="bad.msh", **kw):
    path = tmp_path / name
    meshio.write(path, meshio.Mesh(points, cells, **kw), file_format="gmsh22",
                 binary=False)
    return path


def _error(path) -> str:
    with pytest.raises(QuadmeshError) as info:
        _convert(path)
    text = str(info.value)
    assert "\n" not in text and text.startswith(str(path))
    return text


def test_all_clockwise_is_turned_round(tmp_path):
    path = _msh(tmp_path, SQUARE, [("triangle", FAN[:, ::-1])])
    topo = mesh_topology(read_triangle_mesh(path).case())
    assert [w for w in topo.warnings if "clockwise" in w] == [
        f"{path}: all 4 triangles turn clockwise (the mesh is seen from -z); each was "
        f"turned round"]
    check_mesh(refine(topo), topo, holes=0)
    assert topo.reoriented.all()


def test_bad_zero_area(tmp_path):
    points = np.vstack([SQUARE, [[2, 0]]])
    path = _msh(tmp_path, points, [("triangle", np.vstack([FAN, [[1, 5, 1]]]))])
    assert "zero area" in _error(path) and "triangles[4]" in _error(path)


def test_bad_collinear(tmp_path):
    points = np.vstack([SQUARE, [[2, 0], [3, 0]]])
    path = _msh(tmp_path, points, [("triangle", np.vstack([FAN, [[1, 5, 6]]]))])
    assert "zero area" in _error(path)


def test_bad_inverted(tmp_path):
    tri = FAN.copy()
    tri[2] = tri[2, ::-1]
    text = _error(_msh(tmp_path, SQUARE, [("triangle", tri)]))
    assert "inverted" in text and "triangles[2]" in text


def test_bad_non_manifold_edge(tmp_path):
    # two more triangles on the fan's edge (1, 2) (ids 2, 3): three in all
    points = np.vstack([SQUARE, [[1.5, 0.5], [1.8, 0.5]]])
    tri = np.vstack([FAN, [[1, 5, 2], [1, 6, 2]]])
    text = _error(_msh(tmp_path, points, [("triangle", tri)]))
    assert "edge (2, 3)" in text and "3 patches" in text


def _areas(points, tri):
    a, b, c = points[tri[:, 0]], points[tri[:, 1]], points[tri[:, 2]]
    return (b[:, 0] - a[:, 0]) * (c[:, 1] - a[:, 1]) - (c[:, 0] - a[:, 0]) * (b[:, 1] - a[:, 1])


def test_bad_hanging_node(tmp_path):
    # a right neighbour whose node 8 at (1, 0.5) hangs on the fan's edge (2, 3)
    points = np.vstack([SQUARE, [[2, 0], [2, 1], [1, 0.5]]])
    tri = np.vstack([FAN, [[1, 5, 7], [5, 6, 7], [7, 6, 2]]])
    text = _error(_msh(tmp_path, points, [("triangle", tri)]))
    assert "hanging node" in text and "node 8 at (1, 0.5)" in text
    assert "side (2, 3) of triangles[1]" in text


def test_bad_hanging_node_inside(tmp_path):
    # a square of four triangles, one of them split at the middle of a side
    points = np.array([[0, 0], [2, 0], [2, 2], [0, 2], [1, 1], [1.5, 1.5]], dtype=float)
    tri = np.array([[0, 1, 4], [1, 2, 5], [1, 5, 4], [2, 3, 4], [3, 0, 4]])
    text = _error(_msh(tmp_path, points, [("triangle", tri)]))
    assert "hanging node" in text and "node 6 at (1.5, 1.5)" in text


def test_bad_out_of_plane(tmp_path):
    points = np.hstack([SQUARE, [[0], [0], [0.5], [0], [0]]])
    text = _error(_msh(tmp_path, points, [("triangle", FAN)]))
    assert "out of the plane" in text and "node 3" in text


def test_constant_z_is_planar(tmp_path):
    points = np.hstack([SQUARE, np.full((5, 1), 7.0)])
    _, topo, mesh = _convert(_msh(tmp_path, points, [("triangle", FAN)]))
    check_mesh(mesh, topo, holes=0)


def test_bad_no_triangles(tmp_path):
    path = _msh(tmp_path, SQUARE, [("line", np.array([[0, 1], [1, 2]]))])
    assert "no triangles" in _error(path)


def test_bad_unreadable(tmp_path):
    path = tmp_path / "junk.msh"
    path.write_text("this is not a mesh\n")
    assert "cannot read" in _error(path)


def test_bad_unknown_format(tmp_path):
    path = tmp_path / "mesh.xyz"
    path.write_text("1 2 3\n")
    assert "unknown mesh format" in _error(path)


def test_bad_missing_file(tmp_path):
    assert "no such file" in _error(tmp_path / "none.msh")


def test_bad_volume_cells(tmp_path):
    points = np.hstack([SQUARE, np.zeros((5, 1))])
    path = _msh(tmp_path, points, [("triangle", FAN), ("tetra", np.array([[0, 1, 2, 4]]))])
    assert "tetra" in _error(path)


def test_bad_node_reference(tmp_path):
    path = tmp_path / "bad.node"
    _write_triangle_files(tmp_path / "bad", SQUARE, np.vstack([FAN, [[1, 2, 9]]]))
    assert "node 10" in _error(path)


def test_bad_line_not_a_side(tmp_path):
    path = _msh(tmp_path, SQUARE, [("triangle", FAN), ("line", np.array([[0, 2]]))],
                cell_data={"gmsh:physical": [np.ones(4, int), np.full(1, 2)],
                           "gmsh:geometrical": [np.ones(4, int), np.ones(1, int)]},
                field_data={"steel": np.array([1, 2]), "diag": np.array([2, 1])})
    text = _error(path)
    assert "'diag'" in text and "no side" in text


def test_interface_lines_left_out(tmp_path):
    lines = np.array([[0, 1], [1, 4]])           # a boundary side and an inner one
    path = _msh(tmp_path, SQUARE, [("triangle", FAN), ("line", lines)],
                cell_data={"gmsh:physical": [np.array([1, 1, 3, 3]), np.full(2, 2)],
                           "gmsh:geometrical": [np.ones(4, int), np.ones(2, int)]},
                field_data={"A": np.array([1, 2]), "B": np.array([3, 2]),
                            "cut": np.array([2, 1])})
    imported = read_triangle_mesh(path)
    assert any("between two triangles" in w for w in imported.warnings)
    assert imported.boundaries["cut"].tolist() == [[1, 2]]
    topo = mesh_topology(imported.case())
    mesh = refine(topo)
    assert mesh.region_names == ("a", "b")
    assert np.bincount(mesh.region).tolist() == [6, 6]
    assert mesh.boundary_sets["cut"].shape == (2, 2)


def test_bad_names_collide(tmp_path):
    path = _msh(tmp_path, SQUARE, [("triangle", FAN)],
                cell_data={"gmsh:physical": [np.array([1, 1, 3, 3])],
                           "gmsh:geometrical": [np.ones(4, int)]},
                field_data={"Top Part": np.array([1, 2]), "top-part": np.array([3, 2])})
    text = _error(path)
    assert "'Top Part'" in text and "'top-part'" in text


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), count=st.integers(4, 60),
       divisions=st.sampled_from([2, 4]), clockwise=st.booleans())
def test_random_delaunay(tmp_path_factory, seed, count, divisions, clockwise):
    """Any Delaunay triangulation converts, every invariant holding."""
    from scipy.spatial import Delaunay

    rng = np.random.default_rng(seed)
    points = rng.random((count, 2)) * [3.0, 1.0]
    tri = Delaunay(points).simplices
    areas = _areas(points, tri)
    keep = np.abs(areas) > 1e-6
    tri = tri[keep]
    tri[areas[keep] < 0] = tri[areas[keep] < 0][:, ::-1]
    if clockwise:
        tri = tri[:, ::-1]
    path = tmp_path_factory.mktemp("delaunay") / "d.vtu"
    meshio.write(path, meshio.Mesh(points, [("triangle", tri)]))
    try:
        case = read_triangle_mesh(path).case(divisions)
        topo = mesh_topology(case)
    except QuadmeshError as exc:     # dropping slivers can pinch the boundary
        assert "boundary passes through point" in str(exc)
        return
    mesh = refine(topo)
    check_mesh(mesh, topo)
    assert mesh.n_quads == 3 * (divisions // 2) ** 2 * tri.shape[0]


# --------------------------------------------------------------------------
# the command line


def _cli(*args):
    from click.testing import CliRunner

    from quadmesh.cli import main

    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def test_cli_convert_json(plates, tmp_path):
    import json

    out = tmp_path / "plate.inp"
    result = _cli("convert", plates["2.2"], "-o", out, "-o", tmp_path / "plate.msh",
                  "-n", 4, "--json")
    assert result.exit_code == 0, result.output
    summary = json.loads(result.stdout)
    triangles = summary["input"]["triangles"]
    assert summary["quads"] == 12 * triangles and summary["patches"] == triangles
    assert summary["scheme"] == "paper" and summary["smooth"] is None
    assert set(summary["sets"]["boundaries"]) == {"outer", "hole-1", "left-edge", "hole"}
    assert summary["sets"]["regions"] == {"plate-steel": 12 * triangles}
    assert {"load", "topology", "mesh", "quality", "write"} <= set(summary["seconds"])
    assert out.exists() and "*ELSET, ELSET=PLATE-STEEL" in out.read_text().upper()


@pytest.mark.parametrize("options", [[], ["--scheme", "blocks", "--smooth"],
                                     ["--order", "2", "--renumber", "rcm"]])
def test_cli_convert_options(plates, tmp_path, options):
    out = tmp_path / "plate.vtu"
    result = _cli("convert", plates["4.1"], "-o", out, *options)
    assert result.exit_code == 0, result.output
    back = meshio.read(out)
    kind = "quad8" if "--order" in options else "quad"
    assert [b.type for b in back.cells] == [kind]


def test_cli_convert_errors_exit_2(tmp_path):
    points = np.vstack([SQUARE, [[2, 0]]])
    path = _msh(tmp_path, points, [("triangle", np.vstack([FAN, [[1, 5, 1]]]))])
    out = tmp_path / "out.msh"
    result = _cli("convert", path, "-o", out)
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"Error: {path}: triangles[4]:")
    assert not out.exists() and list(tmp_path.iterdir()) == [path]


def test_cli_convert_warns_clockwise(tmp_path):
    path = _msh(tmp_path, SQUARE, [("triangle", FAN[:, ::-1])])
    result = _cli("convert", path, "-o", tmp_path / "out.vtk")
    assert result.exit_code == 0
    assert "Warning: " in result.stderr and "turn clockwise" in result.stderr


def test_bundled_gmsh_plate():
    """The README's example: cases/plate-gmsh.msh, made by the gmsh package."""
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "cases" / "plate-gmsh.msh"
    case, topo, mesh = _convert(path)
    check_mesh(mesh, topo, holes=1)
    assert mesh.n_quads == 3 * topo.n_patches == 729
    assert list(mesh.boundary_sets) == ["outer", "hole-1", "left-edge", "hole"]
    assert mesh.region_names == ("plate-steel",)
    assert np.array_equal(np.sort(mesh.boundary_sets["hole"], axis=0),
                          np.sort(mesh.boundary_sets["hole-1"], axis=0))


def test_cli_convert_checks_outputs_first(tmp_path):
    result = _cli("convert", tmp_path / "missing.msh", "-o", tmp_path / "out.xyz")
    assert result.exit_code == 2
    assert "out.xyz" in result.stderr and "missing.msh" not in result.stderr


@pytest.mark.parametrize("order", ["1", "2"], ids=["CPS4", "CPS8"])
def test_calculix_runs_a_converted_mesh(tmp_path, order):
    """CalculiX solves the converted Gmsh plate: the left edge fixed, the
    hole under pressure, both by the names of the Gmsh groups."""
    import os
    import shutil
    import subprocess
    from pathlib import Path

    ccx = shutil.which("ccx")
    if ccx is None:
        pytest.skip("CalculiX 'ccx' is not on PATH")
    source = Path(__file__).resolve().parent.parent / "cases" / "plate-gmsh.msh"
    result = _cli("convert", source, "--order", order, "-o", tmp_path / "mesh.inp")
    assert result.exit_code == 0, result.stderr
    (tmp_path / "job.inp").write_text(
        "*INCLUDE, INPUT=mesh.inp\n*MATERIAL, NAME=STEEL\n*ELASTIC\n210000., 0.3\n"
        "*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL\n1.\n*BOUNDARY\nleft-edge, 1, 2\n"
        "*STEP\n*STATIC\n*DSLOAD\nhole, P, 1.\n*NODE PRINT, NSET=NALL\nU\n*END STEP\n")
    run = subprocess.run([ccx, "-i", "job"], cwd=tmp_path, capture_output=True, text=True,
                         timeout=300, env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert run.returncode == 0 and "ERROR" not in run.stdout.upper(), run.stdout
    rows = [line.split() for line in (tmp_path / "job.dat").read_text().splitlines()]
    u = np.array([r[1:3] for r in rows if len(r) >= 3 and r[0].isdigit()], dtype=float)
    assert np.isfinite(u).all() and np.abs(u).max() > 0


# --------------------------------------------------------------------------
# mixed triangle/quad meshes: each quad an n x n grid, conforming with the
# triangles' quads by the numbering


def _mixed_plate(path, version: str = "4.1", size: float = 0.15) -> None:
    """A 2 x 1 plate, a hole of radius 0.2 at (0.5, 0.5): the left half (with
    the hole) triangles, the right half recombined into quads by Gmsh; surface
    groups 'Tri Part' and 'Quad Part', curve groups 'Left Edge', 'Right Edge'
    (on quad sides) and 'Hole'.  (cases/plate-mixed-gmsh.msh is this, 4.1.)"""
    gmsh.initialize()
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        occ = gmsh.model.occ
        left = occ.addRectangle(0, 0, 0, 1, 1)
        right = occ.addRectangle(1, 0, 0, 1, 1)
        disk = occ.addDisk(0.5, 0.5, 0, 0.2, 0.2)
        occ.cut([(2, left)], [(2, disk)])
        occ.fragment([(2, left)], [(2, right)])
        occ.synchronize()
        tri, quad = [], []
        for _, t in gmsh.model.getEntities(2):
            x, _, _ = occ.getCenterOfMass(2, t)
            (quad if x > 1 else tri).append(t)
        for t in quad:
            gmsh.model.mesh.setRecombine(2, t)
        gmsh.model.addPhysicalGroup(2, tri, name="Tri Part")
        gmsh.model.addPhysicalGroup(2, quad, name="Quad Part")
        edges = {"Left Edge": [], "Right Edge": [], "Hole": []}
        for _, t in gmsh.model.getEntities(1):
            x, y, _ = occ.getCenterOfMass(1, t)
            if abs(x - 0.5) < 1e-9 and abs(y - 0.5) < 1e-9:
                edges["Hole"].append(t)
            elif abs(x) < 1e-9:
                edges["Left Edge"].append(t)
            elif abs(x - 2) < 1e-9:
                edges["Right Edge"].append(t)
        for name, tags in edges.items():
            gmsh.model.addPhysicalGroup(1, tags, name=name)
        gmsh.option.setNumber("Mesh.MeshSizeMax", size)
        gmsh.model.mesh.generate(2)
        gmsh.option.setNumber("Mesh.MshFileVersion", float(version))
        gmsh.write(str(path))
    finally:
        gmsh.finalize()


@pytest.fixture(scope="module")
def mixed_plates(tmp_path_factory):
    return _in_both_versions(tmp_path_factory, "mixed", _mixed_plate)


def _cell_counts(path) -> tuple[int, int]:
    src = meshio.read(path)
    count = lambda kind: sum(len(b.data) for b in src.cells if b.type == kind)  # noqa: E731
    return count("triangle"), count("quad")


@pytest.mark.parametrize("version", ["4.1", "2.2"])
@pytest.mark.parametrize("out_version", ["4.1", "2.2"])
def test_mixed_gmsh_groups_survive(mixed_plates, version, out_version, tmp_path):
    triangles, quads = _cell_counts(mixed_plates[version])
    assert triangles > 0 and quads > 0
    source = _gmsh_groups(mixed_plates[version])
    case, topo, mesh = _convert(mixed_plates[version])
    check_mesh(mesh, topo, holes=1)
    assert topo.n_patches == triangles + quads and int(topo.is_quad.sum()) == quads
    assert mesh.n_quads == 3 * triangles + 4 * quads
    assert mesh.region_names == ("tri-part", "quad-part")
    assert np.bincount(mesh.region).tolist() == [3 * triangles, 4 * quads]
    out = tmp_path / "quads.msh"
    io.write(out, mesh, msh_version=out_version)
    back = _gmsh_groups(out)
    # every line of a boundary group is two sides at n = 2, on triangles or quads
    for name, group in (("left-edge", "Left Edge"), ("right-edge", "Right Edge"),
                        ("hole", "Hole")):
        assert back[(1, name)] == 2 * source[(1, group)] > 0, name
    assert back[(2, "tri-part")] == 3 * source[(2, "Tri Part")] == 3 * triangles
    assert back[(2, "quad-part")] == 4 * source[(2, "Quad Part")] == 4 * quads
    assert back[(1, "hole-1")] == back[(1, "hole")]


@pytest.mark.parametrize("scheme", ["paper", "blocks"])
def test_mixed_counts_scale_with_divisions(mixed_plates, scheme):
    from quadmesh.refinement.mesher import counts

    triangles, quads = _cell_counts(mixed_plates["4.1"])
    for n in (2, 4, 6):
        _, topo, mesh = _convert(mixed_plates["4.1"], n, scheme=scheme)
        assert mesh.n_quads == counts(topo, scheme).quads == \
            3 * (n // 2) ** 2 * triangles + n * n * quads
        check_mesh(mesh, topo, holes=1, scheme=scheme)


#: A unit square quad (nodes 1-4) beside two triangles (nodes 2, 5, 6, 3).
MIXED_POINTS = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [2, 0], [2, 1]], dtype=float)
MIXED_QUAD = np.array([[0, 1, 2, 3]])
MIXED_TRIANGLES = np.array([[1, 4, 5], [1, 5, 2]])


def _mixed_vtu(tmp_path, points=MIXED_POINTS, quads=MIXED_QUAD, triangles=MIXED_TRIANGLES,
               name="mixed.vtu"):
    path = tmp_path / name
    cells = [("quad", quads)] + ([("triangle", triangles)] if len(triangles) else [])
    meshio.write(path, meshio.Mesh(np.hstack([points, np.zeros((len(points), 1))]), cells))
    return path


@pytest.mark.parametrize("scheme", ["paper", "blocks"])
@pytest.mark.parametrize("n", [2, 4])
def test_mixed_by_hand_conforms(tmp_path, scheme, n):
    """The quad's side (2, 3) and the triangles' get the same n + 1 nodes."""
    _, topo, mesh = _convert(_mixed_vtu(tmp_path), n, scheme=scheme)
    check_mesh(mesh, topo, holes=0, scheme=scheme)
    assert mesh.n_quads == n * n + 2 * 3 * (n // 2) ** 2
    quad_nodes = np.unique(mesh.quads[topo.is_quad[mesh.patch]])
    tri_nodes = np.unique(mesh.quads[~topo.is_quad[mesh.patch]])
    shared = np.intersect1d(quad_nodes, tri_nodes)
    assert shared.size == n + 1
    assert np.allclose(mesh.points[shared, 0], 1.0)
    np.testing.assert_allclose(np.sort(mesh.points[shared, 1]), np.linspace(0, 1, n + 1))
    # the quad's grid: n x n quads of area 1 / n^2
    np.testing.assert_allclose(mesh.quad_areas()[topo.is_quad[mesh.patch]], 1 / n**2)


def test_quads_only(tmp_path):
    points = np.array([[0, 0], [1, 0], [2, 0], [0, 1], [1, 1.2], [2, 1]], dtype=float)
    path = _mixed_vtu(tmp_path, points, np.array([[0, 1, 4, 3], [1, 2, 5, 4]]), [])
    _, topo, mesh = _convert(path, 4)
    check_mesh(mesh, topo, holes=0)
    assert mesh.n_quads == 2 * 16 and topo.is_quad.all()


def test_mixed_all_clockwise_is_turned_round(tmp_path):
    path = _mixed_vtu(tmp_path, quads=MIXED_QUAD[:, ::-1], triangles=MIXED_TRIANGLES[:, ::-1])
    topo = mesh_topology(read_triangle_mesh(path).case())
    assert [w for w in topo.warnings if "clockwise" in w] == [
        f"{path}: all 3 cells (triangles and quads) turn clockwise (the mesh is seen "
        f"from -z); each was turned round"]
    check_mesh(refine(topo), topo, holes=0)


def test_mixed_second_order_cells(tmp_path):
    """quad8 cells are taken by their corners, with a warning."""
    points = np.vstack([MIXED_POINTS, [[0.5, 0], [1, 0.5], [0.5, 1], [0, 0.5]]])
    path = tmp_path / "quad8.vtu"
    meshio.write(path, meshio.Mesh(np.hstack([points, np.zeros((10, 1))]),
                                   [("quad8", np.array([[0, 1, 2, 3, 6, 7, 8, 9]])),
                                    ("triangle", MIXED_TRIANGLES)]))
    assert any("second-order quads" in w for w in read_triangle_mesh(path).warnings)
    _, topo, mesh = _convert(path)
    check_mesh(mesh, topo, holes=0)
    assert mesh.n_quads == 4 + 6


def test_bad_mixed_inverted_quad(tmp_path):
    points = np.vstack([MIXED_POINTS, [[3, 0], [3, 1]]])
    quads = np.array([[0, 1, 2, 3], [5, 7, 6, 4]])        # the second turns clockwise
    text = _error(_mixed_vtu(tmp_path, points, quads))
    assert "quad with nodes 6, 8, 7, 5 is inverted" in text and "quads[1]" in text


def test_bad_mixed_inverted_triangle(tmp_path):
    text = _error(_mixed_vtu(tmp_path, triangles=np.array([[1, 4, 5], [1, 2, 5]])))
    assert "triangle with nodes 2, 3, 6 is inverted" in text and "triangles[1]" in text


def test_bad_mixed_zero_area_quad(tmp_path):
    points = np.vstack([MIXED_POINTS, [[3, 0], [4, 0]]])
    quads = np.array([[0, 1, 2, 3], [4, 6, 7, 4 + 0]])
    quads[1] = [4, 6, 7, 1]                               # 2, 5, 7, 8 all on y = 0
    text = _error(_mixed_vtu(tmp_path, points, quads))
    assert "quad" in text and "zero area" in text and "quads[1]" in text


@pytest.mark.parametrize("corner, order, words", [
    ((0.3, 0.3), [0, 1, 2, 3], "not strictly convex"),         # a dart
    ((0.0, 1.0), [0, 1, 3, 2], "two of its sides cross"),      # a symmetric bow-tie
    ((0.2, 1.4), [0, 1, 3, 2], "not strictly convex"),         # a lopsided bow-tie
], ids=["dart", "bow-tie", "lopsided-bow-tie"])
def test_bad_mixed_non_convex_quad(tmp_path, corner, order, words):
    # the quad's fourth corner moved inside, or its corners taken out of order
    points = MIXED_POINTS.copy()
    points[3] = corner
    text = _error(_mixed_vtu(tmp_path, points, np.array([order])))
    assert words in text and "quads[0]" in text


def test_bad_mixed_hanging_node(tmp_path):
    # the triangles' side x = 1 has a node at (1, 0.5) that the quad lacks
    points = np.vstack([MIXED_POINTS, [[1, 0.5]]])
    triangles = np.array([[1, 4, 6], [6, 4, 5], [6, 5, 2]])
    text = _error(_mixed_vtu(tmp_path, points, triangles=triangles))
    assert "hanging node" in text and "node 7 at (1, 0.5)" in text and "quads[0]" in text


def test_bad_mixed_non_manifold_edge(tmp_path):
    # a second quad on the quad's side (2, 3): three cells on that edge
    points = np.vstack([MIXED_POINTS, [[1.5, 0.2], [1.5, 0.8]]])
    quads = np.array([[0, 1, 2, 3], [1, 6, 7, 2]])
    text = _error(_mixed_vtu(tmp_path, points, quads))
    assert "edge (2, 3)" in text and "3 patches" in text and "quads[" in text


def test_bad_mixed_node_reference(tmp_path):
    text = _error(_mixed_vtu(tmp_path, quads=np.array([[0, 1, 2, 9]])))
    assert "node 10" in text and "quads[0]" in text


def test_bad_mixed_collapsed_quad(tmp_path):
    text = _error(_mixed_vtu(tmp_path, quads=np.array([[0, 1, 2, 2]])))
    assert "names a node twice" in text and "quads[0]" in text


def test_bad_mixed_cell_in_two_regions():
    """A quad in two surface groups (Gmsh 4.1 can say so; 2.2's one tag cannot),
    through the checks every reader's cells and groups go through."""
    from quadmesh.input.convert import _imported

    blocks = [("triangle", MIXED_TRIANGLES), ("quad", MIXED_QUAD)]
    groups = [("a", "group", 0, np.array([0, 1])), ("a", "group", 1, np.array([0])),
              ("b", "group", 1, np.array([0]))]
    with pytest.raises(QuadmeshError) as info:
        _imported("m.msh", "m", MIXED_POINTS, blocks, groups)
    text = str(info.value)
    assert "a quad belongs to one region" in text and "quads[0]" in text


def test_cli_convert_mixed(mixed_plates, tmp_path):
    """Every later stage composes with quad patches: smoothing of both schemes
    (the blocks one level by level), second order, renumbering, the writers."""
    import json

    triangles, quads = _cell_counts(mixed_plates["4.1"])
    for options in (["--scheme", "blocks", "--smooth", "-n", "4"],
                    ["--smooth", "--order", "2", "--renumber", "rcm"],
                    ["--order", "2", "--quad9", "--scheme", "blocks"]):
        outs = [tmp_path / f"m{ext}" for ext in (".vtu", ".msh", ".inp", ".csv")]
        if "--quad9" in options:
            outs = outs[:2]
        result = _cli("convert", mixed_plates["4.1"], "--json", *options,
                      *[a for o in outs for a in ("-o", o)])
        assert result.exit_code == 0, result.output
        summary = json.loads(result.stdout)
        n = 4 if "-n" in options else 2
        assert summary["quads"] == 3 * (n // 2) ** 2 * triangles + n * n * quads
        assert summary["input"]["triangles"] == triangles
        assert summary["input"]["quads"] == quads
        assert summary["quality"]["n_invalid"] == 0
        np.testing.assert_allclose(summary["area"], 2 - np.pi * 0.04, rtol=2e-2)
        if "--scheme" in options and "--smooth" in options:
            assert summary["smooth"]["levels"] == [2, 4]
        back = meshio.read(outs[0])
        kind = "quad9" if "--quad9" in options else "quad8" if "--order" in options else "quad"
        assert [b.type for b in back.cells] == [kind]
        assert back.cells[0].data.shape[0] == summary["quads"]


def test_mixed_multilevel_smoothing_of_a_large_mesh(tmp_path):
    """Over 20k quads, the blocks scheme smooths level by level: the quad
    patches' grids are nested as the triangles' blocks are."""
    from quadmesh.improve.multilevel import smooth_blocks
    from quadmesh.measure.quality import scaled_jacobian

    path = tmp_path / "mixed.msh"
    _mixed_plate(path, size=0.15)
    _, topo, mesh = _convert(path, 12, scheme="blocks")
    assert mesh.n_quads > 20_000
    smoothed, report = smooth_blocks(topo, mesh)
    assert report.levels == (2, 6, 12)
    check_mesh(smoothed, topo, holes=1, scheme="blocks", patch_areas=False)
    assert scaled_jacobian(smoothed.points, smoothed.quads).min() >= \
        scaled_jacobian(mesh.points, mesh.quads).min()


def test_bundled_mixed_gmsh_plate():
    """cases/plate-mixed-gmsh.msh (the combination test's mixed input)."""
    from pathlib import Path

    path = Path(__file__).resolve().parent.parent / "cases" / "plate-mixed-gmsh.msh"
    triangles, quads = _cell_counts(path)
    case, topo, mesh = _convert(path)
    check_mesh(mesh, topo, holes=1)
    assert mesh.n_quads == 3 * triangles + 4 * quads
    assert list(mesh.boundary_sets) == ["outer", "hole-1", "left-edge", "right-edge", "hole"]
    assert mesh.region_names == ("tri-part", "quad-part")


@pytest.mark.parametrize("n, ratio", [(4, 2), (12, 3), (8, 4)])
def test_quad_patch_grid_is_nested(n, ratio):
    """A quad patch's fine grid is its coarse grid cut r x r: the prolongation
    gives every fine node's lattice position from the coarse nodes'."""
    from quadmesh.refinement import blocks

    fine, coarse = blocks.template(n, 0), blocks.template(n // ratio, 0)
    nodes, weights = blocks.prolongation(n, 0, ratio)
    for fine_c, coarse_c in ((fine.k, coarse.k), (fine.j, coarse.j)):
        np.testing.assert_allclose((weights * coarse_c[nodes]).sum(axis=1) * ratio, fine_c,
                                   atol=1e-12)
    assert fine.quads.shape[0] == n * n and list(fine.side_divisions) == [n] * 4


def test_cli_convert_bad_mixed_exits_2(tmp_path):
    points = MIXED_POINTS.copy()
    points[3] = (0.3, 0.3)                        # the quad is a dart
    path = _mixed_vtu(tmp_path, points)
    out = tmp_path / "out.msh"
    result = _cli("convert", path, "-o", out)
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"Error: {path}: quads[0]:")
    assert "not strictly convex" in lines[0]
    assert not out.exists() and list(tmp_path.iterdir()) == [path]


def test_cli_convert_mixed_max_quads(mixed_plates, tmp_path):
    """--max-quads is checked against the closed form, quad patches included."""
    triangles, quads = _cell_counts(mixed_plates["4.1"])
    total = 12 * triangles + 16 * quads                  # n = 4
    out = tmp_path / "m.vtu"
    result = _cli("convert", mixed_plates["4.1"], "-n", 4, "--max-quads", total - 1, "-o", out)
    assert result.exit_code == 2 and f"{total:,} quads" in result.stderr
    assert not out.exists()
    result = _cli("convert", mixed_plates["4.1"], "-n", 4, "--max-quads", total, "-o", out)
    assert result.exit_code == 0 and out.exists()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), rows=st.integers(1, 6), columns=st.integers(1, 6),
       divisions=st.sampled_from([2, 4]), scheme=st.sampled_from(["paper", "blocks"]),
       clockwise=st.booleans())
def test_random_mixed_grids(tmp_path_factory, seed, rows, columns, divisions, scheme,
                            clockwise):
    """Jittered grids, each cell a quad or two triangles (either diagonal) at
    random: every invariant, and n^2 quads per quad, 3 (n/2)^2 per triangle."""
    rng = np.random.default_rng(seed)
    ids = np.arange((rows + 1) * (columns + 1)).reshape(rows + 1, columns + 1)
    y, x = np.meshgrid(np.arange(rows + 1.0), np.arange(columns + 1.0), indexing="ij")
    points = np.stack([x.ravel(), y.ravel()], axis=1) + rng.uniform(-0.2, 0.2, (ids.size, 2))
    a, b, c, d = (v.ravel() for v in (ids[:-1, :-1], ids[:-1, 1:], ids[1:, 1:], ids[1:, :-1]))
    kind = rng.integers(0, 3, a.size)              # 0: quad, 1 and 2: the two diagonals
    quads = np.stack([a, b, c, d], axis=1)[kind == 0]
    one, two = kind == 1, kind == 2
    triangles = np.concatenate([np.stack([a, b, c], axis=1)[one], np.stack([a, c, d], axis=1)[one],
                                np.stack([a, b, d], axis=1)[two], np.stack([b, c, d], axis=1)[two]])
    if clockwise:
        quads, triangles = quads[:, ::-1], triangles[:, ::-1]
    path = tmp_path_factory.mktemp("mixed-grid") / "g.vtu"
    cells = [(k, v) for k, v in (("quad", quads), ("triangle", triangles)) if len(v)]
    meshio.write(path, meshio.Mesh(np.hstack([points, np.zeros((ids.size, 1))]), cells))
    _, topo, mesh = _convert(path, divisions, scheme=scheme)
    check_mesh(mesh, topo, holes=0, scheme=scheme)
    assert mesh.n_quads == divisions**2 * len(quads) + 3 * (divisions // 2) ** 2 * len(triangles)
    assert topo.reoriented.all() == clockwise


@pytest.mark.parametrize("n", [2, 4])
def test_mixed_quality_summary_agrees(n):
    """The summary's exact path covers the triangles only (a quad patch is a
    grid, not the paper's split): it agrees with the full metrics pass."""
    from pathlib import Path

    from quadmesh.measure import quality as Q

    path = Path(__file__).resolve().parent.parent / "cases" / "plate-mixed-gmsh.msh"
    _, topo, mesh = _convert(path, n)
    assert int(mesh.exact.weights.sum()) == 3 * (n // 2) ** 2 * int((~topo.is_quad).sum())
    # the exact path is taken from EXACT_MIN_WEIGHT quads a representative on;
    # forced here so that it is checked at these small n
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(Q, "EXACT_MIN_WEIGHT", 1)
        assert Q.summary_path(mesh) == "mixed"
        got = Q.summary_of_mesh(mesh)
    assert Q.summary_path(mesh) == "fused"
    ref = Q.summary(Q.metrics(mesh.points, mesh.quads))
    assert set(got) == set(ref)
    for key, want in ref.items():
        if isinstance(want, float):
            assert abs(got[key] - want) <= 1e-12 * abs(want) + 1e-300, key
        else:
            assert got[key] == want, key


@pytest.mark.parametrize("command", [
    ["build"], ["check"], ["decompose"], ["sweep", "--refine", "1,2"]])
def test_a_mesh_given_to_a_case_command_points_to_convert(command, tmp_path):
    """A mesh file where a case belongs is one located error naming
    ``quadmesh convert`` (not a YAML complaint), exit 2, nothing written."""
    from pathlib import Path

    mesh = Path(__file__).resolve().parent.parent / "cases" / "plate-mixed-gmsh.msh"
    out = tmp_path / "out.vtu" if command[0] != "sweep" else tmp_path / "out-{divisions}.vtu"
    args = [*command, mesh] + ([] if command[0] == "check" else ["-o", out])
    result = _cli(*args)
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1
    assert lines[0] == (f"Error: {mesh}: a mesh file, not a case: `quadmesh convert {mesh} "
                        f"-o OUT` makes an all-quad mesh of a triangle or mixed mesh")
    assert list(tmp_path.iterdir()) == []
