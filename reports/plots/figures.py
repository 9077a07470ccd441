"""Writing figures: one atomic writer for every plot (PNG and its SVG copy), one resolution.

Every figure of fuzzytrack goes through :func:`save_figure`: it is written as
``NAME.png`` and, beside it, ``NAME.svg`` (:func:`svg_file`), each by the one
atomic writer (:func:`fuzzytrack.reports.output.atomic_write`: a temporary file
beside its destination renamed over it, recorded in the output folder's
manifest), so a file either appears complete or not at all.  The PNG is drawn at
:func:`resolution` dots per inch; in the SVG every line and text stays vector
while dense artists (images, colour meshes, 3-D surfaces, collections of more
than :data:`DENSE_PATHS` paths) are rasterized at the same resolution
(:func:`rasterize_dense`), which keeps the file small.  The quick report lowers
the resolution with :func:`quick_resolution` (rendering and PNG encoding scale
with the pixel count).

Text a user chose (a system, variable or term name, a file name, a sweep
title) enters a figure through :func:`plain_text` (defined in
:mod:`fuzzytrack.analysis.figures`, for the analysis layer's figures too), so that
matplotlib draws it as written instead of reading ``$...$`` in it as mathtext.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from fuzzytrack.analysis.figures import plain_text
from fuzzytrack.reports.output import atomic_write
from matplotlib.collections import Collection, QuadMesh
from matplotlib.image import AxesImage
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

__all__ = [
    "DENSE_PATHS",
    "DPI",
    "QUICK_DPI",
    "figure_files",
    "plain_text",
    "quick_resolution",
    "rasterize_dense",
    "resolution",
    "save_figure",
    "svg_file",
]

#: Resolution of every PNG [dots per inch]: full output, and the quick report's.
DPI = 120
QUICK_DPI = 72
#: A collection of more paths than this (a contour fill, boxes, a 3-D surface) is dense.
DENSE_PATHS = 200

_resolution = DPI
#: Whether :func:`save_figure` writes the SVG copy (not inside :func:`quick_resolution`).
_vectors = True


def resolution() -> int:
    """The resolution figures are written at now [dots per inch].

    Returns
    -------
    int
        :data:`DPI`, or :data:`QUICK_DPI` inside :func:`quick_resolution`.
    """
    return _resolution


@contextmanager
def quick_resolution(quick: bool = True) -> Iterator[int]:
    """Write figures at :data:`QUICK_DPI` and without their SVG copies inside the block
    (when ``quick``): a quick report is a fast look, its PNGs are enough.

    Parameters
    ----------
    quick : bool
        Lower the resolution and write PNGs only; False keeps the current settings (the
        block changes nothing).

    Yields
    ------
    int
        The resolution inside the block [dots per inch]; the previous one is restored
        on leaving it.
    """
    global _resolution, _vectors
    previous = _resolution, _vectors
    if quick:
        _resolution, _vectors = QUICK_DPI, False
    try:
        yield _resolution
    finally:
        _resolution, _vectors = previous


def svg_file(png: Path) -> Path:
    """The SVG copy :func:`save_figure` writes beside the PNG ``png``.

    Parameters
    ----------
    png : Path
        A figure's PNG (``NAME.png``).

    Returns
    -------
    Path
        ``NAME.svg`` in the same folder.
    """
    return Path(png).with_suffix(".svg")


def figure_files(pngs: Iterable[Path | str]) -> dict[str, Path]:
    """Every file :func:`save_figure` wrote for the figures ``pngs``, by a short name.

    For a command's document (its ``files``): ``NAME`` for ``NAME.png`` and
    ``NAME_svg`` for its SVG copy (:func:`svg_file`).

    Parameters
    ----------
    pngs : iterable of Path or str
        The figures' PNGs, as :func:`save_figure` returned them.

    Returns
    -------
    dict of str to Path
        In the order given, each PNG followed by its SVG.
    """
    files = {}
    for png in map(Path, pngs):
        files[png.stem] = png
        files[f"{png.stem}_svg"] = svg_file(png)
    return files


def _dense(artist: matplotlib.artist.Artist) -> bool:
    """Whether ``artist`` draws too many shapes to stay vector in an SVG."""
    if isinstance(artist, AxesImage | QuadMesh | Poly3DCollection):
        return True  # a 3-D surface's facets are only projected to paths when drawn
    return isinstance(artist, Collection) and len(artist.get_paths()) > DENSE_PATHS


def rasterize_dense(fig: plt.Figure) -> int:
    """Mark the dense artists of ``fig`` as rasterized (vector formats draw them as images).

    Images, colour meshes (``pcolormesh``, ``imshow``), 3-D surfaces and collections
    of more than :data:`DENSE_PATHS` paths (scatter clouds, box collections) of every
    axes are marked; lines, markers, text and legends stay vector.  A PNG is
    unchanged (it is all raster anyway).

    Parameters
    ----------
    fig : matplotlib.figure.Figure

    Returns
    -------
    int
        How many artists were marked.
    """
    dense = [a for ax in fig.axes for a in ax.get_children() if _dense(a)]
    for artist in dense:
        artist.set_rasterized(True)
    return len(dense)


def save_figure(fig: plt.Figure, path: Path, *, crop: bool = False) -> Path:
    """Write ``fig`` as PNG and its SVG copy (:func:`svg_file`; none inside
    :func:`quick_resolution`) atomically, and close it.

    Both are drawn at :func:`resolution` (the SVG's rasterized dense artists too:
    :func:`rasterize_dense`) and recorded in the output folder's manifest.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : Path
        Destination PNG; the SVG goes beside it.
    crop : bool
        Crop to the drawn artists (``bbox_inches="tight"``), for figures with a
        legend outside the axes.  It costs a layout pass, so figures laid out with
        ``tight_layout`` leave it off.

    Returns
    -------
    Path
        ``path``, as given.
    """
    options = {"bbox_inches": "tight"} if crop else {}
    try:
        rasterize_dense(fig)
        atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=_resolution, format="png", **options))
        if _vectors:
            atomic_write(
                svg_file(path),
                lambda tmp: fig.savefig(tmp, dpi=_resolution, format="svg", **options),
            )
        return path
    finally:
        plt.close(fig)
