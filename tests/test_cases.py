"""Every bundled case in cases/ meshes, at two division counts, with every invariant.

Each case file records what it should give in a header line such as

    # expect: holes=1 area=1-(1-2/4)**2 crack=0

``holes`` is the number of holes, ``area`` the true area of the domain (a number
or an arithmetic expression in ``pi``, ``sqrt``, ``sin``, ``cos``, ``tan``,
computed from the geometry, not from the mesher), ``crack`` (default 0) the
number of crack mouths: pairs of distinct point ids at the same coordinates, and
``area_rtol`` (default 1e-12) the relative tolerance of the area: a domain with
curved boundaries is meshed with straight-sided quads whose boundary nodes lie
on the curve, so its mesh area is the true area up to the chord error
(``tests/test_outline.py`` checks that error against its bound exactly).

Cases whose region is given by its outline (``domain:``) are not from the
paper: their header says "Outline input" instead of naming a figure.

The trapezium programs of the paper (PROGRAM-5..8) are also run for every
parameter set they list: each set ``(ndiv, m)`` is a different geometry (the
derived cut vertices sit at ``layers / ndiv``), which ``Case.with_divisions``
cannot produce, so the test rebuilds the case with ``divisions = ndiv`` and
``layers = ndiv - m + 1``.
"""

from __future__ import annotations

import ast
import math
import operator
import re
from pathlib import Path

import numpy as np
import pytest

from quadmesh import case_from_data, coarse_topology, load_case, refine
from quadmesh.input.case import parse_yaml

from invariants import boundary_loop_count, check_mesh

CASES_DIR = Path(__file__).resolve().parent.parent / "cases"
CASE_FILES = sorted(CASES_DIR.glob("*.yaml"))

#: The core set: these names are referenced by the docs, the CLI help and tests.
CORE = ("unit-square", "square-hole-ring4", "square-hole-ring8", "annulus-12",
        "annulus-16", "moin")

#: The parameter sets (ndiv, m) of the paper's trapezium programs, copied from
#: the appendix (the calls quadrilateral_mesh4convexpolygoneightsidesq4trapezium(
#: ..., kmax, nmax, numtri, ndiv, m, mesh, ...) of each program's switch).
PAPER_SETS = {
    "square-hole-ring4": ("PROGRAM-7", [(4, 3), (6, 3), (8, 3), (10, 3)]),
    "square-hole-ring8": ("PROGRAM-8", [(4, 3), (6, 3), (8, 3), (10, 3),
                                        (6, 5), (8, 5), (10, 5)]),
    "annulus-12": ("PROGRAM-6", [(4, 3), (6, 3), (8, 3), (10, 3)]),
    "annulus-16": ("PROGRAM-5", [(4, 3), (6, 3), (8, 3), (10, 3), (14, 3)]),
}


# --------------------------------------------------------------------------
# the header: "# expect:" and friends


def header_lines(path: Path) -> list[str]:
    """The leading comment block of a case file, without the '# '."""
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        lines.append(line[1:].strip())
    return lines


_BINARY = {ast.Add: operator.add, ast.Sub: operator.sub, ast.Mult: operator.mul,
           ast.Div: operator.truediv, ast.Pow: operator.pow}
_UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos}
_FUNCS = {"sqrt": math.sqrt, "sin": math.sin, "cos": math.cos, "tan": math.tan}
_NAMES = {"pi": math.pi}


def evaluate(text: str) -> float:
    """A number or plain arithmetic expression, evaluated without eval()."""

    def ev(node):
        if isinstance(node, ast.Expression):
            return ev(node.body)
        if isinstance(node, ast.Constant) and type(node.value) in (int, float):
            return node.value
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            return _BINARY[type(node.op)](ev(node.left), ev(node.right))
        if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
            return _UNARY[type(node.op)](ev(node.operand))
        if isinstance(node, ast.Name) and node.id in _NAMES:
            return _NAMES[node.id]
        if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id in _FUNCS and len(node.args) == 1 and not node.keywords):
            return _FUNCS[node.func.id](ev(node.args[0]))
        raise ValueError(f"not allowed in an expect expression: {ast.dump(node)}")

    return float(ev(ast.parse(text, mode="eval")))


