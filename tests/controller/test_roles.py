"""The wiring of a fuzzy system into the loop: roles, units and signs, declared or inferred.

The strongest check is invariance: the paper's system rewritten in other units,
signs and input orders, wired by inference, gives the loop the same ``Omega_F``
and ``V`` as the paper's own (to rounding of the unit conversions).
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.controller.config import default_config, load_config, load_fis_config
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.fis import write_fis
from fuzzytrack.controller.roles import infer_wiring, paper_wiring
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.tracking import TrackingController
from fuzzytrack.controller.variable import Term, Variable

PAPER = default_config()
RNG = np.random.default_rng(7)
D = RNG.uniform(0.2, 19.0, 400)
PHI = RNG.uniform(-math.pi, math.pi, 400)


def scaled(var: Variable, factor: float, name: str | None = None) -> Variable:
    """``var`` in a unit ``factor`` times smaller (a negative factor mirrors it)."""
    lo, hi = sorted((var.lo * factor, var.hi * factor))
    terms = []
    for t in var.terms:
        p = [x * factor for x in t.params]
        terms.append(Term(t.name, t.shape, tuple(p[::-1] if factor < 0 else p)))
    return Variable(name or var.name, lo, hi, tuple(terms))


def rewritten(
    *,
    d_factor: float = 1.0,
    angle_factor: float = 1.0,
    steer_factor: float = 1.0,
    swap: bool = False,
    speed: Variable | None = None,
) -> Mamdani:
    """The paper's system in other units/signs, inputs swapped, with an optional speed output."""
    fis = PAPER.fis
    d, phi = fis.inputs
    inputs = (scaled(d, d_factor), scaled(phi, angle_factor))
    rules = fis.rules
    if swap:
        inputs = inputs[::-1]
        rules = tuple(replace(r, antecedent=r.antecedent[::-1]) for r in rules)
    outputs = (scaled(fis.outputs[0], steer_factor),)
    if speed is not None:
        outputs += (speed,)
        rules = tuple(replace(r, consequent=(*r.consequent, 1)) for r in rules)
    return replace(fis, inputs=inputs, outputs=outputs, rules=rules, defaults=())


def wired(fis: Mamdani, **roles) -> TrackingController:
    return TrackingController(fis, PAPER.params, infer_wiring(fis, roles))


def test_the_paper_system_is_wired_as_the_paper() -> None:
    wiring = infer_wiring(PAPER.fis, {})
    assert wiring == paper_wiring("deg")
    notes = " ".join(wiring.notes)
    assert "read as deg" in notes and "'l'" not in notes and "its 'left' terms" in notes


@pytest.mark.parametrize(
    ("case", "changes", "units"),
    [
        ("radians", {"angle_factor": math.pi / 180, "steer_factor": math.pi / 180}, "rad"),
        ("centimetres", {"d_factor": 100.0}, "cm"),
        ("bearing positive to the right", {"angle_factor": -1.0}, "deg"),
        ("steering positive to the right", {"steer_factor": -1.0}, "deg"),
        ("inputs swapped", {"swap": True}, "deg"),
    ],
)
def test_rewritten_paper_system_gives_the_same_loop(case, changes, units) -> None:
    ctl = wired(rewritten(**changes))
    expected = PAPER.controller.omega(D, PHI)
    assert np.allclose(ctl.omega(D, PHI), expected, rtol=1e-9, atol=1e-12), case
    assert ctl.wiring.bearing.unit == units or ctl.wiring.distance.unit == units
    assert ctl.distance_range == pytest.approx(PAPER.controller.distance_range)


def test_inference_says_why() -> None:
    rad = infer_wiring(rewritten(angle_factor=math.pi / 180, steer_factor=math.pi / 180), {})
    assert any("about ±pi: read as rad" in note for note in rad.notes)
    right = infer_wiring(rewritten(angle_factor=-1.0), {})
    assert right.bearing.sign == -1
    assert any("target is on the robot's right" in note for note in right.notes)
    swapped = infer_wiring(rewritten(swap=True), {})
    assert (swapped.distance.index, swapped.bearing.index) == (1, 0)
    assert any("non-negative" in note for note in swapped.notes)


