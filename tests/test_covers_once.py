"""The boundary's proof that no point is covered twice (``_Checker.covers_once``).

When the boundary loops are disjoint simple polygons and exactly one turns
counter-clockwise, the topology skips the angle sums and the coverage probe
(their verdicts are implied).  It must never say so of patches that fold or
overlap (soundness, against brute force and on folded stars), and it must say
so of ordinary domains with holes (or the shortcut would never run).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from quadmesh import CaseError, case_from_data, coarse_topology, load_case
from quadmesh.topology.checks import _Checker

CASES = Path(__file__).resolve().parent.parent / "cases"


@pytest.fixture
def verdicts(monkeypatch):
    """The verdicts covers_once gave, in order (it runs in every coarse_topology)."""
    seen = []
    real = _Checker.covers_once

    def recording(self, *args):
        seen.append(real(self, *args))
        return seen[-1]

    monkeypatch.setattr(_Checker, "covers_once", recording)
    return seen


def _topology(data):
    try:
        return coarse_topology(case_from_data(data)), None
    except CaseError as exc:
        return None, str(exc)


@pytest.mark.parametrize("name", ["plate-hole-circle", "square-hexagon-hole",
                                  "pentagon-square-hole", "annulus-16", "octagon-regular"])
def test_a_domain_with_holes_is_covered_once(verdicts, name):
    topo = coarse_topology(load_case(CASES / f"{name}.yaml"))
    assert verdicts == [True]
    assert topo.n_components == 1


@pytest.mark.parametrize("name", ["cracked-square", "cracked-rectangle", "l-shape-cracked"])
def test_a_crack_takes_the_full_checks(verdicts, name):
    coarse_topology(load_case(CASES / f"{name}.yaml"))
    assert verdicts == [False]           # two ids at one place on the boundary


def test_two_components_take_the_full_checks(verdicts):
    points = {1: [0, 0], 2: [1, 0], 3: [0, 1], 4: [3, 0], 5: [4, 0], 6: [3, 1]}
    _topology({"divisions": 2, "points": points,
               "fans": [{"n1": [1, 4], "n2": [2, 5], "n3": [3, 6]}]})
    assert verdicts == [False]           # two counter-clockwise loops


def test_a_component_inside_another_is_refused(verdicts):
    # a small triangle inside a big one, ids of its own: two CCW loops
    points = {1: [0, 0], 2: [10, 0], 3: [0, 10], 4: [1, 1], 5: [2, 1], 6: [1, 2]}
    topo, message = _topology({"divisions": 2, "points": points,
                               "fans": [{"n1": [1, 4], "n2": [2, 5], "n3": [3, 6]}]})
    assert verdicts == [False] and topo is None and "overlap" in message


@pytest.mark.parametrize("turns", [2, 3])
def test_a_star_wound_twice_is_refused(verdicts, turns):
    """A fan whose rim goes round its centre ``turns`` times: every patch is
    counter-clockwise and every edge shared the opposite ways round, but the
    patches fold; the rim crosses itself."""
    k = 7 * turns
    points = {i + 1: [math.cos(2 * math.pi * turns * i / k) * (1 + 0.1 * (i % 2)),
                      math.sin(2 * math.pi * turns * i / k) * (1 + 0.1 * (i % 2))]
              for i in range(k)}
    points[k + 1] = [0.0, 0.0]
    topo, message = _topology({"divisions": 2, "points": points, "fans": [
        {"n1": list(range(1, k + 1)), "n2": [i % k + 1 for i in range(1, k + 1)],
         "n3": [k + 1] * k}]})
    assert topo is None and "overlap" in message
    assert verdicts == [False]


def _verdict_and_full(data):
    """(covers_once's verdict or None, full-check message or None) of a case."""
    seen = []
    real = _Checker.covers_once
    try:
        _Checker.covers_once = lambda self, *a: seen.append(real(self, *a)) or seen[-1]
        _, message = _topology(data)
        _Checker.covers_once = lambda self, *a: False      # every check
        _, full = _topology(data)
    finally:
        _Checker.covers_once = real
    assert (message is None) == (full is None) and (full is None or message == full)
    return (seen[0] if seen else None), full


@st.composite
def random_fan(draw):
    """A closed fan round a centre: steps in (0, 180) degrees, so every
    triangle turns counter-clockwise, but the rim may go round more than once
    (a fold) or close with a reflex step."""
    k = draw(st.integers(3, 12))
    steps = draw(st.lists(st.floats(5, 175), min_size=k, max_size=k))
    radii = draw(st.lists(st.floats(0.2, 3), min_size=k, max_size=k))
    angle = [math.radians(sum(steps[:i])) for i in range(k)]
    points = {i + 1: [radii[i] * math.cos(angle[i]), radii[i] * math.sin(angle[i])]
              for i in range(k)}
    points[k + 1] = [0.0, 0.0]
    return {"divisions": 2, "points": points, "fans": [
        {"n1": list(range(1, k + 1)), "n2": [i % k + 1 for i in range(1, k + 1)],
         "n3": [k + 1] * k}]}


@settings(max_examples=300, deadline=None)
@given(random_fan())
def test_claimed_only_when_the_full_checks_pass(data):
    """Soundness: whenever covers_once says so, every check it skips passes."""
    verdict, full = _verdict_and_full(data)
    if verdict:
        assert full is None


def test_random_fans_do_fold_and_do_pass():
    """The generator above makes both kinds (the property is not vacuous)."""
    flat = {"divisions": 2, "points": {1: [1, 0], 2: [0, 1], 3: [-1, 0], 4: [0, -1],
                                       5: [0, 0]},
            "fans": [{"n1": [1, 2, 3, 4], "n2": [2, 3, 4, 1], "n3": [5] * 4}]}
    assert _verdict_and_full(flat) == (True, None)
    twice = {"divisions": 2, "points": {i + 1: [math.cos(4 * math.pi * i / 7),
                                                 math.sin(4 * math.pi * i / 7)]
                                        for i in range(7)} | {8: [0.0, 0.0]},
             "fans": [{"n1": list(range(1, 8)), "n2": [i % 7 + 1 for i in range(1, 8)],
                       "n3": [8] * 7}]}
    verdict, full = _verdict_and_full(twice)
    assert verdict is False and "overlap" in full
