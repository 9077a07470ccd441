"""Deciding whether two expressions are the same function.

:func:`compare` first tries rational rewrites (expand, cancel) of the
difference.  If that does not reach zero it evaluates the difference at random
rational points in 50-significant-digit arithmetic: a difference above
``1e-20`` (relative) at any point is a counterexample.  If every point gives a
difference below ``1e-40``, sympy's trigonometric simplification (``fu``, then
``simplify``) is asked for a proof; when it cannot reach zero, the agreement is
*shown only numerically* and :attr:`Comparison.method` says so.  Anything in
between is undecided.  Points are drawn from :data:`DOMAIN` (metres, radians, m/s) with a
fixed seed, so verdicts are reproducible.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction

import mpmath
import numpy as np
import sympy as sp
from fuzzytrack.proofs.symbols import (
    Delta_x,
    Delta_y,
    Omega,
    V,
    beta,
    d,
    d_x,
    d_y,
    phi,
    psi,
    theta,
    theta_T,
    to_text,
)

__all__ = [
    "Comparison",
    "at",
    "compare",
    "format_point",
    "sample",
]

#: Sampling ranges ``(low, high)`` of the symbols that need one; any other real
#: symbol is drawn from (-2, 2) and any other positive one from (1/10, 3).
DOMAIN: dict[sp.Symbol, tuple[Fraction, Fraction]] = {
    d: (Fraction(1, 10), Fraction(10)),
    phi: (Fraction(-3), Fraction(3)),
    psi: (Fraction(-3), Fraction(3)),
    theta: (Fraction(-3), Fraction(3)),
    theta_T: (Fraction(-3), Fraction(3)),
    beta: (Fraction(-3), Fraction(3)),
    V: (Fraction(-1), Fraction(2)),
    Omega: (Fraction(-2), Fraction(2)),
    Delta_x: (Fraction(-5), Fraction(5)),
    Delta_y: (Fraction(-5), Fraction(5)),
    d_x: (Fraction(-5), Fraction(5)),
    d_y: (Fraction(-5), Fraction(5)),
}

DIGITS = 50  #: significant digits of the numerical evaluation
ZERO = mpmath.mpf("1e-40")  #: relative size below which a difference counts as zero
NONZERO = mpmath.mpf("1e-20")  #: relative size above which it is a counterexample


@dataclass(frozen=True)
class Comparison:
    """The outcome of comparing ``a`` with ``b``.

    Attributes
    ----------
    equal : bool or None
        True if the same function, False if a counterexample was found, None if
        undecided.
    method : {"symbolic", "numeric"}
        How it was decided.
    difference : tuple of sympy.Expr
        ``a - b`` row by row, after simplification.
    n_points : int
        Number of random points evaluated (0 if decided symbolically).
    witness : dict or None
        A point where ``a != b`` (symbol -> rational value).
    """

    equal: bool | None
    method: str
    difference: tuple[sp.Expr, ...]
    n_points: int
    witness: dict[sp.Symbol, sp.Rational] | None

    def describe(self) -> str:
        """One sentence saying how the comparison was decided."""
        if self.equal and self.method == "symbolic":
            return "the difference simplifies to zero (sympy)"
        if self.equal:
            return (
                "shown only numerically: sympy did not simplify the difference to zero, but "
                f"it vanishes (below 1e-40) at {self.n_points} random rational points in "
                f"{DIGITS}-digit arithmetic"
            )
        if self.equal is None:
            return f"undecided after {self.n_points} random rational points"
        return "a counterexample exists"


def _cheap(expr: sp.Expr) -> sp.Expr:
    """Rational rewrites only: enough for most identities, and fast."""
    return sp.cancel(sp.expand(expr))


def _thorough(expr: sp.Expr) -> sp.Expr:
    """Trigonometric rewrites (Fu's algorithm), then sympy's ``simplify``."""
    expr = sp.fu(expr)
    return expr if expr == 0 else sp.simplify(expr)


def _rows(expr: sp.Basic | Sequence[sp.Basic]) -> tuple[sp.Basic, ...]:
    if isinstance(expr, sp.MatrixBase):
        return tuple(expr)
    if isinstance(expr, (tuple, list, sp.Tuple)):
        return tuple(expr)
    return (expr,)


def sample(
    symbols: Iterable[sp.Symbol],
    rng: np.random.Generator,
    domain: Mapping[sp.Symbol, tuple[Fraction, Fraction]] | None = None,
) -> dict[sp.Symbol, sp.Rational]:
    """A random rational point (denominator 997) for ``symbols``, within ``domain``.

    Parameters
    ----------
    symbols : iterable of sympy.Symbol
        The symbols to give values.
    rng : numpy.random.Generator
        The random source.
    domain : mapping of sympy.Symbol to (Fraction, Fraction), optional
        Interval of each symbol; :data:`DOMAIN` if None.  A symbol not in it is drawn
        in [1/10, 3] if positive, else in [-2, 2].

    Returns
    -------
    dict of sympy.Symbol to sympy.Rational
        The point.
    """
    domain = DOMAIN if domain is None else domain
    point = {}
    for s in sorted(symbols, key=sp.default_sort_key):
        if s in domain:
            lo, hi = domain[s]
        elif s.is_positive:
            lo, hi = Fraction(1, 10), Fraction(3)
        else:
            lo, hi = Fraction(-2), Fraction(2)
        q = 997
        point[s] = sp.Rational(int(rng.integers(int(lo * q) + 1, int(hi * q))), q)
    return point


def _evaluator(expr: sp.Basic, symbols: Sequence[sp.Symbol]):
    """``point -> |expr(point)|`` in mpmath arithmetic, compiled once."""
    f = sp.lambdify(list(symbols), sp.sympify(expr), modules="mpmath")

    def value(point: Mapping[sp.Symbol, sp.Rational]) -> mpmath.mpf:
        args = [mpmath.mpf(point[s].p) / point[s].q for s in symbols]
        return abs(mpmath.mpmathify(f(*args)))

    return value


def compare(
    a: sp.Basic | Sequence[sp.Basic],
    b: sp.Basic | Sequence[sp.Basic],
    *,
    domain: Mapping[sp.Symbol, tuple[Fraction, Fraction]] | None = None,
    n_points: int = 40,
    seed: int = 20270101,
) -> Comparison:
    """Decide whether ``a`` and ``b`` (expressions or rows of them) are equal.

    Parameters
    ----------
    a, b : sympy expression, or a matrix / tuple of them (compared row by row)
    domain : mapping, optional
        Sampling ranges overriding :data:`DOMAIN`.
    n_points : int
        Random points for the numerical fallback.
    seed : int
        Seed of the points.

    Returns
    -------
    Comparison
    """
    rows_a, rows_b = _rows(a), _rows(b)
    if len(rows_a) != len(rows_b):
        raise ValueError(f"cannot compare {len(rows_a)} rows with {len(rows_b)}")
    pairs = zip(rows_a, rows_b, strict=True)
    diffs = tuple(_cheap(sp.sympify(p) - sp.sympify(q)) for p, q in pairs)
    if all(diff == 0 for diff in diffs):
        return Comparison(True, "symbolic", diffs, 0, None)
    equal, witness = _numeric(rows_a, rows_b, diffs, domain, n_points, seed)
    if equal is False:
        return Comparison(False, "numeric", diffs, n_points, witness)
    diffs = tuple(diff if diff == 0 else _thorough(diff) for diff in diffs)
    if all(diff == 0 for diff in diffs):
        return Comparison(True, "symbolic", diffs, 0, None)
    return Comparison(equal, "numeric", diffs, n_points, None)


def _numeric(
    rows_a: Sequence[sp.Basic],
    rows_b: Sequence[sp.Basic],
    diffs: Sequence[sp.Expr],
    domain: Mapping[sp.Symbol, tuple[Fraction, Fraction]] | None,
    n_points: int,
    seed: int,
) -> tuple[bool | None, dict[sp.Symbol, sp.Rational] | None]:
    """Evaluate the non-zero rows at random points: (equal?, counterexample)."""
    rng = np.random.default_rng(seed)
    rows = [(p, q, diff) for p, q, diff in zip(rows_a, rows_b, diffs, strict=True) if diff != 0]
    free = sorted(
        set().union(*(sp.sympify(e).free_symbols for row in rows for e in row)),
        key=sp.default_sort_key,
    )
    evaluators = [tuple(_evaluator(e, free) for e in row) for row in rows]
    decided = True
    with mpmath.workdps(DIGITS):
        for _ in range(n_points):
            point = sample(free, rng, domain)
            for size_a, size_b, gap in evaluators:
                relative = gap(point) / (1 + size_a(point) + size_b(point))
                if relative > NONZERO:
                    return False, point
                if relative > ZERO:
                    decided = False
    return (True if decided else None), None


def at(expr: sp.Basic, point: Mapping[sp.Symbol, sp.Basic]) -> sp.Basic:
    """``expr`` evaluated exactly at ``point`` and simplified (rows kept as a tuple).

    Parameters
    ----------
    expr : sympy.Basic
        An expression, or a tuple of rows.
    point : mapping of sympy.Symbol to sympy.Basic
        Exact values of its symbols.

    Returns
    -------
    sympy.Basic or tuple of sympy.Basic
        The value (one per row for a tuple).
    """
    rows = _rows(expr)
    values = tuple(sp.nsimplify(sp.simplify(sp.sympify(r).subs(point))) for r in rows)
    return values if len(values) > 1 else values[0]


def format_point(point: Mapping[sp.Symbol, sp.Basic]) -> str:
    """``name = value, ...`` in sympy's plain-text notation, sorted by name.

    Parameters
    ----------
    point : mapping of sympy.Symbol to sympy.Basic
        Values of symbols.

    Returns
    -------
    str
        The point on one line.
    """
    items = sorted(point.items(), key=lambda kv: kv[0].name)
    return ", ".join(f"{s.name} = {to_text(v)}" for s, v in items)
