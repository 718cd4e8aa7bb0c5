"""Proof in real solvers: scikit-fem converges at the optimal rates on meshes read
back from quadmesh files, and CalculiX finds the stress concentration at a hole.

Both read only what quadmesh wrote: scikit-fem takes its Dirichlet boundary
from the .msh file's physical groups, CalculiX its supports and load from the
.inp file's sets and surfaces (examples/calculix_plate_hole.py).
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import quadmesh

ROOT = Path(__file__).resolve().parent.parent
CASES = ROOT / "cases"


# --------------------------------------------------------------------------
# scikit-fem: -laplace(u) = f, u = sin(pi x) sin(pi y) + x y


def exact(x, y):
    return np.sin(np.pi * x) * np.sin(np.pi * y) + x * y


def exact_grad(x, y):
    return np.array([np.pi * np.cos(np.pi * x) * np.sin(np.pi * y) + y,
                     np.pi * np.sin(np.pi * x) * np.cos(np.pi * y) + x])


def poisson_errors(path: Path) -> tuple[float, float]:
    """(L2, H1-seminorm) errors of bilinear elements on the quadmesh file ``path``."""
    skfem = pytest.importorskip("skfem")
    from skfem.helpers import dot, grad

    mesh = skfem.Mesh.load(path)
    assert isinstance(mesh, skfem.MeshQuad1)
    # The Dirichlet boundary is every set in the file, not recomputed; together
    # they must be the whole boundary (a missing set would leave a face free).
    facets = np.unique(np.concatenate([np.asarray(f) for f in mesh.boundaries.values()]))
    assert np.array_equal(facets, mesh.boundary_facets())
    basis = skfem.Basis(mesh, skfem.ElementQuad1(), intorder=4)

    laplace = skfem.BilinearForm(lambda u, v, w: dot(grad(u), grad(v)))
    load = skfem.LinearForm(lambda v, w: 2 * np.pi**2 * np.sin(np.pi * w.x[0])
                            * np.sin(np.pi * w.x[1]) * v)
    dofs = basis.get_dofs(facets).all()
    u = skfem.solve(*skfem.condense(laplace.assemble(basis), load.assemble(basis),
                                    x=exact(*mesh.p), D=dofs))
    uh = basis.interpolate(u)
    l2 = skfem.Functional(lambda w: (w["uh"] - exact(*w.x)) ** 2)
    h1 = skfem.Functional(lambda w: ((w["uh"].grad - exact_grad(*w.x)) ** 2).sum(axis=0))
    return (float(np.sqrt(l2.assemble(basis, uh=uh))),
            float(np.sqrt(h1.assemble(basis, uh=uh))))


@pytest.mark.parametrize("stem", ["square-hole-ring4", "cracked-square"])
def test_scikit_fem_converges_at_the_optimal_rates(tmp_path, stem):
    """Three successive --divisions (h halves): L2 rate >= 1.9, H1 rate >= 0.95.

    cracked-square's crack faces are two sets of coincident but distinct
    nodes: the solution is smooth across the slit only if the nodes stay
    apart and both faces get their Dirichlet values.
    """
    from click.testing import CliRunner

    from quadmesh.cli import main

    errors = []
    for n in (8, 16, 32):
        path = tmp_path / f"{stem}-{n}.msh"
        result = CliRunner().invoke(main, ["build", str(CASES / f"{stem}.yaml"), "-n", str(n),
                                           "-o", str(path)])
        assert result.exit_code == 0, result.stderr
        errors.append(poisson_errors(path))
    e = np.array(errors)
    rates = np.log2(e[:-1] / e[1:])
    assert (rates[:, 0] >= 1.9).all(), rates
    assert (rates[:, 1] >= 0.95).all(), rates


# --------------------------------------------------------------------------
# CalculiX: the plate with a hole


def reference_kt(h: float = 0.005) -> float:
    """sigma_xx at (0, a) for the same polygonal quarter plate, independently:
    scikit-fem's quadratic triangles on a Gmsh mesh of the case's outline,
    refined towards the hole (element size h at the hole, 9h at 1 away).

    Converges as 3.1288, 3.1159, 3.1117, 3.1105 for h = 0.01 .. 0.00125.
    """
    gmsh = pytest.importorskip("gmsh")
    skfem = pytest.importorskip("skfem")
    from skfem.models.elasticity import lame_parameters, linear_elasticity, linear_stress

    topo = quadmesh.coarse_topology(quadmesh.load_case(CASES / "plate-hole-quarter.yaml"))
    loop = topo.boundary_edges[topo.sets.boundaries["outer"]]
    hole = set(topo.boundary_edges[topo.sets.boundaries["hole"]].ravel().tolist())
    gmsh.initialize(readConfigFiles=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        geo = gmsh.model.geo
        points = [geo.addPoint(x, y, 0) for x, y in topo.vertex_xy[loop[:, 0]]]
        lines = [geo.addLine(points[i], points[(i + 1) % len(points)])
                 for i in range(len(points))]
        on_hole = [line for line, (a, b) in zip(lines, loop.tolist())
                   if a in hole and b in hole]
        geo.addPlaneSurface([geo.addCurveLoop(lines)])
        geo.synchronize()
        field = gmsh.model.mesh.field
        field.add("Distance", 1)
        field.setNumbers(1, "CurvesList", on_hole)
        field.setNumber(1, "Sampling", 200)
        field.add("MathEval", 2)
        field.setString(2, "F", f"{h} * (1 + 8 * F1)")
        field.setAsBackgroundMesh(2)
        for option in ("MeshSizeExtendFromBoundary", "MeshSizeFromPoints",
                       "MeshSizeFromCurvature"):
            gmsh.option.setNumber(f"Mesh.{option}", 0)
        gmsh.model.mesh.generate(2)
        gmsh.model.mesh.setOrder(2)
        tags, xyz, _ = gmsh.model.mesh.getNodes()
        _, _, element_nodes = gmsh.model.mesh.getElements(2)
    finally:
        gmsh.finalize()
    index = np.empty(int(tags.max()) + 1, dtype=np.int64)
    index[tags.astype(np.int64)] = np.arange(tags.size)
    triangles = index[element_nodes[0].astype(np.int64)].reshape(-1, 6)
    mesh = skfem.MeshTri2(xyz.reshape(-1, 3)[:, :2].T, triangles.T)
    element = skfem.ElementVector(skfem.ElementTriP2())
    basis = skfem.Basis(mesh, element, intorder=4)
    lam, mu = lame_parameters(210000.0, 0.3)
    lam = 2 * lam * mu / (lam + 2 * mu)                     # plane stress
    right = mesh.facets_satisfying(lambda x: np.isclose(x[0], 1.0))
    load = skfem.LinearForm(lambda v, w: v[0]).assemble(
        skfem.FacetBasis(mesh, element, facets=right, intorder=4))
    fixed = np.concatenate([basis.get_dofs(lambda x: np.isclose(x[0], 0.0)).all("u^1"),
                            basis.get_dofs(lambda x: np.isclose(x[1], 0.0)).all("u^2")])
    u = skfem.solve(*skfem.condense(linear_elasticity(lam, mu).assemble(basis), load,
                                    D=fixed))
    stress = linear_stress(lam, mu)(basis.interpolate(u).grad)
    scalar = basis.with_element(skfem.ElementTriP2())
    sxx = scalar.project(stress[0, 0])
    top = int(np.argmin(np.hypot(mesh.p[0], mesh.p[1] - 0.2)))
    assert np.allclose(mesh.p[:, top], [0.0, 0.2])
    return float(sxx[scalar.nodal_dofs[0, top]])


@pytest.mark.skipif(shutil.which("ccx") is None,
                    reason="CalculiX 'ccx' is not on PATH (CI installs calculix-ccx)")
def test_calculix_plate_hole_example(tmp_path):
    run = subprocess.run([sys.executable, str(ROOT / "examples" / "calculix_plate_hole.py"),
                          "--divisions", "2", "4", "8", "--out", str(tmp_path), "--json"],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    results = json.loads(run.stdout)["results"]
    assert [r["divisions"] for r in results] == [2, 4, 8]
    assert all(r["warnings"] == 0 for r in results)
    assert all(r["point"] == [0.0, 0.2] for r in results)
    kt = np.array([r["kt"] for r in results])
    steps = np.abs(np.diff(kt))
    assert steps[1] < steps[0] / 4, kt                    # converging
    reference = reference_kt()
    assert kt[-1] == pytest.approx(reference, rel=5e-3), (kt, reference)
    # The polygon's corners are re-entrant (190 degrees of material): stress
    # there grows as r^-0.1 (Williams), so the maximum over the hole grows by
    # 2^0.1 = 7 % per halving; the point (0, a) sits mid-flat and converges.
    peak = np.array([r["hole_max_sxx"] for r in results])
    assert (np.diff(peak) > 0).all() and ((peak[1:] / peak[:-1]) < 1.1).all()


@pytest.mark.skipif(shutil.which("ccx") is None,
                    reason="CalculiX 'ccx' is not on PATH (CI installs calculix-ccx)")
def test_calculix_graded_true_circle_plate(tmp_path):
    """Issue 13 part 4: the graded true-circle plate is within 0.5 % of the
    circular hole's Kt 3.3606 with at most 600 CPS8 elements, far fewer than
    the uniform meshes."""
    run = subprocess.run([sys.executable, str(ROOT / "examples" / "calculix_plate_hole.py"),
                          "--compare", "--out", str(tmp_path), "--json"],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr
    uniform_coarse, uniform_fine, graded = json.loads(run.stdout)["results"]
    assert all(r["warnings"] == 0 for r in (uniform_coarse, uniform_fine, graded))
    assert np.allclose(graded["point"], [0.0, 0.2], atol=1e-12)
    assert graded["elements"] <= 600 < uniform_coarse["elements"]
    assert abs(graded["error"]) <= 5e-3, graded
    assert abs(uniform_fine["error"]) <= 5e-3
