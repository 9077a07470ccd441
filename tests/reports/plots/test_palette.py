"""fuzzytrack.reports.plots.palette: the same controller, target and region have the same colour
in every figure (read from the matplotlib artists, not from pixels)."""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.analysis.regions import figures as region_figures
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.levels import Domain, Levels
from fuzzytrack.analysis.simulation.names import CONTROLLERS, SCENARIOS
from fuzzytrack.analysis.simulation.pipeline import simulate
from fuzzytrack.controller.config import default_config
from fuzzytrack.reports.plots import controller as controller_plots
from fuzzytrack.reports.plots import palette
from fuzzytrack.reports.plots import simulation as plots
from fuzzytrack.reports.plots import surface as surface_plots
from fuzzytrack.reports.stability.sections import simulation as section
from matplotlib.colors import to_hex
from region_toys import zero_controller

#: Noise amplitudes of the noise figures (fraction of the true d and |phi|).
LEVELS = (0.0, 0.3)


@pytest.fixture(scope="module")
def runs():
    """Every scenario with every controller, from two starts, briefly."""
    config = default_config()
    return {
        name: simulate(
            config, name, controllers="all", starts=2, duration=6.0, lookup=True, progress=False
        )
        for name in SCENARIOS
    }


@pytest.fixture
def drawn(monkeypatch):
    """Figures handed to the writer, by file name (kept open instead of written)."""
    figures = {}

    def keep(fig, path, *, crop=False):
        figures[Path(path).name] = fig
        return Path(path)

    for module in (plots, surface_plots, section, controller_plots):
        monkeypatch.setattr(module, "save_figure", keep)
    return figures


def _line_colours(fig) -> dict[str, set[str]]:
    """The colours of the lines of ``fig`` by their legend label."""
    colours = defaultdict(set)
    for ax in fig.axes:
        for line in ax.get_lines():
            colours[line.get_label()].add(to_hex(line.get_color()))
    return colours


def test_each_controller_has_its_colour_in_every_scenario_and_in_the_noise_figures(
    runs, drawn, tmp_path
):
    for name, result in runs.items():
        plots.plot_compare(result.trajectories, result.scenario.labels, name, tmp_path / name)
    noisy = {
        level: simulate(
            default_config(), "spiral", controllers="all", starts=2, duration=6.0,
            noise=level, lookup=True, progress=False,
        )
        for level in LEVELS
    }  # fmt: skip
    aggregates = {c: {f"{lv:g}": noisy[lv].aggregates[c] for lv in LEVELS} for c in CONTROLLERS}
    section.plots_noise_metrics(aggregates, LEVELS, tmp_path / "noise_metrics.png")
    assert set(drawn) == {*SCENARIOS, "noise_metrics.png"}
    seen = defaultdict(set)
    for fig in drawn.values():
        colours = _line_colours(fig)
        assert set(CONTROLLERS) <= set(colours), "every controller is drawn in every figure"
        for controller in CONTROLLERS:
            seen[controller] |= colours[controller]
    expected = {c: {to_hex(palette.CONTROLLER[c])} for c in CONTROLLERS}
    assert dict(seen) == expected
    assert len({to_hex(palette.CONTROLLER[c]) for c in CONTROLLERS}) == len(CONTROLLERS)


def test_the_safe_distance_has_the_targets_colour_in_every_scenario(runs, drawn, tmp_path):
    for name, result in runs.items():
        plots.plot_compare(result.trajectories, result.scenario.labels, name, tmp_path / name)
    for fig in drawn.values():
        assert _line_colours(fig)["d_s"] == {to_hex(palette.TARGET)}
    assert to_hex(palette.TARGET) not in {to_hex(c) for c in palette.CONTROLLER.values()}


