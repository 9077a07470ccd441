"""How a fuzzy system is wired into the tracking loop: roles, units and signs.

A user's fuzzy system speaks its own language: its inputs may be a distance in
centimetres and a bearing in radians, in either order, beside inputs that play no
part in tracking; its outputs may be a steering command and a forward speed.  A
:class:`Wiring` says which input is the distance ``d`` and which the bearing
``phi``, which output steers (and what kind of command it is) and which, if any,
gives the forward speed, with the unit and sign of each, and the value at which
any other input is held.  It converts between the loop's units (SI: m, rad,
m/s, rad/s; ``phi > 0`` and a positive turn both to the robot's left, as the
conventions in ``docs/design.md`` fix them) and the fuzzy system's.

The three kinds of steering command
-----------------------------------
``heading``
    A heading correction ``dtheta`` (an angle), the paper's: the tracking law
    turns it into ``Omega = K_omega * dtheta``.
``turn_rate``
    The angular velocity ``Omega`` itself (rad/s or deg/s); ``K_omega`` is unused.
``wheel_angle``
    The steering angle ``gamma`` of a car-like robot's front wheel; with the
    bicycle plant, ``Omega = V tan(gamma) / L``.

:func:`infer_wiring` fills in what the user did not declare, from the names and
ranges of the variables and the term names of the rule base, and records each
inference with its reason in :attr:`Wiring.notes`; what it cannot infer is a
:class:`~fuzzytrack.controller.errors.ConfigError` that says what to declare.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.textfile import excerpt, names
from fuzzytrack.controller.units import (
    ANGLE_UNITS,
    DISTANCE_UNITS,
    PER_SI,
    ROLE_KEYS,
    SIDES,
    SPEED_UNITS,
    STEER_KINDS,
    TURN_RATE_UNITS,
)
from fuzzytrack.controller.variable import Variable
from numpy.typing import NDArray

__all__ = [
    "Signal",
    "Wiring",
    "infer_wiring",
    "paper_wiring",
]

Array = NDArray[np.float64]

#: A bearing's range reaches at least this fraction as far on one side of 0 as on the other.
BALANCE = 0.5
#: Largest angle range still read as radians (a little over 2 pi).
_RAD_MAX = 6.3
#: Smallest angle range read as degrees.
_DEG_MIN = 20.0
_DISTANCE_NAMES = ("d", "dist", "distance", "range", "r", "rho", "dis", "error_distance")
_BEARING_NAMES = ("phi", "angle", "bearing", "heading", "theta", "alpha", "psi", "direction")
_SPEED_NAMES = ("v", "speed", "velocity", "vel", "throttle", "linear", "forward", "nu")
_STEER_NAMES = ("steer", "steering", "omega", "turn", "delta", "dtheta", "gamma", "angular", "w")
_LEFT = ("left", "l", "lf", "lb", "lft", "ccw", "izq", "links")
_RIGHT = ("right", "r", "rf", "rb", "rt", "cw", "der", "rechts")


def _tokens(name: str) -> set[str]:
    """Lower-case word pieces of a name (``"turnLeft_big"`` -> turn, left, big)."""
    spaced = re.sub(r"([a-z])([A-Z])", r"\1 \2", name)
    return {t for t in re.split(r"[^a-z0-9]+", spaced.lower()) if t}


@dataclass(frozen=True)
class Signal:
    """One connection between the fuzzy system and the loop.

    Parameters
    ----------
    index : int
        Index of the fuzzy system's input or output (0-based).
    unit : str
        Its unit, a key of the unit table of its role.
    size : float
        One unit in SI (``0.01`` for cm); NaN for ``"nu_R"`` (resolved by the loop).
    sign : int
        ``+1`` or ``-1``: the SI value is ``sign * size * value``.
    """

    index: int
    unit: str
    size: float
    sign: int = 1

    def to_si(self, value: Array) -> Array:
        """A value of the fuzzy system's, in SI, sign applied."""
        return self.sign * self.size * np.asarray(value, dtype=float)

    @property
    def per_si(self) -> float:
        """One SI unit in the signal's unit, sign applied (``180 / pi`` for degrees)."""
        return self.sign * PER_SI.get(self.unit, 1.0 / self.size)

    def from_si(self, value: Array) -> Array:
        """An SI value in the fuzzy system's unit and sign."""
        return self.per_si * np.asarray(value, dtype=float)


