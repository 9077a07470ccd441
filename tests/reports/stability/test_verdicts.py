"""Tests of the verdicts: each claim counted once, the paper's errors apart from the
velocity rule's consequences, runs judged on how they end, shares with intervals, the
overall verdict shown first (on synthetic results of the earlier sections)."""

from __future__ import annotations

import math

import pytest
from fuzzytrack.controller.config import default_config
from fuzzytrack.reports.stability.assembly.builder import ReportContext
from fuzzytrack.reports.stability.assembly.document import Paragraph
from fuzzytrack.reports.stability.assembly.tiers import TIER_MEANINGS
from fuzzytrack.reports.stability.report import report_steps
from fuzzytrack.reports.stability.sections.analysis import k_text
from fuzzytrack.reports.stability.sections.simulation import ends_text, share_text
from fuzzytrack.reports.stability.sections.verdicts import (
    _claims,
    build_prediction,
    build_summary,
    prediction_rows,
)

LABELS = ["far", "near", "behind", "facing away"] + [f"random {i}" for i in range(8)]


def _run(kind: str = "settled", final: float = 0.4635) -> dict:
    slow = kind == "converging"
    return {
        "convergence": kind,
        "final_distance_error": final,
        "phi_plateau": math.radians(54.0) if slow else None,
        "phi_plateau_time": 55.0 if slow else None,
        "time_to_band": 29.4 if slow else 0.0,
        "steady_rate": 0.0517 if slow else None,
    }


def _scenario(
    converging: int = 0,
    offset: float = 0.4635,
    violated: int = 0,
    latest: float = 20.0,
    duration: float = 60.0,
    final: float = 0.4635,
) -> dict:
    n = 12
    kinds = ["converging"] * converging + ["settled"] * (n - converging)
    agg = {
        "n_runs": n,
        "convergence": {
            "settled": n - converging,
            "converging": converging,
            "bounded": 0,
            "diverging": 0,
        },
        "final_distance_error": {"max": final},
        "final_abs_phi": {"max": 1e-9},
        "settling_time_steady": {"max": latest, "n_finite": n - converging},
        "mean_distance_offset": {"median": offset},
        "safe_distance_violated": {"fraction": violated / n},
        "min_distance": {"min_outside": 1.63},
    }
    return {
        "title": "a scenario",
        "paper": "scenario",
        "duration_s": duration,
        "labels": LABELS,
        "aggregates": {"fuzzy": agg},
        "runs": {"fuzzy": [_run(k, 0.59 if k == "converging" else final) for k in kinds]},
        "band": {"d": 0.2, "phi": 0.1, "hold": duration / 10},
    }


def _results(limits: bool = True) -> dict:
    regions = {
        "tier": "certified",
        "ultimate_bound": 0.1754,
        "roa_level": 0.1917,
        "roa_band": {"distance_error": 1.038, "phi": [-0.6193, 0.6193], "d": [0.96, 3.04]},
        "distance_band": {"distance_error": 0.9931, "phi": [-0.5923, 0.5923], "d": [1.0, 3.0]},
        "disturbance": "box",
        "region": {"reason": ""},
        "gain_curve": {"tier": "sampled"},
        "noise_gain_curve": {"tier": "sampled"},
    }
    if limits:
        regions["limits"] = {
            "nu_T": {"largest_with_region": 0.5, "smallest_without": 0.6},
            "noise": {"largest_with_region": 0.0, "smallest_without": 0.02},
        }
    steps = [{"name": f"step {i}", "verdict": "fails" if i < 5 else "holds"} for i in range(13)]
    return {
        "derivation": {
            # keys in text order, as report.json sorts them: (1), (10), ..., (9)
            "equations": {
                f"({i})": {"verdict": "fails" if i in (9, 14) else "holds"}
                for i in sorted(range(1, 21), key=str)
            }
        },
        "proof": {"theorem1": {"conclusion": {"verdict": "fails"}, "steps": steps}},
        "surface": {
            "k_min": 0.0,
            "k_positive_everywhere": False,
            "sector_violation_fraction": 0.206,
            "sector_violations": [{"d": [3.45, 20.0], "phi": [-0.794, 0.794]}],
            "paper_condition": {"applies": True, "holds_everywhere": False, "fraction": 0.004},
            "coverage": {"complete": True},
            "corrected_condition": {"annulus": {}},
        },
        "regions": regions,
        "local": {
            "verdict": "asymptotically stable",
            "poles": [[-1.0, 0.0], [-1.0, 0.0]],
            "equilibrium": {"d": 2.0, "phi": 0.0},
        },
        "simulation": {
            "scenarios": {
                "stationary": _scenario(offset=6e-5, latest=25.4, duration=40.0, final=7.2e-8),
                "circle": _scenario(converging=3, violated=3, latest=49.5),
                "sudden": _scenario(offset=0.361, violated=12),
                "spiral": _scenario(violated=3),
            },
        },
    }


