"""The ``quadmesh`` command line: parses options, calls the library, reports.

Exit codes: 0 success; 2 bad input or usage (one ``Error:`` line on stderr);
1 an I/O failure or an internal error; 130 interrupted.  Only ``--json`` puts
anything on stdout.
"""

from __future__ import annotations

import functools
import json
import sys
from pathlib import Path

import click

from ._version import __version__
from click import UsageError

from .input.model import SCHEMES
from .input.case import load_case
from .errors import QuadmeshError
from ._runtime import prefer_small_pages, process_age

DEFAULT_MAX_QUADS = 200_000_000

#: True when this process is the ``quadmesh`` command (:func:`run`), not a host
#: calling :func:`main` (a test's CliRunner): only then is the process's age its
#: start-up.
_AS_COMMAND = False


def _report_errors(func):
    """Turn user errors into one ``Error:`` line and their exit code."""

    @functools.wraps(func)
    def wrapper(*args, **kwargs):
        try:
            return func(*args, **kwargs)
        except QuadmeshError as exc:
            click.echo(f"Error: {exc}", err=True)
            sys.exit(exc.exit_code)
        except KeyboardInterrupt:
            # Each output is published whole or not at all; earlier -o files
            # of the same run may be complete.
            click.echo("Error: interrupted; no partial file was written", err=True)
            sys.exit(130)

    return wrapper


def _warn(messages) -> None:
    for message in messages:
        click.echo(f"Warning: {message}", err=True)


divisions_option = click.option(
    "--divisions", "-n", type=int, default=None, metavar="N",
    help="Replace the case's global divisions n (even); every other count "
         "(per-entry divisions, layers) scales by N/n, keeping the geometry.")
json_option = click.option("--json", "as_json", is_flag=True,
                           help="Print one JSON object on stdout.")
size_option = click.option(
    "--size", type=float, default=None, metavar="H",
    help="Element edge length for a drawing given as CASE (.dxf, .svg).")
scheme_option = click.option(
    "--scheme", type=click.Choice(SCHEMES), default=None,
    help="Refinement of each coarse patch: the paper's six-node-triangle split, or "
         "structured blocks (3 grids per triangle; far fewer irregular nodes, "
         "higher quality).  [default: the case's 'scheme:', else paper; blocks "
         "for outline input]", show_default=False)


def order_options(func):
    """--order, --quad9 and --renumber (build and sweep)."""
    func = click.option(
        "--renumber", type=click.Choice(["none", "rcm"]), default="none",
        help="Renumber the nodes: rcm = reverse Cuthill-McKee, for a narrow "
             "band (the bandwidth before and after is reported). none keeps "
             "the documented numbering.")(func)
    func = click.option(
        "--quad9", is_flag=True,
        help="With --order 2: 9-node quads (a centre node too). Not for .inp: "
             "Abaqus and CalculiX have no 9-node plane element.")(func)
    return click.option(
        "--order", type=click.Choice(["1", "2"]), default="1",
        help="Element order: 1 for 4-node quads, 2 for 8-node quads (mid-side "
             "nodes shared by neighbours, on the circle for curved sides; .inp "
             "types CPS4 -> CPS8 etc.).")(func)


def quality_options(func):
    """--quality-fields and --no-quality (build and convert)."""
    func = click.option(
        "--no-quality", is_flag=True,
        help="Skip the quality summary (for very large meshes: the metrics "
             "of 10M quads take about 4 s and 640 MB).")(func)
    return click.option(
        "--quality-fields", is_flag=True,
        help="Add the per-element quality metrics (scaled_jacobian, "
             "min_angle, ...) as cell data to .vtu .vtk .msh outputs.")(func)


