"""Opt-in fast path: the fuzzy surface Omega_F(d, phi) sampled once, then interpolated.

The exact Mamdani engine costs tens of microseconds per input row; a Monte
Carlo of 1,000 robots over 1,200 periods calls it 1.2 million times.
:class:`SampledSurface` evaluates the exact engine once on a fine grid of
``(d, phi)`` and answers every later query by bilinear interpolation, with the
velocity rule and the wheel saturation of
:class:`fuzzytrack.controller.tracking.TrackingController` unchanged.

The surface of a Mamdani system built from ``trimf``/``trapmf`` terms is
piecewise smooth, with kinks on the knots of the input membership functions
and where two firing strengths cross (min inference).  The default grid
(0.1 m over the distance universe, 1 deg over ``[-pi, pi]``) contains the
knots of the default configuration; the crossings are not grid lines, so the
maximum error is O(h) and the RMS error O(h^2).  :func:`interpolation_error` measures it
against the exact engine; for the default configuration and grid it is
0.011 rad/s at most (1 % of the largest ``|Omega_F|``), 4.5e-4 rad/s RMS.
Distances beyond the universe are clipped, as the engine clips them; angles
are wrapped into ``(-pi, pi]`` first (the surface jumps at ``phi = pi``).  A
grid cell where no rule fires is NaN, so the interpolant is NaN near it and
the simulator reports it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from fuzzytrack.analysis.simulation.sensing import wrap_angle
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import (
    TrackingController,
    TrackingParams,
    apply_wheel_limit,
    broadcast_pair,
)
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

#: Rows per exact-engine call while sampling (the engine is fastest on moderate batches).
BUILD_CHUNK = 2048


@dataclass(frozen=True)
class SampledSurface:
    """A tracking controller whose fuzzy ``Omega_F`` is a bilinear lookup table.

    Build it with :meth:`build`; it has the simulator's controller interface
    (``params``, ``command``) and also ``omega`` and ``velocity``.

    Attributes
    ----------
    exact : TrackingController
        The controller that was sampled.
    d_grid : ndarray, shape (M,)
        Distance nodes [m], uniform.
    phi_grid : ndarray, shape (P,)
        Angle nodes [rad], uniform over ``[-pi, pi]``.
    table : ndarray, shape (M, P)
        ``Omega_F`` at the nodes [rad/s] (before saturation).
    """

    exact: TrackingController
    d_grid: Array
    phi_grid: Array
    table: Array

    @classmethod
    def build(
        cls, controller: TrackingController, d_step: float = 0.1, phi_step_deg: float = 1.0
    ) -> SampledSurface:
        """Sample ``controller.omega`` on a uniform grid.

        Parameters
        ----------
        controller : TrackingController
        d_step : float
            Distance spacing [m] over the fuzzy distance universe.
        phi_step_deg : float
            Angle spacing [deg] over ``[-180, 180]``.

        Raises
        ------
        ConfigError
            If a step is not positive.
        """
        if not (d_step > 0 and phi_step_deg > 0):
            raise ConfigError(
                f"lookup steps must be > 0, got d_step = {d_step}, phi_step_deg = {phi_step_deg}"
            )
        d_lo, d_hi = controller.distance_range
        n_d = int(np.ceil((d_hi - d_lo) / d_step)) + 1
        n_phi = int(np.ceil(360.0 / phi_step_deg)) + 1
        d_grid = np.linspace(d_lo, d_hi, n_d)
        phi_grid = np.linspace(-np.pi, np.pi, n_phi)
        d, phi = (g.ravel() for g in np.meshgrid(d_grid, phi_grid, indexing="ij"))
        table = np.concatenate(
            [
                controller.omega(d[i : i + BUILD_CHUNK], phi[i : i + BUILD_CHUNK])
                for i in range(0, d.size, BUILD_CHUNK)
            ]
        )
        return cls(controller, d_grid, phi_grid, table.reshape(n_d, n_phi))

    @property
    def params(self) -> TrackingParams:
        return self.exact.params

    @cached_property
    def corners(self) -> Array:
        """The table at the four corners of every grid cell, shape ``(M-1, P-1, 4)``.

        ``corners[i, j]`` is ``table[i, j], table[i, j+1], table[i+1, j], table[i+1, j+1]``,
        so that a query gathers its cell's values at once.
        """
        t = self.table
        return np.stack([t[:-1, :-1], t[:-1, 1:], t[1:, :-1], t[1:, 1:]], axis=-1)

    def omega(self, d: ArrayLike, phi: ArrayLike) -> Array:
        """Bilinear interpolation of ``Omega_F`` [rad/s]; ``d`` [m], ``phi`` [rad], one shape."""
        d, phi = broadcast_pair(d, phi)
        gd, gp = self.d_grid, self.phi_grid
        d_lo, phi_lo = float(gd[0]), float(gp[0])  # (Python floats: cheaper operands)
        u = (d.clip(d_lo, float(gd[-1])) - d_lo) / float(gd[1] - gd[0])
        v = (wrap_angle(phi) - phi_lo) / float(gp[1] - gp[0])
        i = np.minimum(u.astype(np.intp), len(gd) - 2)
        j = np.minimum(v.astype(np.intp), len(gp) - 2)
        fu, fv = u - i, v - j
        cell = self.corners[i, j]
        t00, t01, t10, t11 = cell[..., 0], cell[..., 1], cell[..., 2], cell[..., 3]
        gv = 1.0 - fv
        return (1.0 - fu) * (gv * t00 + fv * t01) + fu * (gv * t10 + fv * t11)

    def velocity(self, d: ArrayLike, phi: ArrayLike) -> Array:
        """The exact controller's velocity rule [m/s]."""
        return self.exact.velocity(d, phi)

    @cached_property
    def below_wheel_limit(self) -> bool:
        """Whether no command of this controller can reach the wheel-speed limit.

        ``|V| <= nu_R`` by the velocity rule, and :meth:`omega` is a weighted sum
        of its cell's four table values whose weights have absolute values summing
        to 1 (up to the rounding of the cell coordinates, accounted for below),
        so ``|Omega_F| <= max |table|``.  The faster wheel then turns at most at
        ``(nu_R + max |table| l / 2) / r_w``
        (:func:`~fuzzytrack.controller.tracking.peak_wheel_speed`);
        when that is below the limit, with a margin for rounding, the limit is
        never active and :meth:`command` skips its check.
        """
        p = self.params
        gd, gp = self.d_grid, self.phi_grid
        d_step, phi_step = float(gd[1] - gd[0]), float(gp[1] - gp[0])
        if not (d_step > 0.0 and phi_step > 0.0 and p.r_w > 0.0 and gp[0] <= -np.pi):
            return False  # not a surface that build() makes: no bound
        # The largest cell coordinates omega() can compute (wrap_angle is at most pi).
        u_max = (float(gd[-1]) - float(gd[0])) / d_step
        v_max = (np.pi - float(gp[0])) / phi_step
        # At the far end of an axis the position within the last cell may exceed 1
        # by a rounding error; the weights' absolute values then sum to 1 + 2 * excess.
        excess_u = max(u_max - (len(gd) - 1), 0.0)
        excess_v = max(v_max - (len(gp) - 1), 0.0)
        # NaN cells give NaN commands, which never saturate.
        table_max = float(np.abs(self.table[~np.isnan(self.table)]).max(initial=0.0))
        omega_max = (1 + 2 * excess_u) * (1 + 2 * excess_v) * table_max
        peak = (abs(p.nu_R) + omega_max * abs(p.l) / 2.0) / p.r_w
        return peak * (1.0 + 1e-9) < p.wheel_speed_max

    def command(self, d: ArrayLike, phi: ArrayLike) -> tuple[Array, Array]:
        """Commands ``(V, Omega)`` [m/s, rad/s] after wheel-speed saturation."""
        V, Omega = self.velocity(d, phi), self.omega(d, phi)
        if self.below_wheel_limit:
            return V, Omega
        return apply_wheel_limit(V, Omega, self.params)


def interpolation_error(surface: SampledSurface, n: int = 20_000, seed: int = 0) -> dict:
    """Error of the lookup against the exact engine at ``n`` random inputs.

    The points are uniform over the distance universe and ``[-pi, pi]``.

    Returns
    -------
    dict
        ``max_abs`` and ``rms`` [rad/s], and ``max_rel``: ``max_abs`` over the
        largest ``|Omega_F|`` of the table.
    """
    rng = np.random.default_rng(seed)
    d = rng.uniform(surface.d_grid[0], surface.d_grid[-1], n)
    phi = rng.uniform(-np.pi, np.pi, n)
    err = surface.omega(d, phi) - surface.exact.omega(d, phi)
    scale = float(np.nanmax(np.abs(surface.table)))
    max_abs = float(np.max(np.abs(err)))
    return {"max_abs": max_abs, "rms": float(np.sqrt(np.mean(err**2))), "max_rel": max_abs / scale}
