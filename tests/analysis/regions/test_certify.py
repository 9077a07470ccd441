"""Branch and bound: a toy loop with a known answer, a false claim, the box bookkeeping."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import (
    COUNTEREXAMPLE,
    PROVEN,
    UNDECIDED,
    Boxes,
    certify,
    initial_boxes,
)
from fuzzytrack.analysis.regions.interval import Interval
from fuzzytrack.analysis.regions.levels import Domain
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from region_toys import zero_controller

# Omega_F = 0 and a motionless target: on d >= d_s + b (V = nu_R) the corrected
# derivative is nu_R (phi sin(phi) / d - lambda (d - d_s) cos(phi)), in closed form.
TOY = zero_controller(nu_T=0.0)
CAND = Candidate("corrected", 1.0, TOY.params)
WIDTH = (1.0 / 16.0, 1.0 / 16.0)


def _truth(d, phi):
    p = TOY.params
    return p.nu_R * (phi * np.sin(phi) / d - CAND.lam * (d - p.d_s) * np.cos(phi))


def _certify(phi_range):
    dom = Domain((4.0, 6.0), phi=phi_range, exclusion=(0.0, 0.0))
    return certify(
        TOY, CAND, dom, min_width=WIDTH, initial_width=(0.5, 0.5), refine_levels=(0, math.inf)
    )


def test_a_true_claim_is_certified_everywhere() -> None:
    cert = _certify((-1.0, 1.0))  # truth <= sin(1)/4 - 2 cos(1) < 0
    assert (cert.status == PROVEN).all()
    assert cert.counterexamples() == [] and cert.undecided_boxes() == []
    assert cert.area_fractions()[PROVEN] == pytest.approx(1.0)


def test_a_false_claim_is_refused_with_valid_counterexamples() -> None:
    cert = _certify((2.0, 3.0))  # cos(phi) < 0: the derivative is positive everywhere
    assert not (cert.status == PROVEN).any()
    cex = cert.counterexamples(limit=None)
    assert len(cex) == len(cert.boxes)
    for c in cex:
        assert 4.0 <= c["d"] <= 6.0 and 2.0 <= c["phi"] <= 3.0
        assert c["vdot"] >= 0.0
        assert c["vdot"] == pytest.approx(float(_truth(c["d"], c["phi"])), abs=1e-12)


def test_mixed_claim_statuses_agree_with_the_closed_form() -> None:
    cert = _certify((0.5, 2.5))
    rng = np.random.default_rng(0)
    b = cert.boxes
    for status in (PROVEN, COUNTEREXAMPLE, UNDECIDED):
        idx = np.flatnonzero(cert.status == status)
        assert idx.size > 0 or status == UNDECIDED
        for i in idx:
            d = rng.uniform(b.d.lo[i], b.d.hi[i], 20)
            phi = rng.uniform(b.phi.lo[i], b.phi.hi[i], 20)
            if status == PROVEN:
                assert (_truth(d, phi) < 0).all()
            if status == COUNTEREXAMPLE:
                assert _truth(*cert.point[i]) >= 0.0
    # undecided boxes straddle the curve where the derivative vanishes
    for i in np.flatnonzero(cert.status == UNDECIDED):
        corners = _truth(
            np.array([b.d.lo[i], b.d.hi[i], b.d.lo[i], b.d.hi[i]]),
            np.array([b.phi.lo[i], b.phi.lo[i], b.phi.hi[i], b.phi.hi[i]]),
        )
        assert corners.min() < 1e-2 and corners.max() > -1e-2


def test_boxes_tile_the_domain_minus_the_exclusion() -> None:
    cand = Candidate("corrected", 1.0, default_config().params)
    dom = Domain((0.2, 5.0), exclusion=(0.1, 0.2))
    boxes = initial_boxes(dom, cand, (0.3, 0.25))
    total = (5.0 - 0.2) * 2 * math.pi - 0.2 * 0.4
    assert boxes.area().sum() == pytest.approx(total, rel=1e-12)
    inside = (
        (boxes.d.lo >= 1.9) & (boxes.d.hi <= 2.1) & (boxes.phi.lo >= -0.2) & (boxes.phi.hi <= 0.2)
    )
    assert not inside.any()
    halves = boxes.split((1.0, 1.0))
    assert len(halves) == 2 * len(boxes)
    assert halves.area().sum() == pytest.approx(boxes.area().sum(), rel=1e-12)


def test_budget_and_widths_are_checked() -> None:
    dom = Domain((4.0, 6.0), phi=(0.5, 2.5), exclusion=(0.0, 0.0))
    cert = certify(TOY, CAND, dom, min_width=(1e-3, 1e-3), max_boxes=50, refine_levels=(0, 1e9))
    assert cert.stats["truncated"] and (cert.status == UNDECIDED).any()
    with pytest.raises(ConfigError, match="min_width"):
        certify(TOY, CAND, dom, min_width=(0.0, 1.0))


def test_boxes_as_list() -> None:
    b = Boxes(
        Interval(np.array([1.0]), np.array([2.0])), Interval(np.array([0.0]), np.array([0.5]))
    )
    assert b.as_list() == [{"d": [1.0, 2.0], "phi": [0.0, 0.5]}]
