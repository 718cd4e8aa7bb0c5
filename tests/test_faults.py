"""Faults around the CLI's output: no output is ever lost or left half-written.

Missing folders are created; a read-only folder and a full disk (real tmpfs
mounts, skipped where mounting is not permitted; ``/proc/self`` is read-only
even for root) give exit 1 and one line; SIGKILL and SIGINT sent to a real
``quadmesh build`` process while it writes leave the previous file
byte-identical and nothing else in the folder.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import meshio
import pytest
from click.testing import CliRunner

from quadmesh import io
from quadmesh.cli import main

from test_writers import folder_listing, staged_size

REPO = Path(__file__).resolve().parents[1]
SQUARE = REPO / "cases" / "unit-square.yaml"       # 12 (n/2)^2 quads at -n n
OLD = b"the previous good mesh\n"


def invoke(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


def one_error_line(result) -> str:
    assert result.stdout == ""
    assert result.stderr.count("\n") == 1 and result.stderr.startswith("Error: "), \
        result.stderr
    assert "Traceback" not in result.stderr
    return result.stderr.rstrip("\n")


@pytest.fixture(params=["O_TMPFILE", "named temporary"])
def staging(request, monkeypatch):
    """Both ways io stages a file: an unnamed inode, or a hidden named file."""
    if request.param == "O_TMPFILE":
        if not io._tmpfile_supported():
            pytest.skip("needs O_TMPFILE and /proc")
    else:
        monkeypatch.setattr(io, "_tmpfile_supported", lambda: False)
    return request.param


@contextlib.contextmanager
def tmpfs(folder: Path, size: str):
    """A tmpfs of ``size`` mounted at ``folder`` for the block (root only)."""
    folder.mkdir()
    if shutil.which("mount") is None:
        pytest.skip("no mount command")
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size},mode=0755", "tmpfs",
                           str(folder)], capture_output=True, text=True)
    if done.returncode:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip()}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", str(folder)], check=True)


def test_missing_output_folders_are_created(tmp_path):
    target = tmp_path / "a" / "b" / "c" / "mesh.vtu"
    result = invoke("build", SQUARE, "-o", target)
    assert result.exit_code == 0, result.output
    assert meshio.read(target).cells_dict["quad"].shape == (48, 4)


def test_proc_is_not_writable_even_for_root(tmp_path):
    result = invoke("build", SQUARE, "-o", "/proc/self/mesh.inp")
    assert result.exit_code == 1
    assert one_error_line(result).startswith("Error: cannot write /proc/self/mesh.inp: ")


def test_read_only_mount_keeps_the_old_file(tmp_path, staging):
    with tmpfs(tmp_path / "ro", "64k") as folder:
        (folder / "mesh.inp").write_bytes(OLD)
        subprocess.run(["mount", "-o", "remount,ro", str(folder)], check=True)
        for name in ("mesh.inp", "new.vtu"):
            result = invoke("build", SQUARE, "-o", folder / name)
            assert result.exit_code == 1
            assert one_error_line(result) == \
                f"Error: cannot write {folder / name}: Read-only file system"
        assert (folder / "mesh.inp").read_bytes() == OLD
        assert folder_listing(folder) == ["mesh.inp"]


@pytest.mark.parametrize("name", ["mesh.vtu", "mesh.inp", "mesh.csv"])
def test_full_disk_keeps_the_old_file_and_frees_the_space(tmp_path, staging, name):
    with tmpfs(tmp_path / "small", "200k") as folder:
        targets = io.output_paths(folder / name)
        for target in targets:
            target.write_bytes(OLD)
        free = os.statvfs(folder).f_bfree
        result = invoke("build", SQUARE, "-n", 64, "-o", folder / name)  # ~0.5-1 MB
        assert result.exit_code == 1
        message = one_error_line(result)
        assert message.startswith(f"Error: cannot write {targets[0]}: ")
        assert "No space left on device" in message or "disk full" in message
        for target in targets:
            assert target.read_bytes() == OLD
        assert folder_listing(folder) == sorted(t.name for t in targets)
        assert os.statvfs(folder).f_bfree == free   # no hidden inode holds the space


def test_max_quads_guard_keeps_the_old_file(tmp_path):
    target = tmp_path / "mesh.inp"
    target.write_bytes(OLD)
    result = invoke("build", SQUARE, "-n", 8, "--max-quads", 191, "-o", target)
    assert result.exit_code == 2
    message = one_error_line(result)
    assert "192 quads, more than --max-quads 191" in message
    assert target.read_bytes() == OLD and folder_listing(tmp_path) == ["mesh.inp"]
    result = invoke("build", SQUARE, "-n", 8, "--max-quads", 192, "-o", target)
    assert result.exit_code == 0
    assert target.read_bytes() != OLD


def start_build(*args) -> subprocess.Popen:
    """A real ``python -m quadmesh build`` process (its own pid to signal)."""
    return subprocess.Popen([sys.executable, "-m", "quadmesh", "build", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "PYTHONPATH": str(REPO)},
                            preexec_fn=_default_sigint)


def _default_sigint() -> None:
    # A test run started in the background by a non-interactive shell inherits
    # SIGINT ignored, and Python then keeps ignoring it: give the child the
    # terminal's default, as a user pressing Ctrl-C has.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def wait_until(child: subprocess.Popen, ready) -> None:
    """Return once ``ready()`` holds, while ``child`` still runs."""
    deadline = time.monotonic() + 120
    while not ready():
        assert child.poll() is None, "quadmesh finished before the signal: " + \
            child.communicate()[1]
        assert time.monotonic() < deadline, "quadmesh never got there"
        time.sleep(0.002)


@pytest.mark.skipif(not io._tmpfile_supported(), reason="needs O_TMPFILE and /proc")
def test_sigkill_mid_write_through_the_cli(tmp_path):
    """-n 600: 1.08M quads, a ~60 MB .inp; killed once 1 MB is staged."""
    target = tmp_path / "mesh.inp"
    target.write_bytes(OLD)
    with start_build(SQUARE, "-n", 600, "-o", target) as child:
        try:
            wait_until(child, lambda: staged_size(child.pid, tmp_path) >= 1_000_000)
        finally:
            child.send_signal(signal.SIGKILL)
        child.communicate(timeout=60)
    assert child.returncode == -signal.SIGKILL
    assert target.read_bytes() == OLD
    assert folder_listing(tmp_path) == ["mesh.inp"]


@pytest.mark.skipif(not io._tmpfile_supported(), reason="needs O_TMPFILE and /proc")
def test_sigint_mid_write_exits_130_without_a_partial_file(tmp_path):
    """Ctrl-C while the second output is written: the first is complete, the
    second keeps its old content, exit 130 and one line."""
    first, second = tmp_path / "first.inp", tmp_path / "second.inp"
    second.write_bytes(OLD)
    with start_build(SQUARE, "-n", 400, "-o", first, "-o", second) as child:
        try:
            wait_until(child, lambda: first.exists()
                       and staged_size(child.pid, tmp_path) >= 1_000_000)
        finally:
            child.send_signal(signal.SIGINT)
        out, err = child.communicate(timeout=60)
    assert child.returncode == 130, err
    assert out == ""
    assert err == "Error: interrupted; no partial file was written\n"
    assert second.read_bytes() == OLD
    deck = first.read_bytes()                # complete: header, last element, to the end
    assert b"480000 CPS4 elements" in deck[:200] and b"\n480000," in deck
    assert deck.endswith(b"\n")
    assert folder_listing(tmp_path) == ["first.inp", "second.inp"]
