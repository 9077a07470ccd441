"""What the controller sees: distance and line-of-sight angle (11), optionally noisy.

:func:`relative_measurement` computes the true ``(d, phi)`` of (11) from the
robot states and the target position, with ``phi`` wrapped into ``(-pi, pi]``
(docs/design.md: ``phi > 0`` means the target is on the robot's left).

:class:`NoiseModel` is the paper's scenario 3: "distance-dependent additive
noise" whose amplitude is a fraction of the true value (up to about 50 %),

    d_meas   = max(d + f_d * d * u_d, 0),
    phi_meas = wrap(phi + f_phi * |phi| * u_phi),

with ``u`` uniform on ``[-1, 1]`` (amplitude = bound, the default) or standard
normal (amplitude = standard deviation).  The paper does not give the
distribution; both are offered.

Seeding: every run of a batch draws from its own stream, so a run's noise does
not depend on the batch it is in.  ``seed`` is an ``int``, a
:class:`numpy.random.SeedSequence` or a :class:`numpy.random.Generator`
(spawned into one child stream per run), or a sequence with one seed per run.
The same seed gives bit-identical noise.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from fuzzytrack.controller.errors import ConfigError
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

#: Distributions of the unit noise ``u``.
DISTRIBUTIONS = ("uniform", "gaussian")

Seed = int | np.random.SeedSequence | np.random.Generator | Sequence[int] | None


def wrap_angle(angle: ArrayLike) -> Array:
    """Wrap angles [rad] into ``(-pi, pi]`` (``-pi`` maps to ``pi``)."""
    return np.pi - np.mod(np.pi - np.asarray(angle, dtype=float), 2.0 * np.pi)


def relative_measurement(state: Array, target_xy: ArrayLike) -> tuple[Array, Array]:
    """True distance and line-of-sight angle (11).

    Parameters
    ----------
    state : ndarray, shape (N, 3)
        Robot states ``[x, y, theta]`` [m, m, rad].
    target_xy : array_like, shape (2,) or (N, 2)
        Target position [m].

    Returns
    -------
    d : ndarray, shape (N,)
        ``|r - X|`` [m].
    phi : ndarray, shape (N,)
        ``wrap(atan2(yT - y, xT - x) - theta)`` [rad] in ``(-pi, pi]``.  At
        ``d = 0`` it is ``wrap(-theta)`` (numpy's ``atan2(0, 0) = 0``): the
        angle is undefined there, which is why a start on the target is refused
        by the simulator.
    """
    target = np.asarray(target_xy, dtype=float)
    dx = target[..., 0] - state[:, 0]
    dy = target[..., 1] - state[:, 1]
    return np.hypot(dx, dy), wrap_angle(np.arctan2(dy, dx) - state[:, 2])


def run_generators(seed: Seed, n_runs: int) -> list[np.random.Generator]:
    """One independent random stream per run, reproducible from ``seed``.

    Parameters
    ----------
    seed : int, SeedSequence, Generator, sequence of int, or None
        An int or SeedSequence gives run ``i`` the ``i``-th child of that seed
        sequence (independent of ``n_runs``, and the same on every call); a
        Generator is spawned (advancing it); a sequence gives run ``i`` the
        seed ``seed[i]``.  ``None`` draws fresh entropy (not reproducible).
    n_runs : int

    Raises
    ------
    ConfigError
        If a per-run sequence does not have ``n_runs`` entries.
    """
    if isinstance(seed, np.random.Generator):
        return seed.spawn(n_runs)
    if isinstance(seed, Sequence) and not isinstance(seed, str):
        if len(seed) != n_runs:
            raise ConfigError(f"seed: {len(seed)} per-run seeds given for {n_runs} runs")
        return [np.random.default_rng(s) for s in seed]
    root = seed if isinstance(seed, np.random.SeedSequence) else np.random.SeedSequence(seed)
    # The children root.spawn() would make, built without advancing root's counter,
    # so the same root gives the same streams on every call.
    return [
        np.random.default_rng(
            np.random.SeedSequence(
                root.entropy, spawn_key=(*root.spawn_key, i), pool_size=root.pool_size
            )
        )
        for i in range(n_runs)
    ]


@dataclass(frozen=True)
class NoiseModel:
    """Distance-dependent additive measurement noise of scenario 3.

    Parameters
    ----------
    fraction_d : float
        Noise amplitude on ``d`` as a fraction of the true ``d`` (0.5 = 50 %).
    fraction_phi : float
        Noise amplitude on ``phi`` as a fraction of the true ``|phi|``.
    distribution : {"uniform", "gaussian"}
        Law of the unit noise ``u``.
    """

    fraction_d: float = 0.0
    fraction_phi: float = 0.0
    distribution: str = "uniform"

    def __post_init__(self) -> None:
        for name in ("fraction_d", "fraction_phi"):
            value = float(getattr(self, name))
            if not (np.isfinite(value) and value >= 0.0):
                raise ConfigError(f"noise {name} = {value} must be a finite number >= 0")
        if self.distribution not in DISTRIBUTIONS:
            raise ConfigError(
                f"noise distribution {self.distribution!r} is unknown "
                f"(choose one of {', '.join(DISTRIBUTIONS)})"
            )

    @classmethod
    def relative(cls, fraction: float, distribution: str = "uniform") -> NoiseModel:
        """The same fraction on both inputs (the CLI's ``--noise FRACTION``)."""
        return cls(fraction, fraction, distribution)

    @property
    def is_zero(self) -> bool:
        return self.fraction_d == 0.0 and self.fraction_phi == 0.0

    def unit_noise(self, n_steps: int, n_runs: int, seed: Seed) -> Array:
        """Draw the unit noise ``u`` for a whole batch, ``(n_steps, n_runs, 2)``.

        Column 0 is for ``d``, column 1 for ``phi``.  Run ``i`` uses only its own
        stream (:func:`run_generators`), drawn in one call of ``(n_steps, 2)``.
        """
        draw = {
            "uniform": lambda g: g.uniform(-1.0, 1.0, (n_steps, 2)),
            "gaussian": lambda g: g.standard_normal((n_steps, 2)),
        }[self.distribution]
        gens = run_generators(seed, n_runs)
        if not gens:
            return np.zeros((n_steps, 0, 2))
        return np.stack([draw(g) for g in gens], axis=1)

    def corrupt(self, d: Array, phi: Array, unit: Array) -> tuple[Array, Array]:
        """Measured ``(d, phi)`` from the true ones and unit noise ``unit`` (``(N, 2)``)."""
        d_meas = np.maximum(d + self.fraction_d * d * unit[:, 0], 0.0)
        phi_meas = wrap_angle(phi + self.fraction_phi * np.abs(phi) * unit[:, 1])
        return d_meas, phi_meas
