"""A differentiable surrogate of the fuzzy law for optimisation, with its measured error.

The optimised tier (:mod:`fuzzytrack.analysis.regions.worst_case`) needs ``Omega_F(d, phi)`` as a
smooth CasADi expression.  The surrogate interpolates the gain
``k(d, phi) = Omega_F / phi`` (:func:`fuzzytrack.analysis.surface.gain.gain_grid`, the ``phi -> 0``
limit taken from the engine's one-sided slopes) on a tensor grid of the
domain, as a CasADi expression (``"bspline"``: the cubic interpolating tensor spline,
C2; ``"linear"``: CasADi's bilinear ``interpolant``), and returns ``Omega_S = phi * k_S(d, phi)``.

Why the gain and not ``Omega_F`` itself: the sign of ``Omega_S`` is the sign of
``phi`` times the sign of ``k_S``, and a bilinear interpolant of positive nodal
gains is positive (a convex combination), so the linear surrogate cannot
create a spurious sign change of ``k``.  A cubic B-spline can overshoot; the
**sign guard** compares ``k_S`` with the exact ``k`` on the check grid and, if
the spline is non-positive anywhere the exact gain is positive, falls back to
the linear interpolant (and says so in :attr:`Surrogate.guard`).

**Error, carried as a margin.**  The error ``|Omega_S - Omega_F|`` is measured
with the exact engine on the check grid of the cell centres (as many points as
nodes, each as far from the nodes as possible); ``error_max`` is its maximum.
It is concentrated at the kinks of the fuzzy surface (median about 1e-8 rad/s,
maximum about 1e-2 rad/s for the default controller), so the margin is local:
the error of each cell, dilated to its 3 x 3 neighbourhood and multiplied by
:data:`MARGIN_SAFETY`, interpolated bilinearly between the cell centres
(``epsilon(d, phi)``).  ``Omega`` enters the Lyapunov derivatives only through
``-phi * Omega``, so :meth:`Surrogate.margin` ``= epsilon(d, phi) |phi|`` is
added to every derivative the optimised tier computes.  It is an estimate
between the check points, not a bound: the optimised tier is local evidence,
the certified tier the proof.

**Only ``Omega_F``.**  The surrogate stands for the steering alone: the candidates'
derivatives take the velocity rule in closed form.  A controller whose ``V`` is a
fuzzy speed output has no surrogate of ``V`` (:func:`surrogate_unavailable` says
why), so the optimised tier is refused for it; the sampled and certified tiers use
its exact ``V``.  A bicycle with the velocity rule is fine: its
``Omega_F = V tan(gamma) / L`` is what ``k`` interpolates.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from fuzzytrack.analysis.findings import ControllerFinding
from fuzzytrack.analysis.regions.levels import Domain
from fuzzytrack.analysis.regions.settings import RegionSettings
from fuzzytrack.analysis.surface.coverage import gain_finding
from fuzzytrack.analysis.surface.gain import gain_grid, zero_slope
from fuzzytrack.analysis.surface.sampling import Surface, evaluate_omega
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import TrackingController
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import RectBivariateSpline, RegularGridInterpolator
from scipy.ndimage import maximum_filter

Array = NDArray[np.float64]

SURROGATE_KINDS = ("bspline", "linear")
#: Default node spacing (d [m], phi [rad]) up to ``2 d_s``, where every sublevel set
#: the regions use lies: 1 deg puts every knot of the default angle sets (multiples
#: of 45 deg) on a node, 0.025 m every knot of the distance sets (:meth:`RegionSettings.full`).
DEFAULT_SPACING = RegionSettings.full().spacing
#: Node spacing of ``d`` beyond ``2 d_s`` [m] (only the worst-case search goes there).
COARSE_D_SPACING = 0.25
#: Factor on the dilated cell errors of the local margin.
MARGIN_SAFETY = 2.0


@dataclass(frozen=True)
class Surrogate:
    """``Omega_S = phi * k_S(d, phi)`` as a CasADi function, with its measured error.

    Attributes
    ----------
    kind : {"bspline", "linear"}
        The interpolant actually used (after the sign guard).
    d, phi : ndarray, (nd,), (nphi,)
        Nodes [m], [rad].
    gain : ndarray, (nd, nphi)
        ``k`` at the nodes [1/s].
    function : casadi.Function
        ``omega(d, phi) -> Omega_S`` [rad/s], scalars (call it with MX or numbers).
    error_function : casadi.Function
        ``epsilon(d, phi)`` [rad/s], the local error estimate (module docstring).
    gain_numpy, error_numpy : callable
        The same two interpolants for numpy arrays (scipy): ``k_S(d, phi)`` [1/s]
        and ``epsilon(d, phi)`` [rad/s], much faster than mapping the CasADi ones.
    error_max, error_rms : float
        ``max`` and RMS of ``|Omega_S - Omega_F|`` on the check grid [rad/s].
    error_at : (float, float)
        Where ``error_max`` is reached [m, rad].
    check_points : int
    sign_flips : int
        Check points where ``k_S <= 0 < k`` (after the guard).
    guard : str
        What the sign guard did.
    """

    kind: str
    d: Array
    phi: Array
    gain: Array
    function: object
    error_function: object
    gain_numpy: Callable[[Array, Array], Array]
    error_numpy: Callable[[Array, Array], Array]
    error_max: float
    error_rms: float
    error_at: tuple[float, float]
    check_points: int
    sign_flips: int
    guard: str

    def omega(self, d: ArrayLike, phi: ArrayLike) -> Array:
        """``Omega_S`` at matching points [rad/s] (numpy in, numpy out)."""
        d, phi = np.broadcast_arrays(np.asarray(d, dtype=float), np.asarray(phi, dtype=float))
        return phi * self.gain_numpy(d, phi)

    def margin(self, d: ArrayLike, phi: ArrayLike) -> Array:
        """The derivative's margin ``epsilon(d, phi) * |phi|`` [1/s] at matching points."""
        d, phi = np.broadcast_arrays(np.asarray(d, dtype=float), np.asarray(phi, dtype=float))
        return self.error_numpy(d, phi) * np.abs(phi)

    def as_dict(self) -> dict:
        """Plain data for JSON."""
        return {
            "kind": self.kind,
            "nodes": [int(self.d.size), int(self.phi.size)],
            "spacing": [float(np.min(np.diff(self.d))), float(np.max(np.diff(self.phi)))],
            "error_max": self.error_max,
            "error_rms": self.error_rms,
            "error_at": list(self.error_at),
            "check_points": self.check_points,
            "sign_flips": self.sign_flips,
            "guard": self.guard,
        }


