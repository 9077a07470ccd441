"""The sampled-data loop (20): its one-period map against the simulator, and its certificate."""

from __future__ import annotations

import math
from dataclasses import replace
from functools import cache

import numpy as np
import pytest
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import (
    COUNTEREXAMPLE,
    PROVEN,
    Boxes,
    certify,
    enclose_outputs,
)
from fuzzytrack.analysis.regions.interval import Interval
from fuzzytrack.analysis.regions.levels import band, default_domain
from fuzzytrack.analysis.regions.sampled_data import (
    SampledLoop,
    boundary_displacements,
    certify_sampled,
    check_period,
    delta_w,
    displacement_boxes,
    increments,
    limited_commands,
    one_period,
)
from fuzzytrack.analysis.simulation.simulate import simulate
from fuzzytrack.analysis.simulation.targets import FunctionTarget
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import saturate_wheels

RNG = np.random.default_rng(20)
BASE = default_config().controller
#: A wheel limit low enough to act on the default controller (its commands reach
#: (|V| + |Omega| l / 2) / r_w of about 16 rad/s).
LIMITED = replace(BASE, params=replace(BASE.params, wheel_speed_max=9.0))
LAM = 0.28
WIDTH = (1.0 / 64.0, 1.0 / 64.0)


def _candidate(model: str) -> Candidate:
    return Candidate("corrected", LAM, BASE.params, model)


@cache
def _sampled(model: str, T: float, limited: bool, width: tuple[float, float] = WIDTH):
    controller = LIMITED if limited else BASE
    return certify_sampled(
        controller, _candidate(model), default_domain(BASE), T, wheel_limit=True, min_width=width
    )


