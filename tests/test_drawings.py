"""Outlines from drawings: DXF (made here with ezdxf) and SVG (written by hand)."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import tempfile
import textwrap
from pathlib import Path

import meshio
import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import Phase, example, given, settings, strategies as st

from quadmesh.input.case import load_case
from quadmesh.input.features import FEATURE_FRACTION
from quadmesh.cli import main
from quadmesh.input.drawings import read_drawing

from invariants import check_mesh
from quadmesh.refinement.mesher import refine
from quadmesh.topology.coarse import coarse_topology

ezdxf = pytest.importorskip("ezdxf")
pytest.importorskip("svgelements")

# The part: a 2 x 1 plate whose top-right corner is a fillet of radius 0.25
# (an LWPOLYLINE bulge) on layer 0, a hole of radius 0.2 on layer "Hole", and a
# slot of two LINEs and two ARCs (length 0.4, radius 0.1) on layer "Slot A".
W, H, FILLET = 2.0, 1.0, 0.25
HOLE_C, HOLE_R = (0.5, 0.5), 0.2
SLOT_X0, SLOT_X1, SLOT_Y, SLOT_R = 1.1, 1.5, 0.45, 0.1
EXACT = (W * H - (4 - math.pi) / 4 * FILLET ** 2 - math.pi * HOLE_R ** 2
         - ((SLOT_X1 - SLOT_X0) * 2 * SLOT_R + math.pi * SLOT_R ** 2))
ARCS = {"layer-0": ((W - FILLET, H - FILLET), FILLET), "hole": (HOLE_C, HOLE_R)}


def mesh_of(case):
    """The (unsmoothed) mesh of ``case``, checked by every invariant."""
    topo = coarse_topology(case)
    mesh = refine(topo)
    check_mesh(mesh, topo)
    return mesh


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def plate_dxf(path, units=4):
    doc = ezdxf.new(units=units)
    msp = doc.modelspace()
    bulge = math.tan(math.radians(90) / 4)          # a quarter turn, counter-clockwise
    msp.add_lwpolyline([(0, 0, 0), (W, 0, 0), (W, H - FILLET, bulge), (W - FILLET, H, 0),
                        (0, H, 0)], format="xyb", close=True)
    msp.add_circle(HOLE_C, HOLE_R, dxfattribs={"layer": "Hole"})
    slot = {"layer": "Slot A"}
    # drawn in a scrambled order and directions: loops are assembled from loose ends
    msp.add_arc((SLOT_X1, SLOT_Y), SLOT_R, -90, 90, dxfattribs=slot)
    msp.add_line((SLOT_X0, SLOT_Y - SLOT_R), (SLOT_X1, SLOT_Y - SLOT_R), dxfattribs=slot)
    msp.add_arc((SLOT_X0, SLOT_Y), SLOT_R, 90, 270, dxfattribs=slot)
    msp.add_line((SLOT_X0, SLOT_Y + SLOT_R), (SLOT_X1, SLOT_Y + SLOT_R), dxfattribs=slot)
    doc.saveas(path)
    return path


def side_nodes(mesh, name):
    sides = mesh.boundary_sets[name]
    q, s = sides[:, 0], sides[:, 1]
    return np.unique(np.concatenate([mesh.quads[q, s], mesh.quads[q, (s + 1) % 4]]))


def chord_bound(mesh, names_radii) -> float:
    """A bound on the area between the arcs and their boundary chords."""
    total = 0.0
    for name, (center, radius) in names_radii.items():
        sides = mesh.boundary_sets[name]
        q, s = sides[:, 0], sides[:, 1]
        a = mesh.points[mesh.quads[q, s]]
        b = mesh.points[mesh.quads[q, (s + 1) % 4]]
        chord = np.hypot(*(b - a).T)
        angle = 2 * np.arcsin(np.minimum(1.0, chord / (2 * radius)))
        total += float((0.5 * radius ** 2 * (angle - np.sin(angle))).sum())
    return total


def quad_area(mesh) -> float:
    x, y = mesh.points[mesh.quads, 0], mesh.points[mesh.quads, 1]
    return float(0.5 * (x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum())


def test_dxf_part_area_arcs_and_sets(tmp_path):
    case = load_case(plate_dxf(tmp_path / "part.dxf"), size=0.04)
    assert case.domain.area() == pytest.approx(EXACT, rel=1e-12)
    assert [b.name for b in case.boundaries] == ["layer-0", "hole", "slot-a"]
    assert any("millimeters ($INSUNITS 4)" in w for w in case.warnings)
    mesh = mesh_of(case)
    # the mesh's chords cut the arcs: the area is short by at most the segments
    slot = {"slot-a": ((SLOT_X0, SLOT_Y), SLOT_R)}
    bound = chord_bound(mesh, {**ARCS, **slot})
    assert bound > 0
    assert abs(quad_area(mesh) - EXACT) <= bound * (1 + 1e-9) + 1e-12
    # nodes on the true arcs: the fillet (the corner quadrant of layer 0), the
    # hole, and the slot's two half circles
    outline = mesh.points[side_nodes(mesh, "layer-0")]
    corner = outline[(outline[:, 0] >= W - FILLET - 1e-12) & (outline[:, 1] >= H - FILLET - 1e-12)]
    assert len(corner) >= 4
    assert np.abs(np.hypot(*(corner - ARCS["layer-0"][0]).T) - FILLET).max() < 1e-9
    hole = mesh.points[side_nodes(mesh, "hole")]
    assert np.abs(np.hypot(*(hole - HOLE_C).T) - HOLE_R).max() < 1e-9
    slot_nodes = mesh.points[side_nodes(mesh, "slot-a")]
    for x0, left in ((SLOT_X0, True), (SLOT_X1, False)):
        cap = slot_nodes[slot_nodes[:, 0] <= x0 + 1e-12] if left else \
            slot_nodes[slot_nodes[:, 0] >= x0 - 1e-12]
        assert len(cap) >= 4
        assert np.abs(np.hypot(*(cap - (x0, SLOT_Y)).T) - SLOT_R).max() < 1e-9
    assert {"outer", "hole-1", "hole-2", "layer-0", "hole", "slot-a"} <= set(mesh.boundary_sets)


def test_dxf_case_file_with_layers_units_and_tolerance(tmp_path):
    plate_dxf(tmp_path / "part.dxf")
    (tmp_path / "case.yaml").write_text(textwrap.dedent("""\
        domain:
          file: part.dxf
          dxf_layers: ["0", hole]
          units: m
          tolerance: 1.0e-9
        size: 0.00004
        """))
    case = load_case(tmp_path / "case.yaml")
    assert [b.name for b in case.boundaries] == ["layer-0", "hole"]      # no slot
    assert len(case.domain.holes) == 1
    exact_m = (W * H - (4 - math.pi) / 4 * FILLET ** 2 - math.pi * HOLE_R ** 2) * 1e-6
    assert case.domain.area() == pytest.approx(exact_m, rel=1e-9)
    assert any("scaled by 0.001 to m" in w for w in case.warnings)


def test_build_dxf_directly_and_calculix_runs_it(tmp_path):
    part = plate_dxf(tmp_path / "part.dxf")
    result = invoke("build", part, "--size", "0.05", "-o", tmp_path / "part.inp")
    assert result.exit_code == 0, result.stderr
    assert "Warning: " in result.stderr and "$INSUNITS 4" in result.stderr
    text = (tmp_path / "part.inp").read_text()
    for name in ("layer-0", "hole", "slot-a"):
        assert f"*NSET, NSET={name}\n" in text and f"*SURFACE, NAME={name}," in text
    if shutil.which("ccx") is None:
        pytest.skip("CalculiX 'ccx' is not on PATH (CI installs calculix-ccx)")
    (tmp_path / "job.inp").write_text(textwrap.dedent("""\
        *INCLUDE, INPUT=part.inp
        *MATERIAL, NAME=STEEL
        *ELASTIC
        210000., 0.3
        *SOLID SECTION, ELSET=EALL, MATERIAL=STEEL
        1.
        *BOUNDARY
        hole, 1, 2
        *STEP
        *STATIC
        *DSLOAD
        slot-a, P, 1.
        *NODE FILE
        U
        *END STEP
        """))
    run = subprocess.run(["ccx", "-i", "job"], cwd=tmp_path, capture_output=True, text=True,
                         env={**os.environ, "OMP_NUM_THREADS": "1"}, timeout=300)
    assert run.returncode == 0 and "*ERROR" not in run.stdout, run.stdout[-2000:]
    frd = (tmp_path / "job.frd").read_text()
    assert " -4  DISP" in frd


def test_polyline_and_spline_and_ellipse(tmp_path):
    """POLYLINE bulges are arcs; a SPLINE side and an ELLIPSE hole are flattened."""
    doc = ezdxf.new()
    msp = doc.modelspace()
    pl = msp.add_polyline2d([(0, 0), (4, 0), (4, 2)], dxfattribs={"layer": "poly"})
    pl.vertices[1].dxf.bulge = 0.0
    bezier = np.array([(4, 2), (3, 2.5), (1, 2.5), (0, 2)], dtype=float)
    msp.add_open_spline(bezier, degree=3, dxfattribs={"layer": "top"})
    msp.add_line((0, 2), (0, 0), dxfattribs={"layer": "left"})
    msp.add_ellipse((2, 1), major_axis=(0.5, 0), ratio=0.5, dxfattribs={"layer": "ell"})
    doc.saveas(tmp_path / "p.dxf")
    case = load_case(tmp_path / "p.dxf", size=0.1)
    assert [b.name for b in case.boundaries] == ["poly", "top", "left", "ell"]
    ellipse = [s for s in case.domain.holes[0].segments]
    assert [s.kind for s in ellipse] == ["curve"] and len(ellipse[0].points) >= 20
    t = np.linspace(0, 1, 100_001)[:, None]
    curve = ((1 - t) ** 3 * bezier[0] + 3 * t * (1 - t) ** 2 * bezier[1]
             + 3 * t ** 2 * (1 - t) * bezier[2] + t ** 3 * bezier[3])
    cap = 0.5 * float(np.sum(curve[:-1, 0] * curve[1:, 1] - curve[1:, 0] * curve[:-1, 1])
                      + (curve[-1, 0] * curve[0, 1] - curve[0, 0] * curve[-1, 1]))
    exact = 8 + cap - math.pi * 0.5 * 0.25
    # fine polylines (sagitta 1e-3 of the size) on a perimeter of about 7
    assert abs(case.domain.area() - exact) < 1e-3
    mesh_of(case)


def test_mirrored_arc_and_lwpolyline(tmp_path):
    """Entities with extrusion (0, 0, -1) are mirrored in x: read in the world frame."""
    doc = ezdxf.new()
    msp = doc.modelspace()
    flip = {"extrusion": (0, 0, -1)}
    # a half disc: the diameter from (-1, 0) to (1, 0) and the upper half circle,
    # drawn as an OCS arc of the mirrored frame (world x = -OCS x)
    msp.add_line((-1, 0), (1, 0))
    msp.add_arc((0, 0), 1, 0, 180, dxfattribs=flip)
    # a hole: a mirrored LWPOLYLINE square whose first side bulges outwards
    # (bulge 0.5 counter-clockwise in the OCS: clockwise in the world)
    msp.add_lwpolyline([(0.2, 0.2, 0.5), (0.4, 0.2, 0), (0.4, 0.4, 0), (0.2, 0.4, 0)],
                       format="xyb", close=True, dxfattribs=flip)
    doc.saveas(tmp_path / "m.dxf")
    case = load_case(tmp_path / "m.dxf", size=0.02)
    angle = 4 * math.atan(0.5)
    radius = 0.1 / math.sin(angle / 2)
    bulge_area = 0.5 * radius ** 2 * (angle - math.sin(angle))
    assert case.domain.area() == pytest.approx(math.pi / 2 - 0.04 - bulge_area, rel=1e-12)
    hole = case.domain.holes[0]
    xs = [s.start[0] for s in hole.segments]
    assert min(xs) == pytest.approx(-0.4) and max(xs) == pytest.approx(-0.2)
    (bulged,) = [s for s in hole.segments if s.kind == "arc"]
    assert bulged.radius == pytest.approx(radius)
    assert bulged.at(np.array([0.5]))[0] == pytest.approx([-0.3, 0.15])
    mesh = mesh_of(case)
    nodes = mesh.points[side_nodes(mesh, "outer")]
    upper = nodes[nodes[:, 1] > 1e-12]
    assert np.abs(np.hypot(*upper.T) - 1).max() < 1e-9


def test_bundled_bracket_dxf_and_svg_agree():
    root = Path(__file__).resolve().parent.parent / "examples" / "drawings"
    from_case = load_case(root / "bracket.yaml")
    dxf = load_case(root / "bracket.dxf", size=2)
    svg = load_case(root / "bracket.svg", size=2)
    assert [b.name for b in from_case.boundaries] == ["outline", "bolt-holes", "slot",
                                                     "lightening"]
    assert [b.name for b in svg.boundaries] == ["outline", "bolt-1", "bolt-2", "bolt-3",
                                                "slot", "lightening"]
    # the same part: every loop the same kinds of segments (a <circle> is one
    # circle, as the CIRCLE is), the areas equal but for the ellipse's chords
    for a, b in zip(dxf.domain.loops, svg.domain.loops):
        assert [s.kind for s in a.segments] == [s.kind for s in b.segments]
    assert abs(dxf.domain.area() - svg.domain.area()) < 0.05
    exact_arcs = [s for s in dxf.domain.loops[0].segments if s.kind == "arc"]
    assert len(exact_arcs) == 5
    mesh_of(from_case)


SVG_PART = """\
<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="50mm" viewBox="0 0 100 50">
  <g transform="translate(10, 5)">
    <rect id="Plate" x="0" y="0" width="80" height="40"/>
    <circle id="pin" cx="20" cy="20" r="5"/>
    <path id="slot" d="M 30 15 L 40 15 A 2 2 0 0 1 40 19 L 30 19 A 2 2 0 0 1 30 15 Z"/>
    <g transform="rotate(30, 60, 20)"><polygon id="tri" points="55,15 65,15 60,25"/></g>
    <ellipse id="oval" cx="60" cy="32" rx="6" ry="3"/>
    <circle id="squashed" cx="20" cy="64" r="4" transform="scale(1, 0.5)"/>
    <g transform="translate(65, 10) rotate(40) scale(1.5)"><circle id="dot" r="2"/></g>
  </g>
