"""Local and sampled-time analysis of the closed loop with python-control.

Continuous time
---------------
The closed loop in the error coordinates of (17)-(18), with the dynamics of
:mod:`fuzzytrack.proofs.callables` (the corrected (12) and (16)):

    ``d-dot   = d_dot(d, phi, V, w_r)          = -V cos(phi) + w_r``
    ``phi-dot = phi_dot(d, phi, V, Omega, w_t) =  V sin(phi)/d - Omega + w_t/d``

with the controller's actual commands ``(V, Omega) = controller.command(d, phi)``
(the velocity rule or its fuzzy speed output, and Omega_F, after wheel saturation).  It is a
``control.NonlinearIOSystem`` with states ``(d, phi)`` [m, rad] and inputs the
target's disturbance terms ``(w_r, w_t)`` [m/s] (its velocity along and across
the line of sight; the paper's ``nuhat_T = w_r`` and ``Omega_T = w_t / d``).

For a stationary target (``w = 0``) the rest point has ``V = 0`` and
``Omega_F = 0`` (:func:`equilibrium`).  With the velocity rule ``V = 0`` means
``d = d_s``; with a fuzzy speed output it is the zero ``d*`` of ``V(., 0)`` nearest
to ``d_s``, wherever the rule base puts it.  For a mirror-symmetric rule base
``phi* = 0``.  A bicycle turns at ``Omega = V tan(gamma) / L``, which vanishes with
``V``: it cannot turn standing still, so every ``phi`` is at rest with ``V = 0``
(the rest points form a line, not a point) and the linearisation has a pole at 0 in
``phi`` (reported, with the reason, as inconclusive).  :func:`linearise` uses
``control.linearize`` (forward differences) twice, with positive and with
negative steps: the fuzzy surface is piecewise smooth, so the one-sided
Jacobians are reported and compared.  Degenerate cases are reported, not hidden:
a zero slope of Omega_F in phi (a z-only rule region, as far/rf -> z gives for
d >= 3.5 m in the default) gives a pole at 0 and an inconclusive linearisation.

Sampled time
------------
The paper simulates the Euler map (20) of the Cartesian kinematics at period
``T``.  For a stationary target the relative state ``(d, phi)`` is a sufficient
state, and one period is :func:`discrete_step`: robot at the origin heading
along x, target at ``d (cos phi, sin phi)``, one step of
:func:`fuzzytrack.analysis.simulation.plant.euler_step`, then (11) by
:func:`fuzzytrack.analysis.simulation.sensing.relative_measurement`.  At a rest point ``V = 0``,
and
differentiating that map gives exactly ``J(T) = I + T A`` (the robot does not
translate to first order).  So the eigenvalues are ``1 + T lambda_i`` and the
loop is stable iff ``T < T* = min_i (-2 Re lambda_i / |lambda_i|^2)``;
:func:`sampled_analysis` computes ``J(T)`` with ``control.linearize`` of the
discrete-time ``NonlinearIOSystem``, checks it against ``I + T A``, and confirms
``T*`` by the spectral radius just below and above it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import control
import numpy as np
from fuzzytrack.analysis.simulation.plant import euler_step
from fuzzytrack.analysis.simulation.sensing import relative_measurement, wrap_angle
from fuzzytrack.analysis.surface.sampling import evaluate_omega
from fuzzytrack.controller.errors import InputError
from fuzzytrack.controller.tracking import TrackingController
from fuzzytrack.proofs import callables as pc
from numpy.typing import NDArray
from scipy.optimize import brentq

Array = NDArray[np.float64]

#: Finite-difference step of the linearisations (state units: m and rad).
LINEARISE_STEP = 1e-7
#: One-sided Jacobians differing by more than this (relative) are "not differentiable".
ONE_SIDED_TOLERANCE = 1e-5
#: ``|Re lambda|`` below this [1/s] counts as a zero pole (marginal, inconclusive).
ZERO_POLE = 1e-6


def _commands(controller: TrackingController, d: Array, phi: Array) -> tuple[Array, Array]:
    """``(V, Omega)`` the robot applies at ``(d, phi)`` (``phi`` wrapped into (-pi, pi])."""
    return controller.command(np.atleast_1d(d), wrap_angle(np.atleast_1d(phi)))


def closed_loop(controller: TrackingController) -> control.NonlinearIOSystem:
    """The continuous closed loop as a ``control.NonlinearIOSystem``.

    States ``d`` [m] (> 0), ``phi`` [rad]; inputs ``w_r``, ``w_t`` [m/s] (target
    velocity along and across the line of sight); outputs the states.
    """

    def update(t: float, x: Array, u: Array, params: dict) -> Array:
        d, phi = np.atleast_1d(x[0]), np.atleast_1d(x[1])
        V, Omega = _commands(controller, d, phi)
        return np.array(
            [
                pc.d_dot(d, phi, V, u[0])[0],
                pc.phi_dot(d, phi, V, Omega, u[1])[0],
            ]
        )

    return control.NonlinearIOSystem(
        update,
        None,
        inputs=("w_r", "w_t"),
        states=("d", "phi"),
        outputs=("d", "phi"),
        name="fuzzy_tracking_loop",
    )


def discrete_step(
    controller: TrackingController, d: Array, phi: Array, T: float, w: Array | None = None
) -> tuple[Array, Array]:
    """One period of the Euler loop (20) in relative coordinates, batched.

    Parameters
    ----------
    controller : TrackingController
    d, phi : ndarray, shape (N,)
        Distance [m] and line-of-sight angle [rad] at step k.
    T : float
        Sampling period [s].
    w : ndarray, shape (2,) or (N, 2), optional
        Target velocity ``(w_r, w_t)`` [m/s] held over the period (default still).

    Returns
    -------
    d, phi : ndarray, shape (N,)
        At step k + 1 (``phi`` wrapped into (-pi, pi]).
    """
    d, phi = np.atleast_1d(np.asarray(d, float)), np.atleast_1d(np.asarray(phi, float))
    V, Omega = _commands(controller, d, phi)
    target = np.stack([d * np.cos(phi), d * np.sin(phi)], axis=1)
    if w is not None:
        w = np.broadcast_to(np.asarray(w, float), target.shape)
        e_r = np.stack([np.cos(phi), np.sin(phi)], axis=1)
        e_t = np.stack([-np.sin(phi), np.cos(phi)], axis=1)
        target = target + T * (w[:, :1] * e_r + w[:, 1:] * e_t)
    state = euler_step(np.zeros((d.size, 3)), V, Omega, T)
    return relative_measurement(state, target)


def discrete_loop(controller: TrackingController, T: float) -> control.NonlinearIOSystem:
    """The Euler loop (20) at period ``T`` as a discrete-time ``NonlinearIOSystem``."""
    if not (T > 0 and math.isfinite(T)):
        raise InputError(f"sampling period T must be positive and finite, got {T}")

    def update(t: float, x: Array, u: Array, params: dict) -> Array:
        d1, phi1 = discrete_step(controller, x[:1], x[1:2], T, np.asarray(u, float)[None, :])
        return np.array([d1[0], phi1[0]])

    return control.NonlinearIOSystem(
        update,
        None,
        inputs=("w_r", "w_t"),
        states=("d", "phi"),
        outputs=("d", "phi"),
        dt=T,
        name="fuzzy_tracking_loop_euler",
    )


@dataclass(frozen=True)
class Equilibrium:
    """The rest point for a stationary target.

    Attributes
    ----------
    d, phi : float
        [m], [rad].
    note : str
        How it was found (and whether it is isolated).
    """

    d: float
    phi: float
    note: str


def _nearest_zero(f, grid: Array, values: Array, fired: Array, centre: float) -> float | None:
    """The zero of ``f`` nearest to ``centre`` from its samples on ``grid``, or None."""
    ok = fired[:-1] & fired[1:]
    sign_change = np.flatnonzero(ok & (np.sign(values[:-1]) * np.sign(values[1:]) <= 0))
    if sign_change.size == 0:
        return None
    i = sign_change[np.argmin(np.abs(0.5 * (grid[sign_change] + grid[sign_change + 1]) - centre))]
    lo, hi = grid[i], grid[i + 1]
    return float(lo if values[i] == 0 else (hi if values[i + 1] == 0 else brentq(f, lo, hi)))


def rest_distance(controller: TrackingController, n_scan: int = 721) -> tuple[float, str]:
    """The distance ``d*`` [m] where ``V(d*, 0) = 0``, and how it was found.

    Parameters
    ----------
    controller : TrackingController
    n_scan : int
        Samples of ``V(., 0)`` over the distance input's range (fuzzy speed output).

    Returns
    -------
    d_star : float
        ``d_s`` for the velocity rule; for a fuzzy speed output the zero of
        ``V(., 0)`` nearest to ``d_s`` (scan, then Brent's method).
    note : str
        Empty for the velocity rule.

    Raises
    ------
    InputError
        If the fuzzy speed ``V(., 0)`` has no zero over the distance range: the robot
        never stops, so there is no rest point for a stationary target.
    """
    d_s = controller.params.d_s
    if controller.uses_speed_rule:
        return d_s, ""
    lo, hi = controller.distance_range
    grid = np.linspace(max(lo, 0.0), hi, n_scan)[1:]

    def speed(d: float) -> float:
        return float(controller.values(np.array([d]), np.array([0.0])).velocity[0])

    values = controller.values(grid, np.zeros(grid.size))
    root = _nearest_zero(speed, grid, values.velocity, np.isfinite(values.velocity), d_s)
    if root is None:
        raise InputError(
            "the fuzzy speed output V(d, 0) has no zero over the distance range: the robot "
            "never stops, so the loop has no rest point for a stationary target"
        )
    return root, (
        f"fuzzy speed output: V(d*, 0) = 0 at d* = {root:.6g} m (the zero nearest to "
        f"d_s = {d_s:g} m)"
    )


def steady_offset(controller: TrackingController, n_scan: int = 721) -> float | None:
    """The steady distance error [m] behind a target receding at ``nu_T``: ``V(d, 0) = nu_T``.

    A target moving straight away at ``nu_T`` is followed at the distance where the
    robot's speed matches it.  For the velocity rule that is ``d - d_s = b nu_T / nu_R``
    (the closed form, below saturation); for a fuzzy speed output the zero of
    ``V(., 0) - nu_T`` nearest to ``d_s`` over the distance range.

    Parameters
    ----------
    controller : TrackingController
    n_scan : int
        Samples of ``V(., 0)`` (fuzzy speed output).

    Returns
    -------
    float or None
        ``d - d_s`` [m]; None when the fuzzy speed never reaches ``nu_T``.
    """
    p = controller.params
    if controller.uses_speed_rule:
        return p.b * p.nu_T / p.nu_R
    lo, hi = controller.distance_range
    grid = np.linspace(max(lo, 0.0), hi, n_scan)[1:]

    def excess(d: float) -> float:
        return float(controller.velocity(np.array([d]), np.array([0.0]))[0]) - p.nu_T

    values = controller.velocity(grid, np.zeros(grid.size)) - p.nu_T
    root = _nearest_zero(excess, grid, values, np.isfinite(values), p.d_s)
    return None if root is None else root - p.d_s


def equilibrium(controller: TrackingController, n_scan: int = 721) -> Equilibrium:
    """The rest point ``(d*, phi*)``: ``V = 0`` (at ``d* = d_s`` for the rule), ``Omega_F = 0``.

    ``d*`` from :func:`rest_distance`.  ``phi* = 0`` when ``Omega_F(d*, 0) = 0`` (a
    mirror-symmetric rule base, or a bicycle, whose ``Omega`` vanishes with ``V``);
    otherwise the zero of ``Omega_F(d*, .)`` nearest to 0 (scan of ``n_scan`` points,
    then Brent's method), where a fuzzy speed must vanish too.

    Parameters
    ----------
    controller : TrackingController
    n_scan : int
        Samples of the scans.

    Returns
    -------
    Equilibrium

    Raises
    ------
    InputError
        If ``Omega_F(d*, .)`` has no zero in ``[-pi, pi]``, or a fuzzy ``V`` does not
        vanish there: there is no rest point.
    """
    d_s, found = rest_distance(controller, n_scan)
    prefix = f"{found}; " if found else ""
    if controller.plant == "bicycle":
        return Equilibrium(
            d_s,
            0.0,
            f"{prefix}phi* = 0 taken: a bicycle's Omega = V tan(gamma)/L vanishes with V, so "
            "every phi is at rest at d* (it cannot turn standing still)",
        )

    def omega(phi: float) -> float:
        w, fired, _ = evaluate_omega(controller, np.array([d_s]), np.array([phi]))
        return float(w[0]) if fired[0] else math.nan

    if omega(0.0) == 0.0:
        return Equilibrium(d_s, 0.0, f"{prefix}phi* = 0: Omega_F(d_s, 0) = 0")
    grid = np.linspace(-math.pi, math.pi, n_scan)
    values, fired, _ = evaluate_omega(controller, np.full(n_scan, d_s), grid)
    if not fired.any():
        raise InputError(
            f"no rule fires at d = d_s = {d_s:g} m: Omega_F is undefined there, so the loop "
            "has no rest point for a stationary target"
        )
    sign_change = np.flatnonzero(np.sign(values[:-1]) * np.sign(values[1:]) <= 0)
    if sign_change.size == 0:
        raise InputError(
            f"Omega_F(d_s = {d_s:g} m, phi) has no zero in [-pi, pi]: the loop has no rest "
            "point for a stationary target"
        )
    i = sign_change[np.argmin(np.abs(grid[sign_change]))]
    lo, hi = grid[i], grid[i + 1]
    root = lo if values[i] == 0 else (hi if values[i + 1] == 0 else brentq(omega, lo, hi))
    if not controller.uses_speed_rule:
        V = float(controller.velocity(np.array([d_s]), np.array([root]))[0])
        if not abs(V) <= 1e-9 * max(controller.speed_limit, 1.0):
            raise InputError(
                f"the fuzzy speed output is V = {V:.3g} m/s at (d*, phi*) = ({d_s:.6g} m, "
                f"{root:.6g} rad), where Omega_F = 0: the loop has no rest point there"
            )
    return Equilibrium(
        d_s, float(root), f"{prefix}Omega_F(d_s, 0) != 0; nearest zero of Omega_F(d_s, .) at phi*"
    )


@dataclass(frozen=True)
class Linearisation:
    """One-sided linearisations of the continuous loop at the rest point.

    Attributes
    ----------
    equilibrium : Equilibrium
    A, B : ndarray, (2, 2)
        Jacobians with positive steps (``d``, ``phi`` increasing).
    A_left, B_left : ndarray, (2, 2)
        With negative steps.
    poles, poles_left : ndarray of complex, (2,)
    wn, zeta : ndarray, (2,)
        Natural frequencies [rad/s] and damping ratios of ``poles`` (``control.damp``).
    differentiable : bool
        The two one-sided Jacobians agree (relative ``ONE_SIDED_TOLERANCE``).
    verdict : str
        ``"asymptotically stable"``, ``"unstable"`` or ``"inconclusive"``.
    notes : tuple of str
    """

    equilibrium: Equilibrium
    A: Array
    B: Array
    A_left: Array
    B_left: Array
    poles: NDArray[np.complex128]
    poles_left: NDArray[np.complex128]
    wn: Array
    zeta: Array
    differentiable: bool
    verdict: str
    notes: tuple[str, ...]


def _verdict(poles: NDArray[np.complex128]) -> str:
    re = poles.real.max()
    if re < -ZERO_POLE:
        return "asymptotically stable"
    if re > ZERO_POLE:
        return "unstable"
    return "inconclusive"


def linearise(controller: TrackingController) -> Linearisation:
    """Linearise :func:`closed_loop` at :func:`equilibrium` with python-control."""
    eq = equilibrium(controller)
    sys = closed_loop(controller)
    x0, u0 = [eq.d, eq.phi], [0.0, 0.0]
    right = control.linearize(sys, x0, u0, eps=LINEARISE_STEP)
    left = control.linearize(sys, x0, u0, eps=-LINEARISE_STEP)
    A, B, A_l, B_l = (np.asarray(m, float) for m in (right.A, right.B, left.A, left.B))
    scale = max(np.abs(A).max(), np.abs(A_l).max(), 1.0)
    differentiable = bool(np.abs(A - A_l).max() <= ONE_SIDED_TOLERANCE * scale)
    poles, poles_l = np.linalg.eigvals(A), np.linalg.eigvals(A_l)
    with np.errstate(invalid="ignore", divide="ignore"):  # zeta is NaN for a pole at 0
        wn, zeta, _ = control.damp(right, doprint=False)
    verdicts = {_verdict(poles), _verdict(poles_l)}
    notes = [eq.note]
    if controller.plant == "bicycle":
        notes.append(
            "bicycle: Omega = V tan(gamma)/L and V = 0 at the rest point, so phi has no "
            "restoring term to first order (a pole at 0 in phi): the robot cannot turn "
            "standing still"
        )
    if not differentiable:
        notes.append(
            "Omega_F is not differentiable at the rest point: the one-sided Jacobians "
            "differ; both are reported, the verdict is the worse of the two"
        )
    if "inconclusive" in verdicts:
        notes.append(
            "a pole at 0: Omega_F has zero slope in phi (or V in d) there, so the "
            "linearisation does not decide stability"
        )
    for bad in ("unstable", "inconclusive", "asymptotically stable"):
        if bad in verdicts:
            verdict = bad
            break
    return Linearisation(
        equilibrium=eq,
        A=A,
        B=B,
        A_left=A_l,
        B_left=B_l,
        poles=poles,
        poles_left=poles_l,
        wn=np.asarray(wn, float),
        zeta=np.asarray(zeta, float),
        differentiable=differentiable,
        verdict=verdict,
        notes=tuple(notes),
    )


def largest_stable_period(A: Array) -> float | None:
    """``T* = min_i (-2 Re lambda_i / |lambda_i|^2)`` for ``J = I + T A``; None if none.

    ``|1 + T lambda| < 1`` iff ``0 < T < -2 Re lambda / |lambda|^2``, so the Euler loop's
    linearisation is stable exactly for ``T < T*`` when ``A`` is Hurwitz; if an
    eigenvalue has ``Re lambda >= -ZERO_POLE`` no period makes it stable.
    """
    lam = np.linalg.eigvals(A)
    if lam.real.max() >= -ZERO_POLE:
        return None
    return float(np.min(-2.0 * lam.real / np.abs(lam) ** 2))


def _spectral_radius(controller: TrackingController, eq: Equilibrium, T: float, eps: float):
    lin = control.linearize(discrete_loop(controller, T), [eq.d, eq.phi], [0.0, 0.0], eps=eps)
    J = np.asarray(lin.A, float)
    return J, float(np.abs(np.linalg.eigvals(J)).max())


@dataclass(frozen=True)
class SampledAnalysis:
    """The Euler loop (20) at the configured period and its largest stable period.

    Attributes
    ----------
    T : float
        Configured sampling period [s].
    J : ndarray, (2, 2)
        Jacobian of the one-period map at the rest point (positive steps).
    eigenvalues : ndarray of complex, (2,)
    spectral_radius : float
    deviation_from_euler : float
        ``max |J - (I + T A)|``: the check of ``J = I + T A``.
    T_max : float or None
        Largest stable period [s] (the smaller of the two one-sided values), or None.
    rho_below, rho_above : float or None
        Spectral radius of ``J`` at ``0.99 T_max`` and ``1.01 T_max`` (confirmation).
    notes : tuple of str
    """

    T: float
    J: Array
    eigenvalues: NDArray[np.complex128]
    spectral_radius: float
    deviation_from_euler: float
    T_max: float | None
    rho_below: float | None
    rho_above: float | None
    notes: tuple[str, ...]


def sampled_analysis(controller: TrackingController, lin: Linearisation) -> SampledAnalysis:
    """Eigenvalues of the Euler loop at ``params.T`` and its largest stable period."""
    T = controller.params.T
    eq = lin.equilibrium
    J, rho = _spectral_radius(controller, eq, T, LINEARISE_STEP)
    deviation = float(np.abs(J - (np.eye(2) + T * lin.A)).max())
    candidates = [largest_stable_period(A) for A in (lin.A, lin.A_left)]
    notes: list[str] = []
    if any(c is None for c in candidates):
        T_max = None
        notes.append(
            "no sampling period makes the linearised Euler loop asymptotically stable: a "
            "continuous pole has Re >= 0 (see the continuous-time verdict)"
        )
        below = above = None
    else:
        T_max = min(candidates)
        _, below = _spectral_radius(controller, eq, 0.99 * T_max, LINEARISE_STEP)
        _, above = _spectral_radius(controller, eq, 1.01 * T_max, LINEARISE_STEP)
        notes.append(
            f"J(T) = I + T A at the rest point (V = 0 there; checked at T = {T:g} s: "
            f"deviation {deviation:.1e}); stable iff T < T_max"
        )
    return SampledAnalysis(
        T=T,
        J=J,
        eigenvalues=np.linalg.eigvals(J),
        spectral_radius=rho,
        deviation_from_euler=deviation,
        T_max=T_max,
        rho_below=below,
        rho_above=above,
        notes=tuple(notes),
    )


def _complex_list(z: NDArray[np.complex128]) -> list[list[float]]:
    return [[float(v.real), float(v.imag)] for v in np.sort_complex(z)]


def local_document(lin: Linearisation, sampled: SampledAnalysis) -> dict[str, Any]:
    """JSON-ready summary (complex numbers as ``[re, im]``)."""
    return {
        "equilibrium": {"d": lin.equilibrium.d, "phi": lin.equilibrium.phi},
        "states": ["d [m]", "phi [rad]"],
        "inputs": ["w_r [m/s]", "w_t [m/s]"],
        "A": lin.A.tolist(),
        "B": lin.B.tolist(),
        "A_left": lin.A_left.tolist(),
        "poles": _complex_list(lin.poles),
        "poles_left": _complex_list(lin.poles_left),
        "natural_frequency": lin.wn.tolist(),
        "damping": lin.zeta.tolist(),
        "differentiable": lin.differentiable,
        "verdict": lin.verdict,
        "T": sampled.T,
        "discrete_eigenvalues": _complex_list(sampled.eigenvalues),
        "discrete_spectral_radius": sampled.spectral_radius,
        "jacobian_deviation_from_I_plus_TA": sampled.deviation_from_euler,
        "largest_stable_T": sampled.T_max,
        "spectral_radius_at_0.99_T_max": sampled.rho_below,
        "spectral_radius_at_1.01_T_max": sampled.rho_above,
        "notes": [*lin.notes, *sampled.notes],
    }
