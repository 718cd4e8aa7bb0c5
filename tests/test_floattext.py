"""The vectorised repr (quadmesh.floattext) and the text writers built on it
print exactly what Python's repr and the previous writers printed.

The reference is ``repr`` of the machine running the test (CPython's own
correctly rounded shortest repr), so nothing here depends on another
machine's libm.
"""

from __future__ import annotations

import io as bytes_io

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from quadmesh.io import floattext
from quadmesh import io
from quadmesh.mesh import QuadMesh

TRICKY = [
    0.0, -0.0, 1e-300, -1e-300, 5e-324, -5e-324, 2.2250738585072014e-308,
    1.7976931348623157e308, -1.7976931348623157e308, 1e16, 1e15, 2.0 ** 49,
    np.nextafter(2.0 ** 49, 0), 1e-4, np.nextafter(1e-4, 0), np.nextafter(1e-4, 1),
    9.999999999999999e-05, 0.1, 0.2, 0.3, 1 / 3, 2 / 3, -1 / 3, 0.5, 1.0, -1.0, 100.0,
    123456789012345.6, 562949953421311.9, 5e-5, 0.001, 0.01,
    -0.047619047619047616, -0.0047619047619047616, -0.012345678901234567,
    -0.0012345678901234567, -1.2345678901234567e-5, -123456.78901234567,
    1e16 / 3, 4.35, 2.675, 1.0000000000000002, 0.9999999999999999,
    3.061616997868383e-16, 4.61939766255643, 1.91341716182545,
]


def texts(values: np.ndarray) -> list[str | None]:
    chars, keep, done = floattext.repr_field(np.asarray(values, dtype=np.float64))
    return [bytes(c[k]).decode() if d else None for c, k, d in zip(chars, keep, done)]


def assert_repr(values) -> None:
    values = np.asarray(values, dtype=np.float64)
    for value, text in zip(values.tolist(), texts(values)):
        if text is not None:
            assert text == repr(value), (value, text)


def random_doubles(rng: np.random.Generator, size: int, low: int, high: int) -> np.ndarray:
    """Doubles with random 52-bit mantissas and binary exponents low..high-1."""
    exponent = rng.integers(1023 + low, 1023 + high, size).astype(np.uint64)
    mantissa = rng.integers(0, 2 ** 52, size, dtype=np.uint64)
    sign = rng.integers(0, 2, size).astype(np.uint64) << np.uint64(63)
    return (sign | (exponent << np.uint64(52)) | mantissa).view(np.float64)


def test_tricky_values():
    assert_repr(TRICKY)
    out = texts(np.array(TRICKY))
    # zero and the fast range are done; the rest is left to repr
    for value, text in zip(TRICKY, out):
        assert (text is not None) == (value == 0 or 1e-4 <= abs(value) < 2.0 ** 49), value


def test_random_mantissas_over_the_whole_fast_range():
    rng = np.random.default_rng(2026)
    values = random_doubles(rng, 200_000, -13, 49)     # 1.2e-4 <= |x| < 2**49
    _, _, done = floattext.repr_field(values)
    assert done.all()
    assert_repr(values)


def test_short_decimals_and_ties():
    rng = np.random.default_rng(5)
    # few mantissa bits: short decimals, exact halves, bounds that are exact
    exponent = rng.integers(1023 - 14, 1023 + 49, 100_000).astype(np.uint64)
    mantissa = rng.integers(0, 2 ** 10, 100_000, dtype=np.uint64) << np.uint64(42)
    assert_repr(((exponent << np.uint64(52)) | mantissa).view(np.float64))
    grid = np.arange(-5000, 5000) / 64.0
    assert_repr(np.concatenate([grid, grid / 1024, np.round(grid / 3, 3), grid * 1e9]))
    powers = np.ldexp(1.0, np.arange(-14, 49))
    assert_repr(np.concatenate([powers, np.nextafter(powers, 0), np.nextafter(powers, np.inf)]))
    tens = 10.0 ** np.arange(-4, 15)
    assert_repr(np.concatenate([tens, np.nextafter(tens, 0), np.nextafter(tens, np.inf),
                                5 * tens, tens / 3]))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=1, max_size=40))
def test_any_floats(values):
    assert_repr(values)


def reference_node_rows(points: np.ndarray, max_width: int | None) -> bytes:
    """The node rows as the writers printed them before floattext: io._real_texts."""
    texts = io._real_texts(points.ravel(), max_width).reshape(points.shape)
    return "".join(f"{i},{x},{y}\n" for i, (x, y) in enumerate(texts.tolist(), 1)).encode()


@pytest.mark.parametrize("max_width", [None, 20], ids=["csv", "inp"])
def test_node_rows_are_byte_identical_to_the_repr_writer(max_width):
    rng = np.random.default_rng(11)
    tricky = np.array(TRICKY)
    points = np.concatenate([
        rng.uniform(-5, 5, 4000),
        10.0 ** rng.uniform(-320, 308, 2000) * rng.choice([-1.0, 1.0], 2000),
        random_doubles(rng, 2000, -30, 60),
        rng.uniform(-0.1, 0.1, 2000),           # where .inp texts may pass 20 characters
        np.tile(tricky, 3),
    ])
    points = points[: points.size - points.size % 2].reshape(-1, 2)
    out = bytes_io.BytesIO()
    io._write_node_rows(out, points, max_width)
    assert out.getvalue() == reference_node_rows(points, max_width)
    if max_width is None:       # CSV: plain repr
        expected = "".join(f"{i},{x!r},{y!r}\n" for i, (x, y) in
                           enumerate(points.tolist(), 1)).encode()
        assert out.getvalue() == expected
    else:
        assert max(len(f) for line in out.getvalue().split() for f in line.split(b",")) <= 20


def test_csv_set_rows():
    points = np.array([[0, 0], [1, 0], [1, 1], [0, 1.0]])
    mesh = QuadMesh(points, np.array([[0, 1, 2, 3]]), np.zeros(1, dtype=np.int32), "one",
                    boundary_sets={"outer": np.array([[0, 0], [0, 1], [0, 2], [0, 3]])},
                    node_sets={"corner": np.array([2])})
    out = bytes_io.BytesIO()
    io._write_set_rows(out, mesh)
    assert out.getvalue().decode().splitlines() == [
        "outer,node,1", "outer,node,2", "outer,node,3", "outer,node,4",
        "outer,S1,1", "outer,S2,1", "outer,S3,1", "outer,S4,1", "corner,node,3",
        "domain,element,1"]
