"""Pictures of quad meshes (PNG, SVG, PDF), in the style of the paper's PROGRAM-1.

>>> import quadmesh
>>> from quadmesh.plot import plot_mesh
>>> mesh = quadmesh.build(quadmesh.load_case("cases/unit-square.yaml"))
>>> plot_mesh(mesh, "out/square.png", coarse=True, color="quality")

What is drawn
-------------
* element outlines, and the boundary (edges used by exactly one quad) heavier;
* equal axis scaling, axis labels ``x`` / ``y``, the title
  ``Mesh with X four-noded quadrilateral elements & nodes = Y``;
* optionally (``numbers``) the 1-based node numbers next to the nodes and the
  1-based element numbers ``[k]`` at the element centroids;
* optionally (``coarse=True``) the coarse patch outlines, dashed, with labels;
* optionally (``color``) a fill by source patch or by scaled Jacobian.

Rules for large meshes
----------------------
Everything is drawn with matplotlib's object-oriented API (``Figure`` +
``FigureCanvasAgg``, never pyplot), so plotting works headless and from
threads and leaves no global state behind.

* Geometry is drawn as a few *compound paths* (one ``PathPatch`` per fill
  colour, one for the interior edges, one for the boundary), built with numpy.
  For a 1M-quad mesh this is about 10x faster than a ``PolyCollection`` /
  ``LineCollection`` (which build one Python ``Path`` per element or edge),
  and a single filled path has no anti-aliasing seams between elements.
  Per-element colours are grouped by colormap entry (256 levels for the
  quality, the 20 ``tab20`` colours for patches), so a fill is at most 256
  paths however large the mesh.
* Sub-pixel elements: the *thickness* of an element is ``|area| / longest
  edge`` (its side for a square, its height for a thin element).  An element
  thinner than :data:`MIN_ELEMENT_PX` pixels on the output is too small for
  its outline to be read, so an interior edge is drawn only if at least one of
  the quads that share it is at least that thick.  With ``color="none"`` the
  thin elements are filled light grey instead, so a dense region shows as a
  grey area and the transition to drawn elements stays visible.  The boundary
  is always drawn.
* The edge line width follows the median drawn element size (0.15 to 0.8 pt).
* ``numbers=None`` (auto) labels meshes of at most :data:`AUTO_NUMBERS_MAX`
  elements; ``numbers=True`` is refused above :data:`NUMBERS_MAX` elements
  (each label costs about a millisecond, the picture would be unreadable).
  Coarse patch labels are drawn for at most :data:`PATCH_LABELS_MAX` patches.
* SVG/PDF: with more than :data:`RASTER_QUADS` elements the fills and the
  interior edges are rasterized (at ``dpi``) so the file stays small; the
  boundary (unless it has more than :data:`RASTER_BOUNDARY_EDGES` edges), the
  coarse outlines, the text and the axes stay vector.
* The quality scale has :data:`QUALITY_LEVELS` (64) steps.
* PNG is written as a 256-colour palette image: the flat colours drawn
  (fills, the 64 colour-bar steps, lines, text) exactly, anti-aliased pixels
  to the nearest of colours spread over the rest.  That is about 3x
  smaller than RGBA: the default 720 x 720 picture of a 300-element mesh with
  all its numbers is about 90 kB.
* Output is atomic (:func:`quadmesh.io.atomic_output`): missing folders are
  created and a failed write leaves any existing file untouched.

Errors are :class:`PlotError`, which is both a ``ValueError`` and a
:class:`~quadmesh.errors.QuadmeshError` (exit code 2 in the CLI), raised
before any drawing; a file that cannot be written raises
:class:`~quadmesh.errors.OutputError` (exit code 1).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from matplotlib import colormaps
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize, to_rgb
from matplotlib.figure import Figure
from matplotlib.patches import PathPatch
from matplotlib.path import Path as MplPath
from matplotlib.transforms import offset_copy
from PIL import Image, PngImagePlugin          # Pillow is a matplotlib dependency

from .errors import QuadmeshError
from .mesh import QuadMesh
from .measure.quality import scaled_jacobian

__all__ = ["plot_mesh", "plot_file", "check_plot_path", "PlotError", "FORMATS", "COLORS"]

#: Output formats, by file extension.
FORMATS = {".png": "png", ".svg": "svg", ".pdf": "pdf"}
#: Accepted values of ``color``.
COLORS = ("none", "quality", "patch")

DEFAULT_FIGSIZE = (6.0, 6.0)
DEFAULT_DPI = 120

#: ``numbers=None`` labels nodes and elements up to this many elements.
AUTO_NUMBERS_MAX = 300
#: ``numbers=True`` is refused above this many elements.
NUMBERS_MAX = 10_000
#: Elements thinner than this (pixels on the output) get no outline.
MIN_ELEMENT_PX = 3.0
#: SVG/PDF rasterize the fills and interior edges above this many elements.
RASTER_QUADS = 5_000
#: ... and the boundary above this many boundary edges.
RASTER_BOUNDARY_EDGES = 50_000
#: Colours of the quality scale (steps of 1/64 of the range).
QUALITY_LEVELS = 64
#: Coarse patch labels are drawn up to this many patches.
PATCH_LABELS_MAX = 200

_EDGE_COLOR = "black"
_BOUNDARY_COLOR = "black"
_DENSE_FILL = "0.78"          # grey of elements too small to outline
_COARSE_COLOR = "tab:red"
_NODE_COLOR = "tab:blue"
_ELEMENT_COLOR = "black"
_QUALITY_CMAP = "viridis"
_PATCH_CMAP = "tab20"


class PlotError(QuadmeshError, ValueError):
    """A plotting request that cannot be honoured (bad extension, option, data)."""


# --------------------------------------------------------------------- public


def plot_mesh(
    mesh: QuadMesh,
    path: str | os.PathLike,
    *,
    numbers: bool | None = None,
    color: str = "none",
    coarse: bool = False,
    quality: np.ndarray | None = None,
    title: str | None = None,
    dpi: float = DEFAULT_DPI,
    figsize: tuple[float, float] = DEFAULT_FIGSIZE,
) -> Path:
    """Draw ``mesh`` and write the picture to ``path`` (PNG, SVG or PDF by extension).

    Parameters
    ----------
    mesh : QuadMesh
    path : output file; its extension (``.png``, ``.svg``, ``.pdf``, any case)
        selects the format.  Missing parent directories are created.
    numbers : node numbers and ``[k]`` element numbers (both 1-based).  ``None``
        labels meshes of at most ``AUTO_NUMBERS_MAX`` (300) elements, ``True``
        always (refused above ``NUMBERS_MAX`` elements), ``False`` never.
    color : ``"none"`` (outlines only), ``"patch"`` (fill by source patch,
        qualitative colormap) or ``"quality"`` (fill by scaled Jacobian, with
        a colour bar over ``[0, 1]``, or ``[min, 1]`` if some are negative).
    coarse : overlay the coarse patch outlines (dashed) and their labels
        (``mesh.patch_labels``, or the patch index).
    quality : (M,) per-element values for ``color="quality"`` (ignored for the
        other colours); by default the scaled Jacobian is computed.  Values
        above 1 get the top colour, NaN is grey.
    title : the title; ``None`` gives "Mesh with X four-noded quadrilateral
        elements & nodes = Y", ``""`` none.
    dpi, figsize : picture resolution and size in inches (default 6 x 6 in at
        120 dpi: a 720 x 720 PNG).

    Returns the path written.  Raises :class:`PlotError` (a ``ValueError``)
    for an unknown extension or colour, bad ``quality`` or an impossible
    request, and :class:`~quadmesh.errors.OutputError` if the file cannot be
    written.
    """
    path = Path(path)
    fmt = _format_of(path)
    if color not in COLORS:
        raise PlotError(f"unknown color {color!r}; use one of {', '.join(map(repr, COLORS))}")
    if numbers not in (None, True, False):
        raise PlotError(f"numbers must be None (auto), True or False, not {numbers!r}")
    dpi = float(dpi)
    fig_w, fig_h = (float(v) for v in figsize)
    if not (dpi > 0 and fig_w > 0 and fig_h > 0):
        raise PlotError(f"dpi and figsize must be positive, got dpi={dpi}, figsize={figsize}")

    points = np.asarray(mesh.points, dtype=np.float64)
    quads = np.asarray(mesh.quads)
    if points.ndim != 2 or points.shape[1] < 2 or quads.ndim != 2 or quads.shape[1] != 4:
        raise PlotError(f"points {points.shape} / quads {quads.shape} are not (N, 2) / (M, 4)")
    points = points[:, :2]
    n_quads, n_nodes = int(quads.shape[0]), int(points.shape[0])
    if n_quads == 0:
        raise PlotError("the mesh has no elements to plot")
    if not np.isfinite(points).all():
        raise PlotError("the mesh has non-finite node coordinates")
    if quads.min() < 0 or quads.max() >= n_nodes:
        raise PlotError(f"a quad refers to a node outside 0..{n_nodes - 1}")

    if numbers is None:
        numbers = n_quads <= AUTO_NUMBERS_MAX
    elif numbers and n_quads > NUMBERS_MAX:
        raise PlotError(
            f"numbers=True on {n_quads:,} elements: at most {NUMBERS_MAX:,} "
            "can be labelled (the labels would be unreadable and very slow)")

    values = groups = None
    if color == "patch":
        groups = np.asarray(mesh.patch).reshape(-1).astype(np.int64)
        if groups.shape != (n_quads,):
            raise PlotError(f"mesh.patch has {groups.size} entries; the mesh has "
                            f"{n_quads:,} elements")
    elif color == "quality":
        if quality is None:
            values = scaled_jacobian(points, quads)
        else:
            values = np.asarray(quality, dtype=np.float64).reshape(-1)
            if values.shape != (n_quads,):
                raise PlotError(f"quality has {values.size} values; the mesh has "
                                f"{n_quads:,} elements")

    verts = points[quads]                                     # (M, 4, 2)
    corners = np.asarray(mesh.patch_corners, dtype=np.float64)
    if coarse and corners.size == 0:
        raise PlotError("coarse=True: the mesh has no coarse patches (patch_corners is empty)")

    flat = verts.reshape(-1, 2)
    lo, hi = flat.min(axis=0), flat.max(axis=0)
    if coarse:
        lo = np.minimum(lo, corners.reshape(-1, 2).min(axis=0))
        hi = np.maximum(hi, corners.reshape(-1, 2).max(axis=0))
    span = hi - lo
    extent = float(span.max()) or 1.0
    margin = 0.04 * extent
    lo, hi = lo - margin, hi + margin
    span = hi - lo

    # Points per data unit, from the axes box the layout will give (an estimate:
    # the figure minus room for the title, axis labels and the colour bar).
    ax_w = max(fig_w - 0.9 - (1.1 if color == "quality" else 0.0), 0.5 * fig_w)
    ax_h = max(fig_h - (1.0 if title != "" else 0.7), 0.5 * fig_h)
    pt_per_unit = 72.0 * min(ax_w / span[0] if span[0] > 0 else np.inf,
                             ax_h / span[1] if span[1] > 0 else np.inf)
    px_per_pt = dpi / 72.0

    thickness = _thickness(verts) * pt_per_unit               # (M,) in points
    big = thickness * px_per_pt >= MIN_ELEMENT_PX             # outline readable
    edges, counts, edge_big = _edges(quads, n_nodes, big)
    interior = edges[(counts >= 2) & edge_big]
    boundary = edges[counts == 1]

    h_pt = float(np.median(thickness[big])) if big.any() else float(np.median(thickness))
    lw = float(np.clip(0.04 * h_pt, 0.15, 0.8))
    raster = fmt != "png" and n_quads > RASTER_QUADS

    fig = Figure(figsize=(fig_w, fig_h), dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    ax = fig.add_subplot()
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    if title is None:
        title = (f"Mesh with {n_quads:,} four-noded quadrilateral elements "
                 f"& nodes = {n_nodes:,}")
    if title:
        # Centred on the figure (not the axes, which a colour bar shifts), and
        # small enough to fit: DejaVu Sans averages about 0.58 em per character.
        fs = float(np.clip(0.92 * 72.0 * fig_w / (0.58 * len(title)), 6.0, 10.0))
        fig.suptitle(title, fontsize=fs)

    # Fills.  ``keep``: the flat colours of the picture, exact in a PNG palette.
    keep = [to_rgb(c) for c in ("white", "black", _EDGE_COLOR, _BOUNDARY_COLOR,
                                _DENSE_FILL, _COARSE_COLOR, _NODE_COLOR,
                                _ELEMENT_COLOR, "0.5")]
    if color == "patch":
        cmap = colormaps[_PATCH_CMAP]
        keep += list(cmap(np.arange(cmap.N)))
        _fill_groups(ax, verts, groups % cmap.N, lambda g: cmap(int(g)), raster)
    elif color == "quality":
        finite = np.isfinite(values)
        vmin = min(0.0, float(values[finite].min())) if finite.any() else 0.0
        norm = Normalize(vmin=vmin, vmax=1.0)
        cmap = colormaps[_QUALITY_CMAP].resampled(QUALITY_LEVELS)
        keep += list(cmap(np.arange(cmap.N)))
        # The colormap's own lookup (index = floor(N * normed), clipped), so
        # grouping by index loses nothing; NaN gets its own grey group.
        x = np.clip(norm(np.where(finite, values, vmin)).filled(0.0), 0.0, 1.0)
        groups = np.minimum((x * cmap.N).astype(np.int64), cmap.N - 1)
        groups[~finite] = -1
        _fill_groups(ax, verts, groups,
                     lambda g: "0.5" if g < 0 else cmap(int(g)), raster)
        fig.colorbar(ScalarMappable(norm=norm, cmap=cmap), ax=ax,
                     label="scaled Jacobian", shrink=0.8)
    elif not big.all():
        _fill_groups(ax, verts[~big], np.zeros(int((~big).sum()), np.int64),
                     lambda g: _DENSE_FILL, raster)

    # Outlines.
    if len(interior):
        _add(ax, _segments_patch(points, interior, lw=lw, color=_EDGE_COLOR,
                                 zorder=2, rasterized=raster))
    if len(boundary):
        _add(ax, _segments_patch(points, boundary, lw=max(1.2, 2.0 * lw),
                                 color=_BOUNDARY_COLOR, zorder=3,
                                 rasterized=fmt != "png"
                                 and len(boundary) > RASTER_BOUNDARY_EDGES))

    if coarse:
        _draw_coarse(ax, corners, tuple(mesh.patch_labels))

    if numbers:
        fs = float(np.clip(0.28 * float(np.median(thickness)), 3.5, 8.0))
        _draw_numbers(fig, ax, points, verts, fs)

    return _save(fig, path, fmt, dpi, keep)


def plot_file(path_in: str | os.PathLike, path_out: str | os.PathLike, **kw) -> Path:
    """Plot any quad mesh :func:`quadmesh.io.read` reads (``.vtu``, ``.msh``, ``.inp``, ...).

    ``quad`` cells are used as they are, ``quad8`` / ``quad9`` by their first
    four (corner) nodes; other cells are ignored and the points are cut to
    ``x, y``.  The patch of an element is the ``"patch"`` cell data if every
    quad block has it, else the index of its cell block.  Keyword arguments
    are those of :func:`plot_mesh` (``coarse=True`` is refused: a file has no
    coarse patches).  Returns the path written.
    """
    from .io import MeshReadError, read

    try:
        mesh = read(path_in)
    except MeshReadError as exc:
        raise PlotError(exc.message, file=exc.file, line=exc.line) from None
    return plot_mesh(mesh, path_out, **kw)


# -------------------------------------------------------------------- helpers


def check_plot_path(path: str | os.PathLike) -> Path:
    """Refuse (PlotError) a picture path of an unknown format, before any work."""
    path = Path(path)
    _format_of(path)
    return path


def _format_of(path: Path) -> str:
    fmt = FORMATS.get(path.suffix.lower())
    if fmt is None:
        got = f"extension {path.suffix!r}" if path.suffix else "no extension"
        raise PlotError(f"cannot plot to {str(path)!r}: {got}; use one of "
                        f"{', '.join(FORMATS)}")
    return fmt


def _thickness(verts: np.ndarray) -> np.ndarray:
    """|area| / longest edge of each quad, in data units."""
    d = np.roll(verts, -1, axis=1) - verts
    longest = np.hypot(d[..., 0], d[..., 1]).max(axis=1)
    x, y = verts[..., 0], verts[..., 1]
    area = 0.5 * np.abs((x * np.roll(y, -1, axis=1) - np.roll(x, -1, axis=1) * y).sum(axis=1))
    return np.divide(area, longest, out=np.zeros_like(area), where=longest > 0)


def _edges(quads: np.ndarray, n_nodes: int, big: np.ndarray):
    """Unique undirected edges (E, 2), how many quads use each, and whether any
    of those quads is ``big``."""
    a = quads.reshape(-1).astype(np.int64)
    b = np.roll(quads, -1, axis=1).reshape(-1).astype(np.int64)
    key = np.minimum(a, b) * max(n_nodes, 1) + np.maximum(a, b)
    uniq, inverse, counts = np.unique(key, return_inverse=True, return_counts=True)
    edge_big = np.zeros(len(uniq), dtype=bool)
    np.logical_or.at(edge_big, inverse.reshape(-1), np.repeat(big, 4))
    edges = np.stack([uniq // max(n_nodes, 1), uniq % max(n_nodes, 1)], axis=1)
    return edges, counts, edge_big


_SEGMENT_CODES = np.array([MplPath.MOVETO, MplPath.LINETO], dtype=MplPath.code_type)


def _add(ax, artist) -> None:
    """Add a mesh artist: clipped to the axes and left out of the layout (the
    layout engine would otherwise measure every vertex of it, twice)."""
    artist.set_in_layout(False)
    ax.add_artist(artist)


def _polygons_path(verts: np.ndarray) -> MplPath:
    """One compound path of closed polygons, verts (K, V, 2)."""
    k, v = verts.shape[:2]
    closed = np.concatenate([verts, verts[:, :1]], axis=1).reshape(-1, 2)
    codes = np.full(v + 1, MplPath.LINETO, dtype=MplPath.code_type)
    codes[0], codes[-1] = MplPath.MOVETO, MplPath.CLOSEPOLY
    return MplPath(closed, np.tile(codes, k))


def _fill_groups(ax, verts, groups, color_of, rasterized) -> None:
    """Fill quads, one compound path per group id (same colour)."""
    order = np.argsort(groups, kind="stable")
    ids, starts = np.unique(groups[order], return_index=True)
    bounds = list(starts) + [len(order)]
    for gid, s, e in zip(ids, bounds[:-1], bounds[1:]):
        patch = PathPatch(_polygons_path(verts[order[s:e]]), facecolor=color_of(gid),
                          edgecolor="none", linewidth=0, zorder=1)
        patch.set_rasterized(rasterized)
        _add(ax, patch)


def _segments_patch(points, edges, *, lw, color, zorder, rasterized) -> PathPatch:
    seg = points[edges].reshape(-1, 2)                       # (2E, 2)
    path = MplPath(seg, np.tile(_SEGMENT_CODES, len(edges)))
    patch = PathPatch(path, facecolor="none", edgecolor=color, linewidth=lw,
                      capstyle="round", joinstyle="round", zorder=zorder)
    patch.set_rasterized(rasterized)
    return patch


def _draw_coarse(ax, corners: np.ndarray, labels: tuple[str, ...]) -> None:
    _add(ax, PathPatch(_polygons_path(corners), facecolor="none",
                            edgecolor=_COARSE_COLOR, linewidth=1.6,
                            linestyle=(0, (5, 3)), zorder=4))
    n = len(corners)
    if n > PATCH_LABELS_MAX:
        return
    # Area centroid (a triangle's repeated apex adds a zero-length edge).
    x, y = corners[..., 0], corners[..., 1]
    xn, yn = np.roll(x, -1, axis=1), np.roll(y, -1, axis=1)
    c = x * yn - xn * y
    area = 0.5 * c.sum(axis=1)
    safe = np.abs(area) > 1e-300
    denom = np.where(safe, 6.0 * area, 1.0)
    cx = np.where(safe, ((x + xn) * c).sum(axis=1) / denom, x.mean(axis=1))
    cy = np.where(safe, ((y + yn) * c).sum(axis=1) / denom, y.mean(axis=1))
    names = labels if len(labels) == n else tuple(str(i) for i in range(n))
    fs = 7 if n <= 40 else 5
    for i in range(n):
        ax.text(cx[i], cy[i], names[i], color=_COARSE_COLOR, fontsize=fs,
                ha="center", va="center", zorder=6, clip_on=True, in_layout=False,
                bbox=dict(boxstyle="round,pad=0.15", facecolor="white",
                          edgecolor="none", alpha=0.75))


def _draw_numbers(fig, ax, points, verts, fs: float) -> None:
    offset = offset_copy(ax.transData, fig=fig, x=1.0, y=1.0, units="points")
    for i, (x, y) in enumerate(points):
        ax.text(x, y, str(i + 1), color=_NODE_COLOR, fontsize=fs, ha="left",
                va="bottom", transform=offset, zorder=5, clip_on=True, in_layout=False)
    centroids = verts.mean(axis=1)
    for k, (x, y) in enumerate(centroids):
        ax.text(x, y, f"[{k + 1}]", color=_ELEMENT_COLOR, fontsize=fs, ha="center",
                va="center", zorder=5, clip_on=True, in_layout=False)


def _save(fig: Figure, path: Path, fmt: str, dpi: float, keep: list) -> Path:
    """Render and publish atomically (:func:`quadmesh.io.atomic_output`: missing
    folders created, an existing file replaced only by a complete picture, any
    ``OSError`` an :class:`~quadmesh.errors.OutputError` with exit code 1)."""
    from .io import atomic_output

    if fmt == "png":
        fig.canvas.draw()
        image = _palette_image(np.asarray(fig.canvas.buffer_rgba())[..., :3], keep)
    with atomic_output(path) as staged:
        if fmt == "png":
            info = PngImagePlugin.PngInfo()
            info.add_text("Software", "quadmesh (matplotlib Agg)")
            image.save(staged, format="PNG", optimize=True, dpi=(dpi, dpi), pnginfo=info)
        else:
            # No dates in SVG/PDF, so the same mesh gives the same file.
            metadata = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}[fmt]
            fig.savefig(staged, format=fmt, dpi=dpi, metadata=metadata)
    return path


def _palette_image(rgb: np.ndarray, keep: list) -> Image.Image:
    """A 256-colour palette image of ``rgb`` (H, W, 3) uint8.

    Mesh pictures are mostly a few flat colours plus anti-aliasing, so a
    palette PNG looks the same as RGBA and is about 3x smaller, which keeps
    text-heavy pictures well under the 150 kB the docs allow.  The palette is
    the flat colours the picture is drawn with (``keep``: fills, colour-bar
    steps, lines, text), so they stay exact, then colours spread over the
    rest (Pillow's max-coverage quantizer); every pixel gets the nearest
    palette colour.  A picture of at most 256 colours is stored exactly.
    """
    h, w, _ = rgb.shape
    packed = (rgb[..., 0].astype(np.uint32) << 16) | (rgb[..., 1].astype(np.uint32) << 8) \
        | rgb[..., 2].astype(np.uint32)
    colours, inverse = np.unique(packed.reshape(-1), return_inverse=True)
    if len(colours) <= 256:
        palette, index = colours, inverse
    else:
        fixed = np.array([to_rgb(c) for c in keep], dtype=np.float64)
        fixed = (fixed * 255.0).round().astype(np.uint32)
        fixed = np.unique((fixed[:, 0] << 16) | (fixed[:, 1] << 8) | fixed[:, 2])[:128]
        n_free = 256 - len(fixed)
        spread = Image.fromarray(np.ascontiguousarray(rgb), "RGB").quantize(
            n_free, method=Image.Quantize.MAXCOVERAGE).getpalette()[:3 * n_free]
        spread = np.asarray(spread, dtype=np.uint32).reshape(-1, 3)
        spread = (spread[:, 0] << 16) | (spread[:, 1] << 8) | spread[:, 2]
        palette = np.concatenate([fixed, np.setdiff1d(spread, fixed)])
        pal_rgb = _unpack(palette).astype(np.int32)
        col_rgb = _unpack(colours).astype(np.int32)
        nearest = np.empty(len(colours), dtype=np.int64)
        for s in range(0, len(colours), 4096):                 # (4096, 256) blocks
            d = ((col_rgb[s:s + 4096, None, :] - pal_rgb[None, :, :]) ** 2).sum(axis=2)
            nearest[s:s + 4096] = d.argmin(axis=1)
        index = nearest[inverse]
    image = Image.fromarray(index.reshape(h, w).astype(np.uint8), "P")
    image.putpalette(_unpack(palette).astype(np.uint8).reshape(-1).tolist())
    return image


def _unpack(packed: np.ndarray) -> np.ndarray:
    return np.stack([(packed >> 16) & 255, (packed >> 8) & 255, packed & 255], axis=1)
