"""The one rule that maps outside names (DXF layers, SVG ids, Gmsh groups) to set names."""

import pytest
from hypothesis import given, strategies as st

from quadmesh.input.validation import SET_NAME, _RESERVED_NAME
from quadmesh.errors import CaseError
from quadmesh.input.names import set_name, set_names


@pytest.mark.parametrize("raw, prefix, expected", [
    ("0", "layer", "layer-0"),
    ("Hole A", "layer", "hole-a"),
    ("Hole 1", "layer", "layer-hole-1"),     # would be quadmesh's hole-1
    ("PLATE_EDGE", "layer", "plate_edge"),
    ("OUTER", "layer", "layer-outer"),          # quadmesh's own name
    ("hole-2", "id", "id-hole-2"),
    ("Kontur/Außen", "layer", "kontur-au-en"),  # non-ASCII letters become '-'
    ("-left", "id", "id--left"),
    ("_x", "id", "id-_x"),
    ("", "layer", "layer"),
])
def test_rule(raw, prefix, expected):
    assert set_name(raw, prefix) == expected


@given(st.text(max_size=100), st.sampled_from(["layer", "id", "group"]))
def test_always_a_valid_set_name(raw, prefix):
    name = set_name(raw, prefix)
    assert SET_NAME.fullmatch(name)
    assert not _RESERVED_NAME.fullmatch(name)
    assert set_name(name, prefix) == name      # idempotent


def test_clash_names_both():
    with pytest.raises(CaseError) as info:
        set_names(["Left", "right", "left"], "layer", what="layer", file="part.dxf")
    message = str(info.value)
    assert message.startswith("part.dxf: ")
    assert "'Left'" in message and "'left'" in message and "'left'" in message


def test_distinct_and_repeated():
    assert set_names(["0", "Hole", "0"], "layer") == {"0": "layer-0", "Hole": "hole"}
