"""Tests of how a run ends (settled, converging, bounded, diverging) and of the run shares'
confidence interval, on hand-made batches with known answers."""

from __future__ import annotations

import numpy as np
import pytest
from fuzzytrack.analysis.simulation.convergence import classify_runs, longest_plateau
from fuzzytrack.analysis.simulation.stats import wilson_interval
from fuzzytrack.controller.errors import InputError

T = 0.05
D_S = 2.0
TOL = (0.2, 0.1)


def _batch(columns: list[np.ndarray], phis: list[np.ndarray] | None = None):
    d = np.stack(columns, axis=1)
    phi = np.zeros_like(d) if phis is None else np.stack(phis, axis=1)
    return d, phi


def test_a_run_that_settles_late_is_settled_with_its_settling_time():
    t = np.arange(801) * T  # 40 s, hold 4 s
    settled_early = np.full_like(t, D_S)
    late = np.where(t < 25.4, D_S + 2.0, D_S)  # at rest from 25.4 s on
    d, phi = _batch([settled_early, settled_early, late])
    ends = classify_runs(t, d, phi, D_S, TOL, hold=4.0)
    assert ends.classes.tolist() == ["settled"] * 3
    assert ends.settling_time[2] == pytest.approx(25.4)
    assert ends.time_to_band.tolist() == [0.0, 0.0, 0.0]


def test_a_slowly_converging_run_is_converging_not_diverging():
    t = np.arange(1201) * T  # 60 s, hold 6 s
    steady = np.full_like(t, D_S + 0.46)
    slow = D_S + 0.46 + 5.0 * np.exp(-0.05 * t)  # 0.25 m off the lag at 60 s
    d, phi = _batch([steady, steady, steady, slow])
    ends = classify_runs(t, d, phi, D_S, TOL, hold=6.0)
    assert ends.classes.tolist() == ["settled", "settled", "settled", "converging"]
    # the rate of the exponential, from means over halves that differ by one sample
    assert ends.rate[3] == pytest.approx(0.05, rel=0.01)
    # 0.249 m at the end, band 0.2 m: ln(0.249 / 0.2) / 0.05 s more
    assert ends.time_to_band[3] == pytest.approx(np.log(5 * np.exp(-3.0) / 0.2) / 0.05, rel=0.01)
    assert np.isinf(ends.settling_time[3])


def test_an_oscillating_run_is_bounded_and_a_growing_one_diverging():
    t = np.arange(1201) * T
    steady = np.full_like(t, D_S)
    oscillating = D_S + np.sin(2 * np.pi * t / 4.0)
    growing = D_S + 0.01 * np.exp(0.1 * t)
    d, phi = _batch([steady, steady, steady, oscillating, growing])
    ends = classify_runs(t, d, phi, D_S, TOL, hold=6.0)
    assert ends.classes.tolist()[3:] == ["bounded", "diverging"]
    assert ends.rate[4] == pytest.approx(-0.1, rel=0.01)
    assert np.isinf(ends.time_to_band[3:]).all()


def test_a_run_following_a_moving_steady_state_is_settled():
    t = np.arange(1501) * T  # 75 s; the common response still moves at the end
    response = D_S + 0.5 * np.sin(t / 5.0)
    d, phi = _batch([response, response, response + 0.01])
    ends = classify_runs(t, d, phi, D_S, TOL, hold=7.5)
    assert ends.classes.tolist() == ["settled"] * 3


def test_the_angle_counts_for_settling():
    t = np.arange(1201) * T
    steady = np.full_like(t, D_S)
    turning = np.where(t < 57.0, 0.9, 0.0)  # d at rest, phi off until 57 s
    d, phi = _batch([steady] * 4, [np.zeros_like(t)] * 3 + [turning])
    ends = classify_runs(t, d, phi, D_S, TOL, hold=6.0)
    assert ends.classes[3] != "settled"
    center, length = longest_plateau(t, phi[:, 3], 0.1)
    assert center == pytest.approx(0.9) and length == pytest.approx(56.95)


def test_longest_plateau_known_answer():
    t = np.arange(8) * 1.0
    phi = np.array([0.0, 1.0, 1.05, 1.1, 0.95, 2.0, 2.0, 0.0])
    center, length = longest_plateau(t, phi, 0.1)
    assert center == pytest.approx(1.025) and length == 3.0


@pytest.mark.parametrize(
    ("k", "n", "low", "high"),
    [
        (3, 12, 0.08894, 0.53231),
        (0, 12, 0.0, 0.24249),
        (12, 12, 0.75751, 1.0),
        (5, 10, 0.23659, 0.76341),
    ],
)
def test_wilson_interval_known_values(k, n, low, high):
    lo, hi = wilson_interval(k, n)
    assert lo == pytest.approx(low, abs=5e-5) and hi == pytest.approx(high, abs=5e-5)


@pytest.mark.parametrize(("k", "n", "word"), [(1, 0, "n = 0"), (5, 4, "successes = 5")])
def test_wilson_interval_refuses_bad_counts(k, n, word):
    with pytest.raises(InputError, match=word):
        wilson_interval(k, n)
