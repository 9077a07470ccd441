"""The surface analyses with a controller's own V: a fuzzy speed output and a bicycle."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from fuzzytrack.analysis.surface import gain_bounds as gb
from fuzzytrack.analysis.surface import lyapunov_maps as lm
from fuzzytrack.analysis.surface.local import equilibrium, linearise, rest_distance
from fuzzytrack.analysis.surface.pipeline import check_gains, gain_surface
from fuzzytrack.analysis.surface.sampling import sample_surface
from fuzzytrack.controller.config import default_config, load_fis_config
from fuzzytrack.controller.errors import InputError
from fuzzytrack.controller.fis import write_fis
from fuzzytrack.controller.tracking import TrackingController, velocity_rule
from region_toys import WHEELBASE, bicycle_controller, fuzzy_speed_controller, fuzzy_speed_system

P = default_config().params
SPEED = fuzzy_speed_controller()
CAR = bicycle_controller()
D = np.linspace(0.1, 8.0, 80)
PHI = np.linspace(-math.pi, math.pi, 91)


def worst_by_hand(d, phi, V, omega, lam):
    """The corrected candidate's worst case (box model), written out from (12), (16)."""
    e = d - P.d_s
    nominal = phi * (V * np.sin(phi) / d - omega) - lam * e * V * np.cos(phi)
    return nominal + P.nu_T * (lam * np.abs(e) + np.abs(phi) / d)


def test_k_req_with_the_rules_v_is_the_closed_form() -> None:
    Dm, _ = np.meshgrid(D, PHI, indexing="ij")
    rule = gb.corrected_required(D, PHI, P.d_s, P.b, P.nu_R, P.nu_T, 0.8)
    general = gb.corrected_required(
        D, PHI, P.d_s, P.b, P.nu_R, P.nu_T, 0.8, velocity=velocity_rule(Dm, P.d_s, P.nu_R, P.b)
    )
    finite = np.isfinite(rule)
    assert np.array_equal(finite, np.isfinite(general))
    assert np.array_equal(rule[~finite], general[~finite])
    assert np.allclose(rule[finite], general[finite], rtol=1e-12, atol=1e-12)


def test_the_corrected_condition_holds_where_the_worst_case_with_its_v_is_negative() -> None:
    gains = gain_surface(SPEED, (81, 91))
    surface, k = gains.surface, gains.k
    keep = surface.d > 0
    d, V = surface.d[keep], surface.velocity[keep]
    cond = gb.corrected_condition(
        k[keep], d, surface.phi, P.d_s, P.b, P.nu_R, P.nu_T, 1.0, velocity=V
    )
    assert "fuzzy speed output" in cond.statement
    Dm, Pm = np.meshgrid(d, surface.phi, indexing="ij")
    worst = worst_by_hand(Dm, Pm, V, k[keep] * Pm, 1.0)
    clear = np.abs(worst) > 1e-9
    assert np.array_equal(cond.holds[clear], (worst < 0)[clear])
    annulus = gb.sampled_annulus(cond, P.d_s, P.b, P.nu_R, P.nu_T, 1.0, speed_rule=False)
    assert annulus["c_min"] is None and "velocity rule only" in annulus["c_min_note"]


def test_the_corrected_map_uses_the_fuzzy_speed() -> None:
    surface = sample_surface(SPEED, D, PHI)
    m = lm.corrected_vdot_map(surface, SPEED, 0.6)
    Dm, Pm = np.meshgrid(D, PHI, indexing="ij")
    expected = worst_by_hand(Dm, Pm, surface.velocity, surface.omega, 0.6)
    assert np.allclose(m.vdot, expected, rtol=1e-12, atol=1e-12)
    paper = default_config().controller
    rule = lm.corrected_vdot_map(sample_surface(paper, D, PHI), paper, 0.6)
    assert not np.allclose(m.vdot, rule.vdot)


def test_the_rest_point_is_where_the_fuzzy_speed_vanishes() -> None:
    shifted = TrackingController(SPEED.fis, replace(P, d_s=2.6), SPEED.wiring)
    d_star, note = rest_distance(shifted)
    assert d_star == pytest.approx(2.0, abs=1e-6) and "V(d*, 0) = 0" in note
    assert abs(shifted.velocity(np.array([d_star]), 0.0)[0]) < 1e-9
    eq = equilibrium(shifted)
    assert (eq.d, eq.phi) == (d_star, 0.0)
    lin = linearise(SPEED)
    h = 1e-6
    slope = (SPEED.velocity(2.0 + h, 0.0) - SPEED.velocity(2.0 - h, 0.0)) / (2 * h)
    assert lin.A[0, 0] == pytest.approx(-float(slope), rel=1e-4)
    assert lin.verdict == "asymptotically stable"


def test_a_speed_that_never_stops_has_no_rest_point() -> None:
    fis = fuzzy_speed_system()
    speed = fis.outputs[1]
    go = replace(speed, terms=tuple(replace(speed.terms[3], name=t.name) for t in speed.terms))
    ctl = TrackingController(replace(fis, outputs=(fis.outputs[0], go)), P, SPEED.wiring)
    with pytest.raises(InputError, match="never stops"):
        linearise(ctl)


def test_the_bicycle_linearisation_has_a_pole_at_zero_with_the_reason() -> None:
    lin = linearise(CAR)
    assert lin.verdict == "inconclusive"
    assert np.abs(lin.poles).min() < 1e-6
    assert any("cannot turn standing still" in n for n in lin.notes)


@pytest.mark.parametrize("kind", ["speed", "bicycle"])
def test_check_gains_runs_on_both(tmp_path, kind) -> None:
    path = tmp_path / f"{kind}.fis"
    if kind == "speed":
        write_fis(fuzzy_speed_system(), path)
        config = load_fis_config(path, roles={"speed": "speed", "speed_unit": "nu_R"})
    else:
        write_fis(CAR.fis, path)
        config = load_fis_config(path, robot={"plant": "bicycle", "wheelbase": WHEELBASE})
    result = check_gains(config, grid=(41, 37), overlap=False)
    doc = result.to_dict()
    verdict = "asymptotically stable" if kind == "speed" else "inconclusive"
    assert doc["local"]["verdict"] == verdict
    statement = doc["corrected_condition"]["statement"]
    assert ("fuzzy speed output" in statement) == (kind == "speed")
    paper = doc["paper_condition"]["statement"]
    assert ("not a sufficient condition" in paper) == (kind == "speed")