def test_declared_roles_win_over_inference() -> None:
    fis = rewritten(angle_factor=-1.0)
    declared = infer_wiring(fis, {"bearing_sign": "left", "distance_unit": "cm"})
    assert declared.bearing.sign == 1 and declared.distance.unit == "cm"
    assert not any(note.startswith("a positive bearing") for note in declared.notes)
    assert any("the rules turn away from the target" in note for note in declared.notes)


def test_steering_sign_from_the_rules_when_its_terms_name_no_side() -> None:
    fis = PAPER.fis
    out = fis.outputs[0]
    anonymous = replace(
        out, terms=tuple(replace(t, name=f"s{k}") for k, t in enumerate(out.terms))
    )
    for factor, sign in ((1.0, 1), (-1.0, -1)):
        system = replace(fis, outputs=(scaled(anonymous, factor),))
        wiring = infer_wiring(system, {})
        assert wiring.steer.sign == sign
        assert any("the rules fix it" in note for note in wiring.notes)


SPEED = Variable("speed", 0.0, 1.0, (Term("go", "trimf", (0.0, 1.0, 1.0)),))


def test_two_outputs_a_fuzzy_speed() -> None:
    fis = rewritten(speed=SPEED)
    wiring = infer_wiring(fis, {})
    assert (wiring.steer.index, wiring.speed.index, wiring.speed.unit) == (0, 1, "nu_R")
    ctl = TrackingController(fis, PAPER.params, wiring)
    x = wiring.fis_inputs(D, PHI)
    assert np.array_equal(ctl.velocity(D, PHI), PAPER.params.nu_R * fis.evaluate(x)[:, 1])
    values = ctl.values(D, PHI)
    assert np.array_equal(values.omega, PAPER.controller.omega(D, PHI))
    assert np.array_equal(values.velocity, ctl.velocity(D, PHI))
    assert ctl.speed_limit == PAPER.params.nu_R and not ctl.uses_speed_rule


@pytest.mark.parametrize("declared", ["none", "rule"])
def test_a_speed_declared_absent_leaves_the_velocity_rule(declared: str) -> None:
    fis = rewritten(speed=SPEED)
    wiring = infer_wiring(fis, {"speed": declared})
    assert (wiring.steer.index, wiring.speed) == (0, None)
    assert any("velocity rule" in note for note in wiring.notes)
    ctl = TrackingController(fis, PAPER.params, wiring)
    assert ctl.uses_speed_rule
    assert np.array_equal(ctl.omega(D, PHI), PAPER.controller.omega(D, PHI))


def test_bicycle_turns_at_v_tan_gamma_over_l() -> None:
    fis = PAPER.fis
    wheel = replace(fis, outputs=(replace(fis.outputs[0], name="gamma"),))
    wiring = infer_wiring(wheel, {}, plant="bicycle")
    assert wiring.steer_kind == "wheel_angle"
    ctl = TrackingController(wheel, PAPER.params, wiring, "bicycle", 0.5)
    gamma = np.radians(wheel.evaluate(wiring.fis_inputs(D, PHI))[:, 0])
    V = ctl.velocity(D, PHI)
    assert np.allclose(ctl.omega(D, PHI), V * np.tan(gamma) / 0.5, rtol=1e-12, atol=1e-15)
    assert ctl.omega_limit == pytest.approx(1.0 * math.tan(math.radians(45)) / 0.5)
    with pytest.raises(ConfigError, match="does not fit the unicycle plant"):
        TrackingController(wheel, PAPER.params, wiring)
    wide = replace(wheel, outputs=(scaled(wheel.outputs[0], 2.5),))
    with pytest.raises(ConfigError, match="wheel angle must stay below 90 deg"):
        TrackingController(wide, PAPER.params, infer_wiring(wide, {}, "bicycle"), "bicycle", 0.5)


