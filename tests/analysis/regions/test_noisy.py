"""The certificate under bounded measurement errors: zero noise, soundness, monotonicity, input."""

from __future__ import annotations

import math
from functools import cache
from itertools import pairwise

import numpy as np
import pytest
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import PROVEN, Boxes, certify
from fuzzytrack.analysis.regions.interval import Interval
from fuzzytrack.analysis.regions.levels import default_domain
from fuzzytrack.analysis.regions.noisy import (
    MeasurementError,
    NoisyDecrease,
    certify_noisy,
    certify_sampled_noisy,
    extreme_measurements,
    measured_outputs,
    noise_curve,
    noisy_vdot,
)
from fuzzytrack.analysis.regions.sampled_data import (
    SampledLoop,
    certify_sampled,
    delta_w,
    increments,
)
from fuzzytrack.analysis.simulation.sensing import NoiseModel, wrap_angle
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from region_toys import fuzzy_speed_controller

RNG = np.random.default_rng(31)
BASE = default_config().controller
#: lambda [1/m^2] per target model, near the certified tier's on the default controller.
LAM = {"box": 0.36, "disc": 0.84}
WIDTH = (1.0 / 16.0, 1.0 / 16.0)
ERRORS = {
    "relative": MeasurementError.relative(0.1),
    "absolute": MeasurementError.absolute(0.05, 0.02),
    "both": MeasurementError(0.05, 0.1, 0.02, 0.01),
}
#: Errors whose angle ranges wrap past +-pi, up to the whole circle.
WIDE = (MeasurementError.relative(0.5), MeasurementError.absolute(0.3, 4.0))


def _candidate(model: str) -> Candidate:
    return Candidate("corrected", LAM[model], BASE.params, model)


@cache
def _noisy(name: str, model: str, speed: bool = False):
    controller = fuzzy_speed_controller() if speed else BASE
    return certify_noisy(
        controller, _candidate(model), default_domain(BASE), ERRORS[name], min_width=WIDTH
    )


def _random_boxes(n: int, d_range=(0.05, 6.0), phi_range=(-math.pi, math.pi)) -> Boxes:
    d0 = RNG.uniform(*d_range, n)
    p0 = RNG.uniform(*phi_range, n)
    d1 = np.minimum(d0 + RNG.uniform(0.0, 0.3, n), d_range[1])
    p1 = np.minimum(p0 + RNG.uniform(0.0, 0.3, n), phi_range[1])
    return Boxes(Interval(d0, d1), Interval(p0, p1))


def _inside(boxes: Boxes, n_per: int) -> tuple[np.ndarray, np.ndarray]:
    """Random points of the boxes, with the corners among them, shape (N, n_per)."""
    u = RNG.uniform(0.0, 1.0, (2, len(boxes), n_per))
    u[:, :, :4] = np.array([[0, 0, 1, 1], [0, 1, 0, 1]])[:, None, :]
    d = boxes.d.lo[:, None] + u[0] * (boxes.d.hi - boxes.d.lo)[:, None]
    phi = boxes.phi.lo[:, None] + u[1] * (boxes.phi.hi - boxes.phi.lo)[:, None]
    return d, phi


def _measurements(error: MeasurementError, d: np.ndarray, phi: np.ndarray):
    """Random admissible measurements, the extreme errors in the first third."""
    u = RNG.uniform(-1.0, 1.0, (2, *d.shape))
    third = d.shape[-1] // 3
    u[:, ..., :third] = RNG.choice([-1.0, 1.0], (2, *d.shape[:-1], third))
    d_m = np.maximum(d + u[0] * error.bound_d(d), 0.0)
    phi_m = np.pi - np.mod(np.pi - (phi + u[1] * error.bound_phi(phi)), 2.0 * np.pi)
    return d_m, phi_m


# --- zero noise -----------------------------------------------------------------------------