def expectation(path: Path) -> dict:
    found = [line for line in header_lines(path) if line.startswith("expect:")]
    assert len(found) == 1, f"{path.name}: needs exactly one '# expect:' header line"
    fields = dict(token.split("=", 1) for token in found[0][len("expect:"):].split())
    assert {"holes", "area"} <= fields.keys() <= {"holes", "area", "crack", "area_rtol"}, \
        fields
    return {"holes": int(fields["holes"]), "area": evaluate(fields["area"]),
            "crack": int(fields.get("crack", 0)),
            "area_rtol": float(fields.get("area_rtol", 1e-12))}


def test_evaluate():
    assert evaluate("1-(1-2/4)**2") == 0.75
    assert evaluate("12/2*25*sin(2*pi/12)") == pytest.approx(75.0, rel=1e-15)
    assert evaluate("-sqrt(4)") == -2.0
    for bad in ("__import__('os')", "x", "abs(-1)", "'1'", "[1]"):
        with pytest.raises(ValueError):
            evaluate(bad)


# --------------------------------------------------------------------------
# the set of files


def test_core_cases_exist():
    names = {p.stem for p in CASE_FILES}
    missing = [c for c in CORE if c not in names]
    assert not missing, f"missing core cases: {missing}"


@pytest.mark.parametrize("path", CASE_FILES, ids=lambda p: p.stem)
def test_case_file_header(path):
    assert re.fullmatch(r"[a-z0-9]+(-[a-z0-9]+)*\.yaml", path.name), "not kebab-case"
    head = header_lines(path)
    assert head, "a case file starts with a comment naming what it reproduces"
    text = "\n".join(head)
    case = load_case(path)
    if case.domain is not None:
        assert "Outline input" in text, "an outline case's header says 'Outline input'"
    else:
        assert re.search(r"PROGRAM-\d|Fig\. ?\d|section", text), \
            "the header names the paper's figure, program or section"
        assert "Paper's divisions:" in text, \
            "the header states the paper's division counts"
    expect = expectation(path)
    assert (expect["area_rtol"] > 1e-12) == bool(case.curves), \
        "area_rtol is for (and needed by) cases with curved boundaries"
    assert case.name == path.stem


# --------------------------------------------------------------------------
# meshing every case


def _coincident_groups(xy: np.ndarray, scale: float) -> np.ndarray:
    """Sizes of the groups of rows of xy that coincide (to 1e-10 of scale)."""
    key = np.round(xy / scale, 10) + 0.0  # + 0.0 turns -0.0 into 0.0
    _, counts = np.unique(key, axis=0, return_counts=True)
    return counts[counts > 1]


def _expected_coincident_nodes(topo, scale: float) -> tuple[int, int]:
    """(coarse vertex pairs, mesh node pairs) that share coordinates in topo."""
    vxy = topo.vertex_xy
    vertex_groups = _coincident_groups(vxy, scale)
    assert (vertex_groups == 2).all(), "more than two coarse points at one place"
    # coarse edges lying on the same segment: each contributes its inner nodes
    ends = np.round(vxy[topo.edges] / scale, 10) + 0.0          # (E, 2, 2)
    flip = (ends[:, 0, 0] > ends[:, 1, 0]) | (
        (ends[:, 0, 0] == ends[:, 1, 0]) & (ends[:, 0, 1] > ends[:, 1, 1]))
    ends[flip] = ends[flip][:, ::-1]
    key = ends.reshape(-1, 4)
    _, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.ravel()
    assert (counts <= 2).all()
    doubled = counts[inverse] == 2
    edge_pairs_nodes = int((topo.edge_divisions[doubled] - 1).sum()) // 2
    return int(vertex_groups.size), int(vertex_groups.size) + edge_pairs_nodes


