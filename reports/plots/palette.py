"""The colours of fuzzytrack's figures (:mod:`fuzzytrack.analysis.palette`) and the terms' map.

Every colour is defined once, in :mod:`fuzzytrack.analysis.palette` (the lowest layer
that draws, so that the analysis layer's figures use the same colours); this module
names them for the report layer's figures and adds :func:`term_colours`, the terms of
a fuzzy variable in order along its range from the sequential map
:data:`TERM_COLOURMAP` (not the categorical colours that name the controllers).
"""

from __future__ import annotations

import matplotlib
import numpy as np
from fuzzytrack.analysis.palette import (
    CERTIFIED_REGION,
    CONTROLLER,
    FAILING,
    LIMIT,
    MEASURED,
    NEUTRAL,
    NEUTRAL_LIGHT,
    NOT_REFINED,
    PAPER_CONDITION,
    PASSING,
    SCENARIO,
    TARGET,
    TERM_COLOURMAP,
    TERM_RANGE,
    TIER,
    ULTIMATE_BOUND,
    UNDECIDED,
    UNDEFINED,
    controller_colour,
    run_colours,
    shades,
)

__all__ = [
    "CERTIFIED_REGION",
    "CONTROLLER",
    "FAILING",
    "LIMIT",
    "MEASURED",
    "NEUTRAL",
    "NEUTRAL_LIGHT",
    "NOT_REFINED",
    "PAPER_CONDITION",
    "PASSING",
    "SCENARIO",
    "TARGET",
    "TERM_COLOURMAP",
    "TERM_RANGE",
    "TIER",
    "ULTIMATE_BOUND",
    "UNDECIDED",
    "UNDEFINED",
    "controller_colour",
    "run_colours",
    "shades",
    "term_colours",
]


def term_colours(n: int) -> list[tuple[float, float, float, float]]:
    """``n`` colours of :data:`TERM_COLOURMAP`, for the terms of a variable in order.

    Parameters
    ----------
    n : int
        How many terms, >= 0.

    Returns
    -------
    list of RGBA tuple
        Evenly spaced over :data:`TERM_RANGE` (one term: its start), dark to light.
    """
    cmap = matplotlib.colormaps[TERM_COLOURMAP]
    return [tuple(cmap(x)) for x in np.linspace(*TERM_RANGE, n)]
