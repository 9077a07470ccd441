"""The Lyapunov candidates' worst-case derivatives for any linear velocity ``V``.

The proofs derive ``dW/dt`` (corrected candidate) and ``dV_L/dt`` (the paper's)
along (12), (16) with ``V`` and ``Omega`` free; the velocity rule
``V = nu_R sat((d - d_s)/b)`` is one choice of ``V``.  A controller with a fuzzy
speed output (or any other law) has its own ``V(d, phi)``: its worst case over the
target's admissible velocities is the same supremum
(:func:`fuzzytrack.proofs.corrected.worst_case`) with that ``V`` put in, affine in
``V`` and ``Omega`` (checked).  The region analysis
(:mod:`fuzzytrack.analysis.regions.candidates`) and the surface analysis
(:mod:`fuzzytrack.analysis.surface.gain_bounds`,
:mod:`fuzzytrack.analysis.surface.lyapunov_maps`) both evaluate it from here.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache

import numpy as np
import sympy as sp
from fuzzytrack.proofs import corrected as PCOR
from fuzzytrack.proofs import theorem1 as T1
from fuzzytrack.proofs.symbols import Omega, V, d, d_s, lam, nu_T, phi
from numpy.typing import ArrayLike, NDArray

__all__ = ["ARGS", "worst_vdot", "worst_vdot_expression"]

Array = NDArray[np.float64]

#: Arguments of :func:`worst_vdot_expression`, in order.
ARGS = (d, phi, V, Omega, lam, d_s, nu_T)


@cache
def worst_vdot_expression(name: str, model: str) -> sp.Expr:
    """Worst-case derivative of candidate ``name`` for any linear velocity ``V``.

    Parameters
    ----------
    name : {"corrected", "paper"}
        ``W = phi^2/2 + lambda/2 (d - d_s)^2`` or ``V_L = phi^2/2 + lambda d``.
    model : {"box", "disc"}

    Returns
    -------
    sympy.Expr
        In :data:`ARGS`, affine in ``V`` and ``Omega`` (checked).
    """
    derivative = PCOR.wdot_any_speed() if name == "corrected" else T1.vdot_paper_true()
    expr = PCOR.worst_case(derivative, model)
    if any(sp.diff(expr, x, 2) != 0 for x in (V, Omega)):
        raise ValueError(f"the {name} derivative is not affine in V and Omega")
    return expr


@cache
def _numpy_function(name: str, model: str) -> Callable[..., Array]:
    return sp.lambdify(ARGS, worst_vdot_expression(name, model), "numpy")


def worst_vdot(
    name: str,
    model: str,
    d_: ArrayLike,
    phi_: ArrayLike,
    velocity: ArrayLike,
    omega: ArrayLike,
    *,
    lam_: float,
    d_s_: float,
    nu_T_: float,
) -> Array:
    """The worst-case derivative at points for the commands ``(V, Omega)`` there [1/s].

    Parameters
    ----------
    name : {"corrected", "paper"}
    model : {"box", "disc"}
    d_, phi_ : array_like
        Distance [m] (> 0) and line-of-sight angle [rad].
    velocity, omega : array_like
        ``V`` [m/s] and ``Omega`` [rad/s] there; all four broadcast together.
    lam_ : float
        The candidate's weight lambda.
    d_s_ : float
        Safe distance [m].
    nu_T_ : float
        Bound on the target's speed [m/s].

    Returns
    -------
    ndarray
        Of the broadcast shape (NaN where ``V`` or ``Omega`` is NaN).
    """
    args = np.broadcast_arrays(*(np.asarray(x, dtype=float) for x in (d_, phi_, velocity, omega)))
    with np.errstate(divide="ignore", invalid="ignore"):
        out = _numpy_function(name, model)(*args, lam_, d_s_, nu_T_)
    return np.asarray(np.broadcast_to(out, args[0].shape), dtype=float)