def test_what_cannot_be_inferred_is_asked_for() -> None:
    phi = PAPER.fis.inputs[1]
    ambiguous = replace(PAPER.fis, inputs=(PAPER.fis.inputs[0], scaled(phi, 10 / 180)))
    with pytest.raises(
        ConfigError, match=r"cannot be told from its range \[-10, 10\].*declare it"
    ):
        infer_wiring(ambiguous, {})
    with pytest.raises(ConfigError, match=r"'nope' is not an input of the system \(its inputs"):
        infer_wiring(PAPER.fis, {"distance": "nope"})
    with pytest.raises(ConfigError, match="must be different inputs"):
        infer_wiring(PAPER.fis, {"distance": 1, "bearing": 1})
    with pytest.raises(ConfigError, match=r"unknown role key\(s\) 'bearing_units'"):
        infer_wiring(PAPER.fis, {"bearing_units": "deg"})


def test_a_one_input_system_is_refused_with_a_reason() -> None:
    d = PAPER.fis.inputs[0]
    one = Mamdani((d,), PAPER.fis.outputs, (Rule((1,), (1,)),), name="tank")
    with pytest.raises(ConfigError, match=r"not a tracking controller: it has 1 input \('d'\)"):
        infer_wiring(one, {})


def test_toml_roles_and_bicycle(tmp_path: Path) -> None:
    fis = rewritten(angle_factor=math.pi / 180, steer_factor=math.pi / 180, d_factor=100.0)
    write_fis(fis, tmp_path / "car.fis")
    (tmp_path / "car.toml").write_text(
        '[robot]\nplant = "bicycle"\nwheelbase = 0.4\n'
        '[fuzzy]\nfis = "car.fis"\n'
        '[roles]\nsteer_kind = "wheel_angle"\ndistance_unit = "cm"\n'
    )
    cfg = load_config(tmp_path / "car.toml")
    ctl = cfg.controller
    assert (ctl.plant, ctl.wheelbase, ctl.wiring.distance.unit) == ("bicycle", 0.4, "cm")
    assert cfg.describe()["roles"]["steer_kind"] == "wheel_angle"
    assert not any("distance" in note and "unit" in note for note in cfg.inferred)
    flags = load_fis_config(tmp_path / "car.fis", robot={"plant": "bicycle", "wheelbase": 0.4})
    assert flags.controller == ctl
    (tmp_path / "bad.toml").write_text('[robot]\nplant = "bicycle"\n[fuzzy]\nfis = "car.fis"\n')
    with pytest.raises(
        ConfigError, match=r"bad\.toml: plant = \"bicycle\" needs robot\.wheelbase"
    ):
        load_config(tmp_path / "bad.toml")
    (tmp_path / "paper.toml").write_text("[roles]\nsteer_sign = 'right'\n")
    with pytest.raises(
        ConfigError, match=r"\[roles\] applies to a fuzzy system read from a \.fis"
    ):
        load_config(tmp_path / "paper.toml")


def test_a_safe_distance_outside_the_distance_range_is_a_warning() -> None:
    d, phi = PAPER.fis.inputs
    short = replace(PAPER.fis, inputs=(scaled(d, 0.25), phi))  # d in [0, 5] m
    ctl = TrackingController(short, PAPER.params, infer_wiring(short, {}))
    config = replace(PAPER, controller=ctl, source="short.fis")
    assert ctl.distance_range == (0.0, 5.0)
    assert PAPER.warnings == ()
    assert config.warnings == ()
    far = replace(config, controller=replace(ctl, params=replace(PAPER.params, d_s=6.0)))
    (warning,) = far.warnings
    assert "d_s = 6 m lies outside the distance input's range [0, 5] m" in warning


def test_a_fuzzy_speed_slower_than_the_target_is_a_warning() -> None:
    fis = rewritten(speed=SPEED)  # V up to 1 nu_R = 1 m/s
    wiring = infer_wiring(fis, {"speed_unit": "cm/s"})  # read as cm/s: at most 0.01 m/s
    slow = replace(PAPER, controller=TrackingController(fis, PAPER.params, wiring))
    (warning,) = slow.warnings
    assert "reaches at most 0.01 m/s, no faster than the target (nu_T = 0.5 m/s)" in warning
    fast = replace(PAPER, controller=TrackingController(fis, PAPER.params, infer_wiring(fis, {})))
    assert fast.warnings == ()
