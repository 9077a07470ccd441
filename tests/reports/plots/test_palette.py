"""fuzzytrack.analysis.palette and fuzzytrack.reports.plots.palette: the same controller, target
and region have the same colour in every figure, of the report layer and of the analysis
layer (read from the matplotlib artists, not from pixels)."""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pytest
from fuzzytrack.analysis import palette as analysis_palette
from fuzzytrack.analysis.regions import figures as region_figures
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.levels import Domain, Levels
from fuzzytrack.analysis.simulation import figures as simulation_figures
from fuzzytrack.analysis.simulation.names import CONTROLLERS, SCENARIOS
from fuzzytrack.analysis.simulation.pipeline import simulate
from fuzzytrack.analysis.surface.figures import gain_map_figure
from fuzzytrack.analysis.sweeps.figures import question_figure
from fuzzytrack.controller.config import default_config
from fuzzytrack.reports.plots import controller as controller_plots
from fuzzytrack.reports.plots import palette
from fuzzytrack.reports.plots import simulation as plots
from fuzzytrack.reports.plots import surface as surface_plots
from fuzzytrack.reports.stability.sections import simulation as section
from matplotlib.colors import rgb_to_hsv, to_hex, to_rgb
from matplotlib.contour import ContourSet
from matplotlib.lines import Line2D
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


@pytest.fixture(autouse=True)
def _close_figures():
    """Close the pyplot figures a test drew."""
    yield
    plt.close("all")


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


def _hexes(colours) -> set[str]:
    return {to_hex(c) for c in colours}


#: The colours that name something: a controller, the target, the paper's condition, a cell.
NAMED = {
    **{f"controller {c}": palette.CONTROLLER[c] for c in CONTROLLERS},
    "target": palette.TARGET,
    "paper": palette.PAPER_CONDITION,
    "failing": palette.FAILING,
    "undecided": palette.UNDECIDED,
    "passing": palette.PASSING,
}


def _named_in(colours: set[str]) -> set[str]:
    """Which of :data:`NAMED` the colours ``colours`` (hex) are."""
    return {name for name, c in NAMED.items() if to_hex(c) in colours}


def test_the_report_layer_names_the_analysis_layers_colours():
    for name in analysis_palette.__all__:
        assert getattr(palette, name) is getattr(analysis_palette, name), name
    assert tuple(palette.CONTROLLER) == CONTROLLERS
    assert tuple(palette.SCENARIO) == SCENARIOS
    assert len(_hexes(NAMED.values())) == len(NAMED), "each named thing its own colour"


@pytest.mark.parametrize("n", [1, 2, 5, 8])
def test_shades_of_a_colour_keep_its_hue_and_run_dark_to_light(n):
    base = palette.CONTROLLER["fuzzy"]
    got = palette.shades(base, n)
    assert len(set(got)) == n
    hue = rgb_to_hsv(to_rgb(base))[0]
    for c in got:  # mixed with black or with white: the same hue
        assert rgb_to_hsv(to_rgb(c))[0] == pytest.approx(hue, abs=0.01)
    brightness = [sum(to_rgb(c)) for c in got]
    assert brightness == sorted(brightness)
    if n == 1:
        assert got == [base]
    with pytest.raises(ValueError, match="colour: 'tab:blue' is not #rrggbb"):
        palette.shades("tab:blue", 2)


def _run_line_colours(fig, labels) -> set[str]:
    """The colours of the lines of ``fig`` that draw the runs named ``labels``."""
    colours = _line_colours(fig)
    return set().union(*(colours[label] for label in labels))


@pytest.mark.parametrize("controller", [*CONTROLLERS, None])
def test_the_runs_of_one_controller_are_shades_of_its_colour_or_greys(runs, controller):
    result = runs["stationary"]
    name = controller or "fuzzy"
    trajectories, labels = result.trajectories[name], list(result.scenario.labels)
    shown = min(trajectories.n_runs, simulation_figures.MAX_LINES)
    expected = _hexes(palette.run_colours(controller, shown))
    xy = simulation_figures.xy_figure(trajectories, labels, "t", controller=controller)
    robots = {
        to_hex(line.get_color())
        for line in xy.axes[0].get_lines()
        if line.get_label().startswith("robot: ")
    }
    time = simulation_figures.time_histories_figure(trajectories, labels, "t", controller)
    for colours in (robots, _run_line_colours(time, labels[:shown])):
        assert colours == expected
        assert not _named_in(colours) - {f"controller {controller}"}, "no other's colour"
    if controller is None:
        assert all(len(set(to_rgb(c))) == 1 for c in expected), "greys"