@pytest.mark.parametrize("model", ["box", "disc"])
@pytest.mark.parametrize("levels_only", [False, True])
def test_zero_noise_reproduces_certify(model, levels_only) -> None:
    cand, domain = _candidate(model), default_domain(BASE)
    plain = certify(BASE, cand, domain, min_width=WIDTH, levels_only=levels_only)
    noisy = certify_noisy(
        BASE, cand, domain, MeasurementError(), min_width=WIDTH, levels_only=levels_only
    )
    assert (noisy.status == plain.status).all()
    for a, b in ((noisy.vdot, plain.vdot), (noisy.boxes.d, plain.boxes.d)):
        np.testing.assert_array_equal(a.lo, b.lo)
        np.testing.assert_array_equal(a.hi, b.hi)
    np.testing.assert_array_equal(noisy.point_vdot, plain.point_vdot)
    assert noisy.levels == plain.levels
    # The box model needs finer boxes than these for a certificate; the disc has one.
    assert plain.levels.exists == (model == "disc")


def test_zero_noise_reproduces_the_sampled_loop() -> None:
    cand, domain = _candidate("disc"), default_domain(BASE)
    loop = SampledLoop(0.1)
    plain = certify(BASE, cand, domain, min_width=WIDTH, decrease=loop)
    noisy = certify_noisy(BASE, cand, domain, MeasurementError(), inner=loop, min_width=WIDTH)
    assert (noisy.status == plain.status).all()
    np.testing.assert_array_equal(noisy.vdot.hi, plain.vdot.hi)
    assert noisy.levels == plain.levels


def test_zero_noise_reproduces_the_sampled_certificate() -> None:
    cand, domain = _candidate("disc"), default_domain(BASE)
    plain = certify_sampled(BASE, cand, domain, 0.1, min_width=WIDTH)
    noisy = certify_sampled_noisy(BASE, cand, domain, MeasurementError(), 0.1, min_width=WIDTH)
    assert plain.jump is not None  # the levels exist, so the jump bound is compared
    assert noisy.certificate.levels == plain.certificate.levels
    assert noisy.jump == plain.jump
    assert noisy.least_decrease == plain.least_decrease


# --- the measured set ---------------------------------------------------------------------


@pytest.mark.parametrize("error", [*ERRORS.values(), *WIDE])
def test_the_measured_box_holds_every_measurement(error) -> None:
    boxes = _random_boxes(400, phi_range=(-math.pi, math.pi))
    d, phi = _inside(boxes, 30)
    d_m, phi_m = _measurements(error, d, phi)
    main, extra, wraps = error.measured_angle(boxes.phi)
    dm_box = error.measured_distance(boxes.d)
    assert dm_box.contains(d_m.T).T.all()
    in_main = main.contains(phi_m.T).T
    in_extra = extra.contains(phi_m.T).T & wraps[:, None]
    assert (in_main | in_extra).all()
    if error in WIDE:
        assert wraps.any() or ((main.lo == -math.pi).all() and (main.hi == math.pi).all())


def test_the_simulators_noise_lies_in_the_measured_box() -> None:
    model = NoiseModel.relative(0.3)
    error = MeasurementError.relative(0.3)
    boxes = _random_boxes(300)
    d, phi = _inside(boxes, 20)
    unit = RNG.uniform(-1.0, 1.0, (d.size, 2))
    d_m, phi_m = model.corrupt(d.ravel(), phi.ravel(), unit)
    main, extra, wraps = error.measured_angle(boxes.phi)
    rows = np.repeat(np.arange(len(boxes)), 20)
    assert error.measured_distance(boxes.d)[rows].contains(d_m).all()
    assert (main[rows].contains(phi_m) | (extra[rows].contains(phi_m) & wraps[rows])).all()


def test_the_measured_boxes_grow_with_the_amplitude() -> None:
    boxes = _random_boxes(500)
    unit = MeasurementError(1.0, 1.0, 0.1, 0.1)
    previous = None
    for scale in (0.0, 0.05, 0.1, 0.3, 0.5):
        error = unit.scaled(scale)
        d = error.measured_distance(boxes.d)
        main, _, wraps = error.measured_angle(boxes.phi)
        if previous is not None:
            d0, main0, wraps0 = previous
            assert ((d.lo <= d0.lo) & (d.hi >= d0.hi)).all()
            still = ~wraps & ~wraps0
            assert ((main.lo <= main0.lo) & (main.hi >= main0.hi))[still].all()
        previous = (d, main, wraps)