</svg>
"""


def test_svg_part(tmp_path):
    (tmp_path / "part.svg").write_text(SVG_PART)
    case = load_case(tmp_path / "part.svg", size=0.5)
    assert [b.name for b in case.boundaries] == ["plate", "pin", "slot", "tri", "oval",
                                                 "squashed", "dot"]
    kinds = {s.name: {t.kind for t in loop.segments} for loop in case.domain.loops
             for s in loop.segments}
    assert kinds["pin"] == kinds["dot"] == {"arc"} and kinds["slot"] == {"arc", "line"}
    # flattened: the four elliptical arcs of each are one closed curve
    curves = {s.name: s for loop in case.domain.loops for s in loop.segments
              if s.kind == "curve"}
    assert set(curves) == {"oval", "squashed"} and all(c.closed for c in curves.values())
    mesh = mesh_of(case)
    # y is negated: the pin at SVG (30, 25) is at (30, -25); the plate spans y in [-45, -5]
    pin = mesh.points[side_nodes(mesh, "pin")]
    assert np.abs(np.hypot(*(pin - (30, -25)).T) - 5).max() < 1e-9
    # a circle under an even scale and a rotation stays a circle: r = 2 * 1.5
    dot = mesh.points[side_nodes(mesh, "dot")]
    assert np.abs(np.hypot(*(dot - (75, -15)).T) - 3).max() < 1e-9
    slot = mesh.points[side_nodes(mesh, "slot")]
    ends = slot[np.abs(slot[:, 0] - 50) < 1e-9]       # the slot spans x 40..52, y -24..-20
    assert ends.size and np.isclose(ends[:, 1].min(), -24) and np.isclose(ends[:, 1].max(), -20)
    cap = slot[slot[:, 0] >= 50 - 1e-12]
    assert len(cap) >= 4 and np.abs(np.hypot(*(cap - (50, -22)).T) - 2).max() < 1e-9
    assert mesh.points[:, 1].max() == pytest.approx(-5) and \
        mesh.points[:, 1].min() == pytest.approx(-45)
    exact_holes = math.pi * 25 + (10 * 4 + math.pi * 4) + 0.5 * 10 * 10 \
        + math.pi * 18 + math.pi * 8 + math.pi * 9
    # flattened ellipses: 512 fine points per quarter
    assert abs(case.domain.area() - (3200 - exact_holes)) < 1e-3
    assert any("one SVG user unit is 1 mm" in w for w in case.warnings)


# --------------------------------------------------------------------------
# broken drawings: one Error line, exit 2, no output


def square(msp, layer="0", x=0.0):
    pts = [(x, 0), (x + 1, 0), (x + 1, 1), (x, 1)]
    return [msp.add_line(pts[i], pts[(i + 1) % 4], dxfattribs={"layer": layer})
            for i in range(4)]


def write_dxf(path, draw):
    doc = ezdxf.new(getattr(draw, "dxfversion", "R2013"))
    draw(doc.modelspace())
    doc.saveas(path)
    return path


def _gap(msp):
    lines = square(msp)
    lines[1].dxf.start = (1.0, 0.001)


def _bow_tie(msp):
    for a, b in (((0, 0), (1, 1)), ((1, 1), (1, 0)), ((1, 0), (0, 1)), ((0, 1), (0, 0))):
        msp.add_line(a, b)


def _duplicate(msp):
    square(msp)
    msp.add_line((0, 0), (1, 0))


def _overlap(msp):
    square(msp)
    msp.add_lwpolyline([(1, 0.2), (2, 0.2), (2, 0.8), (1, 0.8)], close=True)


def _face(msp):
    square(msp)
    msp.add_3dface([(0.2, 0.2), (0.5, 0.2), (0.5, 0.5)], dxfattribs={"layer": "faces"})


def _mesh(msp):
    square(msp)
    mesh = msp.add_mesh(dxfattribs={"layer": "parts"})
    with mesh.edit_data() as data:                  # (an empty MESH is not saved)
        data.vertices = [(0.2, 0.2, 0), (0.5, 0.2, 0), (0.5, 0.5, 0)]
        data.faces = [(0, 1, 2)]


def _region(msp):
    square(msp)
    region = msp.add_region(dxfattribs={"layer": "solids"})
    region.sat = ["400 0 1 0", "16 Autodesk AutoCAD 19 ASM 221.0.0.1871 NT 0",
                  "1 9.9999999999999995e-07 1e-10", "End-of-ACIS-data"]   # (saved only with data)


_region.dxfversion = "R2000"          # where ezdxf writes a REGION's text ACIS data


def _empty(msp):
    pass


def _branch(msp):
    square(msp)
    msp.add_line((1, 0), (2, 0))
    msp.add_line((2, 0), (1, 1))


def _long_spline(msp):
    square(msp)
    msp.add_open_spline([(0.2, 0.2), (0.8, 0.3), (0.2, 0.6), (0.2, 0.2)], degree=3)


BAD_DXF = {
    "open loop": (_gap, ["the loop is open: a gap of 0.001", "(1, 0)", "(1, 0.001)",
                         "LINE #"]),
    "self-crossing": (_bow_tie, ["crosses itself", "(0.5, 0.5)", "LINE #"]),
    "duplicate": (_duplicate, ["duplicates LINE #", "the same curve drawn twice"]),
    "overlap": (_overlap, ["LWPOLYLINE #", "crosses or overlaps LINE #"]),
    "3DFACE": (_face, ["3DFACE #", "on layer 'faces'", "not supported"]),
    "MESH": (_mesh, ["MESH #", "on layer 'parts'", "not supported"]),
    "REGION": (_region, ["REGION #", "on layer 'solids'", "not supported"]),
    "empty": (_empty, ["no lines, arcs or curves"]),
    "branching": (_branch, ["3 curves meet at (1, 0)"]),
}


def test_flattening_is_bounded(tmp_path):
    part = write_dxf(tmp_path / "fine.dxf", _long_spline)
    out = tmp_path / "out.inp"
    assert_one_error(invoke("build", part, "--size", "1e-7", "-o", out), out,
                     "SPLINE #", "takes more than 100,000 chords; give a larger size")


def assert_one_error(result, out, *needles):
    assert result.exit_code == 2, (result.exit_code, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("Error: "), result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    assert not out.exists()
    assert not list(out.parent.glob("*.inp*"))
    return lines[0]


@pytest.mark.parametrize("name", BAD_DXF)
def test_bad_dxf(tmp_path, name):
    draw, needles = BAD_DXF[name]
    part = write_dxf(tmp_path / "bad.dxf", draw)
    out = tmp_path / "out.inp"
    line = assert_one_error(invoke("build", part, "--size", "0.1", "-o", out), out,
                            *needles)
    assert line.startswith(f"Error: {part}: ")


def test_bad_dxf_in_a_case_is_located_in_the_case(tmp_path):
    write_dxf(tmp_path / "bad.dxf", _gap)
    (tmp_path / "case.yaml").write_text("size: 0.1\ndomain:\n  file: bad.dxf\n")
    out = tmp_path / "out.inp"
    line = assert_one_error(invoke("build", tmp_path / "case.yaml", "-o", out), out,
                            "the loop is open")
    assert line.startswith(f"Error: {tmp_path / 'case.yaml'}:3: domain.file: "
                           f"{tmp_path / 'bad.dxf'}: LINE #")


def test_not_a_dxf(tmp_path):
    part = tmp_path / "part.dxf"
    part.write_bytes(b"\x89PNG\r\n\x1a\n not a drawing at all")
    out = tmp_path / "out.inp"
    assert_one_error(invoke("build", part, "--size", "0.1", "-o", out), out, "not a DXF file")


def test_not_an_svg(tmp_path):
    part = tmp_path / "part.svg"
    part.write_text("this is { not xml")
    out = tmp_path / "out.inp"
    assert_one_error(invoke("build", part, "--size", "0.1", "-o", out), out,
                     "not an SVG file")


def test_not_a_drawing_in_a_case(tmp_path):
    (tmp_path / "part.step").write_text("ISO-10303-21;")
    (tmp_path / "case.yaml").write_text("domain: {file: part.step}\nsize: 0.1\n")
    out = tmp_path / "out.inp"
    assert_one_error(invoke("build", tmp_path / "case.yaml", "-o", out), out,
                     "case.yaml:1: domain.file: part.step: not a DXF or SVG drawing")


def test_size_is_for_drawings_only(tmp_path):
    (tmp_path / "part.step").write_text("ISO-10303-21;")
    out = tmp_path / "out.inp"
    assert_one_error(invoke("build", tmp_path / "part.step", "--size", "1", "-o", out), out,
                     "--size is for drawings")


def test_drawing_without_size(tmp_path):
    part = plate_dxf(tmp_path / "part.dxf")
    out = tmp_path / "out.inp"
    assert_one_error(invoke("build", part, "-o", out), out, "give --size")


def test_unknown_layer_is_located(tmp_path):
    plate_dxf(tmp_path / "part.dxf")
    (tmp_path / "case.yaml").write_text(
        "domain:\n  file: part.dxf\n  dxf_layers:\n    - Hole\n    - Sloth\nsize: 0.1\n")
    out = tmp_path / "out.inp"
    assert_one_error(invoke("build", tmp_path / "case.yaml", "-o", out), out,
                     "case.yaml:5: domain.dxf_layers[1]: the drawing has no layer 'Sloth'",
                     "Slot A")


def test_layers_mapping_to_one_name(tmp_path):
    def draw(msp):
        square(msp, "a b")
        msp.add_circle((0.5, 0.5), 0.1, dxfattribs={"layer": "a-b"})
    part = write_dxf(tmp_path / "clash.dxf", draw)
    out = tmp_path / "out.inp"
    assert_one_error(invoke("build", part, "--size", "0.05", "-o", out), out,
                     "layers 'a b' and 'a-b' both map to the set name 'a-b'")


BAD_SVG = {
    "open path": ('<path id="edge" d="M 0 0 L 10 0 L 10 10 L 0 10"/>',
                  ["<path id='edge'>", "the loop is open", "(0, -10)", "(0, 0)"]),
    "self-crossing": ('<polygon id="bow" points="0,0 10,10 10,0 0,10"/>',
                      ["<polygon id='bow'>", "crosses itself", "(5, -5)"]),
    "duplicate": ('<rect id="a" width="10" height="10"/><rect id="b" width="10" height="10"/>',
                  ["<rect id='b'>", "duplicates <rect id='a'>"]),
    "empty": ('<g id="nothing"/>', ["no paths or shapes"]),
    "outside": ('<rect id="a" width="10" height="10"/><circle id="far" cx="30" cy="5" r="1"/>',
                ["<circle id='far'>", "outside the outer loop"]),
}


@pytest.mark.parametrize("name", BAD_SVG)
def test_bad_svg(tmp_path, name):
    body, needles = BAD_SVG[name]
    part = tmp_path / "bad.svg"
    part.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 40 40">'
                    f'{body}</svg>')
    out = tmp_path / "out.inp"
    assert_one_error(invoke("build", part, "--size", "0.5", "-o", out), out, *needles)


# --------------------------------------------------------------------------
# property: loops are found whatever the drawing order and directions


@settings(max_examples=30, deadline=None)
@given(st.integers(4, 9), st.lists(st.floats(0.0, 1.0), min_size=9, max_size=9),
       st.randoms(use_true_random=False), st.booleans())
def test_loose_entities_in_any_order_and_direction(sides, jitter, rnd, with_arc):
    """A convex polygon (one side an arc when asked) and a circular hole, drawn as
    loose LINEs, ARCs and a CIRCLE, shuffled and some reversed: the same area."""
    # corners at most 0.75 pi apart: every side stays 0.76 from the centre, clear of the hole
    angles = 2 * np.pi * (np.arange(sides) + 0.5 * np.array(jitter[:sides])) / sides
    corners = np.stack([np.cos(angles), np.sin(angles)], axis=1) * 2.0
    doc = ezdxf.new()
    msp = doc.modelspace()
    drawn = []
    exact = 0.5 * float(np.sum(corners[:, 0] * np.roll(corners[:, 1], -1)
                               - np.roll(corners[:, 0], -1) * corners[:, 1]))
    for i in range(sides):
        a, b = corners[i], corners[(i + 1) % sides]
        if with_arc and i == 0:
            # the first side bulges outwards on the circle of radius 2
            t0, t1 = math.degrees(angles[0]), math.degrees(angles[1])
            drawn.append(("arc", t0, t1))
            span = math.radians(t1 - t0)
            exact += 0.5 * 4.0 * (span - math.sin(span))
        else:
            drawn.append(("line", a, b) if rnd.random() < 0.5 else ("line", b, a))
    rnd.shuffle(drawn)
    for item in drawn:
        if item[0] == "line":
            msp.add_line(tuple(item[1]), tuple(item[2]), dxfattribs={"layer": "edge"})
        else:
            msp.add_arc((0, 0), 2.0, item[1], item[2], dxfattribs={"layer": "edge"})
    msp.add_circle((0.05, -0.05), 0.3, dxfattribs={"layer": "hole"})
    exact -= math.pi * 0.09
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "p.dxf"
        doc.saveas(path)
        domain = read_drawing(path, 0.25)           # the outline, not yet meshed
    assert domain.area() == pytest.approx(exact, rel=1e-9)
    assert len(domain.holes) == 1 and len(domain.outer.segments) == sides
    assert {s.name for s in domain.outer.segments} == {"edge"}
    assert domain.holes[0].segments[0].name == "hole"


# --------------------------------------------------------------------------
# flattened curves mesh at the n of their size (issue 14)

ELL_C, ELL_A, ELL_B = (1.2, 1.0), 0.5, 0.25
TOP = np.array([(4, 2), (3, 2.6), (1, 2.6), (0, 2)], dtype=float)


def curved_plate_dxf(path, hole="ellipse"):
    """A 4 x 2 plate whose top edge is a cubic SPLINE, with an ELLIPSE hole (or
    a CIRCLE of the same extent)."""
    doc = ezdxf.new()
    msp = doc.modelspace()
    msp.add_line((0, 2), (0, 0))
    msp.add_line((0, 0), (4, 0))
    msp.add_line((4, 0), (4, 2))
    msp.add_open_spline(TOP, degree=3, dxfattribs={"layer": "top"})
    if hole == "ellipse":
        msp.add_ellipse(ELL_C, major_axis=(ELL_A, 0), ratio=ELL_B / ELL_A,
                        dxfattribs={"layer": "ell"})
    else:
        msp.add_circle(ELL_C, ELL_A, dxfattribs={"layer": "ell"})
    doc.saveas(path)
    return path


def _bezier(t):
    t = np.asarray(t)[:, None]
    return ((1 - t) ** 3 * TOP[0] + 3 * t * (1 - t) ** 2 * TOP[1]
            + 3 * t ** 2 * (1 - t) * TOP[2] + t ** 3 * TOP[3])


def curved_plate_area() -> float:
    c = _bezier(np.linspace(0, 1, 200_001))
    cap = 0.5 * float(np.sum(c[:-1, 0] * c[1:, 1] - c[1:, 0] * c[:-1, 1])
                      + (c[-1, 0] * c[0, 1] - c[0, 0] * c[-1, 1]))
    return 8 + cap - math.pi * ELL_A * ELL_B


def _sides(mesh, name):
    sides = mesh.boundary_sets[name]
    q, s = sides[:, 0], sides[:, 1]
    return mesh.points[mesh.quads[q, s]], mesh.points[mesh.quads[q, (s + 1) % 4]]


def test_flattened_curves_mesh_at_the_n_of_their_size(tmp_path):
    """An ELLIPSE hole and a SPLINE edge are each one outline segment: the
    outline gets the n a circle of the same extent gets (not n = 2), its nodes
    lie on the curves, and the area is within the chord error."""
    from scipy.spatial import cKDTree

    size = 0.02
    case = load_case(curved_plate_dxf(tmp_path / "e.dxf"), size=size)
    circle = load_case(curved_plate_dxf(tmp_path / "c.dxf", hole="circle"), size=size)
    assert case.divisions == circle.divisions == 8
    assert [s.kind for s in case.domain.holes[0].segments] == ["curve"]
    mesh = mesh_of(case)
    kappa = {"ell": ELL_A / ELL_B ** 2, "top": 3.0}    # largest curvatures (top: < 3)
    th = np.linspace(0, 2 * np.pi, 400_001)          # points 1e-5 apart: gaps to 1e-10
    exact = {"ell": np.stack([ELL_C[0] + ELL_A * np.cos(th), ELL_C[1] + ELL_B * np.sin(th)],
                             axis=1),
             "top": _bezier(np.linspace(0, 1, 400_001))}
    bound = 0.0
    for name in ("ell", "top"):
        a, b = _sides(mesh, name)
        chord = np.hypot(*(b - a).T)
        assert chord.max() < 1.6 * size                 # the sides are the size ...
        # ... and every node lies on the curve, within a side's sagitta
        gap, _ = cKDTree(exact[name]).query(np.concatenate([a, b]))
        assert gap.max() <= size ** 2 * kappa[name] / 8
        bound += float((chord ** 3 * kappa[name] / 12).sum())
    assert abs(quad_area(mesh) - curved_plate_area()) <= bound


def test_flattened_svg_ellipse_meshes_at_its_n(tmp_path):
    """An SVG ellipse (four elliptical arcs) is one closed curve; n is not 2."""
    (tmp_path / "e.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 40 20">'
        '<rect id="plate" x="0" y="0" width="40" height="20"/>'
        '<ellipse id="oval" cx="12" cy="10" rx="5" ry="2.5"/></svg>')
    case = load_case(tmp_path / "e.svg", size=0.25)
    assert case.divisions == 8           # the hole's extent 10 / 4 >= 8 * 0.25
    mesh = mesh_of(case)
    a, b = _sides(mesh, "oval")
    p = np.concatenate([a, b]) - (12, -10)
    # on the ellipse: the implicit function, scaled to a distance, below a sagitta
    gap = np.abs(np.hypot(p[:, 0] / 5, p[:, 1] / 2.5) - 1) * 2.5
    assert gap.max() <= 0.25 ** 2 * (5 / 2.5 ** 2) / 8


# --------------------------------------------------------------------------
# block references and annotation (issue 14)

SLOT_HALF, SLOT_RAD = 1.0, 0.5           # the block: a slot 2 x 1 around its origin


def blocks_dxf(path):
    """A 10 x 5 plate with two slot holes from one block: one INSERT rotated by 30
    degrees inside another block (nested) on layer 'holes', one scaled by 1.5 and
    rotated by 90 on layer 'slots'; plus annotation everywhere."""
    doc = ezdxf.new(units=4)
    msp = doc.modelspace()
    msp.add_lwpolyline([(0, 0), (10, 0), (10, 5), (0, 5)], close=True,
                       dxfattribs={"layer": "plate"})
    slot = doc.blocks.new("SLOT")                    # on layer 0: takes the INSERT's
    slot.add_line((-SLOT_HALF, -SLOT_RAD), (SLOT_HALF, -SLOT_RAD))
    slot.add_line((SLOT_HALF, SLOT_RAD), (-SLOT_HALF, SLOT_RAD))
    slot.add_arc((SLOT_HALF, 0), SLOT_RAD, -90, 90)
    slot.add_arc((-SLOT_HALF, 0), SLOT_RAD, 90, 270)
    slot.add_text("S", dxfattribs={"layer": "notes"})
    pair = doc.blocks.new("NEST")
    pair.add_blockref("SLOT", (0, 0), dxfattribs={"rotation": 30})
    msp.add_blockref("NEST", (3, 2.5), dxfattribs={"layer": "holes"})
    msp.add_blockref("SLOT", (7, 2.5), dxfattribs={"layer": "slots", "rotation": 90,
                                                   "xscale": 1.5, "yscale": 1.5})
    msp.add_text("plate", dxfattribs={"layer": "notes"})
    msp.add_mtext("a note", dxfattribs={"layer": "notes"})
    msp.add_point((0.5, 0.5))
    msp.add_linear_dim(base=(0, -1), p1=(0, 0), p2=(10, 0)).render()
    hatch = msp.add_hatch()
    hatch.paths.add_polyline_path([(0, 0), (1, 0), (1, 1)], is_closed=True)
    doc.saveas(path)
    return path


def test_block_inserted_twice_makes_two_holes(tmp_path):
    case = load_case(blocks_dxf(tmp_path / "b.dxf"), size=0.1)
    assert len(case.domain.holes) == 2
    assert [b.name for b in case.boundaries] == ["plate", "holes", "slots"]
    slot_area = 4 * SLOT_HALF * SLOT_RAD + math.pi * SLOT_RAD ** 2
    exact = 50 - slot_area - 1.5 ** 2 * slot_area
    assert case.domain.area() == pytest.approx(exact, rel=1e-12)
    mesh = mesh_of(case)
    # the caps' centres where the inserts put them, the radii scaled
    c30, s30 = math.cos(math.radians(30)), math.sin(math.radians(30))
    caps = {"holes": ([(3 + SLOT_HALF * c30, 2.5 + SLOT_HALF * s30),
                       (3 - SLOT_HALF * c30, 2.5 - SLOT_HALF * s30)], SLOT_RAD),
            "slots": ([(7, 2.5 + 1.5 * SLOT_HALF), (7, 2.5 - 1.5 * SLOT_HALF)],
                      1.5 * SLOT_RAD)}
    bound = 0.0
    for name, (centres, r) in caps.items():
        nodes = mesh.points[side_nodes(mesh, name)]
        for c in centres:
            gap = np.abs(np.hypot(*(nodes - c).T) - r)
            assert (gap < 1e-9).sum() >= 8          # the cap's nodes on its true arc
        bound += chord_bound(mesh, {name: (centres[0], r)})
    assert abs(quad_area(mesh) - exact) <= 2 * bound


def test_annotation_is_left_out_with_one_warning(tmp_path):
    part = blocks_dxf(tmp_path / "b.dxf")
    result = invoke("build", part, "--size", "0.2", "-o", tmp_path / "b.inp")
    assert result.exit_code == 0, result.stderr
    notes = [line for line in result.stderr.splitlines() if "left out" in line]
    # TEXT: one in model space and one in each of the two placed slots
    assert notes == [f"Warning: {part}: left out 7 annotation entities, not geometry: "
                     f"DIMENSION 1, HATCH 1, MTEXT 1, POINT 1, TEXT 3"]
    assert "Error" not in result.stderr



def test_svg_text_and_images_are_left_out_with_one_warning(tmp_path):
    """A labelled SVG part meshes as the same part without its labels."""
    shapes = '<rect id="plate" width="10" height="10"/><circle id="hole" cx="5" cy="5" r="2"/>'
    notes = ('<text id="title" x="1" y="1">PLATE</text><text x="1" y="9">t = 2</text>'
             '<image x="0" y="0" width="2" height="2" href="logo.png"/>')
    meshes = []
    for name, body in (("plain", shapes), ("labelled", shapes + notes)):
        part = tmp_path / f"{name}.svg"
        part.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10">'
                        f'{body}</svg>')
        out = tmp_path / f"{name}.vtu"
        result = invoke("build", part, "--size", "1", "-o", out)
        assert result.exit_code == 0, result.stderr
        left_out = [line for line in result.stderr.splitlines() if "left out" in line]
        if name == "labelled":
            assert left_out == [f"Warning: {part}: left out 3 annotation elements, "
                                f"not geometry: <image> 1, <text> 2"]
        else:
            assert left_out == []
        meshes.append(meshio.read(out))
    assert np.array_equal(meshes[0].points, meshes[1].points)
    assert np.array_equal(meshes[0].cells_dict["quad"], meshes[1].cells_dict["quad"])

def test_a_block_that_inserts_itself_is_an_error(tmp_path):
    doc = ezdxf.new()
    msp = doc.modelspace()
    square(msp)
    loop = doc.blocks.new("LOOP")
    loop.add_circle((0.5, 0.5), 0.1)
    loop.add_blockref("LOOP", (0, 0))
    msp.add_blockref("LOOP", (0, 0), dxfattribs={"layer": "holes"})
    doc.saveas(tmp_path / "loop.dxf")
    out = tmp_path / "out.inp"
    assert_one_error(invoke("build", tmp_path / "loop.dxf", "--size", "0.1", "-o", out), out,
                     "INSERT #", "on layer 'holes'", "nests block references more than 32")


# --------------------------------------------------------------------------
# every command takes a drawing with --size (issue 14)


def test_commands_take_a_drawing_with_size(tmp_path):
    part = plate_dxf(tmp_path / "part.dxf")
    check = invoke("check", part, "--size", "0.05", "--json")
    assert check.exit_code == 0, check.stderr
    import json
    counts = json.loads(check.stdout)
    built = invoke("build", part, "--size", "0.05", "--json")
    assert built.exit_code == 0, built.stderr
    assert counts["quads"] == json.loads(built.stdout)["quads"] > 0
    picture = tmp_path / "part.png"
    drawn = invoke("plot", part, "--size", "0.05", "-o", picture, "--coarse")
    assert drawn.exit_code == 0, drawn.stderr
    assert picture.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    explicit = tmp_path / "coarse.yaml"
    split = invoke("decompose", part, "--size", "0.05", "-o", explicit, "--json")
    assert split.exit_code == 0, split.stderr
    again = invoke("check", explicit, "--json")      # the explicit case: the same mesh
    assert again.exit_code == 0, again.stderr
    assert json.loads(again.stdout)["quads"] == counts["quads"]
    levels = invoke("sweep", part, "--size", "0.1", "-r", "1,2", "-q", "--json",
                    "-o", tmp_path / "p{refine}.vtu")
    assert levels.exit_code == 0, levels.stderr
    rows = json.loads(levels.stdout)["levels"]
    assert [r["quads"] for r in rows][1] == 4 * rows[0]["quads"]
    assert (tmp_path / "p1.vtu").exists() and (tmp_path / "p2.vtu").exists()


@pytest.mark.parametrize("command", ["build", "check", "plot", "sweep", "decompose"])
def test_a_drawing_without_size_on_every_command(tmp_path, command):
    part = plate_dxf(tmp_path / "part.dxf")
    out = tmp_path / "out.inp"
    args = {"build": ["-o", out], "check": [], "plot": ["-o", tmp_path / "p.png"],
            "sweep": ["-n", "2,4", "-o", tmp_path / "s{divisions}.inp"],
            "decompose": ["-o", tmp_path / "c.yaml"]}[command]
    line = assert_one_error(invoke(command, part, *args), out, "give --size")
    assert line.startswith(f"Error: {part}: a drawing needs the mesh size")
    assert [p.name for p in tmp_path.iterdir()] == ["part.dxf"]    # nothing written


def test_size_on_a_mesh_file_to_plot_is_a_usage_error(tmp_path):
    mesh = tmp_path / "m.vtu"
    assert invoke("build", plate_dxf(tmp_path / "part.dxf"), "--size", "0.1",
                  "-o", mesh).exit_code == 0
    result = invoke("plot", mesh, "--size", "0.1", "-o", tmp_path / "m.png")
    assert result.exit_code == 2 and "--size need a case file or a drawing" in result.stderr


@settings(max_examples=6, deadline=None)
@given(a=st.floats(0.35, 0.8), ratio=st.floats(0.25, 0.95), turn=st.floats(0, 180),
       dx=st.floats(-0.5, 0.5))
def test_random_ellipse_holes_mesh_at_their_n_on_the_curve(a, ratio, turn, dx):
    """Any ELLIPSE hole (axes, rotation, place): n is that of its size (>= 4 here,
    not 2, where the tips do not bound it), the mesh passes every invariant, its hole nodes lie on the ellipse
    within a side's sagitta and the area is within the chord error."""
    from scipy.spatial import cKDTree

    size, b, centre = 0.03, a * ratio, np.array([2.0 + dx, 1.0])
    phi = math.radians(turn)
    axis = a * np.array([math.cos(phi), math.sin(phi)])
    with tempfile.TemporaryDirectory() as tmp:
        doc = ezdxf.new()
        msp = doc.modelspace()
        msp.add_lwpolyline([(0, 0), (4, 0), (4, 2), (0, 2)], close=True)
        msp.add_ellipse(centre, major_axis=axis, ratio=ratio, dxfattribs={"layer": "ell"})
        doc.saveas(Path(tmp) / "e.dxf")
        case = load_case(Path(tmp) / "e.dxf", size=size)
    # the hole's extent is at least a * sqrt(2): the outline rule gives n >= 4,
    # unless the ellipse's tips (radius of curvature b**2 / a) are below a
    # quarter of that spacing, where they would make entries (auto_sizes:
    # quadmesh.input.features.largest_spacing): then 2 (margins of 10 %
    # either side for the sampled curvature)
    tip = b * b / a
    if tip >= 1.1 * FEATURE_FRACTION * 4 * size:
        assert case.divisions >= 4
    elif tip <= 0.9 * FEATURE_FRACTION * 4 * size:
        assert case.divisions == 2
    mesh = mesh_of(case)
    p, q = _sides(mesh, "ell")
    th = np.linspace(0, 2 * np.pi, 400_001)
    rot = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    exact = centre + np.stack([a * np.cos(th), b * np.sin(th)], axis=1) @ rot.T
    gap, _ = cKDTree(exact).query(np.concatenate([p, q]))
    kappa = a / b ** 2
    assert gap.max() <= size ** 2 * kappa / 8
    chord = np.hypot(*(q - p).T)
    # the chord error, plus what the nodes' own distance from the ellipse moves
    # (they lie on each coarse edge's circle through three curve points)
    off = np.maximum(gap[:p.shape[0]], gap[p.shape[0]:])
    bound = float((chord ** 3 * kappa / 12).sum() + (chord * off).sum())
    assert abs(quad_area(mesh) - (8 - math.pi * a * b)) <= bound