@dataclass(frozen=True)
class Wiring:
    """Roles, units and signs of a fuzzy system in the tracking loop.

    Parameters
    ----------
    distance, bearing : Signal
        The inputs that receive ``d`` and ``phi``.  The bearing's sign is ``+1``
        when a positive value means the target is on the robot's left.
    steer : Signal
        The steering output; sign ``+1`` when a positive value turns left.
    steer_kind : str
        One of :data:`STEER_KINDS`.
    speed : Signal or None
        The forward-speed output, or None for the velocity rule of the tracking law.
    held : tuple of (int, float)
        Other inputs and the value each is held at, in its own unit.
    notes : tuple of str
        What was inferred rather than declared, and why (one sentence each).
    """

    distance: Signal
    bearing: Signal
    steer: Signal
    steer_kind: str = "heading"
    speed: Signal | None = None
    held: tuple[tuple[int, float], ...] = ()
    notes: tuple[str, ...] = field(default=(), compare=False, repr=False)

    @property
    def n_inputs(self) -> int:
        """Number of inputs of the fuzzy system."""
        return 2 + len(self.held)

    def fis_inputs(self, d: Array, phi: Array) -> Array:
        """Rows of fuzzy-system inputs for ``d`` [m] and ``phi`` [rad] (1-D, same size).

        Returns
        -------
        ndarray, shape (N, n_inputs)
            In the fuzzy system's units and signs; held inputs at their values.
        """
        x = np.empty((np.size(d), self.n_inputs))
        x[:, self.distance.index] = self.distance.from_si(np.ravel(d))
        x[:, self.bearing.index] = self.bearing.from_si(np.ravel(phi))
        for index, value in self.held:
            x[:, index] = value
        return x

    def describe(self, inputs: tuple[Variable, ...], outputs: tuple[Variable, ...]) -> dict:
        """The wiring as plain data, naming the variables (``[roles]`` keys).

        Parameters
        ----------
        inputs, outputs : tuple of Variable
            The fuzzy system's variables.

        Returns
        -------
        dict
            The keys of :data:`ROLE_KEYS` (``speed`` None when the velocity rule is used).
        """
        side = {1: "left", -1: "right"}
        return {
            "distance": inputs[self.distance.index].name,
            "distance_unit": self.distance.unit,
            "bearing": inputs[self.bearing.index].name,
            "bearing_unit": self.bearing.unit,
            "bearing_sign": side[self.bearing.sign],
            "steer": outputs[self.steer.index].name,
            "steer_kind": self.steer_kind,
            "steer_unit": self.steer.unit,
            "steer_sign": side[self.steer.sign],
            "speed": None if self.speed is None else outputs[self.speed.index].name,
            "speed_unit": None if self.speed is None else self.speed.unit,
            "hold": {inputs[i].name: v for i, v in self.held},
        }


def paper_wiring(angle_unit: str = "deg") -> Wiring:
    """The paper's wiring: inputs (d [m], phi), output dtheta, both angles in ``angle_unit``.

    Parameters
    ----------
    angle_unit : {"deg", "rad"}
        Unit of the angle input and the steering output.

    Returns
    -------
    Wiring
        Distance input 0, bearing input 1, one heading-correction output, signs ``+1``.
    """
    size = ANGLE_UNITS[angle_unit]
    return Wiring(
        Signal(0, "m", 1.0), Signal(1, angle_unit, size), Signal(0, angle_unit, size), "heading"
    )


