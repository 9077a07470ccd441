"""A repair's changes in words: what differs between two configurations.

:func:`describe_changes` compares an original configuration with its repair and
says each difference once, in the user's names and units:

* rules, named by their antecedent's term names, input by input (``rule (far,
  rf): z -> r``); two changes that are each other's left-right mirror image are
  said together (``rules (far, rf) and (far, lf): z -> r and z -> l``); rules
  only one system has are said added or removed;
* membership functions, one parameter at a time, by the parameter's role in its
  shape (``output set r: peak -15 deg -> -21 deg``, ``input set far: shoulder
  3.5 m -> 3.1 m``) in the unit of the variable's role in the loop (deg or rad
  for the bearing and the steering, m or cm for the distance; none for an input
  held at a value); a value several terms share that moves as one is said once
  (``input d: 2 m -> 1.5 m (foot of near, peak of middle, foot of far)``), and so
  is a move together with its mirror image about 0 (``input phi: ±90 deg ->
  ±70 deg (peak of r, and their mirror images)``);
* ranges, the methods (AND, OR, implication, aggregation, defuzzification) and
  the value where no rule fires;
* the tracking law's and the robot's parameters with their units
  (``K_omega: 2 -> 2.6 1/s``), the robot model, and the wiring.

Numbers are written with four significant digits, or more where four would
show two different numbers alike.  Mirror images of terms are the paper's
(:data:`fuzzytrack.controller.paper.MIRROR_ANGLE`,
:data:`~fuzzytrack.controller.paper.MIRROR_STEERING`) where a variable has the
paper's term names, else the reflection of a term's shape about zero in the
original system.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import fields
from typing import Any

from fuzzytrack.controller.config import Config
from fuzzytrack.controller.paper import MIRROR_ANGLE, MIRROR_STEERING
from fuzzytrack.controller.tracking import TrackingParams
from fuzzytrack.controller.variable import Term, Variable

__all__ = ["PARAM_UNITS", "describe_changes"]

#: Unit of each tracking and robot parameter (:class:`TrackingParams`).
PARAM_UNITS: dict[str, str] = {
    "d_s": "m",
    "nu_R": "m/s",
    "nu_T": "m/s",
    "K_omega": "1/s",
    "b": "m",
    "T": "s",
    "r_w": "m",
    "l": "m",
    "wheel_speed_max": "rad/s",
}

#: The methods of a fuzzy system, as a person names them.
_METHODS = (
    ("and_method", "AND method"),
    ("or_method", "OR method"),
    ("imp_method", "implication"),
    ("agg_method", "aggregation"),
    ("defuzz_method", "defuzzification"),
)

#: The parameters' roles in the piecewise-linear shapes, in MATLAB order.
_TRIMF = ("left foot", "peak", "right foot")
_TRAPMF = ("left foot", "left shoulder", "right shoulder", "right foot")
#: ... and in the smooth shapes with a centre and a width.
_SMOOTH = {
    "gaussmf": ("width", "centre"),
    "gbellmf": ("width", "slope", "centre"),
    "sigmf": ("slope", "centre"),
    "smf": ("foot", "shoulder"),
    "zmf": ("shoulder", "foot"),
}

#: Most significant digits a number is written with.
_MAX_DIGITS = 17


def _number(value: float, other: float | None = None) -> str:
    """``value`` with four significant digits, more where ``other`` would look the same."""
    if value is None or not math.isfinite(value):
        return str(value)
    for digits in range(4, _MAX_DIGITS + 1):
        text = format(value, f".{digits}g")
        if other is None or not math.isfinite(other) or text != format(other, f".{digits}g"):
            return text
    return text


def _pair(before: float, after: float, unit: str | None, *, once: bool = False) -> str:
    """``"-15 deg -> -21 deg"``; ``"2 -> 2.6 1/s"`` with ``once``; no unit: ``"2 -> 2.6"``."""
    suffix = f" {unit}" if unit else ""
    first = "" if once and math.isfinite(after) else suffix
    return f"{_number(before, after)}{first} -> {_number(after, before)}{suffix}".replace(
        f"nan{suffix}", "NaN"
    )


def _units(config: Config) -> tuple[list[str | None], list[str | None]]:
    """The unit of each input and each output of ``config``'s fuzzy system, by its role."""
    wiring = config.controller.wiring
    inputs: list[str | None] = [None] * len(config.fis.inputs)
    outputs: list[str | None] = [None] * len(config.fis.outputs)
    inputs[wiring.distance.index] = wiring.distance.unit
    inputs[wiring.bearing.index] = wiring.bearing.unit
    outputs[wiring.steer.index] = wiring.steer.unit
    if wiring.speed is not None:
        outputs[wiring.speed.index] = wiring.speed.unit
    return inputs, outputs


