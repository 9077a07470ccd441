"""The eleven standard MATLAB membership functions.

Each function takes an array ``x`` of any shape and the parameters in MATLAB's
order (``trimf(x, [a b c])`` is ``trimf(x, a, b, c)`` here) and returns an
array of membership degrees in [0, 1] with the shape of ``x``.  The formulas
follow the MATLAB Fuzzy Logic Toolbox documentation.

:data:`SHAPES` is the table the rest of the package uses: for each MATLAB name,
the function, the parameter names, a validator of the parameters, and (for the
piecewise-linear shapes ``trimf`` and ``trapmf``) the breakpoints that let the
engine integrate the aggregated output exactly.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from itertools import pairwise

import numpy as np
from fuzzytrack.controller.errors import FisError
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "SHAPES",
    "Shape",
    "dsigmf",
    "gauss2mf",
    "gaussmf",
    "gbellmf",
    "pimf",
    "psigmf",
    "sigmf",
    "smf",
    "trapmf",
    "trimf",
    "validate_shape",
    "zmf",
]

FloatArray = NDArray[np.float64]


def _ramp_up(x: FloatArray, a: float, b: float) -> FloatArray:
    """Linear rise from 0 at ``a`` to 1 at ``b`` (a step at ``a`` when a == b)."""
    if b > a:  # x clipped first: no overflow however narrow the ramp
        if math.isfinite(b - a):
            return (np.clip(x, a, b) - a) / (b - a)
        return _halved(x, a, b)
    return (x >= a).astype(float)


def _ramp_down(x: FloatArray, c: float, d: float) -> FloatArray:
    """Linear fall from 1 at ``c`` to 0 at ``d`` (a step at ``d`` when c == d)."""
    if d > c:  # x clipped first: no overflow however narrow the ramp
        if math.isfinite(d - c):
            return (d - np.clip(x, c, d)) / (d - c)
        return 1.0 - _halved(x, c, d)
    return (x <= d).astype(float)


def _halved(x: FloatArray, a: float, b: float) -> FloatArray:
    """``(clip(x, a, b) - a) / (b - a)`` when ``b - a`` overflows (a ramp wider than the
    largest float, e.g. from -1e308 to 1e308): halving every term keeps it finite."""
    return (0.5 * np.clip(x, a, b) - 0.5 * a) / (0.5 * b - 0.5 * a)


def trimf(x: ArrayLike, a: float, b: float, c: float) -> FloatArray:
    """Triangle with feet ``a``, ``c`` and peak ``b`` (a <= b <= c).

    Parameters
    ----------
    x : array_like
        Points of the universe, any shape.
    a, b, c : float
        Left foot, peak and right foot (units of ``x``).

    Returns
    -------
    ndarray of float
        Membership grades in [0, 1], of the shape of ``x``.
    """
    x = np.asarray(x, dtype=float)
    return np.minimum(_ramp_up(x, a, b), _ramp_down(x, b, c))


def trapmf(x: ArrayLike, a: float, b: float, c: float, d: float) -> FloatArray:
    """Trapezoid with feet ``a``, ``d`` and shoulders ``b``, ``c`` (a <= b <= c <= d).

    Parameters
    ----------
    x : array_like
        Points of the universe, any shape.
    a, b, c, d : float
        Left foot, left and right shoulders, right foot (units of ``x``).

    Returns
    -------
    ndarray of float
        Membership grades in [0, 1], of the shape of ``x``.
    """
    x = np.asarray(x, dtype=float)
    return np.minimum(_ramp_up(x, a, b), _ramp_down(x, c, d))


def gaussmf(x: ArrayLike, sigma: float, c: float) -> FloatArray:
    """Gaussian ``exp(-(x - c)^2 / (2 sigma^2))``.

    Evaluated as ``exp(-z^2 / 2)`` with ``z = (x - c) / sigma``, so that a sigma whose
    square underflows (1e-200) or overflows (1e200) still gives 1 at the centre and the
    exact degree elsewhere (``z`` overflowing to infinity gives exactly 0).

    Parameters
    ----------
    x : array_like
        Points of the universe, any shape.
    sigma : float
        Standard deviation (units of ``x``).
    c : float
        Centre (units of ``x``).

    Returns
    -------
    ndarray of float
        Membership grades in [0, 1], of the shape of ``x``.
    """
    x = np.asarray(x, dtype=float)
    with np.errstate(over="ignore"):
        z = (x - c) / sigma
        return np.exp(-0.5 * (z * z))


def gauss2mf(x: ArrayLike, sig1: float, c1: float, sig2: float, c2: float) -> FloatArray:
    """Left Gaussian (sig1, c1) below c1, right Gaussian (sig2, c2) above c2, 1 between.

    When c1 > c2 the two halves overlap and, as in MATLAB, their product is returned.

    Parameters
    ----------
    x : array_like
        Points of the universe, any shape.
    sig1, c1 : float
        Standard deviation and centre of the left Gaussian (units of ``x``).
    sig2, c2 : float
        Standard deviation and centre of the right Gaussian (units of ``x``).

    Returns
    -------
    ndarray of float
        Membership grades in [0, 1], of the shape of ``x``.
    """
    x = np.asarray(x, dtype=float)
    left = np.where(x <= c1, gaussmf(x, sig1, c1), 1.0)
    right = np.where(x >= c2, gaussmf(x, sig2, c2), 1.0)
    return left * right


def gbellmf(x: ArrayLike, a: float, b: float, c: float) -> FloatArray:
    """Generalised bell ``1 / (1 + |(x - c) / a|^(2 b))``.

    Parameters
    ----------
    x : array_like
        Points of the universe, any shape.
    a : float
        Half width (units of ``x``).
    b : float
        Slope exponent.
    c : float
        Centre (units of ``x``).

    Returns
    -------
    ndarray of float
        Membership grades in [0, 1], of the shape of ``x``.
    """
    x = np.asarray(x, dtype=float)
    # |x - c| / a overflowing (a tiny width) or its power over/underflowing gives the
    # exact limits 0 and 1; 0 ** (negative 2b) is +inf, whose degree 0 is the limit too.
    with np.errstate(over="ignore", divide="ignore"):
        return 1.0 / (1.0 + np.abs((x - c) / a) ** (2.0 * b))


def sigmf(x: ArrayLike, a: float, c: float) -> FloatArray:
    """Sigmoid ``1 / (1 + exp(-a (x - c)))``.

    Parameters
    ----------
    x : array_like
        Points of the universe, any shape.
    a : float
        Slope [1 / units of ``x``]; negative opens to the left.
    c : float
        Crossover point, grade 1/2 (units of ``x``).

    Returns
    -------
    ndarray of float
        Membership grades in [0, 1], of the shape of ``x``.
    """
    x = np.asarray(x, dtype=float)
    if a == 0.0:  # flat: also where x - c overflows, which would give 0 * inf
        return np.full(x.shape, 0.5)
    with np.errstate(over="ignore"):  # a product beyond the clip is clipped anyway
        z = np.clip(-a * (x - c), -700.0, 700.0)
    return 1.0 / (1.0 + np.exp(z))


def dsigmf(x: ArrayLike, a1: float, c1: float, a2: float, c2: float) -> FloatArray:
    """Absolute difference of two sigmoids, ``|sigmf(a1, c1) - sigmf(a2, c2)|``.

    Parameters
    ----------
    x : array_like
        Points of the universe, any shape.
    a1, c1 : float
        Slope and crossover of the first sigmoid.
    a2, c2 : float
        Slope and crossover of the second sigmoid.

    Returns
    -------
    ndarray of float
        Membership grades in [0, 1], of the shape of ``x``.
    """
    return np.abs(sigmf(x, a1, c1) - sigmf(x, a2, c2))


def psigmf(x: ArrayLike, a1: float, c1: float, a2: float, c2: float) -> FloatArray:
    """Product of two sigmoids, ``sigmf(a1, c1) * sigmf(a2, c2)``.

    Parameters
    ----------
    x : array_like
        Points of the universe, any shape.
    a1, c1 : float
        Slope [1 / units of ``x``] and crossover of the first factor.
    a2, c2 : float
        Slope and crossover of the second factor.

    Returns
    -------
    ndarray of float
        Membership grades in [0, 1], of the shape of ``x``.
    """
    return sigmf(x, a1, c1) * sigmf(x, a2, c2)


def smf(x: ArrayLike, a: float, b: float) -> FloatArray:
    """S-shaped spline from 0 at ``a`` to 1 at ``b`` (a step at (a+b)/2 when a >= b).

    Parameters
    ----------
    x : array_like
        Points of the universe, any shape.
    a, b : float
        Where the curve leaves 0 and where it reaches 1 (units of ``x``).

    Returns
    -------
    ndarray of float
        Membership grades in [0, 1], of the shape of ``x``.
    """
    x = np.asarray(x, dtype=float)
    if a >= b:
        return (x >= 0.5 * a + 0.5 * b).astype(float)
    mid = 0.5 * a + 0.5 * b
    u = _ramp_up(x, a, b)  # (x - a) / (b - a) on [a, b]
    t_lo = 2.0 * u**2
    t_hi = 1.0 - 2.0 * (1.0 - u) ** 2
    return np.where(x <= a, 0.0, np.where(x >= b, 1.0, np.where(x <= mid, t_lo, t_hi)))


def zmf(x: ArrayLike, a: float, b: float) -> FloatArray:
    """Z-shaped spline from 1 at ``a`` to 0 at ``b`` (a step at (a+b)/2 when a >= b).

    Parameters
    ----------
    x : array_like
        Points of the universe, any shape.
    a, b : float
        Where the curve leaves 1 and where it reaches 0 (units of ``x``).

    Returns
    -------
    ndarray of float
        Membership grades in [0, 1], of the shape of ``x``.
    """
    x = np.asarray(x, dtype=float)
    if a >= b:
        return (x <= 0.5 * a + 0.5 * b).astype(float)
    mid = 0.5 * a + 0.5 * b
    u = _ramp_up(x, a, b)  # (x - a) / (b - a) on [a, b]
    t_lo = 1.0 - 2.0 * u**2
    t_hi = 2.0 * (1.0 - u) ** 2
    return np.where(x <= a, 1.0, np.where(x >= b, 0.0, np.where(x <= mid, t_lo, t_hi)))


def pimf(x: ArrayLike, a: float, b: float, c: float, d: float) -> FloatArray:
    """Pi-shaped curve, ``smf(a, b) * zmf(c, d)``.

    Parameters
    ----------
    x : array_like
        Points of the universe, any shape.
    a, b : float
        Feet and shoulder of the rising side (units of ``x``).
    c, d : float
        Shoulder and foot of the falling side (units of ``x``).

    Returns
    -------
    ndarray of float
        Membership grades in [0, 1], of the shape of ``x``.
    """
    return smf(x, a, b) * zmf(x, c, d)


def _ordered(params: tuple[float, ...]) -> str | None:
    if any(p > q for p, q in pairwise(params)):
        return "must be non-decreasing"
    return None


def _positive_first(params: tuple[float, ...]) -> str | None:
    return "the width a must be non-zero" if params[0] == 0 else None


def _positive_sigmas(*indices: int) -> Callable[[tuple[float, ...]], str | None]:
    def check(params: tuple[float, ...]) -> str | None:
        if any(params[i] == 0 for i in indices):
            return "sigma must be non-zero"
        return None

    return check


def _no_check(params: tuple[float, ...]) -> str | None:
    return None


#: Ramps narrower than this (subnormal widths) have no representable slope (1 / width
#: overflows); their knots are merged into a vertical flank, which is what they are.
_NARROWEST_RAMP = float(np.finfo(float).tiny)


def _flank(foot: float, top: float) -> float:
    """The foot of a ramp, moved onto its top when the ramp is too narrow for a slope."""
    return top if abs(top - foot) < _NARROWEST_RAMP else foot


def _trimf_knots(a: float, b: float, c: float) -> tuple[list[float], list[float]]:
    return [_flank(a, b), b, _flank(c, b)], [0.0, 1.0, 0.0]


def _trapmf_knots(a: float, b: float, c: float, d: float) -> tuple[list[float], list[float]]:
    return [_flank(a, b), b, c, _flank(d, c)], [0.0, 1.0, 1.0, 0.0]


@dataclass(frozen=True)
class Shape:
    """One membership-function shape of the table :data:`SHAPES`.

    Attributes
    ----------
    name : str
        MATLAB name (``"trimf"``).
    function : callable
        ``function(x, *params) -> membership`` with the shape of ``x``.
    params : tuple of str
        Parameter names in MATLAB order.
    check : callable
        ``check(params) -> str | None``: a reason the parameters are invalid, or None.
    knots : callable or None
        For piecewise-linear shapes, ``knots(*params) -> (xs, ys)``: the breakpoints
        and the membership there (0 outside ``[xs[0], xs[-1]]``).  None otherwise.
    """

    name: str
    function: Callable[..., FloatArray]
    params: tuple[str, ...]
    check: Callable[[tuple[float, ...]], str | None]
    knots: Callable[..., tuple[list[float], list[float]]] | None = None


SHAPES: dict[str, Shape] = {
    s.name: s
    for s in (
        Shape("trimf", trimf, ("a", "b", "c"), _ordered, _trimf_knots),
        Shape("trapmf", trapmf, ("a", "b", "c", "d"), _ordered, _trapmf_knots),
        Shape("gaussmf", gaussmf, ("sigma", "c"), _positive_sigmas(0)),
        Shape("gauss2mf", gauss2mf, ("sig1", "c1", "sig2", "c2"), _positive_sigmas(0, 2)),
        Shape("gbellmf", gbellmf, ("a", "b", "c"), _positive_first),
        Shape("sigmf", sigmf, ("a", "c"), _no_check),
        Shape("dsigmf", dsigmf, ("a1", "c1", "a2", "c2"), _no_check),
        Shape("psigmf", psigmf, ("a1", "c1", "a2", "c2"), _no_check),
        Shape("smf", smf, ("a", "b"), _no_check),
        Shape("zmf", zmf, ("a", "b"), _no_check),
        Shape("pimf", pimf, ("a", "b", "c", "d"), _ordered),
    )
}


def validate_shape(shape: str, params: tuple[float, ...], where: str) -> Shape:
    """Look up ``shape`` in :data:`SHAPES` and check ``params`` against it.

    Parameters
    ----------
    shape : str
        MATLAB membership-function name.
    params : tuple of float
        Parameters in MATLAB order.
    where : str
        Human-readable location used in the error message (``"term 'near' of input 'd'"``).

    Returns
    -------
    Shape
        The entry of :data:`SHAPES` for ``shape``.

    Raises
    ------
    FisError
        Unknown shape, wrong parameter count, non-finite or inconsistent parameters.
    """
    if shape not in SHAPES:
        known = ", ".join(SHAPES)
        raise FisError(f"{where}: unknown membership function {shape!r} (known: {known})")
    spec = SHAPES[shape]
    if len(params) != len(spec.params):
        raise FisError(
            f"{where}: {shape} takes {len(spec.params)} parameters "
            f"[{' '.join(spec.params)}], got {len(params)}"
        )
    if not all(np.isfinite(p) for p in params):
        raise FisError(f"{where}: {shape} parameters must be finite, got {list(params)}")
    reason = spec.check(tuple(params))
    if reason is not None:
        names = " ".join(spec.params)
        raise FisError(f"{where}: {shape} parameters [{names}] = {list(params)} {reason}")
    return spec