def _index(key: str, value: Any, variables: tuple[Variable, ...], kind: str, path: str) -> int:
    """A variable named by ``value`` (its name, or its 1-based position)."""
    if isinstance(value, int) and not isinstance(value, bool):
        if 1 <= value <= len(variables):
            return value - 1
        raise ConfigError(
            f"{path}: {key} = {value}: the system has {len(variables)} {kind}s "
            f"(give a name or a number from 1 to {len(variables)})"
        )
    if isinstance(value, str):
        for i, var in enumerate(variables):
            if var.name == value:
                return i
        if value.isdigit():
            return _index(key, int(value), variables, kind, path)
        raise ConfigError(
            f"{path}: {key} = {excerpt(value)} is not an {kind} of the system "
            f"(its {kind}s: {names([v.name for v in variables], quote=True)})"
        )
    raise ConfigError(f"{path}: {key} must be the name or number of an {kind}, got {value!r}")


def _choice(key: str, value: Any, choices: Mapping | tuple, path: str) -> str:
    if value not in choices:
        raise ConfigError(
            f"{path}: {key} = {excerpt(str(value))} is not one of {', '.join(choices)}"
        )
    return value


def _span(var: Variable) -> float:
    return max(abs(var.lo), abs(var.hi))


def _angle_unit(var: Variable, role: str, rate: bool) -> tuple[str, str]:
    """Infer the unit of an angle (or turn-rate) variable from its range."""
    units = TURN_RATE_UNITS if rate else ANGLE_UNITS
    deg, rad = units  # the tables list the degree unit first
    top = _span(var)
    where = f"the {role} '{var.name}' spans [{var.lo:g}, {var.hi:g}]"
    if top <= _RAD_MAX:
        why = "about ±pi" if abs(top - math.pi) < 0.05 else f"at most {_RAD_MAX}"
        return rad, f"{where}, {why}: read as {rad}"
    if top >= _DEG_MIN:
        return deg, f"{where}: read as {deg}"
    raise ConfigError(
        f"the unit of the {role} '{var.name}' cannot be told from its range "
        f"[{var.lo:g}, {var.hi:g}] (between {_RAD_MAX} and {_DEG_MIN}): "
        f"declare it (--{role.split()[0]}-unit or [roles] {role.split()[0]}_unit)"
    )


def _distance_unit(var: Variable) -> tuple[str, str]:
    tokens = _tokens(var.name)
    for unit in ("mm", "cm", "m"):
        if unit in tokens and unit != "m":
            return unit, f"the distance input '{var.name}' is named in {unit}"
    where = f"the distance input '{var.name}' spans [{var.lo:g}, {var.hi:g}]"
    if var.hi <= 100.0:
        return "m", f"{where}: read as metres (a range above 100 would be read as cm)"
    if var.hi <= 5000.0:
        return "cm", f"{where}: read as centimetres (above 100, at most 5000)"
    return "mm", f"{where}: read as millimetres (above 5000)"


def _named(variables: tuple[Variable, ...], words: tuple[str, ...], skip: set[int]) -> list[int]:
    return [i for i, v in enumerate(variables) if i not in skip and _tokens(v.name) & set(words)]