def _roles(term: Term, var: Variable) -> tuple[str, ...]:
    """What each parameter of ``term`` is, in words (``"peak"``, ``"shoulder"``)."""
    if term.shape == "trimf":
        return _TRIMF
    if term.shape == "trapmf":
        a, b, c, d = term.params
        if a == b == var.lo:  # a left shoulder term: its left side is the range's end
            return ("start", "start", "shoulder", "foot")
        if c == d == var.hi:
            return ("foot", "shoulder", "end", "end")
        return _TRAPMF
    if term.shape in _SMOOTH:
        return _SMOOTH[term.shape]
    return tuple(f"parameter {i}" for i in range(1, len(term.params) + 1))


def _term_changes(
    kind: str, before: Term, after: Term, var: Variable, unit: str | None
) -> tuple[list[str], list[tuple[float, float, str]]]:
    """A term's shape change in words, or the moves of its parameters.

    Returns
    -------
    (list of str, list of (old, new, what))
        ``what`` is ``"peak of r"``.
    """
    if before.shape != after.shape or len(before.params) != len(after.params):
        shown = " ".join(_number(p) for p in before.params)
        new = " ".join(_number(p) for p in after.params)
        suffix = f" {unit}" if unit else ""
        return [
            f"{kind} set {before.name}: {before.shape} [{shown}]{suffix} -> "
            f"{after.shape} [{new}]{suffix}"
        ], []
    roles = _roles(before, var)
    if len(set(roles)) < len(roles):  # a shoulder term's end points: name them by number
        roles = tuple(
            f"{role} ({i})" if roles.count(role) > 1 else role for i, role in enumerate(roles, 1)
        )
    return [], [
        (p, q, f"{role} of {before.name}")
        for role, p, q in zip(roles, before.params, after.params, strict=True)
        if p != q
    ]


def _moves_text(
    kind: str, var: Variable, moves: list[tuple[float, float, str]], unit: str | None
) -> list[str]:
    """Parameter moves in words: one per term parameter, a value several terms share said
    once, and a move with its mirror image about 0 (``±90 deg -> ±69.77 deg``) too."""
    groups: dict[tuple[float, float], list[str]] = {}
    for old, new, what in moves:
        groups.setdefault((old, new), []).append(what)
    out, said = [], set()
    suffix = f" {unit}" if unit else ""
    for (old, new), whats in groups.items():
        if (old, new) in said:
            continue
        twin = (-old, -new)
        if old < 0 and new < 0 and twin in groups:
            said.add(twin)
            uses = ", ".join(whats)
            out.append(
                f"{kind} {var.name}: ±{_number(-old, -new)}{suffix} -> ±{_number(-new, -old)}"
                f"{suffix} ({uses}, and {'its' if len(whats) == 1 else 'their'} mirror "
                f"image{'' if len(whats) == 1 else 's'})"
            )
        elif len(whats) == 1:
            role, _, term = whats[0].partition(" of ")
            out.append(f"{kind} set {term}: {role} {_pair(old, new, unit)}")
        else:
            out.append(f"{kind} {var.name}: {_pair(old, new, unit)} ({', '.join(whats)})")
    return out


def _variable_changes(kind: str, before: Variable, after: Variable, unit: str | None) -> list[str]:
    """The differences of one variable: name, range, terms added, removed or moved."""
    out = []
    suffix = f" {unit}" if unit else ""
    if before.name != after.name:
        out.append(f"{kind} {before.name}: renamed {after.name}")
    if (before.lo, before.hi) != (after.lo, after.hi):
        out.append(
            f"{kind} {before.name}: range [{_number(before.lo, after.lo)}, "
            f"{_number(before.hi, after.hi)}]{suffix} -> [{_number(after.lo, before.lo)}, "
            f"{_number(after.hi, before.hi)}]{suffix}"
        )
    new = {t.name: t for t in after.terms}
    old = {t.name for t in before.terms}
    moves: list[tuple[float, float, str]] = []
    for term in before.terms:
        if term.name not in new:
            out.append(f"{kind} set {term.name}: removed")
        elif term != new[term.name]:
            shapes, moved = _term_changes(kind, term, new[term.name], before, unit)
            out += shapes
            moves += moved
    out += _moves_text(kind, before, moves, unit)
    out += [f"{kind} set {t.name}: added ({t.shape})" for t in after.terms if t.name not in old]
    return out


def _reflected(term: Term) -> tuple[str, tuple[float, ...]] | None:
    """The shape and parameters of ``term`` reflected about zero, where that is known."""
    p = term.params
    if term.shape in ("trimf", "trapmf", "pimf"):
        return term.shape, tuple(-x for x in reversed(p))
    if term.shape in ("gaussmf", "gbellmf"):
        return term.shape, (*p[:-1], -p[-1])
    return None


