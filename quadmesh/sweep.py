"""Refinement sweeps: one case meshed and written at several division counts.

A sweep is a list of levels, each a global division count ``n`` (every other
count scaling with it, see :meth:`Case.with_divisions`).  Every level is
validated before any is meshed, so a bad level fails the sweep before it
writes anything.  Levels may run in parallel processes; results come back in
level order either way.
"""

from __future__ import annotations

import math
import string
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterator, Sequence

from . import io
from .input.model import Case
from .errors import QuadmeshError

#: Placeholders an output pattern may use.
FIELDS = ("name", "divisions", "refine", "level")

#: Columns of the sweep table, in order.
COLUMNS = ("level", "divisions", "refine", "nodes", "quads", "h", "area",
           "sj_min", "sj_p01", "sj_mean", "angle_min", "angle_max",
           "seconds_mesh", "seconds_quality", "seconds_write", "outputs")


@dataclass(frozen=True)
class Level:
    """One level of a sweep: its index, divisions and refinement factor."""

    index: int
    divisions: int
    refine: float


class PatternError(QuadmeshError):
    """An output pattern that cannot name every level's files apart."""


def levels_from(case: Case, divisions: Sequence[int] | None = None,
                refine: Sequence[int] | None = None) -> list[Level]:
    """Levels for ``divisions`` (global n values) or ``refine`` (factors of n)."""
    if (divisions is None) == (refine is None):
        raise QuadmeshError("give either --divisions or --refine (not both)")
    if refine is not None:
        for r in refine:
            if r <= 0:
                raise QuadmeshError(f"--refine factors must be positive, got {r}")
        return [Level(i, case.divisions * r, r) for i, r in enumerate(refine)]
    return [Level(i, n, n / case.divisions) for i, n in enumerate(divisions)]


def output_names(pattern: str, case: Case, level: Level) -> str:
    """Fill ``{name}``, ``{divisions}``, ``{refine}``, ``{level}`` in ``pattern``."""
    refine = int(level.refine) if float(level.refine).is_integer() else level.refine
    return pattern.format(name=case.name, divisions=level.divisions, refine=refine,
                          level=level.index)


def check_patterns(patterns: Sequence[str], case: Case, levels: Sequence[Level]) -> None:
    """Refuse patterns with unknown fields, or that give two levels one file."""
    for pattern in patterns:
        try:
            fields = {f for _, f, _, _ in string.Formatter().parse(pattern) if f is not None}
        except ValueError as exc:
            raise PatternError(f"output pattern {pattern!r}: {exc}") from None
        unknown = fields - set(FIELDS)
        if unknown:
            raise PatternError(f"output pattern {pattern!r} uses {{{sorted(unknown)[0]}}}; "
                               f"known fields: " + ", ".join(f"{{{f}}}" for f in FIELDS))
    seen: dict[str, int] = {}
    for level in levels:
        for pattern in patterns:
            for path in io.output_paths(output_names(pattern, case, level)):
                other = seen.setdefault(str(path), level.index)
                if other != level.index:
                    raise PatternError(
                        f"output pattern {pattern!r} names {path} for levels {other} and "
                        f"{level.index}; put {{divisions}} or {{level}} in it")


def run_level(case: Case, level: Level, patterns: Sequence[str], options: dict) -> dict:
    """Mesh, measure and write one level; return its table row.

    ``options`` are :func:`quadmesh.pipeline.pipeline`'s keywords (``scheme``,
    ``smooth``, ``order``, ``quad9``, ``renumber``, ``max_quads``,
    ``element_type``, ``msh_version``; None or absent: the case's or the
    default), so a level is the mesh ``quadmesh build`` makes at its divisions.
    """
    from .pipeline import pipeline

    outputs = [output_names(pattern, case, level) for pattern in patterns]
    result = pipeline(case, divisions=level.divisions, outputs=outputs,
                      **{k: v for k, v in options.items() if k in PIPELINE_OPTIONS})
    mesh, q, seconds = result.mesh, result.quality, result.seconds
    area = result.area
    return {
        "level": level.index, "divisions": level.divisions, "refine": level.refine,
        "nodes": mesh.n_nodes, "quads": mesh.n_quads,
        "h": math.sqrt(area / mesh.n_quads), "area": area,
        "sj_min": q["scaled_jacobian_min"], "sj_p01": q["scaled_jacobian_p01"],
        "sj_mean": q["scaled_jacobian_mean"], "angle_min": q["min_angle"],
        "angle_max": q["max_angle"],
        **{f"seconds_{column}": sum(seconds.get(k, 0.0) for k in keys)
           for column, keys in SECONDS_COLUMNS.items()},
        "seconds": seconds,
        "outputs": result.outputs,
    }


