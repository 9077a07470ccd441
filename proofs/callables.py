"""The error dynamics and Lyapunov conditions as numerical functions (numpy and CasADi).

This module is the one source of truth for the dynamics in fuzzytrack: every
function below is generated from the sympy expressions derived in
:mod:`fuzzytrack.proofs.derive`, :mod:`fuzzytrack.proofs.theorem1` and
:mod:`fuzzytrack.proofs.corrected`
(``sympy.lambdify`` for numpy, a small sympy -> CasADi translator for CasADi),
so the analysis cannot drift from the derivation.

Conventions (docs/design.md): SI units (m, s, rad); theta counter-clockwise;
``phi = wrap(atan2(y_T - y, x_T - x) - theta)``, ``phi > 0`` when the target is on
the left; ``Omega > 0`` turns left.  The target's velocity enters through its
line-of-sight components ``w_r`` (radial, along robot -> target) and ``w_t``
(tangential, 90 deg CCW from it), see :func:`los_disturbances`; (7) bounds both
by ``nu_T``.

numpy functions take array_like arguments that broadcast against each other
and return float arrays of the broadcast shape (0-d for scalars).  Distances
must be positive: the dynamics are singular at ``d = 0`` and an
:class:`~fuzzytrack.controller.errors.InputError` is raised otherwise.

CasADi: :func:`casadi_function` returns a ``casadi.Function`` of scalar inputs
in the order and with the names of the numpy function's parameters (keywords
included); use ``.map(n)`` to evaluate many points.  :data:`CASADI_NAMES` lists
the available names.  The expressions are built lazily, on first use (the
derivation takes about a second).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache

import numpy as np
import sympy as sp
from fuzzytrack.controller.errors import InputError
from fuzzytrack.proofs import corrected as C
from fuzzytrack.proofs import printed as P
from fuzzytrack.proofs import symbols as S
from fuzzytrack.proofs import theorem1 as T1
from fuzzytrack.proofs.derive import los_components, polar_rates
from fuzzytrack.proofs.symbols import (
    Omega,
    Omega_T,
    V,
    b,
    d,
    d_s,
    k,
    k_min,
    lam,
    nu_R,
    nu_T,
    nu_x,
    nu_y,
    nuhat_T,
    phi,
    psi,
    w_r,
    w_t,
)
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "CASADI_NAMES",
    "build_all",
    "casadi_function",
    "corrected_distance_band",
    "corrected_k_required",
    "corrected_levels",
    "corrected_lyapunov",
    "corrected_vdot",
    "corrected_vdot_worst",
    "d_dot",
    "los_disturbances",
    "paper_kmin",
    "paper_lyapunov",
    "paper_vdot",
    "paper_vdot_bound",
    "paper_vdot_printed",
    "phi_dot",
    "to_casadi",
    "velocity_rule",
]

Array = NDArray[np.float64]

_phi_max = sp.Symbol("phi_max", positive=True)  #: range of |phi| in paper_kmin


@dataclass(frozen=True)
class _Spec:
    """A callable: how to build its expressions and the order of its inputs."""

    build: Callable[[], tuple[sp.Expr, ...]]
    inputs: tuple[sp.Symbol, ...]
    names: tuple[str, ...]


def _los() -> tuple[sp.Expr, ...]:
    return los_components()


def _kmin() -> tuple[sp.Expr, ...]:
    return (T1.kmin_paper(_phi_max),)


#: Every callable: expressions, inputs (sympy symbols) and input names.
_SPECS: dict[str, _Spec] = {
    "d_dot": _Spec(lambda: (polar_rates().ddot,), (d, phi, V, w_r), ("d", "phi", "V", "w_r")),
    "phi_dot": _Spec(
        lambda: (polar_rates().phidot,),
        (d, phi, V, Omega, w_t),
        ("d", "phi", "V", "Omega", "w_t"),
    ),
    "los_disturbances": _Spec(_los, (psi, nu_x, nu_y), ("psi", "v_x", "v_y")),
    "velocity_rule": _Spec(
        lambda: (C.velocity_rule(),), (d, d_s, nu_R, b), ("d", "d_s", "nu_R", "b")
    ),
    "paper_lyapunov": _Spec(lambda: (T1.lyapunov_paper(),), (d, phi, lam), ("d", "phi", "lam")),
    "paper_vdot": _Spec(
        lambda: (T1.vdot_paper_true(),),
        (d, phi, V, Omega, w_r, w_t, lam),
        ("d", "phi", "V", "Omega", "w_r", "w_t", "lam"),
    ),
    "paper_vdot_printed": _Spec(
        lambda: (P.PROOF_VDOT.rows[0].rhs,),
        (d, phi, k, Omega_T, nuhat_T, lam, nu_R),
        ("d", "phi", "k", "Omega_T", "nuhat_T", "lam", "nu_R"),
    ),
    "paper_vdot_bound": _Spec(
        lambda: (T1.bound_printed(),),
        (d, phi, k_min, lam, nu_R, nu_T),
        ("d", "phi", "k_min", "lam", "nu_R", "nu_T"),
    ),
    "paper_kmin": _Spec(
        _kmin, (d, lam, nu_R, nu_T, _phi_max), ("d", "lam", "nu_R", "nu_T", "phi_max")
    ),
    "corrected_lyapunov": _Spec(
        lambda: (C.lyapunov(),), (d, phi, lam, d_s), ("d", "phi", "lam", "d_s")
    ),
    "corrected_vdot": _Spec(
        lambda: (C.wdot(),),
        (d, phi, Omega, w_r, w_t, lam, d_s, nu_R, b),
        ("d", "phi", "Omega", "w_r", "w_t", "lam", "d_s", "nu_R", "b"),
    ),
    **{
        f"corrected_vdot_worst_{model}": _Spec(
            (lambda m=model: (C.wdot_worst(m),)),
            (d, phi, Omega, lam, d_s, nu_R, nu_T, b),
            ("d", "phi", "Omega", "lam", "d_s", "nu_R", "nu_T", "b"),
        )
        for model in C.DISTURBANCE_MODELS
    },
    **{
        f"corrected_k_required_{model}": _Spec(
            (lambda m=model: (C.k_required(m),)),
            (d, phi, lam, d_s, nu_R, nu_T, b),
            ("d", "phi", "lam", "d_s", "nu_R", "nu_T", "b"),
        )
        for model in C.DISTURBANCE_MODELS
    },
}

#: Names accepted by :func:`casadi_function`.
CASADI_NAMES: tuple[str, ...] = tuple(_SPECS)


# --- sympy -> numpy ----------------------------------------------------------------------


@cache
def _numpy(name: str) -> Callable[..., tuple[Array, ...]]:
    spec = _SPECS[name]
    exprs = spec.build()
    funcs = [sp.lambdify(spec.inputs, e, modules="numpy") for e in exprs]

    def evaluate(*args: ArrayLike) -> tuple[Array, ...]:
        arrays = [np.asarray(a, dtype=float) for a in args]
        shape = np.broadcast_shapes(*(a.shape for a in arrays))
        with np.errstate(divide="ignore", invalid="ignore"):
            return tuple(np.array(np.broadcast_to(f(*arrays), shape), dtype=float) for f in funcs)

    return evaluate


def build_all() -> None:
    """Build every numpy callable now (the sympy derivations behind them included).

    They are otherwise built on first use; building them up front (about 2 s) lets
    processes forked afterwards inherit them instead of each deriving its own.
    """
    for name in _SPECS:
        _numpy(name)


def _positive(
    name: str, value: ArrayLike, why: str = "the error dynamics are singular at d = 0"
) -> None:
    """Raise :class:`InputError` unless every entry of ``value`` is > 0 (NaN fails too)."""
    a = np.asarray(value, dtype=float)
    if not np.all(a > 0):
        bad = a[~(a > 0)] if a.ndim else a
        raise InputError(
            f"{name} must be > 0 everywhere ({why}); got {np.ravel(bad)[:3].tolist()}"
        )


# --- error dynamics ----------------------------------------------------------------------


def d_dot(d: ArrayLike, phi: ArrayLike, V: ArrayLike, w_r: ArrayLike) -> Array:
    """Rate of the distance, ``ddot = -V cos(phi) + w_r`` (the correct (12)).

    Parameters
    ----------
    d : array_like
        Distance robot -> target [m], > 0.
    phi : array_like
        Line-of-sight angle [rad], CCW, ``phi > 0`` target on the left.
    V : array_like
        Robot's linear speed [m/s] (the actual one, not the maximum nu_R).
    w_r : array_like
        Target velocity along robot -> target [m/s], ``|w_r| <= nu_T``.

    Returns
    -------
    ndarray
        ``ddot`` [m/s], broadcast shape.
    """
    _positive("d", d)
    return _numpy("d_dot")(d, phi, V, w_r)[0]


def phi_dot(d: ArrayLike, phi: ArrayLike, V: ArrayLike, Omega: ArrayLike, w_t: ArrayLike) -> Array:
    """Rate of the LOS angle, ``phidot = V sin(phi)/d - Omega + w_t/d`` (the correct (16)).

    Parameters
    ----------
    d : array_like
        Distance [m], > 0.
    phi : array_like
        Line-of-sight angle [rad].
    V : array_like
        Linear speed [m/s].
    Omega : array_like
        Turn rate thetadot [rad/s], CCW positive.
    w_t : array_like
        Target velocity 90 deg CCW from the line of sight [m/s], ``|w_t| <= nu_T``;
        the paper's ``Omega_T`` is ``w_t / d``.

    Returns
    -------
    ndarray
        ``phidot`` [rad/s].
    """
    _positive("d", d)
    return _numpy("phi_dot")(d, phi, V, Omega, w_t)[0]


def los_disturbances(psi: ArrayLike, v_x: ArrayLike, v_y: ArrayLike) -> tuple[Array, Array]:
    """The target velocity in the line-of-sight frame, ``(w_r, w_t)``.

    Parameters
    ----------
    psi : array_like
        Absolute bearing robot -> target, ``atan2(y_T - y, x_T - x) = theta + phi`` [rad].
    v_x, v_y : array_like
        Target velocity in the world frame [m/s].

    Returns
    -------
    w_r, w_t : ndarray
        Radial and tangential components [m/s]; ``w_r^2 + w_t^2 = v_x^2 + v_y^2``.
    """
    w_r_, w_t_ = _numpy("los_disturbances")(psi, v_x, v_y)
    return w_r_, w_t_


def velocity_rule(d: ArrayLike, *, d_s: float, nu_R: float, b: float) -> Array:
    """The controller's linear velocity ``V = nu_R sat((d - d_s)/b)`` [m/s].

    Parameters
    ----------
    d : array_like
        Distance [m].
    d_s : float
        Safe distance [m].
    nu_R : float
        Maximum speed [m/s].
    b : float
        Velocity band [m], > 0.

    Returns
    -------
    ndarray
        ``V`` [m/s], of the shape of ``d``.
    """
    _positive("b", b, "the velocity band divides d - d_s")
    return _numpy("velocity_rule")(d, d_s, nu_R, b)[0]


# --- the paper's Theorem 1 -----------------------------------------------------------------


def paper_lyapunov(d: ArrayLike, phi: ArrayLike, *, lam: float) -> Array:
    """The paper's candidate ``V_L = phi^2/2 + lam d``.

    Parameters
    ----------
    d : array_like
        Distance [m].
    phi : array_like
        LOS angle [rad].
    lam : float
        Weight lambda [rad^2/m], > 0.

    Returns
    -------
    ndarray
        ``V_L`` at each point, of the broadcast shape of ``d`` and ``phi``.
    """
    return _numpy("paper_lyapunov")(d, phi, lam)[0]


def paper_vdot(
    d: ArrayLike,
    phi: ArrayLike,
    V: ArrayLike,
    Omega: ArrayLike,
    w_r: ArrayLike,
    w_t: ArrayLike,
    *,
    lam: float,
) -> Array:
    """``d V_L/dt`` along the correct dynamics: ``phi phidot + lam ddot``.

    Parameters
    ----------
    d, phi, V, Omega, w_r, w_t : array_like
        As in :func:`d_dot` and :func:`phi_dot` [m, rad, m/s, rad/s, m/s, m/s].
    lam : float
        Weight lambda [rad^2/m].

    Returns
    -------
    ndarray
        [rad^2/s].
    """
    _positive("d", d)
    return _numpy("paper_vdot")(d, phi, V, Omega, w_r, w_t, lam)[0]


def paper_vdot_printed(
    d: ArrayLike,
    phi: ArrayLike,
    k: ArrayLike,
    Omega_T: ArrayLike,
    nuhat_T: ArrayLike,
    *,
    lam: float,
    nu_R: float,
) -> Array:
    """The proof's printed ``V-dot = (nu_R/d) phi sin phi - k phi^2 + phi Omega_T
    - lam nu_R cos phi + lam nuhat_T``.

    Parameters
    ----------
    d, phi : array_like
        Distance [m] (> 0) and LOS angle [rad].
    k : array_like
        Gain k(d, phi) [1/s].
    Omega_T : array_like
        The paper's lateral disturbance [rad/s] (``w_t / d``).
    nuhat_T : array_like
        The paper's radial disturbance [m/s] (``w_r``).
    lam : float
        Weight lambda.
    nu_R : float
        Robot's maximum speed [m/s].

    Returns
    -------
    ndarray
        The printed V-dot [1/s] at each point, of the broadcast shape of the inputs.
    """
    _positive("d", d)
    return _numpy("paper_vdot_printed")(d, phi, k, Omega_T, nuhat_T, lam, nu_R)[0]


def paper_vdot_bound(
    d: ArrayLike, phi: ArrayLike, *, k_min: float, lam: float, nu_R: float, nu_T: float
) -> Array:
    """The proof's bound on its V-dot (the inequality before the end of the proof).

    ``(nu_R/d - k_min + lam nu_R/2) phi^2 + (nu_T/d)|phi| - lam (nu_R - nu_T)``.

    Parameters
    ----------
    d, phi : array_like
        Distance [m] (> 0) and LOS angle [rad].
    k_min : float
        Lower bound of k [1/s].
    lam, nu_R, nu_T : float
        Weight lambda, maximum robot speed and target speed bound [m/s].

    Returns
    -------
    ndarray
        The bound [1/s] at each point, of the broadcast shape of ``d`` and ``phi``.
    """
    _positive("d", d)
    return _numpy("paper_vdot_bound")(d, phi, k_min, lam, nu_R, nu_T)[0]


def paper_kmin(
    d: ArrayLike, *, lam: float, nu_R: float, nu_T: float, phi_max: float = np.inf
) -> Array:
    """The least ``k_min`` making the proof's bound negative for ``0 < |phi| <= phi_max``.

    ``nu_R/d + lam nu_R/2 + nu_T^2 / (4 lam (nu_R - nu_T) d^2)`` when ``phi_max`` is
    large; smaller (but still ``~ 1/d`` or worse as ``d -> 0``) for ``phi_max = pi/2``,
    the proof's stated range.  See :func:`fuzzytrack.proofs.theorem1.kmin_paper`.

    Parameters
    ----------
    d : array_like
        Distance [m], > 0.
    lam, nu_R, nu_T : float
        Weight lambda, speeds [m/s]; requires ``nu_R > nu_T``.
    phi_max : float
        Range of ``|phi|`` [rad], default unbounded.

    Returns
    -------
    ndarray
        [1/s].
    """
    _positive("d", d)
    if not nu_R > nu_T:
        raise InputError(f"paper_kmin needs nu_R > nu_T; got nu_R={nu_R}, nu_T={nu_T}")
    return _numpy("paper_kmin")(d, lam, nu_R, nu_T, phi_max)[0]


# --- the corrected statement ---------------------------------------------------------------


def corrected_lyapunov(d: ArrayLike, phi: ArrayLike, *, lam: float, d_s: float) -> Array:
    """The corrected candidate ``W = phi^2/2 + lam/2 (d - d_s)^2``.

    Parameters
    ----------
    d, phi : array_like
        Distance [m] and LOS angle [rad].
    lam : float
        Weight lambda [rad^2/m^2], > 0.
    d_s : float
        Safe distance [m].

    Returns
    -------
    ndarray
        ``W`` [rad^2] at each point, of the broadcast shape of ``d`` and ``phi``.
    """
    return _numpy("corrected_lyapunov")(d, phi, lam, d_s)[0]


def corrected_vdot(
    d: ArrayLike,
    phi: ArrayLike,
    Omega: ArrayLike,
    w_r: ArrayLike,
    w_t: ArrayLike,
    *,
    lam: float,
    d_s: float,
    nu_R: float,
    b: float,
) -> Array:
    """``dW/dt`` along the correct dynamics with the velocity rule ``V = nu_R sat((d - d_s)/b)``.

    Parameters
    ----------
    d, phi : array_like
        Distance [m] (> 0) and LOS angle [rad].
    Omega : array_like
        Turn rate [rad/s], CCW (e.g. the fuzzy output ``Omega_F(d, phi)``).
    w_r, w_t : array_like
        Target velocity, radial and tangential [m/s] (:func:`los_disturbances`).
    lam, d_s, nu_R, b : float
        Weight [rad^2/m^2], safe distance [m], maximum speed [m/s], band [m].

    Returns
    -------
    ndarray
        ``dW/dt`` [rad^2/s] at each point, of the broadcast shape of the inputs.
    """
    _positive("d", d)
    return _numpy("corrected_vdot")(d, phi, Omega, w_r, w_t, lam, d_s, nu_R, b)[0]


def _model(disturbance: str) -> str:
    if disturbance not in C.DISTURBANCE_MODELS:
        raise InputError(f"disturbance must be one of {C.DISTURBANCE_MODELS}; got {disturbance!r}")
    return disturbance


def corrected_vdot_worst(
    d: ArrayLike,
    phi: ArrayLike,
    Omega: ArrayLike,
    *,
    lam: float,
    d_s: float,
    nu_R: float,
    nu_T: float,
    b: float,
    disturbance: str = "box",
) -> Array:
    """Supremum of :func:`corrected_vdot` over the admissible target velocities.

    Parameters
    ----------
    d, phi, Omega : array_like
        Distance [m] (> 0), LOS angle [rad], turn rate [rad/s].
    lam, d_s, nu_R, nu_T, b : float
        Weight, safe distance [m], speeds [m/s], band [m].
    disturbance : {"box", "disc"}
        ``"box"``: ``|w_r|, |w_t| <= nu_T`` (the paper's bounds); ``"disc"``:
        ``w_r^2 + w_t^2 <= nu_T^2`` (exact for (7), less conservative).

    Returns
    -------
    ndarray
        Negative where W decreases for every target motion.
    """
    _positive("d", d)
    name = f"corrected_vdot_worst_{_model(disturbance)}"
    return _numpy(name)(d, phi, Omega, lam, d_s, nu_R, nu_T, b)[0]


def corrected_k_required(
    d: ArrayLike,
    phi: ArrayLike,
    *,
    lam: float,
    d_s: float,
    nu_R: float,
    nu_T: float,
    b: float,
    disturbance: str = "box",
) -> Array:
    """The gain above which ``Omega = k phi`` makes the worst-case ``dW/dt`` negative.

    ``corrected_vdot_worst(d, phi, k phi) < 0`` iff ``k > corrected_k_required(d, phi)``.
    At ``phi = 0`` the gain does not matter: the value is ``-inf`` where the worst case
    is negative anyway (``|d - d_s| > b nu_T / nu_R``) and ``+inf`` where no gain helps.

    Parameters
    ----------
    d, phi : array_like
        Distance [m] (> 0) and LOS angle [rad].
    lam, d_s, nu_R, nu_T, b : float
        As in :func:`corrected_vdot_worst`.
    disturbance : {"box", "disc"}
        Disturbance model.

    Returns
    -------
    ndarray
        [1/s].
    """
    _positive("d", d)
    name = f"corrected_k_required_{_model(disturbance)}"
    return _numpy(name)(d, phi, lam, d_s, nu_R, nu_T, b)[0]


def corrected_distance_band(*, nu_R: float, nu_T: float, b: float) -> float:
    """Half-width of the band around ``d_s`` where no gain makes ``dW/dt`` negative.

    At ``phi = 0`` the steering drops out of the worst-case ``dW/dt``; it is
    negative exactly where ``|d - d_s| > b nu_T / nu_R``
    (:func:`fuzzytrack.proofs.corrected.distance_band`).

    Parameters
    ----------
    nu_R, nu_T : float
        Maximum robot speed and target speed bound [m/s].
    b : float
        Velocity band [m].

    Returns
    -------
    float
        ``b nu_T / nu_R`` [m].
    """
    half = C.distance_band().half_width
    return float(half.subs({S.nu_R: nu_R, S.nu_T: nu_T, S.b: b}))


def corrected_levels(
    *, lam: float, d_s: float, nu_R: float, nu_T: float, b: float
) -> tuple[float, float]:
    """The admissible levels of W for the corrected statement.

    The annulus ``{c_in <= W <= c_out}`` must satisfy ``c_min < c_in < c_out < c_max``:
    ``c_min = lam/2 (b nu_T/nu_R)^2`` (the inner set contains the band at ``phi = 0``)
    and ``c_max = min(lam d_s^2 / 2, pi^2/2)`` (the outer set stays in ``d > 0``, so
    away from collision, and in ``|phi| < pi``, away from the wrap).

    Parameters
    ----------
    lam : float
        Weight lambda [rad^2/m^2].
    d_s : float
        Safe distance [m].
    nu_R, nu_T : float
        Speeds [m/s].
    b : float
        Velocity band [m].

    Returns
    -------
    c_min, c_max : float
    """
    values = {S.lam: lam, S.d_s: d_s, S.nu_R: nu_R, S.nu_T: nu_T, S.b: b}
    return float(C.level_min().subs(values)), float(C.level_max().subs(values))


# --- sympy -> CasADi -------------------------------------------------------------------------


def to_casadi(expr: sp.Basic, variables: dict[sp.Symbol, object]) -> object:
    """Translate a sympy expression into a CasADi expression.

    Parameters
    ----------
    expr : sympy.Basic
        Built from numbers, symbols, + * ^, sin cos tan atan atan2 exp log sqrt,
        Abs sign Min Max, Piecewise and (in)equalities / And / Or.
    variables : dict
        sympy symbol -> CasADi symbol (SX or MX).

    Returns
    -------
    casadi.SX or casadi.MX (or a float for constants)
    """
    import casadi as ca

    unary = {
        sp.sin: ca.sin,
        sp.cos: ca.cos,
        sp.tan: ca.tan,
        sp.atan: ca.atan,
        sp.exp: ca.exp,
        sp.log: ca.log,
        sp.Abs: ca.fabs,
        sp.sign: ca.sign,
    }
    relations = {
        sp.StrictLessThan: lambda a, c: a < c,
        sp.LessThan: lambda a, c: a <= c,
        sp.StrictGreaterThan: lambda a, c: a > c,
        sp.GreaterThan: lambda a, c: a >= c,
        sp.Equality: lambda a, c: a == c,
        sp.Unequality: lambda a, c: a != c,
    }

    def go(e: sp.Basic) -> object:
        if e.is_Symbol:
            if e not in variables:
                raise KeyError(f"no CasADi variable for symbol {e}")
            return variables[e]
        if e is sp.oo:
            return ca.inf
        if e is sp.S.NegativeInfinity:
            return -ca.inf
        if e is sp.true:
            return 1
        if e is sp.false:
            return 0
        if e.is_Number or e.is_NumberSymbol:
            return float(e)
        args = [go(a) for a in e.args] if not isinstance(e, sp.Piecewise) else []
        if e.is_Add:
            out = args[0]
            for a in args[1:]:
                out = out + a
            return out
        if e.is_Mul:
            out = args[0]
            for a in args[1:]:
                out = out * a
            return out
        if e.is_Pow:
            base, exponent = args
            if e.exp == sp.Rational(1, 2):
                return ca.sqrt(base)
            return base**exponent
        if e.func in unary:
            return unary[e.func](args[0])
        if e.func == sp.atan2:
            return ca.atan2(args[0], args[1])
        if e.func in (sp.Min, sp.Max):
            pick = ca.fmin if e.func == sp.Min else ca.fmax
            out = args[0]
            for a in args[1:]:
                out = pick(out, a)
            return out
        if type(e) in relations:
            return relations[type(e)](args[0], args[1])
        if isinstance(e, sp.And):
            out = args[0]
            for a in args[1:]:
                out = ca.logic_and(out, a)
            return out
        if isinstance(e, sp.Or):
            out = args[0]
            for a in args[1:]:
                out = ca.logic_or(out, a)
            return out
        if isinstance(e, sp.Piecewise):
            *pieces, (last, last_cond) = e.args
            if last_cond is not sp.true:
                raise NotImplementedError(f"Piecewise without a default branch: {e}")
            out = go(last)
            for value, cond in reversed(pieces):
                out = ca.if_else(go(cond), go(value), out)
            return out
        raise NotImplementedError(f"no CasADi translation for {e.func.__name__} in {e}")

    return go(expr)


@cache
def casadi_function(name: str, kind: str = "SX") -> object:
    """A ``casadi.Function`` for one of :data:`CASADI_NAMES`.

    Parameters
    ----------
    name : str
        The numpy function's name; the worst-case and required-gain functions are
        ``corrected_vdot_worst_box`` / ``_disc`` and ``corrected_k_required_box`` /
        ``_disc``.
    kind : {"SX", "MX"}
        CasADi symbol type.

    Returns
    -------
    casadi.Function
        Scalar inputs in the order (and with the names) of the numpy function's
        parameters, keyword ones included (e.g. ``paper_kmin(d, lam, nu_R, nu_T,
        phi_max)``); one output per returned array.
    """
    import casadi as ca

    if name not in _SPECS:
        raise InputError(f"unknown callable {name!r}; known: {', '.join(CASADI_NAMES)}")
    if kind not in ("SX", "MX"):
        raise InputError(f"kind must be 'SX' or 'MX'; got {kind!r}")
    spec = _SPECS[name]
    sym = ca.SX.sym if kind == "SX" else ca.MX.sym
    inputs = [sym(n) for n in spec.names]
    variables = dict(zip(spec.inputs, inputs, strict=True))
    outputs = [to_casadi(e, variables) for e in spec.build()]
    outputs = [o if isinstance(o, (ca.SX, ca.MX)) else ca.DM(o) for o in outputs]
    out_names = [f"out{i}" for i in range(len(outputs))] if len(outputs) > 1 else ["out"]
    return ca.Function(name, inputs, outputs, list(spec.names), out_names)