def _pick_inputs(inputs: tuple[Variable, ...], given: dict[str, int]) -> tuple[int, int, str]:
    """Indices of the distance and bearing inputs, and why (empty when declared)."""
    if "distance" in given and "bearing" in given:
        return given["distance"], given["bearing"], ""
    if len(inputs) < 2:
        raise ConfigError(
            f"not a tracking controller: it has {len(inputs)} input "
            f"({names([v.name for v in inputs], quote=True)}), and a tracking controller "
            "needs two, a distance and a bearing"
        )
    if len(inputs) != 2:
        raise ConfigError(
            f"the system has {len(inputs)} input(s) "
            f"({names([v.name for v in inputs], quote=True)}); a tracking controller has a "
            f"distance and a bearing input: declare them (--distance-input, --bearing-input"
            f"{', and --hold NAME=VALUE for the others' if len(inputs) > 2 else ''})"
        )
    if "distance" in given or "bearing" in given:
        known = given.get("distance", given.get("bearing"))
        other = 1 - known
        pair = (known, other) if "distance" in given else (other, known)
        return pair[0], pair[1], "the other input"
    symmetric = [i for i, v in enumerate(inputs) if v.lo < 0 < v.hi]
    nonneg = [i for i, v in enumerate(inputs) if v.lo >= 0]
    if len(nonneg) == 1 and len(symmetric) == 1:
        d, p = nonneg[0], symmetric[0]
        var = inputs[p]
        if min(-var.lo, var.hi) < BALANCE * max(-var.lo, var.hi):
            raise ConfigError(
                f"'{var.name}' spans [{var.lo:g}, {var.hi:g}], not centred on 0 as a bearing "
                "is (0: the target straight ahead, as far to the left as to the right), so "
                "this does not look like a tracking controller; if it is one, declare the "
                "roles (--distance-input, --bearing-input)"
            )
        return (
            d,
            p,
            (
                f"'{inputs[d].name}' is the distance (its range is non-negative) and "
                f"'{var.name}' the bearing (its range spans both signs)"
            ),
        )
    by_name = _named(inputs, _DISTANCE_NAMES, set()), _named(inputs, _BEARING_NAMES, set())
    if len(by_name[0]) == 1 and len(by_name[1]) == 1 and by_name[0] != by_name[1]:
        return by_name[0][0], by_name[1][0], "their names"
    listed = names([v.name for v in inputs], quote=True)
    if len(nonneg) == 2:
        raise ConfigError(
            f"no input is a bearing: the ranges of {listed} are both non-negative (a bearing "
            "spans both signs); if one is a bearing, declare it (--distance-input, "
            "--bearing-input)"
        )
    if len(symmetric) == 2 or (not nonneg and not symmetric):
        raise ConfigError(
            f"which input is the distance cannot be told: the ranges of {listed} both "
            "span both signs (a distance is non-negative); declare them (--distance-input, "
            "--bearing-input)"
        )
    raise ConfigError(
        f"the inputs {names([v.name for v in inputs], quote=True)} do not look like a distance "
        f"(non-negative range) and a bearing (range of both signs): declare them "
        f"(--distance-input, --bearing-input)"
    )


def _pick_outputs(
    outputs: tuple[Variable, ...], given: dict[str, Any]
) -> tuple[int, int | None, str]:
    """Indices of the steering and speed outputs (None: velocity rule), and why."""
    if "speed" in given and given["speed"] is None and given.get("steer") is None:
        # the speed declared absent: only the steering output is left to infer
        steer, _, why = _pick_outputs(outputs, {})
        return steer, None, f"the speed declared 'none' (the velocity rule), the steering by {why}"
    steer = given.get("steer")
    speed = given.get("speed", -1)  # -1: not declared; None: declared absent
    if steer is not None and speed != -1:
        return steer, speed, ""
    if len(outputs) == 1:
        if speed not in (-1, None):
            raise ConfigError("the system has one output: it cannot both steer and set the speed")
        var = outputs[0]
        if steer is None and not var.lo < 0 < var.hi:
            raise ConfigError(
                f"its only output '{var.name}' spans [{var.lo:g}, {var.hi:g}], one sign "
                "only, so it cannot steer both ways (a steering output spans both signs); "
                "if it steers, declare it (--steer-output)"
            )
        return 0, None, "" if steer is not None else "the only output"
    if len(outputs) > 2 and (steer is None or speed == -1):
        raise ConfigError(
            f"the system has {len(outputs)} outputs "
            f"({names([v.name for v in outputs], quote=True)}): declare which steers "
            f"(--steer-output) and which, if any, sets the speed (--speed-output)"
        )
    if steer is not None:
        return steer, 1 - steer, "the other output"
    if speed not in (-1, None):
        return 1 - speed, speed, "the other output"
    symmetric = [i for i, v in enumerate(outputs) if v.lo < 0 < v.hi]
    if not symmetric:
        raise ConfigError(
            f"no output can steer both ways: the ranges of "
            f"{names([v.name for v in outputs], quote=True)} are one-signed (a steering "
            "output spans both signs); if one steers, declare it (--steer-output)"
        )
    steer_named = _named(outputs, _STEER_NAMES, set())
    speed_named = _named(outputs, _SPEED_NAMES, set(steer_named))
    if len(steer_named) == 1 and len(speed_named) == 1 and steer_named == symmetric[:1]:
        return steer_named[0], speed_named[0], "their names"
    if len(symmetric) == 1:
        s = symmetric[0]
        return (
            s,
            1 - s,
            (
                f"'{outputs[s].name}' steers (its range spans both signs) and "
                f"'{outputs[1 - s].name}' sets the speed"
            ),
        )
    raise ConfigError(
        f"which of the outputs {names([v.name for v in outputs], quote=True)} steers cannot "
        f"be told from their names or ranges: declare it (--steer-output, --speed-output)"
    )