def _displacements(n: int, radius: float, model: str) -> tuple[np.ndarray, np.ndarray]:
    """Random admissible displacements, a third of them on the set's boundary."""
    if model == "disc":
        angle = RNG.uniform(-np.pi, np.pi, n)
        rho = radius * np.sqrt(RNG.uniform(0.0, 1.0, n))
        rho[: n // 3] = radius
        return rho * np.cos(angle), rho * np.sin(angle)
    w = RNG.uniform(-radius, radius, (2, n))
    w[0, : n // 3] = radius * RNG.choice([-1.0, 1.0], n // 3)
    return w[0], w[1]


@pytest.mark.parametrize("limited", [False, True])
def test_the_map_is_the_simulators_step(limited) -> None:
    T = 0.3
    source = LIMITED if limited else BASE
    controller = replace(source, params=replace(source.params, T=T))
    n = 200
    starts = np.column_stack(
        [RNG.uniform(-6, 6, n), RNG.uniform(-6, 6, n), RNG.uniform(-np.pi, np.pi, n)]
    )
    for _ in range(5):
        w = RNG.uniform(-1.0, 1.0, 2) * controller.params.nu_T * T / math.sqrt(2.0)
        p0 = RNG.uniform(-1.0, 1.0, 2)
        target = FunctionTarget(
            lambda t, p0=p0, w=w: p0 + (np.asarray(t)[..., None] / T) * w,
            max_speed=float(np.hypot(*w)) / T,
        )
        run = simulate(controller, target, starts, T)
        d, phi = run.d[0], run.phi[0]
        sight = starts[:, 2] + phi  # the line of sight's direction in the world frame
        w_par = w[0] * np.cos(sight) + w[1] * np.sin(sight)
        w_perp = -w[0] * np.sin(sight) + w[1] * np.cos(sight)
        d1, phi1 = one_period(d, phi, run.V[0], run.Omega[0], w_par, w_perp, T)
        np.testing.assert_allclose(d1, run.d[1], rtol=0, atol=1e-12)
        gap = np.angle(np.exp(1j * (phi1 - run.phi[1])))
        np.testing.assert_allclose(gap, 0.0, atol=1e-12)
    assert run.saturated.any() == limited


def test_increments_agree_with_the_wrapped_state_difference() -> None:
    d = RNG.uniform(0.3, 8.0, 500)
    phi = RNG.uniform(-np.pi, np.pi, 500)
    V, Omega = RNG.uniform(-1, 1, 500), RNG.uniform(-3, 3, 500)
    w_par, w_perp = RNG.uniform(-0.1, 0.1, (2, 500))
    dd, dp = increments(d, phi, V, Omega, w_par, w_perp, 0.1)
    d1, phi1 = one_period(d, phi, V, Omega, w_par, w_perp, 0.1)
    np.testing.assert_allclose(d + dd, d1, rtol=1e-14)
    cand = _candidate("disc")
    exact = cand.value(d1, phi1) - cand.value(d, phi)
    wrapped = np.angle(np.exp(1j * (phi + dp))) - phi
    np.testing.assert_allclose(delta_w(cand, d, phi, dd, wrapped), exact, atol=1e-12)
    # The unwrapped increment bounds the change from above.
    assert (delta_w(cand, d, phi, dd, dp) >= exact - 1e-12).all()


def test_the_wheel_limit_enclosure_contains_the_simulators_saturation() -> None:
    p = LIMITED.wheel_params
    n = 2000
    V0 = RNG.uniform(-1.2, 1.2, n)
    O0 = RNG.uniform(-4, 4, n)
    V = Interval(V0, V0 + RNG.uniform(0, 0.3, n))
    Omega = Interval(O0, O0 + RNG.uniform(0, 0.5, n))
    v_box, o_box = limited_commands(V, Omega, p)
    for _ in range(20):
        v = V.lo + RNG.uniform(0, 1, n) * (V.hi - V.lo)
        o = Omega.lo + RNG.uniform(0, 1, n) * (Omega.hi - Omega.lo)
        vs, os_, _ = saturate_wheels(v, o, p.r_w, p.l, p.wheel_speed_max)
        assert v_box.contains(vs).all() and o_box.contains(os_).all()
    # At points, the enclosure is the simulator's value to rounding.
    vs, os_, saturated = saturate_wheels(V0, O0, p.r_w, p.l, p.wheel_speed_max)
    vp, op = limited_commands(Interval.point(V0), Interval.point(O0), p)
    assert saturated.any()
    assert vp.contains(vs).all() and op.contains(os_).all()
    for box, value in ((vp, vs), (op, os_)):
        assert np.all(box.hi - box.lo <= 1e-13 * np.abs(value))


@pytest.mark.parametrize("model", ["disc", "box"])
def test_the_displacement_boxes_cover_the_admissible_set(model) -> None:
    w_par, w_perp = displacement_boxes(model, 0.05, 64)
    x, y = _displacements(5000, 0.05, model)
    inside = (w_par.lo[:, None] <= x) & (x <= w_par.hi[:, None])
    inside &= (w_perp.lo[:, None] <= y) & (y <= w_perp.hi[:, None])
    assert inside.any(axis=0).all()
    bx, by = boundary_displacements(model, 0.05)
    if model == "disc":
        np.testing.assert_allclose(np.hypot(bx, by)[:-1], 0.05)
    else:
        np.testing.assert_allclose(np.maximum(np.abs(bx), np.abs(by))[:-1], 0.05)


def _check_proven_boxes(cert, controller, model: str, T: float, n_points: int = 40) -> None:
    """The exact map decreases W at random points of proven boxes for random displacements."""
    proven = cert.boxes.take(cert.mask(PROVEN))
    pick = RNG.choice(len(proven), size=min(len(proven), 3000), replace=False)
    box = proven.take(pick)
    d = box.d.lo + RNG.uniform(0, 1, (n_points, pick.size)) * (box.d.hi - box.d.lo)
    phi = box.phi.lo + RNG.uniform(0, 1, (n_points, pick.size)) * (box.phi.hi - box.phi.lo)
    d, phi = d.ravel(), phi.ravel()
    V, Omega = controller.command(d, phi)  # saturated as the simulator saturates them
    p = controller.params
    assert saturate_wheels(V, Omega, p.r_w, p.l, p.wheel_speed_max * (1 - 1e-9))[2].any()
    w_par, w_perp = _displacements(d.size, controller.params.nu_T * T, model)
    dd, dp = increments(d, phi, V, Omega, w_par, w_perp, T)
    cand = cert.candidate
    wrapped = np.angle(np.exp(1j * (phi + dp))) - phi
    assert (delta_w(cand, d, phi, dd, wrapped) < 0.0).all()


@pytest.mark.parametrize(("model", "T"), [("disc", 0.2), ("box", 0.05), ("disc", 1.0)])
def test_proven_boxes_decrease_under_the_exact_map_with_saturated_wheels(model, T) -> None:
    sc = _sampled(model, T, True)
    assert sc.certificate.mask(PROVEN).any()
    _check_proven_boxes(sc.certificate, LIMITED, model, T)


def test_the_jump_bound_holds_and_the_ultimate_set_is_invariant() -> None:
    T = 0.2
    sc = _sampled("disc", T, True)
    assert sc.exists
    cand, m = sc.candidate, sc.ultimate_bound
    b = sc.certificate.levels.ultimate_bound
    # Random states of {W <= b*} (rejection sampling in its bounding band).
    r = band(cand, b)
    d = RNG.uniform(*r["d"], 200_000)
    phi = RNG.uniform(*r["phi"], 200_000)
    keep = cand.value(d, phi) <= b
    d, phi = d[keep], phi[keep]
    V, Omega = LIMITED.command(d, phi)
    w_par, w_perp = _displacements(d.size, LIMITED.params.nu_T * T, "disc")
    d1, phi1 = one_period(d, phi, V, Omega, w_par, w_perp, T)
    assert (cand.value(d1, phi1) <= sc.jump.bound).all()
    assert sc.jump.bound <= m < sc.roa_level
    assert sc.least_decrease > 0.0


def test_trajectories_from_the_region_reach_the_ultimate_bound() -> None:
    T = 0.2
    sc = _sampled("disc", T, True)
    cand, c, m = sc.candidate, sc.roa_level, sc.ultimate_bound
    r = band(cand, c)
    d = RNG.uniform(*r["d"], 20_000)
    phi = RNG.uniform(*r["phi"], 20_000)
    keep = cand.value(d, phi) < c
    d, phi = d[keep][:500], phi[keep][:500]
    # With a target running at nu_T across the line of sight, W never rises above
    # max(W(0), m): it decreases in the annulus and jumps at most to c_bar <= m.
    top = np.maximum(cand.value(d, phi), m)
    for _ in range(400):
        V, Omega = LIMITED.command(d, phi)
        radius = LIMITED.params.nu_T * T
        d, phi = one_period(d, phi, V, Omega, 0.0, radius * np.sign(phi), T)
        assert (cand.value(d, phi) <= top).all()


def test_the_sampled_band_tends_to_the_continuous_band() -> None:
    width = (1.0 / 128.0, 1.0 / 128.0)
    cand = _candidate("disc")
    dom = default_domain(BASE)
    cont = certify(BASE, cand, dom, min_width=width, levels_only=True).levels
    r_cont = band(cand, cont.ultimate_bound)["distance_error"]
    small = _sampled("disc", 1e-3, False, width).band()["distance_error"]
    large = _sampled("disc", 0.2, False, width).band()["distance_error"]
    assert abs(small - r_cont) <= 0.05 * r_cont
    assert abs(small - r_cont) < abs(large - r_cont)


def test_a_period_too_long_gives_no_certificate_and_real_counterexamples() -> None:
    T = 8.0
    sc = _sampled("disc", T, True)
    assert not sc.exists and sc.ultimate_bound is None and sc.band() is None
    bad = sc.certificate.counterexamples(limit=None)
    assert bad
    loop = SampledLoop(T)
    pts = np.array([[x["d"], x["phi"]] for x in bad])
    again = loop.at(LIMITED, sc.candidate, pts[:, 0], pts[:, 1])
    assert (again >= 0.0).all()
    # Each one: an admissible displacement along which W does not decrease.
    V, Omega = LIMITED.command(pts[:, 0], pts[:, 1])
    w_par, w_perp = boundary_displacements("disc", LIMITED.params.nu_T * T)
    dd, dp = increments(pts[:, :1], pts[:, 1:], V[:, None], Omega[:, None], w_par, w_perp, T)
    phi = pts[:, 1:]
    wrapped = np.angle(np.exp(1j * (phi + dp))) - phi
    worst = delta_w(sc.candidate, pts[:, :1], phi, dd, wrapped).max(axis=1)
    assert (worst >= 0.0).all()
    assert sc.certificate.mask(COUNTEREXAMPLE).any()


@pytest.mark.parametrize("T", [0.0, -0.05, math.nan, math.inf, "fast", None])
def test_bad_periods_are_refused_naming_T(T) -> None:
    with pytest.raises(ConfigError, match="T"):
        check_period(T)
    with pytest.raises(ConfigError, match="T"):
        certify_sampled(BASE, _candidate("disc"), default_domain(BASE), T)


def test_bad_sectors_are_refused() -> None:
    with pytest.raises(ConfigError, match="sectors"):
        SampledLoop(0.05, sectors=0)


def test_the_enclosure_bounds_the_point_values() -> None:
    loop = SampledLoop(0.3)
    cand = _candidate("disc")
    n = 400
    d0, p0 = RNG.uniform(0.5, 10.0, n), RNG.uniform(-np.pi, np.pi - 0.05, n)
    boxes = Boxes(Interval(d0, d0 + 0.02), Interval(p0, p0 + 0.02))
    enc = loop.enclose(LIMITED, cand, boxes, enclose_outputs(LIMITED, boxes))
    for _ in range(10):
        d = d0 + RNG.uniform(0, 0.02, n)
        phi = p0 + RNG.uniform(0, 0.02, n)
        value = loop.at(LIMITED, cand, d, phi)
        assert (value <= enc.hi).all()
