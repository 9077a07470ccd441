"""The Lyapunov candidates of the region analysis, evaluated on points, CasADi and boxes.

Two candidates, both with the controller as built (its linear velocity ``V``: the
velocity rule ``V = nu_R sat((d - d_s)/b)`` in closed form, or the values of a
fuzzy speed output passed in; the fuzzy ``Omega_F``) and the worst case over
the target's admissible velocities (the ``"box"`` bounds ``|w_r|, |w_t| <= nu_T``
of the paper, or the exact ``"disc"`` ``w_r^2 + w_t^2 <= nu_T^2`` of (7)):

``corrected``
    ``W = phi^2/2 + lambda/2 (d - d_s)^2``, minimal at the tracking point
    ``(d_s, 0)``; its worst-case derivative is
    :func:`fuzzytrack.proofs.corrected.wdot_worst` (numpy and CasADi from
    :mod:`fuzzytrack.proofs.callables`).
``paper``
    Theorem 1's ``V_L = phi^2/2 + lambda d``, minimal at the collision
    ``(0, 0)``; its derivative along the correct dynamics is
    :func:`fuzzytrack.proofs.theorem1.vdot_paper_true`, affine in the disturbances, whose
    supremum is taken here exactly as :mod:`fuzzytrack.proofs.corrected` takes it for ``W``.

Nothing here derives dynamics: every expression comes from :mod:`proofs`.  For
boxes, the sympy expression is rewritten (exactly, and checked) in the
variables ``d``, ``e = d - d_s`` and ``s = sat(e / b)``, collected in ``s``, and
evaluated with the outward-rounded interval arithmetic of
:mod:`fuzzytrack.analysis.regions.interval`; this keeps the dependency loss of the natural interval
extension small near ``d = d_s``.  The worst cases are affine in ``V`` (checked,
:mod:`fuzzytrack.analysis.any_speed`), so
the same form with ``s = V / nu_R`` for an enclosure of a fuzzy ``V`` is the
natural interval extension in the independent variables ``(d, e, s, phi, Omega)``:
sound for every ``s``, not only ``|s| <= 1``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import cache, lru_cache

import numpy as np
import sympy as sp
from fuzzytrack.analysis.any_speed import worst_vdot
from fuzzytrack.analysis.regions.interval import LAMBDIFY_MODULE, Interval, clip, down, up
from fuzzytrack.analysis.regions.settings import DISTURBANCES
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import TrackingParams
from fuzzytrack.proofs import callables as PC
from fuzzytrack.proofs import corrected as PCOR
from fuzzytrack.proofs import theorem1 as T1
from fuzzytrack.proofs.symbols import Omega, V, b, d, d_s, lam, nu_R, nu_T, phi
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

CANDIDATES = ("corrected", "paper")
#: Arguments of every lambdified derivative, in order.
_ARGS = (d, phi, Omega, lam, d_s, nu_R, nu_T, b)
_e = sp.Symbol("e", real=True)  #: d - d_s
_s = sp.Symbol("s", real=True)  #: sat((d - d_s)/b)


@cache
def vdot_expression(name: str, model: str) -> sp.Expr:
    """Worst-case derivative of candidate ``name`` with the velocity rule, in ``_ARGS``.

    Parameters
    ----------
    name : {"corrected", "paper"}
    model : {"box", "disc"}
    """
    if name == "corrected":
        return PCOR.wdot_worst(model)
    return PCOR.worst_case(T1.vdot_paper_true(), model).subs(V, PCOR.velocity_rule())


@cache
def value_expression(name: str) -> sp.Expr:
    """The candidate itself, in ``(d, phi, lambda, d_s)``."""
    return PCOR.lyapunov() if name == "corrected" else T1.lyapunov_paper()


def _check_dyadic(expr: sp.Expr) -> None:
    """Interval evaluation takes printed constants as exact: only dyadic rationals allowed."""
    for q in expr.atoms(sp.Rational):
        den = int(q.q)
        if den & (den - 1):
            raise ValueError(f"constant {q} is not exactly representable in binary")


def _same_function(a: sp.Expr, b_: sp.Expr, symbols: tuple[sp.Symbol, ...]) -> bool:
    """True if ``a`` and ``b_`` agree (to 1e-9 relative) at 200 random points of the symbols."""
    rng = np.random.default_rng(0)
    points = rng.uniform(0.1, 3.0, size=(len(symbols), 200))
    points[1] = rng.uniform(-np.pi, np.pi, 200)  # phi
    fa, fb = (sp.lambdify(symbols, x, "numpy") for x in (a, b_))
    va, vb = fa(*points), fb(*points)
    return bool(np.allclose(va, vb, rtol=1e-9, atol=1e-12))


@cache
def _interval_function(name: str, model: str) -> Callable[..., Interval]:
    """Lambdified interval form of :func:`vdot_expression` in ``(d, e, s, phi, Omega, ...)``."""
    expr = vdot_expression(name, model)
    sat_d = PCOR.velocity_rule() / nu_R
    shifted = expr.xreplace({sat_d: _s}).subs(d, d_s + _e)
    flat = sp.expand(shifted, multinomial=False, power_exp=False, power_base=False)
    form = sp.collect(flat, _s).xreplace({d_s + _e: d})
    back = form.xreplace({_s: sat_d}).subs(_e, d - d_s)
    if not _same_function(back, expr, _ARGS):
        raise ValueError(f"interval form of the {name} derivative is not the original")
    if form.atoms(sp.Min, sp.Max):
        raise ValueError(f"interval form of the {name} derivative still holds a saturation")
    _check_dyadic(form)
    return sp.lambdify((d, _e, _s, phi, Omega, lam, d_s, nu_R, nu_T, b), form, [LAMBDIFY_MODULE])


@dataclass(frozen=True)
class Candidate:
    """A Lyapunov candidate with its weight and the loop's parameters.

    Parameters
    ----------
    name : {"corrected", "paper"}
    lam : float
        Weight lambda > 0 (``[rad^2/m^2]`` for ``corrected``, ``[rad^2/m]`` for ``paper``).
    params : TrackingParams
        ``d_s``, ``nu_R``, ``nu_T``, ``b`` are used.
    disturbance : {"box", "disc"}
        Set of admissible target velocities (module docstring).
    """

    name: str
    lam: float
    params: TrackingParams
    disturbance: str = "box"

    def __post_init__(self) -> None:
        if self.name not in CANDIDATES:
            raise ConfigError(f"candidate must be one of {CANDIDATES}, got {self.name!r}")
        if self.disturbance not in DISTURBANCES:
            raise ConfigError(
                f"disturbance must be one of {DISTURBANCES}, got {self.disturbance!r}"
            )
        if not (np.isfinite(self.lam) and self.lam > 0):
            raise ConfigError(f"lambda must be positive and finite, got {self.lam}")

    @property
    def minimum(self) -> tuple[float, float]:
        """The candidate's minimiser ``(d, phi)`` [m, rad]: the target set."""
        return (self.params.d_s, 0.0) if self.name == "corrected" else (0.0, 0.0)

    @property
    def label(self) -> str:
        """Human-readable formula."""
        if self.name == "corrected":
            return "W = phi^2/2 + lambda/2 (d - d_s)^2"
        return "V_L = phi^2/2 + lambda d (paper)"

    def with_lam(self, lam: float) -> Candidate:
        """The same candidate with another weight."""
        return Candidate(self.name, float(lam), self.params, self.disturbance)

    def _param_values(self) -> tuple[float, ...]:
        p = self.params
        return (self.lam, p.d_s, p.nu_R, p.nu_T, p.b)

    # --- points (numpy) ---------------------------------------------------------------

    def value(self, d_: ArrayLike, phi_: ArrayLike) -> Array:
        """The candidate at points [dimensionless; d in m, phi in rad]."""
        if self.name == "corrected":
            return PC.corrected_lyapunov(d_, phi_, lam=self.lam, d_s=self.params.d_s)
        return PC.paper_lyapunov(d_, phi_, lam=self.lam)

    def vdot(
        self,
        d_: ArrayLike,
        phi_: ArrayLike,
        omega: ArrayLike,
        velocity: ArrayLike | None = None,
    ) -> Array:
        """Worst-case derivative at points [1/s]; ``d > 0``.

        Parameters
        ----------
        d_, phi_ : array_like
            Distance [m] and angle [rad], broadcast together.
        omega : array_like
            The turn rate ``Omega_F`` there [rad/s].
        velocity : array_like, optional
            The linear velocity ``V`` there [m/s] (a fuzzy speed output); None:
            the velocity rule, in closed form.

        Returns
        -------
        ndarray
            Of the broadcast shape.
        """
        p = self.params
        if velocity is not None:
            return worst_vdot(
                self.name, self.disturbance, d_, phi_, velocity, omega,
                lam_=self.lam, d_s_=p.d_s, nu_T_=p.nu_T,
            )  # fmt: skip
        if self.name == "corrected":
            return PC.corrected_vdot_worst(
                d_, phi_, omega, lam=self.lam, d_s=p.d_s, nu_R=p.nu_R, nu_T=p.nu_T, b=p.b,
                disturbance=self.disturbance,
            )  # fmt: skip
        f = _numpy_function(self.name, self.disturbance)
        with np.errstate(divide="ignore", invalid="ignore"):
            out = f(*np.broadcast_arrays(d_, phi_, omega), *self._param_values())
        return np.asarray(out, dtype=float)

    # --- CasADi -------------------------------------------------------------------------

    def casadi_vdot(self):
        """``casadi.Function`` ``(d, phi, Omega) -> worst-case derivative`` (SX, scalars);
        built once per candidate (a sympy substitution, then the conversion) and kept."""
        return _casadi_vdot(self)

    def casadi_value(self):
        """``casadi.Function`` ``(d, phi) -> candidate`` (SX, scalars); built once per
        candidate and kept."""
        return _casadi_value(self)

    # --- boxes (intervals) --------------------------------------------------------------

    def value_range(self, d_: Interval, phi_: Interval) -> Interval:
        """Exact range of the candidate over boxes (it is separable and monotone in ``|.|``)."""
        a = _abs_range(phi_)
        if self.name == "corrected":
            e = _abs_range(Interval(down(d_.lo - self.params.d_s), up(d_.hi - self.params.d_s)))
            sq = Interval(down(e.lo * e.lo), up(e.hi * e.hi)) * (0.5 * self.lam)
        else:
            sq = d_ * self.lam
        return Interval(down(0.5 * down(a.lo * a.lo) + sq.lo), up(0.5 * up(a.hi * a.hi) + sq.hi))

    def vdot_range(
        self,
        d_: Interval,
        phi_: Interval,
        omega: Interval,
        measured_d: Interval | None = None,
        velocity: Interval | None = None,
    ) -> Interval:
        """Enclosure of the worst-case derivative over boxes, for ``omega`` enclosing ``Omega_F``.

        Parameters
        ----------
        d_ : Interval, shape (N,)
            Distance boxes [m], ``d_.lo > 0``.
        phi_ : Interval, shape (N,)
            Angle boxes [rad].
        omega : Interval, shape (N,)
            Enclosure of the turn rate over each box [rad/s].
        measured_d : Interval, optional
            The distances the velocity rule sees [m] (noisy measurements); default ``d_``.
        velocity : Interval, optional
            Enclosure of a fuzzy speed output ``V`` over each box [m/s] (from what
            the controller measures); None: the velocity rule.  When given,
            ``measured_d`` is not used.

        Returns
        -------
        Interval, shape (N,)
            Contains the worst-case derivative at every point of each box [1/s].
        """
        p = self.params
        e = Interval(down(d_.lo - p.d_s), up(d_.hi - p.d_s))
        if velocity is not None:
            s = velocity / p.nu_R  # the form is in s = V / nu_R (module docstring)
        else:
            seen = e if measured_d is None else measured_d - p.d_s
            s = clip(seen / p.b, -1.0, 1.0)
        f = _interval_function(self.name, self.disturbance)
        out = f(d_, e, s, phi_, omega, *self._param_values())
        return out if isinstance(out, Interval) else Interval.point(np.broadcast_to(out, d_.shape))


