"""quadmesh.io: every format read back by a real reader, atomic writes, errors.

Round trips compare arrays, never bytes (meshio puts its version in headers).
The consumers that matter are checked directly: the ``gmsh`` package opens the
.msh files and CalculiX (``ccx``) solves a small problem on the .inp mesh.
"""

from __future__ import annotations

import errno
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import meshio
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from quadmesh import io
from quadmesh.io import OutputError
from quadmesh.mesh import QuadMesh

REPO = Path(__file__).resolve().parents[1]


# --------------------------------------------------------------------------
# Sample meshes
# --------------------------------------------------------------------------


def grid_mesh(nx: int = 3, ny: int = 2) -> QuadMesh:
    """nx * ny quads, counter-clockwise, node a = i + j*(nx+1).

    Coordinates are negative on the left and need 16-17 significant digits
    (thirds, sevenths), so a writer that rounds or truncates is caught.
    """
    i, j = np.meshgrid(np.arange(nx + 1), np.arange(ny + 1))
    points = np.column_stack([-1.0 / 3.0 + i.ravel() / 7.0, -2.5 + j.ravel() / 3.0])
    a = (i[:-1, :-1] + j[:-1, :-1] * (nx + 1)).ravel()
    quads = np.column_stack([a, a + 1, a + nx + 2, a + nx + 1]).astype(np.int32)
    return QuadMesh(points, quads, np.arange(quads.shape[0], dtype=np.int32) % 2, "grid")


def crack_mesh() -> QuadMesh:
    """2x2 unit quads on [-1, 1] x [0, 2], cracked along x=0 from y=0 to y=1.

    Node index 9 sits exactly on node 1, (0, 0), but only the bottom-right
    quad uses it: coincident-but-distinct nodes no writer or reader may merge.
    """
    points = np.array(
        [[0, 0], [1, 0], [2, 0], [0, 1], [1, 1], [2, 1], [0, 2], [1, 2], [2, 2], [1, 0]],
        dtype=np.float64,
    ) - [1.0, 0.0]
    quads = np.array([[0, 1, 4, 3], [9, 2, 5, 4], [3, 4, 7, 6], [4, 5, 8, 7]], dtype=np.int64)
    return QuadMesh(points, quads, np.array([0, 1, 2, 2], dtype=np.int32), "crack")


MESHES = {"grid": grid_mesh, "crack": crack_mesh}

MESHIO_CASES = {  # id -> (file name, write() options, meshio reader format)
    "vtu": ("mesh.vtu", {}, "vtu"),
    "vtk": ("mesh.vtk", {}, "vtk"),
    "msh41": ("mesh.msh", {"msh_version": "4.1"}, "gmsh"),
    "msh22": ("mesh.msh", {"msh_version": "2.2"}, "gmsh"),
    "inp": ("mesh.inp", {"element_type": "CPS4"}, "abaqus"),  # meshio reads CPS4 only
}

ALL_CASES = {  # id -> (file name, write() options): one per format and variant
    "vtu": ("mesh.vtu", {}),
    "vtk": ("mesh.vtk", {}),
    "msh41": ("mesh.msh", {}),
    "msh22": ("mesh.msh", {"msh_version": "2.2"}),
    "inp": ("mesh.inp", {}),
    "csv": ("mesh.csv", {}),
}


@pytest.fixture(params=["o_tmpfile", "named_temp"])
def atomic_mode(request, monkeypatch):
    """Run a test with O_TMPFILE staging and with the named-temporary fallback."""
    if request.param == "named_temp":
        monkeypatch.setattr(io, "_tmpfile_supported", lambda: False)
    elif not io._tmpfile_supported():
        pytest.skip("O_TMPFILE or /proc/self/fd not available here")
    return request.param


