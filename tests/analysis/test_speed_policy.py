"""One policy for a target at least as fast as the robot (``nu_T >= nu_R``).

Every command accepts it, warns once on stderr in one line, records
``"nu_T_ge_nu_R": true`` in its JSON, and the analyses that need Theorem 1's
hypothesis ``nu_T < nu_R`` say that they do not apply (:mod:`fuzzytrack.analysis.speeds`).
Each command runs with its fastest options.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.analysis.speeds import FLAG, HELP, speed_warning
from fuzzytrack.analysis.surface import gain_bounds as gb
from fuzzytrack.reports.cli.main import main

DEFAULT_TOML = Path(__file__).resolve().parents[2] / "controller" / "default.toml"
#: The default's nu_R [m/s] and a faster target bound [m/s].
NU_R, NU_T = 1.0, 1.2
WARNING = "warning: nu_T = 1.2 m/s >= nu_R = 1 m/s: Theorem 1 assumes nu_T < nu_R; "


def _fast_target_config(folder: Path) -> Path:
    """The default configuration with ``nu_T = 1.2 m/s`` (``nu_R = 1 m/s``)."""
    text = DEFAULT_TOML.read_text(encoding="utf-8")
    old = "nu_T = 0.5 "
    assert old in text and f"nu_R = {NU_R:g}.0 " in text
    path = folder / "fast_target.toml"
    path.write_text(text.replace(old, f"nu_T = {NU_T} "), encoding="utf-8")
    return path


def _warned_once(err: str) -> None:
    lines = [line for line in err.splitlines() if WARNING in line]
    assert len(lines) == 1, err
    assert "Traceback" not in err


def _run_json(capsys, argv: list[str]) -> dict:
    assert main(argv) == 0
    captured = capsys.readouterr()
    _warned_once(captured.err)
    doc = json.loads(captured.out)
    assert doc[FLAG] is True
    return doc


# --- the policy and the analyses ------------------------------------------------------


def test_speed_warning_only_when_the_target_is_not_slower():
    assert speed_warning(1.0, 0.5, "x") is None
    assert speed_warning(1.0, 1.0, "going on").startswith("warning: nu_T = 1 m/s >= nu_R = 1")
    assert speed_warning(1.0, 1.2, "going on").endswith("nu_T < nu_R; going on")


@pytest.mark.parametrize("nu_T", [1.0, 1.2])
def test_gain_conditions_do_not_apply(nu_T):
    d = np.linspace(0.5, 5.0, 10)
    phi = np.linspace(-1.0, 1.0, 9)
    k = np.full((d.size, phi.size), 3.0)
    assert np.isposinf(gb.paper_required(d, NU_R, nu_T, 1.0)).all()
    paper = gb.paper_condition(k, d, phi, NU_R, nu_T, 1.0)
    corrected = gb.corrected_condition(k, d, phi, 2.0, 1.0, NU_R, nu_T, 1.0)
    for condition in (paper, corrected):
        doc = condition.as_dict()
        assert doc["applies"] is False and "nu_T < nu_R" in doc["reason"]
        assert doc["fraction"] == 0.0 and doc["holds_everywhere"] is False
    annulus = gb.sampled_annulus(corrected, 2.0, 1.0, NU_R, nu_T, 1.0)
    assert annulus["found"] is False and "nu_T < nu_R" in annulus["reason"]
    assert annulus["phi_bound"] is None and annulus["d_bound"] is None


def test_gain_conditions_apply_below_nu_R():
    d, phi = np.linspace(0.5, 5.0, 10), np.linspace(-1.0, 1.0, 9)
    k = np.full((d.size, phi.size), 3.0)
    doc = gb.paper_condition(k, d, phi, NU_R, 0.5, 1.0).as_dict()
    assert doc["applies"] is True and doc["reason"] is None


# --- every command -------------------------------------------------------------------


@pytest.mark.parametrize("command", ["report", "check-gains", "region", "simulate", "sweep"])
def test_help_states_the_policy(command, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([command, "--help"])
    assert exit_.value.code == 0
    assert HELP in " ".join(capsys.readouterr().out.split())


def test_check_gains(tmp_path, capsys):
    doc = _run_json(
        capsys,
        ["check-gains", "--nu-t", str(NU_T), "--grid", "21", "37", "--json",
         "--out", str(tmp_path / "out")],
    )  # fmt: skip
    for key in ("paper_condition", "corrected_condition"):
        assert doc[key]["applies"] is False, key
        assert "does not apply" in doc[key]["reason"]
    assert doc["corrected_condition"]["annulus"]["found"] is False
    assert json.loads((tmp_path / "out" / "check_gains.json").read_text())[FLAG] is True


def test_check_gains_text_says_what_does_not_apply(tmp_path, capsys):
    argv = ["check-gains", "--nu-t", "1.0", "--grid", "21", "37", "--out", str(tmp_path)]
    assert main(argv) == 0
    captured = capsys.readouterr()
    assert "does not apply" in captured.out
    assert captured.err.count("warning: nu_T = 1 m/s >= nu_R = 1 m/s") == 1


def test_region_sampled(tmp_path, capsys):
    config = _fast_target_config(tmp_path)
    doc = _run_json(
        capsys,
        ["region", "--tier", "sampled", "--quick", "--config", str(config), "--json",
         "--out", str(tmp_path / "out")],
    )  # fmt: skip
    assert doc["region"]["applies"] is False
    assert "does not apply" in doc["statement"]
    assert doc["ultimate_bound"] is None and doc["distance_band"] is None


def test_simulate(tmp_path, capsys):
    config = _fast_target_config(tmp_path)
    doc = _run_json(
        capsys,
        ["simulate", "--scenario", "stationary", "--starts", "1", "--duration", "2",
         "--config", str(config), "--json", "--out", str(tmp_path / "out")],
    )  # fmt: skip
    assert doc["n_starts"] == 1


def test_sweep(tmp_path, capsys):
    spec = tmp_path / "fast.toml"
    spec.write_text(
        '[sweep]\ntitle = "faster target"\nseed = 1\n'
        "[parameters]\nnu_T_ratio = [0.5, 1.2]\n"
        "[gains]\ngrid = [21, 37]\n",
        encoding="utf-8",
    )
    doc = _run_json(
        capsys, ["sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "1", "--json"]
    )
    assert (doc["points"], doc["failed"]) == (2, 0)
    rows = [
        json.loads(line) for line in (tmp_path / "out" / "rows.jsonl").read_text().splitlines()
    ]
    fast = [r for r in rows if r["params"]["nu_T_ratio"] == 1.2]
    assert fast and fast[0]["gains"]["paper_condition"]["applies"] is False


def test_report(tmp_path, capsys):
    config = _fast_target_config(tmp_path)
    out = tmp_path / "report"
    assert main(["report", "--quick", "--config", str(config), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    _warned_once(err)
    doc = json.loads((out / "report.json").read_text(encoding="utf-8"))
    assert doc[FLAG] is True
    md = (out / "report.md").read_text(encoding="utf-8")
    assert "does not apply: nu_T = 1.2 m/s >= nu_R = 1 m/s" in md
