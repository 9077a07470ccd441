"""The certified gain check: k = Omega_F / phi >= k_lo proven on boxes, or refuted."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from fuzzytrack.analysis.regions.certify import (
    COUNTEREXAMPLE,
    DEFAULT_INITIAL_WIDTH,
    PROVEN,
    UNDECIDED,
)
from fuzzytrack.analysis.regions.gain_certified import (
    GainCertificate,
    certify_gain,
    exact_gain,
    gain_boxes,
)
from fuzzytrack.analysis.regions.levels import Domain, default_domain
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError
from gain_systems import far_front_repair

K_LO = 0.05


@pytest.fixture(scope="module")
def paper():
    return default_config().controller


@pytest.fixture(scope="module")
def repaired():
    return far_front_repair().controller


@pytest.fixture(scope="module")
def paper_check(paper) -> GainCertificate:
    return certify_gain(paper, K_LO)


@pytest.fixture(scope="module")
def repaired_check(repaired) -> GainCertificate:
    return certify_gain(repaired, K_LO)


def points_in(check: GainCertificate, status: str, n: int, seed: int) -> tuple:
    """``n`` random points spread over the boxes of one status (uniform in each box)."""
    rng = np.random.default_rng(seed)
    boxes = check.boxes.take(check.mask(status))
    pick = rng.integers(0, len(boxes), n)
    u, v = rng.random(n), rng.random(n)
    d = boxes.d.lo[pick] + u * (boxes.d.hi[pick] - boxes.d.lo[pick])
    phi = boxes.phi.lo[pick] + v * (boxes.phi.hi[pick] - boxes.phi.lo[pick])
    corners = np.concatenate([boxes.d.lo, boxes.d.hi, boxes.d.lo, boxes.d.hi])
    corner_phi = np.concatenate([boxes.phi.lo, boxes.phi.lo, boxes.phi.hi, boxes.phi.hi])
    return np.concatenate([d, corners]), np.concatenate([phi, corner_phi])


def assert_gain_holds(controller, d, phi, k_lo) -> None:
    """``Omega_F >= k_lo phi`` for ``phi > 0`` and ``<=`` for ``phi < 0``, exact engine."""
    omega, k = exact_gain(controller, d, phi)
    left = phi > 0
    assert (omega[left] >= k_lo * phi[left]).all()
    assert (omega[~left] <= k_lo * phi[~left]).all()
    assert (k >= k_lo).all()


def test_a_controller_without_a_dead_zone_is_proven(repaired_check):
    check = repaired_check
    assert check.proven and check.outcome == PROVEN
    assert check.failure() is None
    assert not check.stats["truncated"]
    assert check.stats["boxes_evaluated"] >= len(check.boxes)
    assert check.counterexamples() == [] and check.undecided_boxes() == []
    assert check.area_fractions()[PROVEN] == 1.0


def test_the_boxes_tile_the_domain_outside_the_strip(repaired_check):
    check = repaired_check
    domain = check.domain
    assert domain == default_domain(far_front_repair().controller)
    assert (np.abs(check.boxes.phi.lo) >= check.phi_0).all()
    assert (np.abs(check.boxes.phi.hi) >= check.phi_0).all()
    assert (np.sign(check.boxes.phi.lo) == np.sign(check.boxes.phi.hi)).all()
    area = (domain.d[1] - domain.d[0]) * (domain.phi[1] - domain.phi[0] - 2 * check.phi_0)
    assert check.boxes.area().sum() == pytest.approx(area, rel=1e-12)
    assert "|phi| < 0.001 rad" in check.uncovered()


def test_every_point_of_a_proven_box_has_the_gain(repaired, repaired_check, paper, paper_check):
    for controller, check in ((repaired, repaired_check), (paper, paper_check)):
        d, phi = points_in(check, PROVEN, 20_000, seed=3)
        assert_gain_holds(controller, d, phi, K_LO)


def test_the_paper_dead_zone_is_a_true_counterexample(paper, paper_check):
    check = paper_check
    assert not check.proven and check.outcome == COUNTEREXAMPLE
    found = check.counterexamples(limit=None)
    assert len(found) == int(check.mask(COUNTEREXAMPLE).sum()) > 0
    d = np.array([c["d"] for c in found])
    phi = np.array([c["phi"] for c in found])
    omega, k = exact_gain(paper, d, phi)
    assert np.array_equal(omega, [c["omega"] for c in found])
    assert (k < K_LO).all()
    assert [c["k"] for c in found] == sorted(c["k"] for c in found)
    for c in found:
        assert c["box"]["d"][0] <= c["d"] <= c["box"]["d"][1]
        assert c["box"]["phi"][0] <= c["phi"] <= c["box"]["phi"][1]
    # The rules (far, rf), (far, f), (far, lf) all conclude z: Omega_F = 0 there.
    dead = (d >= 3.5) & (np.abs(phi) <= math.pi / 4)
    assert dead.any() and (omega[dead] == 0.0).all()
    assert check.failure().startswith("k >= k_lo = 0.05 1/s is refuted")


def test_the_failing_boxes_cover_every_point_below_k_lo(paper, paper_check):
    rng = np.random.default_rng(5)
    domain = paper_check.domain
    d = rng.uniform(*domain.d, 50_000)
    phi = rng.uniform(paper_check.phi_0, math.pi, 50_000) * rng.choice([-1.0, 1.0], 50_000)
    _, k = exact_gain(paper, d, phi)
    low = ~(k >= K_LO)
    assert low.any()
    boxes = paper_check.boxes.take(~paper_check.mask(PROVEN))
    inside = (
        (boxes.d.lo <= d[low, None])
        & (d[low, None] <= boxes.d.hi)
        & (boxes.phi.lo <= phi[low, None])
        & (phi[low, None] <= boxes.phi.hi)
    )
    assert inside.any(axis=1).all()


def test_a_budget_that_runs_out_is_undecided_not_proven(repaired, repaired_check):
    first = len(gain_boxes(repaired_check.domain, repaired_check.phi_0, DEFAULT_INITIAL_WIDTH))
    check = certify_gain(repaired, K_LO, max_boxes=first)
    assert check.stats["truncated"] and check.stats["boxes_evaluated"] == first
    assert not check.proven and check.outcome == UNDECIDED
    assert check.undecided_boxes() and check.counterexamples() == []
    assert "budget of" in check.failure()


def test_a_bound_held_with_equality_is_undecided(paper):
    # k = 0 exactly in the dead zone: k >= 0 holds there, but no enclosure can prove it.
    check = certify_gain(paper, 0.0, min_width=(0.5, 0.1))
    assert check.outcome == UNDECIDED and not check.stats["truncated"]
    assert check.counterexamples() == []
    assert "minimum widths" in check.failure()


def test_a_negative_bound_is_proven_where_k_is_never_negative(paper):
    check = certify_gain(paper, -0.1)
    assert check.proven
    d, phi = points_in(check, PROVEN, 20_000, seed=7)
    assert_gain_holds(paper, d, phi, -0.1)


def test_a_one_sided_domain_is_checked_on_its_side(repaired):
    domain = Domain((1.0, 8.0), (0.5, 1.0))
    check = certify_gain(repaired, K_LO, domain)
    assert check.proven
    assert check.boxes.phi.lo.min() == 0.5 and check.boxes.phi.hi.max() == 1.0


def test_the_document_is_strict_json(paper_check):
    doc = paper_check.as_dict(limit=3)
    text = json.dumps(doc, allow_nan=False)
    back = json.loads(text)
    assert back["outcome"] == COUNTEREXAMPLE and back["proven"] is False
    assert len(back["counterexamples"]) == 3
    assert back["phi_0"] == paper_check.phi_0 and back["failure"] == paper_check.failure()


@pytest.mark.parametrize(
    ("changes", "named"),
    [
        ({"k_lo": math.nan}, "k_lo"),
        ({"phi_0": 0.0}, "phi_0"),
        ({"phi_0": 4.0}, "phi_0"),
        ({"min_width": (0.1, -1.0)}, "min_width"),
        ({"initial_width": (0.1,)}, "initial_width"),
        ({"max_boxes": 0}, "max_boxes"),
        ({"domain": Domain((1.0, 2.0), (-1e-4, 1e-4))}, "strip"),
    ],
)
def test_bad_input_is_refused_by_name(paper, changes, named):
    args = {"k_lo": K_LO} | changes
    with pytest.raises(ConfigError, match=named):
        certify_gain(paper, **args)