def _mirror_map(var: Variable, paper: dict[str, str]) -> dict[str, str]:
    """Term name -> its left-right mirror image's, for the terms that have one."""
    both = paper | {v: k for k, v in paper.items()}
    names = {t.name for t in var.terms}
    if set(both) == names:
        return both
    shapes = {(t.shape, t.params): t.name for t in var.terms}
    mirrors = {}
    for term in var.terms:
        image = _reflected(term)
        if image is not None and image in shapes:
            mirrors[term.name] = shapes[image]
    return mirrors


def _rule_key(rule: Any, inputs: Sequence[Variable]) -> tuple[tuple[str, ...], str]:
    """A rule's antecedent as term names (``not far``, ``any``), and its connective."""
    names = []
    for index, var in zip(rule.antecedent, inputs, strict=True):
        if index == 0:
            names.append("any")
        else:
            name = var.terms[abs(index) - 1].name
            names.append(name if index > 0 else f"not {name}")
    return tuple(names), rule.connective


def _antecedent(key: tuple[tuple[str, ...], str]) -> str:
    names, connective = key
    joined = ", " if connective == "and" else " or "
    return f"({joined.join(names)})"


def _consequent(rule: Any, outputs: Sequence[Variable]) -> tuple[str, ...]:
    """Each output's conclusion as a term name (``not z``, ``nothing``)."""
    out = []
    for index, var in zip(rule.consequent, outputs, strict=True):
        if index == 0:
            out.append("nothing")
        elif hasattr(var, "terms") and abs(index) <= len(var.terms):
            name = var.terms[abs(index) - 1].name
            out.append(name if index > 0 else f"not {name}")
        else:
            out.append(str(index))
    return tuple(out)


def _said(names: tuple[str, ...], outputs: Sequence[Variable]) -> str:
    """A rule's conclusion: the term alone for one output, else ``output is term`` for
    each output it concludes on."""
    if len(names) == 1:
        return names[0]
    return ", ".join(
        f"{v.name} is {n}" for v, n in zip(outputs, names, strict=True) if n != "nothing"
    )


def _rule_changes(original: Config, repaired: Config) -> list[str]:
    """Rules whose conclusion or weight changed (mirror pairs together), added or removed."""
    fis_a, fis_b = original.fis, repaired.fis
    old = [(_rule_key(r, fis_a.inputs), r) for r in fis_a.rules]
    new = [(_rule_key(r, fis_b.inputs), r) for r in fis_b.rules]
    unmatched = list(new)
    moved: list[tuple[tuple, tuple[str, ...], tuple[str, ...]]] = []
    out: list[str] = []
    for key, rule in old:
        match = next((i for i, (k, _) in enumerate(unmatched) if k == key), None)
        if match is None:
            then = _said(_consequent(rule, fis_a.outputs), fis_a.outputs)
            out.append(f"rule {_antecedent(key)} -> {then}: removed")
            continue
        other = unmatched.pop(match)[1]
        before = _consequent(rule, fis_a.outputs)
        after = _consequent(other, fis_b.outputs)
        if len(before) == 1 and before != after:
            moved.append((key, before, after))
        out += [
            f"rule {_antecedent(key)}: {var.name} {x} -> {y}"
            for var, x, y in zip(fis_b.outputs, before, after, strict=True)
            if len(before) > 1 and x != y
        ]
        if rule.weight != other.weight:
            out.append(f"rule {_antecedent(key)}: weight {_pair(rule.weight, other.weight, None)}")
    out += [
        f"rule {_antecedent(k)} -> {_said(_consequent(r, fis_b.outputs), fis_b.outputs)}: added"
        for k, r in unmatched
    ]
    return _paired(moved, original) + out


def _paired(moved: list[tuple[tuple, tuple[str, ...], tuple[str, ...]]], config: Config) -> list:
    """Changed conclusions of a one-output system in words, a change and its mirror image
    said once."""
    fis, wiring = config.fis, config.controller.wiring
    angle = _mirror_map(fis.inputs[wiring.bearing.index], MIRROR_ANGLE)
    steer = _mirror_map(fis.outputs[wiring.steer.index], MIRROR_STEERING)

    def mirrored(item):
        (names, connective), before, after = item
        names = list(names)
        names[wiring.bearing.index] = angle.get(names[wiring.bearing.index], "")
        flip = (steer.get(before[0], ""), steer.get(after[0], ""))
        return (tuple(names), connective), (flip[0],), (flip[1],)

    out, said = [], set()
    for i, item in enumerate(moved):
        if i in said:
            continue
        key, before, after = item
        image = mirrored(item)
        twin = next(
            (j for j in range(i + 1, len(moved)) if j not in said and moved[j] == image), None
        )
        if twin is None or image[0] == key:
            out.append(f"rule {_antecedent(key)}: {before[0]} -> {after[0]}")
            continue
        said.add(twin)
        out.append(
            f"rules {_antecedent(key)} and {_antecedent(image[0])}: "
            f"{before[0]} -> {after[0]} and {image[1][0]} -> {image[2][0]}"
        )
    return out


