"""Tests of the sweep specification: ranges, grid, ids and seeds, dotted keys, validation."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.analysis.sweeps.spec import (
    get_dotted,
    load_spec,
    parse_dotted,
    parse_spec,
    point_config,
    set_dotted,
    shipped_specs,
)
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.errors import ConfigError

BASE = """
[sweep]
seed = 11
[parameters]
nu_T_ratio = [0.2, 0.5]
noise = { linspace = [0.0, 0.4, 3] }
[simulate]
scenario = "circle"
starts = 2
"""


def spec_of(text: str, name: str = "spec.toml"):
    return parse_spec(tomllib.loads(text), name)


def default_text() -> str:
    return (Path(__file__).parents[3] / "controller" / "default.toml").read_text()


def default_data() -> dict:
    return tomllib.loads(default_text())


def test_example_spec_asks_how_fast_a_noisy_target_may_move():
    spec = load_spec("speed_noise")  # the shipped copy, by name
    assert spec.names == ("nu_T_ratio", "noise")
    assert spec.n_points == 18 * 6 == len(spec.points())
    ratios = dict(zip(spec.names, (p.values for p in spec.parameters), strict=True))
    assert ratios["nu_T_ratio"][0] == pytest.approx(0.1)
    assert ratios["nu_T_ratio"][-1] == pytest.approx(0.95)
    assert 0.3 in ratios["noise"]
    q = spec.question
    assert (q.along, q.where, q.at_most) == ("nu_T_ratio", {"noise": 0.3}, 0.0)
    assert q.metric == "simulate.safe_distance_violated.fraction"
    assert spec.simulate.scenario == "spiral"
    file_spec = load_spec(
        Path(__file__).parents[3] / "analysis" / "sweeps" / "specs" / "speed_noise.toml"
    )
    assert file_spec.work_hash() == spec.work_hash()


def test_ranges_give_the_documented_values():
    spec = spec_of("""
[parameters]
nu_T_ratio = 0.5
K_omega = { logspace = [0.5, 8.0, 5] }
d_s = { list = [1.5, 2.5] }
b = { linspace = [0.5, 1.5, 3] }
[simulate]
scenario = "circle"
""")
    values = {p.name: p.values for p in spec.parameters}
    assert values["nu_T_ratio"] == (0.5,)
    np.testing.assert_allclose(values["K_omega"], [0.5, 1.0, 2.0, 4.0, 8.0])
    assert values["d_s"] == (1.5, 2.5)
    np.testing.assert_allclose(values["b"], [0.5, 1.0, 1.5])
    assert spec.swept == ("K_omega", "d_s", "b")
    assert spec.n_points == 1 * 5 * 2 * 3 == len(spec.points())


def test_grid_is_the_cartesian_product_first_parameter_slowest():
    points = spec_of(BASE).points()
    assert [p.index for p in points] == list(range(6))
    assert [tuple(p.params.values()) for p in points] == [
        (0.2, 0.0), (0.2, 0.2), (0.2, 0.4), (0.5, 0.0), (0.5, 0.2), (0.5, 0.4),
    ]  # fmt: skip


def test_ids_and_seeds_are_stable_distinct_and_depend_on_the_right_things():
    a = spec_of(BASE).points()
    assert [(p.point_id, p.seed) for p in a] == [
        (p.point_id, p.seed) for p in spec_of(BASE).points()
    ]
    assert len({p.point_id for p in a}) == len({p.seed for p in a}) == len(a)
    # Another task: new ids (no stale rows reused), same seeds (from seed + parameters).
    other_task = spec_of(BASE.replace("starts = 2", "starts = 3")).points()
    assert {p.point_id for p in other_task}.isdisjoint(p.point_id for p in a)
    assert [p.seed for p in other_task] == [p.seed for p in a]
    # Another spec seed: new seeds and ids.
    reseeded = spec_of(BASE.replace("seed = 11", "seed = 12")).points()
    assert all(p.seed != q.seed for p, q in zip(a, reseeded, strict=True))
    # An extended grid keeps the ids of the points it already had.
    extended = spec_of(BASE.replace("[0.2, 0.5]", "[0.2, 0.5, 0.8]")).points()
    assert {p.point_id for p in a} <= {p.point_id for p in extended}


def test_dotted_keys_read_and_replace_one_number_in_a_copy():
    data = default_data()
    key = "fuzzy.inputs.d.terms.middle.params[1]"
    assert parse_dotted(key) == ["fuzzy", "inputs", "d", "terms", "middle", "params", 1]
    assert get_dotted(data, key) == 2.0
    changed = set_dotted(data, key, 2.5)
    assert get_dotted(changed, key) == 2.5
    assert get_dotted(data, key) == 2.0  # the original is untouched
    with pytest.raises(ConfigError, match=r"did you mean 'middle'"):
        get_dotted(data, "fuzzy.inputs.d.terms.midle.params[1]")
    with pytest.raises(ConfigError, match=r"has 3 entries, \[5\] is out of range"):
        get_dotted(data, "fuzzy.inputs.d.terms.middle.params[5]")
    with pytest.raises(ConfigError, match="not a number"):
        set_dotted(data, "fuzzy.name", 1.0)


def test_point_config_applies_dotted_keys_tracking_parameters_and_the_speed_ratio():
    spec = spec_of("""
