"""How each simulated run ends: settled, still converging, bounded, or diverging.

A run is judged on what it shows, not on a fixed window:

``settled``
    its state ``(d, phi)`` stays within ``d_tol`` and ``phi_tol`` of its end state
    (the mean over the last ``hold`` seconds, if the run is at rest there: its mean
    moves by at most a tenth of the band between the two halves of that time), or
    of the runs' common steady state (below; it moves with the target), from its
    settling time on, and that time is at least ``hold`` before the end (a run that
    settles late is settled; its settling time says when).
``converging``
    not settled, but its deviation from the runs' common steady state (the
    pointwise median of ``d`` and ``phi`` over the runs of the batch) shrinks over
    the last quarter of the run: its mean over the last eighth is below 90 % of its
    mean over the eighth before.  Its decay rate and the time it would still need
    to enter the band at that rate are given.
``diverging``
    not settled, that mean grows by more than 10 %, and the deviation ends above
    its largest value over the first half of the run.
``bounded``
    not settled, and neither: bounded but not settling (e.g. an oscillation about
    the common steady state).

The deviation is the larger of ``|d - d_ref| / d_tol`` and ``|phi - phi_ref| /
phi_tol``.  With fewer than three runs there is no common steady state; the
reference is then the rest point ``(d_s, 0)``.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np
from fuzzytrack.analysis.simulation.sensing import wrap_angle
from numpy.typing import NDArray

Array = NDArray[np.float64]

__all__ = [
    "CLASSES",
    "Convergence",
    "classify_runs",
    "entry_time",
    "longest_plateau",
    "steady_reference",
]

#: The classes of a run's end, in the order reports list them.
CLASSES = ("settled", "converging", "bounded", "diverging")

#: Relative change of the deviation's envelope that counts as shrinking or growing.
TREND = 0.1


@dataclass(frozen=True)
class Convergence:
    """The end of each run of a batch of ``N`` runs.

    Attributes
    ----------
    classes : ndarray of str, shape (N,)
        One of :data:`CLASSES` per run.
    settling_time : ndarray, shape (N,)
        When a settled run entered the band of its end state or of the common steady
        state for good [s]; ``inf`` otherwise.
    rate : ndarray, shape (N,)
        Exponential decay rate of the deviation from the common steady state over the
        last quarter of the run, from its means over the two eighths [1/s] (negative:
        growing); NaN for settled runs.
    time_to_band : ndarray, shape (N,)
        For a converging run, the time it would still need at that rate to enter the
        band [s] (0 if it is inside at the end, but not yet for ``hold``); 0 for a
        settled run; ``inf`` for a bounded or diverging one.
    plateau : ndarray, shape (N,)
        For a run that is not settled, the centre of the longest stretch during which
        ``phi`` stays within ``phi_tol`` of one value [rad]; NaN for settled runs.
    plateau_time : ndarray, shape (N,)
        The length of that stretch [s]; NaN for settled runs.
    """

    classes: NDArray[np.str_]
    settling_time: Array
    rate: Array
    time_to_band: Array
    plateau: Array
    plateau_time: Array


def steady_reference(d: Array, phi: Array, d_s: float) -> tuple[Array, Array]:
    """The runs' common steady state: the pointwise median over the runs.

    Parameters
    ----------
    d, phi : ndarray, shape (K+1, N)
        Distance [m] and line-of-sight angle [rad] of each run.
    d_s : float
        Safe distance [m]: with fewer than three runs the reference is ``(d_s, 0)``.

    Returns
    -------
    (ndarray, ndarray), each shape (K+1, 1)
        ``d_ref`` [m] and ``phi_ref`` [rad].
    """
    if d.shape[1] < 3:
        return np.full((d.shape[0], 1), float(d_s)), np.zeros((d.shape[0], 1))
    return np.median(d, axis=1, keepdims=True), np.median(phi, axis=1, keepdims=True)


def _deviation(d: Array, phi: Array, d_ref: Array, phi_ref: Array, tol: tuple) -> Array:
    """The larger of the scaled distance and angle deviations, shape (K+1, N)."""
    return np.maximum(np.abs(d - d_ref) / tol[0], np.abs(wrap_angle(phi - phi_ref)) / tol[1])


def entry_time(t: Array, inside: NDArray[np.bool_]) -> Array:
    """The first time after which ``inside`` holds at every later sample.

    Parameters
    ----------
    t : ndarray, shape (K+1,)
        Sample times [s].
    inside : ndarray of bool, shape (K+1, N)
        Whether each run is inside its band at each sample.

    Returns
    -------
    ndarray, shape (N,)
        That time [s]; ``inf`` if the last sample is outside.
    """
    n = len(t)
    outside = ~inside
    last_out = np.where(outside.any(axis=0), n - 1 - np.argmax(outside[::-1], axis=0), -1)
    entry = last_out + 1
    return np.where(entry < n, t[np.minimum(entry, n - 1)], np.inf)


def _at_rest(t: Array, d: Array, phi: Array, hold: float, tol: tuple) -> NDArray[np.bool_]:
    """Whether each run's mean state moves by at most :data:`TREND` of the band between
    the two halves of the last ``hold`` seconds (a slow drift inside the band is not rest)."""
    first = (t >= t[-1] - hold - 1e-9) & (t < t[-1] - hold / 2.0)
    second = t >= t[-1] - hold / 2.0 - 1e-9
    drift = (
        np.abs(d[second].mean(axis=0) - d[first].mean(axis=0)) / tol[0],
        np.abs(wrap_angle(phi[second].mean(axis=0) - phi[first].mean(axis=0))) / tol[1],
    )
    return np.maximum(*drift) <= TREND


def longest_plateau(t: Array, phi: Array, half_width: float) -> tuple[float, float]:
    """The longest stretch of one run during which ``phi`` stays within a band.

    Parameters
    ----------
    t : ndarray, shape (K+1,)
        Sample times [s].
    phi : ndarray, shape (K+1,)
        Line-of-sight angle of the run [rad].
    half_width : float
        Half the width of the band [rad]: ``max - min <= 2 half_width`` on the stretch.

    Returns
    -------
    (float, float)
        The stretch's centre ``(max + min) / 2`` [rad] and its length [s].
    """
    low: deque[int] = deque()
    high: deque[int] = deque()
    start, best = 0, (0, 0)
    for k, value in enumerate(phi):
        while low and phi[low[-1]] >= value:
            low.pop()
        while high and phi[high[-1]] <= value:
            high.pop()
        low.append(k)
        high.append(k)
        while phi[high[0]] - phi[low[0]] > 2.0 * half_width:
            start += 1
            if low[0] < start:
                low.popleft()
            if high[0] < start:
                high.popleft()
        if k - start > best[1] - best[0]:
            best = (start, k)
    stretch = phi[best[0] : best[1] + 1]
    return 0.5 * float(stretch.max() + stretch.min()), float(t[best[1]] - t[best[0]])


def classify_runs(
    t: Array, d: Array, phi: Array, d_s: float, tol: tuple[float, float], hold: float
) -> Convergence:
    """Settled, converging, bounded or diverging: each run of a batch.

    Parameters
    ----------
    t : ndarray, shape (K+1,)
        Sample times [s].
    d, phi : ndarray, shape (K+1, N)
        True distance [m] and line-of-sight angle [rad].
    d_s : float
        Safe distance [m] (the reference of batches of fewer than three runs).
    tol : (float, float)
        The band: ``d_tol`` [m] and ``phi_tol`` [rad], both > 0.
    hold : float
        How long a run must stay in the band of its end state to count as settled [s];
        also the length of the end-state average.

    Returns
    -------
    Convergence
    """
    end = t >= t[-1] - hold - 1e-9
    d_end, phi_end = d[end].mean(axis=0), phi[end].mean(axis=0)
    own = _deviation(d, phi, d_end, phi_end, tol)
    rest = _at_rest(t, d, phi, hold, tol)
    d_ref, phi_ref = steady_reference(d, phi, d_s)
    common = _deviation(d, phi, d_ref, phi_ref, tol)
    entry = np.minimum(
        np.where(rest, entry_time(t, own <= 1.0), np.inf), entry_time(t, common <= 1.0)
    )
    settled = entry <= t[-1] - hold + 1e-9
    tail = 2.5 * hold
    first = (t >= t[-1] - tail - 1e-9) & (t < t[-1] - tail / 2.0)
    second = t >= t[-1] - tail / 2.0 - 1e-9
    m1, m2 = common[first].mean(axis=0), common[second].mean(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        rate = np.log(m1 / m2) / (tail / 2.0)
    converging = ~settled & (m2 < (1.0 - TREND) * m1)
    early = common[t <= t[-1] / 2.0].max(axis=0)
    diverging = ~settled & (m2 > (1.0 + TREND) * m1) & (common[-1] > early)
    classes = np.where(
        settled,
        "settled",
        np.where(converging, "converging", np.where(diverging, "diverging", "bounded")),
    )
    with np.errstate(divide="ignore", invalid="ignore"):
        needed = np.log(np.maximum(common[-1], 1.0)) / rate
    time_to_band = np.where(settled, 0.0, np.where(converging, needed, np.inf))
    plateau = np.full(d.shape[1], np.nan)
    plateau_time = np.full(d.shape[1], np.nan)
    for i in np.flatnonzero(~settled):
        plateau[i], plateau_time[i] = longest_plateau(t, phi[:, i], tol[1])
    return Convergence(
        classes=classes.astype(str),
        settling_time=np.where(settled, entry, np.inf),
        rate=np.where(settled, np.nan, rate),
        time_to_band=time_to_band,
        plateau=plateau,
        plateau_time=plateau_time,
    )