def read_inp(path: Path) -> tuple[np.ndarray, np.ndarray, str, str]:
    """A tiny reader for our own decks: points (N, 2), quads (M, 4) 0-based,
    element type, and the *ELEMENT keyword line."""
    lines = path.read_text().splitlines()
    node_at = lines.index("*NODE, NSET=NALL")
    element_at = next(k for k, line in enumerate(lines) if line.startswith("*ELEMENT"))
    end = next((k for k, line in enumerate(lines) if k > element_at and line.startswith("*")),
               len(lines))
    node_lines = lines[node_at + 1 : element_at]
    nodes = np.array([[float(f) for f in line.split(",")] for line in node_lines])
    elements = np.array([[int(f) for f in line.split(",")] for line in lines[element_at + 1 : end]])
    assert (nodes[:, 0] == np.arange(1, len(nodes) + 1)).all()
    assert (elements[:, 0] == np.arange(1, len(elements) + 1)).all()
    element_type = lines[element_at].split("TYPE=")[1].split(",")[0]
    return nodes[:, 1:], elements[:, 1:] - 1, element_type, lines[element_at]


def folder_listing(folder: Path) -> list[str]:
    return sorted(os.listdir(folder))


# --------------------------------------------------------------------------
# Formats and options
# --------------------------------------------------------------------------


def test_supported_extensions_match_formats():
    assert io.supported_extensions() == (".csv", ".inp", ".msh", ".vtk", ".vtu")
    assert set(io.FORMATS) == set(io.supported_extensions())


def test_output_paths(tmp_path):
    assert io.output_paths(tmp_path / "out" / "m.csv") == [
        tmp_path / "out" / "m.nodes.csv",
        tmp_path / "out" / "m.elements.csv",
        tmp_path / "out" / "m.sets.csv",
    ]
    assert io.output_paths("a/b.VTU") == [Path("a/b.VTU")]


@pytest.mark.parametrize("case", ALL_CASES)
def test_write_returns_the_paths_it_wrote(tmp_path, case):
    name, options = ALL_CASES[case]
    paths = io.write(tmp_path / name, grid_mesh(), **options)
    assert paths == io.output_paths(tmp_path / name)
    assert sorted(p.name for p in paths) == folder_listing(tmp_path)
    assert all(p.stat().st_size > 0 for p in paths)


def test_extension_is_case_insensitive(tmp_path):
    io.write(tmp_path / "MESH.VTU", grid_mesh())
    assert meshio.read(tmp_path / "MESH.VTU", file_format="vtu").points.shape == (12, 3)


@pytest.mark.parametrize("name", ["mesh.stl", "mesh", "mesh.vtu.bak"])
def test_unknown_extension_is_a_usage_error_before_any_io(tmp_path, name):
    target = tmp_path / "not-created" / name
    with pytest.raises(OutputError) as info:
        io.write(target, grid_mesh())
    assert info.value.exit_code == 2
    assert info.value.path == target
    assert str(target) in str(info.value) and ".vtu" in str(info.value)
    assert "\n" not in str(info.value)
    assert not target.parent.exists()


@pytest.mark.parametrize(
    "options", [{"element_type": "C3D8"}, {"element_type": "CPS8"}, {"msh_version": "4.0"}]
)
def test_bad_option_is_a_usage_error(tmp_path, options):
    with pytest.raises(OutputError) as info:
        io.write(tmp_path / "mesh.msh", grid_mesh(), **options)
    assert info.value.exit_code == 2
    assert not (tmp_path / "mesh.msh").exists()


def test_malformed_mesh_is_a_value_error(tmp_path):
    mesh = grid_mesh()
    bad = QuadMesh(mesh.points, mesh.quads + 100, mesh.patch)
    with pytest.raises(ValueError, match="outside"):
        io.write(tmp_path / "mesh.vtu", bad)
    nan = QuadMesh(np.full_like(mesh.points, np.nan), mesh.quads, mesh.patch)
    with pytest.raises(ValueError, match="NaN"):
        io.write(tmp_path / "mesh.inp", nan)
    assert folder_listing(tmp_path) == []


# --------------------------------------------------------------------------
# Round trips through real readers
# --------------------------------------------------------------------------


