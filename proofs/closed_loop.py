"""The closed-loop error dynamics of a wired controller, in its own laws.

:mod:`fuzzytrack.proofs.corrected` derives ``dW/dt`` for the paper's laws: the
velocity rule ``V = nu_R sat((d - d_s)/b)`` and ``Omega = Omega_F(d, phi)``.  A
user's controller (:class:`~fuzzytrack.controller.tracking.TrackingController`) may
instead give the speed by a fuzzy output and steer by a turn rate or, on a car-like
robot, by a front-wheel angle.  :func:`closed_loop` substitutes the controller's
laws into the error dynamics that :mod:`fuzzytrack.proofs.derive` derives from the
kinematics (4) and the definitions (11):

* speed: the velocity rule, or an undefined function ``V_F(d, phi)``;
* turn rate: ``K_omega Delta_theta_F(d, phi)`` (a heading correction, the paper's),
  ``Omega_F(d, phi)`` (a turn-rate command), or ``V tan(gamma_F(d, phi)) / L``
  (a bicycle's wheel angle: (4) with ``thetadot = V tan(gamma) / L``);
* ``ddot`` of (12) and ``phidot`` of (16) in the derived, correct form, with these
  laws; ``dW/dt`` of the corrected candidate ``W = phi^2/2 + lambda/2 (d - d_s)^2``
  along them, and its supremum over the target's velocities (box and disc bounds
  of (7), :func:`fuzzytrack.proofs.corrected.worst_case`);
* the rest-point conditions at the tracking point, ``V(d_s, 0) = 0`` and
  ``Omega(d_s, 0) = 0``: identities for the velocity rule (and for a bicycle's
  ``Omega``, which carries the factor ``V``), otherwise conditions on the fuzzy
  system, evaluated at the controller (:class:`RestPoint`), with a search along
  ``d`` for where ``V(d, 0) = 0``: where the robot actually stops.

For the bicycle, ``Omega`` vanishes with ``V``: where the robot stops it cannot
turn, ``phidot`` there is the target's ``w_t / d`` alone (the paper's
``Omega_T``) and the gain ``k = Omega / phi`` is zero (:class:`TurnWithSpeed`).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache
from typing import TYPE_CHECKING, Any

import numpy as np
import sympy as sp
from fuzzytrack.proofs.corrected import lyapunov, velocity_rule, worst_case
from fuzzytrack.proofs.derive import polar_rates
from fuzzytrack.proofs.symbols import (
    V_F,
    K_omega,
    L,
    Omega,
    V,
    d,
    d_s,
    dtheta_F,
    gamma_F,
    omega_F,
    phi,
    to_latex,
    to_text,
)

if TYPE_CHECKING:
    from fuzzytrack.controller.tracking import TrackingController

__all__ = [
    "REST_TOLERANCE",
    "STOP_SAMPLES",
    "ClosedLoop",
    "Formula",
    "Laws",
    "RestPoint",
    "Stop",
    "TurnWithSpeed",
    "closed_loop",
    "laws",
    "rest_point",
    "stops",
]

#: Tolerance of the rest-point check, relative to the output's bound (``speed_limit``,
#: ``omega_limit``).  The exact centroid of a piecewise-linear aggregate rounds at
#: about 1e-15 of the range, as does a Sugeno system's weighted average; the sampled
#: centroid (4096 midpoints) errs by about (1/4096)^2 = 6e-8 of it; a residual speed
#: of 1e-6 nu_R moves the robot less than a millimetre in a thousand seconds at
#: nu_R = 1 m/s.
REST_TOLERANCE = 1e-6
#: Samples of ``V(d, 0)`` along the distance range for the stop search.
STOP_SAMPLES = 2001
_BISECTIONS = 60


@dataclass(frozen=True)
class Formula:
    """A derived expression and its two display forms.

    Attributes
    ----------
    expr : sympy.Expr
        The expression, every law substituted.
    latex, text : str
        ``lhs = ...`` in LaTeX and plain text, the speed written ``V`` where it is
        the velocity rule (as :mod:`fuzzytrack.proofs.corrected` does).
    """

    expr: sp.Expr
    latex: str
    text: str

    def to_dict(self) -> dict[str, str]:
        """The JSON form.

        Returns
        -------
        dict
            ``{"latex", "text"}``.
        """
        return {"latex": self.latex, "text": self.text}


def _formula(lhs: tuple[str, str], shown: sp.Expr, full: sp.Expr) -> Formula:
    """``lhs = shown`` (LaTeX, text), holding ``full``."""
    return Formula(full, f"{lhs[0]} = {to_latex(shown)}", f"{lhs[1]} = {to_text(shown)}")


@dataclass(frozen=True)
class Laws:
    """The controller's speed and turn rate as functions of ``(d, phi)``.

    Attributes
    ----------
    speed : sympy.Expr
        ``V(d, phi)`` [m/s]: :func:`~fuzzytrack.proofs.corrected.velocity_rule` or
        ``V_F(d, phi)``.
    turn : sympy.Expr
        ``Omega(d, phi)`` [rad/s] in the symbol ``V`` (the bicycle's carries it).
    shown_speed : sympy.Expr
        What stands for the speed in the display forms (``V`` for the rule).
    """

    speed: sp.Expr
    turn: sp.Expr
    shown_speed: sp.Expr


def laws(steer_kind: str, fuzzy_speed: bool) -> Laws:
    """The laws of a steering command kind and a speed source.

    Parameters
    ----------
    steer_kind : {"heading", "turn_rate", "wheel_angle"}
        ``Omega = K_omega Delta_theta_F`` (the paper's (19) with its gain),
        ``Omega_F``, or ``V tan(gamma_F) / L``.
    fuzzy_speed : bool
        ``V = V_F(d, phi)`` if True, else the velocity rule.

    Returns
    -------
    Laws
    """
    turns = {
        "heading": K_omega * dtheta_F(d, phi),
        "turn_rate": omega_F(d, phi),
        "wheel_angle": V * sp.tan(gamma_F(d, phi)) / L,
    }
    if steer_kind not in turns:
        raise ValueError(f"steer kind {steer_kind!r} is not one of {tuple(turns)}")
    speed = V_F(d, phi) if fuzzy_speed else velocity_rule()
    return Laws(speed, turns[steer_kind], speed if fuzzy_speed else V)


@dataclass(frozen=True)
class RestPoint:
    """The tracking point ``(d_s, 0)`` as a rest point of the controller's loop.

    Attributes
    ----------
    d_s : float
        The safe distance [m].
    speed, turn : Formula
        ``V(d_s, 0)`` and ``Omega(d_s, 0)`` symbolically (zero by construction, or a
        value of the fuzzy system).
    speed_by_construction, turn_by_construction : bool
        Whether each vanishes identically (sympy), whatever the fuzzy system.
    speed_value, turn_value : float
        Their values at the controller [m/s, rad/s] (NaN where no rule fires).
    speed_tolerance, turn_tolerance : float
        :data:`REST_TOLERANCE` times the bound of each output [m/s, rad/s].
    stops : tuple of Stop
        Where ``V(d, 0) = 0`` along the distance range (:func:`stops`).
    """

    d_s: float
    speed: Formula
    turn: Formula
    speed_by_construction: bool
    turn_by_construction: bool
    speed_value: float
    turn_value: float
    speed_tolerance: float
    turn_tolerance: float
    stops: tuple[Stop, ...]

    @property
    def speed_zero(self) -> bool:
        """``|V(d_s, 0)| <= speed_tolerance``."""
        return bool(abs(self.speed_value) <= self.speed_tolerance)

    @property
    def turn_zero(self) -> bool:
        """``|Omega(d_s, 0)| <= turn_tolerance``."""
        return bool(abs(self.turn_value) <= self.turn_tolerance)

    @property
    def holds(self) -> bool:
        """Both conditions hold: ``(d_s, 0)`` is a rest point of the loop."""
        return self.speed_zero and self.turn_zero

    @property
    def note(self) -> str:
        """The check in words: each condition, its value, and where the robot stops."""

        def condition(shown: Formula, built: bool, value: float, tol: float, unit: str) -> str:
            if built:
                return f"{shown.text} by construction"
            state = "holds" if abs(value) <= tol else "FAILS"
            return (
                f"{shown.text} is a condition on the fuzzy system: at the controller "
                f"{value + 0.0:.6g} {unit} (tolerance {tol:.2g} {unit}), {state}"  # no -0
            )

        where = ", ".join(
            f"d = {s.d:.6g} m (Omega there {s.turn + 0.0:.3g} rad/s)"
            if s.lo == s.hi
            else f"d in [{s.lo:.6g}, {s.hi:.6g}] m (Omega at {s.d:.6g} m: "
            f"{s.turn + 0.0:.3g} rad/s)"
            for s in self.stops
        )
        verdict = "is" if self.holds else "is NOT"
        speed = condition(
            self.speed, self.speed_by_construction, self.speed_value, self.speed_tolerance, "m/s"
        )
        turn = condition(
            self.turn, self.turn_by_construction, self.turn_value, self.turn_tolerance, "rad/s"
        )
        return (
            f"{speed}; {turn}. So (d_s, 0) = ({self.d_s:g} m, 0) {verdict} a rest point of "
            "the loop. "
            + (
                f"On the line of sight (phi = 0) the robot stops at {where}."
                if self.stops
                else "On the line of sight (phi = 0) V(d, 0) never vanishes on the distance "
                "range: the robot does not stop there."
            )
        )

    def to_dict(self) -> dict[str, Any]:
        """The JSON form.

        Returns
        -------
        dict
            Every field (formulas as ``{"latex", "text"}``), ``speed_zero``,
            ``turn_zero``, ``holds`` and ``note``.
        """
        return {
            "d_s": self.d_s,
            "speed": self.speed.to_dict(),
            "turn": self.turn.to_dict(),
            "speed_by_construction": self.speed_by_construction,
            "turn_by_construction": self.turn_by_construction,
            "speed_value": self.speed_value,
            "turn_value": self.turn_value,
            "speed_tolerance": self.speed_tolerance,
            "turn_tolerance": self.turn_tolerance,
            "speed_zero": self.speed_zero,
            "turn_zero": self.turn_zero,
            "holds": self.holds,
            "stops": [s.to_dict() for s in self.stops],
            "note": self.note,
        }


@dataclass(frozen=True)
class Stop:
    """A distance where the robot stops on the line of sight: ``V(d, 0) = 0``.

    Attributes
    ----------
    d : float
        The root [m]: a sign change located by bisection, or the middle of a band
        where ``|V| <= tolerance`` without a sign change.
    lo, hi : float
        The band of samples with ``|V(d, 0)|`` within the tolerance [m] (``d`` itself
        when the sign changes between two samples).
    turn : float
        ``Omega(d, 0)`` there [rad/s]: zero when it is a rest point of the loop.
    """

    d: float
    lo: float
    hi: float
    turn: float

    def to_dict(self) -> dict[str, float]:
        """The JSON form.

        Returns
        -------
        dict
            ``{"d", "lo", "hi", "turn"}``.
        """
        return {"d": self.d, "lo": self.lo, "hi": self.hi, "turn": self.turn}


@dataclass(frozen=True)
class TurnWithSpeed:
    """A bicycle turns only while it moves: ``Omega = V tan(gamma) / L``.

    Attributes
    ----------
    gain : Formula
        ``k(d, phi) = Omega / phi = V tan(gamma_F) / (L phi)`` [1/s].
    gain_at_rest : Formula
        ``k(d_s, phi)``: zero for the velocity rule (``V(d_s) = 0``).
    phidot_at_rest : Formula
        ``phidot`` of (16) at ``d = d_s``: the target's ``w_t / d_s`` alone for the rule.
    note : str
        What this does to the loop (text).
    """

    gain: Formula
    gain_at_rest: Formula
    phidot_at_rest: Formula
    note: str

    def to_dict(self) -> dict[str, Any]:
        """The JSON form.

        Returns
        -------
        dict
            ``{"gain", "gain_at_rest", "phidot_at_rest", "note"}``.
        """
        return {
            "gain": self.gain.to_dict(),
            "gain_at_rest": self.gain_at_rest.to_dict(),
            "phidot_at_rest": self.phidot_at_rest.to_dict(),
            "note": self.note,
        }


@dataclass(frozen=True)
class ClosedLoop:
    """The error dynamics (12), (16) and ``dW/dt`` of one controller, in its own laws.

    Attributes
    ----------
    plant : {"unicycle", "bicycle"}
        The robot.
    steer_kind : {"heading", "turn_rate", "wheel_angle"}
        The steering command.
    speed_source : {"rule", "fuzzy"}
        The velocity rule or a fuzzy speed output.
    speed, turn : Formula
        ``V = ...`` [m/s] and ``Omega = ...`` [rad/s].
    ddot, phidot : Formula
        (12) and (16) as derived from (4) and (11), the laws substituted.
    wdot : Formula
        ``dW/dt`` along them, ``W = phi^2/2 + lambda/2 (d - d_s)^2``.
    wdot_worst_box, wdot_worst_disc : Formula
        Its supremum over ``|w_r|, |w_t| <= nu_T`` and over ``w_r^2 + w_t^2 <= nu_T^2``.
    rest : RestPoint
        The tracking point checked at the controller.
    turn_with_speed : TurnWithSpeed or None
        For the bicycle: the loss of steering where the robot stops.
    """

    plant: str
    steer_kind: str
    speed_source: str
    speed: Formula
    turn: Formula
    ddot: Formula
    phidot: Formula
    wdot: Formula
    wdot_worst_box: Formula
    wdot_worst_disc: Formula
    rest: RestPoint
    turn_with_speed: TurnWithSpeed | None

    @property
    def is_papers_form(self) -> bool:
        """True for the paper's laws: velocity rule, heading correction, unicycle."""
        return (self.plant, self.steer_kind, self.speed_source) == (
            "unicycle",
            "heading",
            "rule",
        )

    def formulas(self) -> tuple[tuple[str, Formula], ...]:
        """``(name, formula)`` of the laws and the derived rates, in reading order.

        Returns
        -------
        tuple of (str, Formula)
            ``V``, ``Omega``, ``ddot``, ``phidot``, ``Wdot``, ``Wdot_worst_box``,
            ``Wdot_worst_disc``.
        """
        return (
            ("V", self.speed),
            ("Omega", self.turn),
            ("ddot", self.ddot),
            ("phidot", self.phidot),
            ("Wdot", self.wdot),
            ("Wdot_worst_box", self.wdot_worst_box),
            ("Wdot_worst_disc", self.wdot_worst_disc),
        )

    def to_dict(self) -> dict[str, Any]:
        """The JSON form (``closed_loop`` of ``verify-derivation --json``).

        Returns
        -------
        dict
            ``{"plant", "steer_kind", "speed_source", "formulas": {name: {"latex",
            "text"}}, "rest_point", "turn_with_speed"}`` (the last None for a unicycle).
        """
        return {
            "plant": self.plant,
            "steer_kind": self.steer_kind,
            "speed_source": self.speed_source,
            "formulas": {name: f.to_dict() for name, f in self.formulas()},
            "rest_point": self.rest.to_dict(),
            "turn_with_speed": None
            if self.turn_with_speed is None
            else self.turn_with_speed.to_dict(),
        }


@dataclass(frozen=True)
class _Symbolic:
    """The controller-independent part of :class:`ClosedLoop`."""

    formulas: tuple[Formula, ...]
    rest_speed: Formula
    rest_turn: Formula
    turn_with_speed: TurnWithSpeed | None


def _readable(expr: sp.Expr, laws_: Laws) -> sp.Expr:
    """``expr`` collected in the speed, as :mod:`fuzzytrack.proofs.corrected` shows it."""
    return sp.collect(sp.expand(expr), [laws_.shown_speed])


@cache
def _symbolic(steer_kind: str, fuzzy_speed: bool) -> _Symbolic:
    """Substitute the laws into (12), (16), differentiate ``W`` along them, bound it."""
    laws_ = laws(steer_kind, fuzzy_speed)
    rates = polar_rates()

    def shown(expr: sp.Expr) -> sp.Expr:  # laws in, the speed as ``shown_speed``
        return expr.subs(Omega, laws_.turn).subs(V, laws_.shown_speed)

    def full(expr: sp.Expr) -> sp.Expr:
        return shown(expr).subs(V, laws_.speed)

    W = lyapunov()
    wdot_shown = sp.expand(
        sp.diff(W, phi) * shown(rates.phidot) + sp.diff(W, d) * shown(rates.ddot)
    )
    worst = {m: worst_case(wdot_shown, m) for m in ("box", "disc")}
    sup_box, sup_disc = (
        r"\sup_{|w_r|, |w_t| \leq \nu_T} \dot{W}",
        r"\sup_{w_r^2 + w_t^2 \leq \nu_T^2} \dot{W}",
    )
    pairs = (
        ((r"V", "V"), laws_.speed, laws_.speed),
        ((r"\Omega", "Omega"), shown(Omega), full(Omega)),
        ((r"\dot{d}", "ddot"), _readable(shown(rates.ddot), laws_), full(rates.ddot)),
        ((r"\dot{\varphi}", "phidot"), _readable(shown(rates.phidot), laws_), full(rates.phidot)),
        ((r"\dot{W}", "Wdot"), _readable(wdot_shown, laws_), wdot_shown.subs(V, laws_.speed)),
        ((sup_box, "sup_box Wdot"), worst["box"], worst["box"].subs(V, laws_.speed)),
        ((sup_disc, "sup_disc Wdot"), worst["disc"], worst["disc"].subs(V, laws_.speed)),
    )
    formulas = tuple(_formula(lhs, s, f) for lhs, s, f in pairs)
    at_rest = {d: d_s, phi: 0}
    speed_rest = sp.simplify(laws_.speed.subs(at_rest))
    turn_rest = sp.simplify(full(Omega).subs(at_rest))
    rest_speed = _formula((r"V(d_s, 0)", "V(d_s, 0)"), speed_rest, speed_rest)
    rest_turn = _formula((r"\Omega(d_s, 0)", "Omega(d_s, 0)"), turn_rest, turn_rest)
    bicycle = _turn_with_speed(laws_, full) if steer_kind == "wheel_angle" else None
    return _Symbolic(formulas, rest_speed, rest_turn, bicycle)


def _turn_with_speed(laws_: Laws, full: Any) -> TurnWithSpeed:
    """``k = Omega / phi`` of a bicycle, and ``k`` and ``phidot`` where ``d = d_s``."""
    gain = laws_.turn / phi
    gain_full = gain.subs(V, laws_.speed)
    at_rest = sp.simplify(gain_full.subs(d, d_s))
    phidot_rest = sp.simplify(full(polar_rates().phidot).subs(d, d_s))
    stops_here = at_rest == 0
    note = (
        "A bicycle turns at Omega = V tan(gamma)/L: its steering acts only while it moves, "
        "and phidot = V (sin(phi)/d - tan(gamma)/L) + w_t/d. "
        + (
            "At d = d_s the velocity rule gives V = 0, so Omega = 0 whatever gamma: there "
            f"phidot = {to_text(phidot_rest)}, the target's lateral motion alone (the paper's "
            "Omega_T), which the robot cannot correct until d leaves d_s, and the gain "
            "k(d, phi) = V tan(gamma)/(L phi) -> 0 as d -> d_s, while k_req stays positive "
            "there (the target's lateral term nu_T |phi|/d remains): the corrected "
            "statement's condition k > k_req fails where its annulus crosses d = d_s, "
            "whatever the fuzzy system."
            if stops_here
            else "Wherever V_F(d, phi) = 0 the same holds: Omega = 0, phidot is the target's "
            "w_t/d alone and k = 0 there; the rest-point check lists where V_F(d, 0) = 0."
        )
    )
    return TurnWithSpeed(
        gain=_formula((r"k(d, \varphi)", "k(d, phi)"), gain, gain_full),
        gain_at_rest=_formula((r"k(d_s, \varphi)", "k(d_s, phi)"), at_rest, at_rest),
        phidot_at_rest=_formula(
            (r"\dot{\varphi}\big|_{d = d_s}", "phidot(d_s)"), phidot_rest, phidot_rest
        ),
        note=note,
    )


def stops(
    controller: TrackingController, tolerance: float, samples: int = STOP_SAMPLES
) -> tuple[Stop, ...]:
    """Where ``V(d, 0) = 0`` along the distance range: where the robot really stops.

    ``V(d, 0)`` is sampled on ``samples`` points of the distance input's range
    (widened to contain ``d_s``).  Samples with ``|V| <= tolerance`` form bands; a
    sign change (across a band or between two samples) is located by bisection on
    the sign of ``V``.  NaN (no rule fired) breaks a band and is never a root.

    Parameters
    ----------
    controller : TrackingController
        The controller.
    tolerance : float
        ``|V|`` below which a sample counts as zero [m/s].
    samples : int, optional
        Points of the search grid.

    Returns
    -------
    tuple of Stop
        In increasing ``d``.
    """
    lo, hi = controller.distance_range
    d_s_ = controller.params.d_s
    grid = np.linspace(min(lo, d_s_), max(hi, d_s_), samples)
    zero = np.zeros(1)

    def speed(x: np.ndarray) -> np.ndarray:
        return controller.velocity(x, np.zeros_like(x))

    def turn(x: float) -> float:
        return float(controller.omega(np.array([x]), zero)[0])

    v = speed(grid)
    sign = np.where(np.abs(v) <= tolerance, 0.0, np.sign(v))  # NaN stays NaN
    found: list[Stop] = []
    i = 0
    while i < samples - 1:
        if sign[i] == 0:
            j = i
            while j + 1 < samples and sign[j + 1] == 0:
                j += 1
            left, right = sign[i - 1] if i else np.nan, sign[j + 1] if j + 1 < samples else np.nan
            if left * right < 0:
                root = _bisect(speed, grid[i - 1], grid[j + 1])
            else:
                root = 0.5 * (grid[i] + grid[j])
            found.append(Stop(root, float(grid[i]), float(grid[j]), turn(root)))
            i = j + 1
        elif sign[i] * sign[i + 1] < 0:
            root = _bisect(speed, grid[i], grid[i + 1])
            found.append(Stop(root, root, root, turn(root)))
            i += 1
        else:
            i += 1
    if sign[-1] == 0 and (not found or found[-1].hi < grid[-1]):
        found.append(Stop(float(grid[-1]), float(grid[-1]), float(grid[-1]), turn(grid[-1])))
    return tuple(found)


def _bisect(f: Any, a: float, b: float) -> float:
    """A sign change of ``f`` in ``[a, b]`` (``f(a) f(b) < 0``), to rounding."""
    fa = np.sign(f(np.array([a]))[0])
    for _ in range(_BISECTIONS):
        m = 0.5 * (a + b)
        if m in (a, b):
            break
        fm = np.sign(f(np.array([m]))[0])
        if fm == 0:
            return float(m)
        if fm == fa:
            a = m
        else:
            b = m
    return float(0.5 * (a + b))


def rest_point(controller: TrackingController) -> RestPoint:
    """Check ``V(d_s, 0) = 0`` and ``Omega(d_s, 0) = 0`` at the controller.

    Parameters
    ----------
    controller : TrackingController
        The controller.

    Returns
    -------
    RestPoint
        The symbolic conditions, their values at the controller, the tolerances of
        :data:`REST_TOLERANCE` and the stops of :func:`stops`.
    """
    sym = _symbolic(controller.wiring.steer_kind, not controller.uses_speed_rule)
    d_s_ = controller.params.d_s
    at = (np.array([d_s_]), np.zeros(1))
    speed_tol = REST_TOLERANCE * controller.speed_limit
    return RestPoint(
        d_s=d_s_,
        speed=sym.rest_speed,
        turn=sym.rest_turn,
        speed_by_construction=sym.rest_speed.expr == 0,
        turn_by_construction=sym.rest_turn.expr == 0,
        speed_value=float(controller.velocity(*at)[0]),
        turn_value=float(controller.omega(*at)[0]),
        speed_tolerance=speed_tol,
        turn_tolerance=REST_TOLERANCE * controller.omega_limit,
        stops=stops(controller, speed_tol),
    )


def closed_loop(controller: TrackingController) -> ClosedLoop:
    """The closed-loop error dynamics of ``controller``, derived in its own laws.

    Parameters
    ----------
    controller : TrackingController
        The controller: its steering kind, speed source and plant choose the laws
        (:func:`laws`); its fuzzy system and parameters enter only the rest-point
        check.

    Returns
    -------
    ClosedLoop
        ``V``, ``Omega``, (12), (16), ``dW/dt`` and its worst cases, the rest point.
    """
    fuzzy = not controller.uses_speed_rule
    sym = _symbolic(controller.wiring.steer_kind, fuzzy)
    speed, turn, ddot, phidot, wdot, box, disc = sym.formulas
    return ClosedLoop(
        plant=controller.plant,
        steer_kind=controller.wiring.steer_kind,
        speed_source="fuzzy" if fuzzy else "rule",
        speed=speed,
        turn=turn,
        ddot=ddot,
        phidot=phidot,
        wdot=wdot,
        wdot_worst_box=box,
        wdot_worst_disc=disc,
        rest=rest_point(controller),
        turn_with_speed=sym.turn_with_speed,
    )
