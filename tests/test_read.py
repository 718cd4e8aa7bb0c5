"""quadmesh.io.read: quad meshes from meshio's formats and Abaqus decks, bad files."""

from __future__ import annotations

import textwrap

import meshio
import numpy as np
import pytest

from quadmesh import io
from quadmesh.errors import MeshReadError

from test_writers import REPO, crack_mesh, grid_mesh


@pytest.mark.parametrize("ext", [".inp", ".vtu", ".vtk", ".msh"])
def test_round_trip_of_our_own_files(tmp_path, ext):
    mesh = crack_mesh()
    path = tmp_path / f"m{ext}"
    io.write(path, mesh)
    notes = []
    back = io.read(path, notes)
    assert notes == []
    np.testing.assert_array_equal(back.quads, mesh.quads)
    np.testing.assert_array_equal(back.points, mesh.points)   # coincident nodes kept apart
    assert back.name == "m" and back.patch.shape == (mesh.n_quads,)


def test_gmsh_files_quad8_and_lines(tmp_path):
    """A Gmsh mesh: boundary lines skipped silently, quad8 read by its corners."""
    gmsh = pytest.importorskip("gmsh")
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add("plate")
        occ = gmsh.model.occ
        occ.cut([(2, occ.addRectangle(0, 0, 0, 1, 1))], [(2, occ.addDisk(0.5, 0.5, 0, 0.2, 0.2))])
        occ.synchronize()
        gmsh.option.setNumber("Mesh.MeshSizeMax", 0.2)
        gmsh.option.setNumber("Mesh.SubdivisionAlgorithm", 1)
        gmsh.model.mesh.generate(2)
        gmsh.write(str(tmp_path / "q4.msh"))
        gmsh.write(str(tmp_path / "q4.inp"))
        gmsh.option.setNumber("Mesh.SecondOrderIncomplete", 1)
        gmsh.model.mesh.setOrder(2)
        gmsh.write(str(tmp_path / "q8.msh"))
        gmsh.write(str(tmp_path / "q8.inp"))
    finally:
        gmsh.finalize()
    meshes = {}
    for name in ("q4.msh", "q4.inp", "q8.msh", "q8.inp"):
        notes = []
        meshes[name] = io.read(tmp_path / name, notes)
        assert notes == []
    q4 = meshes["q4.msh"]
    assert q4.n_quads > 20 and (q4.quad_areas() > 0).all()
    for other in ("q4.inp", "q8.msh", "q8.inp"):
        # Gmsh's .inp writer prints 14 significant digits
        np.testing.assert_allclose(meshes[other].points[meshes[other].quads],
                                   q4.points[q4.quads], rtol=0, atol=1e-12)