def _side(var: Variable) -> int | None:
    """``+1`` if the variable's "left" terms lie at larger values than its "right" ones."""
    left, right = [], []
    for term in var.terms:
        tokens = _tokens(term.name)
        centre = _centre(term, var)
        if tokens & set(_LEFT) and not tokens & set(_RIGHT):
            left.append(centre)
        elif tokens & set(_RIGHT) and not tokens & set(_LEFT):
            right.append(centre)
    if not left or not right or np.mean(left) == np.mean(right):
        return None
    return 1 if np.mean(left) > np.mean(right) else -1


def _centre(term, var: Variable) -> float:
    """The centroid of a term's membership over the universe; for a Sugeno output
    function its constant (a linear one's value where its inputs are 0)."""
    if term.shape in ("constant", "linear"):
        return float(term.params[-1])
    x = np.linspace(var.lo, var.hi, 401)
    mu = np.asarray(term.membership(x), dtype=float)
    return float(np.sum(x * mu) / np.sum(mu)) if np.sum(mu) > 0 else float(np.mean(x))


def _rule_sign(fis, bearing: int, steer: int, bearing_sign: int) -> int | None:
    """The steering sign that makes the rules turn towards a target on the bearing's left.

    The rules whose bearing term lies on the left (by ``bearing_sign``) and whose
    steering term is on one side of zero vote for that side.
    """
    b_var, s_var = fis.inputs[bearing], fis.outputs[steer]
    mid = 0.5 * (s_var.lo + s_var.hi)
    votes = 0
    for rule in fis.rules:
        term_b, term_s = rule.antecedent[bearing], rule.consequent[steer]
        if term_b <= 0 or term_s <= 0:  # don't care or NOT: no side
            continue
        side = np.sign(_centre(b_var.terms[term_b - 1], b_var)) * bearing_sign
        turn = np.sign(_centre(s_var.terms[term_s - 1], s_var) - mid)
        votes += int(side * turn)
    return None if votes == 0 else int(np.sign(votes))


def _sign(key: str, value: Any, path: str) -> int:
    return {"left": 1, "right": -1}[_choice(key, value, SIDES, path)]


