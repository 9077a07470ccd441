"""The colours of fuzzytrack's figures: one colour per controller, region, tier and scenario.

Every figure written by :mod:`fuzzytrack.reports.plots` takes its colours from here, so
the same thing has the same colour in every figure:

* :data:`CONTROLLER`: the fuzzy controller, the reference law ``Omega = k phi``
  (``proportional``) and Aicardi's law, in comparisons, noise metrics and
  animations; :data:`TARGET`: the target, its path and the safe distance ``d_s``;
* :data:`CERTIFIED_REGION` and :data:`ULTIMATE_BOUND`: the level sets ``W < c*`` and
  ``W <= b*`` of the corrected candidate ``W = phi^2/2 + lambda (d - d_s)^2/2``
  (colour and line style); :data:`PAPER_CONDITION`: the paper's candidate
  ``V = phi^2/2 + lambda d`` and its condition; :data:`FAILING`, :data:`UNDECIDED` and
  :data:`PASSING`: cells where a condition fails (no rule fires, ``dW/dt >= 0``, a
  counterexample), cannot be decided, or holds;
* :data:`TIER`: the tiers of evidence of a region (sampled, optimised, certified),
  from light to dark as the evidence grows;
* :data:`SCENARIO`: the paper's target scenarios;
* :func:`term_colours`: the terms of a fuzzy variable, in order along its range, from
  the sequential map :data:`TERM_COLOURMAP` (not the categorical colours that name
  the controllers).

The figures drawn in the analysis layer (:mod:`fuzzytrack.analysis`) cannot import this
module (the layer rule), so the colours they draw are defined there and named here
(:data:`CONTROLLER` is :data:`fuzzytrack.analysis.simulation.figures.CONTROLLER_COLORS`;
:data:`FAILING`, :data:`UNDECIDED` and :data:`PASSING` are the certificate's status colours
:data:`fuzzytrack.analysis.regions.figures.STATUS_COLOURS`): one definition each.
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

import matplotlib
import numpy as np
from fuzzytrack.analysis.regions.certify import COUNTEREXAMPLE, PROVEN
from fuzzytrack.analysis.regions.certify import UNDECIDED as UNDECIDED_STATUS
from fuzzytrack.analysis.regions.figures import STATUS_COLOURS
from fuzzytrack.analysis.simulation.figures import CONTROLLER_COLORS
from fuzzytrack.analysis.simulation.names import SCENARIOS

__all__ = [
    "CERTIFIED_REGION",
    "CONTROLLER",
    "FAILING",
    "NEUTRAL",
    "PAPER_CONDITION",
    "PASSING",
    "SCENARIO",
    "TARGET",
    "TERM_COLOURMAP",
    "TIER",
    "ULTIMATE_BOUND",
    "UNDECIDED",
    "controller_colour",
    "term_colours",
]

#: Colour of each controller of :data:`fuzzytrack.analysis.simulation.names.CONTROLLERS`.
CONTROLLER: Mapping[str, str] = MappingProxyType(CONTROLLER_COLORS)
#: The target: its position, its path and its safe-distance circle ``d = d_s``.
TARGET = "crimson"
#: The region ``W < c*`` (colour, line style), the tier's region of attraction.
CERTIFIED_REGION = ("k", "-")
#: The ultimate bound ``W <= b*`` (colour, line style).
ULTIMATE_BOUND = ("k", "--")
#: The paper's candidate ``V`` and its gain condition (proof of Theorem 1).
PAPER_CONDITION = "tab:purple"
#: Cells where a condition fails (no rule fires, ``dW/dt >= 0``, a counterexample).
FAILING = STATUS_COLOURS[COUNTEREXAMPLE]
#: Cells where the evidence cannot decide.
UNDECIDED = STATUS_COLOURS[UNDECIDED_STATUS]
#: Cells where the condition holds (``dW/dt < 0`` with a margin, proven boxes).
PASSING = STATUS_COLOURS[PROVEN]
#: Each tier of a region's evidence, light (a grid) to dark (a proof).
TIER: Mapping[str, str] = MappingProxyType(
    {"sampled": "#bdbdbd", "optimised": "#737373", "certified": "#252525"}
)
#: Each target scenario of :data:`fuzzytrack.analysis.simulation.names.SCENARIOS`.
SCENARIO: Mapping[str, str] = MappingProxyType(
    dict(zip(SCENARIOS, ("tab:cyan", "tab:olive", "tab:pink", "tab:brown"), strict=True))
)
#: The terms of a fuzzy variable, dark (low end of its range) to light (high end).
TERM_COLOURMAP = "viridis"
#: The part of :data:`TERM_COLOURMAP` used (its lightest yellow is hard to see on white).
TERM_RANGE = (0.0, 0.85)
#: A robot whose controller is not named (a run, not a controller, is shown).
NEUTRAL = "0.25"


def controller_colour(name: str | None) -> str:
    """The colour of the controller ``name`` (a neutral dark grey for any other name).

    Parameters
    ----------
    name : str or None
        One of :data:`fuzzytrack.analysis.simulation.names.CONTROLLERS`, or None.

    Returns
    -------
    str
        A matplotlib colour.
    """
    return CONTROLLER.get(name, NEUTRAL) if name is not None else NEUTRAL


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