@cache
def _casadi_vdot_all(name: str, model: str):
    """``casadi.Function`` ``(d, phi, Omega, lam, d_s, nu_R, nu_T, b) -> derivative``: the
    sympy expression translated once per process, its parameters as inputs."""
    import casadi as ca

    syms = [ca.SX.sym(str(a)) for a in _ARGS]
    out = PC.to_casadi(vdot_expression(name, model), dict(zip(_ARGS, syms, strict=True)))
    return ca.Function("vdot_all", syms, [out])


@lru_cache(maxsize=64)
def _casadi_vdot(candidate: Candidate):
    """:meth:`Candidate.casadi_vdot`: :func:`_casadi_vdot_all` at the candidate's
    parameters (one function per candidate)."""
    import casadi as ca

    syms = [ca.SX.sym(n) for n in ("d", "phi", "Omega")]
    out = _casadi_vdot_all(candidate.name, candidate.disturbance)(
        *syms, *candidate._param_values()
    )
    return ca.Function("vdot", syms, [out], ["d", "phi", "Omega"], ["vdot"])


@lru_cache(maxsize=64)
def _casadi_value(candidate: Candidate):
    """:meth:`Candidate.casadi_value`, built (one function per candidate)."""
    import casadi as ca

    syms = [ca.SX.sym(n) for n in ("d", "phi")]
    values = {lam: candidate.lam, d_s: candidate.params.d_s}
    expr = value_expression(candidate.name).subs(values)
    out = PC.to_casadi(expr, {d: syms[0], phi: syms[1]})
    return ca.Function("value", syms, [out], ["d", "phi"], ["value"])


def _abs_range(x: Interval) -> Interval:
    straddles = (x.lo <= 0.0) & (x.hi >= 0.0)
    lo = np.where(straddles, 0.0, np.minimum(np.abs(x.lo), np.abs(x.hi)))
    return Interval(lo, np.maximum(np.abs(x.lo), np.abs(x.hi)))


@cache
def _numpy_function(name: str, model: str) -> Callable[..., Array]:
    return sp.lambdify(_ARGS, vdot_expression(name, model), "numpy")
