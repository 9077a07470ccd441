"""Tests of the per-point computation: deterministic rows, errors recorded, lookup cache."""

from __future__ import annotations

import json
import tomllib

import fuzzytrack.analysis.sweeps.tasks as tasks
import numpy as np
import pytest
from fuzzytrack.analysis.simulation.lookup import SampledSurface
from fuzzytrack.analysis.sweeps.spec import canonical, parse_spec, point_config
from fuzzytrack.analysis.sweeps.tasks import evaluate_point

SPEC = """
[sweep]
seed = 3
[parameters]
nu_T_ratio = [0.4, 1.2]
noise = [0.0, 0.3]
"fuzzy.inputs.d.terms.middle.params[1]" = [2.0, 9.0]
[simulate]
scenario = "circle"
starts = 2
seeds = 2
duration = 4.0
"""


@pytest.fixture(scope="module")
def spec():
    return parse_spec(tomllib.loads(SPEC), "tasks.toml")


def find(spec, **params):
    return next(p for p in spec.points() if p.params.items() >= params.items())


def test_a_row_is_deterministic_json_ready_and_counts_starts_times_seeds(spec):
    point = find(spec, nu_T_ratio=0.4, noise=0.3, **{"fuzzy.inputs.d.terms.middle.params[1]": 2.0})
    row = evaluate_point(spec, point)
    assert row == evaluate_point(spec, point)  # same point, same row
    assert json.loads(canonical(row)) == row
    assert (row["status"], row["error"], row["warnings"]) == ("ok", None, [])
    assert (row["point_id"], row["seed"], row["params"]) == (
        point.point_id,
        point.seed,
        point.params,
    )
    assert row["config"]["nu_T"] == pytest.approx(0.4)
    assert row["simulate"]["n_runs"] == 2 * 2
    assert 0.0 <= row["simulate"]["safe_distance_violated"]["fraction"] <= 1.0


def test_noise_realisations_come_from_the_point_seed(spec):
    a = find(spec, nu_T_ratio=0.4, noise=0.3, **{"fuzzy.inputs.d.terms.middle.params[1]": 2.0})
    clean = find(spec, nu_T_ratio=0.4, noise=0.0, **{"fuzzy.inputs.d.terms.middle.params[1]": 2.0})
    reseeded = type(a)(a.index, a.params, a.point_id, a.seed + 1)

    def rms(p):
        return evaluate_point(spec, p)["simulate"]["rms_distance_error"]["mean"]

    assert rms(a) != rms(reseeded)
    assert rms(clean) == rms(type(clean)(clean.index, clean.params, clean.point_id, 0))


def test_an_invalid_point_is_a_row_with_its_error_not_an_exception(spec):
    point = find(spec, **{"fuzzy.inputs.d.terms.middle.params[1]": 9.0})
    row = evaluate_point(spec, point)
    assert row["status"] == "error"
    assert row["error"].startswith("config: ConfigError: ")
    assert "fuzzy.inputs.d.terms.middle" in row["error"]
    assert "simulate" not in row and "config" not in row


def test_paper_conditions_that_fail_are_recorded_as_warnings(spec):
    point = find(spec, nu_T_ratio=1.2, noise=0.0, **{"fuzzy.inputs.d.terms.middle.params[1]": 2.0})
    row = evaluate_point(spec, point)
    assert row["status"] == "ok"
    assert any("Theorem 1 assumes nu_T < nu_R" in w for w in row["warnings"])


def test_lookup_tables_are_shared_by_points_that_differ_only_outside_the_surface(
    spec, monkeypatch
):
    built = []
    coarse = SampledSurface.build

    def build(controller):
        built.append(controller.params)
        return coarse(controller, d_step=2.0, phi_step_deg=30.0)

    monkeypatch.setattr(tasks.SampledSurface, "build", build)
    monkeypatch.setattr(tasks, "_SURFACES", {})
    base = point_config(spec, find(spec, nu_T_ratio=0.4).params)
    a = tasks.sampled_surface(base.controller)
    b = tasks.sampled_surface(base.with_params(nu_T=0.9, d_s=3.0).controller)
    assert len(built) == 1 and b.table is a.table
    assert b.params.nu_T == 0.9 and b.params.d_s == 3.0
    c = tasks.sampled_surface(base.with_params(K_omega=3.0).controller)
    assert len(built) == 2
    assert c.table == pytest.approx(1.5 * a.table, nan_ok=True)


