"""Tests of fuzzytrack.reports.plots.simulation: every figure is written, for small and large
batches."""

from __future__ import annotations

import numpy as np
import pytest
from fuzzytrack.analysis.simulation.baselines import AicardiController, ProportionalController
from fuzzytrack.analysis.simulation.sensing import NoiseModel
from fuzzytrack.analysis.simulation.simulate import simulate
from fuzzytrack.analysis.simulation.targets import Circle
from fuzzytrack.controller.tracking import TrackingParams
from fuzzytrack.reports.plots import simulation as plots

PARAMS = TrackingParams()


@pytest.fixture(scope="module")
def results():
    rng = np.random.default_rng(0)
    starts = np.column_stack([rng.uniform(-8, 8, (12, 2)), rng.uniform(-3, 3, 12)])
    noise = NoiseModel.relative(0.5)
    return {
        "proportional": simulate(
            ProportionalController(PARAMS, 0.5), Circle(), starts, 4.0, noise=noise
        ),
        "aicardi": simulate(AicardiController(PARAMS, 0.5), Circle(), starts, 4.0, noise=noise),
    }


LABELS = [f"run {i}" for i in range(12)]


@pytest.mark.parametrize("n_runs", [3, 12])
def test_xy_and_time_histories(results, tmp_path, n_runs):
    r = results["proportional"].runs(slice(0, n_runs))
    xy = plots.plot_xy(r, LABELS, "title", tmp_path / "xy.png")
    th = plots.plot_time_histories(r, LABELS, "title", tmp_path / "sub" / "time.png")
    assert xy.read_bytes()[:4] == b"\x89PNG" and th.stat().st_size > 10_000


def test_noise_compare_and_animation(results, tmp_path):
    r = results["aicardi"]
    assert plots.plot_noise(r, 2, "run 2", "t", tmp_path / "noise.png").exists()
    assert plots.plot_compare(results, LABELS, "t", tmp_path / "cmp.png").exists()
    gif = plots.animate(r.runs(slice(0, 1)), 0, "run 0", "t", tmp_path / "a.gif", frames=5)
    assert gif.read_bytes()[:3] == b"GIF"
