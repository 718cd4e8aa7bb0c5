"""Fuzzing: any YAML-shaped data or mutated valid case gets exit 0 or 2, never a crash.

Each input goes through ``quadmesh check`` in-process (CliRunner: the real
command, without a process start per example) and through the library; an
accepted case that is small enough is also meshed and must pass every mesh
invariant, so a hole in the validation shows up as a failed invariant.  Sizes
are bounded (at most a few dozen values per document, divisions <= 12 when
meshing), which bounds the time of every example.
"""

from __future__ import annotations

import copy
import os
from pathlib import Path

import yaml
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from quadmesh import CaseError, case_from_data, coarse_topology, refine
from quadmesh.refinement.mesher import counts
from quadmesh.input.case import _FAN_KEYS, _RING_KEYS, _TOP_KEYS, parse_yaml
from quadmesh.cli import main

from invariants import check_mesh

CASES = sorted((Path(__file__).resolve().parent.parent / "cases").glob("*.yaml"))
VALID = {p.stem: yaml.safe_load(p.read_text()) for p in CASES}

#: Keys the validator knows (and a few set names and near misses), so that
#: generated mappings reach deep checks.
VOCABULARY = sorted(set(_TOP_KEYS + _FAN_KEYS + _RING_KEYS)) + [
    "fan", "left", "outer", "hole-1", "crack-1-a", "domain"]
#: Largest mesh built from an accepted fuzzed case (keeps every example fast).
MESH_QUADS = 20_000

leaves = st.one_of(
    st.none(), st.booleans(),
    st.integers(-3, 12), st.integers(-2**70, 2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.5, 1.0, -1.0, 1e-300, 1e300, 2.0**62, 10**400, 2**62]),
    st.text(max_size=6), st.sampled_from(VOCABULARY),
)
yaml_data = st.recursive(
    leaves,
    lambda inner: st.one_of(
        st.lists(inner, max_size=5),
        st.dictionaries(st.one_of(st.sampled_from(VOCABULARY), st.integers(-2, 9),
                                  st.text(max_size=4)), inner, max_size=5),
    ),
    max_leaves=30,
)


