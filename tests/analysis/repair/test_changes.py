"""A repair's changes in words: each kind of change, no change, a user's names and units."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest
from fuzzytrack.analysis.repair.changes import describe_changes
from fuzzytrack.controller.config import Config, default_config, load_fis_config
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.variable import Term

CORPUS = Path(__file__).parents[2] / "corpus"


def _with_fis(config: Config, **changes) -> Config:
    fis = dataclasses.replace(config.fis, **changes)
    return Config(dataclasses.replace(config.controller, fis=fis), "repaired")


def _rule_index(config: Config, distance: str, angle: str) -> int:
    d, phi = config.fis.inputs
    key = (d.term_index(distance) + 1, phi.term_index(angle) + 1)
    return next(i for i, r in enumerate(config.fis.rules) if r.antecedent == key)


def _concluding(config: Config, rules: dict[tuple[str, str], str]) -> Config:
    """``config`` with the rules ``(distance, angle)`` concluding the named steering sets."""
    new = list(config.fis.rules)
    out = config.fis.outputs[0]
    for (distance, angle), steer in rules.items():
        i = _rule_index(config, distance, angle)
        new[i] = dataclasses.replace(new[i], consequent=(out.term_index(steer) + 1,))
    return _with_fis(config, rules=tuple(new))


def _with_term(config: Config, kind: str, var: int, term: Term) -> Config:
    variables = list(getattr(config.fis, kind))
    v = variables[var]
    terms = tuple(term if t.name == term.name else t for t in v.terms)
    variables[var] = dataclasses.replace(v, terms=terms)
    return _with_fis(config, **{kind: tuple(variables)})


def test_equal_controllers_have_no_changes_whatever_their_sources():
    config = default_config()
    assert describe_changes(config, config) == ()
    assert describe_changes(config, Config(config.controller, "elsewhere.toml")) == ()


def test_the_hand_repair_is_one_mirror_pair_said_once():
    config = default_config()
    repaired = _concluding(config, {("far", "rf"): "r", ("far", "lf"): "l"})
    assert describe_changes(config, repaired) == (
        "rules (far, rf) and (far, lf): z -> r and z -> l",
    )


def test_a_change_without_its_mirror_image_is_said_alone():
    config = default_config()
    repaired = _concluding(config, {("far", "rf"): "r", ("far", "lf"): "vl"})
    assert describe_changes(config, repaired) == (
        "rule (far, rf): z -> r",
        "rule (far, lf): z -> vl",
    )
    assert describe_changes(config, _concluding(config, {("near", "f"): "l"})) == (
        "rule (near, f): z -> l",
    )


def test_a_rule_weight_an_added_and_a_removed_rule():
    config = default_config()
    rules = list(config.fis.rules)
    i = _rule_index(config, "middle", "r")
    rules[i] = dataclasses.replace(rules[i], weight=0.5)
    removed = rules.pop(_rule_index(config, "near", "rb"))
    rules.append(Rule((-3, 4), (3,)))
    changes = describe_changes(config, _with_fis(config, rules=tuple(rules)))
    assert changes == (
        "rule (near, rb) -> vr: removed",
        "rule (middle, r): weight 1 -> 0.5",
        "rule (not far, f) -> z: added",
    )
    assert removed.consequent == (1,)


def test_membership_parameters_are_named_by_their_role_in_the_variables_unit():
    config = default_config()
    repaired = _with_term(config, "outputs", 0, Term("r", "trimf", (-30.0, -21.0, 0.0)))
    repaired = _with_term(repaired, "inputs", 0, Term("far", "trapmf", (2.0, 3.1, 20.0, 20.0)))
    repaired = _with_term(repaired, "inputs", 0, Term("near", "trapmf", (0.0, 0.0, 0.7, 2.0)))
    repaired = _with_term(repaired, "inputs", 1, Term("r", "trimf", (-140.0, -90.0, -40.0)))
    assert describe_changes(config, repaired) == (
        "input set near: shoulder 0.5 m -> 0.7 m",
        "input set far: shoulder 3.5 m -> 3.1 m",
        "input set r: left foot -135 deg -> -140 deg",
        "input set r: right foot -45 deg -> -40 deg",
        "output set r: peak -15 deg -> -21 deg",
    )


def test_a_shared_breakpoint_and_a_mirrored_move_are_said_once():
    config = default_config()
    d, phi = config.fis.inputs
    moved_d = [Term(t.name, t.shape, [1.5 if p == 2.0 else p for p in t.params]) for t in d.terms]
    moved_phi = [
        Term(t.name, t.shape, [math.copysign(70.0, p) if abs(p) == 90.0 else p for p in t.params])
        for t in phi.terms
    ]
    inputs = (
        dataclasses.replace(d, terms=tuple(moved_d)),
        dataclasses.replace(phi, terms=tuple(moved_phi)),
    )
    assert describe_changes(config, _with_fis(config, inputs=inputs)) == (
        "input d: 2 m -> 1.5 m (foot of near, peak of middle, foot of far)",
        "input phi: ±90 deg -> ±70 deg (foot of rb, peak of r, left foot of rf, and their "
        "mirror images)",
    )


def test_a_shape_change_and_a_tiny_move_are_told_apart():
    config = default_config()
    repaired = _with_term(config, "outputs", 0, Term("z", "trapmf", (-15.0, -1.0, 1.0, 15.0)))
    repaired = _with_term(repaired, "outputs", 0, Term("l", "trimf", (0.0, 15.000001, 30.0)))
    assert describe_changes(config, repaired) == (
        "output set z: trimf [-15 0 15] deg -> trapmf [-15 -1 1 15] deg",
        "output set l: peak 15 deg -> 15.000001 deg",
    )


def test_methods_ranges_and_the_value_where_no_rule_fires():
    config = default_config()
    d = dataclasses.replace(config.fis.inputs[0], hi=25.0)
    repaired = _with_fis(
        config,
        defuzz_method="bisector",
        and_method="prod",
        inputs=(d, config.fis.inputs[1]),
        defaults=(0.0,),
    )
    assert describe_changes(config, repaired) == (
        "AND method: min -> prod",
        "defuzzification: centroid -> bisector",
        "input d: range [0, 20] m -> [0, 25] m",
        "output dtheta: value where no rule fires NaN -> 0 deg",
    )


def test_tracking_gains_and_robot_parameters_with_their_units():
    config = default_config()
    repaired = config.with_params(K_omega=2.6, b=0.6, nu_T=0.4)
    assert describe_changes(config, repaired) == (
        "nu_T: 0.5 -> 0.4 m/s",
        "K_omega: 2 -> 2.6 1/s",
        "b: 1 -> 0.6 m",
    )


def test_rule_and_parameter_changes_come_together_in_order():
    config = default_config()
    repaired = _concluding(config, {("far", "rf"): "r", ("far", "lf"): "l"}).with_params(b=0.6)
    repaired = _with_term(repaired, "outputs", 0, Term("r", "trimf", (-30.0, -21.0, 0.0)))
    assert describe_changes(config, repaired) == (
        "output set r: peak -15 deg -> -21 deg",
        "rules (far, rf) and (far, lf): z -> r and z -> l",
        "b: 1 -> 0.6 m",
    )


@pytest.fixture
def user_fis() -> Config:
    """A user's system: bearing ``t`` [rad] first, distance ``d`` [m], outputs ``v``, ``w``."""
    return load_fis_config(CORPUS / "wentaobi_ts.fis")