@pytest.mark.parametrize("mesh_name", MESHES)
@pytest.mark.parametrize("case", MESHIO_CASES)
def test_meshio_reads_back_points_and_quads(tmp_path, case, mesh_name):
    name, options, reader_format = MESHIO_CASES[case]
    mesh = MESHES[mesh_name]()
    io.write(tmp_path / name, mesh, **options)

    back = meshio.read(tmp_path / name, file_format=reader_format)

    assert back.points.shape[0] == mesh.n_nodes  # coincident nodes not merged
    np.testing.assert_array_equal(back.points[:, :2], mesh.points)  # exact
    if back.points.shape[1] == 3:
        assert (back.points[:, 2] == 0).all()
    assert [block.type for block in back.cells] == ["quad"]
    np.testing.assert_array_equal(back.cells[0].data, mesh.quads)
    if case in ("vtu", "vtk"):
        np.testing.assert_array_equal(back.cell_data["patch"][0], mesh.patch)
    if case.startswith("msh"):
        assert back.field_data["domain"].tolist() == [1, 2]
        assert (back.cell_data["gmsh:physical"][0] == 1).all()


def test_vtu_and_vtk_points_are_3d(tmp_path):
    for name in ("mesh.vtu", "mesh.vtk"):
        io.write(tmp_path / name, grid_mesh())
        assert meshio.read(tmp_path / name).points.shape == (12, 3)


@pytest.mark.parametrize("mesh_name", MESHES)
@pytest.mark.parametrize("msh_version", io.MSH_VERSIONS)
def test_gmsh_opens_msh(tmp_path, msh_version, mesh_name):
    gmsh = pytest.importorskip("gmsh")
    mesh = MESHES[mesh_name]()
    target = tmp_path / "mesh.msh"
    io.write(target, mesh, msh_version=msh_version)
    assert target.read_bytes().startswith(f"$MeshFormat\n{msh_version} 1 8\n".encode())  # binary

    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.open(str(target))
        node_tags, coords, _ = gmsh.model.mesh.getNodes()
        types, element_tags, element_nodes = gmsh.model.mesh.getElements(dim=2)
        groups = gmsh.model.getPhysicalGroups()
        group_name = gmsh.model.getPhysicalName(2, 1)
    finally:
        gmsh.finalize()

    order = np.argsort(node_tags)
    assert node_tags[order].tolist() == list(range(1, mesh.n_nodes + 1))
    np.testing.assert_array_equal(coords.reshape(-1, 3)[order, :2], mesh.points)
    assert list(types) == [3]  # 4-node quadrangle
    assert len(element_tags[0]) == mesh.n_quads
    quads = element_nodes[0].reshape(-1, 4)[np.argsort(element_tags[0])] - 1
    np.testing.assert_array_equal(quads, mesh.quads)
    assert groups == [(2, 1)] and group_name == "domain"


@pytest.mark.parametrize("element_type", sorted(io.ELEMENT_TYPES))
def test_inp_layout(tmp_path, element_type):
    mesh = grid_mesh()
    io.write(tmp_path / "mesh.inp", mesh, element_type=element_type.lower())
    points, quads, written_type, element_line = read_inp(tmp_path / "mesh.inp")
    np.testing.assert_array_equal(points, mesh.points)
    np.testing.assert_array_equal(quads, mesh.quads)
    assert written_type == element_type
    assert element_line == f"*ELEMENT, TYPE={element_type}, ELSET=EALL"
    lines = (tmp_path / "mesh.inp").read_text().splitlines()
    assert lines[:3] == [
        "*HEADING",
        f"quadmesh mesh grid: 12 nodes, 6 {element_type} elements",
        "*NODE, NSET=NALL",
    ]
    assert max(len(field) for line in lines[3:15] for field in line.split(",")) <= 20


def assert_inp_number(read: float, value: float) -> None:
    """The accuracy io._real_texts promises at CalculiX's 20-character width."""
    if len(repr(value)) <= 20 or 0.01 <= abs(value) < 1e16:
        assert read == value
    elif 1e-3 <= abs(value) < 1e16:
        assert abs(read - value) <= 5e-16 * abs(value)
    elif 1e-5 <= abs(value) < 1e100:
        assert abs(read - value) <= 5e-15 * abs(value)
    else:
        assert abs(read - value) <= 5e-13 * abs(value)