def _system_changes(original: Config, repaired: Config) -> list[str]:
    """The fuzzy system's differences: kind, name, methods, variables, defaults."""
    a, b = original.fis, repaired.fis
    if type(a) is not type(b):
        return [f"fuzzy system: {type(a).__name__} -> {type(b).__name__}"]
    out = []
    if a.name != b.name:
        out.append(f"system name: {a.name} -> {b.name}")
    out += [
        f"{label}: {getattr(a, key)} -> {getattr(b, key)}"
        for key, label in _METHODS
        if getattr(a, key, None) != getattr(b, key, None)
    ]
    if len(a.inputs) != len(b.inputs) or len(a.outputs) != len(b.outputs):
        return [
            *out,
            f"fuzzy system: {len(a.inputs)} inputs and {len(a.outputs)} outputs -> "
            f"{len(b.inputs)} inputs and {len(b.outputs)} outputs",
        ]
    units_in, units_out = _units(original)
    for var_a, var_b, unit in zip(a.inputs, b.inputs, units_in, strict=True):
        out += _variable_changes("input", var_a, var_b, unit)
    for var_a, var_b, unit in zip(a.outputs, b.outputs, units_out, strict=True):
        out += _variable_changes("output", var_a, var_b, unit)
    for var, unit, x, y in zip(a.outputs, units_out, a.defaults, b.defaults, strict=True):
        if not (x == y or (math.isnan(x) and math.isnan(y))):
            out.append(f"output {var.name}: value where no rule fires {_pair(x, y, unit)}")
    return out + _rule_changes(original, repaired)


def _robot(controller: Any) -> str:
    """``unicycle``, or ``bicycle (wheelbase 0.5 m)``."""
    if controller.plant == "bicycle":
        return f"bicycle (wheelbase {_number(controller.wheelbase)} m)"
    return controller.plant


def _loop_changes(original: Config, repaired: Config) -> list[str]:
    """The tracking law's, the robot's and the wiring's differences."""
    a, b = original.controller, repaired.controller
    out = [
        f"{f.name}: {_pair(getattr(a.params, f.name), getattr(b.params, f.name), unit, once=True)}"
        for f in fields(TrackingParams)
        if getattr(a.params, f.name) != getattr(b.params, f.name)
        for unit in [PARAM_UNITS.get(f.name)]
    ]
    if a.plant != b.plant:
        out.append(f"robot: {_robot(a)} -> {_robot(b)}")
    elif a.plant == "bicycle" and a.wheelbase != b.wheelbase:
        out.append(f"wheelbase: {_pair(a.wheelbase, b.wheelbase, 'm', once=True)}")
    if len(original.fis.inputs) == len(repaired.fis.inputs) and len(original.fis.outputs) == len(
        repaired.fis.outputs
    ):
        roles_a = a.wiring.describe(original.fis.inputs, original.fis.outputs)
        roles_b = b.wiring.describe(repaired.fis.inputs, repaired.fis.outputs)
        out += [
            f"wiring {key}: {roles_a[key]} -> {roles_b[key]}"
            for key in roles_a
            if roles_a[key] != roles_b[key]
        ]
    return out


def describe_changes(original: Config, repaired: Config) -> tuple[str, ...]:
    """The differences between two configurations in words, one per change.

    In the user's names and units, e.g. ``"rule (far, rf): z -> r"``,
    ``"rules (far, rf) and (far, lf): z -> r and z -> l"`` (a change and its mirror
    image), ``"output set r: peak -15 deg -> -21 deg"``, ``"input set far: shoulder
    3.5 m -> 3.1 m"``, ``"defuzzification: centroid -> bisector"``, ``"K_omega: 2 ->
    2.6 1/s"``, ``"b: 1 -> 0.6 m"``.  Rules are matched by their antecedents'
    term names, terms by their names, variables by their position.

    Parameters
    ----------
    original : Config
        The configuration before the repair.
    repaired : Config
        The configuration after it.

    Returns
    -------
    tuple of str
        The fuzzy system's changes first (name, methods, variables and terms, the
        value where no rule fires, rules), then the tracking law's, the robot's and
        the wiring's; empty when the two controllers are equal (their sources may
        differ).
    """
    return tuple(_system_changes(original, repaired) + _loop_changes(original, repaired))
