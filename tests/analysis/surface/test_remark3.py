"""Tests of fuzzytrack.analysis.surface.remark3: Remark 3's epsilon with a constant gain."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.analysis.surface.gain import fit_gain, fit_residuals, gain_grid, zero_slope
from fuzzytrack.analysis.surface.remark3 import (
    PAPER_K,
    approximation_error,
    minimax_gain,
    remark3_error,
)
from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import InputError


def pairwise_optimum(phi: np.ndarray, omega: np.ndarray) -> float:
    """min over k of max |omega - k phi| by LP duality, from every pair of nodes (O(N^2)).

    Each node admits the k of an interval ``[a - t c, a + t c]`` (``a = omega/phi``,
    ``c = 1/|phi|``); all intervals meet iff ``t >= (a_i - a_j) / (c_i + c_j)`` for
    every pair, and nodes at ``phi = 0`` need ``t >= |omega|``.
    """
    zero = phi == 0
    a, c = omega[~zero] / phi[~zero], 1.0 / np.abs(phi[~zero])
    pairs = (a[:, None] - a[None, :]) / (c[:, None] + c[None, :])
    return float(max(pairs.max(), np.abs(omega[zero]).max(initial=0.0)))


@pytest.mark.parametrize("seed", range(6))
def test_the_minimax_matches_brute_force_on_synthetic_surfaces(seed: int) -> None:
    rng = np.random.default_rng(seed)
    d, phi = np.meshgrid(np.linspace(0.5, 10, 9), np.linspace(-math.pi, math.pi, 13))
    # a saturating law with a distance-dependent gain: not of the form k phi
    omega = np.tanh(rng.uniform(0.3, 2.0) * phi / d) + rng.normal(0.0, 0.05, phi.shape)
    k, eps = minimax_gain(phi, omega)
    assert eps == pytest.approx(pairwise_optimum(phi.ravel(), omega.ravel()), rel=1e-12)
    assert eps == pytest.approx(approximation_error(phi, omega, k), rel=1e-12)
    ks = np.linspace(k - 1.0, k + 1.0, 4001)
    brute = np.array([approximation_error(phi, omega, x) for x in ks])
    assert eps <= brute.min() + 1e-12  # no k of the dense scan does better
    assert brute.min() - eps <= (ks[1] - ks[0]) * np.abs(phi).max()


def test_a_flat_optimum_is_the_value_of_a_node_at_phi_zero() -> None:
    phi = np.array([-1.0, 0.0, 1.0])
    omega = np.array([-1.0, 5.0, 1.0])
    k, eps = minimax_gain(phi, omega)
    assert eps == 5.0 and approximation_error(phi, omega, k) == 5.0
    assert -4.0 <= k <= 6.0  # |omega_i - k phi_i| <= 5 at phi = +-1


def test_an_exact_linear_law_has_no_error() -> None:
    phi = np.linspace(-3, 3, 11)
    k, eps = minimax_gain(phi, 0.7 * phi)
    assert k == pytest.approx(0.7, abs=1e-12) and eps == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize(
    ("phi", "omega", "why"),
    [
        ([0.0, 0.0], [1.0, 2.0], "not determined"),
        ([1.0], [1.0, 2.0], "differ in size"),
        ([], [], "empty"),
        ([1.0, 2.0], [1.0, np.nan], "finite"),
    ],
)
def test_bad_input_names_the_reason(phi, omega, why) -> None:
    with pytest.raises(InputError, match=why):
        minimax_gain(phi, omega)


@pytest.fixture(scope="module")
def paper_surface():
    ctl = default_config().controller
    return sample_surface(ctl, *default_grid(ctl, 41, 73))  # 0.5 m, 5 deg


def test_the_papers_controller_is_far_from_any_constant_gain(paper_surface) -> None:
    r = remark3_error(paper_surface)
    _, P = paper_surface.mesh()
    ks = np.linspace(0.0, 2.0, 2001)
    brute = np.array([approximation_error(P, paper_surface.omega, x) for x in ks])
    best = int(np.argmin(brute))
    assert r.epsilon <= brute[best] + 1e-12
    assert abs(r.k_best - ks[best]) <= 2e-3
    assert brute[best] - r.epsilon <= 1e-3 * math.pi
    assert approximation_error(P, paper_surface.omega, r.k_best) == pytest.approx(r.epsilon)
    # the worst node is where the saturated law leaves the line k phi furthest
    i = np.argmin(np.abs(paper_surface.d - r.at[0]))
    j = np.argmin(np.abs(paper_surface.phi - r.at[1]))
    assert abs(paper_surface.omega[i, j] - r.k_best * r.at[1]) == pytest.approx(r.epsilon)
    assert r.paper_k is PAPER_K is None and r.epsilon_at_paper_k is None
    assert r.n_nodes == paper_surface.omega.size and r.grid == (41, 73)


def test_remark3_epsilon_is_not_the_spline_fit_error() -> None:
    ctl = default_config().controller
    surface = sample_surface(ctl, *default_grid(ctl, 101, 181))  # the quick report's grid
    k = gain_grid(surface, zero_slope(ctl, surface.d))
    fit = fit_residuals(fit_gain(surface, k), surface, k)
    r = remark3_error(surface)
    # a varying gain follows the surface; a constant one cannot
    assert r.epsilon > 3 * fit.omega_max


def test_a_paper_gain_gives_its_own_error(paper_surface) -> None:
    r = remark3_error(paper_surface, paper_k=1.0)
    _, P = paper_surface.mesh()
    assert r.epsilon_at_paper_k == approximation_error(P, paper_surface.omega, 1.0)
    assert r.epsilon_at_paper_k >= r.epsilon
