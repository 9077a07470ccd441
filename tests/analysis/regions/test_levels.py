"""Domain, level cap and floor, the level gap and the bands."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.levels import (
    Domain,
    band,
    default_domain,
    exclusion_floor,
    level_cap,
    level_gap,
    sublevel_area,
)
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError

CONFIG = default_config()
CAND = Candidate("corrected", 0.5, CONFIG.params)


def test_domain_validation_and_default() -> None:
    dom = default_domain(CONFIG.controller)
    assert dom.d == (0.2, 20.0) and dom.full_circle
    for bad in ({"d": (0.0, 5.0)}, {"d": (3.0, 2.0)}, {"d": (1.0, 2.0), "phi": (-4.0, 0.0)}):
        with pytest.raises(ConfigError):
            Domain(**bad)
    with pytest.raises(ConfigError, match="exclusion"):
        Domain((1.0, 2.0), exclusion=(-0.1, 0.0))


def test_cap_and_floor_in_closed_form() -> None:
    dom = Domain((0.2, 20.0), exclusion=(0.1, 0.2))
    assert level_cap(CAND, dom) == pytest.approx(0.25 * 1.8**2, rel=1e-12)
    assert exclusion_floor(CAND, dom) == pytest.approx(0.2**2 / 2 + 0.25 * 0.1**2, rel=1e-12)
    narrow = Domain((1.0, 3.0), phi=(-1.0, 1.0))
    assert level_cap(CAND, narrow) == pytest.approx(min(0.25, 0.5), rel=1e-12)
    paper = Candidate("paper", 1.0, CONFIG.params)
    assert exclusion_floor(paper, dom) == 0.0  # its minimum d = 0 is outside every domain
    assert level_cap(paper, dom) == pytest.approx(0.2, rel=1e-12)


def test_level_gap() -> None:
    # covered: [0, 0.05] (floor), [0.04, 0.3], then a gap, then [0.5, 1].
    g = level_gap([0.04, 0.5], [0.3, 1.0], 0.05, 10.0)
    assert (g.ultimate_bound, g.roa_level) == (0.3, 0.5)
    assert level_gap([0.04, 0.5], [0.3, 1.0], 0.05, 0.4).roa_level == 0.4  # capped
    assert not level_gap([0.0], [2.0], 0.05, 1.5).exists  # covered up to the cap
    assert level_gap([], [], 0.05, 1.0).ultimate_bound == 0.05  # only the floor
    assert level_gap([0.2], [0.2], 0.1, 1.0).roa_level == 0.2  # a bad point ends the gap


def test_band_and_area() -> None:
    b = band(CAND, 0.08)
    assert b["distance_error"] == pytest.approx(math.sqrt(2 * 0.08 / 0.5))
    assert b["d"] == pytest.approx([2.0 - 0.565685424949238, 2.0 + 0.565685424949238])
    assert b["phi"][1] == pytest.approx(0.4)
    assert band(CAND, 100.0)["phi"][1] == math.pi
    dom = Domain((0.2, 20.0))
    ellipse = math.pi * math.sqrt(2 * 0.08 / 0.5) * math.sqrt(2 * 0.08)
    assert sublevel_area(CAND, 0.08, dom, n=801) == pytest.approx(ellipse, rel=1e-2)
    assert np.isfinite(sublevel_area(CAND, 0.0, dom))