def _mesh_and_check(case, expect: dict, label: str, scheme: str = "paper"):
    topo = coarse_topology(case)
    # bundled cases are written counter-clockwise and use every point they list
    bad = [w for w in topo.warnings if "clockwise" in w or "not used" in w]
    assert not bad, f"{label}: {bad}"
    mesh = refine(topo, scheme=scheme)
    holes = expect["holes"]
    rtol = expect["area_rtol"]
    if case.boundary_layers:            # the layers are attached to the interior
        from invariants import check_layered_mesh
        from quadmesh.improve.layers import attach
        check_mesh(mesh, topo, holes=holes, scheme=scheme)
        mesh = attach(mesh)
        check_layered_mesh(mesh, topo, expect["area"], area_rtol=rtol)
    else:
        check_mesh(mesh, topo, holes=holes, scheme=scheme)
        assert topo.patch_areas().sum() == pytest.approx(mesh.area, rel=1e-12)
    assert topo.n_components == 1
    assert boundary_loop_count(mesh.quads, mesh.n_nodes) == 1 + holes
    assert mesh.area == pytest.approx(expect["area"], rel=rtol), label

    # Nodes are never merged by coordinates: two nodes share a place only on
    # the two faces of a crack, and there they must stay two nodes.
    scale = float(np.ptp(mesh.points, axis=0).max())
    vertex_pairs, node_pairs = _expected_coincident_nodes(topo, scale)
    assert vertex_pairs == expect["crack"], \
        f"{label}: {vertex_pairs} pairs of coarse points at one place, expected {expect['crack']}"
    groups = _coincident_groups(mesh.points, scale)
    assert (groups == 2).all()
    assert groups.size == node_pairs
    if expect["crack"]:
        # the crack's faces: n - 1 inner node pairs per face pair plus the mouths
        assert node_pairs > vertex_pairs
        boundary_vertices = set(np.unique(topo.boundary_edges).tolist())
        key = np.round(topo.vertex_xy / scale, 10) + 0.0
        _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
        twins = np.flatnonzero(cnt[inv.ravel()] == 2)
        assert set(twins.tolist()) <= boundary_vertices, "a crack mouth is not on the boundary"
    return topo, mesh


@pytest.mark.parametrize("factor,scheme", [(1, "paper"), (2, "paper"), (1, "blocks")],
                         ids=["n", "2n", "blocks"])
@pytest.mark.parametrize("path", CASE_FILES, ids=lambda p: p.stem)
def test_case_meshes(path, factor, scheme):
    expect = expectation(path)
    case = load_case(path)
    if factor != 1:
        case = case.with_divisions(factor * case.divisions)
    _mesh_and_check(case, expect, f"{path.stem} n={case.divisions} {scheme}", scheme)


def test_cracked_square_keeps_both_faces():
    """cracked-square's slit: its tip is one node, every other place on it two."""
    case = load_case(CASES_DIR / "cracked-square.yaml")
    for n in (case.divisions, 2 * case.divisions):
        c = case.with_divisions(n)
        topo = coarse_topology(c)
        mesh = refine(topo)
        pts = mesh.points
        on_slit = np.flatnonzero(np.isclose(pts[:, 1], 0.5) & (pts[:, 0] >= 0.5 - 1e-12))
        # the slit from (1, 0.5) to the tip (0.5, 0.5): n + 1 places, n of them doubled
        xs, counts = np.unique(np.round(pts[on_slit, 0], 12), return_counts=True)
        assert xs.size == n + 1
        assert counts.tolist() == [1] + [2] * n     # the tip once, every other place twice
        assert boundary_loop_count(mesh.quads, mesh.n_nodes) == 1


# --------------------------------------------------------------------------
# the paper's trapezium parameter sets


