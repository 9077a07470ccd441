"""Tests of fuzzytrack.reports.cli.simulate: ``fuzzytrack simulate``."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest
from fuzzytrack.analysis.limits import MAX_ROBOT_STEPS
from fuzzytrack.analysis.simulation.baselines import CONTROLLERS
from fuzzytrack.analysis.simulation.scenarios import SCENARIOS
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.reports.cli import main as cli
from fuzzytrack.reports.cli import simulate as cmd_simulate

RUN_KEYS = {
    "final_distance_error",
    "rms_distance_error",
    "min_distance",
    "settling_time",
    "safe_distance_violated",
}


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="fuzzytrack")
    cmd_simulate.register(parser.add_subparsers(dest="command"))
    return parser.parse_args(["simulate", *argv])


def simulate_json(capsys, *argv: str) -> dict:
    args = parse(*argv, "--json")
    assert cmd_simulate.run(args) == 0
    out = capsys.readouterr().out
    return json.loads(out)


def assert_lists_the_svg_copies(files: dict[str, str]) -> None:
    """``files`` (a document's) lists the SVG copy of each PNG figure, and they exist."""
    pngs = [Path(f) for f in files.values() if f.endswith(".png")]
    svgs = {Path(f) for f in files.values() if f.endswith(".svg")}
    assert pngs and svgs == {p.with_suffix(".svg") for p in pngs}
    assert all(f.stat().st_size > 0 for f in svgs)


def test_registered_and_choices_match_the_library():
    assert "fuzzytrack.reports.cli.simulate" in cli.COMMAND_MODULES
    assert cmd_simulate.SCENARIO_CHOICES == SCENARIOS
    assert cmd_simulate.CONTROLLER_CHOICES == CONTROLLERS


def test_importing_the_command_stays_light():
    code = (
        "import sys, fuzzytrack.reports.cli.simulate; "
        "print('numpy' in sys.modules, 'matplotlib' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_json_document_compares_all_three_controllers(capsys, tmp_path):
    doc = simulate_json(
        capsys,
        "--scenario",
        "circle",
        "--controller",
        "all",
        "--starts",
        "2",
        "--duration",
        "1.5",
        "--out",
        str(tmp_path),
    )
    assert doc["scenario"] == "circle" and doc["controller"] == "all"
    assert doc["controllers"] == list(CONTROLLERS)
    assert len(doc["runs"]) == 6
    for run in doc["runs"]:
        assert RUN_KEYS <= set(run)
        assert run["controller"] in CONTROLLERS and run["label"] in ("far", "near")
    assert set(doc["aggregates"]) == set(CONTROLLERS)
    assert [row["controller"] for row in doc["compare"]] == list(CONTROLLERS)
    assert doc["nu_T_ge_nu_R"] is False and doc["warnings"] == []
    assert doc["baseline_gains"]["proportional"]["k"] > 0
    for name in CONTROLLERS:
        assert (tmp_path / f"circle_{name}_xy.png").stat().st_size > 10_000
        assert (tmp_path / f"circle_{name}_time.png").exists()
    assert (tmp_path / "circle_compare.png").exists()
    table = (tmp_path / "circle_compare.md").read_text()
    assert "| proportional |" in table and "| aicardi |" in table
    assert json.loads((tmp_path / "circle.json").read_text()) == doc
    assert list(doc)[:4] == ["command", "version", "config_hash", "files"]
    assert doc["command"] == "simulate" and doc["files"]["circle"] == str(tmp_path / "circle.json")
    assert_lists_the_svg_copies(doc["files"])
    assert doc["files"]["circle_compare"] == str(tmp_path / "circle_compare.png")
    assert doc["files"]["circle_compare_md"] == str(tmp_path / "circle_compare.md")


def test_noise_plot_and_gif(capsys, tmp_path, monkeypatch):
    from fuzzytrack.reports.plots import simulation as plots

    animated = []

    def animate(*args, **kwargs):
        animated.append(kwargs.get("controller"))
        return real_animate(*args, **kwargs)

    real_animate = plots.animate
    monkeypatch.setattr(plots, "animate", animate)
    doc = simulate_json(
        capsys,
        "--scenario",
        "spiral",
        "--controller",
        "proportional",
        "--noise",
        "0.5",
        "--starts",
        "1",
        "--duration",
        "0.5",
        "--animate",
        "--out",
        str(tmp_path),
    )
    assert doc["noise"] == 0.5 and len(doc["runs"]) == 1
    assert (tmp_path / "spiral_noise50_proportional_noise.png").exists()
    assert (tmp_path / "spiral_noise50_proportional.gif").read_bytes()[:3] == b"GIF"
    assert animated == ["proportional"], "the robot has its controller's colour"
    assert_lists_the_svg_copies(doc["files"])
    assert doc["files"]["spiral_noise50_proportional_noise_svg"] == str(
        tmp_path / "spiral_noise50_proportional_noise.svg"
    )
    assert not list(tmp_path.glob("*compare*"))


def test_text_output_is_the_table(capsys, tmp_path):
    args = parse(
        "--scenario",
        "stationary",
        "--controller",
        "aicardi",
        "--starts",
        "1",
        "--duration",
        "0.5",
        "--out",
        str(tmp_path),
    )
    assert cmd_simulate.run(args) == 0
    out = capsys.readouterr().out
    assert out.startswith("Stationary target") and "| aicardi |" in out


def _config_with(tmp_path, **changes) -> str:
    text = resources.files("fuzzytrack.controller").joinpath("default.toml").read_text()
    lines = []
    for line in text.splitlines():
        key = line.split("=")[0].strip()
        lines.append(f"{key} = {changes[key]}" if key in changes else line)
    path = tmp_path / "custom.toml"
    path.write_text("\n".join(lines) + "\n")
    return str(path)


def test_nu_T_at_least_nu_R_runs_warns_once_and_is_recorded(capsys, tmp_path):
    config = _config_with(tmp_path, nu_T=1.2)
    args = parse(
        "--scenario",
        "circle",
        "--controller",
        "proportional",
        "--starts",
        "1",
        "--duration",
        "1",
        "--config",
        config,
        "--out",
        str(tmp_path / "out"),
        "--json",
    )
    assert cmd_simulate.run(args) == 0
    captured = capsys.readouterr()
    doc = json.loads(captured.out)
    assert doc["nu_T_ge_nu_R"] is True
    assert any("nu_T = 1.2 m/s >= nu_R = 1 m/s" in w for w in doc["warnings"])
    assert captured.err.count("warning: nu_T = 1.2 m/s >= nu_R = 1 m/s") == 1
    assert "!!!!" not in captured.err


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (("--starts", "0"), "number of starts"),
        (("--noise", "-0.1"), "fraction_d"),
        (("--duration", "0"), "duration"),
        (("--gain", "-1", "--controller", "proportional"), "gain k"),
    ],
)
def test_bad_arguments_raise_config_errors(argv, match, tmp_path):
    out = tmp_path / "out"
    with pytest.raises(ConfigError, match=match):
        cmd_simulate.run(parse("--scenario", "circle", "--out", str(out), *argv))
    assert not out.exists()  # nothing written, not even an empty folder