def _nodes(lo: float, hi: float, h: float) -> Array:
    return np.linspace(lo, hi, max(2, math.ceil((hi - lo) / h - 1e-9)) + 1)


def _gain_models(kind: str, d: Array, phi: Array, k: Array):
    """The interpolant of the nodal gains: ``(omega casadi.Function, k_S numpy callable)``.

    The cubic spline is scipy's interpolating ``RectBivariateSpline`` (``s = 0``:
    through every node); CasADi evaluates the same B-spline coefficients with
    ``casadi.bspline`` (fitting it in CasADi takes seconds on a fine grid).  The
    linear one is CasADi's ``interpolant`` and scipy's ``RegularGridInterpolator``.
    """
    import casadi as ca

    x = ca.MX.sym("x", 2)
    if kind == "bspline":
        spline = RectBivariateSpline(d, phi, k, kx=3, ky=3, s=0)
        tx, ty, c = spline.tck
        coeffs = np.asarray(c).reshape(len(tx) - 4, len(ty) - 4)
        gain = ca.bspline(x, ca.DM(coeffs.ravel(order="F")), [list(tx), list(ty)], [3, 3], 1, {})

        def numpy_gain(dd: Array, pp: Array) -> Array:
            return spline.ev(dd, pp)

    else:
        gain = ca.interpolant("k", "linear", [d, phi], k.ravel(order="F"))(x)
        numpy_gain = _linear_numpy(d, phi, k)
    dd, pp = ca.MX.sym("d"), ca.MX.sym("phi")
    inner = ca.Function("gain", [x], [gain])
    omega = ca.Function(
        "omega", [dd, pp], [pp * inner(ca.vertcat(dd, pp))], ["d", "phi"], ["omega"]
    )
    return omega, numpy_gain