def infer_wiring(
    fis, roles: Mapping[str, Any], plant: str = "unicycle", path: str = "roles"
) -> Wiring:
    """The wiring of ``fis``: the declared ``roles``, the rest inferred with reasons.

    Parameters
    ----------
    fis : Mamdani or Sugeno
        The fuzzy system.
    roles : mapping
        Declared roles, keys of :data:`ROLE_KEYS` (missing or None: infer).  Inputs
        and outputs are named or numbered from 1; ``hold`` maps input names to values.
    plant : {"unicycle", "bicycle"}
        The robot; a bicycle steers by a wheel angle.
    path : str
        Where the roles come from, for error messages.

    Returns
    -------
    Wiring
        With :attr:`Wiring.notes` saying what was inferred and why.

    Raises
    ------
    ConfigError
        If a declared role names no variable, two roles share one, or a role cannot be
        inferred (saying which option declares it).
    """
    unknown = sorted(set(roles) - set(ROLE_KEYS))
    if unknown:
        raise ConfigError(f"{path}: unknown role key(s) {names(unknown, quote=True)}")
    roles = {k: v for k, v in roles.items() if v is not None}
    inputs, outputs, notes = fis.inputs, fis.outputs, []
    given = {
        k: _index(k, roles[k], inputs, "input", path)
        for k in ("distance", "bearing")
        if k in roles
    }
    no_speed = roles.get("speed") in ("none", "rule")
    given_out: dict[str, Any] = {
        k: None if k == "speed" and no_speed else _index(k, roles[k], outputs, "output", path)
        for k in ("steer", "speed")
        if k in roles
    }
    d_i, p_i, why = _pick_inputs(inputs, given)
    if why:
        notes.append(
            f"distance input '{inputs[d_i].name}', bearing input '{inputs[p_i].name}': {why}"
        )
    if d_i == p_i:
        raise ConfigError(f"{path}: the distance and the bearing must be different inputs")
    s_i, v_i, why = _pick_outputs(outputs, given_out)
    if why:
        speed_text = (
            f", speed output '{outputs[v_i].name}'" if v_i is not None else ", no speed output"
        )
        notes.append(f"steering output '{outputs[s_i].name}'{speed_text}: {why}")
    if s_i == v_i:
        raise ConfigError(f"{path}: the steering and the speed must be different outputs")
    held = _held(inputs, roles.get("hold", {}), (d_i, p_i), path)

    if "distance_unit" in roles:
        d_unit = _choice("distance_unit", roles["distance_unit"], DISTANCE_UNITS, path)
    else:
        d_unit, why = _distance_unit(inputs[d_i])
        notes.append(why)
    if "bearing_unit" in roles:
        p_unit = _choice("bearing_unit", roles["bearing_unit"], ANGLE_UNITS, path)
    else:
        p_unit, why = _angle_unit(inputs[p_i], "bearing input", rate=False)
        notes.append(why)

    kind = roles.get("steer_kind")
    if kind is None:
        kind = "wheel_angle" if plant == "bicycle" else "heading"
        rate = bool(_tokens(outputs[s_i].name) & {"omega", "rate", "w", "angular"})
        kind = "turn_rate" if rate and plant == "unicycle" else kind
        notes.append(
            f"the steering output '{outputs[s_i].name}' is read as a "
            f"{kind.replace('_', ' ')} command: "
            + (
                "its name says a rate"
                if kind == "turn_rate"
                else "the bicycle plant steers by a wheel angle"
                if plant == "bicycle"
                else "the paper's heading correction; its name suggests a wheel angle "
                "(--plant bicycle --wheelbase L if it is one)"
                if _tokens(outputs[s_i].name) & {"gamma", "delta", "wheel"}
                else "the paper's heading correction (--steer-kind turn_rate if it is Omega)"
            )
        )
    kind = _choice("steer_kind", kind, STEER_KINDS, path)
    if (kind == "wheel_angle") != (plant == "bicycle"):
        raise ConfigError(
            f"{path}: steer_kind = {kind!r} does not fit the {plant} plant "
            "(a bicycle steers by a wheel angle; a unicycle by a heading or turn rate)"
        )
    rate_units = TURN_RATE_UNITS if kind == "turn_rate" else ANGLE_UNITS
    if "steer_unit" in roles:
        s_unit = _choice("steer_unit", roles["steer_unit"], rate_units, path)
    else:
        s_unit, why = _angle_unit(outputs[s_i], "steer output", rate=kind == "turn_rate")
        notes.append(why)

    p_sign = _declared_or_inferred_sign(roles, "bearing_sign", inputs[p_i], "bearing", notes, path)
    if "steer_sign" in roles:
        s_sign = _sign("steer_sign", roles["steer_sign"], path)
    else:
        s_sign = _side(outputs[s_i])
        if s_sign is not None:
            notes.append(
                f"positive '{outputs[s_i].name}' turns {'left' if s_sign > 0 else 'right'}: "
                f"its 'left' terms lie at {'positive' if s_sign > 0 else 'negative'} values"
            )
            towards = _rule_sign(fis, p_i, s_i, p_sign)
            if towards is not None and towards != s_sign:
                notes.append(
                    "read by these names, the rules turn away from the target: a bearing "
                    f"on the left concludes '{outputs[s_i].name}' to the right; if 'left' "
                    "and 'right' mean something else here (a heading error), declare "
                    "--bearing-sign or --steer-sign"
                )
        else:
            s_sign = _rule_sign(fis, p_i, s_i, p_sign)
            if s_sign is not None:
                notes.append(
                    f"positive '{outputs[s_i].name}' turns {'left' if s_sign > 0 else 'right'}: "
                    "its terms name no side, so the rules fix it, assuming the controller "
                    "steers towards the target (rules with a bearing on the left conclude "
                    "that side); declare --steer-sign if it steers away"
                )
            else:
                s_sign = 1
                notes.append(
                    f"positive '{outputs[s_i].name}' is taken to turn left (counter-clockwise): "
                    "neither its terms nor the rules tell; declare --steer-sign otherwise"
                )

    speed = None
    if v_i is not None:
        if "speed_unit" in roles:
            v_unit = _choice("speed_unit", roles["speed_unit"], SPEED_UNITS, path)
        else:
            top = _span(outputs[v_i])
            v_unit = "nu_R" if top <= 1.0 else "m/s" if top <= 20.0 else "cm/s"
            notes.append(
                f"the speed output '{outputs[v_i].name}' spans [{outputs[v_i].lo:g}, "
                f"{outputs[v_i].hi:g}]: read as "
                + ("a fraction of nu_R" if v_unit == "nu_R" else v_unit)
            )
        speed = Signal(v_i, v_unit, SPEED_UNITS[v_unit])
    return Wiring(
        Signal(d_i, d_unit, DISTANCE_UNITS[d_unit]),
        Signal(p_i, p_unit, ANGLE_UNITS[p_unit], p_sign),
        Signal(s_i, s_unit, rate_units[s_unit], s_sign),
        kind,
        speed,
        held,
        tuple(notes),
    )