def write_options(func):
    """--element-type, --msh-version, --max-quads, --plot and the order options
    (build and convert)."""
    func = order_options(func)
    func = click.option("--plot", "plot_path", type=click.Path(dir_okay=False),
                        default=None, metavar="FILE",
                        help="Also draw the mesh to FILE (.png, .svg or .pdf).")(func)
    func = click.option("--max-quads", type=int, default=DEFAULT_MAX_QUADS,
                        help="Refuse to build a mesh with more quads than this.")(func)
    func = click.option("--msh-version", type=click.Choice(["4.1", "2.2"]), default="4.1",
                        help="Gmsh file format version for .msh.")(func)
    return click.option("--element-type", default="CPS4",
                        help="Abaqus/CalculiX element type for .inp (CPS4, CPE4, "
                             "CAX4, ...).")(func)


@click.group(context_settings={"help_option_names": ["-h", "--help"],
                               "show_default": True})
@click.version_option(__version__, prog_name="quadmesh")
def main() -> None:
    """All-quadrilateral meshes of planar regions from coarse triangles and
    trapeziums (Rathod et al.'s six-node-triangle split).

    \b
    Examples:
      quadmesh check cases/square-hole-ring4.yaml
      quadmesh build cases/square-hole-ring4.yaml -o out/mesh.inp -o out/mesh.vtu
      quadmesh build cases/annulus-16.yaml --divisions 32 -o m.msh --json
      quadmesh decompose cases/outline-quarter-plate.yaml -o coarse.yaml
      quadmesh build cases/bench-annulus.yaml -n 16 --scheme blocks --smooth -o a.vtu
      quadmesh quality other.msh --histogram
    """
    prefer_small_pages()


@main.command()
@click.argument("case_file", metavar="CASE")  # load_case reports a bad path
@click.option("--output", "-o", "outputs", multiple=True, metavar="OUT",
              help="Write the mesh; the format comes from the extension "
                   "(.vtu .vtk .msh .inp .csv). Repeat for several files.")
@divisions_option
@write_options
@scheme_option
@click.option("--smooth/--no-smooth", default=None,
              help="Move the nodes around the worst quads to improve them, never "
                   "lowering the minimum scaled Jacobian.  [default: the case's "
                   "'smooth:' setting, else off; on for outline input]", show_default=False)
@size_option
@quality_options
@json_option
@_report_errors
def build(case_file, outputs, divisions, element_type, msh_version, max_quads,
          plot_path, order, quad9, renumber, scheme, smooth, size, quality_fields,
          no_quality, as_json) -> None:
    """Mesh CASE and write it to each OUT.

    Without -o nothing is written and the summary is printed.  Every format
    carries the named sets: boundary loops (outer, hole-1, ...), crack faces
    (crack-1-a, crack-1-b, ...), the case's boundaries and nodes, and regions.
    The summary includes the mesh quality (Verdict scaled Jacobian, angles,
    aspect ratio).

    \b
    Examples:
      quadmesh build cases/unit-square.yaml -o out/square.vtu
      quadmesh build cases/annulus-16.yaml -n 16 -o a.inp --element-type CPE4
      quadmesh build cases/plate-hole-quarter.yaml --order 2 -o plate.inp
      quadmesh build cases/moin.yaml --order 2 --quad9 -o m.msh --renumber rcm
      quadmesh build cases/bench-annulus.yaml -n 16 --scheme blocks --smooth \\
          -o a.vtu --quality-fields
      for n in 4 8 16; do quadmesh build c.yaml -n $n -o m$n.inp --json; done
    """
    _build_and_report(case_file, as_json, quality_fields=quality_fields,
                      no_quality=no_quality, divisions=divisions, scheme=scheme,
                      smooth=smooth, order=order, quad9=quad9, renumber=renumber,
                      max_quads=max_quads, size=size, outputs=outputs,
                      element_type=element_type, msh_version=msh_version, plot=plot_path)


