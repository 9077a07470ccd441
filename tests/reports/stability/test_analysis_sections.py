"""Tests of the report's analysis sections: surface, gains, Lyapunov maps, local, regions.

The sections are built from documents the tests make (a small gain check of the
paper's controller, a synthetic region document), so what they say is checked
without running the report.
"""

from __future__ import annotations

import copy
import math
import re

import pytest
from fuzzytrack.analysis.regions.tiers import TIER_LABELS
from fuzzytrack.analysis.surface.coverage import coverage
from fuzzytrack.analysis.surface.pipeline import check_gains
from fuzzytrack.controller.config import default_config
from fuzzytrack.reports.stability.assembly.builder import ReportContext
from fuzzytrack.reports.stability.assembly.tiers import tier_text
from fuzzytrack.reports.stability.sections import analysis, regions
from fuzzytrack.reports.text import num3

pytest.importorskip("control")


class Done:
    """Finished worker work, as :func:`~fuzzytrack.reports.stability.assembly.builder.collect`
    reads it."""

    seconds = 0.0

    def __init__(self, value) -> None:
        self.value = value

    def result(self, progress=None):
        return copy.deepcopy(self.value)


def context(tmp_path, **work) -> ReportContext:
    ctx = ReportContext(default_config(), True, 0, tmp_path)
    ctx.work.update({key: Done(value) for key, value in work.items()})
    return ctx


@pytest.fixture(scope="module")
def surface_doc() -> dict:
    config = default_config()
    check = check_gains(config, grid=(41, 73), overlap=False)
    doc = check.to_dict()
    doc["coverage"] = coverage(config.controller, check.gains.surface).as_dict()
    return doc


def numbers(text: str) -> list[str]:
    """Every decimal number in ``text`` with more than 4 significant digits."""
    return [n for n in re.findall(r"\d+\.\d+", text) if len(n.replace(".", "").lstrip("0")) > 4]


def test_the_surface_verdict_says_k_is_zero_with_the_exact_share(tmp_path, surface_doc) -> None:
    section, data = analysis.build_surface(context(tmp_path, surface=surface_doc))
    share = 16.5 * 90 / (20 * 360)
    assert data["sector_violation_fraction"] == pytest.approx(share)
    assert f"$k = 0$ on {num3(100 * share)} % of the domain" in section.verdict
    assert "exact, from the rule base" in section.verdict
    assert "k <= 0" not in section.verdict and "\\le 0" not in section.verdict
    assert section.status == "fail" and not numbers(section.verdict)


def test_remark3_epsilon_and_the_spline_fit_error_are_named_apart(tmp_path, surface_doc) -> None:
    section, data = analysis.build_surface(context(tmp_path, surface=surface_doc))
    r3, fit = data["remark3"], data["fit"]
    assert f"$\\epsilon$ = {num3(r3['epsilon'])} rad/s" in section.verdict
    assert f"$k$ = {num3(r3['k_best'])} 1/s" in section.verdict
    assert num3(fit["fit_error"]) not in section.verdict
    table = next(b for b in section.blocks if getattr(b, "header", None) == ("quantity", "value"))
    rows = dict(table.rows)
    assert rows["spline fit error [rad/s]"].startswith(num3(fit["fit_error"]))
    assert "not Remark 3's" in rows["spline fit error [rad/s]"]
    assert rows["Remark 3's $\\epsilon$ [rad/s]"].startswith(num3(r3["epsilon"]))


def test_a_negative_gain_is_named_with_its_least_value(tmp_path, surface_doc) -> None:
    doc = copy.deepcopy(surface_doc) | {"k_min": -0.25}
    section, _ = analysis.build_surface(context(tmp_path, surface=doc))
    assert "$k < 0$ (down to -0.25 1/s)" in section.verdict and "$k = 0$" not in section.verdict


