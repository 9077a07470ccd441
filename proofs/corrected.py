"""A corrected stability statement: regional ultimate boundedness at the safe distance.

Theorem 1 fails (:mod:`fuzzytrack.proofs.theorem1`); what can be shown instead, with the
same tools, is derived here for the controller as built:

* the real velocity rule ``V = nu_R sat((d - d_s)/b)`` (reverse allowed);
* any steering law ``Omega = Omega_F(d, phi)``, written ``Omega_F = k(d, phi) phi``
  with Table 1's sign (``k >= 0`` pursues the target; Omega CCW as in (4));
* target motion bounded as in (7), entering through the derived disturbances
  ``|w_r| <= nu_T`` (radial) and ``|w_t / d| <= nu_T / d`` (lateral);
* the candidate ``W = phi^2/2 + lambda/2 (d - d_s)^2``, which vanishes at the
  tracking point ``(d_s, 0)`` rather than at the collision ``d = 0``.

:func:`wdot` is its derivative along the correct dynamics (12), (16) of
:mod:`fuzzytrack.proofs.derive`; :func:`wdot_worst` its supremum over the disturbance
bounds (a box, as the paper states them, or the exact disc
``w_r^2 + w_t^2 <= nu_T^2``), computed by :func:`worst_case` for any derivative
affine in the disturbances (also the closed loops of :mod:`fuzzytrack.proofs.closed_loop`);
:func:`k_required` the gain above which the worst case is negative.
:func:`statement` assembles the result.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp
from fuzzytrack.proofs.derive import polar_rates
from fuzzytrack.proofs.symbols import (
    Omega,
    Omega_max,
    V,
    b,
    d,
    d_s,
    ddot,
    k,
    lam,
    nu_R,
    nu_T,
    phi,
    phidot,
    to_latex,
    to_text,
    w_r,
    w_t,
)

__all__ = [
    "DISTURBANCE_MODELS",
    "DistanceBand",
    "Statement",
    "distance_band",
    "k_required",
    "level_max",
    "level_min",
    "lyapunov",
    "obstruction",
    "statement",
    "velocity_rule",
    "wdot",
    "wdot_worst",
    "worst_case",
]

DISTURBANCE_MODELS = ("box", "disc")


def sat(u: sp.Expr) -> sp.Expr:
    """Unit saturation ``min(1, max(-1, u))``."""
    return sp.Min(1, sp.Max(-1, u))


def velocity_rule() -> sp.Expr:
    """The controller's linear velocity ``nu_R sat((d - d_s)/b)`` [m/s].

    Returns
    -------
    sympy.Expr
        ``V`` in ``d``.
    """
    return nu_R * sat((d - d_s) / b)


def lyapunov() -> sp.Expr:
    """The corrected candidate ``W = phi^2/2 + lambda/2 (d - d_s)^2`` (lambda [1/m^2]).

    Returns
    -------
    sympy.Expr
        ``W`` in ``d`` and ``phi``.
    """
    return phi**2 / 2 + lam / 2 * (d - d_s) ** 2


@cache
def wdot_any_speed() -> sp.Expr:
    """``dW/dt`` along (12), (16) for any speed ``V`` and turn rate ``Omega``."""
    rates = polar_rates()
    W = lyapunov()
    chain = sp.diff(W, phi) * phidot + sp.diff(W, d) * ddot
    return sp.expand(chain.subs({phidot: rates.phidot, ddot: rates.ddot}))


@cache
def wdot() -> sp.Expr:
    """``dW/dt`` along (12), (16) with the velocity rule; ``Omega`` left free.

    A function of ``d, phi, Omega, w_r, w_t, lambda, d_s, nu_R, b``.

    Returns
    -------
    sympy.Expr
        ``dW/dt`` in ``(d, phi, Omega, w_r, w_t)`` and the parameters.
    """
    return wdot_any_speed().subs(V, velocity_rule())


def disturbance_coefficients(expr: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """``expr`` (a ``dW/dt``) is affine in ``(w_r, w_t)``: return their coefficients (checked)."""
    c_r, c_t = sp.diff(expr, w_r), sp.diff(expr, w_t)
    if any(sp.diff(c, w) != 0 for c in (c_r, c_t) for w in (w_r, w_t)):
        raise ValueError("dW/dt is not affine in the disturbances")
    return sp.simplify(c_r), sp.simplify(c_t)


def worst_case(expr: sp.Expr, model: str = "box") -> sp.Expr:
    """Supremum of ``expr``, affine in ``(w_r, w_t)``, over the target's admissible velocities.

    Parameters
    ----------
    expr : sympy.Expr
        A derivative ``dW/dt`` along (12), (16): affine in ``(w_r, w_t)`` [m/s] (checked).
    model : {"box", "disc"}
        ``"box"``: ``|w_r| <= nu_T`` and ``|w_t| <= nu_T`` separately (the paper's
        bounds); ``"disc"``: ``w_r^2 + w_t^2 <= nu_T^2`` (the exact set of (7)).

    Returns
    -------
    sympy.Expr
        ``expr`` at ``w = 0`` plus ``nu_T`` times the dual norm of its coefficients.
    """
    if model not in DISTURBANCE_MODELS:
        raise ValueError(f"model {model!r} is not one of {DISTURBANCE_MODELS}")
    nominal = expr.subs({w_r: 0, w_t: 0})
    c_r, c_t = disturbance_coefficients(expr)
    if model == "box":  # a linear function's supremum over a box: |c_r| + |c_t|
        return nominal + nu_T * (sp.Abs(c_r) + sp.Abs(c_t))
    return nominal + nu_T * sp.sqrt(c_r**2 + c_t**2)  # Cauchy-Schwarz on the disc


@cache
def wdot_worst(model: str = "box") -> sp.Expr:
    """Supremum of ``dW/dt`` over the target's admissible velocities.

    Parameters
    ----------
    model : {"box", "disc"}
        ``"box"``: ``|w_r| <= nu_T`` and ``|w_t| <= nu_T`` separately (the paper's
        bounds); ``"disc"``: ``w_r^2 + w_t^2 <= nu_T^2`` (the exact set of (7)).

    Returns
    -------
    sympy.Expr
        A function of ``d, phi, Omega, lambda, d_s, nu_R, nu_T, b``.
    """
    return _worst_any_speed(model).subs(V, velocity_rule())


@cache
def _worst_any_speed(model: str) -> sp.Expr:
    """:func:`wdot_worst` before the velocity rule is substituted for ``V``."""
    return worst_case(wdot_any_speed(), model)


@cache
def k_required(model: str = "box") -> sp.Expr:
    """The gain ``k(d, phi)`` above which the worst-case ``dW/dt`` is negative.

    With ``Omega = k phi`` the worst case is ``A(d, phi) - k phi^2`` (checked), so
    for ``phi != 0`` it is negative iff ``k > A / phi^2``.  At ``phi = 0`` no gain
    matters: the result is ``-oo`` where ``A(d, 0) < 0`` and ``+oo`` otherwise.

    Parameters
    ----------
    model : {"box", "disc"}, optional
        The bound on the target's velocity: ``|w_r|, |w_t| <= nu_T`` or
        ``w_r^2 + w_t^2 <= nu_T^2`` (:data:`DISTURBANCE_MODELS`).

    Returns
    -------
    sympy.Expr
        ``k_req(d, phi)`` [rad/s per rad], piecewise in ``phi``.
    """
    return _threshold(wdot_worst(model))


def _threshold(worst: sp.Expr) -> sp.Expr:
    """``k_required`` for a worst-case derivative ``worst`` (a function of ``Omega``)."""
    worst = sp.expand(worst.subs(Omega, k * phi))
    A = worst.subs(k, 0)
    if sp.expand(worst - (A - k * phi**2)) != 0:
        raise ValueError("worst-case dW/dt is not A - k phi^2")
    at_zero = A.subs(phi, 0)
    # phi**2 != 0 rather than phi != 0: the same for reals, and where phi**2 underflows
    # (|phi| < 1e-154 rad) the numeric callables return the limit instead of 0/0.
    square = phi**2
    return sp.Piecewise((A / square, sp.Ne(square, 0)), (-sp.oo, at_zero < 0), (sp.oo, True))


@dataclass(frozen=True)
class DistanceBand:
    """Where the worst case at ``phi = 0`` is not negative.

    Attributes
    ----------
    half_width : sympy.Expr
        ``|d - d_s| <= half_width`` is the band (``b nu_T / nu_R``).
    inner : sympy.Expr
        ``A(d, 0)`` for ``|d - d_s| = u <= b`` (velocity not saturated).
    outer : sympy.Expr
        ``A(d, 0)`` for ``u >= b`` (saturated): negative when ``nu_R > nu_T``.
    """

    half_width: sp.Expr
    inner: sp.Expr
    outer: sp.Expr


@cache
def distance_band() -> DistanceBand:
    """Solve ``A(d, 0) = 0`` on both sides of the saturation (box model).

    On ``phi = 0`` the lateral terms vanish and the worst case is
    ``lambda |e| nu_T - lambda e nu_R sat(e/b)`` with ``e = d - d_s``.  Writing
    ``e = s u`` with ``s = +-1`` and ``u = |e| >= 0``, the two regions give
    polynomials in ``u``.

    Returns
    -------
    DistanceBand
        Its half width and the worst cases on either side of the saturation.
    """
    u = sp.Symbol("u", positive=True)
    A0 = _worst_any_speed("box").subs({phi: 0, Omega: 0})
    inner, outer = set(), set()
    for s in (1, -1):
        e_subs = {d: d_s + s * u}
        inner.add(sp.expand(A0.subs(V, nu_R * s * u / b).subs(e_subs)))
        outer.add(sp.expand(A0.subs(V, nu_R * s).subs(e_subs)))
    if len(inner) != 1 or len(outer) != 1:
        raise ValueError(f"phi = 0 worst case is not symmetric in d - d_s: {inner}, {outer}")
    (inner_,), (outer_,) = inner, outer
    roots = sp.solve(sp.Eq(inner_, 0), u)
    (half,) = roots
    return DistanceBand(half_width=half, inner=sp.factor(inner_), outer=sp.factor(outer_))


def level_max() -> sp.Expr:
    """The largest safe level: ``{W < c} lies in {d > 0}`` iff ``c <= lambda d_s^2 / 2``.

    ``W`` restricted to ``d = 0`` is ``phi^2/2 + lambda d_s^2/2``, minimal at
    ``phi = 0``.  Capped at ``pi^2/2`` so that the sublevel set stays in
    ``|phi| < pi``, away from the wrap.

    Returns
    -------
    sympy.Expr
        ``c_max = min(pi^2/2, lambda d_s^2/2)``.
    """
    on_collision = lyapunov().subs(d, 0)
    return sp.Min(sp.minimum(on_collision, phi), sp.pi**2 / 2)


def level_min() -> sp.Expr:
    """The least level whose sublevel set contains the band of :func:`distance_band`.

    Returns
    -------
    sympy.Expr
        ``c_min = lambda (b nu_T / nu_R)^2 / 2``.
    """
    return lyapunov().subs({phi: 0, d: d_s + distance_band().half_width})


def obstruction() -> sp.Expr:
    """``A(d, pi) / (d - d_s)`` as ``d -> oo``: why no bounded law makes dW/dt < 0 globally.

    At ``phi = pi`` (target behind) the robot drives away at full speed, and the
    worst case grows like ``lambda (nu_R + nu_T) (d - d_s)``, while ``k phi^2`` with
    ``|Omega| = k pi <= Omega_max`` is bounded.

    Returns
    -------
    sympy.Expr
        The limit (positive: the worst case grows with ``d``).
    """
    saturated = _worst_any_speed("box").subs(V, nu_R)  # d - d_s >= b: V = nu_R
    A = saturated.subs({Omega: 0, phi: sp.pi})
    return sp.limit(A / (d - d_s), d, sp.oo)


@dataclass(frozen=True)
class Statement:
    """The corrected result and the derived quantities it uses (LaTeX and text).

    Attributes
    ----------
    candidate : str
        The Lyapunov candidate ``W = ...`` (LaTeX).
    velocity_rule : str
        The linear velocity rule ``V = ...`` (LaTeX).
    wdot : str
        ``dW/dt`` along the correct dynamics (LaTeX).
    wdot_worst_box, wdot_worst_disc : str
        Its supremum over the box and the disc models of the target's velocity (LaTeX).
    k_required : str
        The gain above which the worst case decreases (LaTeX).
    distance_band : str
        The band in ``d`` where the worst case at ``phi = 0`` is not negative (LaTeX).
    level_min, level_max : str
        The least and largest admissible levels of ``W`` (LaTeX).
    conditions : tuple of str
        The hypotheses of the corrected result (LaTeX).
    conclusion : str
        What the result asserts (text).
    claims : tuple of str
        The conclusion's assertions (LaTeX): invariance of ``{W <= c_out}``, the distance
        kept, the time to enter ``{W <= c_in}``, the ultimate bounds.
    obstruction : str
        Why the result cannot be global (text).
    obstruction_limit : str
        The growth of the worst case at ``phi = pi`` that makes it regional (LaTeX).
    verdict : str
        ``"holds"``.
    note : str
        How it was derived (text).
    """

    candidate: str
    velocity_rule: str
    wdot: str
    wdot_worst_box: str
    wdot_worst_disc: str
    k_required: str
    distance_band: str
    level_min: str
    level_max: str
    conditions: tuple[str, ...]
    conclusion: str
    claims: tuple[str, ...]
    obstruction: str
    obstruction_limit: str
    verdict: str
    note: str

    def as_dict(self) -> dict[str, object]:
        """The JSON form (every field)."""
        return {name: getattr(self, name) for name in self.__dataclass_fields__}


def _readable(expr: sp.Expr) -> sp.Expr:
    """``expr`` collected in the speed ``V`` (shown with ``V`` = the velocity rule)."""
    return sp.collect(sp.expand(expr), [V, Omega])


@cache
def statement() -> Statement:
    """The corrected statement, with every quantity derived above.

    Returns
    -------
    Statement
        The corrected result (cached).
    """
    band = distance_band()
    c_min, c_max = level_min(), level_max()
    growth = obstruction()
    return Statement(
        candidate=f"W = {to_latex(lyapunov())}",
        velocity_rule=f"V = {to_latex(velocity_rule())}"
        + r" \quad \text{(}V\text{ below stands for this rule)}",
        wdot=r"\dot{W} = " + to_latex(_readable(wdot_any_speed())),
        wdot_worst_box=r"\sup_{|w_r|, |w_t| \leq \nu_T} \dot{W} = "
        + to_latex(_readable(_worst_any_speed("box"))),
        wdot_worst_disc=r"\sup_{w_r^2 + w_t^2 \leq \nu_T^2} \dot{W} = "
        + to_latex(_readable(_worst_any_speed("disc"))),
        k_required=r"k_{req}(d, \varphi) = "
        + to_latex(_threshold(_readable(_worst_any_speed("box")))),
        distance_band=r"|d - d_s| \leq " + to_latex(band.half_width),
        level_min=r"c_{min} = " + to_latex(c_min),
        level_max=r"c_{max} = " + to_latex(c_max),
        conditions=(
            r"\nu_R > \nu_T, \; b > 0, \; d_s > 0, \; \lambda > 0",
            r"\Omega = k(d, \varphi)\, \varphi \text{ continuous (Table 1's sign, } \Omega "
            r"\text{ CCW)}",
            r"0 < c_{in} < c_{out}, \; c_{in} > c_{min}, \; c_{out} < c_{max}",
            r"k(d, \varphi) > k_{req}(d, \varphi) \text{ on } \{c_{in} \leq W \leq c_{out}, "
            r"\varphi \neq 0\}",
        ),
        conclusion=(
            "Every solution that starts in {W <= c_out} stays there for all t >= 0 (so "
            "d >= d_s - sqrt(2 c_out/lambda) > 0: no collision and no singularity) and "
            "enters {W <= c_in} within (c_out - c_in)/m, m = min over the annulus of "
            "(-sup dW/dt) > 0, and stays there: |phi| <= sqrt(2 c_in) and |d - d_s| <= "
            "sqrt(2 c_in/lambda), uniformly in the target's motion with |rdot| <= nu_T."
        ),
        claims=(
            r"W(0) \leq c_{out} \Rightarrow W(t) \leq c_{out} \text{ for all } t \geq 0",
            r"d(t) \geq d_s - \sqrt{2 c_{out} / \lambda} > 0",
            r"W(t) \leq c_{in} \text{ for all } t \geq \frac{c_{out} - c_{in}}{m}, \; m = "
            r"\min_{c_{in} \leq W \leq c_{out}} \left(-\sup \dot{W}\right) > 0",
            r"|\varphi| \leq \sqrt{2 c_{in}}, \; |d - d_s| \leq \sqrt{2 c_{in} / \lambda}",
        ),
        obstruction_limit=(
            r"\frac{\sup \dot{W}}{d - d_s} \to "
            + to_latex(growth)
            + r" \text{ as } d \to \infty \text{ at } \varphi = \pi"
        ),
        obstruction=(
            "The decrease cannot hold outside every bounded set with bounded steering: at "
            "phi = pi (target behind) the velocity rule drives away at full speed and "
            f"sup dW/dt / (d - d_s) -> {to_text(growth)} as d -> oo, while k phi^2 = "
            f"|Omega| pi <= {to_text(Omega_max)} pi. Hence the result is regional: the "
            "annulus must stay below c_max."
        ),
        verdict="holds",
        note=(
            "Derived with sympy from the correct dynamics (12), (16) and the velocity rule: "
            "dW/dt is affine in (w_r, w_t) (checked), its supremum over the box is nominal + "
            "nu_T (lambda |d - d_s| + |phi|/d); with Omega = k phi it is A - k phi^2 "
            "(checked), hence k_req = A/phi^2. On phi = 0 the gain drops out and the worst "
            f"case is {to_text(band.inner)} for |d - d_s| = u <= b and {to_text(band.outer)} "
            f"beyond, negative exactly outside the band |d - d_s| <= {to_text(band.half_width)}"
            " (so c_in > c_min makes the phi = 0 part of the annulus decrease). The argument "
            "is the standard one "
            "for ultimate boundedness (e.g. Khalil, Nonlinear Systems, Thm 4.18): the "
            "annulus is compact and dW/dt is continuous and negative on it. Whether the "
            "paper's fuzzy surface meets k > k_req is a numerical question, left to the "
            "analysis (fuzzytrack.proofs.callables exports k_req)."
        ),
    )