@pytest.mark.parametrize("speed", [False, True])
@pytest.mark.parametrize("error", [*ERRORS.values(), *WIDE])
def test_the_output_enclosures_hold_at_every_measurement(error, speed) -> None:
    controller = fuzzy_speed_controller() if speed else BASE
    boxes = _random_boxes(300)
    outputs = measured_outputs(controller, error, boxes)
    d, phi = _inside(boxes, 12)
    d_m, phi_m = _measurements(error, d, phi)
    values = controller.values(d_m, phi_m)
    fired = values.fired  # the enclosures cover the points where a rule fires
    assert outputs.omega.contains(values.omega.T).T[fired].all()
    assert fired.any()
    if outputs.velocity is not None:
        assert outputs.velocity.contains(values.velocity.T).T[fired].all()


# --- soundness of the certificate -------------------------------------------------------------


@pytest.mark.parametrize("speed", [False, True])
@pytest.mark.parametrize("name", list(ERRORS))
def test_proven_boxes_decrease_at_every_measurement(name, speed) -> None:
    controller = fuzzy_speed_controller() if speed else BASE
    cert = _noisy(name, "disc", speed)
    cand, error = cert.candidate, ERRORS[name]
    proven = cert.boxes.take(cert.mask(PROVEN))
    assert len(proven) > 100
    pick = proven.take(RNG.choice(len(proven), min(len(proven), 1500), replace=False))
    d, phi = _inside(pick, 24)
    d_m, phi_m = _measurements(error, d, phi)
    assert (noisy_vdot(controller, cand, d, phi, d_m, phi_m) < 0.0).all()
    # The extreme errors too.
    d_x, phi_x = extreme_measurements(error, d, phi)
    assert (noisy_vdot(controller, cand, d[..., None], phi[..., None], d_x, phi_x) < 0.0).all()


def test_the_sampled_loop_decreases_at_every_measurement() -> None:
    T, error = 0.1, ERRORS["relative"]
    cand = _candidate("disc")
    sampled = certify_sampled_noisy(BASE, cand, default_domain(BASE), error, T, min_width=WIDTH)
    cert = sampled.certificate
    proven = cert.boxes.take(cert.mask(PROVEN))
    assert len(proven) > 100
    pick = proven.take(RNG.choice(len(proven), min(len(proven), 1000), replace=False))
    d, phi = _inside(pick, 16)
    d_m, phi_m = _measurements(error, d, phi)
    V, Omega = BASE.command(d_m, phi_m)
    radius = cand.params.nu_T * T
    angle = RNG.uniform(-np.pi, np.pi, d.shape)
    rho = radius * np.sqrt(RNG.uniform(0.0, 1.0, d.shape))
    rho[:, :4] = radius
    dd, dp = increments(d, phi, V, Omega, rho * np.cos(angle), rho * np.sin(angle), T)
    assert (delta_w(cand, d, phi, dd, wrap_angle(phi + dp) - phi) < 0.0).all()
    # Noise makes the sampled certificate no better than the noise-free one.
    plain = certify_sampled(BASE, cand, default_domain(BASE), T, min_width=WIDTH)
    assert cert.area_fractions()[PROVEN] < plain.certificate.area_fractions()[PROVEN]


def test_noise_costs_proven_area() -> None:
    plain = certify(BASE, _candidate("disc"), default_domain(BASE), min_width=WIDTH)
    noisy = _noisy("relative", "disc")
    assert noisy.area_fractions()[PROVEN] < plain.area_fractions()[PROVEN]


def test_point_values_lie_inside_the_enclosures() -> None:
    cand = _candidate("box")
    decrease = NoisyDecrease(ERRORS["both"])
    boxes = _random_boxes(300, d_range=(0.5, 5.0))
    vd = decrease.enclose(BASE, cand, boxes, measured_outputs(BASE, MeasurementError(), boxes))
    worst = decrease.at(BASE, cand, boxes.d.mid, boxes.phi.mid)
    plain = decrease.inner.at(BASE, cand, boxes.d.mid, boxes.phi.mid)
    finite = np.isfinite(vd.hi)
    assert finite.any()
    assert (worst[finite] <= vd.hi[finite]).all()
    assert (worst >= plain).all()  # the zero error is among the measurements tried
    assert (worst > plain).any()


