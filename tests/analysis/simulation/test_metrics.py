"""Tests of fuzzytrack.analysis.simulation.metrics on hand-made trajectories with known answers."""

from __future__ import annotations

import json

import numpy as np
import pytest
from fuzzytrack.analysis.simulation.metrics import (
    FLAGS,
    METRICS,
    MetricOptions,
    aggregate,
    compute_metrics,
    records,
    settling_time,
    violations,
)
from fuzzytrack.analysis.simulation.simulate import Trajectories
from fuzzytrack.controller.tracking import TrackingParams

T = 0.1
PARAMS = TrackingParams(d_s=2.0, nu_R=1.0, T=T, wheel_speed_max=10.0)


def trajectories(d, phi=None, V=None, Omega=None, wheels=None, saturated=None):
    """A Trajectories holding the given (K+1, N) distances and (K, N) commands."""
    d = np.asarray(d, dtype=float)
    n1, n = d.shape
    zeros = np.zeros((n1 - 1, n))
    wl, wr = wheels if wheels is not None else (zeros, zeros)
    return Trajectories(
        t=np.arange(n1) * T,
        state=np.zeros((n1, n, 3)),
        target=np.zeros((n1, 2)),
        target_velocity=np.zeros((n1, 2)),
        d=d,
        phi=np.zeros_like(d) if phi is None else np.asarray(phi, float),
        d_measured=d[:-1],
        phi_measured=zeros,
        V=zeros if V is None else np.asarray(V, float),
        Omega=zeros if Omega is None else np.asarray(Omega, float),
        omega_L=wl,
        omega_R=wr,
        saturated=np.zeros((n1 - 1, n), bool) if saturated is None else saturated,
        params=PARAMS,
        method="euler",
    )


def test_settling_time_known_answers():
    t = np.arange(11) * 1.0
    err = np.array(
        [
            [5, 3, 1, 0.5, 0.1, 0, 0, 0, 0, 0, 0],  # inside from t = 4 on
            [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0],  # always inside: 0
            [0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1],  # leaves at the end: never
            [0, 2, 0, 0, 0, 0, 3, 0, 0, 0, 0],  # last excursion at t = 6
        ]
    ).T
    assert settling_time(t, err, 0.2).tolist() == [4.0, 0.0, np.inf, 7.0]


def test_violations_count_only_after_reaching_the_safe_distance():
    t = np.arange(8) * 0.5
    d = np.array(
        [
            [3.0, 2.5, 2.0, 1.7, 1.8, 2.1, 2.2, 2.2],  # dips 0.3 m for 2 samples (1 s)
            [1.0, 1.5, 1.9, 2.1, 2.2, 2.2, 2.2, 2.2],  # starts inside, backs out: no violation
            [1.0, 1.2, 2.05, 1.5, 2.3, 2.3, 2.3, 1.9],  # backs out, then two dips
            [3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 1.0],  # only the last sample: depth, no time
        ]
    ).T
    violated, depth, duration = violations(t, d, 2.0, 1e-3)
    assert violated.tolist() == [True, False, True, True]
    assert np.allclose(depth, [0.3, 0.0, 0.5, 1.0])
    assert np.allclose(duration, [1.0, 0.0, 0.5, 0.0])


def test_compute_metrics_on_a_hand_made_batch():
    k = 101  # 10 s
    t = np.arange(k) * T
    run0 = np.where(t < 2.0, 4.0, 2.0)  # settles at 2 s, exact afterwards
    run1 = np.full(k, 2.5)  # constant offset 0.5 m
    run2 = 2.0 + 0.3 * np.sin(2 * np.pi * t / 0.4)  # samples 2, 2.3, 2, 1.7, ...
    d = np.stack([run0, run1, run2], axis=1)
    phi = np.stack([np.zeros(k), np.full(k, -0.2), np.full(k, 0.1)], axis=1)
    Omega = np.full((k - 1, 3), -0.5)
    V = np.zeros((k - 1, 3))
    V[:30, 1] = 1.0  # 3 s at nu_R
    saturated = np.zeros((k - 1, 3), bool)
    saturated[:15, 2] = True  # 1.5 s
    wheels = (np.full((k - 1, 3), 2.0), np.full((k - 1, 3), -3.0))
    m = compute_metrics(
        trajectories(d, phi, V, Omega, wheels, saturated),
        MetricOptions(window=5.0, settle_tol=0.1),
    )
    assert m["window"] == 5.0 and m["settle_tol"] == 0.1
    assert np.allclose(m["final_distance_error"], [0.0, 0.5, 0.0], atol=1e-12)
    assert np.allclose(m["rms_distance_error"][:2], [0.0, 0.5])
    assert m["rms_distance_error"][2] == pytest.approx(0.3 / np.sqrt(2), rel=0.02)
    assert np.allclose(m["mean_distance_offset"][:2], [0.0, 0.5])
    assert m["settling_time"].tolist()[:2] == [2.0, np.inf]
    assert m["settling_time_steady"][1] == 0.0  # steady at 2.5 m from the start
    assert np.allclose(m["min_distance"], [2.0, 2.5, 1.7])
    assert m["safe_distance_violated"].tolist() == [False, False, True]
    assert m["violation_depth"][2] == pytest.approx(0.3)
    assert m["violation_time"][2] == pytest.approx(2.5)  # one sample in four
    assert np.allclose(m["steady_state_abs_phi"], [0.0, 0.2, 0.1])
    assert np.allclose(m["effort_omega"], 0.5 * 10.0)
    assert np.allclose(m["effort_wheels"], 5.0 * 10.0)
    assert np.allclose(m["time_saturated"], [0.0, 0.0, 1.5])
    assert np.allclose(m["time_at_max_speed"], [0.0, 3.0, 0.0])


def test_default_window_is_the_second_half_and_tol_a_tenth_of_d_s():
    m = compute_metrics(trajectories(np.full((21, 1), 2.0)))
    assert m["window"] == pytest.approx(1.0)
    assert m["settle_tol"] == pytest.approx(0.2)


def test_records_and_aggregate_are_json_ready():
    d = np.stack([np.full(11, 2.0), np.full(11, 2.5), np.linspace(1.0, 3.0, 11)], axis=1)
    m = compute_metrics(trajectories(d), MetricOptions(settle_tol=0.1))
    rec = records(m)
    assert len(rec) == 3 and set(rec[0]) == set(METRICS) | {"convergence"}
    assert rec[1]["settling_time"] is None  # inf -> null
    agg = aggregate(m)
    assert agg["n_runs"] == 3
    assert agg["settling_time"]["n_finite"] == 1
    assert agg["settling_time"]["median"] == 0.0
    assert agg["started_inside"] == {"fraction": pytest.approx(1 / 3)}
    assert agg["final_distance_error"]["max"] == pytest.approx(1.0)
    assert set(FLAGS) <= set(METRICS)
    json.dumps({"runs": rec, "aggregates": agg}, allow_nan=False)