@pytest.fixture(scope="module")
def config():
    return default_config()


def _ctx(config, tmp_path, **kwargs) -> ReportContext:
    ctx = ReportContext(config, quick=False, seed=0, figures=tmp_path)
    ctx.results.update(_results(**kwargs))
    ctx.results["prediction"] = build_prediction(ctx)[1]
    return ctx


def _rows(ctx) -> dict:
    return {row["key"]: row for row in prediction_rows(ctx)}


def test_share_text_carries_the_wilson_interval():
    assert share_text(3, 12) == "3/12 runs (25 %, 95 % CI 8.89-53.2 %)"
    assert share_text(0, 12, "") == "0/12 (0 %, 95 % CI 0-24.2 %)"


def test_a_run_that_settles_late_is_settled_and_the_rest_point_agrees(config, tmp_path):
    row = _rows(_ctx(config, tmp_path))["local"]
    assert row["agrees"] is True
    assert (
        "12/12 runs settled (100 %, 95 % CI 75.8-100 %), the latest at 25.4 s" in row["simulation"]
    )
    assert "within 7.2e-08 m of $d_s$" in row["simulation"]


def test_slow_runs_are_still_converging_not_a_failed_convergence(config, tmp_path):
    ctx = _ctx(config, tmp_path)
    row = _rows(ctx)["convergence"]
    assert row["agrees"] is True
    circle = ends_text(ctx.results["simulation"]["scenarios"]["circle"])
    assert circle.startswith("9/12 runs settled (75 %, 95 % CI 46.8-91.1 %), the latest at 49.5 s")
    assert "3 still converging at the end of the 60 s run (slow, not divergent: far ends" in circle
    assert "held within 5.73 deg of 54 deg for 55 s, about 29.4 s more" in circle
    assert "diverging" not in circle


def test_each_claim_is_counted_once_and_the_rules_consequences_apart(config, tmp_path):
    ctx = _ctx(config, tmp_path)
    claims = _claims(ctx)
    names = [c[0] for c in claims]
    assert len(names) == len(set(names))
    assert sum("Theorem 1" in n and "moving" not in n for n in names) == 1
    assert sum("safe distance" in n for n in names) == 1  # one claim, three scenarios
    by_basis = {b: [c for c in claims if c[3] == b] for b in ("paper", "velocity rule")}
    assert len(by_basis["paper"]) == 5
    assert {c[0] for c in by_basis["velocity rule"]} == {
        "tracking errors converge to zero for a moving target (Theorem 1, Figure 8)",
        "the prescribed safe distance is maintained (section 4)",
    }
    section, _ = build_summary(ctx)
    assert section.verdict.startswith(
        "Of the paper's 5 claims checked on their own terms (each counted once), 1 holds and "
        "4 fail"
    )
    assert "2 more depend on fuzzytrack's velocity rule" in section.verdict
    safe = next(c for c in claims if "safe distance" in c[0])
    assert "circle: 3/12 runs (25 %, 95 % CI 8.89-53.2 %) come closer" in safe[2]
    assert "sudden: 12/12 runs" in safe[2] and "spiral: 3/12 runs" in safe[2]


def test_the_changes_appear_once_in_the_summary(config, tmp_path):
    ctx = _ctx(config, tmp_path)
    section, data = build_summary(ctx)
    assert data["changes"]
    texts = [section.verdict] + [b.text for b in section.blocks if isinstance(b, Paragraph)]
    for change in data["changes"]:
        assert sum(text.count(change) for text in texts) == 1


