"""Properties of valid cases: meshing is deterministic and blind to rigid motions.

For every bundled case (at its own and at a refined ``n``) and for generated
fans and rings: meshing twice gives bitwise identical arrays, and rotating and
translating the points changes the node coordinates only, by exactly that
motion: same numbering, same quads, same patches, same quality.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import given, settings
from hypothesis import strategies as st

from quadmesh import case_from_data, coarse_topology, refine
from quadmesh.measure.quality import METRIC_NAMES, metrics

from test_mesher import graded_rings, star_fans

CASES = sorted((Path(__file__).resolve().parent.parent / "cases").glob("*.yaml"))
# Outline cases (domain:) are left out: their coarse triangulation is made
# afresh from the outline, its lattice aligned with the axes, so a rotated
# outline is meshed differently (tests/test_outline.py checks determinism).
VALID = {p.stem: data for p in CASES
         if "points" in (data := yaml.safe_load(p.read_text()))}


def mesh_of(data, refine_by: int = 1):
    case = case_from_data(data)
    if refine_by != 1:
        case = case.with_divisions(case.divisions * refine_by)
    return refine(coarse_topology(case))


def moved(data, theta: float, shift) -> dict:
    """``data`` with every point rotated by ``theta`` about the origin, then shifted."""
    c, s = np.cos(theta), np.sin(theta)
    out = copy.deepcopy(data)
    out["points"] = {k: [c * x - s * y + shift[0], s * x + c * y + shift[1]]
                     for k, (x, y) in data["points"].items()}
    return out


def assert_same_but_moved(data, theta, shift, refine_by=1) -> None:
    mesh = mesh_of(data, refine_by)
    again = mesh_of(data, refine_by)
    for name in ("points", "quads", "patch"):
        a, b = getattr(mesh, name), getattr(again, name)
        assert a.dtype == b.dtype and np.array_equal(a, b), name

    other = mesh_of(moved(data, theta, shift), refine_by)
    assert np.array_equal(mesh.quads, other.quads)
    assert np.array_equal(mesh.patch, other.patch)
    c, s = np.cos(theta), np.sin(theta)
    expected = mesh.points @ np.array([[c, s], [-s, c]]) + shift
    size = np.ptp(mesh.points, axis=0).max()
    scale = size + np.abs(shift).max() + np.abs(mesh.points).max()
    np.testing.assert_allclose(other.points, expected, rtol=0, atol=1e-13 * scale)

    q, r = metrics(mesh.points, mesh.quads), metrics(other.points, other.quads)
    for name in METRIC_NAMES:
        a, b = getattr(q, name), getattr(r, name)
        atol = 1e-9 * size**2 if name == "area" else 1e-7
        np.testing.assert_allclose(b, a, rtol=1e-7, atol=atol, err_msg=name)


motions = st.tuples(st.floats(0, 2 * np.pi),
                    st.tuples(st.floats(-100, 100), st.floats(-100, 100)))


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(sorted(VALID)), st.sampled_from([1, 2]), motions)
def test_bundled_cases(name, refine_by, motion):
    assert_same_but_moved(VALID[name], *motion, refine_by=refine_by)


@pytest.mark.parametrize("name", sorted(VALID))
def test_every_bundled_case_quarter_turn(name):
    assert_same_but_moved(VALID[name], np.pi / 2, (3.0, -7.0))


@settings(max_examples=25, deadline=None)
@given(st.one_of(star_fans(), graded_rings().map(lambda drawn: drawn[0])), motions)
def test_generated_cases(data, motion):
    assert_same_but_moved(data, *motion)