def test_the_gain_map_caption_says_where_k_is_zero(tmp_path, surface_doc) -> None:
    section, _ = analysis.build_surface(context(tmp_path, surface=surface_doc))
    caption = next(
        b.caption for b in section.blocks if getattr(b, "filename", "") == "gain_map.png"
    )
    assert "d in [3.5, 20] m, $|\\varphi| <$ 45 deg" in caption and "20.6 %" in caption


def test_the_local_verdict_states_its_scope(tmp_path, surface_doc) -> None:
    ctx = context(tmp_path)
    ctx.results["surface"] = surface_doc
    section, _ = analysis.build_local(ctx)
    t_max = surface_doc["local"]["largest_stable_T"]
    assert (
        "Linearised at the rest point for a still target: the Euler map (20) is stable for "
        f"$T <$ {num3(t_max)} s" in section.verdict
    )
    assert section.verdict.endswith("this says nothing about a moving target or large errors.")
    assert tier_text("linearised") in section.verdict and not numbers(section.verdict)


def test_gains_and_lyapunov_verdicts_name_their_tier_and_use_formulas(tmp_path, surface_doc):
    ctx = context(tmp_path)
    ctx.results["surface"] = surface_doc
    for build in (analysis.build_gains, analysis.build_lyapunov):
        section, _ = build(ctx)
        assert section.verdict.count(tier_text("sampled")) == 1
        assert "$W = \\varphi^2/2 + \\lambda (d - d_s)^2/2$" in section.verdict
        # no formula in plain text: every phi is LaTeX's \varphi, no Python power
        assert not re.search(r"(?<!var)phi", section.verdict) and "**2" not in section.verdict


def region_doc(**changes) -> dict:
    """A region document of the certified tier (the numbers of the paper's controller)."""
    band = {"d": [1.007, 2.993], "distance_error": 0.9931, "phi": [-0.5923, 0.5923]}
    roa = {"d": [0.9616, 3.038], "distance_error": 1.038, "phi": [-0.6193, 0.6193]}
    doc = {
        "tier": "certified",
        "tier_label": TIER_LABELS["certified"],
        "is_proof": True,
        "params": {"nu_R": 1.0, "nu_T": 0.5, "d_s": 2.0, "b": 1.0, "T": 0.05},
        "disturbance": "box",
        "lambda": 0.35565588,
        "lambda_choice": "smallest guaranteed distance band of the lambda search",
        "roa_level": 0.19173810269025562,
        "ultimate_bound": 0.17539643289059578,
        "distance_band": band,
        "roa_band": roa,
        "region": {"reason": None},
        "statement": "lambda = 0.3557: dW/dt < 0 proven on b* = 0.1754 < W < c* = 0.1917.",
        "paper_claim": {
            "count": 2,
            "counterexamples": [
                {"d": 0.2309375, "phi": -3.0925, "vdot": 1.9413874525877461},
                {"d": 0.5, "phi": 0.1, "vdot": 0.5},
            ],
        },
        "gain_curve": {
            "nu_T": [0.0, 0.2, 0.4, 0.6, 0.8],
            "ultimate_bound": [0.01, 0.05, 0.1, None, None],
        },
        "noise_gain_curve": {"fraction": [0.0, 0.02, 0.05], "ultimate_bound": [0.17, None, None]},
        "simulation": {"checked": True, "targets": ["circle"], "violations": []},
        "undecided_boxes": [{}] * 3,
        "files": [
            "region_certified_signmap.png",
            "region_gain_curve.png",
            "region_noise_curve.png",
        ],
        "wheel_saturation": None,
        "sampled": sampled_doc(),
        "sampled_sweep": None,
    }
    return doc | changes