def _linear_numpy(d: Array, phi: Array, values: Array) -> Callable[[Array, Array], Array]:
    """Bilinear interpolation (linear extrapolation outside), for numpy arrays."""
    table = RegularGridInterpolator((d, phi), values, bounds_error=False, fill_value=None)

    def evaluate(dd: Array, pp: Array) -> Array:
        dd, pp = np.broadcast_arrays(np.asarray(dd, dtype=float), np.asarray(pp, dtype=float))
        return table(np.stack([dd.ravel(), pp.ravel()], axis=1)).reshape(dd.shape)

    return evaluate


def _check_grid(d: Array, phi: Array) -> tuple[Array, Array]:
    """The cell centres: the points farthest from the nodes, where the interpolant is least
    exact."""
    D, P = np.meshgrid(0.5 * (d[1:] + d[:-1]), 0.5 * (phi[1:] + phi[:-1]), indexing="ij")
    return D.ravel(), P.ravel()


def region_grid(
    controller: TrackingController, domain: Domain, spacing: tuple[float, float] = DEFAULT_SPACING
) -> tuple[Array, Array]:
    """Nodes ``(d, phi)`` [m, rad] over the domain: ``spacing`` up to ``2 d_s``, coarser beyond.

    ``d`` beyond ``2 d_s`` is spaced :data:`COARSE_D_SPACING` (or ``spacing[0]`` if
    larger); ``phi = 0`` is a node when the range contains it.
    """
    if not all(h > 0 for h in spacing):
        raise ConfigError(f"grid spacing must be positive, got {spacing}")
    split = min(max(2.0 * controller.params.d_s, domain.d[0]), domain.d[1])
    coarse = max(COARSE_D_SPACING, spacing[0])
    d = np.unique(
        np.concatenate(
            [_nodes(domain.d[0], split, spacing[0]), _nodes(split, domain.d[1], coarse)]
        )
    )
    phi = _nodes(*domain.phi, spacing[1])
    if domain.phi[0] < 0.0 < domain.phi[1]:
        phi = np.unique(np.concatenate([phi, [0.0]]))
    return d, phi


def surrogate_unavailable(controller: TrackingController) -> str | None:
    """Why no surrogate of ``controller`` can stand for it in the optimised tier, or None.

    Parameters
    ----------
    controller : TrackingController

    Returns
    -------
    str or None
        A sentence for a fuzzy speed output (the surrogate interpolates only
        ``k = Omega_F / phi``, the candidates' CasADi derivatives take the velocity
        rule); None when ``V`` is the velocity rule.
    """
    if controller.uses_speed_rule:
        return None
    return (
        "the optimised tier is not available for a fuzzy speed output: its surrogate "
        "interpolates only the gain k = Omega_F / phi and its derivatives take V as the "
        "velocity rule nu_R sat((d - d_s)/b), which this controller does not use "
        "(the sampled and certified tiers use its actual V)"
    )


