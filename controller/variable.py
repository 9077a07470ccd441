"""Linguistic terms and variables (FuzzyLite's ``Term`` and ``Variable``).

A :class:`Term` is a named membership function; a :class:`Variable` is a named
universe ``[lo, hi]`` with its terms.  Both validate themselves on construction,
so an invalid system cannot be built.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.membership import SHAPES, validate_shape
from fuzzytrack.controller.textfile import excerpt, names
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "Term",
    "Variable",
]


@dataclass(frozen=True)
class Term:
    """A linguistic term: a name and a MATLAB membership function.

    Parameters
    ----------
    name : str
        The label (``"near"``).
    shape : str
        MATLAB membership-function name, a key of :data:`fuzzytrack.controller.membership.SHAPES`.
    params : tuple of float
        Parameters in MATLAB order, in the units of the variable's universe.
    """

    name: str
    shape: str
    params: tuple[float, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", tuple(float(p) for p in self.params))
        if self.shape not in SHAPES:
            raise FisError(
                f"term {excerpt(self.name)}: unknown membership function {excerpt(self.shape)} "
                f"(known: {', '.join(SHAPES)})"
            )
        validate_shape(self.shape, self.params, f"term {excerpt(self.name)}")

    def membership(self, x: ArrayLike) -> NDArray[np.float64]:
        """Membership degree of ``x`` (any shape) in this term, in [0, 1]."""
        return SHAPES[self.shape].function(x, *self.params)

    @property
    def is_piecewise_linear(self) -> bool:
        """True for ``trimf`` and ``trapmf``, whose aggregate the engine integrates exactly."""
        return SHAPES[self.shape].knots is not None

    def knots(self) -> tuple[list[float], list[float]]:
        """Breakpoints ``(xs, ys)`` of a piecewise-linear term (0 outside ``[xs[0], xs[-1]]``)."""
        knots = SHAPES[self.shape].knots
        if knots is None:
            raise FisError(f"term {excerpt(self.name)}: {self.shape} is not piecewise linear")
        return knots(*self.params)


@dataclass(frozen=True)
class Variable:
    """A linguistic variable: a universe ``[lo, hi]`` and its terms.

    Parameters
    ----------
    name : str
        Variable name (``"d"``).
    lo, hi : float
        The universe of discourse, ``lo < hi``, finite.
    terms : tuple of Term
        At least one term; names must be unique.
    """

    name: str
    lo: float
    hi: float
    terms: tuple[Term, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "terms", tuple(self.terms))
        lo, hi = float(self.lo), float(self.hi)
        object.__setattr__(self, "lo", lo)
        object.__setattr__(self, "hi", hi)
        if not (np.isfinite(lo) and np.isfinite(hi)):
            raise FisError(f"variable {excerpt(self.name)}: range [{lo}, {hi}] must be finite")
        if not math.isfinite(hi - lo):
            raise FisError(
                f"variable {excerpt(self.name)}: range [{lo}, {hi}] is wider than the "
                "largest float (its width overflows)"
            )
        if not lo < hi:
            raise FisError(
                f"variable {excerpt(self.name)}: range [{lo}, {hi}] is empty or inverted "
                "(need lo < hi)"
            )
        if not self.terms:
            raise FisError(f"variable {excerpt(self.name)}: has no terms")
        seen: set[str] = set()
        repeated: set[str] = set()
        for term in self.terms:
            (repeated if term.name in seen else seen).add(term.name)
        if repeated:
            shown = f"[{names(sorted(repeated), quote=True)}]"
            raise FisError(f"variable {excerpt(self.name)}: duplicate term names {shown}")

    def term_index(self, name: str) -> int:
        """0-based index of the term called ``name``.

        Raises
        ------
        FisError
            If the variable has no such term.
        """
        for i, term in enumerate(self.terms):
            if term.name == name:
                return i
        known = names(t.name for t in self.terms)
        raise FisError(
            f"variable {excerpt(self.name)} has no term {excerpt(name)} (terms: {known})"
        )