def test_the_target_and_the_safe_distance_have_the_targets_colour_in_the_run_figures(runs):
    result = runs["circle"]
    labels = list(result.scenario.labels)
    target = {to_hex(palette.TARGET)}
    xy = simulation_figures.xy_figure(result.trajectories["fuzzy"], labels, "t", "fuzzy")
    ax = xy.axes[0]
    assert _line_colours(xy)["target path"] == target
    stars = [line for line in ax.get_lines() if line.get_marker() == "*"]
    assert stars and {to_hex(line.get_color()) for line in stars} == target
    circles = [p for p in ax.patches if p.get_label().startswith("safe distance")]
    assert circles and {to_hex(c.get_edgecolor()) for c in circles} == target
    time = simulation_figures.time_histories_figure(result.trajectories["fuzzy"], labels, "t")
    assert _line_colours(time)["d_s = 2 m"] == target


@pytest.mark.parametrize("controller", [*CONTROLLERS, None])
def test_a_noisy_measurement_is_grey_and_the_true_input_its_controllers_colour(controller):
    result = simulate(
        default_config(), "stationary", controllers=controller or "fuzzy", starts=1,
        duration=3.0, noise=0.3, lookup=True, progress=False,
    )  # fmt: skip
    trajectories = result.trajectories[controller or "fuzzy"]
    fig = simulation_figures.noise_figure(trajectories, 0, "far", "t", controller=controller)
    colours = _line_colours(fig)
    assert colours["measured"] == {to_hex(palette.MEASURED)}
    assert not _named_in(colours["measured"])
    assert colours["true"] == {to_hex(palette.controller_colour(controller))}


def _sim(t, runs_inside: int, runs: int) -> dict:
    return {
        "checked": True,
        "trajectories": {
            "circle": {
                "t": list(t),
                "d": [list(2 + (1 + i) * np.exp(-t)) for i in range(runs)],
                "phi": [list(0 * t + 0.1 * i) for i in range(runs)],
                "inside": runs_inside,
            }
        },
    }


def test_the_regions_simulated_runs_are_shades_of_the_fuzzy_controllers_colour():
    toy = zero_controller(nu_T=0.0)
    candidate = Candidate("corrected", 1.0, toy.params)
    levels = Levels(0.05, 0.3, 0.0025, 1.6)
    d, phi = np.linspace(0.2, 6.0, 40), np.linspace(-math.pi, math.pi, 37)
    D, P = np.meshgrid(d, phi, indexing="ij")
    sim = _sim(np.linspace(0, 10, 50), 1, 2)
    sign_map = region_figures.sign_map_figure(
        d, phi, candidate.vdot(D, P, toy.omega(D, P)), candidate, Domain((0.2, 6.0)),
        levels, "map", sim=sim,
    )  # fmt: skip
    traces = region_figures.level_traces_figure(sim, candidate, levels, "W")
    hue = rgb_to_hsv(to_rgb(palette.CONTROLLER["fuzzy"]))[0]
    for fig in (sign_map, traces):
        runs = {
            to_hex(line.get_color())
            for ax in fig.axes
            for line in ax.get_lines()
            if len(line.get_xdata()) > 2  # not the level lines c* and b*
        }
        assert len(runs) == 2, "inside and outside"
        for c in runs:  # shades of the fuzzy controller's colour
            assert rgb_to_hsv(to_rgb(c))[0] == pytest.approx(hue, abs=0.01)
        assert not _named_in(runs) - {"controller fuzzy"}
        legend = {
            h.get_label(): to_hex(h.get_color())
            for ax in fig.axes
            if ax.get_legend() is not None
            for h in ax.get_legend().legend_handles
            if isinstance(h, Line2D)
        }
        inside = [c for label, c in legend.items() if "inside" in label]
        outside = [c for label, c in legend.items() if "outside" in label]
        assert (inside, outside) == (
            [region_figures.INSIDE_COLOUR],
            [region_figures.OUTSIDE_COLOUR],
        )
        assert set(inside + outside) == runs


