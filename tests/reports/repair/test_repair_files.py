"""The repair's own files: the repaired controller as .fis + TOML (loading back to the same
controller), the changes in words, the front figure."""

from __future__ import annotations

import dataclasses
import math
import tomllib
from pathlib import Path

import pytest
from fuzzytrack.controller.config import Config, load_config, load_fis_config
from fuzzytrack.controller.fis import write_fis
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.variable import Term, Variable
from fuzzytrack.reports.repair.files import (
    changes_markdown,
    config_toml,
    safety_rows,
    score_rows,
    toml_value,
    write_repair_files,
)
from hand_repair import SEARCH_NOTE, hand_result

CORPUS = Path(__file__).parents[2] / "corpus"


@pytest.fixture
def result():
    return hand_result()


def _round_trip(config: Config, folder: Path, repair=()) -> Config:
    write_fis(config.fis, folder / "repaired.fis")
    (folder / "repaired.toml").write_text(config_toml(config, "repaired.fis", repair))
    return load_config(folder / "repaired.toml")


def test_the_repaired_toml_loads_back_to_the_same_controller(result, tmp_path):
    repaired = result.repaired.with_params(K_omega=2.6, b=0.6)
    loaded = _round_trip(repaired, tmp_path)
    assert loaded.hash() == repaired.hash()
    assert loaded.controller == repaired.controller
    assert loaded.hash() != result.original.hash()


def test_a_users_bicycle_with_a_speed_output_loads_back(tmp_path):
    config = load_fis_config(
        CORPUS / "auvsl_controller.fis", robot={"plant": "bicycle", "wheelbase": 0.5}
    ).with_params(nu_T=0.3)
    text = config_toml(config)
    assert 'plant = "bicycle"' in text and "wheelbase = 0.5" in text
    loaded = _round_trip(config, tmp_path)
    assert loaded.hash() == config.hash()
    assert loaded.controller.wiring == config.controller.wiring
    assert loaded.inferred == ()  # every role is written out: nothing is inferred


def test_a_held_input_an_infinite_wheel_limit_and_the_repair_table(result, tmp_path):
    base = result.original.with_params(wheel_speed_max=math.inf)
    fis = base.fis
    light = Variable('light "lux"', 0.0, 1.0, (Term("x", "trimf", (0.0, 0.5, 1.0)),))
    rules = tuple(Rule((*r.antecedent, 0), r.consequent) for r in fis.rules)
    three = dataclasses.replace(fis, inputs=(*fis.inputs, light), rules=rules)
    write_fis(three, tmp_path / "three.fis")
    roles = {"distance": "d", "bearing": "phi", "hold": {'light "lux"': 0.25}}
    config = load_fis_config(tmp_path / "three.fis", base=base, roles=roles)
    space = {"rules": ["far rf", 11], "K_omega": [1.0, 3.0], "max_wheel_speed": "inf"}
    loaded = _round_trip(config, tmp_path, space)
    assert loaded.hash() == config.hash()
    assert loaded.controller.wiring.held == ((2, 0.25),)
    assert math.isinf(loaded.params.wheel_speed_max)
    assert dict(loaded.repair) == space


@pytest.mark.parametrize(
    "value",
    ['a "quoted" \\ name', "new\nline\ttab", "del\x7f and \x01", "ünï ☃ 🚀", 1e-300, -0.0,
     math.inf, 3, True, [1.5, "x", [2]], {"k e y": 1.0, "b": [True]}],
)  # fmt: skip
def test_toml_values_read_back_as_written(value):
    assert tomllib.loads(f"x = {toml_value(value)}")["x"] == value


def test_toml_value_refuses_what_toml_cannot_say():
    with pytest.raises(TypeError, match="no TOML form for object"):
        toml_value(object())


def test_the_files_and_the_changes_in_words(result, tmp_path):
    files = write_repair_files(result, tmp_path)
    assert set(files) == {"repaired_fis", "repaired_toml", "changes_md", "front", "front_svg"}
    assert all(path.is_file() and path.stat().st_size > 100 for path in files.values())
    assert load_config(files["repaired_toml"]).hash() == result.repaired.hash()
    md = files["changes_md"].read_text()
    assert "- rules (far, rf) and (far, lf): z -> r and z -> l" in md
    assert result.goal in md and "Improved: yes" in md
    assert "| certified band, max $\\|d - d_s\\|$ [m] | 0.993 | 0.794 |" in md
    assert "k_min = 0 1/s is below k_lo" in md  # the original's violated constraint
    search = md.split("## The search\n\n")[1]
    assert search.startswith("120 candidates scored in the inner loop (sampled tier, 120 per")
    assert f"- {SEARCH_NOTE}.\n" in search and md.endswith("\n")
    safety = md.split("## Safety in simulation\n\n")[1].split("\n## ")[0]
    assert safety.startswith("The fuzzy controller alone, 12 runs a scenario")
    assert "| sudden turns: smallest distance [m] | 1.58 | 1.61 |" in safety
    assert "| spiral with 50 % noise: runs below $d_s$ | 3/12 | 2/12 |" in safety
    assert (
        "| held against a target closing at $\\nu_T$: $d_s - b\\,\\nu_T/\\nu_R$ [m] | 1.5 | 1.5 |"
        in safety
    )


def test_the_safety_table_is_left_out_when_the_check_did_not_run(result):
    unchecked = dataclasses.replace(result, safety_before=None, safety_after=None)
    assert safety_rows(unchecked) == []
    assert "## Safety in simulation" not in changes_markdown(unchecked)


def test_no_change_is_said_so():
    md = changes_markdown(hand_result(improved=False))
    assert "None: the repaired controller is the original." in md and "Improved: no" in md


def test_a_controller_without_a_region_reads_no_region():
    result = hand_result(improved=False)
    nothing = dataclasses.replace(
        result.before, band=None, phi_band=None, roa_area=None, roa_band=None, lam=None
    )
    rows = score_rows(dataclasses.replace(result, before=nothing, after=nothing))
    assert [r[1] for r in rows[:5]] == ["no region"] * 5
    assert rows[5] == ("$k_{\\mathrm{min}}$ over the domain [1/s]", "0", "0")