@pytest.mark.parametrize(
    "value",
    [
        -1.0 / 3.0,
        -0.047619047619047616,
        -0.0047619047619047616,
        -0.012345678901234567,
        -0.0012345678901234567,
        -1.2345678901234567e-5,
        -1.2345678901234567e-100,
        5e-324,
        -1.7976931348623157e308,
        -123456.78901234567,
        1e16 / 3,
        -0.0,
    ],
)
def test_inp_numbers_fit_calculix_fields(value):
    (text,) = io._real_texts(np.array([value]), 20)
    assert len(text) <= 20
    if len(repr(value)) <= 20:
        assert text == repr(value)
    assert_inp_number(float(text), value)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=1, max_size=50))
def test_inp_numbers_are_exact_when_they_can_be(values):
    array = np.array(values, dtype=np.float64)
    texts = io._real_texts(array, 20)
    for value, text in zip(values, texts):
        assert len(text) <= 20
        assert_inp_number(float(text), value)


def test_inp_is_exact_for_coordinates_between_0_01_and_1e16(tmp_path):
    rng = np.random.default_rng(7)
    magnitude = 10.0 ** rng.uniform(-2, 15.9, size=(500, 2))
    points = np.where(rng.random((500, 2)) < 0.5, -1.0, 1.0) * magnitude
    quads = np.arange(500 - 500 % 4, dtype=np.int64).reshape(-1, 4)
    mesh = QuadMesh(points, quads, np.zeros(len(quads), dtype=np.int32))
    io.write(tmp_path / "mesh.inp", mesh)
    back, _, _, _ = read_inp(tmp_path / "mesh.inp")
    np.testing.assert_array_equal(back, points)


@pytest.mark.parametrize("mesh_name", MESHES)
def test_csv_round_trip_is_exact(tmp_path, mesh_name):
    mesh = MESHES[mesh_name]()
    rng = np.random.default_rng(3)
    awkward = mesh.points * (1 + rng.normal(scale=1e-9, size=mesh.points.shape))
    awkward[0] = [-1.2345678901234567e-300, 1.7976931348623157e308]
    mesh = QuadMesh(awkward, mesh.quads, mesh.patch, mesh.name)
    nodes_path, elements_path, _ = io.write(tmp_path / "out" / "mesh.csv", mesh)
    assert (nodes_path.name, elements_path.name) == ("mesh.nodes.csv", "mesh.elements.csv")

    node_lines = nodes_path.read_text().splitlines()
    element_lines = elements_path.read_text().splitlines()
    assert node_lines[0] == "id,x,y" and element_lines[0] == "id,n1,n2,n3,n4"
    rows = [line.split(",") for line in node_lines[1:]]
    assert [int(r[0]) for r in rows] == list(range(1, mesh.n_nodes + 1))
    assert [[float(r[1]), float(r[2])] for r in rows] == mesh.points.tolist()  # exact
    elements = np.array([[int(f) for f in line.split(",")] for line in element_lines[1:]])
    np.testing.assert_array_equal(elements[:, 0], np.arange(1, mesh.n_quads + 1))
    np.testing.assert_array_equal(elements[:, 1:], mesh.quads + 1)


def test_integer_fields_of_every_width():
    values = np.array([0, 1, 9, 10, 99, 100, 12345, 2**31 - 1, 2**32, 10**15], dtype=np.int64)
    chars, keep = io._int_field(values)
    texts = [bytes(c[k]).decode() for c, k in zip(chars, keep)]
    assert texts == [str(v) for v in values]


# --------------------------------------------------------------------------
# CalculiX, the real consumer of .inp
# --------------------------------------------------------------------------

CCX = shutil.which("ccx")

