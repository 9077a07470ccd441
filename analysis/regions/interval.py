"""Vectorised interval arithmetic with outward rounding.

An :class:`Interval` is a pair of float64 arrays ``lo <= hi`` of one shape; it
stands for every real ``x`` with ``lo <= x <= hi`` element-wise.  Each
operation returns an interval that contains the exact real result for every
choice of the operands in theirs:

* ``+ - * /`` and ``sqrt`` are correctly rounded in IEEE 754, so the exact
  result of one operation on floats lies within one ulp of the computed one;
  the bounds are moved outward by at least one ulp (:func:`down`, :func:`up`,
  never less than ``np.nextafter`` would; operands must be finite);
* ``-x``, ``abs``, ``min``, ``max``, ``clip`` and comparisons are exact;
* ``sin`` and ``cos`` are not correctly rounded: the endpoint values are
  widened by :data:`TRIG_ERROR` (an absolute bound, about 9 ulp of 1, on the
  error of numpy's float64 ``sin``/``cos``, tested against python-flint's
  ``arb`` in ``tests/test_interval.py``), and an interior extremum gives +-1;
* ``arctan`` is not correctly rounded either: the endpoint values (it is monotone)
  are widened by :data:`ATAN_RELATIVE_ERROR` of their size, tested against
  python-flint's ``arb`` as well; :func:`iatan2` is ``arctan(y / x)`` where ``x > 0``;
* :func:`cumsum` uses the a-priori bound of recursive summation,
  ``|fl(s_n) - s_n| <= gamma_n sum |x_i|`` with ``gamma_n <= n eps``
  (Higham, *Accuracy and Stability of Numerical Algorithms*, 2nd ed., (4.4)).

Floats act as degenerate intervals.  Numpy arrays on the left of an operator
defer to :class:`Interval` (``__array_ufunc__ = None``).  The functions are
plain enough for :func:`sympy.lambdify` (see :data:`LAMBDIFY_MODULE`), which is
how :mod:`fuzzytrack.analysis.regions.candidates` evaluates the Lyapunov derivatives over boxes.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import reduce

import numpy as np
from numpy.typing import ArrayLike, NDArray

Array = NDArray[np.float64]

#: Absolute error bound assumed for numpy's float64 sin and cos on [-4 pi, 4 pi].
TRIG_ERROR = 2e-15
#: Relative error bound assumed for numpy's float64 arctan (16 ulp).
ATAN_RELATIVE_ERROR = 2.0**-48
#: An upper bound of pi (the float nearest pi is below it).
PI_UP = float(np.nextafter(np.pi, np.inf))
#: Slack on the test "an extremum of sin/cos lies inside the interval" [rad].
TRIG_CRITICAL_SLACK = 1e-12
_EPS = np.finfo(float).eps
_TWO_ULPS = 2.0**-51
_TINY = 2.0**-1073


def down(x: ArrayLike) -> Array:
    """A float at or below the next float below ``x`` (element-wise, finite ``x``).

    Computed as ``x - (|x| 2^-51 + 2^-1073)``: the subtrahend is at least two
    ulps of ``x`` (and twice the smallest subnormal), so even after rounding to
    nearest the result is at most ``np.nextafter(x, -inf)``; about twice as fast
    as ``np.nextafter``.
    """
    x = np.asarray(x, dtype=float)
    step = np.abs(x)
    step *= _TWO_ULPS
    step += _TINY
    return x - step


def up(x: ArrayLike) -> Array:
    """A float at or above the next float above ``x`` (see :func:`down`)."""
    x = np.asarray(x, dtype=float)
    step = np.abs(x)
    step *= _TWO_ULPS
    step += _TINY
    return x + step


@dataclass(frozen=True)
class Interval:
    """Intervals ``[lo, hi]``, element-wise over arrays of one shape.

    Parameters
    ----------
    lo, hi : array_like
        Lower and upper bounds, broadcast to one shape; ``lo <= hi`` is not
        checked (an operation on an empty interval gives garbage).
    """

    lo: Array
    hi: Array

    __array_ufunc__ = None  # numpy operands defer to the reflected operators

    def __post_init__(self) -> None:
        lo, hi = self.lo, self.hi
        if (
            type(lo) is np.ndarray
            and type(hi) is np.ndarray
            and lo.dtype == np.float64
            and hi.dtype == np.float64
            and lo.shape == hi.shape
        ):
            return  # already two float arrays of one shape (the common case, kept as is)
        lo, hi = np.broadcast_arrays(np.asarray(lo, float), np.asarray(hi, float))
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)

    # --- construction and inspection -------------------------------------------------

    @classmethod
    def point(cls, x: ArrayLike) -> Interval:
        """The degenerate interval ``[x, x]``."""
        x = np.asarray(x, dtype=float)
        return cls(x, x)

    @property
    def shape(self) -> tuple[int, ...]:
        return self.lo.shape

    @property
    def mid(self) -> Array:
        """Midpoints (rounded, not an enclosure)."""
        return 0.5 * (self.lo + self.hi)

    @property
    def width(self) -> Array:
        """``hi - lo`` (rounded up)."""
        return up(self.hi - self.lo)

    def contains(self, x: ArrayLike) -> NDArray[np.bool_]:
        """True where ``lo <= x <= hi``."""
        x = np.asarray(x, dtype=float)
        return (self.lo <= x) & (x <= self.hi)

    def __getitem__(self, key) -> Interval:
        return Interval(self.lo[key], self.hi[key])

    # --- arithmetic ----------------------------------------------------------------

    def __neg__(self) -> Interval:
        return Interval(-self.hi, -self.lo)

    def __add__(self, other: Interval | ArrayLike) -> Interval:
        o = as_interval(other)
        return Interval(down(self.lo + o.lo), up(self.hi + o.hi))

    __radd__ = __add__

    def __sub__(self, other: Interval | ArrayLike) -> Interval:
        o = as_interval(other)
        return Interval(down(self.lo - o.hi), up(self.hi - o.lo))

    def __rsub__(self, other: ArrayLike) -> Interval:
        return as_interval(other) - self

    def __mul__(self, other: Interval | ArrayLike) -> Interval:
        o = as_interval(other)
        products = (self.lo * o.lo, self.lo * o.hi, self.hi * o.lo, self.hi * o.hi)
        lo = np.minimum(np.minimum(products[0], products[1]), np.minimum(*products[2:]))
        hi = np.maximum(np.maximum(products[0], products[1]), np.maximum(*products[2:]))
        return Interval(down(lo), up(hi))

    __rmul__ = __mul__

    def __truediv__(self, other: Interval | ArrayLike) -> Interval:
        return self * reciprocal(as_interval(other))

    def __rtruediv__(self, other: ArrayLike) -> Interval:
        return as_interval(other) * reciprocal(self)

    def __pow__(self, n: int) -> Interval:
        if not float(n).is_integer():
            raise ValueError(f"only integer powers are supported, got {n!r}")
        n = int(n)
        if n < 0:
            return reciprocal(self**-n)
        if n == 0:
            return Interval.point(np.ones(self.shape))
        if n == 2:
            return sqr(self)
        out = self
        for _ in range(n - 1):
            out = out * self
        return out


def mul_nonneg(a: Interval, b: Interval | ArrayLike) -> Interval:
    """``a * b`` for non-negative ``a`` and ``b`` (two products instead of four)."""
    b = as_interval(b)
    return Interval(np.maximum(down(a.lo * b.lo), 0.0), up(a.hi * b.hi))


def scale(x: ArrayLike, a: Interval) -> Interval:
    """``x * a`` for a float array ``x`` of any sign and a non-negative interval ``a``."""
    x = np.asarray(x, dtype=float)
    neg = x < 0
    return Interval(down(x * np.where(neg, a.hi, a.lo)), up(x * np.where(neg, a.lo, a.hi)))


def as_interval(x: Interval | ArrayLike) -> Interval:
    """``x`` itself if it is an :class:`Interval`, else the point interval of ``x``."""
    return x if isinstance(x, Interval) else Interval.point(x)


def hull(a: Interval, b: Interval) -> Interval:
    """The smallest interval containing both (element-wise)."""
    return Interval(np.minimum(a.lo, b.lo), np.maximum(a.hi, b.hi))


def reciprocal(x: Interval) -> Interval:
    """``1 / x``; the whole real line where ``x`` contains 0."""
    straddles = (x.lo <= 0.0) & (x.hi >= 0.0)
    with np.errstate(divide="ignore", invalid="ignore"):
        lo = np.where(straddles, -np.inf, down(1.0 / x.hi))
        hi = np.where(straddles, np.inf, up(1.0 / x.lo))
    return Interval(lo, hi)


def sqr(x: Interval) -> Interval:
    """``x**2``, without the dependency loss of ``x * x`` (non-negative)."""
    a, b = x.lo * x.lo, x.hi * x.hi
    straddles = (x.lo <= 0.0) & (x.hi >= 0.0)
    lo = np.where(straddles, 0.0, down(np.minimum(a, b)))
    return Interval(np.maximum(lo, 0.0), up(np.maximum(a, b)))


def iabs(x: Interval) -> Interval:
    """``|x|`` (exact)."""
    straddles = (x.lo <= 0.0) & (x.hi >= 0.0)
    lo = np.where(straddles, 0.0, np.minimum(np.abs(x.lo), np.abs(x.hi)))
    return Interval(lo, np.maximum(np.abs(x.lo), np.abs(x.hi)))


def isqrt(x: Interval) -> Interval:
    """``sqrt(x)`` for ``x >= 0`` (negative parts are clipped to 0)."""
    return Interval(
        np.maximum(down(np.sqrt(np.maximum(x.lo, 0.0))), 0.0), up(np.sqrt(np.maximum(x.hi, 0.0)))
    )


def imin(*args: Interval | ArrayLike) -> Interval:
    """Element-wise minimum of two or more intervals (exact)."""
    xs = [as_interval(a) for a in args]
    return Interval(reduce(np.minimum, [x.lo for x in xs]), reduce(np.minimum, [x.hi for x in xs]))


def imax(*args: Interval | ArrayLike) -> Interval:
    """Element-wise maximum of two or more intervals (exact)."""
    xs = [as_interval(a) for a in args]
    return Interval(reduce(np.maximum, [x.lo for x in xs]), reduce(np.maximum, [x.hi for x in xs]))


def clip(x: Interval, lo: float, hi: float) -> Interval:
    """``min(max(x, lo), hi)``, a monotone map (exact)."""
    return Interval(np.clip(x.lo, lo, hi), np.clip(x.hi, lo, hi))


def _contains_critical(x: Interval, offset: float) -> NDArray[np.bool_]:
    """True where ``offset + 2 pi k`` may lie in ``x`` for some integer ``k``."""
    period = 2.0 * np.pi
    k = np.ceil((x.lo - TRIG_CRITICAL_SLACK - offset) / period)
    return offset + k * period <= x.hi + TRIG_CRITICAL_SLACK


def _trig(x: Interval, f, max_at: float, min_at: float) -> Interval:
    a, b = f(x.lo), f(x.hi)
    lo = np.minimum(a, b) - TRIG_ERROR
    hi = np.maximum(a, b) + TRIG_ERROR
    wide = (x.hi - x.lo) >= 2.0 * np.pi
    hi = np.where(wide | _contains_critical(x, max_at), 1.0, hi)
    lo = np.where(wide | _contains_critical(x, min_at), -1.0, lo)
    return Interval(np.clip(lo, -1.0, 1.0), np.clip(hi, -1.0, 1.0))


def isin(x: Interval) -> Interval:
    """``sin(x)``: endpoint values widened by :data:`TRIG_ERROR`, +-1 at interior extrema."""
    return _trig(x, np.sin, 0.5 * np.pi, -0.5 * np.pi)


def icos(x: Interval) -> Interval:
    """``cos(x)``: endpoint values widened by :data:`TRIG_ERROR`, +-1 at interior extrema."""
    return _trig(x, np.cos, 0.0, np.pi)


def _atan_widened(y: Array, sign: float) -> Array:
    """``y`` moved by :data:`ATAN_RELATIVE_ERROR` of its size (and a subnormal) along ``sign``."""
    return y + sign * (np.abs(y) * ATAN_RELATIVE_ERROR + _TINY)


def iatan(x: Interval) -> Interval:
    """``arctan(x)`` [rad]: monotone, its endpoint values widened by :data:`ATAN_RELATIVE_ERROR`.

    The result lies in ``[-pi/2, pi/2]`` (widened by the same error).
    """
    return Interval(_atan_widened(np.arctan(x.lo), -1.0), _atan_widened(np.arctan(x.hi), 1.0))


def iatan2(y: Interval, x: Interval) -> Interval:
    """The angle ``atan2(y, x)`` [rad] of the points of the boxes ``(x, y)``.

    ``arctan(y / x)`` where ``x > 0`` throughout (then it is the angle, in
    ``(-pi/2, pi/2)``); elsewhere the whole range ``[-pi, pi]`` of the angle.
    """
    right = x.lo > 0.0
    safe = Interval(np.where(right, x.lo, 1.0), np.where(right, x.hi, 1.0))
    angle = iatan(y / safe)
    return Interval(np.where(right, angle.lo, -PI_UP), np.where(right, angle.hi, PI_UP))


def _sum_error(x: Array, axis: int) -> Array:
    n = x.shape[axis]
    return 2.0 * n * _EPS * np.cumsum(np.abs(x), axis=axis)


def cumsum(x: Interval, axis: int = -1) -> Interval:
    """Running sums along ``axis``, each an enclosure of the exact running sum.

    Uses the recursive-summation bound ``gamma_n <= n eps`` (with a factor 2
    to cover the rounding of the bound itself), so the cost is two float
    cumulative sums per side.
    """
    lo = down(np.cumsum(x.lo, axis=axis) - _sum_error(x.lo, axis))
    hi = up(np.cumsum(x.hi, axis=axis) + _sum_error(x.hi, axis))
    return Interval(lo, hi)


#: Module mapping for ``sympy.lambdify(..., modules=[LAMBDIFY_MODULE])``.
LAMBDIFY_MODULE = {
    "sin": isin,
    "cos": icos,
    "Abs": iabs,
    "sqrt": isqrt,
    "Min": imin,
    "Max": imax,
}
