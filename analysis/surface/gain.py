"""The gain k(d, phi) = Omega_F / phi of the fuzzy law, its phi -> 0 limit, a smooth fit.

Sign convention
---------------
The paper writes the fuzzy law as (19) ``Omega_F = -k(d, phi) phi`` with ``k > 0``.
With the conventions of docs/design.md (phi > 0: target on the left; Omega > 0: turn left)
and the error dynamics (16) ``phi-dot = (V/d) sin(phi) - Omega + Omega_T``, a
*stabilising* steering law turns towards the target, ``Omega_F = +k phi``.  Here

    ``k(d, phi) = Omega_F(d, phi) / phi``   [1/s],

so ``k > 0`` means stabilising under the convention of docs/design.md (the sign of (19) as
printed is a finding of :mod:`proofs`).

The limit phi -> 0
------------------
At ``phi = 0`` the quotient is 0/0; its limits are the one-sided slopes
``dOmega_F/dphi(d, 0+)`` and ``(d, 0-)``, computed from the engine by
:func:`zero_slope`.  ``k(d, 0)`` is taken as the smaller of the two (it is the
infimum of ``k`` near ``phi = 0``; the two agree when the rule base is mirror
symmetric).  If ``Omega_F(d, 0) != 0`` the law is not of the form ``k phi``
near ``phi = 0`` and ``k(d, 0) = -inf`` (``Omega_F / phi`` has a pole of the
wrong sign on one side).

Why difference quotients are computed this way: for ``0 < phi < phi*`` (``phi*``
the first point where a firing strength or the aggregate's structure has a
kink) ``Omega_F`` is a centroid ratio of polynomials in the firing strengths,
hence smooth in ``phi``, and the one-sided quotient
``q(h) = (Omega_F(h) - Omega_F(0)) / h`` has error ``O(h)``.  ``phi*`` depends on
``d`` (it is where the angle membership crosses the distance membership under
min-AND, e.g. ``phi* = mu_middle(d) * 45 deg`` just below ``d = 3.5`` m in the
default), so no single step is safe.  :func:`zero_slope` evaluates ``q`` on the
geometric sequence ``h_j = h_0 2^-j`` (``h_0`` a sixteenth of the nearest
non-zero angle breakpoint), Richardson-extrapolates ``R_j = 2 q(h_{j+1}) - q(h_j)``
(error ``O(h^2)`` once ``h_j < phi*``) and keeps, per ``d``, the three
successive ``R_j`` that agree best: they lie below ``phi*`` (where ``R`` has
converged) and above the round-off floor (the sequence stops at about 1e-6 of
the breakpoint, :data:`SLOPE_STEPS`).  Their spread is the reported error
estimate.  A kink closer to ``phi = 0`` than the last step (``d`` within about
1e-5 m of a distance set's edge) is not resolved: the slope returned there is
the one just beyond it.

Fitted model (Remark 3)
-----------------------
The smooth model of ``k`` is a tensor-product cubic interpolating spline
(``scipy.interpolate.RectBivariateSpline``, ``kx = ky = 3``, ``s = 0``) through
``k`` at every ``stride``-th node of the analysis grid in each direction (the
last node always included).  Every other node is held out.  On the held-out
nodes the residuals are reported for ``k`` and for the law itself: the spline fit
error ``max |Omega_F - k_fit * phi|`` [rad/s], with its RMS beside it.  It is not
Remark 3's epsilon, whose reference law has a constant gain
(:mod:`fuzzytrack.analysis.surface.remark3`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from fuzzytrack.analysis.surface.sampling import Surface, evaluate_omega
from fuzzytrack.controller.errors import InputError
from fuzzytrack.controller.tracking import TrackingController
from numpy.typing import NDArray
from scipy.interpolate import RectBivariateSpline

Array = NDArray[np.float64]

#: A node with ``|phi|`` at or below this [rad] is treated as ``phi = 0``.
PHI_ZERO = 1e-12
#: Number of steps ``h_j`` in the geometric sequence of :func:`zero_slope`: from a
#: sixteenth of the nearest angle breakpoint down to about 1e-6 of it, where the
#: round-off in ``Omega_F`` (about 1e-16 rad/s) still costs less than 1e-9 in ``q``.
SLOPE_STEPS = 16
#: ``|Omega_F(d, 0)|`` above this fraction of the output's range [rad/s] is non-zero.
OMEGA0_TOLERANCE = 1e-12


@dataclass(frozen=True)
class ZeroSlope:
    """One-sided slopes of Omega_F at ``phi = 0``, per distance.

    Attributes
    ----------
    d : ndarray, shape (nd,)
        Distances [m].
    right, left : ndarray, shape (nd,)
        ``dOmega_F/dphi`` at ``phi = 0+`` and ``0-`` [1/s].
    error : ndarray, shape (nd,)
        Estimated error of the slopes [1/s] (the larger of the two sides).
    omega0 : ndarray, shape (nd,)
        ``Omega_F(d, 0)`` [rad/s]; 0 for a law of the form ``k phi``.
    k0 : ndarray, shape (nd,)
        ``k(d, 0) = min(right, left)``, or ``-inf`` where ``omega0 != 0``; NaN where
        no rule fires at ``phi = 0``.
    """

    d: Array
    right: Array
    left: Array
    error: Array
    omega0: Array
    k0: Array

    @property
    def asymmetric(self) -> NDArray[np.bool_]:
        """Where the two one-sided slopes differ by more than their error estimate."""
        return np.abs(self.right - self.left) > 2.0 * self.error + 1e-9 * (
            1.0 + np.abs(self.right)
        )


def angle_breakpoint(controller: TrackingController) -> float:
    """Nearest non-zero breakpoint of the angle input's piecewise-linear terms [rad].

    Falls back to ``pi / 4`` when no term is piecewise linear (smooth shapes have no
    kink of their own).
    """
    bearing = controller.wiring.bearing
    var = controller.fis.inputs[bearing.index]
    knots = [abs(x) for t in var.terms if t.is_piecewise_linear for x in t.knots()[0]]
    nonzero = [x for x in knots if x > 0]
    return bearing.size * min(nonzero) if nonzero else math.pi / 4


def _richardson(q: Array) -> tuple[Array, Array]:
    """Best Richardson estimate per row from quotients ``q`` (``(n, J)``, ``h`` halving).

    The estimate kept is the middle one of the three successive ``R_j`` that agree
    best (the larger of their two differences is the error estimate): requiring
    three guards against two values agreeing by accident.
    """
    R = 2.0 * q[:, 1:] - q[:, :-1]
    spread = np.abs(np.diff(R, axis=1))
    worst = np.maximum(spread[:, 1:], spread[:, :-1])
    best = np.argmin(worst, axis=1)
    rows = np.arange(q.shape[0])
    return R[rows, best + 1], worst[rows, best]


def offset_at_zero(controller: TrackingController, omega0: Array) -> NDArray[np.bool_]:
    """Where ``Omega_F(d, 0)`` is not zero: ``|omega0|`` above :data:`OMEGA0_TOLERANCE` of
    the output's range (the law is not of the form ``k phi`` there).

    Parameters
    ----------
    controller : TrackingController
    omega0 : ndarray
        ``Omega_F`` at ``phi = 0`` [rad/s].

    Returns
    -------
    ndarray of bool
        Of the shape of ``omega0``.
    """
    return np.abs(omega0) > OMEGA0_TOLERANCE * controller.omega_span


def zero_slope(controller: TrackingController, d: Array) -> ZeroSlope:
    """One-sided slopes ``dOmega_F/dphi`` at ``phi = 0`` from the engine, and ``k(d, 0)``.

    Parameters
    ----------
    controller : TrackingController
    d : ndarray, shape (nd,)
        Distances [m].

    Returns
    -------
    ZeroSlope
        See the module docstring for the method and its justification.
    """
    d = np.asarray(d, dtype=float)
    h = angle_breakpoint(controller) / 16.0 * 0.5 ** np.arange(SLOPE_STEPS)
    n, m = d.size, h.size
    dd = np.concatenate([d, np.repeat(d, m), np.repeat(d, m)])
    pp = np.concatenate([np.zeros(n), np.tile(h, n), np.tile(-h, n)])
    omega, fired, _ = evaluate_omega(controller, dd, pp)
    omega0 = omega[:n]
    plus = omega[n : n + n * m].reshape(n, m)
    minus = omega[n + n * m :].reshape(n, m)
    right, err_r = _richardson((plus - omega0[:, None]) / h)
    left, err_l = _richardson((minus - omega0[:, None]) / -h)
    k0 = np.where(offset_at_zero(controller, omega0), -np.inf, np.minimum(right, left))
    k0 = np.where(fired[:n], k0, np.nan)
    return ZeroSlope(
        d=d, right=right, left=left, error=np.maximum(err_r, err_l), omega0=omega0, k0=k0
    )


def gain_grid(surface: Surface, slope: ZeroSlope) -> Array:
    """``k(d, phi) = Omega_F / phi`` on the surface's grid [1/s], ``(nd, nphi)``.

    Nodes with ``|phi| <= PHI_ZERO`` get ``slope.k0`` (the limit, not a division);
    nodes where no rule fired are NaN.

    Parameters
    ----------
    surface : Surface
    slope : ZeroSlope
        Computed at ``surface.d``.
    """
    if slope.d.shape != surface.d.shape or not np.array_equal(slope.d, surface.d):
        raise InputError("the zero slope must be computed at the surface's distances")
    zero = np.abs(surface.phi) <= PHI_ZERO
    with np.errstate(invalid="ignore", divide="ignore"):
        k = surface.omega / np.where(zero, 1.0, surface.phi)[None, :]
    return np.where(zero[None, :], slope.k0[:, None], k) + 0.0  # + 0.0: no -0.0


@dataclass(frozen=True)
class GainFit:
    """The smooth model of ``k``: a tensor-product cubic interpolating spline.

    Attributes
    ----------
    spline : RectBivariateSpline
        ``k_fit(d, phi)`` [1/s], ``d`` in m, ``phi`` in rad.
    train_d, train_phi : ndarray of int
        Indices of the grid nodes it was fitted through.
    """

    spline: RectBivariateSpline
    train_d: NDArray[np.intp]
    train_phi: NDArray[np.intp]

    def __call__(self, d: Array, phi: Array) -> Array:
        """``k_fit`` at matching points (``grid=False`` evaluation), [1/s]."""
        return self.spline(np.asarray(d, dtype=float), np.asarray(phi, dtype=float), grid=False)

    @property
    def model(self) -> str:
        """One-line statement of the model, for reports."""
        return (
            "tensor-product cubic interpolating spline (scipy RectBivariateSpline, "
            f"kx=ky=3, s=0) through k at {self.train_d.size} x {self.train_phi.size} nodes"
        )


def _train_indices(n: int, stride: int, axis: str) -> NDArray[np.intp]:
    idx = np.arange(0, n, stride)
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    if idx.size < 4:
        raise InputError(
            f"the cubic fit of k needs at least 4 training nodes along {axis}; the grid has "
            f"{n} nodes and stride {stride} leaves {idx.size}: use a finer grid"
        )
    if idx.size == n:
        raise InputError(f"stride {stride} along {axis} holds out no node: use a stride >= 2")
    return idx


def fit_gain(surface: Surface, k: Array, stride: int = 5) -> GainFit:
    """Fit the smooth model of ``k`` through every ``stride``-th node.

    Parameters
    ----------
    surface : Surface
        Gives the grid.
    k : ndarray, shape (nd, nphi)
        ``k`` from :func:`gain_grid` [1/s].
    stride : int
        Keep every ``stride``-th node (and the last) along each axis for training.

    Raises
    ------
    InputError
        ``k`` is not finite at a training node (no rule fired, or ``Omega_F(d, 0) != 0``),
        or the grid is too coarse for the stride.
    """
    if not isinstance(stride, int | np.integer) or stride < 2:
        raise InputError(f"fit stride must be an integer >= 2, got {stride!r}")
    i = _train_indices(surface.d.size, int(stride), "d")
    j = _train_indices(surface.phi.size, int(stride), "phi")
    train = k[np.ix_(i, j)]
    bad = ~np.isfinite(train)
    if bad.any():
        raise InputError(
            f"cannot fit k: it is not finite at {int(bad.sum())} training nodes "
            "(no rule fires there, or Omega_F(d, 0) != 0 so k has a pole at phi = 0)"
        )
    spline = RectBivariateSpline(surface.d[i], surface.phi[j], train, kx=3, ky=3, s=0)
    return GainFit(spline=spline, train_d=i, train_phi=j)


@dataclass(frozen=True)
class FitResiduals:
    """Residuals of the fitted model on the held-out nodes.

    Attributes
    ----------
    n_points : int
        Number of held-out nodes.
    k_max, k_rms : float
        ``max`` and RMS of ``|k - k_fit|`` [1/s].
    omega_max, omega_rms : float
        ``max`` and RMS of ``|Omega_F - k_fit phi|`` [rad/s]: the spline fit error.
    at : tuple of float
        ``(d, phi)`` [m, rad] where ``omega_max`` is reached.
    """

    n_points: int
    k_max: float
    k_rms: float
    omega_max: float
    omega_rms: float
    at: tuple[float, float]


def holdout_mask(fit: GainFit, shape: tuple[int, int]) -> NDArray[np.bool_]:
    """True at the grid nodes the fit did not use, ``(nd, nphi)``."""
    used = np.zeros(shape, dtype=bool)
    used[np.ix_(fit.train_d, fit.train_phi)] = True
    return ~used


def fit_residuals(fit: GainFit, surface: Surface, k: Array) -> FitResiduals:
    """Residuals of ``fit`` against the engine on every held-out node.

    Parameters
    ----------
    fit : GainFit
    surface : Surface
        The sampled Omega_F (the held-out values come from the same engine pass).
    k : ndarray, shape (nd, nphi)
        ``k`` from :func:`gain_grid`.

    Raises
    ------
    InputError
        If ``k`` or ``Omega_F`` is not finite at a held-out node.
    """
    mask = holdout_mask(fit, surface.shape)
    D, P = surface.mesh()
    d, phi = D[mask], P[mask]
    k_fit = fit(d, phi)
    if not (np.isfinite(k[mask]).all() and np.isfinite(surface.omega[mask]).all()):
        raise InputError("k or Omega_F is not finite at a held-out node: no residual defined")
    rk = np.abs(k[mask] - k_fit)
    rw = np.abs(surface.omega[mask] - k_fit * phi)
    worst = int(np.argmax(rw))
    return FitResiduals(
        n_points=int(mask.sum()),
        k_max=float(rk.max()),
        k_rms=float(np.sqrt(np.mean(rk**2))),
        omega_max=float(rw[worst]),
        omega_rms=float(np.sqrt(np.mean(rw**2))),
        at=(float(d[worst]), float(phi[worst])),
    )
