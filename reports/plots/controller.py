"""Figures of the fuzzy system itself: membership functions and the rule table.

The terms of a variable are coloured in order along its range
(:func:`fuzzytrack.reports.plots.palette.term_colours`), dark to light, not in the
categorical colours that name the controllers.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from fuzzytrack.controller.sugeno import FuzzySystem, SugenoOutput
from fuzzytrack.controller.variable import Variable
from fuzzytrack.reports.plots import palette
from fuzzytrack.reports.plots.figures import plain_text, save_figure


def _plot_variable(ax: plt.Axes, var: Variable, unit: str, role: str) -> None:
    x = np.linspace(var.lo, var.hi, 1201)
    name = plain_text(var.name)
    memberships = [term.membership(x) for term in var.terms]
    order = sorted(range(len(memberships)), key=lambda i: float(np.argmax(memberships[i])))
    colours = dict(zip(order, palette.term_colours(len(order)), strict=True))
    for i, (term, mu) in enumerate(zip(var.terms, memberships, strict=True)):
        (line,) = ax.plot(x, mu, lw=2, color=colours[i])
        top = x[mu >= mu.max() - 1e-9]
        ax.annotate(
            plain_text(term.name),
            (
                float(
                    np.clip(
                        (top[0] + top[-1]) / 2,
                        var.lo + 0.03 * (var.hi - var.lo),
                        var.hi - 0.03 * (var.hi - var.lo),
                    )
                ),
                mu.max() + 0.02,
            ),
            ha="center",
            va="bottom",
            color=line.get_color(),
            fontsize=9,
        )
    ax.set_xlim(var.lo, var.hi)
    ax.set_ylim(0, 1.15)
    ax.set_xlabel(f"{name} [{unit}]" if unit else name)
    ax.set_ylabel("membership")
    ax.set_title(f"{role}: {name}")
    ax.grid(alpha=0.3)


def plot_membership(fis: FuzzySystem, units: dict[str, str], path: Path) -> Path:
    """One panel per variable (inputs then outputs) with all its terms.

    The outputs of a Sugeno system have no membership functions (their terms are
    functions of the inputs), so only its inputs are drawn.

    Parameters
    ----------
    fis : Mamdani or Sugeno
    units : dict
        Unit label per variable name (missing names get no unit).
    path : Path
        PNG to write.
    """
    variables = [("input", v) for v in fis.inputs] + [
        ("output", v) for v in fis.outputs if not isinstance(v, SugenoOutput)
    ]
    fig, axes = plt.subplots(len(variables), 1, figsize=(8, 2.6 * len(variables)))
    for ax, (role, var) in zip(np.atleast_1d(axes), variables, strict=True):
        _plot_variable(ax, var, units.get(var.name, ""), role)
    fig.suptitle(f"Membership functions of '{plain_text(fis.name)}'", fontsize=12)
    fig.tight_layout()
    return save_figure(fig, path)