def build_surrogate(
    controller: TrackingController, surface: Surface, kind: str = "bspline"
) -> Surrogate:
    """Build the interpolant of the gain on a sampled surface and measure its error.

    Parameters
    ----------
    controller : TrackingController
        The controller sampled (for the gain's ``phi -> 0`` limit and the check grid).
    surface : Surface
        ``Omega_F`` on the nodes, e.g. ``sample_surface(controller, *region_grid(...))``.
    kind : {"bspline", "linear"}

    Returns
    -------
    Surrogate

    Raises
    ------
    ConfigError
        An unknown kind, or a controller with a fuzzy speed output
        (:func:`surrogate_unavailable`).
    ControllerFinding
        ``k`` is not finite on the grid: no rule fires somewhere, or
        ``Omega_F(d, 0) != 0``; the message says which and where
        (:func:`fuzzytrack.analysis.surface.coverage.gain_finding`).
    """
    if kind not in SURROGATE_KINDS:
        raise ConfigError(f"surrogate kind must be one of {SURROGATE_KINDS}, got {kind!r}")
    reason = surrogate_unavailable(controller)
    if reason is not None:
        raise ConfigError(reason)
    d, phi = surface.d, surface.phi
    slope = zero_slope(controller, d)
    k = gain_grid(surface, slope)
    finding = gain_finding(controller, surface, slope, k)
    if finding is not None:
        raise ControllerFinding(
            f"no surrogate of the form phi * k on the region grid: {finding}", finding.where
        )
    cd, cp = _check_grid(d, phi)
    exact, _, _ = evaluate_omega(controller, cd, cp)
    with np.errstate(divide="ignore", invalid="ignore"):
        k_exact = np.where(cp != 0.0, exact / np.where(cp != 0.0, cp, 1.0), np.inf)
    guard = "none needed"
    used = kind
    function, gain_numpy = _gain_models(kind, d, phi, k)
    approx = cp * gain_numpy(cd, cp)
    flips = _flips(approx, cp, k_exact)
    if kind == "bspline" and flips:
        guard = (
            f"the cubic spline's gain was <= 0 at {flips} check points where the engine's is "
            "> 0 (overshoot): fell back to the linear interpolant"
        )
        used = "linear"
        function, gain_numpy = _gain_models("linear", d, phi, k)
        approx = cp * gain_numpy(cd, cp)
        flips = _flips(approx, cp, k_exact)
    err = np.abs(approx - exact)
    i = int(np.argmax(err))
    error_function, error_numpy = _error_models(d, phi, err.reshape(d.size - 1, phi.size - 1))
    return Surrogate(
        kind=used,
        d=d,
        phi=phi,
        gain=k,
        function=function,
        error_function=error_function,
        gain_numpy=gain_numpy,
        error_numpy=error_numpy,
        error_max=float(err[i]),
        error_rms=float(np.sqrt(np.mean(err**2))),
        error_at=(float(cd[i]), float(cp[i])),
        check_points=int(cd.size),
        sign_flips=flips,
        guard=guard,
    )


def _error_models(d: Array, phi: Array, err: Array):
    """``epsilon(d, phi)``: cell errors dilated to 3 x 3, times the safety, bilinear between
    the cell centres, clipped at 0; as ``(casadi.Function, numpy callable)``."""
    import casadi as ca

    local = MARGIN_SAFETY * maximum_filter(err, size=3, mode="nearest")
    centres = (0.5 * (d[1:] + d[:-1]), 0.5 * (phi[1:] + phi[:-1]))
    table = ca.interpolant("eps", "linear", list(centres), local.ravel(order="F"))
    dd, pp = ca.MX.sym("d"), ca.MX.sym("phi")
    eps = ca.fmax(table(ca.vertcat(dd, pp)), 0.0)
    function = ca.Function("epsilon", [dd, pp], [eps], ["d", "phi"], ["epsilon"])
    linear = _linear_numpy(*centres, local)

    def numpy_eps(d_: Array, p_: Array) -> Array:
        return np.maximum(linear(d_, p_), 0.0)

    return function, numpy_eps


def _flips(approx: Array, phi: Array, k_exact: Array) -> int:
    """Check points where the surrogate's gain is ``<= 0`` but the engine's is ``> 0``."""
    nonzero = phi != 0.0
    with np.errstate(divide="ignore", invalid="ignore"):
        k_approx = approx[nonzero] / phi[nonzero]
    return int(np.count_nonzero((k_approx <= 0.0) & (k_exact[nonzero] > 0.0)))
