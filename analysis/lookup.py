"""Opt-in fast path: the fuzzy surface Omega_F(d, phi) sampled once, then interpolated.

The exact Mamdani engine costs tens of microseconds per input row; a Monte
Carlo of 1,000 robots over 1,200 periods calls it 1.2 million times.
:class:`SampledSurface` evaluates the exact engine once on a fine grid of
``(d, phi)`` and answers every later query by bilinear interpolation, with the
velocity rule and the wheel saturation of
:class:`controller.tracking.TrackingController` unchanged.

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

import numpy as np
from numpy.typing import ArrayLike, NDArray

from analysis.sensing import wrap_angle
from controller.errors import ConfigError
from controller.tracking import TrackingController, TrackingParams, saturate_wheels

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
        universe = controller.fis.inputs[0]
        n_d = int(np.ceil((universe.hi - universe.lo) / d_step)) + 1
        n_phi = int(np.ceil(360.0 / phi_step_deg)) + 1
        d_grid = np.linspace(universe.lo, universe.hi, n_d)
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

    def omega(self, d: ArrayLike, phi: ArrayLike) -> Array:
        """Bilinear interpolation of ``Omega_F`` [rad/s]; ``d`` [m], ``phi`` [rad], one shape."""
        d, phi = np.broadcast_arrays(np.asarray(d, float), np.asarray(phi, float))
        gd, gp = self.d_grid, self.phi_grid
        u = (np.clip(d, gd[0], gd[-1]) - gd[0]) / (gd[1] - gd[0])
        v = (wrap_angle(phi) - gp[0]) / (gp[1] - gp[0])
        i = np.minimum(u.astype(np.intp), len(gd) - 2)
        j = np.minimum(v.astype(np.intp), len(gp) - 2)
        fu, fv = u - i, v - j
        tab = self.table
        return (1.0 - fu) * ((1.0 - fv) * tab[i, j] + fv * tab[i, j + 1]) + fu * (
            (1.0 - fv) * tab[i + 1, j] + fv * tab[i + 1, j + 1]
        )

    def velocity(self, d: ArrayLike, phi: ArrayLike) -> Array:
        """The exact controller's velocity rule [m/s]."""
        return self.exact.velocity(d, phi)

    def command(self, d: ArrayLike, phi: ArrayLike) -> tuple[Array, Array]:
        """Commands ``(V, Omega)`` [m/s, rad/s] after wheel-speed saturation."""
        p = self.params
        V, Omega, _ = saturate_wheels(
            self.velocity(d, phi), self.omega(d, phi), p.r_w, p.l, p.wheel_speed_max
        )
        return V, Omega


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