def test_the_certificates_boxes_have_the_colours_of_failing_undecided_and_passing_cells():
    from fuzzytrack.analysis.regions.certify import COUNTEREXAMPLE, PROVEN, UNDECIDED

    colours = region_figures.STATUS_COLOURS
    assert _hexes([colours[PROVEN], colours[COUNTEREXAMPLE], colours[UNDECIDED]]) == _hexes(
        [palette.PASSING, palette.FAILING, palette.UNDECIDED]
    )
    assert to_hex(colours[PROVEN]) == to_hex(palette.PASSING)
    assert to_hex(colours[COUNTEREXAMPLE]) == to_hex(palette.FAILING)
    assert to_hex(colours[UNDECIDED]) == to_hex(palette.UNDECIDED)


def _all_colours(fig) -> set[str]:
    """The colours of every line, tick label and axis label of ``fig`` (hex)."""
    found = set()
    for ax in fig.axes:
        found |= {to_hex(line.get_color()) for line in ax.get_lines()}
        found |= {to_hex(ax.yaxis.label.get_color()), to_hex(ax.xaxis.label.get_color())}
    return found


def test_the_regions_curves_name_no_controller_and_no_condition():
    lam = [0.1, 0.3, 1.0]
    search = {
        "grid": [
            {"lambda": 0.1, "distance_band": 1.2, "roa_area": 3.0},
            {"lambda": 0.3, "distance_band": 1.0, "roa_area": 2.5},
            {"lambda": 1.0, "distance_band": None, "roa_area": None},
        ],
        "best_bound": 0.3,
        "best_region": 0.1,
    }
    curve = {"nu_T": lam, "distance_band": [1.0, 1.4, None], "phi_band": [0.3, 0.5, None]}
    for fig in (
        region_figures.lambda_search_figure(search, "s"),
        region_figures.gain_curve_figure(curve, "g", limit=(1.0, "nu_R")),
    ):
        named = _named_in(_all_colours(fig))
        assert named == {"failing"}, "only the points without a region: failing"
        crosses = _line_colours(fig)["no region"]
        assert crosses == {to_hex(palette.FAILING)}


def test_the_gain_maps_low_gain_cells_are_failing_and_d_s_the_targets():
    d, phi = np.linspace(0.5, 6.0, 30), np.linspace(-3.0, 3.0, 41)
    k = np.outer(d, np.ones_like(phi))
    fig = gain_map_figure(d, phi, k, k <= 2.0, 2.0, "k", 3.0)
    ax = fig.axes[0]
    (flag,) = ax.get_legend().legend_handles
    assert to_hex(flag.get_edgecolor()) == to_hex(palette.FAILING)
    outlines = [c for c in ax.collections if isinstance(c, ContourSet) and not c.filled]
    assert outlines and {to_hex(e) for c in outlines for e in c.get_edgecolor()} == {
        to_hex(palette.FAILING)
    }
    assert {to_hex(line.get_color()) for line in ax.get_lines()} == {to_hex(palette.TARGET)}


def test_a_sweeps_answer_has_the_colours_of_passing_failing_and_undecided():
    answer = {
        "along": "nu_T_ratio",
        "metric": "simulate.rms_distance_error.mean",
        "values": [
            {"nu_T_ratio": 0.2, "metric": 0.1, "holds": True},
            {"nu_T_ratio": 0.4, "metric": 0.5, "holds": False},
            {"nu_T_ratio": 0.6, "metric": None, "holds": None},
        ],
        "at_most": 0.3,
        "holds_up_to": 0.2,
        "where": {},
        "statement": "the error stays below 0.3 m",
    }
    colours = _line_colours(question_figure(answer, "q"))
    assert colours["holds"] == {to_hex(palette.PASSING)}
    assert colours["fails"] == {to_hex(palette.FAILING)}
    assert colours["unknown"] == {to_hex(palette.UNDECIDED)}
    assert not _named_in(set().union(*(v for k, v in colours.items() if k not in
                                        ("holds", "fails", "unknown"))))  # fmt: skip
