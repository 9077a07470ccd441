"""The Lyapunov candidates: numpy against proofs, intervals against samples, CasADi."""

from __future__ import annotations

import numpy as np
import pytest
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.interval import Interval
from fuzzytrack.analysis.surface.lyapunov_maps import worst_case
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.proofs import callables as pc

PARAMS = default_config().params
RNG = np.random.default_rng(2)


def _points(n=500):
    return RNG.uniform(0.1, 20, n), RNG.uniform(-np.pi, np.pi, n), RNG.normal(size=n)


@pytest.mark.parametrize("model", ["box", "disc"])
def test_corrected_derivative_is_the_proofs_callable(model) -> None:
    d, phi, om = _points()
    c = Candidate("corrected", 0.7, PARAMS, model)
    p = PARAMS
    want = pc.corrected_vdot_worst(
        d, phi, om, lam=0.7, d_s=p.d_s, nu_R=p.nu_R, nu_T=p.nu_T, b=p.b, disturbance=model
    )
    assert np.array_equal(c.vdot(d, phi, om), want)


@pytest.mark.parametrize("model", ["box", "disc"])
def test_paper_worst_case_matches_an_independent_supremum(model) -> None:
    d, phi, om = _points()
    V = default_config().controller.velocity(d, phi)
    want = worst_case(
        lambda w_r, w_t: pc.paper_vdot(d, phi, V, om, w_r, w_t, lam=0.4), PARAMS.nu_T, model
    )
    got = Candidate("paper", 0.4, PARAMS, model).vdot(d, phi, om)
    assert np.allclose(got, want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("name", ["corrected", "paper"])
@pytest.mark.parametrize("model", ["box", "disc"])
def test_box_enclosures_contain_every_sample(name, model) -> None:
    c = Candidate(name, 0.3, PARAMS, model)
    n = 400
    d0, p0, o0 = RNG.uniform(0.1, 8, n), RNG.uniform(-np.pi, np.pi, n), RNG.normal(size=n)
    wd, wp, wo = RNG.uniform(0, 0.5, n), RNG.uniform(0, 0.5, n), RNG.uniform(0, 0.3, n)
    D, P, Om = Interval(d0, d0 + wd), Interval(p0, p0 + wp), Interval(o0, o0 + wo)
    vr, wr = c.vdot_range(D, P, Om), c.value_range(D, P)
    for _ in range(30):
        u = RNG.uniform(size=(3, n))
        d, phi, om = d0 + u[0] * wd, p0 + u[1] * wp, o0 + u[2] * wo
        assert np.all(vr.contains(c.vdot(d, phi, om)))
        assert np.all(wr.contains(c.value(d, phi)))
    # degenerate boxes: tight
    point = c.vdot_range(Interval.point(d0), Interval.point(p0), Interval.point(o0))
    assert np.all(point.contains(c.vdot(d0, p0, o0)))
    assert np.max(point.hi - point.lo) < 1e-10


def test_value_range_is_exact_at_the_extremes() -> None:
    c = Candidate("corrected", 2.0, PARAMS)
    r = c.value_range(Interval(1.0, 2.5), Interval(-0.2, 0.1))
    assert r.lo == pytest.approx(0.0, abs=1e-15)
    assert r.hi == pytest.approx(0.02 + 1.0 * 1.0, rel=1e-12)


def test_casadi_functions_agree_with_numpy() -> None:
    for name in ("corrected", "paper"):
        c = Candidate(name, 0.9, PARAMS, "disc")
        f, g = c.casadi_vdot(), c.casadi_value()
        for d, phi, om in zip(*_points(20), strict=True):
            assert float(f(d, phi, om)) == pytest.approx(float(c.vdot(d, phi, om)), abs=1e-12)
            assert float(g(d, phi)) == pytest.approx(float(c.value(d, phi)), abs=1e-12)


def test_minimum_and_bad_arguments() -> None:
    assert Candidate("corrected", 1.0, PARAMS).minimum == (PARAMS.d_s, 0.0)
    assert Candidate("paper", 1.0, PARAMS).minimum == (0.0, 0.0)
    with pytest.raises(ConfigError, match="candidate"):
        Candidate("other", 1.0, PARAMS)
    with pytest.raises(ConfigError, match="lambda"):
        Candidate("corrected", -1.0, PARAMS)
    with pytest.raises(ConfigError, match="disturbance"):
        Candidate("corrected", 1.0, PARAMS, "ball")