def _paper_sets_in_header(path: Path) -> list[tuple[int, int]]:
    line = [l for l in header_lines(path) if l.startswith("paper-sets (ndiv, m):")]
    assert len(line) == 1, f"{path.name}: needs a 'paper-sets (ndiv, m):' header line"
    return [(int(a), int(b)) for a, b in re.findall(r"\((\d+), (\d+)\)", line[0])]


@pytest.mark.parametrize("stem", sorted(PAPER_SETS))
def test_paper_sets_listed_and_default(stem):
    path = CASES_DIR / f"{stem}.yaml"
    program, sets = PAPER_SETS[stem]
    assert program in "\n".join(header_lines(path))
    assert _paper_sets_in_header(path) == sets
    case = load_case(path)
    ndiv, m = sets[0]                           # the file's default is the first set
    assert case.divisions == ndiv
    assert {e.layers for e in case.entries} == {ndiv - m + 1}


def _set_case(stem: str, ndiv: int, m: int):
    path = CASES_DIR / f"{stem}.yaml"
    data, marks = parse_yaml(path.read_text(encoding="utf-8"), str(path))
    layers = ndiv - m + 1
    data["divisions"] = ndiv
    for ring in data["rings"]:
        ring["layers"] = layers
    return case_from_data(data, file=str(path), marks=marks, default_name=stem), layers


@pytest.mark.parametrize("stem,ndiv,m", [(stem, n, m) for stem, (_, sets) in
                                         sorted(PAPER_SETS.items()) for n, m in sets],
                         ids=lambda v: str(v))
def test_paper_parameter_set(stem, ndiv, m):
    case, L = _set_case(stem, ndiv, m)
    (ring,) = case.entries
    P = len(ring)
    # the outer polygon, and the apex every trapezium is cut towards
    ids, xy = case.point_ids, case.point_xy
    outer = xy[np.searchsorted(ids, ring.n1)]
    apex = xy[np.searchsorted(ids, ring.n3[0])]
    assert (ring.n3 == ring.n3[0]).all()
    x, y = outer[:, 0], outer[:, 1]
    outer_area = 0.5 * float((x * np.roll(y, -1) - np.roll(x, -1) * y).sum())
    shrink = 1 - L / ndiv
    expect = {"holes": 1, "area": outer_area * (1 - shrink ** 2), "crack": 0,
              "area_rtol": 1e-12}
    for factor in (1, 2):
        c = case if factor == 1 else case.with_divisions(factor * ndiv)
        n, layers = factor * ndiv, factor * L
        topo, mesh = _mesh_and_check(c, expect, f"{stem} ndiv={ndiv} m={m} x{factor}")
        # the paper's count: L/2 bands of six-node triangles, n/2 - b upright and
        # n/2 - b - 1 inverted in band b, three quads each
        per_trapezium = 3 * sum(2 * (n // 2 - b) - 1 for b in range(layers // 2))
        assert mesh.n_quads == P * per_trapezium
        assert np.bincount(mesh.patch).tolist() == [per_trapezium] * P
        # the hole is the outer polygon scaled by 1 - L/n about the apex
        cut = topo.vertex_xy[np.searchsorted(topo.vertex_ids, ring.cut3)]
        np.testing.assert_allclose(cut, apex + shrink * (outer - apex), rtol=0,
                                   atol=1e-12 * np.abs(outer).max())
        assert set(topo.derived_ids.tolist()) == set(ring.cut3.tolist())
        # the top of every trapezium has m - 1 divisions, its sides L
        top = topo.patch_edges[:, 2]
        assert (topo.edge_divisions[top] == n - layers).all()
        if factor == 1:
            assert (topo.edge_divisions[top] == m - 1).all()
        assert (topo.edge_divisions[topo.patch_edges[:, [1, 3]]] == layers).all()


# --------------------------------------------------------------------------
# the command line accepts every case


def test_cli_check_accepts_every_case():
    from click.testing import CliRunner

    from quadmesh.cli import main

    runner = CliRunner()
    for path in CASE_FILES:
        result = runner.invoke(main, ["check", str(path)])
        assert result.exit_code == 0, (path.name, result.output)