def _deck(tmp_path, text, name="deck.inp"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def test_inp_types_ids_and_continuation_lines(tmp_path):
    path = _deck(tmp_path, """\
        *HEADING
        two quads with sparse ids, a wrapped element line and a triangle
        ** a comment
        *Node, NSET=ALL
        10, 0.0, 0.0, 0.0
        20, 1.0, 0.0, 0.0
        30, 1.0, 1.0, 0.0
        40, 0.0, 1.0, 0.0
        50, 2.0, 0.0, 0.0
        60, 2.0, 1.0, 0.0
        *ELEMENT, TYPE=cpe4r, ELSET=A
        1, 10, 20,
           30, 40
        *Element, type=CAX4
        2, 20, 50, 60, 30
        *ELEMENT, TYPE=CPS3
        3, 10, 20, 30
        *ELEMENT, TYPE=T2D2
        4, 10, 20
        *NSET, NSET=B
        10, 20
        """)
    notes = []
    mesh = io.read(path, notes)
    np.testing.assert_array_equal(mesh.quads, [[0, 1, 2, 3], [1, 4, 5, 2]])
    assert len(notes) == 1 and "1 triangle" in notes[0]


def test_clockwise_files_are_measured_reversed(tmp_path):
    mesh = grid_mesh()
    flipped = meshio.Mesh(np.column_stack([mesh.points, np.zeros(mesh.n_nodes)]),
                          [("quad", mesh.quads[:, ::-1])])
    path = tmp_path / "cw.vtu"
    meshio.write(path, flipped)
    notes = []
    back = io.read(path, notes)
    assert "clockwise" in notes[0]
    assert (back.quad_areas() > 0).all()


@pytest.mark.parametrize("content,ext,message", [
    ("garbage\n", ".msh", "cannot read as gmsh"),
    ("*NODE\n1, 0, 0\n2, 1, 0\n3, 1, x\n", ".inp", ":4: not a number: 'x'"),
    ("*NODE\n1, 0, 0\n*ELEMENT, TYPE=CPS4\n1, 1, 2, 3, 4\n", ".inp", "node 2, which no"),
    ("*NODE\n1, 0, 0\n1, 1, 0\n", ".inp", "node 1 is defined twice"),
    ("*NODE\n1, 0, 0\n2, 1, 0\n3, 0, 1\n*ELEMENT, TYPE=CPS3\n1, 1, 2, 3\n", ".inp",
     r"no quadrilateral cells \(other cells: triangle\)"),
    ("*NODE\n1, 0, 0, 0\n2, 1, 0, 0\n3, 1, 1, 1\n4, 0, 1, 0\n*ELEMENT, TYPE=S4\n"
     "1, 1, 2, 3, 4\n", ".inp", "not a planar mesh"),
    ("*ELEMENT, TYPE=CPS4\n1, 1, 2, 3\n", ".inp", "rows of 5"),
    ("just text\n", ".inp", "not an Abaqus input deck"),
    ("", ".stl3", "unknown mesh format"),
])
def test_bad_files_are_one_line_errors(tmp_path, content, ext, message):
    path = tmp_path / f"bad{ext}"
    path.write_text(content)
    with pytest.raises(MeshReadError, match=message) as info:
        io.read(path)
    assert "\n" not in str(info.value) and str(path) in str(info.value)
    assert info.value.exit_code == 2


def test_missing_file_and_folder(tmp_path):
    with pytest.raises(MeshReadError, match="no such file"):
        io.read(tmp_path / "nope.vtu")
    with pytest.raises(MeshReadError, match="directory"):
        io.read(tmp_path)


@pytest.mark.parametrize("ext", [".vtu", ".vtk", ".msh"])
def test_cell_data_is_written(tmp_path, ext):
    mesh = grid_mesh()
    values = np.linspace(0.5, 1.0, mesh.n_quads)
    path = tmp_path / f"f{ext}"
    io.write(path, mesh, cell_data={"scaled_jacobian": values})
    back = meshio.read(path)
    np.testing.assert_array_equal(back.cell_data["scaled_jacobian"][0], values)
    with pytest.raises(ValueError, match="reserved"):
        io.write(path, mesh, cell_data={"patch": values})
    with pytest.raises(ValueError, match="shape"):
        io.write(path, mesh, cell_data={"x": values[:-1]})


@pytest.mark.parametrize("version", ["4.1", "2.2"])
def test_gmsh_opens_the_quality_views(tmp_path, version):
    """Gmsh itself reads the $ElementData of --quality-fields as views."""
    gmsh = pytest.importorskip("gmsh")
    from quadmesh import build, load_case
    from quadmesh.measure.quality import metrics

    mesh = build(load_case(REPO / "cases" / "square-hole-ring4.yaml"))
    fields = metrics(mesh.points, mesh.quads).as_dict()
    path = tmp_path / "q.msh"
    io.write(path, mesh, msh_version=version, cell_data=fields)
    gmsh.initialize(interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(path))
        views = gmsh.view.getTags()
        names = [gmsh.option.getString(f"View[{gmsh.view.getIndex(t)}].Name") for t in views]
        _, tags, data, _, _ = gmsh.view.getModelData(views[0], 0)
    finally:
        gmsh.finalize()
    assert names == list(fields)
    quads = np.asarray(tags) <= mesh.n_quads
    np.testing.assert_array_equal(np.ravel(data)[quads],
                                  fields["scaled_jacobian"][np.asarray(tags)[quads] - 1])