def _build_and_report(source, as_json: bool, *, quality_fields: bool, no_quality: bool,
                      order: str, **options) -> None:
    """Run the pipeline for ``build`` and ``convert``; print the summary."""
    from .pipeline import pipeline

    if quality_fields and no_quality:
        raise QuadmeshError("--quality-fields needs the metrics; drop --no-quality")
    startup = process_age() if _AS_COMMAND else None
    result = pipeline(source, order=int(order), quality=not no_quality,
                      quality_fields=quality_fields, progress=_progress_bar,
                      on_warning=lambda message: _warn([message]), **options)
    summary = result.summary()
    if startup is not None:     # what the user waited for before the pipeline ran
        summary["seconds"] = {"startup": round(startup, 6), **summary["seconds"]}
    band = result.bandwidth
    if band is not None:
        click.echo(f"renumbered the nodes by reverse Cuthill-McKee: bandwidth "
                   f"{band['before']:,} -> {band['after']:,}", err=True)
    if as_json:
        click.echo(json.dumps(summary))
    else:
        click.echo(_human_summary(summary), err=True)


def _progress_bar(label: str, rows: int):
    """A progress bar on stderr for a write of ``rows`` rows (only on a terminal
    and for big writes); returns its update callback."""
    if not (sys.stderr.isatty() and rows >= PROGRESS_ROWS):
        return None
    bar = click.progressbar(length=rows, label=label, file=sys.stderr)
    bar.__enter__()
    done = [0]

    def update(count: int) -> None:
        bar.update(count)
        done[0] += count
        if done[0] >= rows:
            bar.__exit__(None, None, None)

    return update


@main.command()
@click.argument("mesh_file", metavar="MESH")  # io.read reports a bad path
@click.option("--histogram", is_flag=True,
              help="Also print a text histogram of the scaled Jacobian.")
@click.option("--bins", type=click.IntRange(1, 200), default=10,
              help="Histogram bins.")
@json_option
@_report_errors
def quality(mesh_file, histogram, bins, as_json) -> None:
    """Report the quality of the quads in MESH (any quad mesh meshio reads,
    or an Abaqus/CalculiX .inp).

    Verdict metrics: minimum / 1st percentile / mean scaled Jacobian, the
    angle range, the largest aspect ratio and the counts of poor (scaled
    Jacobian < 0.2) and invalid (<= 0) quads.  Eight- and nine-node quads are
    measured by their corners; other cells are skipped with a warning.

    \b
    Examples:
      quadmesh quality out/mesh.vtu
      quadmesh quality gmsh-mesh.msh --histogram
      quadmesh quality deck.inp --json | jq .quality.scaled_jacobian_min
    """
    from . import io
    from .measure import quality as Q

    notes: list[str] = []
    mesh = io.read(mesh_file, notes)
    _warn(notes)
    metrics = Q.metrics(mesh.points, mesh.quads)
    report = {"file": str(mesh_file), "nodes": mesh.n_nodes, "quads": mesh.n_quads,
              "quality": Q.summary(metrics)}
    text = None
    if histogram:
        text = Q.histogram_text(metrics.scaled_jacobian, bins=bins)
        counts_, edges = Q.histogram(metrics.scaled_jacobian, bins=bins)
        report["histogram"] = {"edges": edges.tolist(), "counts": counts_.tolist()}
    if as_json:
        click.echo(json.dumps(report))
        return
    click.echo(f"{mesh_file}: {mesh.n_nodes:,} nodes, {mesh.n_quads:,} quads", err=True)
    click.echo(Q.format_summary(report["quality"]), err=True)
    if text:
        click.echo(text, err=True)


@main.command()
@click.argument("case_file", metavar="CASE")  # load_case reports a bad path
@divisions_option
@scheme_option
@size_option
@json_option
@_report_errors
def check(case_file, divisions, scheme, size, as_json) -> None:
    """Validate CASE and print the counts its mesh would have.

    \b
    Example:
      quadmesh check cases/annulus-16.yaml --divisions 64
    """
    from .pipeline import check as check_case

    summary = check_case(case_file, divisions=divisions, scheme=scheme, size=size,
                         on_warning=lambda message: _warn([message]))
    if as_json:
        click.echo(json.dumps(summary))
    else:
        click.echo(
            f"{summary['name']}: valid; n={summary['divisions']}, "
            f"{summary['patches']} patches, {summary['edges']} coarse edges, "
            f"{summary['holes']} hole{'s' if summary['holes'] != 1 else ''}; the mesh "
            f"would have {summary['nodes']:,} nodes and {summary['quads']:,} quads "
            f"(area {summary['area']:.12g})", err=True)