def test_the_memo_recalls_the_last_enclosures() -> None:
    boxes = _random_boxes(200)
    error = ERRORS["relative"]
    decrease = NoisyDecrease(error)
    first = decrease.outputs(BASE, boxes)
    fresh = measured_outputs(BASE, error, boxes)
    some = RNG.uniform(size=len(boxes)) < 0.5
    again = decrease.outputs(BASE, boxes.take(some))
    for a, b in ((first.omega, fresh.omega), (again.omega, first.omega[some])):
        np.testing.assert_array_equal(a.lo, b.lo)
        np.testing.assert_array_equal(a.hi, b.hi)
    np.testing.assert_array_equal(again.fires, first.fires[some])
    # Boxes it has not seen are enclosed afresh, the others recalled.
    other, seen = _random_boxes(50), boxes.take(some)
    joined = Boxes(
        Interval(np.r_[other.d.lo, seen.d.lo[:5]], np.r_[other.d.hi, seen.d.hi[:5]]),
        Interval(np.r_[other.phi.lo, seen.phi.lo[:5]], np.r_[other.phi.hi, seen.phi.hi[:5]]),
    )
    got = decrease.outputs(BASE, joined)
    np.testing.assert_array_equal(got.omega.hi[50:], again.omega.hi[:5])
    omega = BASE.omega(other.d.mid, other.phi.mid)
    assert got.omega[:50].contains(omega)[got.fires[:50]].all()


# --- the curve ------------------------------------------------------------------------------


@cache
def _curve():
    return noise_curve(
        BASE, _candidate("disc"), default_domain(BASE), (0.1, 0.0, 0.05, 0.3),
        min_width=WIDTH, d_min=1.2,
    )  # fmt: skip


def test_the_band_grows_with_the_amplitude() -> None:
    data = _curve().to_dict()
    assert data["amplitude"] == sorted(data["amplitude"])
    bands = data["distance_band"]
    assert bands[0] is not None
    seen_none = False
    for a, b in pairwise(bands):
        seen_none |= b is None
        if b is not None:
            assert not seen_none and b >= a


def test_the_curve_at_zero_is_the_certificate() -> None:
    cand = _candidate("disc")
    plain = certify(BASE, cand, default_domain(BASE), min_width=WIDTH, levels_only=True)
    first = _curve().points[0]
    assert first.amplitude == 0.0 and first.levels == plain.levels


def test_the_limit_amplitude_is_the_first_failing_one() -> None:
    curve = _curve()
    data = curve.to_dict()
    limit = curve.limit_amplitude()
    assert data["limit_amplitude"] == limit
    for a, low in zip(data["amplitude"], data["d_lower"], strict=True):
        if limit is None or a < limit:
            assert low is not None and low >= 1.2
        elif a == limit:
            assert low is None or low < 1.2
    # A minimum distance below the whole domain is kept wherever a band exists.
    kept = curve.limit_amplitude(0.0)
    rows = zip(data["amplitude"], data["d_lower"], strict=True)
    first_none = next((a for a, low in rows if low is None), None)
    assert kept == first_none


def test_the_curve_plots() -> None:
    fig = _curve().plot()
    assert fig.axes[0].get_lines()


# --- bad input --------------------------------------------------------------------------------


@pytest.mark.parametrize("value", [-0.1, math.nan, math.inf])
@pytest.mark.parametrize("name", ["relative_d", "relative_phi", "absolute_d", "absolute_phi"])
def test_bad_amplitudes_are_refused(name, value) -> None:
    with pytest.raises(ConfigError, match=name):
        MeasurementError(**{name: value})


@pytest.mark.parametrize("value", [-0.5, math.nan, math.inf])
def test_bad_curve_input_is_refused(value) -> None:
    cand, domain = _candidate("disc"), default_domain(BASE)
    with pytest.raises(ConfigError, match="amplitude"):
        noise_curve(BASE, cand, domain, (0.0, value))
    with pytest.raises(ConfigError, match="d_min"):
        noise_curve(BASE, cand, domain, (0.0,), d_min=value)
    with pytest.raises(ConfigError, match="scale"):
        MeasurementError.relative(0.1).scaled(value)
    with pytest.raises(ConfigError, match="error"):
        certify_noisy(BASE, cand, domain, 0.1)
