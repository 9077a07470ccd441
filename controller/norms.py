"""T-norms and S-norms (FuzzyLite's ``TNorm`` / ``SNorm``), as small named objects.

Each norm has a binary form ``norm(a, b)`` and a reduction ``norm.reduce(a, axis)``
over one axis of an array of degrees, both element-wise over numpy arrays.

========  =======================  ===========================================
name      used for                 formula
========  =======================  ===========================================
min       AND, implication         ``min(a, b)``
prod      AND, implication         ``a * b``
max       OR, aggregation          ``max(a, b)``
probor    OR, aggregation          ``a + b - a * b``
sum       aggregation (MATLAB)     ``a + b`` (unbounded, as MATLAB's 'sum')
========  =======================  ===========================================
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from fuzzytrack.controller.errors import FisError
from numpy.typing import NDArray

__all__ = [
    "AGG_METHODS",
    "AND_METHODS",
    "IMP_METHODS",
    "OR_METHODS",
    "SNORMS",
    "TNORMS",
    "Norm",
    "lookup",
]

Array = NDArray[np.float64]


@dataclass(frozen=True)
class Norm:
    """A binary fuzzy operator with its reduction over an axis.

    Attributes
    ----------
    name : str
        MATLAB name (``"min"``, ``"probor"``, ...).
    binary : callable
        ``binary(a, b) -> array``, element-wise.
    reduce : callable
        ``reduce(a, axis) -> array``: the operator folded over ``axis``.
    """

    name: str
    binary: Callable[[Array, Array], Array]
    reduce: Callable[..., Array]

    def __call__(self, a: Array, b: Array) -> Array:
        return self.binary(a, b)


def _probor(a: Array, b: Array) -> Array:
    return a + b - a * b


def _probor_reduce(a: Array, axis: int) -> Array:
    return 1.0 - np.prod(1.0 - a, axis=axis)


TNORMS: dict[str, Norm] = {
    "min": Norm("min", np.minimum, np.min),
    "prod": Norm("prod", np.multiply, np.prod),
}

SNORMS: dict[str, Norm] = {
    "max": Norm("max", np.maximum, np.max),
    "probor": Norm("probor", _probor, _probor_reduce),
    "sum": Norm("sum", np.add, np.sum),
}

AND_METHODS = ("min", "prod")
OR_METHODS = ("max", "probor")
IMP_METHODS = ("min", "prod")
AGG_METHODS = ("max", "sum", "probor")


def lookup(table: dict[str, Norm], allowed: tuple[str, ...], name: str, role: str) -> Norm:
    """Return the norm ``name`` for ``role`` (e.g. ``"AndMethod"``) or raise a clear error.

    Parameters
    ----------
    table : dict of str to Norm
        The norms by name (:data:`TNORMS` or :data:`SNORMS`).
    allowed : tuple of str
        The names accepted for ``role``.
    name : str
        The name asked for.
    role : str
        The ``.fis`` key, for the error message.

    Returns
    -------
    Norm
        ``table[name]``.

    Raises
    ------
    FisError
        If ``name`` is not in ``allowed``.
    """
    if name not in allowed:
        raise FisError(f"{role} {name!r} is not supported (choose one of {', '.join(allowed)})")
    return table[name]
