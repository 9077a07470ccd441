"""The repair's search space: the [repair] table, mirror pairs, order, coverage, symmetry."""

from __future__ import annotations

import dataclasses
import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.analysis.repair.score import score_grid, surface_of, zero_offset
from fuzzytrack.analysis.repair.space import (
    Design,
    apply_design,
    mirror_terms,
    repair_space,
    rule_twins,
    term_peak,
)
from fuzzytrack.analysis.surface.sampling import sample_surface
from fuzzytrack.controller.config import (
    default_config,
    load_config,
    load_fis_config,
    parse_config,
)
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.fis import format_fis
from fuzzytrack.controller.tracking import TrackingController
from hypothesis import given, settings
from hypothesis import strategies as st
from sugeno_systems import paper_like

CONFIG = default_config()
GRID = score_grid(CONFIG)
SURFACE = sample_surface(CONFIG.controller, GRID.d, GRID.phi)
SPACE = repair_space(CONFIG, SURFACE)
#: Test points (d [m], phi [rad]) over the domain, phi on both sides of 0.
D, P = (a.ravel() for a in np.meshgrid(np.linspace(0.2, 20, 41), np.linspace(-3.1, 3.1, 63)))


def with_repair(table: dict):
    return dataclasses.replace(CONFIG, repair=table)


def space_of(table: dict):
    return repair_space(with_repair(table), SURFACE)


def test_the_paper_space_names_the_dead_zone_pair_and_keeps_the_mirror():
    assert SPACE.mirrored
    (group,) = SPACE.rules
    assert group.label == "(far, rf) + (far, lf)"
    assert group.names == ("vr", "r", "z", "l", "vl")
    assert group.names[group.current] == "z"
    out = CONFIG.fis.outputs[0]
    for option in group.options:  # the twin concludes the mirrored term
        a, b = (out.terms[c - 1] for c in option)
        assert term_peak(a) == -term_peak(b)
    assert {b.variable for b in SPACE.breakpoints} == {"d", "phi", "dtheta"}
    assert [g.name for g in SPACE.gains] == ["K_omega", "b"]
    assert SPACE.to_dict()["rules"][0]["original"] == "z"


def test_the_front_rule_is_its_own_twin_and_the_far_front_rule_is_not_free():
    twins = rule_twins(CONFIG.controller)
    assert twins is not None
    assert all(twins[twins[i]] == i for i in range(len(twins)))
    free = {r for g in SPACE.rules for r in g.rules}
    far_front = next(
        i for i, r in enumerate(CONFIG.fis.rules) if r.antecedent == (3, 4)
    )  # (far, f) -> z: named by the dead zone, but z is the only symmetric term
    assert twins[far_front] == far_front and far_front not in free


def test_mirror_terms_of_the_paper_variables():
    fis = CONFIG.fis
    assert mirror_terms(fis.inputs[1]) == (6, 5, 4, 3, 2, 1, 0)
    assert mirror_terms(fis.outputs[0]) == (4, 3, 2, 1, 0)
    assert mirror_terms(fis.inputs[0]) is None  # [0, 20] is not symmetric about 0


def test_the_original_design_reproduces_the_controller_exactly():
    same = apply_design(CONFIG, SPACE, SPACE.original())
    assert format_fis(same.fis) == format_fis(CONFIG.fis)
    assert same.params == CONFIG.params
    assert np.array_equal(same.controller.omega(D, P), CONFIG.controller.omega(D, P))
    assert np.array_equal(same.controller.velocity(D, P), CONFIG.controller.velocity(D, P))


def _peaks_sorted(var) -> bool:
    peaks = [term_peak(t) for t in var.terms]
    return all(a < b for a, b in itertools.pairwise(peaks))


def _covers(var) -> bool:
    x = np.linspace(var.lo, var.hi, 4001)
    return bool((np.max([t.membership(x) for t in var.terms], axis=0) > 0).all())