def test_the_gain_check_gives_check_gains_numbers_and_refuses_nu_T_at_nu_R():
    spec = parse_spec(tomllib.loads("""
[parameters]
nu_T_ratio = [0.5, 1.0]
lambda = [0.5, 2.0]
[gains]
grid = [41, 73]
"""), "gains.toml")  # fmt: skip
    rows = {(p.params["nu_T_ratio"], p.params["lambda"]): evaluate_point(spec, p)
            for p in spec.points()}  # fmt: skip
    ok = rows[(0.5, 0.5)]
    assert ok["status"] == "ok" and ok["gains"]["lambda"] == 0.5
    g = ok["gains"]
    assert set(g) == {
        "lambda", "k_min", "k_max", "k_positive_everywhere", "sector_violation_fraction",
        "paper_condition", "corrected_condition",
    }  # fmt: skip
    assert g["k_min"] <= g["k_max"]
    assert g["k_positive_everywhere"] == (g["sector_violation_fraction"] == 0.0)
    assert 0.0 <= g["paper_condition"]["fraction"] <= 1.0
    assert {"found", "d_bound", "phi_bound"} <= set(g["corrected_condition"]["annulus"])
    # The surface does not depend on lambda; the paper's required k_min does.
    other = rows[(0.5, 2.0)]["gains"]
    assert (other["k_min"], other["k_max"]) == (g["k_min"], g["k_max"])
    assert other["paper_condition"]["fraction"] != g["paper_condition"]["fraction"]
    faster = rows[(1.0, 0.5)]  # nu_T = nu_R: accepted, the conditions say they do not apply
    assert faster["status"] == "ok"
    assert faster["gains"]["paper_condition"]["applies"] is False
    assert "nu_T < nu_R" in faster["gains"]["corrected_condition"]["reason"]


def test_the_region_task_labels_its_tier_and_says_which_lambda_won():
    from fuzzytrack.analysis.regions.tiers import TIERS
    from fuzzytrack.analysis.sweeps.spec import TIERS as SPEC_TIERS

    assert SPEC_TIERS == TIERS
    spec = parse_spec(tomllib.loads("""
[parameters]
nu_T_ratio = [0.2, 0.95]
[region]
tier = "sampled"
grid = [0.25, 6.0]
lambdas = [0.5, 5.0, 3]
"""), "region.toml")  # fmt: skip
    slow, fast = (evaluate_point(spec, p) for p in spec.points())
    r = slow["region"]
    assert slow["status"] == "ok"
    assert (r["tier"], r["is_proof"]) == ("sampled", False)
    assert "not proof" in r["tier_label"]
    assert min(abs(r["lambda"] - lam) for lam in np.geomspace(0.5, 5.0, 3)) < 1e-12
    assert r["lambda_choice"] == "smallest guaranteed distance band of the lambda search"
    assert 0 < r["ultimate_bound"] < r["roa_level"]
    assert r["distance_band"] == pytest.approx(np.sqrt(2 * r["ultimate_bound"] / r["lambda"]))
    # Near nu_T = nu_R no annulus of decrease exists: nothing is claimed.
    assert fast["region"]["ultimate_bound"] is None and fast["region"]["distance_band"] is None
    assert fast["region"]["lambda_choice"].startswith("no lambda of the search gave a region")


def test_a_row_that_cannot_be_written_as_json_is_an_error_row(spec, monkeypatch):
    point = find(spec, nu_T_ratio=0.4, noise=0.0, **{"fuzzy.inputs.d.terms.middle.params[1]": 2.0})
    monkeypatch.setattr(
        tasks, "simulate_point", lambda *args: ({"rms": {"mean": float("nan")}}, ())
    )
    row = evaluate_point(spec, point)
    assert row["status"] == "error" and row["error"].startswith("row: ValueError: ")
    assert "simulate" not in row and json.loads(canonical(row)) == row
