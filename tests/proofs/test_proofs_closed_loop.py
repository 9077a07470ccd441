"""The closed loop of a wired controller (fuzzytrack.proofs.closed_loop).

The paper's laws give back what :mod:`fuzzytrack.proofs.corrected` derives; the
bicycle's ``phidot`` is checked against a finite difference of the simulated
geometry, not against the derivation; a fuzzy speed output built to stop at a known
distance is found stopping there.
"""

from __future__ import annotations

import math
from dataclasses import replace

import pytest
import sympy as sp
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.roles import infer_wiring
from fuzzytrack.controller.tracking import TrackingController
from fuzzytrack.controller.variable import Term, Variable
from fuzzytrack.proofs import corrected as C
from fuzzytrack.proofs.closed_loop import REST_TOLERANCE, closed_loop, laws
from fuzzytrack.proofs.symbols import (
    V_F,
    K_omega,
    L,
    Omega,
    V,
    b,
    d,
    d_s,
    dtheta_F,
    gamma_F,
    nu_R,
    omega_F,
    phi,
    w_r,
    w_t,
)
from sugeno_systems import paper_like

PAPER = default_config()
WHEELBASE = 0.5


def bicycle() -> TrackingController:
    fis = PAPER.fis
    wheel = replace(fis, outputs=(replace(fis.outputs[0], name="gamma"),))
    wiring = infer_wiring(wheel, {}, plant="bicycle")
    return TrackingController(wheel, PAPER.params, wiring, "bicycle", WHEELBASE)


#: Speed terms symmetric about 0: equal clips of "back" and "go" give V = 0 exactly.
SPEED = Variable(
    "speed",
    -1.0,
    1.0,
    (Term("back", "trimf", (-1.0, -0.5, 0.0)), Term("go", "trimf", (0.0, 0.5, 1.0))),
)
#: Between 2 and 3.5 m the paper's "middle" falls as (3.5 - d)/1.5 and "far" rises as
#: (d - 2)/1.5: they are equal at d = 2.75 m, where "back" and "go" balance.
STOP_AT = 2.75


def fuzzy_speed() -> TrackingController:
    """The paper's steering with a speed output: back off when near or middle, go when far."""
    fis = PAPER.fis
    by_distance = {1: 1, 2: 1, 3: 2}  # near, middle -> back; far -> go
    rules = tuple(
        replace(r, consequent=(*r.consequent, by_distance[r.antecedent[0]])) for r in fis.rules
    )
    system = replace(fis, outputs=(*fis.outputs, SPEED), rules=rules, defaults=())
    wiring = infer_wiring(system, {})
    assert wiring.speed is not None and wiring.speed.index == 1
    return TrackingController(system, PAPER.params, wiring)


def test_the_papers_laws_give_what_corrected_derives() -> None:
    loop = closed_loop(PAPER.controller)
    assert loop.is_papers_form
    law = K_omega * dtheta_F(d, phi)
    assert sp.simplify(loop.turn.expr - law) == 0
    assert sp.simplify(loop.speed.expr - C.velocity_rule()) == 0
    assert sp.simplify(loop.wdot.expr - C.wdot().subs(Omega, law)) == 0
    for model, worst in (("box", loop.wdot_worst_box), ("disc", loop.wdot_worst_disc)):
        assert sp.simplify(worst.expr - C.wdot_worst(model).subs(Omega, law)) == 0
    rule = C.velocity_rule()
    assert sp.simplify(loop.ddot.expr - (-rule * sp.cos(phi) + w_r)) == 0
    phidot = rule * sp.sin(phi) / d - law + w_t / d
    assert sp.simplify(loop.phidot.expr - phidot) == 0
    assert loop.wdot.latex.startswith(r"\dot{W} = ") and "Delta_theta_F" in loop.wdot.text


