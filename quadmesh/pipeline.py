"""One pipeline for every entry point: load, mesh, improve, measure, write.

The stages run in one order, whoever asks (``quadmesh build``, ``sweep``,
``plot``, :func:`quadmesh.build`, the examples and the benchmarks)::

    load -> divisions -> topology -> mesh (refine) -> smooth -> layers
         -> elevate -> renumber -> quality -> summary -> write

Smoothing comes before elevation (mid-side nodes are placed on the smoothed
corners, on the circle for curved sides) and renumbering last (it only
renames nodes).  What a later stage needs travels on the mesh: the patch of
each quad, the named sets and the curved boundary sides
(:class:`quadmesh.mesh.CurvedSides`).

The defaults are the case's, exactly as the command line applies them: its
``scheme:`` and ``smooth:`` (an outline case smooths unless told not to).

``Result.seconds`` times every phase that ran, under the keys of
:data:`PHASES`; their sum is the pipeline's wall time.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


from .input.model import Case
from .input.case import load_case
from .errors import QuadmeshError
from .mesh import QuadMesh
from .topology.coarse import Topology

#: The phases of ``Result.seconds``, in the order they run.  A key is present
#: when its phase ran: ``load`` (read and validate the case and the output
#: requests, scale the divisions), ``topology`` (coarse topology and its
#: checks), ``mesh`` (refinement), ``smooth``, ``layers`` (boundary layers,
#: :mod:`quadmesh.layers`), ``elevate`` (second order),
#: ``renumber``, ``quality`` (the quality summary, and the per-element
#: fields when asked for), ``summary`` (area, counts and set sizes),
#: ``write`` (every output file, summed) and ``plot`` (the picture).
PHASES = ("load", "topology", "mesh", "smooth", "layers", "elevate", "renumber",
          "quality", "summary", "write", "plot")

ORDERS = (1, 2)
RENUMBERINGS = ("none", "rcm")


@dataclass(frozen=True, eq=False)
class Result:
    """What :func:`pipeline` made.

    Attributes
    ----------
    mesh : QuadMesh
        The mesh as written: smoothed, elevated and renumbered as asked.
    case : Case
        The case at the divisions used.
    topology : Topology
        Its coarse topology (also ``mesh.coarse``).
    scheme : str
        The refinement scheme used.
    quality : dict or None
        :func:`quadmesh.quality.summary` of the mesh (None when not asked).
    fields : dict of str -> (M,) float64, or None
        The per-element quality metrics, when ``quality_fields``.
    smoothing : SmoothReport or None
        What the smoothing did (None when it did not run).
    bandwidth : dict or None
        ``{"before": int, "after": int}`` when renumbered.
    outputs : list of str
        The files written, in order (three per ``.csv``).
    seconds : dict of str -> float
        Wall seconds per phase (keys of :data:`PHASES`).
    warnings : list of str
        Messages about the input that did not stop the build.
    area : float
        The mesh's area (sum of its quads' areas).
    source : dict or None
        For a converted mesh: ``{"file", "triangles", "quads", "nodes"}`` of
        the input (``quads``: a mixed mesh's quadrilaterals, else 0).
    sets : dict
        Every named set with its size: ``{"boundaries": {name: {"kind",
        "sides", "nodes"}}, "nodes": {name: count}, "regions": {name: quads}}``.
    """

    mesh: QuadMesh
    case: Case
    topology: Topology
    scheme: str
    quality: dict | None = None
    fields: dict | None = None
    smoothing: Any = None
    bandwidth: dict | None = None
    outputs: list = field(default_factory=list)
    seconds: dict = field(default_factory=dict)
    warnings: list = field(default_factory=list)
    area: float = float("nan")
    sets: dict = field(default_factory=dict)
    source: dict | None = None

    def summary(self) -> dict:
        """The JSON-ready summary ``quadmesh build --json`` prints."""
        mesh, topo = self.mesh, self.topology
        out = {
            "name": self.case.name,
            "divisions": self.case.divisions,
            "scheme": self.scheme,
            "patches": topo.n_patches,
            "holes": topo.n_holes,
            "nodes": mesh.n_nodes,
            "quads": mesh.n_quads,
            "nodes_per_element": mesh.nodes_per_element,
            "area": self.area,
            "sets": self.sets,
            "quality": self.quality,
            "smooth": None if self.smoothing is None else self.smoothing.as_dict(),
            "outputs": list(self.outputs),
            "seconds": {k: round(v, 6) for k, v in self.seconds.items()},
        }
        if self.bandwidth is not None:
            out["bandwidth"] = dict(self.bandwidth)
        if self.source is not None:
            out["input"] = dict(self.source)
        return out


class _Clock:
    """Wall seconds per phase; a phase timed twice adds up."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self._last = time.perf_counter()

    def restart(self) -> None:
        self._last = time.perf_counter()

    def lap(self, phase: str) -> None:
        now = time.perf_counter()
        self.seconds[phase] = self.seconds.get(phase, 0.0) + (now - self._last)
        self._last = now


def pipeline(
    case: Case | Topology | str | os.PathLike,
    *,
    divisions: int | None = None,
    scheme: str | None = None,
    smooth: bool | None = None,
    order: int = 1,
    quad9: bool = False,
    renumber: str | None = None,
    quality: bool = True,
    quality_fields: bool = False,
    max_quads: int | None = None,
    size: float | None = None,
    convert: bool = False,
    outputs: Sequence[str | os.PathLike] = (),
    element_type: str = "CPS4",
    msh_version: str = "4.1",
    plot: str | os.PathLike | None = None,
    progress: Callable[[str, int], Callable[[int], Any]] | None = None,
    on_warning: Callable[[str], None] | None = None,
) -> Result:
    """Run every stage on ``case`` and return the mesh and what was measured.

    Parameters
    ----------
    case : Case, Topology, or path of a case file
    divisions : int, optional
        Replace the case's global ``n``; every other count scales by N/n.
    scheme : {"paper", "blocks"}, optional
        Default: the case's ``scheme:``.
    smooth : bool, optional
        True / False override the case's ``smooth:`` (None keeps it).
    order : {1, 2}
        2 gives 8-node quads (``quad9``: 9-node), mid-side nodes of curved
        sides on their circle.
    renumber : {"none", "rcm"}, optional
        Reverse Cuthill-McKee node numbering (the bandwidth goes in the result).
    quality : bool
        Compute the quality summary.
    quality_fields : bool
        Also keep the eight per-element metrics (``Result.fields``) and write
        them as cell data where the format has room.
    max_quads : int, optional
        Refuse, before allocating, a mesh with more quads.
    size : float, optional
        The outline size for a drawing file given as ``case``.
    convert : bool
        ``case`` is a triangle mesh file (anything meshio reads, Triangle's
        .node/.ele) whose triangles are the coarse patches
        (:mod:`quadmesh.convert`); its groups become regions and sets.
    outputs : paths
        Files to write; the format comes from each extension.  All are checked
        before any work.
    element_type, msh_version : str
        As :func:`quadmesh.io.write`.
    plot : path, optional
        Also draw the mesh to this picture (.png, .svg, .pdf).
    progress : callable, optional
        ``progress(label, total_rows)`` returns a callback taking rows written,
        for a progress bar per output.
    on_warning : callable, optional
        Called with each warning as soon as it is known (they are also in
        ``Result.warnings``).

    Raises
    ------
    QuadmeshError
        For bad input or options (exit code 2) and failed writes (1).
    """
    from . import io

    clock = _Clock()
    warnings: list[str] = []
    source = None

    def warn(message: str) -> None:
        warnings.append(message)
        if on_warning is not None:
            on_warning(message)

    order = _checked_order(order, quad9)
    renumber = _checked_renumber(renumber)
    if quality_fields and not quality:
        raise QuadmeshError("quality fields need the quality metrics; drop quality=False "
                            "(--no-quality)")
    nodes_per_element = 4 if order == 1 else 9 if quad9 else 8
    outputs = [str(out) for out in outputs]
    for out in outputs:
        io.check_output(out, element_type=element_type, msh_version=msh_version,
                        nodes_per_element=nodes_per_element)
    if plot is not None:
        from .plot import check_plot_path
        check_plot_path(plot)

    topo = case if isinstance(case, Topology) else None
    if topo is not None:
        case = topo.case
        if divisions is not None:
            case, topo = case.with_divisions(divisions), None
    elif isinstance(case, Case):
        if divisions is not None:
            case = case.with_divisions(divisions)
    elif convert:
        from .input.convert import load_mesh_case
        source = str(case)
        case = load_mesh_case(case, divisions, on_warning=warn)
    else:
        case = load_case(case) if size is None else load_case(case, size=size)
        if divisions is not None:
            case = case.with_divisions(divisions)
    clock.lap("load")

    if topo is None:
        if convert:
            from .topology.convert import mesh_topology
            topo = mesh_topology(case)      # names hanging nodes and inverted triangles
        else:
            from .topology.coarse import coarse_topology
            topo = coarse_topology(case)
        for message in topo.warnings:
            warn(message)
        clock.lap("topology")

    from .refinement.mesher import refine
    scheme = scheme or case.scheme
    mesh = refine(topo, max_quads=max_quads, scheme=scheme)
    clock.lap("mesh")

    from .improve.smooth import requested
    smoothing = None
    options = requested(case.smooth, smooth)
    if options is not None:
        from .improve.multilevel import smooth_mesh
        mesh, smoothing = smooth_mesh(topo, mesh, scheme, options)
        clock.lap("smooth")

    if case.boundary_layers:
        # graded rows grow from the (smoothed) interior's boundary nodes
        from .improve.layers import attach
        mesh = attach(mesh)
        clock.lap("layers")

    if order == 2:
        from .improve.highorder import elevate
        mesh = elevate(mesh, quad9=quad9)
        clock.lap("elevate")

    band = None
    if renumber == "rcm":
        from .improve.renumber import rcm
        mesh, before, after = rcm(mesh)
        band = {"before": before, "after": after}
        clock.lap("renumber")

    summary_q = fields = pending = None
    if quality:
        from .measure import quality as Q
        if quality_fields:
            metrics = Q.metrics(mesh.points, mesh.quads)
            summary_q, fields = Q.summary(metrics), metrics.as_dict()
        elif outputs and mesh.n_quads >= OVERLAP_QUADS and _cores() > 1:
            # the summary only reads the mesh and no output waits for it, so it
            # runs beside the writes (numpy and file writes release the GIL)
            from concurrent.futures import ThreadPoolExecutor
            pool = ThreadPoolExecutor(1, thread_name_prefix="quadmesh-quality")
            pending = pool.submit(Q.summary_of_mesh, mesh)
            pool.shutdown(wait=False)
        else:
            summary_q = Q.summary_of_mesh(mesh)   # refine's exact patches + one fused pass
        clock.lap("quality")

    try:
        written, area, sets = _summarise_and_write(
            mesh, outputs, fields, clock, warn, progress,
            element_type=element_type, msh_version=msh_version)
    except BaseException:
        if pending is not None:                   # a failed write still ends the thread
            from concurrent.futures import wait
            wait([pending])
        raise
    if pending is not None:
        summary_q = pending.result()              # what the writes did not hide
        clock.lap("quality")                      # (the key is already in its place)
    if plot is not None:
        from .plot import plot_mesh
        written.append(str(plot_mesh(mesh, plot)))
        clock.lap("plot")

    return Result(mesh=mesh, case=case, topology=topo, scheme=scheme, quality=summary_q,
                  fields=fields, smoothing=smoothing, bandwidth=band, outputs=written,
                  seconds=clock.seconds, warnings=warnings, area=area, sets=sets,
                  source=None if source is None else
                  {"file": source,
                   "triangles": topo.n_patches - int(topo.is_quad.sum()),
                   "quads": int(topo.is_quad.sum()),
                   "nodes": int(case.point_ids.size)})


#: Meshes of at least this many quads compute the quality summary in a thread
#: beside the writes (where the process may use two cores or more); below it
#: the thread's start costs more than it hides.
OVERLAP_QUADS = 200_000


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:                        # not Linux
        return os.cpu_count() or 1


def _summarise_and_write(mesh, outputs, fields, clock, warn, progress, *,
                         element_type, msh_version) -> tuple[list[str], float, dict]:
    """The summary and the writes: ``(written paths, area, sets)``."""
    from . import io

    area, sets = _summarise(mesh)
    clock.lap("summary")

    written: list[str] = []
    if outputs:
        rows = mesh.n_nodes + mesh.n_quads
        for out in outputs:
            if fields and Path(out).suffix.lower() not in io.CELL_DATA_FORMATS:
                warn(f"{out}: the format has no per-element data; written without "
                     f"the quality fields")
            callback = None if progress is None else progress(f"writing {out}", rows)
            written += [str(p) for p in io.write(out, mesh, element_type=element_type,
                                                 msh_version=msh_version, cell_data=fields,
                                                 progress=callback)]
        clock.lap("write")
    return written, area, sets


def check(case: Case | str | os.PathLike, *, divisions: int | None = None,
          scheme: str | None = None, size: float | None = None,
          on_warning: Callable[[str], None] | None = None) -> dict:
    """Validate ``case`` (load and topology) and give the counts its mesh would
    have, without meshing: what ``quadmesh check --json`` prints."""
    from .refinement.mesher import counts
    from .topology.coarse import coarse_topology

    if not isinstance(case, Case):
        case = load_case(case) if size is None else load_case(case, size=size)
    if divisions is not None:
        case = case.with_divisions(divisions)
    topo = coarse_topology(case)
    for message in topo.warnings:
        if on_warning is not None:
            on_warning(message)
    scheme = scheme or case.scheme
    size_ = counts(topo, scheme)
    from .improve.layers import layer_counts
    layer_nodes, layer_quads = layer_counts(topo)      # also checks their edges
    return {
        "name": case.name,
        "divisions": case.divisions,
        "scheme": scheme,
        "patches": topo.n_patches,
        "edges": int(topo.edges.shape[0]),
        "boundary_loops": topo.n_loops,
        "holes": topo.n_holes,
        "nodes": size_.nodes + layer_nodes,
        "quads": size_.quads + layer_quads,
        "area": _layered_area(topo, scheme) if case.boundary_layers
        else float(topo.patch_areas().sum()),
    }


def _layered_area(topo: Topology, scheme: str) -> float:
    """The area of the mesh with its boundary layers.  Smoothing keeps every
    boundary node on its line or circle, so the unsmoothed mesh has the same
    area; the layers are measured on it (their coarse patches do not hold them)."""
    from .improve.layers import attach
    from .refinement.mesher import refine
    return attach(refine(topo, scheme=scheme)).area


def decompose(case: Case | str | os.PathLike, output: str | os.PathLike, *,
              size: float | None = None,
              on_warning: Callable[[str], None] | None = None) -> dict:
    """Write the explicit case (paper form) of an outline case (or of a drawing
    meshed at ``size``) to ``output`` (atomically); return what
    ``quadmesh decompose --json`` prints."""
    from .input.case import MAX_FILE_BYTES
    from .input.decompose import describe, dump_case
    from .io import atomic_output
    from .topology.coarse import coarse_topology

    file = None if isinstance(case, Case) else str(case)
    if not isinstance(case, Case):
        case = load_case(case, size=size)
    if case.domain is None:
        raise QuadmeshError("has no domain: outline; it is already explicit "
                            "(points and fans/rings)", file=file or case.file)
    text = dump_case(case, header=describe(case))
    if len(text.encode("utf-8")) > MAX_FILE_BYTES and on_warning is not None:
        on_warning(f"the explicit case is {len(text) / 2**20:.0f} MiB, more than the "
                   f"{MAX_FILE_BYTES // 2**20} MiB that 'quadmesh build' reads back; "
                   f"build the outline case itself, or use a larger size")
    with atomic_output(output) as path:
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
    topo = coarse_topology(case)
    return {"name": case.name, "divisions": case.divisions,
            "points": int(case.point_ids.size), "triangles": topo.n_patches,
            "holes": topo.n_holes,
            "curved_edges": int(sum(c.edges.shape[0] for c in case.curves)),
            "boundaries": {b.name: int(b.ids.shape[0]) for b in case.boundaries},
            "output": str(output)}


def build(case: Case | Topology | str | os.PathLike, *, divisions: int | None = None,
          max_quads: int | None = None, scheme: str | None = None,
          smooth: bool | None = None) -> QuadMesh:
    """Mesh a case: the mesh ``quadmesh build`` writes (4-node, default numbering).

    Parameters
    ----------
    case : Case, Topology, or path of a case file
    divisions : int, optional
        Replace the case's global ``n`` (every other count scales with it).
    max_quads : int, optional
        Refuse (CaseError) before allocating when the mesh would be larger.
    scheme : {"paper", "blocks"}, optional
        How each patch is refined (see :data:`quadmesh.SCHEMES`); default the
        case's ``scheme`` (the paper's for explicit cases, blocks for outline input).
    smooth : bool, optional
        Override the case's ``smooth:`` (outline cases smooth by default).

    :func:`pipeline` does the rest (second order, renumbering, quality, files).
    """
    return pipeline(case, divisions=divisions, max_quads=max_quads, scheme=scheme,
                    smooth=smooth, quality=False).mesh


def _checked_order(order, quad9: bool) -> int:
    try:
        value = int(order)
    except (TypeError, ValueError):
        value = None
    if value not in ORDERS or isinstance(order, bool):
        raise QuadmeshError(f"element order must be 1 or 2, got {order!r}")
    if quad9 and value != 2:
        raise QuadmeshError("--quad9 needs --order 2")
    return value


def _checked_renumber(renumber) -> str:
    value = "none" if renumber is None else renumber
    if value not in RENUMBERINGS:
        raise QuadmeshError(f"renumbering must be one of {', '.join(RENUMBERINGS)}, "
                            f"got {renumber!r}")
    return value


def _summarise(mesh: QuadMesh) -> tuple[float, dict]:
    """The mesh's area and every named set with its size (:mod:`quadmesh.summary`)."""
    from .measure.summary import set_sizes
    return mesh.area, set_sizes(mesh)


__all__ = ["PHASES", "Result", "build", "check", "decompose", "pipeline"]
