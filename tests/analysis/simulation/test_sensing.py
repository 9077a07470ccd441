"""Tests of fuzzytrack.analysis.simulation.sensing: (11), angle wrapping and the seeded noise
model."""

from __future__ import annotations

import numpy as np
import pytest
from fuzzytrack.analysis.simulation.sensing import (
    NoiseModel,
    relative_measurement,
    run_generators,
    wrap_angle,
)
from fuzzytrack.controller.errors import ConfigError


def test_wrap_angle_interval_is_half_open_at_minus_pi():
    a = np.array([0.0, np.pi, -np.pi, 3 * np.pi, -3 * np.pi, 2 * np.pi, 1.5 * np.pi, -0.1])
    w = wrap_angle(a)
    assert np.all(w > -np.pi) and np.all(w <= np.pi)
    assert w[1] == np.pi and w[2] == np.pi
    assert np.allclose(w, [0.0, np.pi, np.pi, np.pi, np.pi, 0.0, -0.5 * np.pi, -0.1])


def test_relative_measurement_eq11_and_sign_convention():
    # Robot at the origin heading +x; targets left, right, ahead, behind.
    state = np.zeros((1, 3))
    for target, d, phi in [
        ((0.0, 2.0), 2.0, np.pi / 2),  # on the left: phi > 0
        ((0.0, -2.0), 2.0, -np.pi / 2),  # on the right: phi < 0
        ((3.0, 0.0), 3.0, 0.0),
        ((-1.0, 0.0), 1.0, np.pi),  # behind: phi = pi, not -pi
    ]:
        dd, pp = relative_measurement(state, target)
        assert dd[0] == pytest.approx(d) and pp[0] == pytest.approx(phi)


def test_relative_measurement_heading_and_batch():
    state = np.array([[1.0, 1.0, np.pi / 2], [1.0, 1.0, -np.pi]])
    d, phi = relative_measurement(state, (1.0, 3.0))
    assert np.allclose(d, 2.0)
    # Heading +y faces the target; heading -x has it on the right.
    assert np.allclose(phi, [0.0, -np.pi / 2])
    d2, _ = relative_measurement(state, np.array([[1.0, 3.0], [4.0, 5.0]]))
    assert np.allclose(d2, [2.0, 5.0])


def test_same_seed_gives_bit_identical_noise():
    model = NoiseModel.relative(0.5)
    a = model.unit_noise(100, 7, seed=42)
    b = model.unit_noise(100, 7, seed=42)
    assert a.shape == (100, 7, 2)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, model.unit_noise(100, 7, seed=43))
    g1 = model.unit_noise(10, 3, np.random.default_rng(5))
    g2 = model.unit_noise(10, 3, np.random.default_rng(5))
    assert np.array_equal(g1, g2)
    ss = np.random.SeedSequence(9)
    assert np.array_equal(model.unit_noise(10, 3, ss), model.unit_noise(10, 3, ss))


def test_a_runs_noise_does_not_depend_on_the_batch():
    model = NoiseModel.relative(0.3)
    big = model.unit_noise(50, 10, seed=1)
    small = model.unit_noise(50, 3, seed=1)
    assert np.array_equal(big[:, :3], small)
    per_run = model.unit_noise(50, 2, seed=[11, 12])
    assert np.array_equal(per_run[:, 1], model.unit_noise(50, 1, seed=[12])[:, 0])


def test_runs_are_independent_streams():
    u = NoiseModel.relative(0.5).unit_noise(2000, 2, seed=0)
    assert abs(np.corrcoef(u[:, 0, 0], u[:, 1, 0])[0, 1]) < 0.1


def test_uniform_noise_amplitude_is_a_fraction_of_the_true_value():
    model = NoiseModel(0.5, 0.2)
    u = model.unit_noise(5000, 1, seed=3)[:, 0]
    d = np.full(5000, 4.0)
    phi = np.full(5000, -1.0)
    dm, pm = model.corrupt(d, phi, u)
    assert np.all(np.abs(dm - d) <= 0.5 * 4.0 + 1e-12)
    assert np.all(np.abs(pm - phi) <= 0.2 * 1.0 + 1e-12)
    # The bound is reached (uniform on the whole band), not just respected.
    assert np.abs(dm - d).max() > 0.49 * 4.0
    assert abs(np.mean(dm - d)) < 0.05


def test_gaussian_noise_and_clipping_at_zero():
    model = NoiseModel(2.0, 0.0, "gaussian")
    u = model.unit_noise(4000, 1, seed=0)[:, 0]
    assert 0.9 < u[:, 0].std() < 1.1
    dm, pm = model.corrupt(np.ones(4000), np.full(4000, 0.7), u)
    assert dm.min() == 0.0  # d + 2 d u < 0 for u < -1/2: clipped
    assert np.allclose(pm, 0.7, rtol=0, atol=1e-15)


def test_zero_noise_is_identity_and_phi_stays_wrapped():
    model = NoiseModel(0.0, 0.0)
    assert model.is_zero
    d, phi = np.array([1.0, 2.0]), np.array([3.0, -3.0])
    u = np.ones((2, 2))
    assert np.array_equal(model.corrupt(d, phi, u)[0], d)
    _, pm = NoiseModel(0.0, 0.5).corrupt(d, phi, u)
    assert np.all((pm > -np.pi) & (pm <= np.pi))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"fraction_d": -0.1}, "fraction_d"),
        ({"fraction_phi": np.nan}, "fraction_phi"),
        ({"distribution": "laplace"}, "distribution"),
    ],
)
def test_bad_noise_parameters(kwargs, match):
    with pytest.raises(ConfigError, match=match):
        NoiseModel(**kwargs)


def test_per_run_seed_count_must_match():
    with pytest.raises(ConfigError, match="2 per-run seeds given for 3 runs"):
        run_generators([1, 2], 3)
