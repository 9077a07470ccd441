"""One conversion of results to plain JSON data, for every document fuzzytrack writes.

numpy scalars and arrays become Python numbers and lists, non-finite floats become
the strings ``"inf"``, ``"-inf"`` and ``"nan"`` (JSON has no such numbers), paths
become strings, tuples become lists and mapping keys become strings.  A typed
result with a ``to_dict()`` method is converted through it.
"""

from __future__ import annotations

import math
from pathlib import PurePath
from typing import Any

import numpy as np

__all__ = ["to_jsonable"]


def to_jsonable(value: Any) -> Any:
    """Plain JSON data (dict, list, str, int, float, bool, None) from ``value``.

    Parameters
    ----------
    value : Any
        Nested dicts, lists and tuples of numbers, numpy scalars and arrays,
        strings, paths, None, and objects with ``to_dict()``.

    Returns
    -------
    Any
        The same data in types :func:`json.dumps` writes with ``allow_nan=False``;
        anything else is returned as it is (and :func:`json.dumps` refuses it).
    """
    if hasattr(value, "to_dict") and callable(value.to_dict):
        return to_jsonable(value.to_dict())
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        v = float(value)
        return v if math.isfinite(v) else str(v)
    if isinstance(value, PurePath):
        return str(value)
    return value
