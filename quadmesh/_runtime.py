"""Process-wide settings the command line applies (never on library import)."""

from __future__ import annotations

import os
import time


def prefer_small_pages() -> None:
    """Stop numpy asking the kernel for transparent huge pages on big arrays.

    With THP in ``madvise`` mode and ``defrag`` at ``madvise`` (Debian's
    default), every fresh multi-megabyte array numpy marks MADV_HUGEPAGE can
    stall in direct compaction once memory is fragmented: filling a fresh
    160 MB array measured 0.06-0.78 s with the hint and a steady 0.05-0.11 s
    without.  A mesher writes hundreds of MB of fresh arrays, so the CLI turns
    the hint off.  The switch is private numpy API; without it nothing changes.
    """
    try:
        from numpy._core.multiarray import _set_madvise_hugepage
    except ImportError:  # pragma: no cover - older or newer numpy
        try:
            from numpy.core.multiarray import _set_madvise_hugepage
        except ImportError:
            return
    _set_madvise_hugepage(False)


def process_age() -> float | None:
    """Seconds since this process was created (fork and exec, the interpreter's
    start-up and every import included), or None where it cannot be read.

    Linux gives the start in clock ticks since boot (``/proc/self/stat``,
    field 22, usually 10 ms ticks), so the age is good to one tick.
    """
    try:
        with open("/proc/self/stat", "rb") as stat:
            fields = stat.read().rsplit(b")", 1)[1].split()
        started = int(fields[19]) / os.sysconf("SC_CLK_TCK")
        clock = getattr(time, "CLOCK_BOOTTIME", time.CLOCK_MONOTONIC)
        return max(0.0, time.clock_gettime(clock) - started)
    except (OSError, ValueError, IndexError, AttributeError):
        return None