def test_layers_along_a_dxf_spline_edge_and_ellipse_hole(tmp_path):
    """Boundary layers along the SPLINE top edge (ending on the side lines) and
    the ELLIPSE hole: the wall nodes (and, second order, the wall's mid-side
    nodes) lie on the curves as unlayered curve nodes do, the layer's outer
    row is the curve moved in by the layer's thickness, the layer's quads are
    sound, and the decomposed explicit case meshes to the same mesh."""
    import yaml
    from quadmesh import case_from_data
    from quadmesh.input.decompose import dump_case
    from quadmesh.input.outline import CURVE_FIT
    from quadmesh.measure.quality import scaled_jacobian
    from quadmesh.pipeline import pipeline
    from quadmesh.refinement.mesher import counts
    from invariants import check_layered_mesh
    from scipy.spatial import cKDTree

    curved_plate_dxf(tmp_path / "plate.dxf")
    size, first, ratio, count = 0.1, 0.01, 1.2, 4
    (tmp_path / "case.yaml").write_text(
        f"domain: {{file: plate.dxf}}\nsize: {size}\nboundary_layers:\n"
        f"  - {{along: top, first: {first}, ratio: {ratio}, count: {count}}}\n"
        f"  - {{along: ell, first: {first}, ratio: {ratio}, count: {count}}}\n")
    case = load_case(tmp_path / "case.yaml")
    result = pipeline(case, quality=False, order=2)
    mesh, topo = result.mesh, result.topology
    used = np.unique(mesh.quads)
    from dataclasses import replace
    check_layered_mesh(replace(mesh, points=mesh.points[:used.size], higher=None), topo,
                       curved_plate_area(), area_rtol=1e-3)
    T = case.boundary_layers[0].thickness
    th = np.linspace(0, 2 * np.pi, 400_001)
    exact = {"ell": np.stack([ELL_C[0] + ELL_A * np.cos(th), ELL_C[1] + ELL_B * np.sin(th)],
                             axis=1),
             "top": _bezier(np.linspace(0, 1, 400_001))}
    kappa = {"ell": ELL_A / ELL_B ** 2, "top": 3.0}
    interior = counts(topo).quads
    q = mesh.quads[interior:].reshape(-1, count, 4)            # (sides, rows, 4)
    for name in ("top", "ell"):
        tree = cKDTree(exact[name])
        bound = CURVE_FIT * size ** 2 * kappa[name] / 8
        sides = mesh.boundary_sets[name]
        ends = mesh.side_nodes(sides)[:, :2].ravel()
        mids = mesh.higher[sides[:, 0], sides[:, 1]]
        assert tree.query(mesh.points[ends])[0].max() <= bound
        assert tree.query(mesh.points[mids])[0].max() <= bound
        # the layer's outer row: T from the curve (but the end columns, along
        # the side lines, reach T / cos of the corner's turn)
        mine = np.isin(q[:, 0, 0], ends)
        top_row = mesh.points[q[mine, -1, 3]]
        top_row = top_row[(top_row[:, 0] > 1e-9) & (top_row[:, 0] < 4 - 1e-9)]
        assert top_row.shape[0] >= 20
        np.testing.assert_allclose(tree.query(top_row)[0], T, atol=bound)
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[interior:].min() >= 0.8
    again = case_from_data(yaml.safe_load(dump_case(case)))
    mesh2 = pipeline(again, quality=False, order=2).mesh
    assert np.array_equal(mesh.points, mesh2.points)
    assert np.array_equal(mesh.quads, mesh2.quads)


