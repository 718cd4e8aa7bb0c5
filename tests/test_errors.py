"""Bad input: the catalogue in ``bad_cases/``, run through the CLI.

Every ``bad_cases/*.yaml`` is one kind of bad input; its first line says what
the one error line must be::

    # expect: line=7 key=rings[0].N3[0] message="apex" message="one namespace"

``line=-`` when the error has no line, no ``key=`` when it names no key,
``args="..."`` for extra command-line options.  Each case must give exit code 2 and exactly the
line ``Error: FILE:LINE: KEY: ...`` on stderr (nothing on stdout, no
traceback), write no output and leave an existing output byte-identical.

``bad_cases/accepted/*.yaml`` are inputs that look suspicious but are valid:
``exit=0`` with the expected ``warning=`` lines (or none).
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from quadmesh.input.case import MAX_FILE_BYTES
from quadmesh.cli import main

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
BAD = sorted((HERE / "bad_cases").glob("*.yaml"))
ACCEPTED = sorted((HERE / "bad_cases" / "accepted").glob("*.yaml"))
OLD = b"*HEADING\nthe previous good mesh, which must survive\n"


def expectation(path: Path) -> dict:
    """The ``# expect:`` line of a catalogue file as {field: value or [values]}."""
    first = path.read_bytes().split(b"\n", 1)[0].decode("ascii")
    assert first.startswith("# expect:"), f"{path.name}: first line must be '# expect: ...'"
    fields: dict = {"message": [], "warning": []}
    for item in shlex.split(first[len("# expect:"):]):
        name, _, value = item.partition("=")
        if name in ("message", "warning"):
            fields[name].append(value)
        else:
            fields[name] = value
    return fields


def run(*args: str):
    return CliRunner().invoke(main, list(args), catch_exceptions=False)


def test_catalogue_covers_at_least_forty_kinds():
    assert len(BAD) >= 40
    assert len({p.stem for p in BAD}) == len(BAD)


@pytest.mark.parametrize("path", BAD, ids=[p.stem for p in BAD])
def test_bad_case(path, tmp_path):
    want = expectation(path)
    case = tmp_path / path.name           # FILE in the message is the path given
    case.write_bytes(path.read_bytes())
    out = tmp_path / "out"
    out.mkdir()
    old = out / "old.inp"
    old.write_bytes(OLD)
    extra = shlex.split(want.get("args", ""))

    for command in (["build", str(case), *extra, "-o", str(out / "new.vtu"), "-o", str(old),
                     "-o", str(out / "new.csv")], ["check", str(case), *extra]):
        result = run(*command)
        assert result.exit_code == 2, (command[0], result.output)
        assert result.stdout == ""
        assert "Traceback" not in result.stderr
        assert result.stderr.count("\n") == 1, result.stderr
        message = result.stderr.rstrip("\n")
        line = want.get("line")
        where = f"{case}" if line == "-" else f"{case}:{line}"
        prefix = f"Error: {where}: " + (f"{want['key']}: " if "key" in want else "")
        assert message.startswith(prefix), message
        if "key" not in want:  # no key named: the text right after the location
            assert not re.match(r"[\w.\[\]']+: ", message[len(prefix):]), message
        for fragment in want["message"]:
            assert fragment in message, message
    assert old.read_bytes() == OLD
    assert sorted(p.name for p in out.iterdir()) == ["old.inp"]


@pytest.mark.parametrize("path", ACCEPTED, ids=[p.stem for p in ACCEPTED])
def test_accepted_case(path, tmp_path):
    want = expectation(path)
    assert want["exit"] == "0"
    out = tmp_path / "mesh.inp"
    result = run("build", str(path), "-o", str(out))
    assert result.exit_code == 0, result.output
    warnings = [line for line in result.stderr.splitlines() if line.startswith("Warning: ")]
    # ({file}: a located warning names the case file as given)
    assert [w[len("Warning: "):] for w in warnings] == \
        [w.replace("{file}", str(path)) for w in want["warning"]]
    assert out.stat().st_size > 0


def test_hundred_megabyte_file_is_refused_before_parsing(tmp_path):
    """Through a real process: refused from the size alone, in well under a second
    of work (parsing 100 MB of YAML would take minutes and gigabytes)."""
    case = tmp_path / "huge.yaml"
    with open(case, "wb") as f:
        f.write(b"divisions: 4\npoints:\n")
        row = b"".join(b"  %d: [0.5, 0.25]\n" % i for i in range(1, 10_001))
        while f.tell() < 100 * 2**20:
            f.write(row)
    assert case.stat().st_size > 100 * 2**20 > MAX_FILE_BYTES
    out = tmp_path / "mesh.vtu"
    proc = subprocess.run([sys.executable, "-m", "quadmesh", "build", str(case), "-o", str(out)],
                          capture_output=True, text=True, timeout=60,
                          env={**os.environ, "PYTHONPATH": str(REPO)})
    assert proc.returncode == 2
    assert proc.stdout == ""
    assert proc.stderr == f"Error: {case}: file is larger than 32 MiB; cases that big are " \
        "built through the library (quadmesh.Case)\n"
    assert not out.exists()


def test_missing_file():
    result = CliRunner().invoke(main, ["check", "/nonexistent/case.yaml"])
    assert result.exit_code == 2
    assert result.stderr == "Error: /nonexistent/case.yaml: no such file\n"


def test_case_that_is_a_folder(tmp_path):
    result = CliRunner().invoke(main, ["check", str(tmp_path)])
    assert result.exit_code == 2
    assert result.stderr == f"Error: {tmp_path}: is a directory, not a case file\n"


def test_odd_divisions_option(tmp_path):
    case = tmp_path / "square.yaml"
    case.write_text("divisions: 4\npoints: {1: [0, 0], 2: [1, 0], 3: [1, 1], 4: [0, 1], "
                    "5: [0.5, 0.5]}\nfans: [{center: 5, loop: [1, 2, 3, 4]}]\n")
    result = run("check", str(case), "--divisions", "5")
    assert result.exit_code == 2
    assert result.stderr == "Error: --divisions must be even (each six-node " \
        "triangle spans two divisions), got 5\n"


def test_loading_keeps_no_yaml_nodes_alive():
    """A long-running library user loads many cases: nothing of the parse stays."""
    import gc

    import yaml

    from quadmesh import load_case

    def alive() -> int:
        gc.collect()
        return sum(isinstance(o, yaml.Node) for o in gc.get_objects())

    load_case(REPO / "cases" / "graded-disc.yaml")
    before = alive()
    for _ in range(5):
        load_case(REPO / "cases" / "graded-disc.yaml")
    assert alive() == before