def sampled_doc(outcome: str = "no certificate") -> dict:
    """The sampled-data certificate at T = 0.05 s, box model, with ``outcome``."""
    certified = outcome == "certified"
    band = {"d": [0.95, 3.05], "distance_error": 1.05, "phi": [-0.6, 0.6]}
    roa = {"d": [0.9, 3.1], "distance_error": 1.1, "phi": [-0.62, 0.62]}
    return {
        "T": 0.05,
        "label": "certified, sampled T = 0.05 s, with wheel limits, target model box",
        "outcome": outcome,
        "exists": certified,
        "lambda": 0.35565588,
        "disturbance": "box",
        "wheel_limit": True,
        "roa_level": 0.215 if certified else None,
        "ultimate_bound": 0.196 if certified else None,
        "distance_band": band if certified else None,
        "roa_band": roa if certified else None,
        "statement": "",
        "boxes_evaluated": 1000,
        "min_width": [1.0 / 128.0, 1.0 / 128.0],
    }


def sweep_doc() -> dict:
    """A sweep of the sampled-data certificate against T, certified up to 0.004 s."""
    points = [sampled_doc("certified") | {"T": 0.004}, sampled_doc() | {"T": 0.005}]
    return {
        "label": "certified, sampled T swept, with wheel limits, target model box",
        "lambda": 0.35565588,
        "disturbance": "box",
        "wheel_limit": True,
        "config_T": 0.05,
        "largest_T": 0.004,
        "above_T": 0.0045,
        "tolerance": 0.25,
        "continuous": None,
        "points": points,
        "settings": {},
    }


def test_the_regions_verdict_states_its_scope_first_and_names_the_tier_once(tmp_path) -> None:
    section, _ = regions.build(context(tmp_path, regions=region_doc()))
    first = section.verdict.split(". ")[0]
    assert first.startswith("Scope: " + tier_text("certified"))
    assert "continuous-time loop without wheel limits" in first
    assert "$\\sqrt{2}\\,\\nu_T$ = 0.707 m/s" in first
    assert "is not covered" not in section.verdict
    # one tier name, through tier_text: no bracketed label, no second wording of the tier
    continuous = section.verdict.split("For the sampled-data loop")[0]
    assert continuous.count("certified") == 1 and "[" not in section.verdict
    assert TIER_LABELS["certified"] not in section.verdict
    assert "$b^* < W < c^*$ ($b^*$ = 0.175, $c^*$ = 0.192)" in section.verdict
    assert "$|d - d_s| < 1.04\\ \\mathrm{m}$" in section.verdict
    assert "barely inside it ($b^*/c^*$ = 91.5 %)" in section.verdict
    assert "No region is found for $\\nu_T \\ge$ 0.6 m/s" in section.verdict
    assert "with 2 % relative measurement noise" in section.verdict
    assert not numbers(section.verdict)
    table = dict(section.blocks[0].rows)
    assert table["tier"] == tier_text("certified") and table["region level $c^*$"] == "0.1917"


def test_a_local_region_is_mixed_and_no_region_fails(tmp_path) -> None:
    section, _ = regions.build(context(tmp_path, regions=region_doc()))
    assert section.status == regions.region_status(region_doc()) == "mixed"
    none = region_doc(ultimate_bound=None, roa_level=None, distance_band=None, roa_band=None)
    section, _ = regions.build(context(tmp_path, regions=none))
    assert section.status == "fail" and "No region and no tracking band" in section.verdict


def test_the_regions_data_carry_the_limits_of_both_curves(tmp_path) -> None:
    _, data = regions.build(context(tmp_path, regions=region_doc()))
    assert data["limits"] == {
        "nu_T": {"largest_with_region": 0.4, "smallest_without": 0.6},
        "noise": {"largest_with_region": 0.0, "smallest_without": 0.02},
    }
    skipped = region_doc(noise_gain_curve={"skipped": "quick report"})
    assert regions.region_limits(skipped)["noise"] == {
        "largest_with_region": None,
        "smallest_without": None,
    }
    assert data["n_undecided_boxes"] == 3 and "undecided_boxes" not in data


