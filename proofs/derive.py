"""First-principles derivations: from the kinematics (4), the target model (7) and
the definitions (11) only.

Nothing here uses a result of the paper.  The inputs are

* the rigid-body kinematics of a differential-drive robot with two wheels rolling
  without slipping (for (1), (2), (4) and (6)), under the convention of docs/design.md:
  theta counter-clockwise (CCW) from the x axis, the left wheel at +90 deg from
  the heading;
* the unicycle model (4): ``xdot = V cos(theta)``, ``ydot = V sin(theta)``,
  ``thetadot = Omega``;
* the target model (7): the target position ``(x_T, y_T)`` moves with velocity
  ``(nu_x, nu_y)``, ``sqrt(nu_x^2 + nu_y^2) <= nu_T``;
* the definitions (11): ``d = |r - X|`` and ``phi = atan2(y_T - y, x_T - x) - theta``
  (modulo 2 pi; a wrap shifts phi by a constant and leaves its derivative alone).

The main results are :func:`cartesian_rates` (the chain rule through ``sqrt`` and
``atan2``) and :func:`polar_rates`, which writes them in ``(d, phi)`` with the
target's contribution isolated::

    ddot   = -V cos(phi) + w_r                    (the correct (12))
    phidot =  V sin(phi) / d - Omega + w_t / d    (the correct (16))

where ``(w_r, w_t)`` is the target velocity in the line-of-sight frame (radial,
and tangential 90 deg CCW from the line of sight); :func:`disturbance_norm`
shows ``w_r^2 + w_t^2 = nu_x^2 + nu_y^2``, hence ``|w_r| <= nu_T`` and
``|w_t / d| <= nu_T / d``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import sympy as sp
from fuzzytrack.proofs.symbols import (
    Delta_x,
    Delta_y,
    Omega,
    Omega_k,
    Omega_L,
    Omega_R,
    T,
    V,
    V_k,
    d,
    ell,
    nu_x,
    nu_y,
    phi,
    psi,
    r_w,
    t,
    theta,
    theta_k,
    w_r,
    w_t,
    x,
    x_k,
    x_T,
    y,
    y_k,
    y_T,
)

__all__ = [
    "CartesianRates",
    "EulerStep",
    "PolarRates",
    "WheelKinematics",
    "bearing",
    "cartesian_rates",
    "disturbance_norm",
    "euler_step",
    "lateral_disturbance_bound",
    "left_side_phi",
    "lie_bracket_determinant",
    "los_components",
    "los_velocity",
    "nonholonomic_constraint",
    "polar_rates",
    "unicycle",
    "wheel_kinematics",
]


@dataclass(frozen=True)
class WheelKinematics:
    """Body velocities of a differential-drive robot from its wheel speeds.

    Attributes
    ----------
    V : sympy.Expr
        Forward speed of the axle midpoint [m/s], the derived (1).
    Omega : sympy.Expr
        Turn rate thetadot [rad/s], CCW positive, the derived (2).
    velocity : sympy.Matrix
        World-frame velocity of the axle midpoint ``(xdot, ydot)`` [m/s].
    lateral : sympy.Expr
        Its component along the robot's left axis (zero: the constraint (6)).
    """

    V: sp.Expr
    Omega: sp.Expr
    velocity: sp.Matrix
    lateral: sp.Expr


@cache
def wheel_kinematics() -> WheelKinematics:
    """Derive (1), (2) and (4) from two wheels rolling without slipping.

    The midpoint ``p`` of the axle moves with velocity ``(u, v)`` and the body
    turns at ``omega = thetadot`` (CCW).  With the forward axis
    ``e_f = (cos theta, sin theta)`` and the left axis ``e_l = (-sin theta, cos theta)``,
    the left wheel's centre is ``p + l/2 e_l`` and the right one's ``p - l/2 e_l``.
    Rolling without slipping makes each centre move along ``e_f`` at ``r_w`` times
    its wheel's angular speed.  That is four linear equations in ``(u, v, omega)``,
    solved here.

    Returns
    -------
    WheelKinematics
    """
    u, v, omega = sp.symbols("u v omega", real=True)
    e_f = sp.Matrix([sp.cos(theta), sp.sin(theta)])
    e_l = sp.Matrix([-sp.sin(theta), sp.cos(theta)])
    p_dot = sp.Matrix([u, v])
    de_l = e_l.diff(theta) * omega  # d/dt e_l = omega * d e_l / d theta
    left = p_dot + ell / 2 * de_l - r_w * Omega_L * e_f
    right = p_dot - ell / 2 * de_l - r_w * Omega_R * e_f
    (sol,) = sp.solve(list(left) + list(right), [u, v, omega], dict=True)
    velocity = sp.Matrix([sp.factor(sol[u]), sp.factor(sol[v])])
    return WheelKinematics(
        V=sp.factor(_pythagoras(velocity.dot(e_f), theta)),
        Omega=sp.factor(sol[omega]),
        velocity=velocity,
        lateral=sp.factor(_pythagoras(velocity.dot(e_l), theta)),
    )


def _pythagoras(expr: sp.Expr, angle: sp.Symbol) -> sp.Expr:
    """``expr`` expanded with ``sin(angle)^2`` replaced by ``1 - cos(angle)^2``."""
    return sp.expand(sp.expand(expr).subs(sp.sin(angle) ** 2, 1 - sp.cos(angle) ** 2))


def unicycle() -> sp.Matrix:
    """The unicycle field (4) ``(xdot, ydot, thetadot)`` in terms of ``(theta, V, Omega)``.

    Returns
    -------
    sympy.Matrix
        The column ``(xdot, ydot, thetadot)``.
    """
    return sp.Matrix([V * sp.cos(theta), V * sp.sin(theta), Omega])


def nonholonomic_constraint() -> sp.Expr:
    """``-sin(theta) xdot + cos(theta) ydot`` along (4), simplified (the derived (6)).

    Returns
    -------
    sympy.Expr
        Zero when (4) satisfies (6).
    """
    xdot_, ydot_, _ = unicycle()
    return sp.simplify(-sp.sin(theta) * xdot_ + sp.cos(theta) * ydot_)


def lie_bracket_determinant() -> sp.Expr:
    """``det[g1, g2, [g1, g2]]`` for the input fields of (5), simplified.

    ``g1 = (cos theta, sin theta, 0)`` (drive) and ``g2 = (0, 0, 1)`` (turn) in the
    coordinates ``(x, y, theta)``.  A non-zero determinant everywhere means the
    distribution they span is not involutive, so by Frobenius' theorem the
    constraint (6) cannot be integrated to a holonomic one.

    Returns
    -------
    sympy.Expr
        The determinant (nonzero: the system is controllable).
    """
    q = sp.Matrix(sp.symbols("q_x q_y", real=True)).col_join(sp.Matrix([theta]))
    g1 = sp.Matrix([sp.cos(theta), sp.sin(theta), 0])
    g2 = sp.Matrix([0, 0, 1])
    bracket = g2.jacobian(q) * g1 - g1.jacobian(q) * g2
    return sp.simplify(sp.Matrix.hstack(g1, g2, bracket).det())


@dataclass(frozen=True)
class CartesianRates:
    """``ddot`` and ``phidot`` in Cartesian relative coordinates.

    Attributes
    ----------
    ddot, phidot : sympy.Expr
        Functions of ``Delta_x = x_T - x``, ``Delta_y = y_T - y`` [m], ``theta``,
        ``V``, ``Omega`` and the target velocity ``(nu_x, nu_y)``.
    """

    ddot: sp.Expr
    phidot: sp.Expr


@cache
def cartesian_rates() -> CartesianRates:
    """Differentiate (11) along (4) and (7): the chain rule through ``sqrt`` and ``atan2``.

    The robot and target coordinates are functions of time; sympy differentiates
    ``d = sqrt((x_T - x)^2 + (y_T - y)^2)`` and ``atan2(y_T - y, x_T - x) - theta``,
    then the rates of (4) and (7) are substituted.

    Returns
    -------
    CartesianRates
    """
    x_, y_, th_, xT_, yT_ = (
        sp.Function(name, real=True)(t) for name in ("x", "y", "theta", "x_T", "y_T")
    )
    dist = sp.sqrt((xT_ - x_) ** 2 + (yT_ - y_) ** 2)
    angle = sp.atan2(yT_ - y_, xT_ - x_) - th_
    rates = {
        x_.diff(t): V * sp.cos(th_),
        y_.diff(t): V * sp.sin(th_),
        th_.diff(t): Omega,
        xT_.diff(t): nu_x,
        yT_.diff(t): nu_y,
    }
    relative = {xT_: x_ + Delta_x, yT_: y_ + Delta_y}

    def to_relative(expr: sp.Expr) -> sp.Expr:
        return sp.together(sp.expand(expr.subs(rates).subs(relative).subs(th_, theta)))

    return CartesianRates(ddot=to_relative(dist.diff(t)), phidot=to_relative(angle.diff(t)))


def polar_substitution() -> dict[sp.Symbol, sp.Expr]:
    """``Delta = d (cos psi, sin psi)`` with ``psi = theta + phi``: the definitions (11).

    ``psi = atan2(Delta_y, Delta_x)`` and ``d = |Delta|`` are the polar coordinates of
    ``Delta``; (11) says ``phi = psi - theta`` modulo 2 pi, and cos and sin do not
    see the modulus.
    """
    return {Delta_x: d * sp.cos(theta + phi), Delta_y: d * sp.sin(theta + phi)}


def los_velocity() -> dict[sp.Symbol, sp.Expr]:
    """The target velocity ``(nu_x, nu_y)`` from its line-of-sight components.

    ``(w_r, w_t)`` are the components along ``(cos psi, sin psi)`` (robot -> target)
    and along ``(-sin psi, cos psi)`` (90 deg CCW from it), with ``psi = theta + phi``.
    The map is a rotation, so it is invertible and keeps the norm.

    Returns
    -------
    dict of sympy.Symbol to sympy.Expr
        ``{nu_x: ..., nu_y: ...}`` [m/s] in ``(w_r, w_t)`` and the bearing ``phi + theta``.
    """
    psi_ = theta + phi
    return {
        nu_x: w_r * sp.cos(psi_) - w_t * sp.sin(psi_),
        nu_y: w_r * sp.sin(psi_) + w_t * sp.cos(psi_),
    }


def los_components() -> tuple[sp.Expr, sp.Expr]:
    """``(w_r, w_t)`` from ``(nu_x, nu_y)`` and the bearing ``psi``: the inverse rotation.

    Returns
    -------
    w_r, w_t : sympy.Expr
        The radial and tangential components [m/s].
    """
    return (
        nu_x * sp.cos(psi) + nu_y * sp.sin(psi),
        -nu_x * sp.sin(psi) + nu_y * sp.cos(psi),
    )


@cache
def disturbance_norm() -> sp.Expr:
    """``w_r^2 + w_t^2 - (nu_x^2 + nu_y^2)`` with ``(w_r, w_t)`` from :func:`los_components`.

    It simplifies to zero: the target's line-of-sight components have the norm of
    its velocity, so (7) bounds each by ``nu_T``.

    Returns
    -------
    sympy.Expr
        Zero when simplified (the rotation keeps the norm).
    """
    wr_, wt_ = los_components()
    return _pythagoras(wr_**2 + wt_**2 - (nu_x**2 + nu_y**2), psi)


@dataclass(frozen=True)
class PolarRates:
    """``ddot`` and ``phidot`` in ``(d, phi)``, the target's part isolated.

    Attributes
    ----------
    ddot, phidot : sympy.Expr
        The full rates, functions of ``d, phi, V, Omega, w_r, w_t``.
    robot_ddot, robot_phidot : sympy.Expr
        The parts that remain for a motionless target (``w_r = w_t = 0``).
    target_ddot, target_phidot : sympy.Expr
        The target's contributions (the disturbances of (12) and (16)).
    """

    ddot: sp.Expr
    phidot: sp.Expr
    robot_ddot: sp.Expr
    robot_phidot: sp.Expr
    target_ddot: sp.Expr
    target_phidot: sp.Expr


@cache
def polar_rates() -> PolarRates:
    """Write :func:`cartesian_rates` in ``(d, phi)`` and split off the target's part.

    Substitutes :func:`polar_substitution` and :func:`los_velocity` and simplifies
    with Fu's trigonometric algorithm.  ``theta`` drops out (checked: a
    ``ValueError`` is raised otherwise), so the error dynamics are autonomous in
    ``(d, phi)`` apart from the target's velocity.

    Returns
    -------
    PolarRates
    """
    rates = cartesian_rates()
    subs = polar_substitution() | los_velocity()

    def polar(expr: sp.Expr) -> sp.Expr:
        out = sp.expand(sp.fu(expr.subs(subs)))
        if theta in out.free_symbols:
            raise ValueError(f"theta did not drop out of {out}")
        return out

    ddot_, phidot_ = polar(rates.ddot), polar(rates.phidot)
    still = {w_r: 0, w_t: 0}
    return PolarRates(
        ddot=ddot_,
        phidot=phidot_,
        robot_ddot=ddot_.subs(still),
        robot_phidot=phidot_.subs(still),
        target_ddot=sp.expand(ddot_ - ddot_.subs(still)),
        target_phidot=sp.expand(phidot_ - phidot_.subs(still)),
    )


def lateral_disturbance_bound() -> sp.Expr:
    """``max |target_phidot|`` over ``|w_t| <= nu_T`` divided by ``nu_T``: ``1/d``.

    The target's contribution to ``phidot`` is linear in ``w_t`` alone; its
    coefficient is returned, so ``|Omega_T| <= nu_T |coefficient|``.

    Returns
    -------
    sympy.Expr
        ``1/d`` [1/m].
    """
    target = polar_rates().target_phidot
    if sp.diff(target, w_t, 2) != 0 or sp.diff(target, w_r) != 0:
        raise ValueError(f"target term {target} is not linear in w_t alone")
    return sp.Abs(sp.diff(target, w_t))


def left_side_phi() -> sp.Expr:
    """``phi`` of (11) for a target straight to the robot's left.

    Robot at the origin heading along x (theta = 0); in a CCW frame its left is the
    +y direction, so the target is at (0, 1).  The result (pi/2 > 0) fixes the
    sign convention: ``phi > 0`` means the target is on the left.

    Returns
    -------
    sympy.Expr
        ``phi`` [rad] (``pi/2`` in a CCW frame).
    """
    return bearing().subs({x: 0, y: 0, x_T: 0, y_T: 1}) - 0


@dataclass(frozen=True)
class EulerStep:
    """One sampling period of (4) with inputs held constant (zero-order hold).

    Attributes
    ----------
    exact : sympy.Matrix
        The exact state after one period ``T`` [m, m, rad].
    first_order : sympy.Matrix
        Its Taylor polynomial of degree 1 in ``T`` (the derived (20)).
    remainder : sympy.Matrix
        The ``T^2`` coefficients of the exact step (the local error of (20)).
    """

    exact: sp.Matrix
    first_order: sp.Matrix
    remainder: sp.Matrix


@cache
def euler_step() -> EulerStep:
    """Integrate (4) over one period with ``V_k, Omega_k`` held, and expand in ``T``.

    Returns
    -------
    EulerStep
    """
    s = sp.Symbol("s", positive=True)
    heading = theta_k + Omega_k * s
    exact = sp.Matrix(
        [
            x_k + sp.integrate(V_k * sp.cos(heading), (s, 0, T), conds="none"),
            y_k + sp.integrate(V_k * sp.sin(heading), (s, 0, T), conds="none"),
            theta_k + Omega_k * T,
        ]
    )
    series = [sp.series(row, T, 0, 3).removeO() for row in exact]
    first = sp.Matrix(
        [sp.expand(row).coeff(T, 0) + sp.expand(row).coeff(T, 1) * T for row in series]
    )
    remainder = sp.Matrix([sp.simplify(sp.expand(row).coeff(T, 2)) for row in series])
    return EulerStep(exact=exact, first_order=first, remainder=remainder)


def bearing() -> sp.Expr:
    """The absolute bearing from the robot to the target, ``atan2(y_T - y, x_T - x)``.

    This is ``psi`` of (11) (``phi = psi - theta``), written in the robot and target
    coordinates.

    Returns
    -------
    sympy.Expr
        ``psi`` [rad] in the robot's and the target's positions.
    """
    return sp.atan2(y_T - y, x_T - x)