def test_the_required_gains_have_the_colours_of_their_conditions(drawn, tmp_path):
    d = np.linspace(0.5, 6.0, 50)
    surface_plots.plot_required_gain(
        d,
        {"k_min": d, "k_max": 2 * d},
        {"paper": 1 / d, "corrected": 2 / d},
        tmp_path / "r.png",
        "r",
        2.0,
        colours={"paper": palette.PAPER_CONDITION, "corrected": palette.CERTIFIED_REGION[0]},
    )
    colours = _line_colours(drawn["r.png"])
    fuzzy = {to_hex(palette.CONTROLLER["fuzzy"])}
    assert colours["k_min"] == colours["k_max"] == fuzzy
    assert colours["paper"] == {to_hex(palette.PAPER_CONDITION)}
    assert colours["corrected"] == {to_hex(palette.CERTIFIED_REGION[0])}


def test_failing_undecided_and_passing_cells_have_their_colours(drawn, tmp_path):
    d, phi = np.linspace(0.5, 6.0, 30), np.linspace(-3.0, 3.0, 40)
    vdot = np.outer(d - 2.0, np.ones_like(phi))
    surface_plots.plot_vdot_sign(d, phi, vdot, np.full_like(vdot, 0.4), tmp_path / "v", "v", 2.0)
    legend = drawn["v"].axes[0].get_legend()
    colours = [to_hex(h.get_facecolor()) for h in legend.legend_handles]
    assert colours == [to_hex(c) for c in (palette.PASSING, palette.UNDECIDED, palette.FAILING)]


def _level_handles(fig) -> dict[str, set[tuple[str, str]]]:
    """(colour, line style) of the legend entries of c* and b* in ``fig``."""
    found = defaultdict(set)
    for ax in fig.axes:
        legend = ax.get_legend()
        for handle in legend.legend_handles if legend is not None else ():
            for key in ("c*", "b*"):
                if key in handle.get_label():
                    found[key].add((to_hex(handle.get_color()), handle.get_linestyle()))
    return found


def test_the_region_and_the_ultimate_bound_have_their_colours_in_every_region_figure():
    toy = zero_controller(nu_T=0.0)
    candidate = Candidate("corrected", 1.0, toy.params)
    levels = Levels(0.05, 0.3, 0.0025, 1.6)
    d, phi = np.linspace(0.2, 6.0, 40), np.linspace(-math.pi, math.pi, 37)
    D, P = np.meshgrid(d, phi, indexing="ij")
    t = np.linspace(0, 10, 50)
    sim = {
        "checked": True,
        "trajectories": {
            "circle": {
                "t": list(t),
                "d": [list(2 + np.exp(-t))],
                "phi": [list(0 * t)],
                "inside": 1,
            }
        },
    }
    figures = (
        region_figures.sign_map_figure(
            d, phi, candidate.vdot(D, P, toy.omega(D, P)), candidate, Domain((0.2, 6.0)),
            levels, "map", sim=sim,
        ),
        region_figures.level_traces_figure(sim, candidate, levels, "W"),
    )  # fmt: skip
    colour = {
        "c*": {(to_hex(palette.CERTIFIED_REGION[0]), palette.CERTIFIED_REGION[1])},
        "b*": {(to_hex(palette.ULTIMATE_BOUND[0]), palette.ULTIMATE_BOUND[1])},
    }
    for fig in figures:
        assert _level_handles(fig) == colour


def test_the_terms_of_a_variable_are_coloured_in_order_along_its_range(drawn, tmp_path):
    fis = default_config().fis
    controller_plots.plot_membership(fis, {}, tmp_path / "m.png")
    fig = drawn["m.png"]
    controllers = {to_hex(c) for c in palette.CONTROLLER.values()}
    for ax, var in zip(fig.axes, [*fis.inputs, *fis.outputs], strict=True):
        lines = ax.get_lines()
        assert len(lines) == len(var.terms)
        peaks = [float(line.get_xdata()[np.argmax(line.get_ydata())]) for line in lines]
        by_position = [to_hex(lines[i].get_color()) for i in np.argsort(peaks, kind="stable")]
        assert by_position == [to_hex(c) for c in palette.term_colours(len(lines))]
        assert not set(by_position) & controllers