def _declared_or_inferred_sign(
    roles: Mapping[str, Any], key: str, var: Variable, role: str, notes: list[str], path: str
) -> int:
    if key in roles:
        return _sign(key, roles[key], path)
    sign = _side(var)
    if sign is None:
        notes.append(
            f"a positive {role} '{var.name}' is taken to mean the target is on the robot's "
            f"left: its terms name no side; declare --{role}-sign otherwise"
        )
        return 1
    notes.append(
        f"a positive {role} '{var.name}' means the target is on the robot's "
        f"{'left' if sign > 0 else 'right'}: its 'left' terms lie at "
        f"{'positive' if sign > 0 else 'negative'} values"
    )
    return sign


def _held(
    inputs: tuple[Variable, ...], hold: Any, used: tuple[int, int], path: str
) -> tuple[tuple[int, float], ...]:
    if not isinstance(hold, Mapping):
        raise ConfigError(f"{path}: hold must map input names to values, got {hold!r}")
    values = {}
    for name, value in hold.items():
        i = _index(f"hold.{name}", name, inputs, "input", path)
        if i in used:
            raise ConfigError(f"{path}: hold.{name}: '{inputs[i].name}' already has a role")
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            raise ConfigError(f"{path}: hold.{name} must be a finite number, got {value!r}")
        values[i] = float(value)
    missing = [inputs[i].name for i in range(len(inputs)) if i not in used and i not in values]
    if missing:
        raise ConfigError(
            f"{path}: the input(s) {names(missing, quote=True)} have no role in tracking: "
            "hold each at a value (--hold NAME=VALUE or [roles] hold = { NAME = VALUE })"
        )
    return tuple(sorted(values.items()))