def test_layers_ending_on_a_spline_and_meeting_it(tmp_path):
    """A layer along the side lines ends on the SPLINE (its end columns on the
    curve); one along the spline meeting another along the lines at the
    120.6-degree corners shares their miter column, so different counts there
    are one located error."""
    from quadmesh.pipeline import pipeline
    from invariants import check_layered_mesh
    from scipy.spatial import cKDTree

    curved_plate_dxf(tmp_path / "plate.dxf")
    head = "domain: {file: plate.dxf}\nsize: 0.1\nboundary_layers:\n"
    (tmp_path / "ends.yaml").write_text(
        head + "  - {along: layer-0, first: 0.01, ratio: 1.2, count: 4}\n")
    case = load_case(tmp_path / "ends.yaml")
    result = pipeline(case, quality=False)
    mesh = result.mesh
    check_layered_mesh(mesh, result.topology, curved_plate_area(), area_rtol=1e-3)
    top = mesh.side_nodes(mesh.boundary_sets["top"])[:, :2].ravel()
    gap = cKDTree(_bezier(np.linspace(0, 1, 400_001))).query(mesh.points[top])[0]
    assert gap.max() <= 0.5 * 0.1 ** 2 * 3.0 / 8           # the end columns' nodes too
    (tmp_path / "counts.yaml").write_text(
        head + "  - {along: top, first: 0.01, ratio: 1.2, count: 4}\n"
               "  - {along: layer-0, first: 0.005, ratio: 1.3, count: 3}\n")
    result = CliRunner().invoke(main, ["build", str(tmp_path / "counts.yaml"),
                                       "-o", str(tmp_path / "m.vtu")])
    assert result.exit_code == 2
    errors = [line for line in result.stderr.splitlines() if line.startswith("Error")]
    assert len(errors) == 1 and "Traceback" not in result.stderr
    assert errors[0].startswith(f"Error: {tmp_path / 'counts.yaml'}:4: "
                                f"boundary_layers[0].count: this layer (4 rows) meets "
                                f"boundary_layers[1] (3 rows) at (4, 2), a corner of 120.6")


