"""The region figures are drawn and written (complete PNGs) from small inputs."""

from __future__ import annotations

import math

import numpy as np
from fuzzytrack.analysis.regions import figures as plots
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import certify
from fuzzytrack.analysis.regions.levels import Domain, Levels
from fuzzytrack.reports.plots.figures import save_figure
from region_toys import zero_controller

PNG = b"\x89PNG\r\n\x1a\n"
TOY = zero_controller(nu_T=0.0)
CAND = Candidate("corrected", 1.0, TOY.params)
DOMAIN = Domain((0.2, 6.0))
LEVELS = Levels(0.05, 0.3, 0.0025, 1.6)


def _png(path) -> bool:
    return path.exists() and path.read_bytes()[:8] == PNG


def _sim() -> dict:
    t = np.linspace(0, 10, 50)
    d = [list(2.0 + 0.5 * np.exp(-t)), list(2.0 + 0.8 * np.exp(-t))]
    phi = [list(0.3 * np.exp(-t)), list(-3.1 + 6.2 * (t > 5))]  # the second wraps
    return {
        "checked": True,
        "trajectories": {"circle": {"t": list(t), "d": d, "phi": phi, "inside": 1}},
    }


def test_sign_map_with_regions_trajectories_and_points(tmp_path) -> None:
    d = np.linspace(0.2, 6.0, 40)
    phi = np.linspace(-math.pi, math.pi, 37)
    D, P = np.meshgrid(d, phi, indexing="ij")
    vdot = CAND.vdot(D, P, TOY.omega(D, P))
    fig = plots.sign_map_figure(
        d, phi, vdot, CAND, DOMAIN, LEVELS, "title [sampled]",
        sim=_sim(), points=[{"d": 1.0, "phi": 0.0}],
    )  # fmt: skip
    assert _png(save_figure(fig, tmp_path / "map.png"))


def test_certificate_lambda_gain_and_level_figures(tmp_path) -> None:
    cert = certify(
        TOY, CAND, Domain((4.0, 6.0), phi=(0.5, 2.5), exclusion=(0, 0)),
        min_width=(0.25, 0.25), refine_levels=(0, math.inf),
    )  # fmt: skip
    assert _png(
        save_figure(
            plots.certificate_figure(cert, LEVELS, "boxes [certified]"), tmp_path / "b.png"
        )
    )
    search = {
        "best_bound": 0.5,
        "best_region": 1.0,
        "grid": [
            {"lambda": 0.5, "distance_band": 0.4, "roa_area": 2.0},
            {"lambda": 1.0, "distance_band": 0.5, "roa_area": 3.0},
            {"lambda": 2.0, "distance_band": None, "roa_area": None},
        ],
    }
    assert _png(
        save_figure(plots.lambda_search_figure(search, "lambda [optimised]"), tmp_path / "l.png")
    )
    curve = {
        "nu_T": [0.0, 0.5, 0.9],
        "distance_band": [0.05, 0.9, None],
        "phi_band": [0.2, 0.6, None],
    }
    gain = plots.gain_curve_figure(curve, "gain [sampled]", limit=(1.0, "nu_R"))
    assert _png(save_figure(gain, tmp_path / "g.png"))
    noise = {"fraction": [0.0, 0.1], "distance_band": [0.5, None], "phi_band": [0.4, None]}
    noise_fig = plots.gain_curve_figure(noise, "noise [sampled]", x="fraction")
    assert _png(save_figure(noise_fig, tmp_path / "n.png"))
    levels_fig = plots.level_traces_figure(_sim(), CAND, LEVELS, "W [sampled]")
    assert _png(save_figure(levels_fig, tmp_path / "w.png"))


def test_zoom_range_covers_the_region() -> None:
    lo, hi = plots.zoom_range(CAND, DOMAIN, LEVELS)
    assert lo == DOMAIN.d[0] and hi >= CAND.params.d_s + math.sqrt(2 * 0.3 / CAND.lam)
