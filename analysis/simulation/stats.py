"""Confidence intervals for shares of simulated runs.

A share such as "3 of 12 runs violate the safe distance" is a binomial proportion
estimated from few runs; :func:`wilson_interval` gives its 95 % interval (Wilson's
score interval, which stays inside [0, 1] and is not degenerate at 0/n or n/n).
"""

from __future__ import annotations

import math

from fuzzytrack.controller.errors import InputError

__all__ = ["Z_95", "wilson_interval"]

#: The standard normal quantile of a two-sided 95 % interval.
Z_95 = 1.959963984540054


def wilson_interval(successes: int, n: int, z: float = Z_95) -> tuple[float, float]:
    """Wilson's score interval of a binomial proportion ``successes / n``.

    Parameters
    ----------
    successes : int
        Runs where the event happened, ``0 <= successes <= n``.
    n : int
        Runs, ``>= 1``.
    z : float
        Normal quantile of the interval (default :data:`Z_95`, a 95 % interval).

    Returns
    -------
    (float, float)
        Lower and upper bound of the proportion, in [0, 1] (3/12 -> about
        (0.0889, 0.5323)); exactly 0 for no success and 1 for all.

    Raises
    ------
    InputError
        If ``n < 1`` or ``successes`` is not in ``[0, n]``.
    """
    if n < 1:
        raise InputError(f"the number of runs must be >= 1, got n = {n}")
    if not 0 <= successes <= n:
        raise InputError(f"successes = {successes} must lie in [0, n = {n}]")
    p = successes / n
    q = z * z / n
    centre = (p + q / 2.0) / (1.0 + q)
    half = z * math.sqrt(p * (1.0 - p) / n + q / (4.0 * n)) / (1.0 + q)
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)
    return low, high