def paths_of(data, prefix=()):
    """Every key path into ``data`` (lists and mappings), the root first."""
    yield prefix
    if isinstance(data, dict):
        for k, v in data.items():
            yield from paths_of(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from paths_of(v, prefix + (i,))


def get(data, path):
    for k in path:
        data = data[k]
    return data


@st.composite
def mutated_cases(draw):
    """A bundled case with one to three structural mutations."""
    data = copy.deepcopy(VALID[draw(st.sampled_from(sorted(VALID)))])
    for _ in range(draw(st.integers(1, 3))):
        paths = list(paths_of(data))
        path = draw(st.sampled_from(paths))
        if not path:
            continue
        parent, key = get(data, path[:-1]), path[-1]
        value = parent[key]
        how = draw(st.sampled_from(["delete", "replace", "nudge", "swap", "copy",
                                    "add-key", "truncate"]))
        if how == "delete":
            del parent[key]
        elif how == "replace":
            parent[key] = draw(yaml_data)
        elif how == "nudge" and isinstance(value, (int, float)) and not isinstance(value, bool):
            parent[key] = draw(st.sampled_from([value + 1, value - 1, -value, 2 * value, 0,
                                                10**400, 2**63, 1e300]))
            if isinstance(value, float):
                parent[key] = draw(st.sampled_from([parent[key], value * (1 + 1e-12),
                                                    value + 0.5, value * 1e-9]))
        elif how == "swap" and isinstance(parent, list) and len(parent) > 1:
            other = draw(st.integers(0, len(parent) - 1))
            parent[key], parent[other] = parent[other], parent[key]
        elif how == "copy" and isinstance(parent, list):
            parent.insert(draw(st.integers(0, len(parent))), copy.deepcopy(value))
        elif how == "add-key" and isinstance(value, dict):
            value[draw(st.sampled_from(VOCABULARY + [7, 99]))] = draw(yaml_data)
        elif how == "truncate" and isinstance(value, list) and value:
            del value[draw(st.integers(0, len(value) - 1)):]
    return data


@st.composite
def mutated_texts(draw):
    """A bundled case file with characters or lines deleted, doubled or replaced."""
    text = CASES[draw(st.integers(0, len(CASES) - 1))].read_text()
    for _ in range(draw(st.integers(1, 4))):
        if not text:
            break
        i = draw(st.integers(0, len(text) - 1))
        j = min(len(text), i + draw(st.integers(0, 12)))
        how = draw(st.sampled_from(["delete", "double", "replace", "line"]))
        if how == "delete":
            text = text[:i] + text[j:]
        elif how == "double":
            text = text[:j] + text[i:j] + text[j:]
        elif how == "replace":
            text = text[:i] + draw(st.text(alphabet="0123456789-.,:[]{}&*!?|>'\"%@` \n#eE"
                                                    "\t\r\x00\x07\x85\u2028\ufeffé",
                                           max_size=4)) + text[j:]
        else:
            lines = text.splitlines(keepends=True)
            k = draw(st.integers(0, len(lines) - 1))
            lines.insert(draw(st.integers(0, len(lines))), lines.pop(k))
            text = "".join(lines)
    return text


def dump(data) -> str:
    return yaml.safe_dump(data, default_flow_style=None, allow_unicode=True)


def assert_check_is_clean(tmp_path, text: str) -> int:
    path = tmp_path / "fuzz.yaml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    result = CliRunner().invoke(main, ["check", str(path)])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    assert result.exit_code in (0, 2), result.output
    assert "Traceback" not in result.stderr
    errors = [line for line in result.stderr.splitlines() if line.startswith("Error:")]
    other = [line for line in result.stderr.splitlines()
             if not line.startswith(("Error:", "Warning:"))]
    if result.exit_code == 2:
        assert len(errors) == 1 and result.stderr.count("\n") == 1, result.stderr
        assert errors[0].startswith(f"Error: {path}"), errors[0]
    else:
        assert not errors and len(other) == 1, result.stderr
    return result.exit_code


def assert_library_is_clean(data) -> None:
    """Only CaseError escapes; what is accepted meshes and passes the invariants."""
    try:
        topo = coarse_topology(case_from_data(data, file="fuzz.yaml"))
        size = counts(topo)
    except CaseError as exc:
        assert str(exc) and "\n" not in str(exc)
        return
    if size.quads <= MESH_QUADS:
        try:
            mesh = refine(topo)
        except CaseError as exc:  # a ring with given cut vertices too distorted
            assert "inverted or flat" in str(exc)
            return
        check_mesh(mesh, topo)


#: QUADMESH_FUZZ_EXAMPLES=5000 for a longer hunt than the suite's default.
FUZZ = settings(max_examples=int(os.environ.get("QUADMESH_FUZZ_EXAMPLES", 150)), deadline=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])


@FUZZ
@given(yaml_data)
def test_fuzz_yaml_shaped_data(tmp_path, data):
    text = dump(data)
    assert_check_is_clean(tmp_path, text)
    try:
        parsed, _ = parse_yaml(text)
    except CaseError:
        return
    assert_library_is_clean(parsed)


@FUZZ
@given(st.fixed_dictionaries({"divisions": yaml_data, "points": yaml_data},
                             optional={"fans": yaml_data, "rings": yaml_data,
                                       "name": yaml_data}))
def test_fuzz_case_shaped_data(tmp_path, data):
    assert_check_is_clean(tmp_path, dump(data))
    assert_library_is_clean(data)


@FUZZ
@given(mutated_cases())
def test_fuzz_mutated_cases(tmp_path, data):
    assert_check_is_clean(tmp_path, dump(data))
    assert_library_is_clean(data)


@FUZZ
@given(mutated_texts())
def test_fuzz_mutated_files(tmp_path, text):
    assert_check_is_clean(tmp_path, text)