[parameters]
"fuzzy.inputs.d.terms.middle.params[1]" = [1.8, 2.2]
nu_R = [1.0, 2.0]
nu_T_ratio = 0.4
d_s = 2.5
[simulate]
scenario = "stationary"
""")
    point = spec.points()[-1]
    config = point_config(spec, point.params)
    middle = next(t for t in config.fis.inputs[0].terms if t.name == "middle")
    assert middle.params == (0.5, 2.2, 3.5)
    assert config.params.nu_R == 2.0
    assert config.params.nu_T == pytest.approx(0.8)  # 0.4 * the point's nu_R
    assert config.params.d_s == 2.5
    assert config.params.K_omega == default_config().params.K_omega


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (("[sweep]", "[sweeep]"), r"spec.toml: sweeep: unknown key \(did you mean 'sweep'\?\)"),
        (
            ("nu_T_ratio =", "nu_T_ration ="),
            r"parameters.nu_T_ration: unknown parameter "
            r"\(did you mean 'nu_T_ratio'\?\)",
        ),
        (
            ('scenario = "circle"', 'scenaro = "circle"'),
            r"simulate.scenaro: unknown key \(did you mean 'scenario'\?\)",
        ),
        (
            ('"circle"', '"circel"'),
            r"simulate.scenario: 'circel' is unknown "
            r"\(did you mean 'circle'\?\)",
        ),
        (("starts = 2", "starts = 0"), r"simulate.starts: must be an integer >= 1"),
        (("starts = 2", "starts = 2.5"), r"simulate.starts: must be an integer >= 1"),
        (("[0.2, 0.5]", "[0.2, 0.2]"), r"parameters.nu_T_ratio: values must be distinct"),
        (("[0.2, 0.5]", "[0.2, -0.5]"), r"parameters.nu_T_ratio: value -0.5 .* must be >= 0"),
        (("[0.2, 0.5]", '[0.2, "fast"]'), r"parameters.nu_T_ratio\[1\]: must be a number"),
        (
            ("[0.2, 0.5]", "{ linspace = [0.2, 0.5] }"),
            r"parameters.nu_T_ratio.linspace: must be \[start, stop, num\]",
        ),
        (
            ("[0.2, 0.5]", "{ logspace = [0.0, 0.5, 3] }"),
            r"parameters.nu_T_ratio.logspace: start and stop must be > 0",
        ),
        (("[0.2, 0.5]", "{ linspce = [0.2, 0.5, 3] }"), r"did you mean 'linspace'\?"),
        (
            ("nu_T_ratio = [0.2, 0.5]", "nu_T_ratio = [0.2]\nnu_T = [0.3]"),
            r"give nu_T or nu_T_ratio, not both",
        ),
        (("nu_T_ratio = [0.2, 0.5]", "fuzzy.inputs.d.range = [1.0, 2.0]"), r"must be quoted"),
        (
            ("nu_T_ratio = [0.2, 0.5]", '"fuzzy.inputs.d.terms.midle.params[1]" = [1.0, 2.0]'),
            r"parameters.fuzzy.inputs.d.terms.midle.params\[1\]: .*did you mean 'middle'",
        ),
        (
            ("nu_T_ratio = [0.2, 0.5]", '"tracking.d_s" = [1.0, 2.0]'),
            r"write the tracking parameter by name: 'd_s'",
        ),
        (("seed = 11", "seed = -1"), r"sweep.seed: must be an integer >= 0"),
        (
            ("seed = 11", 'seed = 11\nconfig = "missing.toml"'),
            r"sweep.config: missing.toml: cannot read",
        ),
    ],
)
def test_spec_errors_name_the_file_the_key_and_the_reason(change, message):
    with pytest.raises(ConfigError, match=message):
        spec_of(BASE.replace(*change))


def test_spec_errors_on_tasks_and_question():
    no_task = BASE.split("[simulate]")[0]
    with pytest.raises(ConfigError, match=r"nothing to compute"):
        spec_of(no_task.replace("noise = { linspace = [0.0, 0.4, 3] }", ""))
    with pytest.raises(ConfigError, match=r"parameters.noise: .*only by a \[simulate\] task"):
        spec_of(no_task + '[region]\ntier = "sampled"\n')
    question = """
