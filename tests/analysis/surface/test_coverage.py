"""Where no rule fires, the rules that would cover it, and why k = Omega_F / phi is not finite."""

from __future__ import annotations

import math

import numpy as np
import pytest
from fis_text import GAPPY, LEANING
from fuzzytrack.analysis.findings import ControllerFinding
from fuzzytrack.analysis.regions.surrogate import build_surrogate
from fuzzytrack.analysis.surface.coverage import box_text, coverage, gain_finding, range_text
from fuzzytrack.analysis.surface.gain import gain_grid, zero_slope
from fuzzytrack.analysis.surface.sampling import default_grid, evaluate_omega, sample_surface
from fuzzytrack.controller.config import default_config, load_fis_config
from fuzzytrack.controller.roles import Signal, paper_wiring


def _controller(tmp_path, text, name):
    path = tmp_path / f"{name}.fis"
    path.write_text(text)
    return load_fis_config(path).controller


def test_the_paper_system_is_covered_everywhere():
    ctl = default_config().controller
    found = coverage(ctl, sample_surface(ctl, *default_grid(ctl, 41, 73)))
    assert found.complete and found.boxes == [] and found.missing == [] and found.gaps == {}
    assert found.as_dict()["n_unfired_nodes"] == 0


def test_the_uncovered_region_is_where_the_engine_fires_nothing(tmp_path):
    ctl = _controller(tmp_path, GAPPY, "gappy")
    surface = sample_surface(ctl, *default_grid(ctl, 101, 181))
    found = coverage(ctl, surface)
    assert len(found.boxes) == 1
    (box,) = found.boxes
    hd, hp = found.resolution
    # The exact region: d > 3.5 m (only "far" is non-zero), phi <= -135 deg (only "rb").
    assert abs(box["d"][0] - 3.5) <= hd and box["d"][1] == 20.0
    assert box["phi"][0] == -math.pi and abs(box["phi"][1] - math.radians(-135)) <= hp
    rng = np.random.default_rng(0)
    inside_d = rng.uniform(box["d"][0] + hd, box["d"][1], 500)
    inside_phi = rng.uniform(box["phi"][0], box["phi"][1] - hp, 500)
    assert not evaluate_omega(ctl, inside_d, inside_phi)[1].any()
    outside_d = rng.uniform(0.0, box["d"][0] - hd, 500)
    outside_phi = rng.uniform(box["phi"][1] + hp, math.pi, 500)
    assert evaluate_omega(ctl, outside_d, inside_phi)[1].all()
    assert evaluate_omega(ctl, inside_d, outside_phi)[1].all()
    assert [m.terms for m in found.missing] == [{"d": "far", "phi": "rb"}]
    assert box["rules"] == ["d is far and phi is rb"]
    assert found.missing[0].nodes == int(found.mask.sum()) and found.gaps == {}
    assert 0.0 < found.fraction < 0.2


def test_a_gap_between_terms_is_named(tmp_path):
    text = GAPPY.replace("'middle':'trimf',[0.5 2 3.5]", "'middle':'trimf',[0.5 1 1.5]").replace(
        "'far':'trapmf',[2 3.5 20 20]", "'far':'trapmf',[4 5 20 20]"
    )
    ctl = _controller(tmp_path, text, "holes")
    found = coverage(ctl, sample_surface(ctl, *default_grid(ctl, 101, 37)))
    (gap,) = found.gaps["d"]
    assert gap["d"] == pytest.approx([2.0, 4.0], abs=0.1 + 1e-9)  # half a cell
    assert gap["phi"] == [-math.pi, math.pi]


def test_the_surrogate_names_the_unfired_region(tmp_path):
    ctl = _controller(tmp_path, GAPPY, "gappy")
    surface = sample_surface(ctl, *default_grid(ctl, 41, 73))
    with pytest.raises(ControllerFinding, match="no rule fires at d in") as info:
        build_surrogate(ctl, surface)
    message = str(info.value)
    assert "Omega_F(d, 0)" not in message
    assert "'d is far and phi is rb'" in message
    assert "phi in [-180, -132.5] deg ([-3.142, -2.313] rad)" in message
    assert info.value.where.startswith("d in [3.25, 20] m, phi in [-180, -132.5] deg")


def test_the_surrogate_names_omega_at_zero_angle(tmp_path):
    ctl = _controller(tmp_path, LEANING, "leaning")
    surface = sample_surface(ctl, *default_grid(ctl, 41, 73))
    with pytest.raises(ControllerFinding, match=r"Omega_F\(d, 0\) != 0") as info:
        build_surrogate(ctl, surface)
    assert "no rule fires" not in str(info.value)
    assert "not of the form k phi" in str(info.value)
    # "near" with "f" steers left: Omega_F(d, 0) != 0 wherever "near" is non-zero, d < 2 m.
    assert info.value.where == "phi = 0, d in [0, 1.75] m"
    slope = zero_slope(ctl, surface.d)
    assert gain_finding(ctl, surface, slope, gain_grid(surface, slope)) is not None


def test_ranges_in_words_in_the_systems_units_and_si():
    deg, rad, cm = paper_wiring("deg"), paper_wiring("rad"), Signal(0, "cm", 0.01)
    assert range_text("d", 3.5, 20.0, "m", deg.distance) == "d in [3.5, 20] m"
    assert range_text("d", 0.5, 2.0, "m", cm) == "d in [50, 200] cm ([0.5, 2] m)"
    assert range_text("phi", -math.pi, 0.0, "rad", deg.bearing) == (
        "phi in [-180, 0] deg ([-3.142, 0] rad)"
    )
    assert range_text("phi", -1.0, 0.5, "rad", rad.bearing) == "phi in [-1, 0.5] rad"
    flipped = Signal(1, "rad", 1.0, -1)  # a bearing positive to the right
    assert range_text("phi", -1.0, 0.5, "rad", flipped) == "phi in [-0.5, 1] rad ([-1, 0.5] rad)"
    box = {"d": [1.0, 2.0], "phi": [0.0, math.pi / 2]}
    assert box_text(box, deg) == "d in [1, 2] m, phi in [0, 90] deg ([0, 1.571] rad)"