def test_the_papers_rest_point_holds_by_construction_in_v_and_numerically_in_omega() -> None:
    rest = closed_loop(PAPER.controller).rest
    assert rest.speed_by_construction and not rest.turn_by_construction
    assert rest.speed_value == 0.0 and abs(rest.turn_value) <= rest.turn_tolerance
    assert rest.holds
    assert [s.d for s in rest.stops] == [pytest.approx(PAPER.params.d_s, abs=1e-12)]


def test_bicycle_phidot_is_v_times_sin_over_d_minus_tan_over_l() -> None:
    loop = closed_loop(bicycle())
    assert (loop.plant, loop.steer_kind, loop.speed_source) == ("bicycle", "wheel_angle", "rule")
    rule = C.velocity_rule()
    gamma = gamma_F(d, phi)
    expected = rule * (sp.sin(phi) / d - sp.tan(gamma) / L) + w_t / d
    assert sp.simplify(loop.phidot.expr - expected) == 0
    assert "V*(sin(phi)/d - tan(gamma_F(d, phi))/L)" in loop.phidot.text
    assert sp.simplify(loop.turn.expr - rule * sp.tan(gamma) / L) == 0


@pytest.mark.parametrize(
    ("robot", "target", "velocity"),
    [
        ((0.3, -0.2, 0.4), (2.1, 1.7), (0.3, -0.25)),  # d about 2.6 m: V saturated
        ((1.0, 1.0, -2.5), (-0.6, 2.2), (-0.1, 0.4)),  # d = 2.0 m: V = 0
        ((0.0, 0.0, 1.0), (1.2, -1.9), (0.35, 0.2)),  # d about 2.25 m, inside the band
    ],
)
def test_bicycle_phidot_matches_a_finite_difference_of_the_geometry(
    robot, target, velocity
) -> None:
    ctl = bicycle()
    loop = closed_loop(ctl)
    (x, y, theta), (xT, yT), (vx, vy) = robot, target, velocity

    def geometry(x_, y_, theta_, xT_, yT_):
        dist = math.hypot(xT_ - x_, yT_ - y_)
        return dist, math.atan2(yT_ - y_, xT_ - x_) - theta_

    dist, bearing = geometry(x, y, theta, xT, yT)
    bearing = math.remainder(bearing, 2 * math.pi)
    speed = float(ctl.velocity(dist, bearing))
    gamma = float(ctl.steering(dist, bearing))
    turn = speed * math.tan(gamma) / WHEELBASE  # the bicycle's kinematics

    def moved(h: float) -> float:  # one step of length h of robot and target, then phi
        return geometry(
            x + speed * math.cos(theta) * h,
            y + speed * math.sin(theta) * h,
            theta + turn * h,
            xT + vx * h,
            yT + vy * h,
        )[1]

    h = 1e-6
    numeric = (moved(h) - moved(-h)) / (2 * h)
    psi = theta + bearing  # the line of sight; w_t is the target's velocity across it
    tangential = -vx * math.sin(psi) + vy * math.cos(psi)
    p = PAPER.params
    values = {nu_R: p.nu_R, d_s: p.d_s, b: p.b, L: WHEELBASE, w_t: tangential}
    derived = loop.phidot.expr.subs(gamma_F(d, phi), gamma).subs(values)
    derived = float(derived.subs({d: dist, phi: bearing}))
    assert derived == pytest.approx(numeric, rel=1e-7, abs=1e-9)


def test_bicycle_cannot_turn_where_it_stops() -> None:
    loop = closed_loop(bicycle())
    rest, turning = loop.rest, loop.turn_with_speed
    assert rest.speed_by_construction and rest.turn_by_construction and rest.holds
    assert turning is not None
    assert turning.gain_at_rest.expr == 0
    assert sp.simplify(turning.phidot_at_rest.expr - w_t / d_s) == 0
    assert "Omega_T" in turning.note and "k(d, phi) = V tan(gamma)/(L phi) -> 0" in turning.note
    assert closed_loop(PAPER.controller).turn_with_speed is None