def test_a_users_names_and_units(user_fis):
    config = user_fis
    rules = list(config.fis.rules)
    # rule 4: IF t is ln THEN w is lp -> p
    assert rules[3].antecedent == (1, 0) and rules[3].consequent == (0, 5)
    rules[3] = dataclasses.replace(rules[3], consequent=(0, 4))
    repaired = _with_fis(config, rules=tuple(rules))
    repaired = _with_term(repaired, "inputs", 1, Term("m", "trimf", (2.5, 4.5, 7.5)))
    repaired = _with_term(repaired, "outputs", 1, Term("z", "trimf", (-0.7, 0.0, 0.7)))
    changes = describe_changes(config, repaired)
    assert changes == (
        "input set m: peak 5 m -> 4.5 m",
        "output w: ±0.7854 rad/s -> ±0.7 rad/s (left foot of z, and its mirror image)",
        "rule (ln, any): w lp -> p",
    )


def test_a_users_robot_and_wiring():
    config = load_fis_config(
        CORPUS / "auvsl_controller.fis", robot={"plant": "bicycle", "wheelbase": 0.5}
    )
    ctl = config.controller
    steer = dataclasses.replace(ctl.wiring.steer, sign=-ctl.wiring.steer.sign)
    wiring = dataclasses.replace(ctl.wiring, steer_kind="heading", steer=steer)
    unicycle = dataclasses.replace(ctl, plant="unicycle", wheelbase=float("nan"), wiring=wiring)
    assert describe_changes(config, Config(unicycle, "repaired")) == (
        "robot: bicycle (wheelbase 0.5 m) -> unicycle",
        "wiring steer_kind: wheel_angle -> heading",
        "wiring steer_sign: right -> left",
    )
