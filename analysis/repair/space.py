"""The search space of the repair: which rules, breakpoints and gains may change, and how far.

A :class:`RepairSpace` is read from the configuration's ``[repair]`` table
(:attr:`fuzzytrack.controller.config.Config.repair`; every key optional):

``rules``            ``"analysis"`` (default): the rules the analysis names, those that
                     fire in the dead zone
                     (:func:`fuzzytrack.analysis.surface.dead_zone.rule_cells`)
                     and those that fire where ``k = Omega_F / phi < k_lo``;
                     ``"all"``, ``"none"``, or a list of rules, each ``"far rf"`` (the
                     distance term, then the bearing term) or a rule number from 1.
                     Any output term is allowed as the new steering consequent.
``k_lo``             the least gain ``k`` [1/s] a repaired controller must have over the
                     domain, > 0 (default 0.05).
``breakpoints``      ``"all"`` (default), ``"none"``, or a list of variable names whose
                     breakpoints may move (inputs and outputs of the fuzzy system).
``span``             how far a breakpoint may move, a fraction of its universe's width
                     (default 0.1), in ``[0, 0.5]``.
``K_omega``          ``[lo, hi]`` of the steering gain [1/s] (default ``[0.5, 4.0]``);
                     for a heading steering output only.
``b``                ``[lo, hi]`` of the velocity band [m] (default ``[0.2, 2.0]``); for
                     the velocity rule only.
``max_wheel_speed``  the wheel-speed limit the repaired controller must respect over the
                     domain [rad/s], a positive number or ``"inf"`` (default the robot's
                     ``wheel_speed_max``).

A gain's range must hold the controller's own value (``[2, 2]`` fixes it), so that
the original controller is a point of the space.  An unknown key or a bad value is a
:class:`~fuzzytrack.controller.errors.ConfigError` naming it.

Breakpoints are the distinct parameter values of a variable's ``trimf`` and ``trapmf``
terms strictly inside its universe (other shapes keep their parameters).  A value
shared by several terms (a foot of one set at the peak of its neighbour) is one
breakpoint: all its parameters move together.  Each breakpoint stays within ``span``
of the universe's width of where it was and within 45 % of the gap to either
neighbour, so the breakpoints keep their order; the new sets are the old ones composed
with a monotone piecewise-linear map of the universe that fixes its ends, so the
terms' peaks stay sorted and their union still covers the universe.  A variable whose
universe is symmetric about 0 and whose terms come in mirror pairs (parameters
mirrored about 0, :func:`mirror_terms`) keeps that symmetry: a breakpoint at ``-v``
moves its twin at ``v`` by the opposite amount, and 0 stays put.  A breakpoint at 0
of the bearing input or of the steering output stays put in any case: moving it would
give ``Omega_F(d, 0) != 0``, and the law would no longer be of the form ``k phi``
(19).  Only the inputs and outputs the loop reads are searched: the distance and the
bearing, the steering output and a fuzzy speed output (not one the velocity rule
replaces, nor a held input).  When the bearing
input and the steering output are both symmetric and the rules map onto each other
under the mirror (:func:`rule_twins`), ``Omega_F(d, -phi) = -Omega_F(d, phi)`` holds,
and a move on a rule moves its twin to the mirrored term; a rule that is its own
twin (the front set) may only conclude a term that is its own mirror image.

:func:`apply_design` turns a :class:`Design` (one option per rule group, a vector of
breakpoint positions and gains) into a new :class:`~fuzzytrack.controller.config.Config`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from fuzzytrack.analysis.surface.dead_zone import rule_cells
from fuzzytrack.analysis.surface.sampling import Surface
from fuzzytrack.controller.config import Config, is_number
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import ConfigError, FisError
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.textfile import excerpt, label, suggest
from fuzzytrack.controller.tracking import TrackingController
from fuzzytrack.controller.variable import Term, Variable

__all__ = [
    "DEFAULT_B",
    "DEFAULT_K_LO",
    "DEFAULT_K_OMEGA",
    "DEFAULT_SPAN",
    "REPAIR_KEYS",
    "Breakpoint",
    "Design",
    "GainRange",
    "RepairSpace",
    "RuleGroup",
    "apply_design",
    "mirror_terms",
    "repair_space",
    "rule_twins",
    "term_peak",
]

#: The keys of the ``[repair]`` table (module docstring).
REPAIR_KEYS = ("rules", "k_lo", "breakpoints", "span", "K_omega", "b", "max_wheel_speed")
#: Default least gain k over the domain [1/s].
DEFAULT_K_LO = 0.05
#: Default move of a breakpoint, a fraction of its universe's width.
DEFAULT_SPAN = 0.1
#: Default ranges of the steering gain [1/s] and of the velocity band [m].
DEFAULT_K_OMEGA = (0.5, 4.0)
DEFAULT_B = (0.2, 2.0)
#: Share of the gap to a neighbouring breakpoint a breakpoint may move (< 0.5: order kept).
GAP_SHARE = 0.45
#: Shapes whose parameters are breakpoints.
_LINEAR = ("trimf", "trapmf")
#: Relative tolerance of "the same value" and of a mirror image.
_TOL = 1e-9


@dataclass(frozen=True)
class RuleGroup:
    """Rules whose steering consequent moves together: a rule and its mirror twin.

    Attributes
    ----------
    rules : tuple of int
        0-based rule indices (the first is the primary rule).
    label : str
        ``"(far, rf)"``, with its twin ``"(far, rf) + (far, lf)"``.
    options : tuple of tuple of int
        The allowed consequents: for each option the 1-based steering-term index of
        every rule of the group.
    names : tuple of str
        Each option in words (the primary rule's term, ``"r"``).
    current : int
        Index of the original option.
    """

    rules: tuple[int, ...]
    label: str
    options: tuple[tuple[int, ...], ...]
    names: tuple[str, ...]
    current: int

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the rules (1-based), label, options in words and the original."""
        return {
            "rules": [i + 1 for i in self.rules],
            "label": self.label,
            "options": list(self.names),
            "original": self.names[self.current],
        }


@dataclass(frozen=True)
class Breakpoint:
    """One breakpoint of a variable: every term parameter at one value moves with it.

    Attributes
    ----------
    variable : str
        The variable's name.
    output : bool
        True for an output variable, False for an input.
    index : int
        The variable's index among the inputs (or outputs).
    value : float
        Its original position [the variable's units].
    bounds : (float, float)
        Where it may move [the variable's units].
    uses : tuple of (int, int)
        ``(term index, parameter index)`` of the parameters at ``value``.
    twin_uses : tuple of (int, int)
        The parameters at ``-value`` that move the opposite way (mirror symmetry);
        empty without a twin.
    """

    variable: str
    output: bool
    index: int
    value: float
    bounds: tuple[float, float]
    uses: tuple[tuple[int, int], ...]
    twin_uses: tuple[tuple[int, int], ...] = ()

    @property
    def name(self) -> str:
        """``"d at 3.5"`` (with its twin ``"phi at -45 (and 45)"``)."""
        twin = f" (and {-self.value:g})" if self.twin_uses else ""
        return f"{self.variable} at {self.value:g}{twin}"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        return {
            "variable": self.variable,
            "kind": "output" if self.output else "input",
            "value": self.value,
            "bounds": list(self.bounds),
            "mirrored": bool(self.twin_uses),
        }


@dataclass(frozen=True)
class GainRange:
    """A tracking-law gain and its range.

    Attributes
    ----------
    name : str
        ``"K_omega"`` [1/s] or ``"b"`` [m].
    value : float
        The controller's value.
    bounds : (float, float)
        Its range, holding ``value``.
    """

    name: str
    value: float
    bounds: tuple[float, float]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready."""
        unit = "1/s" if self.name == "K_omega" else "m"
        return {"name": self.name, "value": self.value, "bounds": list(self.bounds), "unit": unit}


@dataclass(frozen=True)
class Design:
    """A point of the space.

    Attributes
    ----------
    choices : tuple of int
        One option index per :attr:`RepairSpace.rules` group.
    x : tuple of float
        The breakpoint positions, then the gains (:attr:`RepairSpace.names`).
    """

    choices: tuple[int, ...]
    x: tuple[float, ...]


@dataclass(frozen=True)
class RepairSpace:
    """Which rules, breakpoints and gains the repair may change, and within which bounds.

    Attributes
    ----------
    rules : tuple of RuleGroup
        Free rule groups (each with more than one option).
    breakpoints : tuple of Breakpoint
    gains : tuple of GainRange
    k_lo : float
        Least gain ``k`` over the domain [1/s], > 0.
    max_wheel_speed : float
        The wheel-speed limit [rad/s] (may be inf).
    mirrored : bool
        The rule base keeps ``Omega_F(d, -phi) = -Omega_F(d, phi)`` (rule moves in pairs).
    notes : tuple of str
        What the space leaves out and why, one sentence each.
    """

    rules: tuple[RuleGroup, ...]
    breakpoints: tuple[Breakpoint, ...]
    gains: tuple[GainRange, ...]
    k_lo: float
    max_wheel_speed: float
    mirrored: bool
    notes: tuple[str, ...] = ()

    @property
    def names(self) -> tuple[str, ...]:
        """The continuous coordinates, in :attr:`Design.x` order."""
        return tuple(b.name for b in self.breakpoints) + tuple(g.name for g in self.gains)

    @property
    def lower(self) -> np.ndarray:
        """Lower bounds of the continuous coordinates, shape (n,)."""
        return np.array([c.bounds[0] for c in (*self.breakpoints, *self.gains)], dtype=float)

    @property
    def upper(self) -> np.ndarray:
        """Upper bounds of the continuous coordinates, shape (n,)."""
        return np.array([c.bounds[1] for c in (*self.breakpoints, *self.gains)], dtype=float)

    @property
    def free(self) -> np.ndarray:
        """Which continuous coordinates can move (a range wider than a point), shape (n,)."""
        return self.upper > self.lower

    @property
    def is_empty(self) -> bool:
        """Nothing can change: no free rule group and no coordinate with room to move."""
        return not self.rules and not self.free.any()

    def original(self) -> Design:
        """The original controller as a design."""
        x = tuple(b.value for b in self.breakpoints) + tuple(g.value for g in self.gains)
        return Design(tuple(g.current for g in self.rules), x)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: every group, breakpoint and gain with its bounds."""
        return {
            "rules": [g.to_dict() for g in self.rules],
            "breakpoints": [b.to_dict() for b in self.breakpoints],
            "gains": [g.to_dict() for g in self.gains],
            "k_lo": self.k_lo,
            "max_wheel_speed": self.max_wheel_speed,
            "mirrored": self.mirrored,
            "notes": list(self.notes),
        }


# --- mirror symmetry ------------------------------------------------------------------------


def _close(a: float, b: float, scale: float) -> bool:
    return abs(a - b) <= _TOL * max(1.0, scale)


def _mirrored_params(term: Term) -> tuple[float, ...] | None:
    """The parameters of ``term``'s mirror image about 0, or None for a shape without one."""
    p = term.params
    if term.shape in _LINEAR:
        return tuple(-x for x in reversed(p))
    if term.shape == "gaussmf":
        return (p[0], -p[1])
    if term.shape == "gbellmf":
        return (p[0], p[1], -p[2])
    if term.shape == "gauss2mf":
        return (p[2], -p[3], p[0], -p[1])
    return None


def mirror_terms(var: Variable) -> tuple[int, ...] | None:
    """Each term's mirror twin about 0 (its own index for a symmetric term), or None.

    Parameters
    ----------
    var : Variable
        An input or output variable.

    Returns
    -------
    tuple of int or None
        ``twin[i]`` is the index of the term whose parameters are term ``i``'s mirrored
        about 0 (same shape); None when the universe is not symmetric about 0 or a
        term has no twin.
    """
    scale = max(abs(var.lo), abs(var.hi))
    if not _close(var.lo, -var.hi, scale):
        return None
    twins = []
    for term in var.terms:
        image = _mirrored_params(term)
        match = [
            j
            for j, other in enumerate(var.terms)
            if image is not None
            and other.shape == term.shape
            and all(_close(a, b, scale) for a, b in zip(image, other.params, strict=True))
        ]
        if not match:
            return None
        twins.append(match[0])
    return tuple(twins)


def _mirror_code(code: int, twins: tuple[int, ...]) -> int:
    """A rule's 1-based (possibly negated, 0 = any) term code under the mirror map."""
    if code == 0:
        return 0
    return int(math.copysign(twins[abs(code) - 1] + 1, code))


def rule_twins(controller: TrackingController) -> tuple[int, ...] | None:
    """Each rule's mirror twin under ``phi -> -phi``, or None if the rule base has none.

    The twin of a rule has the mirrored bearing term, the mirrored steering term, and
    everything else equal (other inputs, other outputs such as a speed, weight,
    connective).

    Parameters
    ----------
    controller : TrackingController
        A Mamdani controller.

    Returns
    -------
    tuple of int or None
        ``twin[i]``: index of rule ``i``'s twin (``i`` for a rule that is its own);
        None when the bearing input or the steering output is not symmetric
        (:func:`mirror_terms`) or some rule has no twin.
    """
    fis, w = controller.fis, controller.wiring
    bearing = mirror_terms(fis.inputs[w.bearing.index])
    steer = mirror_terms(fis.outputs[w.steer.index])
    if bearing is None or steer is None:
        return None
    index = {
        (r.antecedent, r.consequent, r.weight, r.connective): i for i, r in enumerate(fis.rules)
    }
    twins = []
    for rule in fis.rules:
        ante = list(rule.antecedent)
        ante[w.bearing.index] = _mirror_code(ante[w.bearing.index], bearing)
        cons = list(rule.consequent)
        cons[w.steer.index] = _mirror_code(cons[w.steer.index], steer)
        key = (tuple(ante), tuple(cons), rule.weight, rule.connective)
        if key not in index:
            return None
        twins.append(index[key])
    return tuple(twins)


# --- the [repair] table ---------------------------------------------------------------------


def _where(source: str, key: str) -> str:
    return f"{source}: repair.{key}"


def _range(
    table: Mapping[str, Any], key: str, default: tuple[float, float], value: float, source: str
) -> tuple[float, float]:
    """The ``[lo, hi]`` of ``key``: positive, finite, ordered, holding ``value``."""
    given = table.get(key, default)
    if not (isinstance(given, list | tuple) and len(given) == 2 and all(map(is_number, given))):
        raise ConfigError(
            f"{_where(source, key)} must be [lo, hi], got {excerpt(repr(given), quote=False)}"
        )
    lo, hi = float(given[0]), float(given[1])
    if not (0.0 < lo <= hi < math.inf):
        raise ConfigError(
            f"{_where(source, key)} = [{lo:g}, {hi:g}] must satisfy 0 < lo <= hi (finite)"
        )
    if key in table and not lo <= value <= hi:
        raise ConfigError(
            f"{_where(source, key)} = [{lo:g}, {hi:g}] does not hold the controller's "
            f"{key} = {value:g} (the original must be a point of the search space)"
        )
    return (min(lo, value), max(hi, value))


def _number(table: Mapping[str, Any], key: str, default: float, source: str) -> float:
    given = table.get(key, default)
    if isinstance(given, str) and given.strip().lower() in ("inf", "+inf"):
        return math.inf
    if not is_number(given) or math.isnan(float(given)):
        raise ConfigError(
            f"{_where(source, key)} must be a number, got {excerpt(repr(given), quote=False)}"
        )
    return float(given)


def _check_table(table: Mapping[str, Any], source: str) -> None:
    if not isinstance(table, Mapping):
        raise ConfigError(f"{source}: repair must be a table, got {type(table).__name__}")
    for key in table:
        if key not in REPAIR_KEYS:
            raise ConfigError(
                f"{source}: unknown key repair.{label(key)}"
                f"{suggest(key, REPAIR_KEYS, ignore_case=True)}; allowed: {', '.join(REPAIR_KEYS)}"
            )


# --- rules ------------------------------------------------------------------------------------


def _rule_label(controller: TrackingController, rule: Rule) -> str:
    fis, w = controller.fis, controller.wiring
    parts = []
    for sig in (w.distance, w.bearing):
        code = rule.antecedent[sig.index]
        terms = fis.inputs[sig.index].terms
        name = "any" if code == 0 else terms[abs(code) - 1].name
        parts.append(f"not {name}" if code < 0 else name)
    return f"({parts[0]}, {parts[1]})"


def _named_rules(controller: TrackingController, surface: Surface, k_lo: float) -> set[int]:
    """Rules that fire in the dead zone, or where ``k < k_lo`` on the surface's nodes."""
    fis, w = controller.fis, controller.wiring
    named: set[int] = set()
    domain = ((surface.d[0], surface.d[-1]), (surface.phi[0], surface.phi[-1]))
    cells = rule_cells(controller, *domain)
    if not isinstance(cells, str) and cells.dead.any():
        dc = 0.5 * (cells.d_edges[1:] + cells.d_edges[:-1])
        pc = 0.5 * (cells.phi_edges[1:] + cells.phi_edges[:-1])
        D, P = np.meshgrid(dc, pc, indexing="ij")
        fires = fis.firing(w.fis_inputs(D[cells.dead], P[cells.dead])) > 0
        named |= set(np.flatnonzero(fires.any(axis=0)).tolist())
    D, P = surface.mesh()
    off = np.abs(P) > 1e-12
    with np.errstate(invalid="ignore", divide="ignore"):
        k = surface.omega / np.where(off, P, 1.0)
    low = off & ~(k >= k_lo)
    if low.any():
        fires = fis.firing(w.fis_inputs(D[low], P[low])) > 0
        named |= set(np.flatnonzero(fires.any(axis=0)).tolist())
    return named


def _listed_rules(controller: TrackingController, given: Sequence[Any], source: str) -> set[int]:
    """The rules of a ``rules = [...]`` list (``"far rf"`` or numbers from 1)."""
    rules = controller.fis.rules
    labels = [_rule_label(controller, r) for r in rules]
    chosen: set[int] = set()
    for item in given:
        if is_number(item) and float(item).is_integer() and 1 <= int(item) <= len(rules):
            chosen.add(int(item) - 1)
            continue
        words = item.split() if isinstance(item, str) else []
        wanted = f"({', '.join(words)})" if len(words) == 2 else None
        hits = [i for i, text in enumerate(labels) if text == wanted]
        if not hits:
            raise ConfigError(
                f"{_where(source, 'rules')}: {excerpt(repr(item), quote=False)} names no rule "
                f"(give '<distance term> <bearing term>', e.g. 'far rf', or a rule number "
                f"from 1 to {len(rules)})"
            )
        chosen |= set(hits)
    return chosen


def _free_rules(
    controller: TrackingController,
    table: Mapping[str, Any],
    surface: Surface,
    k_lo: float,
    source: str,
) -> set[int]:
    """The 0-based indices of the rules ``repair.rules`` sets free."""
    given = table.get("rules", "analysis")
    if given == "analysis":
        return _named_rules(controller, surface, k_lo)
    if given == "all":
        return set(range(len(controller.fis.rules)))
    if given == "none":
        return set()
    if not isinstance(given, list):
        raise ConfigError(
            f'{_where(source, "rules")} must be "analysis", "all", "none" or a list of rules, '
            f"got {excerpt(repr(given), quote=False)}"
        )
    return _listed_rules(controller, given, source)


def _rule_groups(
    controller: TrackingController, free: set[int], twins: tuple[int, ...] | None
) -> tuple[RuleGroup, ...]:
    """The free rules in mirror pairs, each with every allowed steering consequent."""
    fis, w = controller.fis, controller.wiring
    out_var = fis.outputs[w.steer.index]
    steer_twins = mirror_terms(out_var) if twins is not None else None
    groups, seen = [], set()
    for i in sorted(free):
        if i in seen or fis.rules[i].consequent[w.steer.index] == 0:
            continue
        j = twins[i] if twins is not None else i
        members = (i,) if j == i else (i, j)
        seen |= set(members)
        current = fis.rules[i].consequent[w.steer.index]
        options, names = [], []
        for t in range(1, len(out_var.terms) + 1):
            if steer_twins is None:
                codes = (t,) * len(members)
            elif j == i:
                if steer_twins[t - 1] != t - 1:
                    continue  # a rule that is its own twin concludes a symmetric term
                codes = (t,)
            else:
                codes = (t, steer_twins[t - 1] + 1)
            options.append(codes)
            names.append(out_var.terms[t - 1].name)
        if current < 0 or len(options) < 2:
            continue  # a negated consequent, or nothing else allowed
        text = " + ".join(_rule_label(controller, fis.rules[m]) for m in members)
        where = [k for k, codes in enumerate(options) if codes[0] == current]
        if not where:
            continue
        groups.append(RuleGroup(members, text, tuple(options), tuple(names), where[0]))
    return tuple(groups)


# --- breakpoints ------------------------------------------------------------------------------


def _variable_breakpoints(
    var: Variable, output: bool, index: int, span: float, pin_zero: bool = False
) -> list[Breakpoint]:
    """The free breakpoints of one variable (module docstring); ``pin_zero`` keeps a
    breakpoint at 0 in place (the bearing input and the steering output)."""
    width = var.hi - var.lo
    scale = max(abs(var.lo), abs(var.hi))
    twins = mirror_terms(var)
    values: list[float] = [var.lo, var.hi]
    for term in var.terms:
        values += list(term.params) if term.shape in _LINEAR else []
    knots: list[float] = []
    for v in sorted(values):
        if not knots or not _close(v, knots[-1], scale):
            knots.append(v)
    out = []
    for k, v in enumerate(knots):
        inside = var.lo + _TOL * width < v < var.hi - _TOL * width
        if not inside or (twins is not None and v >= -_TOL * scale):
            continue  # an end, outside, 0 of a symmetric variable, or a twin (moved by -v)
        if pin_zero and abs(v) <= _TOL * scale:
            continue  # 0 of the bearing or the steering: Omega_F(d, 0) = 0 needs it there
        uses = _uses(var, v, scale)
        twin_uses = _uses(var, -v, scale) if twins is not None else ()
        gap_lo, gap_hi = v - knots[k - 1], knots[k + 1] - v
        lo = max(v - span * width, v - GAP_SHARE * gap_lo)
        hi = min(v + span * width, v + GAP_SHARE * gap_hi)
        out.append(Breakpoint(var.name, output, index, v, (lo, hi), uses, twin_uses))
    return out


def _uses(var: Variable, value: float, scale: float) -> tuple[tuple[int, int], ...]:
    return tuple(
        (t, p)
        for t, term in enumerate(var.terms)
        if term.shape in _LINEAR
        for p, x in enumerate(term.params)
        if _close(x, value, scale)
    )


def _breakpoints(
    controller: TrackingController, table: Mapping[str, Any], span: float, source: str
) -> tuple[Breakpoint, ...]:
    fis = controller.fis
    variables = [(v, False, i) for i, v in enumerate(fis.inputs)]
    variables += [(v, True, i) for i, v in enumerate(fis.outputs)]
    given = table.get("breakpoints", "all")
    known = [v.name for v, _, _ in variables]
    if given == "none":
        return ()
    if given == "all":
        chosen = set(known)
    elif isinstance(given, list) and all(isinstance(g, str) for g in given):
        unknown = [g for g in given if g not in known]
        if unknown:
            raise ConfigError(
                f"{_where(source, 'breakpoints')}: no variable {excerpt(unknown[0])}"
                f"{suggest(unknown[0], known)} (variables: {', '.join(known)})"
            )
        chosen = set(given)
    else:
        raise ConfigError(
            f'{_where(source, "breakpoints")} must be "all", "none" or a list of variable '
            f"names, got {excerpt(repr(given), quote=False)}"
        )
    w = controller.wiring
    inputs = {w.distance.index, w.bearing.index}
    outputs = {w.steer.index} | (set() if w.speed is None else {w.speed.index})
    out: list[Breakpoint] = []
    for var, output, i in variables:
        if var.name in chosen and i in (outputs if output else inputs):
            pin = i == (w.steer.index if output else w.bearing.index)
            out += _variable_breakpoints(var, output, i, span, pin_zero=pin)
    return tuple(out)


# --- gains ------------------------------------------------------------------------------------


def _gains(
    controller: TrackingController, table: Mapping[str, Any], source: str
) -> tuple[GainRange, ...]:
    p, out = controller.params, []
    for key, default, applies, why in (
        ("K_omega", DEFAULT_K_OMEGA, controller.wiring.steer_kind == "heading",
         "the steering output is not a heading correction"),
        ("b", DEFAULT_B, controller.uses_speed_rule, "the speed is a fuzzy output"),
    ):  # fmt: skip
        if not applies:
            if key in table:
                raise ConfigError(f"{_where(source, key)} does not apply: {why}")
            continue
        out.append(
            GainRange(key, getattr(p, key), _range(table, key, default, getattr(p, key), source))
        )
    return tuple(out)


def repair_space(config: Config, surface: Surface) -> RepairSpace:
    """The search space of ``config``, from its ``[repair]`` table (module docstring).

    Parameters
    ----------
    config : Config
        A Mamdani controller; :attr:`~fuzzytrack.controller.config.Config.repair` is
        its ``[repair]`` table.
    surface : Surface
        ``Omega_F`` on a grid over the analysed domain, where the rules with
        ``k < k_lo`` are looked for.

    Returns
    -------
    RepairSpace

    Raises
    ------
    ConfigError
        A Sugeno or other non-Mamdani system; an unknown key or a bad value, naming it.
    """
    source = config.source
    if not isinstance(config.fis, Mamdani):
        raise ConfigError(
            f"{source}: the repair changes a Mamdani system's rules and sets; "
            f"{excerpt(config.fis.name)} is a {type(config.fis).__name__} system"
        )
    table = config.repair
    _check_table(table, source)
    controller = config.controller
    k_lo = _number(table, "k_lo", DEFAULT_K_LO, source)
    if not 0.0 < k_lo < math.inf:
        raise ConfigError(f"{_where(source, 'k_lo')} = {k_lo:g} must be positive and finite")
    span = _number(table, "span", DEFAULT_SPAN, source)
    if not 0.0 <= span <= 0.5:
        raise ConfigError(f"{_where(source, 'span')} = {span:g} must lie in [0, 0.5]")
    limit = _number(table, "max_wheel_speed", config.params.wheel_speed_max, source)
    if not limit > 0.0:
        raise ConfigError(f"{_where(source, 'max_wheel_speed')} = {limit:g} must be positive")
    twins = rule_twins(controller)
    groups = _rule_groups(controller, _free_rules(controller, table, surface, k_lo, source), twins)
    notes = []
    if twins is None:
        notes.append(
            "the rule base is not mirror-symmetric (Omega_F(d, -phi) = -Omega_F(d, phi) does "
            "not hold by construction): rules move one at a time"
        )
    others = [t.name for v in (*config.fis.inputs, *config.fis.outputs) for t in v.terms
              if t.shape not in _LINEAR]  # fmt: skip
    if others:
        notes.append(
            f"terms of other shapes than trimf and trapmf keep their parameters: "
            f"{', '.join(others)}"
        )
    return RepairSpace(
        groups, _breakpoints(controller, table, span, source), _gains(controller, table, source),
        k_lo, limit, twins is not None, tuple(notes),
    )  # fmt: skip


# --- designs ----------------------------------------------------------------------------------


def term_peak(term: Term) -> float:
    """Where a term is largest (the middle of a plateau) [the variable's units].

    Parameters
    ----------
    term : Term

    Returns
    -------
    float
        ``b`` of a ``trimf``, ``(b + c)/2`` of a ``trapmf``, the centre of other shapes
        (their last parameter for ``gaussmf`` and ``gbellmf``), else the middle of the
        parameters.
    """
    p = term.params
    if term.shape == "trimf":
        return p[1]
    if term.shape == "trapmf":
        return 0.5 * (p[1] + p[2])
    if term.shape in ("gaussmf", "gbellmf"):
        return p[-1]
    return float(np.mean(p))


def _moved(var: Variable, shifts: dict[tuple[int, int], float]) -> Variable:
    """``var`` with the parameters ``(term, param)`` shifted, checked (order, coverage)."""
    if not shifts:
        return var
    try:
        terms = tuple(
            replace(
                term, params=tuple(x + shifts.get((t, p), 0.0) for p, x in enumerate(term.params))
            )
            for t, term in enumerate(var.terms)
        )
        new = Variable(var.name, var.lo, var.hi, terms)
    except FisError as exc:
        raise ConfigError(f"variable {excerpt(var.name)}: {exc}") from None
    before = np.argsort([term_peak(t) for t in var.terms], kind="stable")
    after = np.argsort([term_peak(t) for t in new.terms], kind="stable")
    if not np.array_equal(before, after):
        raise ConfigError(f"variable {excerpt(var.name)}: the terms' peaks would change order")
    x = np.linspace(var.lo, var.hi, 2001)
    old_cover = np.max([t.membership(x) for t in var.terms], axis=0) > 0
    new_cover = np.max([t.membership(x) for t in new.terms], axis=0) > 0
    if (old_cover & ~new_cover).any():
        gap = float(x[np.argmax(old_cover & ~new_cover)])
        raise ConfigError(f"variable {excerpt(var.name)}: its terms would no longer cover {gap:g}")
    return new


def apply_design(config: Config, space: RepairSpace, design: Design) -> Config:
    """The configuration of ``design``: new consequents, breakpoints and gains.

    Parameters
    ----------
    config : Config
        The original (the space's) configuration.
    space : RepairSpace
    design : Design

    Returns
    -------
    Config
        A new configuration with the Mamdani system rebuilt and validated; its source
        says it is a repair of ``config``'s.

    Raises
    ------
    ConfigError
        A design of the wrong size, an option or coordinate out of range, or one that
        breaks a variable's order or coverage, with the reason.
    """
    n = len(space.breakpoints) + len(space.gains)
    if len(design.choices) != len(space.rules) or len(design.x) != n:
        raise ConfigError(
            f"a design has {len(design.choices)} rule choices and {len(design.x)} "
            f"coordinates; the space has {len(space.rules)} and {n}"
        )
    x = np.asarray(design.x, dtype=float)
    bad = ~((x >= space.lower) & (x <= space.upper))
    if bad.any():
        i = int(np.argmax(bad))
        raise ConfigError(
            f"{space.names[i]} = {x[i]:g} lies outside its bounds "
            f"[{space.lower[i]:g}, {space.upper[i]:g}]"
        )
    fis = config.fis
    rules = list(fis.rules)
    steer = config.controller.wiring.steer.index
    for group, choice in zip(space.rules, design.choices, strict=True):
        if not 0 <= choice < len(group.options):
            raise ConfigError(f"rule group {group.label}: option {choice} does not exist")
        for r, code in zip(group.rules, group.options[choice], strict=True):
            cons = list(rules[r].consequent)
            cons[steer] = code
            rules[r] = replace(rules[r], consequent=tuple(cons))
    shifts: dict[tuple[bool, int], dict[tuple[int, int], float]] = {}
    for bp, value in zip(space.breakpoints, x, strict=False):
        delta = float(value) - bp.value
        moves = shifts.setdefault((bp.output, bp.index), {})
        for use in bp.uses:
            moves[use] = delta
        for use in bp.twin_uses:
            moves[use] = -delta
    inputs = tuple(_moved(v, shifts.get((False, i), {})) for i, v in enumerate(fis.inputs))
    outputs = tuple(_moved(v, shifts.get((True, i), {})) for i, v in enumerate(fis.outputs))
    try:
        new_fis = replace(fis, inputs=inputs, outputs=outputs, rules=tuple(rules))
    except FisError as exc:
        raise ConfigError(f"the repaired fuzzy system is not valid: {exc}") from None
    gains = {
        g.name: float(v) for g, v in zip(space.gains, x[len(space.breakpoints) :], strict=True)
    }
    ctl = config.controller
    params = replace(ctl.params, **gains)
    controller = TrackingController(new_fis, params, ctl.wiring, ctl.plant, ctl.wheelbase)
    source = (
        config.source if config.source.startswith("repair of ") else f"repair of {config.source}"
    )
    return Config(controller, source, config.repair)