@main.command()
@click.argument("case_file", metavar="CASE", type=click.Path(dir_okay=False))
@click.option("--output", "-o", "output", required=True, metavar="OUT",
              help="Write the explicit case (YAML) here.")
@size_option
@json_option
@_report_errors
def decompose(case_file, output, size, as_json) -> None:
    """Write the coarse decomposition of an outline CASE as an explicit case.

    OUT lists the coarse triangles in the paper's n1/n2/n3 form, with the
    boundary edges on circles under curves: and the named outline segments
    under boundaries:.  Edit it and build it like any case: it gives the
    same mesh as CASE.

    \b
    Examples:
      quadmesh decompose cases/outline-quarter-plate.yaml -o coarse.yaml
      quadmesh build coarse.yaml -o mesh.vtu
    """
    from .pipeline import decompose as decompose_case

    summary = decompose_case(case_file, output, size=size,
                             on_warning=lambda message: _warn([message]))
    if as_json:
        click.echo(json.dumps(summary))
    else:
        click.echo(f"{summary['name']}: {summary['triangles']:,} coarse triangles, "
                   f"{summary['points']:,} points, {summary['holes']} holes, "
                   f"{summary['curved_edges']} curved boundary edges -> {output}",
                   err=True)


def _human_summary(s: dict) -> str:
    from .measure.quality import format_summary

    kind = {4: "quads", 8: "8-node quads", 9: "9-node quads"}[s["nodes_per_element"]]
    scheme = "" if s["scheme"] == "paper" else f", scheme {s['scheme']}"
    lines = [f"{s['name']}: n={s['divisions']}{scheme}, {s['nodes']:,} nodes, "
             f"{s['quads']:,} {kind}, area {s['area']:.12g} "
             f"({s['seconds']['mesh']:.3f} s)"]
    sets = s["sets"]
    lines.append("  boundary sets: " + ", ".join(
        f"{n} ({v['sides']} sides)" for n, v in sets["boundaries"].items()))
    if sets["nodes"]:
        lines.append("  node groups: " + ", ".join(
            f"{n} ({v} node{'s' if v != 1 else ''})" for n, v in sets["nodes"].items()))
    lines.append("  regions: " + ", ".join(f"{n} ({v} quads)"
                                           for n, v in sets["regions"].items()))
    if s["smooth"]:
        sm = s["smooth"]
        (a, b), (c, d) = sm["scaled_jacobian_min"], sm["scaled_jacobian_mean"]
        levels = (f" on levels n = {', '.join(map(str, sm['levels']))}"
                  if len(sm["levels"]) > 1 else f" in {sm['sweeps']} sweeps")
        lines.append(f"  smoothed {sm['moved_nodes']:,} nodes{levels} "
                     f"({sm['seconds']:.3f} s): scaled Jacobian min {a:.4f} -> {b:.4f}, "
                     f"mean {c:.4f} -> {d:.4f}")
    if s["quality"]:
        lines += ["  " + line for line in format_summary(s["quality"]).splitlines()]
    for out in s["outputs"]:
        size = Path(out).stat().st_size
        lines.append(f"  wrote {out} ({size / 1e6:.2f} MB)")
    if not s["outputs"]:
        lines.append("  nothing written (give -o FILE to write the mesh)")
    return "\n".join(lines)


@main.command()
@click.argument("source", metavar="CASE_OR_MESH", type=click.Path(dir_okay=False))
@click.option("--output", "-o", "output", required=True, metavar="FILE",
              type=click.Path(dir_okay=False), help="The picture: .png, .svg or .pdf.")
@divisions_option
@click.option("--numbers/--no-numbers", default=None,
              help="Node and element numbers (default: on up to 300 elements).")
@click.option("--color", type=click.Choice(["none", "quality", "patch"]), default="none",
              help="Fill elements by scaled Jacobian or by source patch.")
