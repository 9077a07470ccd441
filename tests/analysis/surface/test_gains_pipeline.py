"""Tests of fuzzytrack.analysis.surface.pipeline: check_gains and its typed result."""

from __future__ import annotations

import contextlib
import io
import json
import math
from contextlib import contextmanager

import numpy as np
import pytest
from fuzzytrack.analysis.surface.gain_bounds import ConditionMap
from fuzzytrack.analysis.surface.lyapunov_maps import VdotMap
from fuzzytrack.analysis.surface.pipeline import (
    DEFAULT_GRID,
    DEFAULT_LAMBDA,
    STAGES,
    GainCheck,
    GainSurface,
    check_gains,
    gain_conditions,
    gain_surface,
)
from fuzzytrack.analysis.surface.sector import SectorCheck
from fuzzytrack.analysis.sweeps.spec import GainsTask
from fuzzytrack.analysis.sweeps.tasks import gains_point
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError, InputError
from fuzzytrack.controller.outfiles import version as ft_version
from fuzzytrack.reports.cli.main import main
from matplotlib.figure import Figure

GRID = (21, 37)

pytest.importorskip("control")


@pytest.fixture(scope="module")
def config():
    return default_config()


@pytest.fixture(scope="module")
def check(config) -> GainCheck:
    return check_gains(config, grid=GRID)


def test_defaults_are_the_commands():
    assert DEFAULT_GRID == (201, 361) and DEFAULT_LAMBDA == 1.0


def test_the_result_holds_typed_stages_on_the_grid(check, config):
    assert isinstance(check.gains, GainSurface) and isinstance(check.sector, SectorCheck)
    surface, k = check.gains.surface, check.gains.k
    assert surface.omega.shape == k.shape == GRID
    assert check.gains.slope.k0.shape == (GRID[0],)
    assert (check.lam, check.k_bound, check.config) == (1.0, 0.0, config)
    rows = int((surface.d > 0).sum())
    for cond in (check.conditions.paper, check.conditions.corrected):
        assert isinstance(cond, ConditionMap) and cond.holds.shape == (rows, GRID[1])
    assert check.conditions.annulus["found"] in (True, False)
    assert math.isfinite(check.conditions.paper_required_at_d_s)
    assert set(check.vdot) == {"paper", "corrected"}
    assert all(isinstance(m, VdotMap) for m in check.vdot.values())
    assert check.fit.fit is not None and check.fit.residuals.omega_max >= 0
    assert check.lemma1.holds == check.to_dict()["lemma1"]["holds"]
    assert check.local.linearisation is not None and check.local.note is None
    # the paper's controller has k = 0 in its far front sector (test_sector.py)
    assert check.k_positive_everywhere is False and check.sector.flagged.any()


def test_to_dict_is_the_commands_document(check, tmp_path):
    doc = check.to_dict()
    json.dumps(doc, allow_nan=False)  # JSON-ready: no NaN, no numpy types
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(io.StringIO()):
        grid = [str(n) for n in GRID]
        assert main(["check-gains", "--json", "--grid", *grid, "--out", str(tmp_path)]) == 0
    command = json.loads(buf.getvalue())
    figures = ("gain_map", "required_gain", "vdot_paper", "vdot_corrected")
    assert set(command.pop("files")) == {
        *figures, *(f"{name}_svg" for name in figures), "json",
    }  # fmt: skip
    frame = {k: command.pop(k) for k in ("command", "version", "config_hash")}
    assert frame == {
        "command": "check-gains",
        "version": ft_version(),
        "config_hash": doc["config_hash"],
    }
    body = {k: v for k, v in doc.items() if k not in frame}
    assert command == body
    assert list(command) == list(body)


def test_the_stages_give_the_same_result_in_one_process(check, config):
    seen: list[str] = []

    @contextmanager
    def timer(name: str):
        seen.append(name)
        yield

    inline = check_gains(config, grid=GRID, overlap=False, timer=timer)
    assert set(seen) == set(STAGES)
    assert inline.to_dict() == check.to_dict()


def test_plot_returns_the_gain_map(check):
    fig = check.plot()
    assert isinstance(fig, Figure)
    heat, bar = fig.axes  # the map and its colour bar
    assert heat.get_xlabel() == "distance $d$ [m]"
    assert heat.get_ylabel() == r"line-of-sight angle $\varphi$ [deg]"
    assert heat.get_ylim() == (-180.0, 180.0)
    assert check.config.fis.name in heat.get_title()
    assert "1/s" in bar.get_ylabel()


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"grid": (1, 5)}, InputError, "at least 2"),
        ({"grid": (21, 1)}, InputError, "at least 2"),
        ({"grid": (2.5, 5)}, InputError, "two integers"),
        ({"grid": (10**5, 10**5)}, ConfigError, "nodes"),
        ({"lam": 0.0}, ConfigError, "lambda"),
        ({"lam": -1.0}, ConfigError, "lambda"),
        ({"lam": math.nan}, ConfigError, "lambda"),
        ({"k_bound": math.inf}, ConfigError, "k_bound"),
    ],
)
def test_bad_input_is_refused_clearly(config, kwargs, error, match):
    with pytest.raises(error, match=match):
        check_gains(config, **({"grid": (5, 9)} | kwargs))


def test_a_faster_target_is_checked_but_the_conditions_do_not_apply(config):
    faster = check_gains(config.with_params(nu_T=1.2), grid=(11, 19), overlap=False)
    doc = faster.to_dict()
    assert doc["nu_T_ge_nu_R"] is True
    assert doc["paper_condition"]["applies"] is False
    assert doc["corrected_condition"]["annulus"]["found"] is False
    assert "nu_T < nu_R" in faster.conditions.corrected.reason
    json.dumps(doc, allow_nan=False)


def test_the_sweeps_gain_task_uses_the_same_stages(check, config):
    row = gains_point(GainsTask(lam=1.0, grid=GRID), config, 1.0)
    doc = check.to_dict()
    assert row["k_min"] == doc["k_min"] and row["k_max"] == doc["k_max"]
    for key in ("paper_condition", "corrected_condition"):
        assert row[key]["fraction"] == doc[key]["fraction"]
        assert row[key]["n_failing_boxes"] == len(doc[key]["failing_boxes"])
    assert row["corrected_condition"]["annulus"] == doc["corrected_condition"]["annulus"]
    staged = gain_conditions(gain_surface(config.controller, GRID), config, 2.0)
    assert staged.paper.fraction != check.conditions.paper.fraction  # lambda matters
    assert np.array_equal(staged.paper.d, check.conditions.paper.d)
