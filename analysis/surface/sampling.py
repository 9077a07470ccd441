"""The control surface Omega_F(d, phi): the fuzzy angular velocity on a grid.

The surface is sampled with the exact engine (:meth:`fuzzytrack.controller.engine.Mamdani.infer`,
closed-form centroid for piecewise-linear output sets) through the tracking law
``Omega_F = K_omega * dtheta`` [rad/s] of :mod:`fuzzytrack.controller.tracking`, so a value
here is bit for bit the ``Omega_F`` the simulator applies before wheel
saturation.  One engine pass also gives, per node, whether any rule fired and
the area of the aggregated output set (the centroid's denominator, Lemma 1
condition 5).

Grids are tensor grids: ``d`` [m] (shape ``(nd,)``) by ``phi`` [rad] (shape
``(nphi,)``), both strictly increasing; arrays over the grid have shape
``(nd, nphi)`` (``d`` along axis 0).  ``phi`` must lie in ``[-pi, pi]`` (the
line-of-sight angle (11) is in ``(-pi, pi]``; both ends are allowed so that a
plot closes) and ``d`` must be non-negative.  The surface itself is defined at
``d = 0`` (the fuzzy system is), but the error dynamics (16) are not: modules
that use (16) drop ``d = 0`` with :func:`positive_d` and say so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from fuzzytrack.controller.errors import InputError
from fuzzytrack.controller.tracking import TrackingController
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Surface:
    """Omega_F sampled on a tensor grid.

    Attributes
    ----------
    d : ndarray, shape (nd,)
        Distances [m], strictly increasing, >= 0.
    phi : ndarray, shape (nphi,)
        Line-of-sight angles [rad], strictly increasing, in [-pi, pi].
    omega : ndarray, shape (nd, nphi)
        Fuzzy angular velocity Omega_F [rad/s]; NaN where no rule fired.
    fired : ndarray of bool, shape (nd, nphi)
        True where at least one rule fired.
    area : ndarray, shape (nd, nphi)
        Area of the aggregated output set [output unit], the centroid's denominator.
    velocity : ndarray, shape (nd, nphi), or None
        The fuzzy speed output ``V`` [m/s] (NaN where none of its rules fired);
        None when ``V`` is the velocity rule ``nu_R sat((d - d_s)/b)``, which the
        analyses evaluate in closed form.
    """

    d: Array
    phi: Array
    omega: Array
    fired: NDArray[np.bool_]
    area: Array
    velocity: Array | None = None

    @property
    def shape(self) -> tuple[int, int]:
        return (self.d.size, self.phi.size)

    def mesh(self) -> tuple[Array, Array]:
        """``(D, PHI)``, each ``(nd, nphi)``, ``indexing="ij"``."""
        return np.meshgrid(self.d, self.phi, indexing="ij")


def check_axis(values: ArrayLike, name: str, lo: float, hi: float) -> Array:
    """One grid axis as a validated float array.

    Parameters
    ----------
    values : array_like, shape (n,)
        The nodes.
    name : str
        Axis name for the error message (``"d"``, ``"phi"``).
    lo, hi : float
        Allowed closed interval.

    Raises
    ------
    InputError
        Fewer than 2 nodes, not 1-D, non-finite, not strictly increasing, or outside
        ``[lo, hi]``.
    """
    a = np.asarray(values, dtype=float)
    if a.ndim != 1 or a.size < 2:
        raise InputError(f"grid axis {name} needs at least 2 nodes in a 1-D array, got {a.shape}")
    if not np.isfinite(a).all():
        raise InputError(f"grid axis {name} holds a non-finite value")
    if not (np.diff(a) > 0).all():
        raise InputError(f"grid axis {name} must be strictly increasing")
    if a[0] < lo or a[-1] > hi:
        raise InputError(
            f"grid axis {name} spans [{a[0]:g}, {a[-1]:g}], outside the allowed [{lo:g}, {hi:g}]"
        )
    return a


def default_grid(controller: TrackingController, nd: int, nphi: int) -> tuple[Array, Array]:
    """A uniform grid over the distance input's universe and ``phi`` in ``[-pi, pi]``.

    Parameters
    ----------
    controller : TrackingController
        Its fuzzy system's first input gives the distance range (clipped below at 0).
    nd, nphi : int
        Number of nodes along ``d`` and ``phi`` (>= 2 each).

    Returns
    -------
    d : ndarray, shape (nd,)
        [m]
    phi : ndarray, shape (nphi,)
        [rad], with ``phi[::-1] == -phi`` exactly (``phi = 0`` is a node when ``nphi``
        is odd).
    """
    for name, n in (("nd", nd), ("nphi", nphi)):
        if not isinstance(n, int | np.integer) or n < 2:
            raise InputError(f"grid size {name} must be an integer >= 2, got {n!r}")
    d_lo, d_hi = controller.distance_range
    d = np.linspace(max(d_lo, 0.0), d_hi, int(nd))
    phi = np.linspace(-math.pi, math.pi, int(nphi))
    phi = 0.5 * (phi - phi[::-1])  # exactly antisymmetric, so mirror images are nodes
    return d, phi


def positive_d(d: Array) -> tuple[Array, int]:
    """The nodes with ``d > 0``, and how many were dropped.

    The error dynamics (16)/(18) divide by ``d``: ``d = 0`` (robot on the target) is
    a singular point where ``phi`` is undefined, so it is excluded explicitly.
    """
    keep = d > 0
    return d[keep], int((~keep).sum())


def evaluate_omega(
    controller: TrackingController, d: ArrayLike, phi: ArrayLike
) -> tuple[Array, NDArray[np.bool_], Array]:
    """Omega_F, fired mask and centroid denominator at matching points.

    Parameters
    ----------
    controller : TrackingController
    d, phi : array_like, broadcastable
        Distance [m] and line-of-sight angle [rad].

    Returns
    -------
    omega : ndarray
        ``K_omega * dtheta`` [rad/s] (NaN where nothing fired), as
        :meth:`TrackingController.omega`.
    fired : ndarray of bool
    area : ndarray
        Area of the aggregated output set (centroid denominator).
    """
    values = controller.values(d, phi)
    return values.omega, values.fired, values.area


def sample_surface(controller: TrackingController, d: ArrayLike, phi: ArrayLike) -> Surface:
    """Sample Omega_F(d, phi) (and a fuzzy V) on the tensor grid ``d x phi``, exact engine.

    Parameters
    ----------
    controller : TrackingController
        The tracking controller (``Config.controller``).
    d : array_like, shape (nd,)
        Distances [m], strictly increasing, >= 0.
    phi : array_like, shape (nphi,)
        Angles [rad], strictly increasing, within [-pi, pi].

    Returns
    -------
    Surface
    """
    d = check_axis(d, "d", 0.0, math.inf)
    phi = check_axis(phi, "phi", -math.pi, math.pi)
    D, P = np.meshgrid(d, phi, indexing="ij")
    values = controller.values(D, P)
    velocity = None if controller.uses_speed_rule else values.velocity
    return Surface(d, phi, values.omega, values.fired, values.area, velocity)