[question]
along = "nu_T_ratio"
metric = "simulate.safe_distance_violated.fraction"
at_most = 0.0
"""
    with pytest.raises(ConfigError, match=r"question.where: missing"):
        spec_of(BASE + question)
    with pytest.raises(ConfigError, match=r"question.where: must fix every other .*noise"):
        spec_of(BASE + question + "where = {}\n")
    with pytest.raises(ConfigError, match=r"question.where.noise: 0.3 is not one of its values"):
        spec_of(BASE + question + "where = { noise = 0.3 }\n")
    assert spec_of(BASE + question + "where = { noise = 0.2 }\n").question.where == {"noise": 0.2}


def test_load_spec_reports_unreadable_and_invalid_files(tmp_path):
    with pytest.raises(ConfigError, match=r"no such file \(shipped specs: .*speed_noise"):
        load_spec(tmp_path / "absent.toml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[sweep\n")
    with pytest.raises(ConfigError, match=r"bad.toml: not valid TOML"):
        load_spec(bad)


def test_config_relative_to_the_spec_file(tmp_path):
    text = (Path(__file__).parents[3] / "controller" / "default.toml").read_text()
    (tmp_path / "mine.toml").write_text(text.replace("d_s = 2.0", "d_s = 3.0"))
    spec_file = tmp_path / "s.toml"
    spec_file.write_text(BASE.replace("seed = 11", 'seed = 11\nconfig = "mine.toml"'))
    spec = load_spec(spec_file)
    assert point_config(spec, spec.points()[0].params).params.d_s == 3.0
    assert spec.work_hash() != spec_of(BASE).work_hash()


def test_a_value_given_twice_and_a_question_about_a_missing_task_are_refused():
    with pytest.raises(ConfigError, match=r"simulate.noise: noise is a swept parameter"):
        spec_of(BASE + "noise = 0.1\n")
    question = """