@pytest.mark.parametrize(("key", "value", "match"), [("T", 0.0, "T"), ("nu_R", -1.0, "nu_R")])
def test_bad_config_values_raise_config_errors(tmp_path, key, value, match):
    config = _config_with(tmp_path, **{key: value})
    with pytest.raises(ConfigError, match=match):
        cmd_simulate.run(parse("--scenario", "circle", "--config", config, "--out", str(tmp_path)))


@pytest.mark.parametrize(
    ("argv", "changes", "named"),
    [
        (("--starts", str(10**11)), {}, "--starts 100000000000"),
        (("--duration", "1e12"), {}, "duration 1e+12 s"),
        ((), {"T": 1e-12}, "T = 1e-12 s"),
        (("--starts", "3000", "--controller", "all"), {}, "3 controllers"),
    ],
)
def test_a_batch_over_the_robot_step_limit_is_refused_before_it_starts(
    tmp_path, argv, changes, named
):
    config = _config_with(tmp_path, **changes)
    out = tmp_path / "out"
    args = parse("--scenario", "circle", "--config", config, "--out", str(out), *argv)
    with pytest.raises(ConfigError, match="robot-steps") as caught:
        cmd_simulate.run(args)
    message = str(caught.value)
    assert named in message
    assert f"limit of {MAX_ROBOT_STEPS}" in message
    assert "fewer --starts" in message
    assert not out.exists()