@settings(max_examples=25, deadline=None)
@given(
    st.lists(st.floats(0.0, 1.0), min_size=len(SPACE.names), max_size=len(SPACE.names)),
    st.integers(0, 4),
)
def test_every_design_keeps_order_coverage_and_mirror_symmetry(fractions, choice):
    x = SPACE.lower + np.array(fractions) * (SPACE.upper - SPACE.lower)
    config = apply_design(CONFIG, SPACE, Design((choice,), tuple(x)))
    fis = config.fis
    for var in (*fis.inputs, *fis.outputs):
        assert _peaks_sorted(var), var
        assert _covers(var), var
    assert mirror_terms(fis.inputs[1]) is not None
    assert mirror_terms(fis.outputs[0]) is not None
    assert rule_twins(config.controller) is not None
    omega = config.controller.omega
    assert np.allclose(omega(D, -P), -omega(D, P), rtol=0, atol=1e-12)
    assert config.params.K_omega == x[-2] and config.params.b == x[-1]


def test_a_design_out_of_bounds_or_of_the_wrong_size_is_refused():
    x = np.array(SPACE.original().x)
    x[0] = SPACE.upper[0] + 0.1
    with pytest.raises(ConfigError, match=r"d at 0.5 = .* outside its bounds"):
        apply_design(CONFIG, SPACE, Design((2,), tuple(x)))
    with pytest.raises(ConfigError, match="the space has 1 and 10"):
        apply_design(CONFIG, SPACE, Design((), tuple(x)))
    with pytest.raises(ConfigError, match=r"\(far, rf\).*option 7 does not exist"):
        apply_design(CONFIG, SPACE, Design((7,), SPACE.original().x))