#: The keywords of :func:`quadmesh.pipeline.pipeline` a sweep passes on.
PIPELINE_OPTIONS = ("scheme", "smooth", "order", "quad9", "renumber", "max_quads",
                    "element_type", "msh_version")

#: Each seconds column of the table sums these phases of ``Result.seconds``.
SECONDS_COLUMNS = {
    "mesh": ("load", "topology", "mesh", "smooth", "elevate", "renumber"),
    "quality": ("quality", "summary"),
    "write": ("write",),
}


def _run_level_job(job):  # module-level so worker processes can unpickle it
    return run_level(*job)


def sweep(case: Case, levels: Sequence[Level], patterns: Sequence[str], *,
          jobs: int = 1, options: dict | None = None,
          on_done: Callable[[dict], None] | None = None) -> list[dict]:
    """Run every level (validated first); return the rows in level order.

    ``on_done(row)`` is called as each level finishes (for progress bars).
    The first failing level's error is raised after the running ones stop.
    """
    options = dict(options or {})
    check_patterns(patterns, case, levels)
    order = int(options.get("order") or 1)
    nodes_per_element = 4 if order == 1 else 9 if options.get("quad9") else 8
    for level in levels:                     # every level is valid before any work
        for pattern in patterns:
            io.check_output(output_names(pattern, case, level),
                            element_type=options.get("element_type", "CPS4"),
                            msh_version=options.get("msh_version", "4.1"),
                            nodes_per_element=nodes_per_element)
        case.with_divisions(level.divisions)
    jobs_list = [(case, level, tuple(patterns), options) for level in levels]
    rows: dict[int, dict] = {}
    for row in _execute(jobs_list, jobs):
        rows[row["level"]] = row
        if on_done is not None:
            on_done(row)
    return [rows[level.index] for level in levels]


def _execute(jobs_list, jobs: int) -> Iterator[dict]:
    if jobs <= 1 or len(jobs_list) <= 1:
        for job in jobs_list:
            yield _run_level_job(job)
        return
    with ProcessPoolExecutor(max_workers=min(jobs, len(jobs_list))) as pool:
        futures = [pool.submit(_run_level_job, job) for job in jobs_list]
        try:
            for future in futures:
                yield future.result()
        finally:
            for future in futures:
                future.cancel()


def table_csv(rows: Sequence[dict]) -> str:
    """The sweep table as CSV text (outputs joined by ';')."""
    lines = [",".join(COLUMNS)]
    for row in rows:
        cells = []
        for col in COLUMNS:
            value = row[col]
            if col == "outputs":
                value = ";".join(value)
            elif isinstance(value, float):
                value = repr(value)
            cells.append(str(value))
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"


def table_text(rows: Sequence[dict]) -> str:
    """A fixed-width table for people."""
    head = (f"{'n':>6} {'nodes':>12} {'quads':>12} {'h':>10} {'SJ min':>7} "
            f"{'SJ mean':>7} {'mesh s':>8} {'quality s':>9} {'write s':>8}")
    lines = [head]
    for r in rows:
        lines.append(f"{r['divisions']:>6} {r['nodes']:>12,} {r['quads']:>12,} "
                     f"{r['h']:>10.4g} {r['sj_min']:>7.3f} {r['sj_mean']:>7.3f} "
                     f"{r['seconds_mesh']:>8.3f} {r['seconds_quality']:>9.3f} "
                     f"{r['seconds_write']:>8.3f}")
    return "\n".join(lines)


def write_table(path: str | Path, rows: Sequence[dict]) -> Path:
    """Write the CSV table atomically."""
    with io.atomic_output(path) as staged:
        Path(staged).write_text(table_csv(rows))
    return Path(path)
