"""A Sugeno steering law through the analyses that read the fuzzy system's definition.

The system is the paper's controller with linear consequents (``paper_like(1)`` of the
enclosure tests): its output leaves the ``Range`` of the steering output, so the bounds
on ``|Omega_F|`` must come from the consequents, not from the range.
"""

from __future__ import annotations

import math

import numpy as np
from fuzzytrack.analysis.regions.pipeline import wheel_saturation
from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface
from fuzzytrack.analysis.surface.sector import lemma1_structure, output_range
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.sugeno import Consequent, Sugeno, SugenoOutput
from fuzzytrack.controller.tracking import TrackingController
from sugeno_systems import paper_like

CONFIG = default_config()


def wide(order: int = 1) -> Sugeno:
    """The paper-like system with every consequent scaled by 3: beyond +-45 deg."""
    fis = paper_like(order)
    out = fis.outputs[0]
    terms = tuple(Consequent(t.name, t.shape, tuple(3 * p for p in t.params)) for t in out.terms)
    return Sugeno(fis.inputs, (SugenoOutput(out.name, out.lo, out.hi, terms),), fis.rules)


def controller(fis: Sugeno) -> TrackingController:
    return TrackingController(fis, CONFIG.params, CONFIG.controller.angle_unit)


def test_lemma1_names_what_it_does_not_cover() -> None:
    conditions = lemma1_structure(paper_like(0))
    assert conditions["1"]["holds"] and conditions["2"]["holds"]
    for k in "345":
        assert not conditions[k]["holds"]
        assert "Sugeno system (wtaver)" in conditions[k]["detail"]


def test_output_bounds_not_the_range_bound_omega() -> None:
    ctrl = controller(wide())
    d, phi = default_grid(ctrl, 41, 73)
    surface = sample_surface(ctrl, d, phi)
    check = output_range(surface, ctrl)
    assert check["max_abs_omega"] > ctrl.params.K_omega * math.radians(45.0)
    assert check["ratio"] <= 1.0
    lo, hi = ctrl.fis.output_bounds(0)
    top = ctrl.params.K_omega * math.radians(max(abs(lo), abs(hi)))
    p = ctrl.params
    assert wheel_saturation(ctrl).wheel_speed_bound == (p.nu_R + top * p.l / 2.0) / p.r_w


def test_surface_area_is_the_sum_of_firing_strengths() -> None:
    ctrl = controller(paper_like(1))
    d, phi = default_grid(ctrl, 11, 13)
    surface = sample_surface(ctrl, d, phi)
    x = np.stack(np.meshgrid(d, np.degrees(phi), indexing="ij"), -1).reshape(-1, 2)
    firing = ctrl.fis.infer(x).firing
    np.testing.assert_allclose(surface.area.ravel(), firing.sum(axis=1), rtol=1e-12)
