"""Every script in examples/ runs (the CalculiX one in test_solvers.py)."""

from __future__ import annotations

import math
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"
RUN_ELSEWHERE = {"calculix_plate_hole.py": "tests/test_solvers.py"}


def run(script: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(EXAMPLES / script), *args], capture_output=True,
                          text=True, timeout=300, cwd=ROOT)


def test_every_example_is_run_by_a_test():
    tested = {"demo.py", "plate_hole_case.py", *RUN_ELSEWHERE}
    assert {p.name for p in EXAMPLES.glob("*.py")} <= tested


def _same_data(a, b, path="") -> None:
    """``a`` equals ``b`` as YAML data, floats to 1e-12 (the generator's
    coordinates come from libm's sin/cos, whose last digit varies by machine)."""
    if isinstance(a, float) or isinstance(b, float):
        assert math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-12), (path, a, b)
    elif isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), path
        for k in a:
            _same_data(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), path
        for i, (x, y) in enumerate(zip(a, b)):
            _same_data(x, y, f"{path}[{i}]")
    else:
        assert a == b, (path, a, b)


def test_plate_hole_case_is_the_bundled_case():
    result = run("plate_hole_case.py")
    assert result.returncode == 0, result.stderr
    bundled = (ROOT / "cases" / "plate-hole-quarter.yaml").read_text()
    _same_data(yaml.safe_load(result.stdout), yaml.safe_load(bundled))
    # the comments and the layout are the generator's too
    def comments(text):
        return [line for line in text.splitlines() if line.lstrip().startswith("#")]
    assert comments(result.stdout) == comments(bundled)
    assert len(result.stdout.splitlines()) == len(bundled.splitlines())


def test_demo(tmp_path):
    pytest.importorskip("quadmesh.plot")
    cases = tmp_path / "cases"
    cases.mkdir()
    for stem in ("unit-square", "plate-hole-quarter"):
        shutil.copy(ROOT / "cases" / f"{stem}.yaml", cases)
    result = run("demo.py", "--out", str(tmp_path / "out"), "--cases", str(cases))
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "out" / "plate-hole-quarter.inp").exists()