@click.option("--coarse", is_flag=True, help="Overlay the coarse patches and their labels.")
@size_option
@_report_errors
def plot(source, output, divisions, numbers, color, coarse, size) -> None:
    """Draw a case's mesh, or any quad mesh file meshio reads, to a picture.

    \b
    Examples:
      quadmesh plot cases/annulus-16.yaml -o annulus.png --coarse
      quadmesh plot cases/square-duct.yaml -n 8 -o duct.svg --color quality
      quadmesh plot out/mesh.vtu -o mesh.pdf
    """
    from .plot import check_plot_path, plot_file, plot_mesh

    check_plot_path(output)
    options = {"numbers": numbers, "color": color, "coarse": coarse}
    from .input.drawings import DRAWING_SUFFIXES

    if Path(source).suffix.lower() in (".yaml", ".yml") + DRAWING_SUFFIXES:
        from .pipeline import pipeline
        result = pipeline(source, divisions=divisions, quality=False,   # build's mesh
                          size=size, on_warning=lambda message: _warn([message]))
        path = plot_mesh(result.mesh, output, **options)
    else:
        if divisions is not None or coarse or size is not None:
            raise UsageError("--divisions, --coarse and --size need a case file or a "
                             "drawing, not a mesh file")
        path = plot_file(source, output, **options)
    click.echo(f"wrote {path}", err=True)


def _int_list(ctx, param, value):
    if value is None:
        return None
    try:
        items = [int(v) for v in value.split(",") if v.strip()]
    except ValueError:
        raise click.BadParameter(f"expected integers separated by commas, got {value!r}")
    if not items:
        raise click.BadParameter("give at least one value")
    return items


@main.command()
@click.argument("case_file", metavar="CASE")  # load_case reports a bad path
@click.option("--divisions", "-n", "divisions", callback=_int_list, metavar="N,N,...",
              help="Global division counts of the levels, e.g. 4,8,16,32.")
@click.option("--refine", "-r", "refine", callback=_int_list, metavar="R,R,...",
              help="Refinement factors: every division count of the case times R.")
@click.option("--output", "-o", "patterns", multiple=True, metavar="PATTERN",
              help="Output pattern per level with {name} {divisions} {refine} {level}, "
                   "e.g. 'out/{name}-n{divisions}.vtu'. Repeat for several formats.")
@click.option("--table", "table_path", type=click.Path(dir_okay=False), default=None,
              metavar="FILE", help="Write the level table as CSV.")
@click.option("--jobs", "-j", type=click.IntRange(min=1), default=1,
              help="Levels meshed in parallel processes.")
@click.option("--element-type", default="CPS4", help="Element type for .inp outputs.")
@click.option("--msh-version", type=click.Choice(["4.1", "2.2"]), default="4.1",
              help="Gmsh file format version for .msh.")
@click.option("--max-quads", type=int, default=DEFAULT_MAX_QUADS,
              help="Refuse any level with more quads than this.")
@order_options
@scheme_option
@size_option
@click.option("--smooth/--no-smooth", default=None,
              help="Smooth every level as 'build' does.  [default: the case's "
                   "'smooth:' setting, else off; on for outline input]", show_default=False)
@click.option("--quiet", "-q", is_flag=True, help="No progress bar and no table on stderr.")
@json_option
@_report_errors
def sweep(case_file, divisions, refine, patterns, table_path, jobs, element_type,
          msh_version, max_quads, order, quad9, renumber, scheme, size, smooth, quiet,
          as_json) -> None:
    """Mesh CASE at several refinements and write every level.

    Prints a table (nodes, quads, h = sqrt(area/quads), quality, seconds per
    phase) on stderr; --json prints it as JSON on stdout, --table as CSV.

    \b
    Examples:
      quadmesh sweep cases/annulus-16.yaml -n 4,8,16,32 -o 'out/{name}-n{divisions}.vtu'
      quadmesh sweep cases/graded-disc.yaml --refine 1,2,4 -o 'g{refine}.inp' --table g.csv
      quadmesh sweep cases/outline-quarter-plate.yaml -r 1,2,4 --order 2 -o 'p{refine}.inp'
    """
    from . import sweep as sweeps

    case = load_case(case_file, size=size)
    levels = sweeps.levels_from(case, divisions, refine)
    options = {"element_type": element_type, "msh_version": msh_version,
               "max_quads": max_quads, "scheme": scheme, "smooth": smooth,
               "order": int(order), "quad9": quad9, "renumber": renumber}
    show_bar = not quiet and sys.stderr.isatty()
    with click.progressbar(length=len(levels), label=f"{case.name}: meshing",
                           file=sys.stderr if show_bar else _NullFile()) as bar:
        rows = sweeps.sweep(case, levels, patterns, jobs=jobs, options=options,
                            on_done=lambda row: bar.update(1))
    if table_path is not None:
        sweeps.write_table(table_path, rows)
    if as_json:
        click.echo(json.dumps({"name": case.name, "levels": rows}))
    elif not quiet:
        click.echo(sweeps.table_text(rows), err=True)


