"""Writing figures: one atomic PNG writer for every plot, at one resolution policy.

Every figure of fuzzytrack goes through :func:`save_figure`: it is written by
the one atomic writer (:func:`fuzzytrack.reports.output.atomic_write`: a temporary file
beside its destination renamed over it, recorded in the output folder's
manifest), so a PNG either appears complete or not at all, and drawn once at
:func:`resolution` dots per inch.  The quick report lowers the resolution with
:func:`quick_resolution` (rendering and PNG encoding scale with the pixel count).

Text a user chose (a system, variable or term name, a file name, a sweep
title) enters a figure through :func:`plain_text`, so that matplotlib draws it
as written instead of reading ``$...$`` in it as mathtext.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from fuzzytrack.reports.output import atomic_write

#: Resolution of every PNG [dots per inch]: full output, and the quick report's.
DPI = 120
QUICK_DPI = 72

_resolution = DPI


def plain_text(text: str) -> str:
    """``text`` escaped so that matplotlib draws it as written, never as mathtext.

    Every ``$`` becomes ``\\$``, which matplotlib draws as a dollar sign both in
    plain labels and between the ``$...$`` parts of a mathtext label; other
    characters (backslashes included) are drawn as they are outside ``$...$``.

    Parameters
    ----------
    text : str
        A user's text, e.g. the name of a ``.fis`` system, variable or term.

    Returns
    -------
    str
        The label to give matplotlib, alone or inside a longer label.
    """
    return text.replace("$", "\\$")


def resolution() -> int:
    """The resolution figures are written at now [dots per inch]."""
    return _resolution


@contextmanager
def quick_resolution(quick: bool = True) -> Iterator[int]:
    """Write figures at :data:`QUICK_DPI` inside the block (when ``quick``)."""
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
    """
    options = {"bbox_inches": "tight"} if crop else {}
    try:
        return atomic_write(
            path, lambda tmp: fig.savefig(tmp, dpi=_resolution, format="png", **options)
        )
    finally:
        plt.close(fig)
