"""Per-run performance metrics of a simulated batch, and their aggregates.

All metrics use the *true* distance and angle (not the measured ones), on the
sample grid ``t[k] = k T``.  ``e = d - d_s`` is the distance error.  The
settling window is the time ``t_w`` after which a run is judged at steady
state (default: the second half of the horizon).

================================  =====  ==========================================
metric                            unit   definition
================================  =====  ==========================================
``final_distance_error``          m      ``|e|`` at the last sample
``rms_distance_error``            m      RMS of ``e`` over ``t >= t_w``
``max_distance_error``            m      max ``|e|`` over ``t >= t_w``
``mean_distance_offset``          m      mean of ``e`` over ``t >= t_w`` (signed)
``settling_time``                 s      first time after which ``|e| <= tol`` for
                                         good (``inf``: never)
``settling_time_steady``          s      first time after which the state stays within
                                         ``tol`` and ``phi_tol`` of its end state (mean
                                         over the last ``hold``), if at least ``hold``
                                         before the end (``inf``: not settled; see
                                         :mod:`~fuzzytrack.analysis.simulation.convergence`)
``min_distance``                  m      min ``d`` over the run
``started_inside``                -      ``d(0) < d_s - v_tol``
``safe_distance_violated``        -      ``d < d_s - v_tol`` after the robot first
                                         reached ``d >= d_s - v_tol`` (a start
                                         inside the safe distance is not counted
                                         until the robot has backed out)
``violation_depth``               m      max of ``d_s - d`` over that part (0: none)
``violation_time``                s      time spent at ``d < d_s - v_tol`` in it
``steady_state_abs_phi``          rad    mean ``|phi|`` over ``t >= t_w``
``steady_state_abs_phi_max``      rad    max ``|phi|`` over ``t >= t_w``
``final_abs_phi``                 rad    ``|phi|`` at the last sample
``steady_rate``                   1/s    decay rate of the deviation from the runs'
                                         common steady state at the end (NaN: settled)
``time_to_band``                  s      time a converging run still needs at that
                                         rate (0: settled; ``inf``: not converging)
``phi_plateau``                   rad    centre of the longest stretch with ``phi``
                                         within ``phi_tol`` of one value (NaN: settled)
``phi_plateau_time``              s      its length (NaN: settled)
``effort_omega``                  rad    ``int |Omega| dt``
``effort_wheels``                 rad    ``int (|omega_L| + |omega_R|) dt``
``time_saturated``                s      time the wheel-speed limit was active
``time_at_max_speed``             s      time with ``|V| >= nu_R`` (speed rule at its limit)
================================  =====  ==========================================

``convergence`` (not a number, so not in :data:`METRICS`) is each run's class,
``"settled"``, ``"converging"``, ``"bounded"`` or ``"diverging"``
(:func:`~fuzzytrack.analysis.simulation.convergence.classify_runs`); its aggregate is
the count of each class.

Commands are held over a period, so integrals of commands are exact sums
``T * sum``; time fractions are ``T`` times the count of periods.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from fuzzytrack.analysis.simulation.convergence import CLASSES, classify_runs, entry_time
from fuzzytrack.analysis.simulation.simulate import Trajectories
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: Metric names, in table order.
METRICS = (
    "final_distance_error",
    "rms_distance_error",
    "max_distance_error",
    "mean_distance_offset",
    "settling_time",
    "settling_time_steady",
    "min_distance",
    "started_inside",
    "safe_distance_violated",
    "violation_depth",
    "violation_time",
    "steady_state_abs_phi",
    "steady_state_abs_phi_max",
    "final_abs_phi",
    "steady_rate",
    "time_to_band",
    "phi_plateau",
    "phi_plateau_time",
    "effort_omega",
    "effort_wheels",
    "time_saturated",
    "time_at_max_speed",
)

#: Boolean metrics (aggregated as the fraction of runs where they hold).
FLAGS = ("started_inside", "safe_distance_violated")


@dataclass(frozen=True)
class MetricOptions:
    """Thresholds of the metrics.

    Attributes
    ----------
    window : float, optional
        Settling window ``t_w`` [s]; default half the horizon.
    settle_tol : float, optional
        Band for the settling times [m]; default ``0.1 d_s``.
    violation_tol : float
        Slack below ``d_s`` that is not a violation [m] (round-off), default 1 mm.
    phi_tol : float
        Band of ``phi`` for settling [rad], default 0.1 rad (5.7 deg).
    hold : float, optional
        How long a run must stay in its band to count as settled [s]; default a tenth
        of the horizon.
    """

    window: float | None = None
    settle_tol: float | None = None
    violation_tol: float = 1e-3
    phi_tol: float = 0.1
    hold: float | None = None


def settling_time(t: Array, error: Array, tol: float) -> Array:
    """First time after which ``|error| <= tol`` holds at every later sample.

    Parameters
    ----------
    t : ndarray, shape (K+1,)
    error : ndarray, shape (K+1, N)
    tol : float

    Returns
    -------
    ndarray, shape (N,)
        ``t`` of that sample; ``inf`` if the last sample is outside the band.
    """
    return entry_time(t, np.abs(error) <= tol)


def violations(
    t: Array, d: Array, d_s: float, tol: float
) -> tuple[NDArray[np.bool_], Array, Array]:
    """Safe-distance violations after the robot first reached ``d >= d_s - tol``.

    Parameters
    ----------
    t : ndarray, shape (K+1,)
    d : ndarray, shape (K+1, N)
        True distance [m].
    d_s, tol : float
        Safe distance and slack [m].

    Returns
    -------
    violated : ndarray of bool, shape (N,)
    depth : ndarray, shape (N,)
        Largest ``d_s - d`` while violated [m] (0 if never).
    duration : ndarray, shape (N,)
        Time spent violated [s], counted per sample interval ``T``.
    """
    T = t[1] - t[0] if len(t) > 1 else 0.0
    reached = np.maximum.accumulate(d >= d_s - tol, axis=0)
    inside = reached & (d < d_s - tol)
    depth = np.max(np.where(inside, d_s - d, 0.0), axis=0)
    return inside.any(axis=0), depth, T * inside[:-1].sum(axis=0)


def _window_mask(t: Array, window: float) -> NDArray[np.bool_]:
    mask = t >= window - 1e-9
    if not mask.any():
        mask[-1] = True
    return mask


def compute_metrics(result: Trajectories, options: MetricOptions | None = None) -> dict:
    """Every metric of :data:`METRICS` for each run.

    Parameters
    ----------
    result : Trajectories
    options : MetricOptions, optional

    Returns
    -------
    dict
        ``name -> ndarray (N,)`` (bool for :data:`FLAGS`), ``"convergence"`` (N,) the
        class of each run, plus ``"window"``, ``"settle_tol"``, ``"phi_tol"`` and
        ``"hold"``: the thresholds used.
    """
    opts = options or MetricOptions()
    p = result.params
    t, d, phi = result.t, result.d, result.phi
    T = p.T
    window = opts.window if opts.window is not None else t[-1] / 2.0
    tol = opts.settle_tol if opts.settle_tol is not None else 0.1 * p.d_s
    hold = opts.hold if opts.hold is not None else t[-1] / 10.0
    error = d - p.d_s
    w = _window_mask(t, window)
    ends = classify_runs(t, d, phi, p.d_s, (tol, opts.phi_tol), hold)
    violated, depth, v_time = violations(t, d, p.d_s, opts.violation_tol)
    return {
        "final_distance_error": np.abs(error[-1]),
        "rms_distance_error": np.sqrt(np.mean(error[w] ** 2, axis=0)),
        "max_distance_error": np.max(np.abs(error[w]), axis=0),
        "mean_distance_offset": error[w].mean(axis=0),
        "settling_time": settling_time(t, error, tol),
        "settling_time_steady": ends.settling_time,
        "min_distance": d.min(axis=0),
        "started_inside": d[0] < p.d_s - opts.violation_tol,
        "safe_distance_violated": violated,
        "violation_depth": depth,
        "violation_time": v_time,
        "steady_state_abs_phi": np.abs(phi[w]).mean(axis=0),
        "steady_state_abs_phi_max": np.abs(phi[w]).max(axis=0),
        "final_abs_phi": np.abs(phi[-1]),
        "steady_rate": ends.rate,
        "time_to_band": ends.time_to_band,
        "phi_plateau": ends.plateau,
        "phi_plateau_time": ends.plateau_time,
        "effort_omega": T * np.abs(result.Omega).sum(axis=0),
        "effort_wheels": T * (np.abs(result.omega_L) + np.abs(result.omega_R)).sum(axis=0),
        "time_saturated": T * result.saturated.sum(axis=0),
        "time_at_max_speed": T * (np.abs(result.V) >= p.nu_R * (1.0 - 1e-12)).sum(axis=0),
        "convergence": ends.classes,
        "window": float(window),
        "settle_tol": float(tol),
        "phi_tol": float(opts.phi_tol),
        "hold": float(hold),
    }


def _plain(value) -> float | bool | None:
    """A JSON-ready scalar: ``None`` for ``inf``/``NaN``."""
    if isinstance(value, bool | np.bool_):
        return bool(value)
    value = float(value)
    return value if math.isfinite(value) else None


def records(metrics: dict) -> list[dict]:
    """One plain dict per run (JSON-ready; ``inf`` becomes ``None``), with its class.

    Parameters
    ----------
    metrics : dict
        :func:`compute_metrics`.

    Returns
    -------
    list of dict
        ``{metric: float, bool or None, ..., "convergence": str}`` per run.
    """
    n = len(metrics[METRICS[0]])
    return [
        {name: _plain(metrics[name][i]) for name in METRICS}
        | {"convergence": str(metrics["convergence"][i])}
        for i in range(n)
    ]


def aggregate(metrics: dict) -> dict:
    """Statistics over the runs of each metric (JSON-ready).

    Flags give ``{"fraction": ...}``; numbers give ``mean``, ``median``, ``p95``
    and ``max`` over the finite values and ``n_finite`` (runs that, e.g., never
    settled are not finite); ``convergence`` gives the number of runs of each class
    of :data:`~fuzzytrack.analysis.simulation.convergence.CLASSES`.

    Parameters
    ----------
    metrics : dict
        :func:`compute_metrics`.

    Returns
    -------
    dict
        ``{"n_runs": N, metric: statistics, ..., "convergence": {class: count}}``.
    """
    classes = np.asarray(metrics["convergence"])
    out: dict = {
        "n_runs": len(metrics[METRICS[0]]),
        "convergence": {c: int((classes == c).sum()) for c in CLASSES},
    }
    for name in METRICS:
        values = np.asarray(metrics[name])
        if name in FLAGS:
            out[name] = {"fraction": float(values.mean())}
            continue
        finite = values[np.isfinite(values)]
        stats = {"n_finite": int(finite.size)}
        if finite.size:
            stats |= {
                "mean": float(finite.mean()),
                "median": float(np.median(finite)),
                "p95": float(np.percentile(finite, 95)),
                "max": float(finite.max()),
            }
        out[name] = stats
    return out
