"""An independent numerical oracle for the proofs tests, and tests of the oracle itself.

Nothing here imports :mod:`proofs`.  Robot trajectories of the unicycle (4) are
integrated with scipy (DOP853, tolerances 1e-12) for given ``V(t)``, ``Omega(t)``
(or a feedback law of ``(d, phi)``) while a target moves on an analytic path; ``d``
and ``phi`` are then computed from their definitions (11) and differentiated by a
five-point central difference.  The other test modules compare the derived and
the printed derivatives with these numbers, so a wrong derivation cannot pass.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.integrate import solve_ivp

H = 1e-3  #: finite-difference step [s]
TOL = 1e-6  #: agreement required between derived and finite-difference rates


@dataclass(frozen=True)
class Target:
    """An analytic target path: position and velocity as functions of time [m, m/s]."""

    position: Callable[[float], np.ndarray]
    velocity: Callable[[float], np.ndarray]


def circling_target(center=(4.0, 3.0), radius=2.0, rate=0.2, drift=(0.1, -0.05)) -> Target:
    """A target on a drifting circle; speed radius*rate + |drift| (0.4 + 0.11 m/s here)."""
    c, dv = np.asarray(center, float), np.asarray(drift, float)

    def position(t: float) -> np.ndarray:
        return c + dv * t + radius * np.array([np.cos(rate * t), np.sin(rate * t)])

    def velocity(t: float) -> np.ndarray:
        return dv + radius * rate * np.array([-np.sin(rate * t), np.cos(rate * t)])

    return Target(position, velocity)


def straight_target(start=(-3.0, 2.0), velocity=(0.45, 0.1)) -> Target:
    """A target in straight-line motion."""
    p0, v = np.asarray(start, float), np.asarray(velocity, float)
    return Target(lambda t: p0 + v * t, lambda t: v.copy())


def still_target(at=(5.0, 0.0)) -> Target:
    """A motionless target."""
    p = np.asarray(at, float)
    return Target(lambda t: p.copy(), lambda t: np.zeros(2))


def los(state: np.ndarray, target: np.ndarray) -> tuple[float, float, float]:
    """``(d, phi, psi)`` by (11): distance, LOS angle (wrapped), absolute bearing."""
    dx, dy = target[0] - state[0], target[1] - state[1]
    psi = np.arctan2(dy, dx)
    phi = (psi - state[2] + np.pi) % (2 * np.pi) - np.pi
    return float(np.hypot(dx, dy)), float(phi), float(psi)


def fd5(values: np.ndarray, h: float = H) -> float:
    """Five-point central difference of samples at ``t - 2h, ..., t + 2h``."""
    f = np.asarray(values, float)
    return float((f[0] - 8 * f[1] + 8 * f[3] - f[4]) / (12 * h))


def unwrap_around(values: np.ndarray) -> np.ndarray:
    """Angles shifted by multiples of 2 pi to be continuous around the middle sample."""
    mid = values[len(values) // 2]
    return values - 2 * np.pi * np.round((values - mid) / (2 * np.pi))


@dataclass(frozen=True)
class Trajectory:
    """A dense solution of (4) and its target.

    ``law(t, state, target_position) -> (V, Omega)`` gives the inputs.
    """

    sol: object
    target: Target
    law: Callable[[float, np.ndarray, np.ndarray], tuple[float, float]]

    def state(self, t: float) -> np.ndarray:
        return np.asarray(self.sol.sol(t), float)

    def sample(self, t: float) -> dict[str, float]:
        """Everything at time ``t``: state, inputs, LOS quantities and their rates."""
        ts = t + H * np.arange(-2, 3)
        states = [self.state(s) for s in ts]
        targets = [self.target.position(s) for s in ts]
        d_, phi_, psi_ = np.array([los(s, p) for s, p in zip(states, targets, strict=True)]).T
        state = states[2]
        V, Omega = self.law(t, state, targets[2])
        v = self.target.velocity(t)
        return {
            "t": t,
            "x": state[0],
            "y": state[1],
            "theta": state[2],
            "x_T": targets[2][0],
            "y_T": targets[2][1],
            "V": V,
            "Omega": Omega,
            "v_x": v[0],
            "v_y": v[1],
            "d": d_[2],
            "phi": phi_[2],
            "psi": psi_[2],
            # target velocity in the LOS frame, computed here from scratch
            "w_r": v[0] * np.cos(psi_[2]) + v[1] * np.sin(psi_[2]),
            "w_t": -v[0] * np.sin(psi_[2]) + v[1] * np.cos(psi_[2]),
            "d_dot": fd5(d_),
            "phi_dot": fd5(unwrap_around(phi_)),
            "x_dot": fd5([s[0] for s in states]),
            "y_dot": fd5([s[1] for s in states]),
        }


def simulate(
    law: Callable[[float, np.ndarray, np.ndarray], tuple[float, float]],
    target: Target,
    x0: tuple[float, float, float],
    t_end: float,
    events: Callable | None = None,
) -> Trajectory:
    """Integrate (4) under ``law`` from ``x0`` over ``[0, t_end]``."""

    def rhs(t: float, q: np.ndarray) -> list[float]:
        V, Omega = law(t, q, target.position(t))
        return [V * np.cos(q[2]), V * np.sin(q[2]), Omega]

    sol = solve_ivp(
        rhs,
        (0.0, t_end),
        np.asarray(x0, float),
        method="DOP853",
        rtol=1e-12,
        atol=1e-12,
        dense_output=True,
        events=events,
    )
    assert sol.success, sol.message
    return Trajectory(sol, target, law)


def open_loop(
    V: Callable[[float], float], Omega: Callable[[float], float]
) -> Callable[[float, np.ndarray, np.ndarray], tuple[float, float]]:
    """A law that ignores the state: ``(V(t), Omega(t))``."""
    return lambda t, q, p: (V(t), Omega(t))


def scenarios() -> dict[str, Trajectory]:
    """Three open-loop trajectories with moving targets, varied speed and turning."""
    return {
        "weave": simulate(
            open_loop(
                lambda t: 0.6 + 0.3 * np.sin(1.3 * t), lambda t: 0.4 * np.cos(0.7 * t) - 0.1
            ),
            circling_target(),
            (0.0, 0.0, 0.3),
            12.0,
        ),
        "reverse": simulate(
            open_loop(lambda t: -0.5 + 0.2 * np.cos(t), lambda t: 0.3 + 0.2 * np.sin(0.4 * t)),
            straight_target(),
            (1.0, -1.0, 2.0),
            12.0,
        ),
        "pass": simulate(
            open_loop(lambda t: 0.9, lambda t: -0.25 + 0.05 * t),
            straight_target(start=(6.0, 1.0), velocity=(-0.3, -0.2)),
            (-2.0, 0.5, -0.4),
            12.0,
        ),
    }


def samples(trajectories: dict[str, Trajectory], n: int = 25) -> list[dict[str, float]]:
    """``n`` samples from each trajectory, away from the ends."""
    times = np.linspace(0.5, 11.0, n)
    return [traj.sample(t) for traj in trajectories.values() for t in times]


@pytest.fixture(scope="module")
def sampled() -> list[dict[str, float]]:
    return samples(scenarios())


def two_wheel_robot(omega_L, omega_R, r_w_, l_, t_end):
    """Integrate the two wheel centres: each moves at r_w * omega along the common heading.

    The heading is perpendicular to the axle, pointing forward: the axle vector from
    the right wheel to the left wheel, turned by -90 deg.  The left wheel starts at
    +l/2 along y with the robot heading along x (a CCW frame, left = +90 deg).
    Returns ``pose(t) -> (midpoint, heading)``.
    """

    def rhs(t, q):
        left, right = q[:2], q[2:]
        axle = (left - right) / np.linalg.norm(left - right)
        forward = np.array([axle[1], -axle[0]])
        return np.concatenate([r_w_ * omega_L(t) * forward, r_w_ * omega_R(t) * forward])

    q0 = np.array([0.0, l_ / 2, 0.0, -l_ / 2])  # heading +x, left wheel at +y (CCW frame)
    sol = solve_ivp(
        rhs, (0, t_end), q0, method="DOP853", rtol=1e-12, atol=1e-12, dense_output=True
    )

    def pose(t):
        q = sol.sol(t)
        left, right = q[:2], q[2:]
        axle = left - right
        return (left + right) / 2, np.arctan2(-axle[0], axle[1])

    return pose


def body_rates(pose, t: float) -> tuple[float, float, float]:
    """Forward speed, lateral speed and heading rate of ``pose`` at ``t``, by differences."""
    ps = [pose(t + j * H) for j in (-2, -1, 0, 1, 2)]
    mids = np.array([p[0] for p in ps])
    heads = np.unwrap([p[1] for p in ps])
    velocity = (mids[0] - 8 * mids[1] + 8 * mids[3] - mids[4]) / (12 * H)
    rate = fd5(heads)
    th = heads[2]
    forward = float(velocity @ [np.cos(th), np.sin(th)])
    lateral = float(velocity @ [-np.sin(th), np.cos(th)])
    return forward, lateral, rate


# --- tests of the oracle itself ------------------------------------------------------------


def test_fd5_is_accurate_on_a_known_function():
    t = 0.7
    values = np.sin(2.0 * (t + H * np.arange(-2, 3)))
    assert abs(fd5(values) - 2.0 * np.cos(2.0 * t)) < 1e-10


def test_integration_matches_the_exact_arc():
    # constant V, Omega: x = x0 + V/Omega (sin(th0 + Omega t) - sin th0), etc.
    V, Om, th0 = 0.8, 0.5, 0.3
    traj = simulate(open_loop(lambda t: V, lambda t: Om), still_target(), (1.0, 2.0, th0), 6.0)
    for t in (1.0, 3.0, 5.5):
        exact = [
            1.0 + V / Om * (np.sin(th0 + Om * t) - np.sin(th0)),
            2.0 - V / Om * (np.cos(th0 + Om * t) - np.cos(th0)),
            th0 + Om * t,
        ]
        assert np.allclose(traj.state(t), exact, atol=1e-9)


def test_rates_of_an_analytic_configuration():
    # robot on the x axis at speed V, target still at (0, 1): d = sqrt(1 + (V t)^2),
    # phi = atan2(1, -V t): rates V^2 t / d and V / d^2
    V = 0.7
    traj = simulate(open_loop(lambda t: V, lambda t: 0.0), still_target((0.0, 1.0)), (0, 0, 0), 3)
    t = 1.2
    s = traj.sample(t)
    r2 = 1 + (V * t) ** 2
    assert abs(s["d_dot"] - V**2 * t / np.sqrt(r2)) < 1e-8
    assert abs(s["phi_dot"] - V / r2) < 1e-8


def test_phi_is_wrapped_and_unwrapped_rates_are_smooth(sampled):
    assert all(-np.pi < s["phi"] <= np.pi for s in sampled)
    assert all(np.isfinite(s["phi_dot"]) and abs(s["phi_dot"]) < 10 for s in sampled)


def test_los_components_keep_the_speed(sampled):
    for s in sampled:
        assert abs(s["w_r"] ** 2 + s["w_t"] ** 2 - (s["v_x"] ** 2 + s["v_y"] ** 2)) < 1e-12
