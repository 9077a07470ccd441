"""Writing figures: one atomic PNG writer for every plot, at one resolution policy.

Every figure of fuzzytrack goes through :func:`save_figure`: it is written by
the one atomic writer (:func:`fuzzytrack.reports.output.atomic_write`: a temporary file
beside its destination renamed over it, recorded in the output folder's
manifest), so a PNG either appears complete or not at all, and drawn once at
:func:`resolution` dots per inch.  The quick report lowers the resolution with
:func:`quick_resolution` (rendering and PNG encoding scale with the pixel count).

Text a user chose (a system, variable or term name, a file name, a sweep
title) enters a figure through :func:`plain_text` (defined in
:mod:`fuzzytrack.analysis.figures`, for the analysis layer's figures too), so that
matplotlib draws it as written instead of reading ``$...$`` in it as mathtext.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from fuzzytrack.analysis.figures import plain_text
from fuzzytrack.reports.output import atomic_write

__all__ = ["DPI", "QUICK_DPI", "plain_text", "quick_resolution", "resolution", "save_figure"]

#: Resolution of every PNG [dots per inch]: full output, and the quick report's.
DPI = 120
QUICK_DPI = 72

_resolution = DPI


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
    """Write figures at :data:`QUICK_DPI` inside the block (when ``quick``).

    Parameters
    ----------
    quick : bool
        Lower the resolution; False keeps the current one (the block changes nothing).

    Yields
    ------
    int
        The resolution inside the block [dots per inch]; the previous one is restored
        on leaving it.
    """
    global _resolution
    previous = _resolution
    _resolution = QUICK_DPI if quick else previous
    try:
        yield _resolution
    finally:
        _resolution = previous


def save_figure(fig: plt.Figure, path: Path, *, crop: bool = False) -> Path:
    """Write ``fig`` as PNG atomically at :func:`resolution` and close it.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    path : Path
        Destination PNG.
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
        return atomic_write(
            path, lambda tmp: fig.savefig(tmp, dpi=_resolution, format="png", **options)
        )
    finally:
        plt.close(fig)