def test_a_fuzzy_speed_stops_where_its_rules_balance() -> None:
    ctl = fuzzy_speed()
    loop = closed_loop(ctl)
    assert loop.speed_source == "fuzzy" and not loop.is_papers_form
    assert sp.simplify(loop.speed.expr - V_F(d, phi)) == 0
    assert "V_F(d, phi)" in loop.phidot.text and "Min" not in loop.phidot.text
    rest = loop.rest
    assert not rest.speed_by_construction and not rest.turn_by_construction
    assert rest.speed.expr == V_F(d_s, 0)
    # At d_s = 2 m only "middle" fires: "back" clipped at 1, centroid -0.5 nu_R.
    assert rest.speed_value == pytest.approx(-0.5 * PAPER.params.nu_R, rel=1e-12)
    assert not rest.speed_zero and not rest.holds
    assert rest.speed_tolerance == REST_TOLERANCE * ctl.speed_limit
    assert abs(rest.turn_value) <= rest.turn_tolerance
    (stop,) = rest.stops
    assert stop.d == pytest.approx(STOP_AT, abs=1e-9)
    assert stop.lo <= STOP_AT <= stop.hi or stop.lo == stop.hi == stop.d
    assert abs(stop.turn) <= rest.turn_tolerance
    assert float(ctl.velocity(stop.d, 0.0)) == pytest.approx(0.0, abs=rest.speed_tolerance)


def test_to_dict_is_plain_data() -> None:
    doc = closed_loop(fuzzy_speed()).to_dict()
    assert set(doc) == {
        "plant", "steer_kind", "speed_source", "formulas", "rest_point", "turn_with_speed"
    }  # fmt: skip
    assert list(doc["formulas"]) == [
        "V", "Omega", "ddot", "phidot", "Wdot", "Wdot_worst_box", "Wdot_worst_disc"
    ]  # fmt: skip
    assert all(set(f) == {"latex", "text"} for f in doc["formulas"].values())
    assert doc["rest_point"]["holds"] is False and doc["turn_with_speed"] is None
    assert doc["rest_point"]["stops"][0]["d"] == pytest.approx(STOP_AT, abs=1e-9)


def test_unknown_steer_kind_is_refused() -> None:
    with pytest.raises(ValueError, match="steer kind 'rudder'"):
        laws("rudder", False)
    assert laws("turn_rate", True).shown_speed == V_F(d, phi)
    assert laws("heading", False).shown_speed == V


def test_a_turn_rate_command_enters_phidot_as_itself() -> None:
    fis = PAPER.fis
    rate = replace(fis, outputs=(replace(fis.outputs[0], name="omega"),))
    wiring = infer_wiring(rate, {"steer_kind": "turn_rate", "steer_unit": "deg/s"})
    loop = closed_loop(TrackingController(rate, PAPER.params, wiring))
    rule, command = C.velocity_rule(), omega_F(d, phi)
    assert sp.simplify(loop.turn.expr - command) == 0
    assert sp.simplify(loop.phidot.expr - (rule * sp.sin(phi) / d - command + w_t / d)) == 0
    assert sp.simplify(loop.wdot.expr - C.wdot().subs(Omega, command)) == 0
    rest = loop.rest
    assert rest.speed_by_construction and not rest.turn_by_construction
    assert rest.turn.expr == omega_F(d_s, 0) and rest.holds


def test_a_first_order_sugeno_misses_the_rest_point_by_its_linear_term() -> None:
    system = paper_like(1)
    ctl = TrackingController(system, PAPER.params, infer_wiring(system, {}))
    rest = closed_loop(ctl).rest
    # At (2 m, 0) only the rule (middle, f) -> z fires; z's consequent is
    # -0.1 d - 0.01 phi + 0 [deg], so dtheta = -0.2 deg and Omega = K_omega * that.
    expected = PAPER.params.K_omega * math.radians(-0.1 * 2.0)
    assert rest.turn_value == pytest.approx(expected, rel=1e-12)
    assert rest.speed_zero and not rest.turn_zero and not rest.holds
    assert "FAILS" in rest.note
