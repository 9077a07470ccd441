"""Tests of fuzzytrack.analysis.surface.sampling: sampling Omega_F with the exact engine."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.analysis.surface.sampling import (
    check_axis,
    default_grid,
    evaluate_omega,
    positive_d,
    sample_surface,
)
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import InputError
from fuzzytrack.controller.rules import rule_from_names
from fuzzytrack.controller.tracking import TrackingController, TrackingParams
from fuzzytrack.controller.variable import Term, Variable


@pytest.fixture(scope="module")
def controller() -> TrackingController:
    return default_config().controller


def gap_controller() -> TrackingController:
    """A system whose distance sets leave (8, 12) m uncovered: no rule fires there."""
    d = Variable(
        "d", 0, 20, (Term("near", "trimf", (0, 0, 8)), Term("far", "trimf", (12, 20, 20)))
    )
    phi = Variable("phi", -180, 180, (Term("any", "trapmf", (-180, -180, 180, 180)),))
    out = Variable("steer", -45, 45, (Term("z", "trimf", (-15, 0, 15)),))
    rules = [
        rule_from_names({"d": name, "phi": "any"}, {"steer": "z"}, (d, phi), (out,))
        for name in ("near", "far")
    ]
    return TrackingController(Mamdani((d, phi), (out,), tuple(rules)), TrackingParams(), "deg")


def test_sample_equals_tracking_law_bit_for_bit(controller):
    d, phi = default_grid(controller, 21, 37)
    s = sample_surface(controller, d, phi)
    D, P = np.meshgrid(d, phi, indexing="ij")
    assert s.omega.shape == (21, 37)
    assert np.array_equal(s.omega, controller.omega(D, P))
    assert s.fired.all() and (s.area > 0).all()


def test_single_rule_points_match_hand_centroids(controller):
    K = controller.params.K_omega
    # d = 10 m: only "far" (1.0); phi = 180 deg: only "lb" -> far/lb -> vl = trapmf
    # [15 30 45 45]: area 7.5 + 15, moment 187.5 + 562.5, centroid 100/3 deg.
    # d = 2 m: only "middle"; phi = 90 deg: only "l" -> middle/l -> l = trimf [0 15 30].
    omega, fired, _ = evaluate_omega(controller, [10.0, 2.0, 2.0], [math.pi, math.pi / 2, 0.0])
    assert omega[0] == pytest.approx(K * math.radians(100.0 / 3.0), rel=1e-12)
    assert omega[1] == pytest.approx(K * math.radians(15.0), rel=1e-12)
    assert omega[2] == 0.0
    assert fired.all()


def test_mirror_symmetry_of_the_paper_surface(controller):
    d, phi = default_grid(controller, 11, 25)
    s = sample_surface(controller, d, phi)
    assert np.array_equal(s.omega, -s.omega[:, ::-1])


def test_no_rule_fired_is_nan_and_reported():
    ctl = gap_controller()
    s = sample_surface(ctl, np.array([2.0, 10.0, 15.0]), np.array([-1.0, 0.0, 1.0]))
    assert np.isnan(s.omega[1]).all() and not s.fired[1].any()
    assert (s.area[1] == 0).all()
    assert s.fired[[0, 2]].all()


def test_positive_d_excludes_zero():
    d, dropped = positive_d(np.array([0.0, 0.5, 1.0]))
    assert dropped == 1 and d.tolist() == [0.5, 1.0]
    d, dropped = positive_d(np.array([0.5, 1.0]))
    assert dropped == 0 and d.size == 2


@pytest.mark.parametrize(
    ("values", "lo", "hi", "match"),
    [
        ([1.0], 0, 10, "at least 2"),
        ([1.0, 1.0], 0, 10, "strictly increasing"),
        ([2.0, 1.0], 0, 10, "strictly increasing"),
        ([0.0, np.nan], 0, 10, "non-finite"),
        ([-1.0, 1.0], 0, 10, "outside"),
        ([-4.0, 0.0], -math.pi, math.pi, "outside"),
    ],
)
def test_bad_axes_are_clear_errors(values, lo, hi, match):
    with pytest.raises(InputError, match=match):
        check_axis(values, "phi", lo, hi)


def test_default_grid_spans_the_universes(controller):
    d, phi = default_grid(controller, 5, 9)
    assert d[0] == 0.0 and d[-1] == 20.0 and d.size == 5
    assert phi[0] == -math.pi and phi[-1] == math.pi and phi[4] == 0.0
    with pytest.raises(InputError, match="nphi"):
        default_grid(controller, 5, 1)


def test_grid_without_zero_nodes_is_sampled(controller):
    s = sample_surface(controller, np.array([0.5, 1.5]), np.array([-0.3, 0.2, 0.7]))
    assert np.isfinite(s.omega).all()
