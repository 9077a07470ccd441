"""The colours of fuzzytrack's figures: one colour per controller, region, tier and scenario.

Every figure, drawn in the analysis layer (``fuzzytrack.analysis.*.figures``) or in the
report layer (:mod:`fuzzytrack.reports.plots`, which re-exports this module as
:mod:`fuzzytrack.reports.plots.palette`), takes its colours from here, so the same thing
has the same colour in every figure.  Colours are matplotlib colour strings; this module
imports nothing of the package (it is below every subpackage that draws), numpy or
matplotlib, so the keys of :data:`CONTROLLER` and :data:`SCENARIO` are the names of
:mod:`fuzzytrack.analysis.simulation.names` written out (a test compares them).

* :data:`CONTROLLER`: the fuzzy controller, the reference law ``Omega = k phi``
  (``proportional``) and Aicardi's law, in comparisons, noise metrics and
  animations; several runs of one controller are :func:`run_colours` (shades of its
  colour, or neutral greys for a run of no named controller), never another
  controller's colour; :data:`TARGET`: the target, its path and the safe distance ``d_s``;
* :data:`CERTIFIED_REGION` and :data:`ULTIMATE_BOUND`: the level sets ``W < c*`` and
  ``W <= b*`` of the corrected candidate ``W = phi^2/2 + lambda (d - d_s)^2/2``
  (colour and line style); :data:`PAPER_CONDITION`: the paper's candidate
  ``V = phi^2/2 + lambda d`` and its condition; :data:`FAILING`, :data:`UNDECIDED` and
  :data:`PASSING`: cells where a condition fails (no rule fires, ``dW/dt >= 0``, a
  counterexample, ``k`` below its bound), cannot be decided, or holds;
  :data:`NOT_REFINED`: cells not examined;
* :data:`TIER`: the tiers of evidence of a region (sampled, optimised, certified),
  from light to dark as the evidence grows;
* :data:`SCENARIO`: the paper's target scenarios;
* :data:`TERM_COLOURMAP`: the terms of a fuzzy variable, in order along its range (not
  the categorical colours that name the controllers);
* :data:`NEUTRAL`, :data:`NEUTRAL_LIGHT`, :data:`LIMIT`, :data:`MEASURED`,
  :data:`UNDEFINED`: greys for what is none of these (a quantity's curve, a bound such
  as ``nu_R``, a noisy measurement, nodes where a value is undefined).
"""

from __future__ import annotations

from collections.abc import Mapping
from types import MappingProxyType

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
]

#: Colour of each controller of :data:`fuzzytrack.analysis.simulation.names.CONTROLLERS`
#: (``#rrggbb``, so that :func:`shades` can lighten and darken it).
CONTROLLER: Mapping[str, str] = MappingProxyType(
    {"fuzzy": "#1f77b4", "proportional": "#ff7f0e", "aicardi": "#2ca02c"}
)
#: The target: its position, its path and its safe-distance circle ``d = d_s``.
TARGET = "crimson"
#: The region ``W < c*`` (colour, line style), the tier's region of attraction.
CERTIFIED_REGION = ("k", "-")
#: The ultimate bound ``W <= b*`` (colour, line style).
ULTIMATE_BOUND = ("k", "--")
#: The paper's candidate ``V`` and its gain condition (proof of Theorem 1).
PAPER_CONDITION = "tab:purple"
#: Cells where a condition fails (no rule fires, ``dW/dt >= 0``, a counterexample).
FAILING = "#e41a1c"
#: Cells where the evidence cannot decide.
UNDECIDED = "#ffbf00"
#: Cells where the condition holds (``dW/dt < 0`` with a margin, proven boxes).
PASSING = "#4daf4a"
#: Cells not examined (a certificate's boxes outside the levels' window).
NOT_REFINED = "#bdbdbd"
#: Each tier of a region's evidence, light (a grid) to dark (a proof).
TIER: Mapping[str, str] = MappingProxyType(
    {"sampled": "#bdbdbd", "optimised": "#737373", "certified": "#252525"}
)
#: Each target scenario of :data:`fuzzytrack.analysis.simulation.names.SCENARIOS`.
SCENARIO: Mapping[str, str] = MappingProxyType(
    {"stationary": "tab:cyan", "circle": "tab:olive", "sudden": "tab:pink", "spiral": "tab:brown"}
)
#: The terms of a fuzzy variable, dark (low end of its range) to light (high end).
TERM_COLOURMAP = "viridis"
#: The part of :data:`TERM_COLOURMAP` used (its lightest yellow is hard to see on white).
TERM_RANGE = (0.0, 0.85)
#: A robot whose controller is not named, or a quantity's first curve (dark grey).
NEUTRAL = "#404040"
#: A quantity's second curve, a further run, the rest of a batch (mid grey).
NEUTRAL_LIGHT = "#999999"
#: A bound drawn as a line, such as the robot's top speed ``nu_R`` or a reference value.
LIMIT = "#4d4d4d"
#: A noise-contaminated measurement (drawn under the true value).
MEASURED = "#a6a6a6"
#: Nodes where a value is undefined or infinite.
UNDEFINED = "#999999"
#: How far :func:`shades` goes towards black (first shade) and white (last shade).
SHADE_RANGE = (-0.45, 0.6)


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


def _mix(colour: str, t: float) -> str:
    """``colour`` (``#rrggbb``) moved a fraction ``|t|`` towards black (t < 0) or white."""
    rgb = [int(colour[i : i + 2], 16) for i in (1, 3, 5)]
    end = 255 if t > 0 else 0
    return "#" + "".join(f"{round(c + abs(t) * (end - c)):02x}" for c in rgb)


def shades(colour: str, n: int) -> list[str]:
    """``n`` shades of ``colour``, dark to light, all of its hue.

    Parameters
    ----------
    colour : str
        A colour ``#rrggbb``.
    n : int
        How many shades, >= 0.

    Returns
    -------
    list of str
        ``#rrggbb`` colours mixed with black (the first, by ``-SHADE_RANGE[0]``) to white
        (the last, by ``SHADE_RANGE[1]``), evenly spaced; for ``n = 1`` the colour.
    """
    if len(colour) != 7 or colour[0] != "#":
        raise ValueError(f"colour: {colour!r} is not #rrggbb")
    if n == 1:
        return [colour]
    lo, hi = SHADE_RANGE
    return [_mix(colour, lo + (hi - lo) * i / (n - 1)) for i in range(n)]


def run_colours(controller: str | None, n: int) -> list[str]:
    """Colours of ``n`` runs of one controller: shades of its colour, or neutral greys.

    Parameters
    ----------
    controller : str or None
        The controller of every run (:data:`CONTROLLER`); None or another name (a
        user's system that is not compared) gives shades of :data:`NEUTRAL`.
    n : int
        How many runs are drawn, >= 0.

    Returns
    -------
    list of str
        :func:`shades` of :func:`controller_colour`, first run darkest.
    """
    return shades(controller_colour(controller), n)