#: Outputs of at least this many node + element rows show a progress bar
#: (on a terminal): a few seconds of writing.
PROGRESS_ROWS = 2_000_000


class _NullFile:
    """A sink for a progress bar that must not show."""

    def write(self, text) -> int:
        return len(text)

    def flush(self) -> None:
        pass

    def isatty(self) -> bool:
        return False


@main.command()
@click.argument("mesh_file", metavar="MESH")  # the reader reports a bad path
@click.option("--output", "-o", "outputs", multiple=True, metavar="OUT",
              help="Write the quad mesh; the format comes from the extension "
                   "(.vtu .vtk .msh .inp .csv). Repeat for several files.")
@click.option("--divisions", "-n", type=int, default=None, metavar="N",
              help="Divisions of every triangle edge (even): 3 (N/2)^2 quads per "
                   "triangle, N^2 per input quad.  [default: 2, three quads per "
                   "triangle]")
@write_options
@click.option("--scheme", type=click.Choice(SCHEMES), default="paper",
              help="Refinement of each triangle: the paper's six-node-triangle split, "
                   "or structured blocks (3 grids per triangle).")
@click.option("--smooth/--no-smooth", default=False,
              help="Move the nodes around the worst quads to improve them, never "
                   "lowering the minimum scaled Jacobian.")
@quality_options
@json_option
@_report_errors
def convert(mesh_file, outputs, divisions, element_type, msh_version, max_quads,
            plot_path, order, quad9, renumber, scheme, smooth, quality_fields,
            no_quality, as_json) -> None:
    """Convert the triangle mesh MESH to an all-quad mesh and write it to each OUT.

    MESH is any triangle mesh meshio reads (Gmsh .msh 2.2 and 4.1, .vtu,
    .vtk, .obj, .ply, .off, ...) or Triangle's .node/.ele pair.  Every
    triangle is a coarse patch of the paper's split: 3 quads at the default
    --divisions 2, 12 at 4; shared edges stay shared.  A mixed mesh's quads
    become N x N grids (4 quads at --divisions 2), conforming with the
    triangles' quads.  Gmsh physical groups
    and cell sets carry over: triangle groups as regions, line groups as
    boundary sets, point groups as node groups (names lower-cased, other
    characters '-', 'group-' before a name not starting with a letter).

    \b
    Examples:
      quadmesh convert part.msh -o part-quads.msh
      quadmesh convert part.msh -n 4 -o part.inp --element-type CPE4
      quadmesh convert part.vtu --scheme blocks --smooth -o part.vtu --json
      quadmesh convert box.1.ele -o box.vtu
    """
    _build_and_report(mesh_file, as_json, quality_fields=quality_fields,
                      no_quality=no_quality, convert=True, divisions=divisions,
                      scheme=scheme, smooth=smooth, order=order, quad9=quad9,
                      renumber=renumber, max_quads=max_quads, outputs=outputs,
                      element_type=element_type, msh_version=msh_version, plot=plot_path)


def run() -> None:
    """The ``quadmesh`` executable (and ``python -m quadmesh``): :func:`main` as
    the process's own command, so ``--json`` seconds begin with its start-up."""
    global _AS_COMMAND
    _AS_COMMAND = True
    main(prog_name="quadmesh")
