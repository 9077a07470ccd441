"""Closed-loop simulation of a batch of robots tracking one target.

Every run of a batch shares the target and the controller and has its own
start (and noise stream); all runs advance together as arrays, one
vectorised controller call per sampling period, so a Monte Carlo of 1,000
starts is one call of :func:`simulate`.  One period ``k`` of the loop (Figure 3):

1. true ``(d, phi)`` from the states and the target position, (11);
2. the measured ``(d, phi)``: the true ones, or corrupted by the
   :class:`~fuzzytrack.analysis.simulation.sensing.NoiseModel` (scenario 3);
3. the commands ``(V, Omega) = controller.command(d_meas, phi_meas)``; a
   non-finite command (Omega is NaN where no fuzzy rule fires) stops the
   simulation with a :class:`SimulationError` naming the time and the state;
4. the plant step, (20) or RK4 (:mod:`fuzzytrack.analysis.simulation.plant`).

The wheel speeds (1)-(2) of the applied commands, and whether the wheel limit
was active, do not feed back into the loop: they are computed for all periods
at once after it.

Conditions of the paper that fail do not stop a run but are warned about
(:class:`TrackingConditionWarning`) and recorded in
:attr:`Trajectories.warnings`: ``nu_T >= nu_R`` (Theorem 1 needs
``nu_R > nu_T``; :func:`fuzzytrack.analysis.speeds.speed_warning`) and a target faster
than ``nu_T``.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
from fuzzytrack.analysis.simulation.plant import as_states, stepper
from fuzzytrack.analysis.simulation.sensing import NoiseModel, Seed, relative_measurement
from fuzzytrack.analysis.simulation.targets import Target, observed_max_speed
from fuzzytrack.analysis.speeds import speed_warning
from fuzzytrack.controller.errors import ConfigError, FuzzyTrackError, InputError
from fuzzytrack.controller.tracking import TrackingParams, wheel_speeds
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

#: How many times a simulation reports its progress, at most (evenly over its periods).
PROGRESS_REPORTS = 100


class Controller(Protocol):
    """What the simulator needs of a controller (the fuzzy one and the baselines)."""

    @property
    def params(self) -> TrackingParams: ...

    def command(self, d: ArrayLike, phi: ArrayLike) -> tuple[Array, Array]: ...


class SimulationError(FuzzyTrackError):
    """A controller returned a non-finite command; nothing of it entered the trajectory.

    Attributes
    ----------
    time : float
        Time of the failing sample [s].
    step : int
        Its index ``k``.
    run : int
        The first failing run of the batch.
    state : ndarray, shape (3,)
        That run's ``[x, y, theta]``.
    d, phi : float
        The measured inputs the controller was given [m, rad].

    Parameters
    ----------
    time : float
        Time of the failing sample [s].
    step : int
        Its index ``k``.
    run : int
        The first failing run of the batch.
    state : ndarray, shape (3,)
        That run's ``[x, y, theta]`` [m, m, rad].
    d, phi : float
        The measured inputs the controller was given [m, rad].
    n_bad : int
        How many runs of the batch got a non-finite command.
    where : str
        The inputs and the time, in words (for a report's section).
    """

    def __init__(
        self, time: float, step: int, run: int, state: Array, d: float, phi: float, n_bad: int
    ):
        self.time, self.step, self.run = time, step, run
        self.state, self.d, self.phi = state, d, phi
        x, y, theta = state
        super().__init__(
            f"the controller returned a non-finite command (NaN: no fuzzy rule fired?) at "
            f"t = {time:.4g} s (step {step}) in run {run} of the batch ({n_bad} run(s) affected): "
            f"state x = {x:.6g} m, y = {y:.6g} m, theta = {theta:.6g} rad; "
            f"inputs d = {d:.6g} m, phi = {phi:.6g} rad ({math.degrees(phi):.4g} deg)"
        )
        self.n_bad = n_bad
        self.where = (
            f"d = {d:.4g} m, phi = {math.degrees(phi):.4g} deg ({phi:.4g} rad), at t = "
            f"{time:.4g} s of run {run}"
        )

    def __reduce__(self):
        """Pickle with every argument (the error crosses from a worker process)."""
        args = (self.time, self.step, self.run, self.state, self.d, self.phi, self.n_bad)
        return (type(self), args)


#: What a simulation does when nu_T >= nu_R (:mod:`fuzzytrack.analysis.speeds`).
FASTER_TARGET = "simulating anyway: the runs show whether the controller still tracks"


class TrackingConditionWarning(UserWarning):
    """A condition of the paper's Theorem 1 or of (7) does not hold for this run."""


@dataclass(frozen=True)
class Trajectories:
    """The recorded closed loop of ``N`` runs over ``K`` sampling periods.

    Samples ``k = 0..K`` are at ``t[k] = k T``; the command of period ``k`` is
    applied on ``[t[k], t[k+1])``.

    Attributes
    ----------
    t : ndarray, shape (K+1,)
        Sample times [s].
    state : ndarray, shape (K+1, N, 3)
        Robot states ``[x, y, theta]`` [m, m, rad] (theta not wrapped).
    target : ndarray, shape (K+1, 2)
        Target position [m].
    target_velocity : ndarray, shape (K+1, 2)
        Target velocity [m/s].
    d, phi : ndarray, shape (K+1, N)
        True distance [m] and line-of-sight angle [rad] (11).
    d_measured, phi_measured : ndarray, shape (K, N)
        The inputs the controller was given at each period.
    V, Omega : ndarray, shape (K, N)
        Commands applied [m/s, rad/s].
    omega_L, omega_R : ndarray, shape (K, N)
        Wheel speeds (1)-(2) [rad/s].
    saturated : ndarray of bool, shape (K, N)
        Where the wheel-speed limit was active.
    params : TrackingParams
        The parameters used (T, d_s, nu_R, ...).
    method : str
        The integrator, ``"euler"`` (20) or ``"rk4"``.
    warnings : tuple of str
        The failed conditions (see the module docstring).
    """

    t: Array
    state: Array
    target: Array
    target_velocity: Array
    d: Array
    phi: Array
    d_measured: Array
    phi_measured: Array
    V: Array
    Omega: Array
    omega_L: Array
    omega_R: Array
    saturated: NDArray[np.bool_]
    params: TrackingParams
    method: str
    warnings: tuple[str, ...] = field(default=())

    @property
    def n_runs(self) -> int:
        return self.state.shape[1]

    @property
    def n_steps(self) -> int:
        return self.V.shape[0]

    def runs(self, index: ArrayLike) -> Trajectories:
        """The sub-batch of the runs ``index`` (an int, a slice or indices)."""
        sel = np.atleast_1d(np.arange(self.n_runs)[index])
        per_run = (
            "state",
            "d",
            "phi",
            "d_measured",
            "phi_measured",
            "V",
            "Omega",
            "omega_L",
            "omega_R",
            "saturated",
        )
        changes = {name: getattr(self, name)[:, sel] for name in per_run}
        return Trajectories(**{**self.__dict__, **changes})


def check_params(params: TrackingParams) -> None:
    """Refuse parameters the simulation cannot run with.

    Raises
    ------
    ConfigError
        If ``T``, ``nu_R``, ``r_w`` or ``l`` is not a finite positive number,
        ``d_s`` or ``nu_T`` is negative, or ``wheel_speed_max`` is not positive.
    """
    for name in ("T", "nu_R", "r_w", "l"):
        value = getattr(params, name)
        if not (math.isfinite(value) and value > 0.0):
            raise ConfigError(f"{name} = {value} must be a finite number > 0")
    for name in ("d_s", "nu_T"):
        value = getattr(params, name)
        if not (math.isfinite(value) and value >= 0.0):
            raise ConfigError(f"{name} = {value} must be a finite number >= 0")
    if not params.wheel_speed_max > 0.0:
        raise ConfigError(f"wheel_speed_max = {params.wheel_speed_max} must be > 0 (inf = none)")


def tracking_conditions(params: TrackingParams, target_speed: float) -> list[str]:
    """The paper's conditions that fail, as messages (empty when all hold).

    Parameters
    ----------
    params : TrackingParams
    target_speed : float
        The largest target speed on the simulated time grid [m/s].
    """
    failed = []
    faster = speed_warning(params.nu_R, params.nu_T, FASTER_TARGET)
    if faster:
        failed.append(faster)
    if target_speed > params.nu_T * (1.0 + 1e-9):
        failed.append(
            f"the target reaches {target_speed:.6g} m/s, above its bound nu_T = {params.nu_T} m/s"
        )
    return failed


def horizon(duration: float, T: float) -> int:
    """Number of sampling periods covering ``duration`` [s] (rounded up, at least 1).

    Raises
    ------
    ConfigError
        If ``duration`` is not a finite number > 0.
    """
    if not (math.isfinite(duration) and duration > 0.0):
        raise ConfigError(f"duration = {duration} must be a finite number of seconds > 0")
    return max(1, math.ceil(duration / T - 1e-9))


def simulate(
    controller: Controller,
    target: Target,
    starts: ArrayLike,
    duration: float,
    *,
    noise: NoiseModel | None = None,
    seed: Seed = 0,
    method: str = "euler",
    progress: Callable[[float, str], None] | None = None,
) -> Trajectories:
    """Simulate the closed loop for a batch of starts.

    Parameters
    ----------
    controller : Controller
        Anything with ``params`` and ``command(d, phi) -> (V, Omega)``: a
        :class:`fuzzytrack.controller.tracking.TrackingController` or a baseline.  Its
        ``params`` give ``T``, ``d_s``, ``nu_R``, ``nu_T``, ``r_w``, ``l``.
    target : Target
        The target motion (:mod:`fuzzytrack.analysis.simulation.targets`).
    starts : array_like, shape (N, 3) or (3,)
        Initial ``[x, y, theta]`` [m, m, rad] of each run.
    duration : float
        Simulated time [s]; ``ceil(duration / T)`` periods.
    noise : NoiseModel, optional
        Measurement noise on ``(d, phi)``; default none.
    seed : int, SeedSequence, Generator or sequence of int
        Noise seed (:func:`fuzzytrack.analysis.simulation.sensing.run_generators`); unused without
        noise.
    method : {"euler", "rk4"}
        Plant integrator: the paper's (20), or RK4 over each period.
    progress : callable, optional
        ``progress(fraction, message)``, called at most :data:`PROGRESS_REPORTS` times,
        evenly over the periods (the last at ``fraction`` 1); None (or False): quiet.

    Returns
    -------
    Trajectories

    Raises
    ------
    ConfigError
        Bad parameters, duration or integrator.
    InputError
        A start that is not finite or lies exactly on the target (``d = 0``:
        ``phi`` of (11) is undefined).
    SimulationError
        The controller returned NaN or infinity (reported with time and state).
    """
    params = controller.params
    check_params(params)
    step = stepper(method)
    x = as_states(starts, "starts")
    n_runs, T = x.shape[0], params.T
    n_steps = horizon(duration, T)
    t = np.arange(n_steps + 1) * T
    target_xy = target.position(t)
    d0, _ = relative_measurement(x, target_xy[0])
    if (d0 == 0.0).any():
        run = int(np.flatnonzero(d0 == 0.0)[0])
        raise InputError(
            f"start {run} {x[run].tolist()} is exactly on the target (d = 0): the line-of-sight "
            "angle phi of (11) is undefined there; start the robot at d > 0"
        )
    failed = tracking_conditions(params, observed_max_speed(target, t))
    for message in failed:
        warnings.warn(message, TrackingConditionWarning, stacklevel=2)
    noisy = noise is not None and not noise.is_zero
    unit = noise.unit_noise(n_steps, n_runs, seed) if noisy else None

    state = np.empty((n_steps + 1, n_runs, 3))
    d, phi = np.empty((n_steps + 1, n_runs)), np.empty((n_steps + 1, n_runs))
    # Without noise the controller is given the rows of the true (d, phi) themselves.
    d_meas, phi_meas = (
        (np.empty((n_steps, n_runs)), np.empty((n_steps, n_runs))) if noisy else (d, phi)
    )
    # commands[k] holds (V, Omega) of period k, so that one isfinite call checks both.
    commands = np.empty((n_steps, 2, n_runs))
    state[0] = x
    every = max(1, n_steps // PROGRESS_REPORTS)
    for k in range(n_steps):
        d[k], phi[k] = relative_measurement(x, target_xy[k])
        if noisy:
            d_meas[k], phi_meas[k] = noise.corrupt(d[k], phi[k], unit[k])
        command = commands[k]
        command[0], command[1] = controller.command(d_meas[k], phi_meas[k])
        finite = np.isfinite(command)
        if np.count_nonzero(finite) < finite.size:  # (cheaper than finite.all() on small batches)
            bad = ~finite.all(axis=0)
            run = int(np.flatnonzero(bad)[0])
            raise SimulationError(
                float(t[k]), k, run, x[run].copy(), float(d_meas[k, run]),
                float(phi_meas[k, run]), int(bad.sum()),
            )  # fmt: skip
        x = step(x, command[0], command[1], T, out=state[k + 1])
        if progress and ((k + 1) % every == 0 or k + 1 == n_steps):
            progress((k + 1) / n_steps, f"period {k + 1}/{n_steps} of {n_runs} runs")
    d[n_steps], phi[n_steps] = relative_measurement(x, target_xy[n_steps])
    if not noisy:
        d_meas, phi_meas = d[:-1].copy(), phi[:-1].copy()
    V, Omega = commands[:, 0].copy(), commands[:, 1].copy()
    # The wheel speeds do not feed back: computed once for the whole record.
    omega_L, omega_R = wheel_speeds(V, Omega, params.r_w, params.l)
    limit = params.wheel_speed_max * (1.0 - 1e-12)
    return Trajectories(
        t=t,
        state=state,
        target=target_xy,
        target_velocity=target.velocity(t),
        d=d,
        phi=phi,
        d_measured=d_meas,
        phi_measured=phi_meas,
        V=V,
        Omega=Omega,
        omega_L=omega_L,
        omega_R=omega_R,
        saturated=np.maximum(np.abs(omega_L), np.abs(omega_R)) >= limit,
        params=params,
        method=method,
        warnings=tuple(failed),
    )