@settings(max_examples=8, deadline=None, phases=[Phase.explicit, Phase.generate])
@given(a=st.floats(0.35, 0.8), ratio=st.floats(0.3, 0.95), turn=st.floats(0, 180),
       fraction=st.floats(0.05, 1.5), count=st.integers(1, 6), growth=st.floats(1, 1.5),
       outer=st.booleans())
# a layer whose outer edge comes within 0.0044 of the plate's top side (refused)
@example(a=0.6185543330769111, ratio=0.8278637663971644, turn=97.39157938406817,
         fraction=0.8931780876694737, count=1, growth=1.2695167447551319, outer=False)
def test_random_ellipses_with_layers_follow_the_curve_or_refuse(a, ratio, turn, fraction,
                                                                 count, growth, outer):
    """Any ELLIPSE, as a hole in a plate or as the outline itself, with a layer
    ``fraction`` times its smallest radius of curvature ``b**2 / a`` thick:
    inside the ellipse a layer at least that thick is refused with the
    curvature message; otherwise the mesh passes every invariant, the wall
    nodes lie on the ellipse within CURVE_FIT of an element's sagitta and
    the layer's quads are sound (or the input is refused for a stated
    reason)."""
    from quadmesh.errors import CaseError
    from quadmesh.input.outline import CURVE_FIT
    from quadmesh.measure.quality import scaled_jacobian
    from quadmesh.pipeline import pipeline
    from quadmesh.refinement.mesher import counts
    from invariants import check_layered_mesh
    from scipy.spatial import cKDTree

    b, centre = a * ratio, np.array([2.0, 1.0])
    rho = b * b / a
    T = fraction * rho
    first = T * (growth - 1) / (growth ** count - 1) if growth > 1 else T / count
    size = 0.08 if not outer else a / 6
    phi = math.radians(turn)
    axis = a * np.array([math.cos(phi), math.sin(phi)])
    with tempfile.TemporaryDirectory() as tmp:
        doc = ezdxf.new()
        msp = doc.modelspace()
        if not outer:
            msp.add_lwpolyline([(0, 0), (4, 0), (4, 2), (0, 2)], close=True)
        msp.add_ellipse(centre, major_axis=axis, ratio=ratio, dxfattribs={"layer": "ell"})
        doc.saveas(Path(tmp) / "e.dxf")
        (Path(tmp) / "c.yaml").write_text(
            f"domain: {{file: e.dxf}}\nsize: {size!r}\nboundary_layers:\n"
            f"  - {{along: ell, first: {first!r}, ratio: {growth!r}, count: {count}}}\n")
        try:
            case = load_case(Path(tmp) / "c.yaml")
            result = pipeline(case, quality=False)
        except CaseError as exc:
            if outer and T >= rho * (1 + 1e-3):
                assert "is thicker than the curve it follows allows" in str(exc), str(exc)
            else:
                # a hole's layer whose outer edge comes within an element of
                # the plate's sides leaves no room for the rows or the patches
                # between (refused too: rows that cannot turn a corner, quads
                # that would invert on the curve)
                ex = math.hypot(a * math.cos(phi), b * math.sin(phi))
                ey = math.hypot(a * math.sin(phi), b * math.cos(phi))
                crowded = not outer and min(1 - ey, 2 - ex) - T < size
                reasons = ("thicker", "folds") + (("cannot turn the corner", "inverted")
                                                  if crowded else ())
                assert any(w in str(exc) for w in reasons), str(exc)
                assert outer or fraction > 0.5, str(exc)   # a hole's layer: room enough
            return
    assert not (outer and T >= rho * (1 + 1e-3)), "a layer thicker than the radius"
    mesh, topo = result.mesh, result.topology
    area = (8 - math.pi * a * b) if not outer else math.pi * a * b
    check_layered_mesh(mesh, topo, area, area_rtol=0.05)
    th = np.linspace(0, 2 * np.pi, 400_001)
    rot = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    exact = centre + np.stack([a * np.cos(th), b * np.sin(th)], axis=1) @ rot.T
    ends = mesh.side_nodes(mesh.boundary_sets["ell"])[:, :2]
    gap = cKDTree(exact).query(mesh.points[ends.ravel()])[0]
    kappa = a / b ** 2
    assert gap.max() <= CURVE_FIT * size ** 2 * kappa / 8
    # the area: the polygon through the wall nodes, within its chords' error
    chord = np.hypot(*(mesh.points[ends[:, 1]] - mesh.points[ends[:, 0]]).T)
    bound = float((chord ** 3 * kappa / 12).sum() + chord.sum() * gap.max())
    assert abs(mesh.area - area) <= bound
    sj = scaled_jacobian(mesh.points, mesh.quads)
    assert sj[counts(topo).quads:].min() >= 0.5