def test_region_captions_say_what_to_see(tmp_path) -> None:
    section, _ = regions.build(context(tmp_path, regions=region_doc()))
    captions = {b.filename: b.caption for b in section.blocks if hasattr(b, "filename")}
    assert (
        "$W = c^*$ = 0.192 (solid) and $W = b^*$ = 0.175 (dashed)"
        in captions["region_certified_signmap.png"]
    )
    assert "no region exists from $\\nu_T$ = 0.6 m/s" in captions["region_gain_curve.png"]
    assert (
        "a region exists only without noise; none from 2 %" in captions["region_noise_curve.png"]
    )
    assert set(captions) == {
        "region_certified_signmap.png",
        "region_gain_curve.png",
        "region_noise_curve.png",
    }


def test_the_prediction_row_names_the_tier_once() -> None:
    (row,) = regions.region_predictions(region_doc())
    assert "[" not in row["statement"] and "$W \\le b^*$ = 0.1754" in row["prediction"]
    assert math.isclose(float(row["prediction"].split("= ")[1].split(" ")[0]), 0.1917)


@pytest.mark.parametrize("outcome", ["certified", "no certificate", "undecided"])
def test_the_sampled_certificate_reads_as_what_it_is(tmp_path, outcome) -> None:
    doc = region_doc(sampled=sampled_doc(outcome))
    section, data = regions.build(context(tmp_path, regions=doc))
    label = "certified, sampled T = 0.05 s, with wheel limits, target model box"
    sampled = section.verdict.split("For the sampled-data loop")[1]
    assert sampled.startswith(f" ({label}; tier {tier_text('certified')}): ")
    table = dict(section.blocks[0].rows)
    if outcome == "certified":
        assert "$|d - d_s| \\le 1.05\\ \\mathrm{m}$" in sampled and "nothing" not in sampled
        assert "(continuous-time: $|d - d_s| \\le 0.993\\ \\mathrm{m}$)" in sampled
        assert table[f"band ({label})"].startswith("$|d - d_s| \\le 1.05")
    else:
        assert sampled.split(f"{tier_text('certified')}): ")[1].startswith(f"{outcome}: ")
        assert "nothing is claimed for (20) at this period" in sampled
        assert table[f"band ({label})"] == outcome
    assert data["sampled"]["outcome"] == outcome


def test_a_controller_without_a_sampled_certificate_says_why(tmp_path) -> None:
    doc = region_doc(sampled={"skipped": "not computed: gaussmf inputs"})
    section, _ = regions.build(context(tmp_path, regions=doc))
    assert "(20) at $T$ = 0.05 s is not certified: not computed: gaussmf inputs" in (
        section.verdict
    )
    assert dict(section.blocks[0].rows)["sampled-data loop (20)"] == "not computed: gaussmf inputs"


def test_the_sweep_and_the_linearisation_are_compared(tmp_path) -> None:
    files = [*region_doc()["files"], "region_sampled_sweep.png"]
    ctx = context(tmp_path, regions=region_doc(sampled_sweep=sweep_doc(), files=files))
    ctx.results["surface"] = {"local": {"largest_stable_T": 2.0}}
    section, _ = regions.build(ctx)
    assert "the largest certified period is $T$ = 0.004 s (none at 0.0045 s" in section.verdict
    assert "the linearisation's largest stable $T$ is 2 s" in section.verdict
    assert "which the certificate does not confirm at this period" in section.verdict
    table = dict(section.blocks[0].rows)
    assert table["largest certified $T$ (sampled-data, with wheel limits) [s]"] == "0.004"
    assert (
        table[f"largest stable $T$ ({tier_text('linearised', meaning=False)}, still target) [s]"]
        == "2"
    )
    captions = {b.filename: b.caption for b in section.blocks if hasattr(b, "filename")}
    assert "no continuous-time certificate exists" in captions["region_sampled_sweep.png"]


def test_without_the_local_analysis_the_comparison_says_so(tmp_path) -> None:
    section, _ = regions.build(context(tmp_path, regions=region_doc()))
    assert "The linearisation's largest stable $T$ is not computed" in section.verdict