@pytest.mark.parametrize(
    ("k_min", "expected"),
    [
        (0.0, "$k = 0$ on 20.6 % of the domain"),
        (-0.3, "$k < 0$ (down to -0.3 1/s) on 20.6 % of the domain"),
        ("-inf", "$k < 0$ (down to -inf 1/s) on 20.6 % of the domain"),  # as report.json
    ],
)
def test_k_text_names_k_as_computed(k_min, expected):
    surface = _results()["surface"] | {"k_min": k_min}
    assert k_text(surface).startswith(expected)
    assert "<=" not in k_text(surface)


def test_the_front_answers_first_with_findings_linking_sections(config, tmp_path):
    ctx = _ctx(config, tmp_path)
    build_summary(ctx)
    front = ctx.front
    assert front.status == "fail"
    assert front.verdict.startswith(
        "Not as claimed: Theorem 1's $d \\to 0$ is wrong (the rest point is $(d_s, 0)$) and "
        "its hypothesis $k > 0$ fails: $k = 0$ on 20.6 % of the domain"
    )
    assert "from a small region (e.g. $|d - d_s| <$ 1.04 m at $\\varphi = 0$" in front.verdict
    assert "no region for $\\nu_T \\ge$ 0.6 m/s (**sampled**)" in front.verdict
    assert "no region for measurement noise $\\ge$ 2 %" in front.verdict
    assert 5 <= len(front.findings) <= 6
    derivation = next(f for f in front.findings if f.section == "derivation")
    assert "not as printed: (9), (14)." in derivation.text  # the paper's order
    keys = {step.key for step in report_steps()}
    for finding in front.findings:
        assert finding.section in keys and finding.tier in TIER_MEANINGS
        assert finding.status in ("pass", "fail", "mixed", "info", "undecided")
    assert front.changes and all("\n" not in c for c in front.changes)
    simulation = next(f for f in front.findings if f.section == "simulation")
    assert simulation.tier == "simulated" and simulation.status == "mixed"
    assert simulation.text.endswith(
        "in the circle scenario 9 of 12 runs settle and 3 are still converging at the end of "
        "the 60 s run (slow, not divergent: the far start holds $\\varphi$ near 54 deg for "
        "55 s)."
    )
    regions = next(f for f in front.findings if f.section == "regions")
    assert "from $W < c^*$ = 0.192 (e.g. $|d - d_s| <$ 1.04 m at $\\varphi = 0$" in regions.text
    assert regions.tier == "certified" and regions.status == "mixed"  # the section's badge
    rule = next(f for f in front.findings if f.section == "prediction")
    assert "not the paper's error" in rule.text
    assert "12/12 runs (100 %, 95 % CI 75.8-100 %) in the sudden scenario" in rule.text


def test_a_users_controller_is_this_controller(tmp_path):
    from pathlib import Path

    from fuzzytrack.controller.config import load_fis_config

    corpus = Path(__file__).resolve().parents[2] / "corpus"
    ctx = _ctx(load_fis_config(corpus / "arash-salemi_FLC.fis"), tmp_path)
    section, _ = build_summary(ctx)
    assert ctx.front.verdict.startswith("This controller is not stable as Theorem 1 claims: ")
    # its own fuzzy speed output, not fuzzytrack's rule, sets the distance: 7 claims its own
    assert not ctx.config.controller.uses_speed_rule
    assert section.verdict.startswith("Of the paper's 7 claims checked for 'FLC' on their own")
    assert "velocity rule" not in section.verdict


def test_the_front_says_what_was_not_computed(config, tmp_path):
    ctx = _ctx(config, tmp_path, limits=False)
    del ctx.results["regions"]
    build_summary(ctx)
    assert "What holds instead was not established: not computed" in ctx.front.verdict
    assert ctx.front.status == "fail"  # Theorem 1 still fails
    regions = next(f for f in ctx.front.findings if f.section == "regions")
    assert regions.status == "undecided" and "not computed" in regions.text


def test_without_limits_the_front_says_so(config, tmp_path):
    ctx = _ctx(config, tmp_path, limits=False)
    build_summary(ctx)
    assert "the region analysis gives no limits on the target speed or the noise" in (
        ctx.front.verdict
    )
