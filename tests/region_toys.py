"""Small tracking controllers with known behaviour, for the region-analysis tests.

* :func:`zero_controller`: one rule, a symmetric output set: ``Omega_F = 0``
  exactly, so the Lyapunov derivatives are known in closed form.
* :func:`step_gain_controller`: the gain ``k = Omega_F / phi`` drops by a factor
  of about 20 within 5 cm at ``d = 5 m``: a cubic spline through a coarse grid
  of ``k`` overshoots below zero there.
"""

from __future__ import annotations

from dataclasses import replace

from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.roles import infer_wiring
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.tracking import TrackingController
from fuzzytrack.controller.variable import Term, Variable


def _system(d_terms, phi_terms, out_terms, rules) -> Mamdani:
    inputs = (
        Variable("d", 0.0, 20.0, tuple(d_terms)),
        Variable("phi", -180.0, 180.0, tuple(phi_terms)),
    )
    output = Variable("dtheta", -45.0, 45.0, tuple(out_terms))
    return Mamdani(inputs, (output,), tuple(rules), name="toy")


def zero_controller(**params) -> TrackingController:
    """``Omega_F = 0`` everywhere; tracking parameters of the default, with ``params``."""
    fis = _system(
        [Term("all", "trapmf", (0.0, 0.0, 20.0, 20.0))],
        [Term("all", "trapmf", (-180.0, -180.0, 180.0, 180.0))],
        [Term("z", "trimf", (-15.0, 0.0, 15.0))],
        [Rule((1, 1), (1,))],
    )
    base = default_config().params
    return TrackingController(fis, replace(base, **params), "deg")


def step_gain_controller() -> TrackingController:
    """A pursuit law whose gain jumps down at ``d = 5 m`` (see the module docstring)."""
    fis = _system(
        [
            Term("near", "trapmf", (0.0, 0.0, 5.0, 5.05)),
            Term("far", "trapmf", (5.0, 5.05, 20.0, 20.0)),
        ],
        [
            Term("n", "trapmf", (-180.0, -180.0, -180.0, 0.0)),
            Term("z", "trimf", (-180.0, 0.0, 180.0)),
            Term("p", "trapmf", (0.0, 180.0, 180.0, 180.0)),
        ],
        [
            Term("R", "trimf", (-45.0, -40.0, -30.0)),
            Term("r", "trimf", (-4.0, -2.0, 0.0)),
            Term("z", "trimf", (-2.0, 0.0, 2.0)),
            Term("l", "trimf", (0.0, 2.0, 4.0)),
            Term("L", "trimf", (30.0, 40.0, 45.0)),
        ],
        [
            Rule((1, 3), (5,)),
            Rule((1, 1), (1,)),
            Rule((2, 3), (4,)),
            Rule((2, 1), (2,)),
            Rule((1, 2), (3,)),
            Rule((2, 2), (3,)),
        ],
    )
    return TrackingController(fis, default_config().params, "deg")


#: A fuzzy speed output in units of ``nu_R``: back off when near, stop around ``d_s``,
#: drive when far, slowly when the target is behind (its speed depends on ``phi``).
SPEED = Variable(
    "speed",
    -1.0,
    1.0,
    (
        Term("back", "trapmf", (-1.0, -1.0, -0.9, -0.5)),
        Term("stop", "trimf", (-0.3, 0.0, 0.3)),
        Term("slow", "trimf", (0.0, 0.3, 0.6)),
        Term("go", "trapmf", (0.5, 0.9, 1.0, 1.0)),
    ),
)


def _speed_term(rule: Rule) -> int:
    """The speed consequent of a rule of the paper's system, by its antecedents."""
    d_term, phi_term = rule.antecedent
    if d_term == 3:  # far
        return 3 if phi_term in (1, 7) else 4  # slow with the target behind
    return 1 if d_term == 1 else 2  # near: back; middle: stop


def fuzzy_speed_system() -> Mamdani:
    """The paper's system with the second output :data:`SPEED` (a fuzzy speed, nu_R)."""
    fis = default_config().fis
    rules = tuple(replace(r, consequent=(*r.consequent, _speed_term(r))) for r in fis.rules)
    outputs = (*fis.outputs, SPEED)
    return replace(fis, outputs=outputs, rules=rules, defaults=(), name="fuzzy_speed")


def fuzzy_speed_controller() -> TrackingController:
    """The paper's steering with :data:`SPEED` as its linear velocity ``V = nu_R * speed``."""
    fis = fuzzy_speed_system()
    wiring = infer_wiring(fis, {"speed": "speed", "speed_unit": "nu_R"})
    return TrackingController(fis, default_config().params, wiring)


#: Wheelbase of :func:`bicycle_controller` [m].
WHEELBASE = 0.5


def bicycle_system() -> Mamdani:
    """The paper's system with its output read as a front-wheel angle ``gamma`` [deg]."""
    fis = default_config().fis
    return replace(fis, outputs=(replace(fis.outputs[0], name="gamma"),), name="car")


def bicycle_controller() -> TrackingController:
    """A car-like robot: ``Omega = V tan(gamma) / L``, ``V`` the velocity rule."""
    fis = bicycle_system()
    wiring = infer_wiring(fis, {}, plant="bicycle")
    return TrackingController(fis, default_config().params, wiring, "bicycle", WHEELBASE)