[question]
along = "nu_T_ratio"
where = { noise = 0.2 }
metric = "gains.k_min"
at_most = 0.0
"""
    with pytest.raises(ConfigError, match=r"question.metric: 'gains.k_min' must name .* simulate"):
        spec_of(BASE + question)


def test_region_and_gains_options_are_checked():
    base = BASE.split("[simulate]")[0].replace("noise = { linspace = [0.0, 0.4, 3] }", "")
    spec = spec_of(base + '[region]\ntier = "certified"\nlambdas = [0.1, 10.0, 5]\n')
    assert (spec.region.tier, spec.region.lambdas, spec.region.lam) == (
        "certified",
        (0.1, 10.0, 5),
        None,
    )
    with pytest.raises(
        ConfigError, match=r"region.tier: 'certifed' is unknown \(did you mean 'certified'\?\)"
    ):
        spec_of(base + '[region]\ntier = "certifed"\n')
    with pytest.raises(ConfigError, match=r"region.grid: must be two numbers"):
        spec_of(base + "[region]\ngrid = [0.1]\n")
    with pytest.raises(ConfigError, match=r"gains.grid\[0\]: must be an integer >= 2"):
        spec_of(base + "[gains]\ngrid = [1, 5]\n")
    with pytest.raises(
        ConfigError, match=r"gains.disturbance: 'disk' is unknown \(did you mean 'disc'\?\)"
    ):
        spec_of(base + '[gains]\ndisturbance = "disk"\n')


def test_every_shipped_spec_is_valid():
    names = shipped_specs()
    assert {"speed_noise", "speed_bound"} <= set(names)
    for name in names:
        spec = load_spec(name)
        assert spec.n_points == len(spec.points()) > 1


# --- limits: numbers, bytes, files, and what a spec may ask to allocate ----------------

HUGE_INT = "1" + "0" * 400  # 1e400 written as an integer: beyond any float


@pytest.mark.parametrize(
    ("change", "message"),
    [
        pytest.param(
            ("[0.2, 0.5]", f"[0.2, {HUGE_INT}]"),
            r"parameters.nu_T_ratio\[1\]: an integer of 401 digits is too large",
            id="huge list value",
        ),
        pytest.param(
            ("[0.0, 0.4, 3]", f"[0.0, {HUGE_INT}, 3]"),
            r"parameters.noise.linspace\[1\]: an integer of 401 digits is too large",
            id="huge linspace stop",
        ),
        pytest.param(
            ("[0.0, 0.4, 3]", f"[0.0, 0.4, {HUGE_INT}]"),
            r"parameters.noise.linspace\[2\]: must be at most 100000, got 1000000000",
            id="huge linspace num",
        ),
        pytest.param(
            ("[0.0, 0.4, 3]", "[0.0, 0.4, 1_000_000_000_000]"),
            r"parameters.noise.linspace\[2\]: must be at most 100000, got 1000000000000",
            id="linspace num of a trillion",
        ),
        pytest.param(
            ("starts = 2", f"starts = {HUGE_INT}"),
            r"simulate.starts: must be at most 10000000, got 1000000000",
            id="huge starts",
        ),
        pytest.param(
            ("starts = 2", "starts = 5000\nseeds = 5000"),
            r"simulate: a point would simulate 5000 starts x 5000 seeds x 1200 steps "
            r"\(duration 60 s / T = 0.05 s\) = 30000000000 robot-steps, more than the limit",
            id="starts times seeds times steps",
        ),
        pytest.param(
            ("starts = 2", "starts = 2\nduration = 1e12"),
            r"simulate: a point would simulate 2 starts x 1 seeds x 20000000000000 steps",
            id="long duration",
        ),
        pytest.param(
            ("nu_T_ratio = [0.2, 0.5]", "nu_T_ratio = [0.2, 0.5]\nT = [0.05, 1e-9]"),
            r"simulate: a point would simulate 2 starts x 1 seeds x 60000000000 steps "
            r"\(duration 60 s / T = 1e-09 s\)",
            id="short swept period",
        ),
    ],
)
def test_spec_limits_and_numbers_are_named(change, message):
    with pytest.raises(ConfigError, match=message) as info:
        spec_of(BASE.replace(*change))
    assert len(str(info.value)) < 400, str(info.value)[:400]


def test_a_grid_beyond_the_limit_is_refused_before_it_is_built():
    text = BASE.replace("nu_T_ratio = [0.2, 0.5]", "nu_T_ratio = { linspace = [0.1, 0.9, 10000] }")
    text = text.replace("[0.0, 0.4, 3]", "[0.0, 0.4, 10000]")
    with pytest.raises(
        ConfigError,
        match=r"spec.toml: parameters: the grid has 10000 \(nu_T_ratio\) x 10000 \(noise\) "
        r"= 100000000 points, more than the limit of 100000",
    ):
        spec_of(text)
    at_limit = text.replace("[0.0, 0.4, 10000]", "[0.0, 0.4, 10]")
    assert spec_of(at_limit).n_points == 100_000


def test_gain_and_region_grids_and_lambda_searches_are_bounded():
    base = BASE.split("[simulate]")[0].replace("noise = { linspace = [0.0, 0.4, 3] }", "")
    with pytest.raises(
        ConfigError, match=r"gains.grid: 10000 x 10000 = 100000000 nodes, more than the limit"
    ):
        spec_of(base + "[gains]\ngrid = [10000, 10000]\n")
    with pytest.raises(ConfigError, match=r"region.lambdas\[2\]: must be at most 1000"):
        spec_of(base + "[region]\nlambdas = [0.1, 10.0, 1000000]\n")
    with pytest.raises(
        ConfigError, match=r"region.grid: spacing 1e-06 m x 1e-06 deg gives about .* nodes"
    ):
        spec_of(base + "[region]\ngrid = [1e-6, 1e-6]\n")
    assert spec_of(base + "[region]\ngrid = [0.025, 1.0]\n").region.grid == (0.025, 1.0)


def test_spec_files_that_are_not_utf8_or_too_long_a_number(tmp_path):
    spec = tmp_path / "latin.toml"
    spec.write_bytes(BASE.encode() + b"# caf\xe9\n")
    offset = len(BASE.encode()) + len(b"# caf")
    line = BASE.count("\n") + 1
    with pytest.raises(
        ConfigError,
        match=rf"latin.toml: not UTF-8 text: byte 0xe9 at offset {offset} \(line {line}\)",
    ):
        load_spec(spec)
    config = tmp_path / "latin_config.toml"
    config.write_bytes(b"# caf\xe9\n" + default_text().encode())
    spec.write_text(BASE.replace("seed = 11", 'seed = 11\nconfig = "latin_config.toml"'))
    with pytest.raises(
        ConfigError,
        match=r"latin.toml: sweep.config: .*latin_config.toml: not UTF-8 text: byte 0xe9",
    ):
        load_spec(spec)
    spec.write_text(BASE.replace("seed = 11", "seed = 1" + "0" * 5000))
    with pytest.raises(ConfigError, match=r"latin.toml: not valid TOML: a number is too long"):
        load_spec(spec)


def test_spec_files_that_are_not_regular_or_too_large(tmp_path, monkeypatch):
    import fuzzytrack.controller.config as config_module

    with pytest.raises(ConfigError, match=r"^/dev/zero: cannot read: not a regular file$"):
        load_spec("/dev/zero")
    spec = tmp_path / "s.toml"
    spec.write_text(BASE.replace("seed = 11", 'seed = 11\nconfig = "/dev/zero"'))
    with pytest.raises(ConfigError, match=r"sweep.config: /dev/zero: cannot read: not a regular"):
        load_spec(spec)
    monkeypatch.setattr(config_module, "MAX_TOML_BYTES", 10)
    with pytest.raises(ConfigError, match=r"s.toml: larger than the limit of 10 bytes"):
        load_spec(spec)


def test_ranges_that_overflow_a_float_are_refused():
    text = BASE.replace(
        "nu_T_ratio = [0.2, 0.5]",
        '"fuzzy.inputs.d.range[0]" = { linspace = [-1e308, 1e308, 3] }',
    )
    with pytest.raises(
        ConfigError, match=r"parameters.fuzzy.inputs.d.range\[0\].linspace: the values overflow"
    ):
        spec_of(text)


def test_a_misspelt_key_among_many_is_answered_quickly_and_briefly(tmp_path):
    text = default_text()
    anchor = text.index("near   = {")
    extra = "".join(
        f'term_number_{i:05d}_with_a_long_label = {{ mf = "trimf", params = [0.5, 2.0, 3.5] }}\n'
        for i in range(20_000)
    )
    (tmp_path / "many.toml").write_text(text[:anchor] + extra + text[anchor:])
    key = '"fuzzy.inputs.d.terms.term_number_00500_with_a_long_labl.params[1]"'
    spec = tmp_path / "s.toml"
    spec.write_text(
        BASE.replace("seed = 11", 'seed = 11\nconfig = "many.toml"').replace(
            "nu_T_ratio = [0.2, 0.5]", f"{key} = [1.0, 2.0]"
        )
    )
    with pytest.raises(ConfigError, match=r"there is no key .*term_number_00500") as info:
        load_spec(spec)  # the hint used to compare all 20,000 names (minutes)
    assert len(str(info.value)) < 500, str(info.value)[:500]


LONG = "x" * 300


@pytest.mark.parametrize(
    ("change", "message"),
    [
        pytest.param(
            ("[0.2, 0.5]", f"{{ {LONG} = [0.2, 0.5] }}"),
            r"parameters.nu_T_ratio: .*got a table with keys \['xxx.*\.\.\. \(",
            id="a long range kind",
        ),
        pytest.param(
            ("[0.2, 0.5]", f'{{ list = [0.2, 0.5], "{LONG}" = 1 }}'),
            r"give exactly one of list, linspace, logspace, got \['list', 'xxx",
            id="two range kinds",
        ),
        pytest.param(
            ("nu_T_ratio = [0.2, 0.5]", f"{LONG} = [0.2, 0.5]"),
            r"parameters.'xxx.*\.\.\. \(300 characters\): unknown parameter",
            id="a long parameter name",
        ),
        pytest.param(
            ("nu_T_ratio = [0.2, 0.5]", '"nu\\nT" = [0.2, 0.5]'),
            r"parameters.'nu\\nT': unknown parameter",
            id="a newline in a parameter name",
        ),
        pytest.param(
            ('scenario = "circle"', f'scenario = "circle"\n"{LONG}\\n" = 1'),
            r"simulate.'xxx.*\.\.\. \(301 characters\): unknown key",
            id="a long key with a newline",
        ),
    ],
)
def test_messages_quote_user_keys_briefly_on_one_line(change, message):
    with pytest.raises(ConfigError) as info:
        spec_of(BASE.replace(*change))
    text = str(info.value)
    assert "\n" not in text and len(text) <= 500, text[:600]
    assert re.search(message, text), text[:600]


def test_a_base_config_path_is_one_short_line():
    for value, message in (
        ('"a\\nb.toml"', r"sweep.config must be a file path on one line, got 'a\\nb.toml'"),
        (f'"{"d/" * 150}c.toml"', r"sweep.config = 'd/d/.*\.\.\. \(306 characters\) is longer"),
    ):
        with pytest.raises(ConfigError) as info:
            spec_of(BASE.replace("seed = 11", f"seed = 11\nconfig = {value}"))
        text = str(info.value)
        assert "\n" not in text and len(text) <= 500, text[:600]
        assert re.search(message, text), text[:600]