DECK = """\
*INCLUDE, INPUT=mesh.inp
*NSET, NSET=LEFT
{left}
*NSET, NSET=RIGHT
{right}
*MATERIAL, NAME=STEEL
*ELASTIC
210000., 0.3
*{section}, ELSET=EALL, MATERIAL=STEEL
{thickness}
*BOUNDARY
LEFT, 1, {fixed_dofs}
*STEP
*STATIC
*CLOAD
RIGHT, 1, 100.
*NODE PRINT, NSET=NALL
U
*END STEP
"""


def id_lines(ids: np.ndarray) -> str:
    """1-based ids, at most 16 per line as Abaqus requires."""
    chunks = np.array_split(ids, len(ids) // 16 + 1)
    return "\n".join(", ".join(map(str, chunk)) for chunk in chunks if len(chunk))


def metre_scale_mesh() -> QuadMesh:
    """grid_mesh in metres: |x| < 1e-3, so the .inp numbers take the 20-character
    fallback (e.g. -0.000333... written with 15 significant digits)."""
    mesh = grid_mesh()
    return QuadMesh(mesh.points * 1e-3, mesh.quads, mesh.patch, "metre")


@pytest.mark.skipif(CCX is None, reason="CalculiX 'ccx' is not on PATH (CI installs calculix-ccx)")
@pytest.mark.parametrize("mesh_name", [*MESHES, "metre"])
@pytest.mark.parametrize("element_type", ["CPS4", "CPE4", "CPS4R", "S4"])
def test_calculix_solves_on_inp(tmp_path, element_type, mesh_name):
    mesh = metre_scale_mesh() if mesh_name == "metre" else MESHES[mesh_name]()
    io.write(tmp_path / "mesh.inp", mesh, element_type=element_type)
    x = mesh.points[:, 0]
    shell = element_type.startswith("S")
    deck = DECK.format(
        left=id_lines(np.flatnonzero(x == x.min()) + 1),
        right=id_lines(np.flatnonzero(x == x.max()) + 1),
        section="SHELL SECTION" if shell else "SOLID SECTION",
        thickness="0.1" if shell else "1.",
        fixed_dofs="6" if shell else "2",
    )
    (tmp_path / "job.inp").write_text(deck)

    run = subprocess.run(
        [CCX, "-i", "job"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=120,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
    )

    assert run.returncode == 0, run.stdout + run.stderr
    assert "ERROR" not in run.stdout.upper()
    dat = (tmp_path / "job.dat").read_text()
    assert "displacements" in dat
    rows = [line.split() for line in dat.splitlines() if len(line.split()) == 4]
    u = np.array([[float(v) for v in row[1:]] for row in rows if row[0].isdigit()])
    assert u.shape[0] == mesh.n_nodes
    assert u[np.flatnonzero(x == x.max()), 0].sum() > 0  # the load does positive work
    assert np.allclose(u[np.flatnonzero(x == x.min()), 0], 0)


# --------------------------------------------------------------------------
# Determinism and silence
# --------------------------------------------------------------------------


@pytest.mark.parametrize("case", ALL_CASES)
def test_writes_are_byte_identical(tmp_path, case):
    name, options = ALL_CASES[case]
    first = io.write(tmp_path / "a" / name, crack_mesh(), **options)
    second = io.write(tmp_path / "b" / name, crack_mesh(), **options)
    assert [p.read_bytes() for p in first] == [p.read_bytes() for p in second]


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("case", ALL_CASES)
def test_no_warnings_and_no_output(tmp_path, capfd, case):
    """meshio 5.3.5 "warns" by printing on stderr, so check the streams too."""
    name, options = ALL_CASES[case]
    io.write(tmp_path / name, grid_mesh(), **options)
    out, err = capfd.readouterr()
    assert (out, err) == ("", "")


# --------------------------------------------------------------------------
# Atomic writes
# --------------------------------------------------------------------------


def test_missing_folders_are_created(tmp_path, atomic_mode):
    target = tmp_path / "a" / "b" / "c" / "mesh.vtu"
    assert io.write(target, grid_mesh()) == [target]
    assert folder_listing(target.parent) == ["mesh.vtu"]


def test_new_file_mode_follows_umask(tmp_path, atomic_mode):
    old_umask = os.umask(0o027)
    try:
        io.write(tmp_path / "mesh.inp", grid_mesh())
    finally:
        os.umask(old_umask)
    assert (tmp_path / "mesh.inp").stat().st_mode & 0o777 == 0o640


def test_body_failure_keeps_old_file(tmp_path, atomic_mode):
    target = tmp_path / "mesh.inp"
    target.write_bytes(b"old content\n")
    with pytest.raises(RuntimeError, match="midway"):
        with io.atomic_output(target) as staged:
            with open(staged, "wb") as fh:
                fh.write(b"partial")
            raise RuntimeError("midway")
    assert target.read_bytes() == b"old content\n"
    assert folder_listing(tmp_path) == ["mesh.inp"]


def test_atomic_output_replaces_on_success(tmp_path, atomic_mode):
    target = tmp_path / "mesh.inp"
    target.write_bytes(b"old content\n")
    with io.atomic_output(target) as staged:
        assert not Path(staged).name.startswith("mesh.inp")
        Path(staged).write_bytes(b"new")
        assert target.read_bytes() == b"old content\n"  # nothing published yet
    assert target.read_bytes() == b"new"
    assert folder_listing(tmp_path) == ["mesh.inp"]


@pytest.mark.parametrize("case", ["vtu", "msh41", "inp", "csv"])
def test_writer_failure_midway_keeps_old_files(tmp_path, monkeypatch, atomic_mode, case):
    name, options = ALL_CASES[case]
    targets = io.output_paths(tmp_path / name)
    for target in targets:
        target.write_bytes(b"old " + target.name.encode())

    def broken_meshio_write(path, *args, **kwargs):
        Path(path).write_bytes(b"half a mesh")
        raise RuntimeError("writer crashed midway")

    def broken_msh_write(fh, *args, **kwargs):
        fh.write(b"half a mesh")
        raise RuntimeError("writer crashed midway")

    calls = []

    def broken_rows(fh, *args):
        calls.append(1)
        fh.write(b"1,2,3,4,5\n")
        if len(calls) == 1:  # the second file of a .csv pair fails
            raise RuntimeError("writer crashed midway")

    def broken_vtu(fh, *args, **kwargs):
        fh.write(b"<?xml half a mesh")
        raise RuntimeError("writer crashed midway")

    monkeypatch.setattr(meshio, "write", broken_meshio_write)
    monkeypatch.setattr(io, "write_msh", broken_msh_write)
    monkeypatch.setattr(io, "_write_element_rows", broken_rows)
    monkeypatch.setattr(io, "write_vtu", broken_vtu)
    with pytest.raises(RuntimeError, match="midway"):
        io.write(tmp_path / name, grid_mesh(), **options)

    for target in targets:
        assert target.read_bytes() == b"old " + target.name.encode()
    assert folder_listing(tmp_path) == sorted(t.name for t in targets)


@pytest.mark.parametrize("case", ["vtu", "inp", "csv"])
def test_disk_full_is_an_output_error(tmp_path, monkeypatch, atomic_mode, case):
    """ENOSPC often surfaces only at fsync (delayed allocation); simulate it there."""
    name, options = ALL_CASES[case]
    targets = io.output_paths(tmp_path / name)
    for target in targets:
        target.write_bytes(b"good old mesh")

    def full_disk(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, "fsync", full_disk)
    with pytest.raises(OutputError) as info:
        io.write(tmp_path / name, grid_mesh(), **options)

    assert info.value.exit_code == 1
    assert "No space left on device" in info.value.message
    assert str(info.value.path) in info.value.message
    assert "\n" not in info.value.message and "/proc/" not in info.value.message
    for target in targets:
        assert target.read_bytes() == b"good old mesh"
    assert folder_listing(tmp_path) == sorted(t.name for t in targets)


def test_failed_rename_leaves_no_temporary(tmp_path, monkeypatch, atomic_mode):
    target = tmp_path / "mesh.inp"
    target.write_bytes(b"good old mesh")

    def failing_replace(*args, **kwargs):
        raise OSError(errno.EIO, os.strerror(errno.EIO))

    monkeypatch.setattr(os, "replace", failing_replace)
    with pytest.raises(OutputError, match="Input/output error") as info:
        io.write(target, grid_mesh())
    assert info.value.exit_code == 1
    assert target.read_bytes() == b"good old mesh"
    assert folder_listing(tmp_path) == ["mesh.inp"]


def test_parent_is_a_file(tmp_path, atomic_mode):
    blocker = tmp_path / "results"
    blocker.write_text("not a folder")
    target = blocker / "run1" / "mesh.vtu"
    with pytest.raises(OutputError) as info:
        io.write(target, grid_mesh())
    assert info.value.exit_code == 1
    assert str(target) in info.value.message
    assert f"{blocker} is not a folder" in info.value.message
    assert blocker.read_text() == "not a folder"


def test_target_is_a_folder(tmp_path, atomic_mode):
    (tmp_path / "mesh.vtu").mkdir()
    with pytest.raises(OutputError, match="is a folder") as info:
        io.write(tmp_path / "mesh.vtu", grid_mesh())
    assert info.value.exit_code == 1
    assert folder_listing(tmp_path) == ["mesh.vtu"]


def test_read_only_folder(tmp_path, atomic_mode):
    """/proc/self is not writable even for root: EACCES/EPERM/EROFS -> exit 1."""
    with pytest.raises(OutputError) as info:
        io.write(Path("/proc/self/mesh.vtu"), grid_mesh())
    assert info.value.exit_code == 1
    assert "/proc/self/mesh.vtu" in info.value.message


CHILD = textwrap.dedent(
    """
    import sys
    import numpy as np
    from quadmesh import io
    from quadmesh.mesh import QuadMesh

    target, n = sys.argv[1], int(sys.argv[2])
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1))
    points = np.column_stack([-1.0 / 3.0 + i.ravel() / 7.0, j.ravel() / 3.0])
    a = (i[:-1, :-1] + j[:-1, :-1] * (n + 1)).ravel()
    quads = np.column_stack([a, a + 1, a + n + 2, a + n + 1]).astype(np.int32)
    mesh = QuadMesh(points, quads, np.zeros(len(quads), dtype=np.int32))
    if len(sys.argv) > 3:  # a real I/O failure: the kernel's file-size limit
        import resource, signal
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # get EFBIG, not a signal
        resource.setrlimit(resource.RLIMIT_FSIZE, (int(sys.argv[3]),) * 2)
    print("writing", flush=True)
    try:
        io.write(target, mesh)
    except io.OutputError as error:
        print(error.message, file=sys.stderr)
        sys.exit(error.exit_code)
    print("done", flush=True)
    """
)


def start_child(*args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-c", CHILD, *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": str(REPO)},
    )


def staged_size(pid: int, folder: Path) -> int:
    """Bytes written so far to a file the process holds open in ``folder``."""
    size = 0
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            link = os.readlink(f"/proc/{pid}/fd/{fd}")
            if link.startswith(f"{folder}/"):
                size = max(size, os.stat(f"/proc/{pid}/fd/{fd}").st_size)
        except OSError:  # fd closed meanwhile
            pass
    return size


@pytest.mark.skipif(not io._tmpfile_supported(), reason="needs O_TMPFILE and /proc")
@pytest.mark.parametrize("name", ["mesh.vtu", "mesh.inp"])
def test_sigkill_mid_write_keeps_old_file(tmp_path, name):
    target = tmp_path / name
    target.write_bytes(b"the good old mesh\n")
    with start_child(str(target), "1415") as child:  # 2M quads: a write of ~1-3 s
        try:
            assert child.stdout.readline() == "writing\n"
            deadline = time.monotonic() + 60
            while staged_size(child.pid, tmp_path) < 1_000_000:  # well inside the write
                assert child.poll() is None, "child finished before it could be killed"
                assert time.monotonic() < deadline, "child never started writing"
                time.sleep(0.002)
        finally:
            child.send_signal(signal.SIGKILL)  # its own pid, never a name
        out, _ = child.communicate(timeout=30)
    assert child.returncode == -signal.SIGKILL
    assert "done" not in out
    assert target.read_bytes() == b"the good old mesh\n"
    assert folder_listing(tmp_path) == [name]


@pytest.mark.parametrize("name", ["mesh.vtu", "mesh.msh", "mesh.inp", "mesh.csv"])
def test_real_write_error_keeps_old_file(tmp_path, name):
    """RLIMIT_FSIZE makes the kernel fail the write (EFBIG) partway through."""
    targets = io.output_paths(tmp_path / name)
    for target in targets:
        target.write_bytes(b"the good old mesh\n")
    with start_child(str(tmp_path / name), "300", str(1 << 20)) as child:  # ~6 MB > 1 MB
        out, err = child.communicate(timeout=120)
    assert child.returncode == 1, err
    # The first file written fails (for .csv: the nodes table).
    assert err.startswith(f"cannot write {targets[0]}: File too large")
    assert err.count("\n") == 1
    assert "done" not in out
    for target in targets:
        assert target.read_bytes() == b"the good old mesh\n"
    assert folder_listing(tmp_path) == sorted(t.name for t in targets)


def test_streaming_vtu_matches_meshio_writer(tmp_path):
    """Our streaming VTU reads back (meshio) exactly as meshio's own file does."""
    from quadmesh.io.vtu import write_vtu

    mesh = grid_mesh()
    ours = tmp_path / "ours.vtu"
    with open(ours, "wb") as fh:
        write_vtu(fh, mesh.points, mesh.quads, cell_data={"patch": mesh.patch},
                  point_data={"flag": np.arange(mesh.n_nodes) % 2 == 0,
                              "vec": np.stack([mesh.points[:, 0]] * 3, axis=1)})
    back = meshio.read(ours)
    np.testing.assert_array_equal(back.points[:, :2], mesh.points)
    assert (back.points[:, 2] == 0).all()
    np.testing.assert_array_equal(back.cells_dict["quad"], mesh.quads)
    np.testing.assert_array_equal(back.cell_data["patch"][0], mesh.patch)
    np.testing.assert_array_equal(back.point_data["flag"], np.arange(mesh.n_nodes) % 2 == 0)
    assert back.point_data["vec"].shape == (mesh.n_nodes, 3)
    reference = tmp_path / "meshio.vtu"
    meshio.write(reference, meshio.Mesh(back.points, [("quad", mesh.quads)]),
                 binary=True, compression=None)
    np.testing.assert_array_equal(meshio.read(reference).points, back.points)


def test_streaming_vtu_blocks_do_not_change_the_file(tmp_path, monkeypatch):
    import quadmesh.io.vtu as vtu

    mesh = grid_mesh()
    whole = tmp_path / "whole.vtu"
    io.write(whole, mesh)
    monkeypatch.setattr(vtu, "BLOCK", 3)          # many partial blocks
    small = tmp_path / "small.vtu"
    io.write(small, mesh)
    assert whole.read_bytes() == small.read_bytes()


@pytest.mark.parametrize("ext", [".vtu", ".msh", ".inp", ".csv", ".vtk"])
def test_writers_report_progress_of_every_row(tmp_path, ext):
    """The progress callback adds up to nodes + elements, in several steps for a
    streamed format (a progress bar of a big write moves)."""
    import quadmesh

    mesh = quadmesh.build(quadmesh.load_case(REPO / "cases" / "annulus-16.yaml"),
                          divisions=64)
    steps = []
    io.write(tmp_path / f"m{ext}", mesh, progress=steps.append)
    assert sum(steps) == mesh.n_nodes + mesh.n_quads
    assert all(s > 0 for s in steps)
    if ext != ".vtk":                  # meshio's writer reports once, at the end
        assert len(steps) >= 2