def test_a_toml_file_with_a_repair_table_loads_and_keeps_it_out_of_the_hash(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('[repair]\nrules = ["far rf"]\nK_omega = [1.0, 3.0]\nspan = 0.05\n')
    config = load_config(path)
    assert config.repair == {"rules": ["far rf"], "K_omega": [1.0, 3.0], "span": 0.05}
    assert config.hash() == CONFIG.hash() and config == dataclasses.replace(
        CONFIG, source=str(path)
    )
    assert "repair" not in config.describe()
    space = repair_space(config, SURFACE)
    assert [g.label for g in space.rules] == ["(far, rf) + (far, lf)"]
    assert space.gains[0].bounds == (1.0, 3.0)
    assert config.with_params(b=0.9).repair == config.repair


@pytest.mark.parametrize(
    ("table", "message"),
    [
        ({"spann": 0.1}, r"unknown key repair\.spann.*span"),
        ({"K_omega": [3.0, 1.0]}, r"repair\.K_omega = \[3, 1\] must satisfy 0 < lo <= hi"),
        (
            {"K_omega": [3.0, 4.0]},
            r"repair\.K_omega .* does not hold the controller's K_omega = 2",
        ),
        ({"b": "wide"}, r"repair\.b must be \[lo, hi\]"),
        ({"rules": ["far xx"]}, r"repair\.rules: 'far xx' names no rule"),
        ({"rules": 3}, r"repair\.rules must be \"analysis\""),
        ({"breakpoints": ["q"]}, r"repair\.breakpoints: no variable 'q'"),
        ({"k_lo": 0.0}, r"repair\.k_lo = 0 must be positive"),
        ({"span": 0.7}, r"repair\.span = 0\.7 must lie in \[0, 0\.5\]"),
        ({"max_wheel_speed": -1}, r"repair\.max_wheel_speed = -1 must be positive"),
        ({"k_lo": True}, r"repair\.k_lo must be a number"),
    ],
)
def test_a_bad_repair_key_is_a_config_error_naming_it(table, message):
    with pytest.raises(ConfigError, match=message):
        space_of(table)


def test_a_repair_table_that_is_not_a_table_is_refused():
    data = {"repair": 3}
    with pytest.raises(ConfigError, match="repair must be a table"):
        parse_config(data, "mine.toml")


def test_rules_by_number_all_and_none():
    assert space_of({"rules": "none"}).rules == ()
    by_number = space_of({"rules": [11]})
    assert [g.rules for g in by_number.rules] == [(10, 20)]
    # 21 rules: 9 mirror pairs and 3 front rules, which must keep the only symmetric term z
    assert len(space_of({"rules": "all"}).rules) == 9


def test_breakpoints_none_fixed_gains_and_the_empty_space():
    space = space_of({"rules": "none", "breakpoints": "none", "K_omega": [2, 2], "b": [1, 1]})
    assert space.breakpoints == () and not space.free.any() and space.is_empty
    only_d = space_of({"breakpoints": ["d"]})
    assert {b.variable for b in only_d.breakpoints} == {"d"}
    narrow = space_of({"span": 0.01})
    width = np.array([20.0] * 3 + [360.0] * 3 + [90.0] * 2)
    spans = (narrow.upper - narrow.lower)[:8]
    assert np.all(spans <= 2 * 0.01 * width + 1e-12)


def test_a_sugeno_system_is_refused():
    controller = TrackingController(paper_like(0), CONFIG.params, "deg")
    config = dataclasses.replace(CONFIG, controller=controller)
    with pytest.raises(ConfigError, match=r"Mamdani system's rules .* Sugeno system"):
        repair_space(config, SURFACE)


def test_gains_that_do_not_apply_are_refused():
    from fuzzytrack.controller.config import load_fis_config

    config = load_fis_config("tests/corpus/wentaobi_ts.fis")
    assert not config.controller.uses_speed_rule
    grid = score_grid(config)
    surface = sample_surface(config.controller, grid.d, grid.phi)
    space = repair_space(config, surface)
    assert space.gains == ()  # a turn-rate output and a fuzzy speed: no K_omega, no b
    assert space.breakpoints and all(math.isfinite(b.value) for b in space.breakpoints)
    with pytest.raises(ConfigError, match=r"repair\.b does not apply: the speed is a fuzzy"):
        repair_space(dataclasses.replace(config, repair={"b": [0.5, 1.5]}), surface)


@settings(max_examples=10, deadline=None)
@given(
    st.lists(st.floats(0.0, 1.0), min_size=len(SPACE.names), max_size=len(SPACE.names)),
    st.integers(0, 4),
)
def test_the_mirrored_grid_gives_the_engine_surface(fractions, choice):
    assert GRID.mirrored and np.array_equal(GRID.phi, -GRID.phi[::-1])
    x = SPACE.lower + np.array(fractions) * (SPACE.upper - SPACE.lower)
    ctl = apply_design(CONFIG, SPACE, Design((choice,), tuple(x))).controller
    half, full = surface_of(ctl, GRID), sample_surface(ctl, GRID.d, GRID.phi)
    assert np.array_equal(half.fired, full.fired) and np.array_equal(half.area, full.area)
    assert np.allclose(half.omega, full.omega, rtol=0, atol=1e-12, equal_nan=True)


def test_a_controller_without_the_mirror_samples_the_whole_grid():
    from fuzzytrack.controller.config import load_fis_config

    grid = score_grid(load_fis_config("tests/corpus/wentaobi_ts.fis"))
    assert not grid.mirrored


CORPUS = Path(__file__).parents[2] / "corpus"


def corpus_space(name: str, roles: dict):
    config = load_fis_config(CORPUS / name, roles=roles)
    return config, repair_space(config, surface_of(config.controller, score_grid(config)))


@pytest.mark.parametrize("speed", ["none", None])
def test_only_the_variables_the_loop_reads_move_and_zero_stays_put(speed):
    """A real controller without the mirror (bearing 't', steering 'w', speed 'v'): the
    speed's breakpoints are searched only when the fuzzy speed drives the robot, and no
    breakpoint at 0 of the bearing or the steering moves, so every design keeps
    Omega_F(d, 0) = 0."""
    config, space = corpus_space("wentaobi_ts.fis", {} if speed is None else {"speed": speed})
    moved = {b.variable for b in space.breakpoints}
    assert moved == ({"t", "d", "w"} if speed == "none" else {"t", "d", "v", "w"})
    assert all(abs(b.value) > 1e-9 for b in space.breakpoints if b.variable in ("t", "w"))
    rng = np.random.default_rng(3)
    d = np.linspace(0.1, 10.0, 60)
    for _ in range(20):
        u = rng.uniform(size=space.lower.size)
        design = Design(
            space.original().choices, tuple(space.lower + u * (space.upper - space.lower))
        )
        assert zero_offset(apply_design(config, space, design).controller, d) == 0.0
