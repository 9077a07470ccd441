"""Tests of fuzzytrack.controller.sugeno, its .fis and .fll forms, and its conformance
with the C++ ``fuzzylite`` tool.

The systems are those of ``tests/sugeno_systems.py``.  FuzzyLite evaluates each one
from fuzzytrack's ``.fll`` text on 400 random rows, each input outside its range a
fifth of the time (clipped with ``lock-range: true``, or extrapolated), and from the
``.fis`` file through FuzzyLite's own importer (which does not clip) on 400 rows
inside the ranges.
fuzzytrack's ``resolution`` mode (FuzzyLite's epsilon) must agree within 1e-12 of the
output range, NaN in the same rows.
"""

from __future__ import annotations

import math
import shutil
import subprocess
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.controller.engine import FUZZYLITE_EPSILON, Mamdani
from fuzzytrack.controller.errors import FisError, InputError
from fuzzytrack.controller.fis import format_fis, parse_fis
from fuzzytrack.controller.fll import fll_term, format_fld, format_fll, parse_fld
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.sugeno import Consequent, Sugeno, SugenoOutput
from fuzzytrack.controller.variable import Term, Variable
from sugeno_systems import FIRST, SYSTEMS, WTSUM, ZERO

ROWS = 400
#: Agreement with FuzzyLite, relative to the output range.
TOLERANCE = 1e-12


def need_cli() -> str:
    exe = shutil.which("fuzzylite")
    if exe is None:
        pytest.skip("the C++ FuzzyLite tool 'fuzzylite' is not on the PATH (Debian: fuzzylite)")
    return exe


def fuzzylite_outputs(exe: str, fis: Sugeno, model: Path, fmt: str, x: np.ndarray) -> np.ndarray:
    """FuzzyLite's outputs for the rows ``x`` of the model file ``model`` (``fll`` or ``fis``)."""
    folder = model.parent
    (folder / "inputs.fld").write_text(format_fld(fis.input_names, x))
    command = [exe, "-i", model.name, "-if", fmt, "-of", "fld", "-d", "inputs.fld"]
    subprocess.run(
        [*command, "-o", "out.fld", "-decimals", "17"],
        cwd=folder,
        check=True,
        capture_output=True,
        timeout=300,
    )
    names, values = parse_fld((folder / "out.fld").read_text())
    assert names[: len(fis.inputs)] == list(fis.input_names)
    return values[:, [names.index(v.name) for v in fis.outputs]]


def random_rows(fis: Sugeno, rng: np.random.Generator, outside: float) -> np.ndarray:
    """``ROWS`` rows, each input uniform on its range widened by ``outside`` of its width."""
    lo = np.array([v.lo for v in fis.inputs])
    hi = np.array([v.hi for v in fis.inputs])
    pad = outside * (hi - lo)
    return rng.uniform(lo - pad, hi + pad, size=(ROWS, len(fis.inputs)))


def largest_difference(fis: Sugeno, y: np.ndarray, ref: np.ndarray) -> float:
    """Largest ``|y - ref|`` relative to the output range; NaN must match NaN."""
    np.testing.assert_array_equal(np.isnan(y), np.isnan(ref))
    span = np.array([v.hi - v.lo for v in fis.outputs])
    return float(np.max(np.where(np.isnan(ref), 0.0, np.abs(y - ref)) / span))


@pytest.mark.parametrize("name", sorted(SYSTEMS))
@pytest.mark.parametrize("policy", ["clip", "extrapolate"])
def test_fuzzylite_agrees_through_the_fll_writer(name, policy, tmp_path) -> None:
    """Inputs outside their ranges: clipped (``lock-range: true``) or extrapolated, in the
    memberships and in the linear consequents alike."""
    exe = need_cli()
    fis = parse_fis(SYSTEMS[name])
    model = tmp_path / "model.fll"
    model.write_text(format_fll(fis, clip_inputs=policy == "clip"))
    x = random_rows(fis, np.random.default_rng(7), outside=0.125)
    ref = fuzzylite_outputs(exe, fis, model, "fll", x)
    y = fis.evaluate(x, resolution=200, out_of_range=policy)
    assert largest_difference(fis, y, ref) <= TOLERANCE, name
    assert np.isfinite(ref).any()


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_fuzzylite_agrees_through_its_own_fis_importer(name, tmp_path) -> None:
    exe = need_cli()
    fis = parse_fis(SYSTEMS[name])
    model = tmp_path / "model.fis"
    model.write_text(SYSTEMS[name])
    x = random_rows(fis, np.random.default_rng(11), outside=0.0)
    ref = fuzzylite_outputs(exe, fis, model, "fis", x)
    assert largest_difference(fis, fis.evaluate(x, resolution=200), ref) <= TOLERANCE, name


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_exact_mode_differs_from_resolution_mode_only_by_weak_rules(name) -> None:
    """Without ``resolution`` no rule is dropped: the outputs move by at most what the
    rules weaker than FuzzyLite's epsilon contribute, and only in rows that have one."""
    fis = parse_fis(SYSTEMS[name])
    x = random_rows(fis, np.random.default_rng(3), outside=0.125)
    exact, sampled = fis.infer(x), fis.evaluate(x, resolution=200)
    weak = ((exact.firing > 0) & (exact.firing < FUZZYLITE_EPSILON)).any(axis=1)
    same = ~weak
    np.testing.assert_array_equal(exact.output[same], sampled[same])


def test_zero_order_hand_values() -> None:
    """At x = 4.5: lo = 0.25 -> 2, mid = 0.75 * 0.7 -> -1, hi = 1/12 -> 4.5."""
    fis = parse_fis(ZERO)
    w = np.array([0.25, 0.75 * 0.7, 0.5 / 6])
    z = np.array([2.0, -1.0, 4.5])
    got = fis.infer([[4.5], [0.0], [10.0]])
    assert got.output[0, 0] == pytest.approx((w @ z) / w.sum(), rel=1e-15)
    assert got.output[1:, 0].tolist() == [2.0, 4.5]
    assert got.area[0, 0] == pytest.approx(w.sum(), rel=1e-15)
    assert got.fired.all()


def test_first_order_consequents_see_the_clipped_inputs() -> None:
    """Only rule 1 fires at (-1, 0) (neg = slow = 1; NOT neg = 0, fast = 0): z = 2e - de + 0.5."""
    fis = parse_fis(FIRST)
    assert fis.order == 1
    assert fis.evaluate([-1.0, 0.0]).tolist() == [2 * -1.0 - 0.0 + 0.5]
    # Clipped: e = -3 is read as -1, in the memberships and in the linear function.
    assert fis.evaluate([-3.0, 0.0]).tolist() == [-1.5]
    assert fis.evaluate([-3.0, 0.0], out_of_range="extrapolate").tolist() == [2 * -3.0 + 0.5]
    with pytest.raises(InputError, match="outside its range"):
        fis.evaluate([-3.0, 0.0], out_of_range="error")


def test_wtsum_is_the_sum_and_nan_where_nothing_fires() -> None:
    fis = parse_fis(WTSUM)
    x = np.array([[0.5, -2.5], [2.0, 0.0], [3.5, 2.0]])
    got = fis.infer(x)
    # Rule 1: small(0.5) = 2/3, left(-2.5) = 1 - 2 (0.5/2)^2 = 0.875 under prod.
    w1 = (2 / 3) * 0.875
    f = 1.5 * 0.5 - 2 * -2.5 + 0.25
    # Rule 2: large(0.5) = 0, NOT right(-2.5) = 1: 0.  Rule 3 (OR, probor): small = 2/3,
    # right = 0: 2/3, times 0.9.
    w3 = (2 / 3) * 0.9
    assert got.output[0, 0] == pytest.approx(w1 * f + w3 * 3, rel=1e-14)
    assert got.area[0, 0] == pytest.approx(w1 + w3, rel=1e-14)
    # p = 2: small and large are 0, so no rule fires (rule 3's OR needs right(0) = 0 too).
    assert math.isnan(got.output[1, 0]) and not got.fired[1, 0] and got.area[1, 0] == 0
    assert got.fired[2, 0]


def test_wtaver_and_wtsum_coincide_when_the_strengths_sum_to_one() -> None:
    fis = parse_fis(ZERO)
    x = np.array([[0.0], [10.0]])  # one rule at full strength in each row
    summed = replace(fis, defuzz_method="wtsum")
    np.testing.assert_array_equal(fis.evaluate(x), summed.evaluate(x))


def test_output_is_not_clipped_to_its_range() -> None:
    """MATLAB and FuzzyLite keep a linear consequent's value outside the output range."""
    fis = parse_fis(FIRST)
    e = Variable("e", -1, 1, (Term("any", "trimf", (-1, 0, 1)),))
    big = SugenoOutput("u", -1, 1, (Consequent("k", "linear", (100, 0)),))
    fis = Sugeno((e,), (big,), (Rule((1,), (1,)),))
    assert fis.evaluate([0.5]).tolist() == [50.0]


def test_one_row_and_batch_shapes() -> None:
    fis = parse_fis(SYSTEMS["tipper"])
    assert fis.evaluate([3.0, 8.0]).shape == (2,)
    assert fis.evaluate([[3.0, 8.0]] * 4).shape == (4, 2)
    with pytest.raises(InputError, match="one input row must hold 2 values"):
        fis.evaluate([1.0, 2.0, 3.0])


def test_fis_round_trip_is_identical() -> None:
    for text in SYSTEMS.values():
        fis = parse_fis(text)
        assert isinstance(fis, Sugeno)
        again = parse_fis(format_fis(fis))
        assert again == fis
        assert format_fis(again) == format_fis(fis)


def test_missing_methods_take_matlabs_sugeno_defaults() -> None:
    text = "\n".join(ln for ln in ZERO.splitlines() if "Method=" not in ln)
    fis = parse_fis(text)
    assert (fis.and_method, fis.or_method, fis.imp_method, fis.agg_method) == (
        "prod",
        "probor",
        "prod",
        "sum",
    )
    assert fis.defuzz_method == "wtaver"


def line_of(text: str, fragment: str) -> int:
    return next(n for n, ln in enumerate(text.splitlines(), start=1) if fragment in ln)


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("[2 -1 0.5]", "[2 0.5]", r"linear term 'a' has 2 parameters; a system of 2 inputs"),
        ("'constant',[-2]", "'constant',[-2 1]", "a constant output function takes one"),
        ("'constant',[-2]", "'function',[e+de]", "'function' is not a Sugeno output function"),
        ("'constant',[-2]", "'trimf',[0 1 2]", "'trimf' is not a Sugeno output function"),
        ("DefuzzMethod='wtaver'", "DefuzzMethod='centroid'", "not supported for a Sugeno"),
        ("0 2, 3 (1) : 1", "0 2, -3 (1) : 1", "rule 3: the consequent of output 'u' is negated"),
    ],
)
def test_bad_sugeno_files_name_the_file_line_and_reason(old, new, message) -> None:
    text = FIRST.replace(old, new)
    assert text != FIRST
    with pytest.raises(FisError, match=message) as info:
        parse_fis(text, "model.fis")
    assert str(info.value).startswith(f"model.fis:{line_of(text, new)}:")


def test_a_mamdani_output_term_in_a_sugeno_system_is_refused() -> None:
    x = Variable("x", 0, 1, (Term("t", "trimf", (0, 0.5, 1)),))
    with pytest.raises(FisError, match="is not a SugenoOutput"):
        Sugeno((x,), (x,), (Rule((1,), (1,)),))
    with pytest.raises(FisError, match="is a membership function"):
        SugenoOutput("y", 0, 1, (Term("t", "trimf", (0, 0.5, 1)),))


def test_a_constant_mf_in_a_mamdani_file_is_refused() -> None:
    text = FIRST.replace("Type='sugeno'", "Type='mamdani'").replace(
        "DefuzzMethod='wtaver'", "DefuzzMethod='centroid'"
    )
    with pytest.raises(FisError, match="linear is a Sugeno output function, but the system's"):
        parse_fis(text)


def test_a_sugeno_function_as_an_input_set_is_an_unknown_membership_function() -> None:
    text = FIRST.replace("'neg':'trimf',[-1 -1 0.2]", "'neg':'constant',[1]")
    with pytest.raises(FisError, match="unknown membership function 'constant'") as info:
        parse_fis(text, "model.fis")
    assert info.value.line == line_of(text, "'neg':'constant'")


def test_fll_text_is_fuzzylites_import_of_the_fis() -> None:
    text = format_fll(parse_fis(WTSUM))
    assert "  defuzzifier: WeightedSum Automatic" in text
    assert "  aggregation: UnboundedSum" in text
    assert "  implication: AlgebraicProduct" in text
    assert "  term: f Linear 1.5 -2 0.25" in text
    assert "  term: g Constant 3" in text
    assert "  rule: if p is large and q is not right then y is g with 0.5" in text
    assert "WeightedAverage Automatic" in format_fll(parse_fis(ZERO))
    assert fll_term(Consequent("k", "linear", (0.1, -3))) == "k Linear 0.1 -3"


def test_mamdani_systems_are_still_mamdani() -> None:
    fis = parse_fis(FIRST.replace("sugeno", "mamdani").replace("wtaver", "centroid")
                    .replace("'linear',[2 -1 0.5]", "'trimf',[-10 -5 0]")
                    .replace("'linear',[-3 0.25 1]", "'trimf',[-5 0 5]")
                    .replace("'constant',[-2]", "'trimf',[0 5 10]"))  # fmt: skip
    assert isinstance(fis, Mamdani)
    assert "Type='mamdani'" in format_fis(fis)


@pytest.mark.parametrize("name", sorted(SYSTEMS))
def test_output_bounds_hold_every_output(name) -> None:
    fis = parse_fis(SYSTEMS[name])
    x = random_rows(fis, np.random.default_rng(4), outside=0.25)
    y = fis.evaluate(x)
    for o in range(len(fis.outputs)):
        lo, hi = fis.output_bounds(o)
        values = y[~np.isnan(y[:, o]), o]
        assert lo <= values.min() and values.max() <= hi


def test_output_bounds_leave_the_range_with_a_linear_consequent() -> None:
    e = Variable("e", -1, 1, (Term("any", "trimf", (-1, 0, 1)),))
    big = SugenoOutput("u", -1, 1, (Consequent("k", "linear", (100, 0)),))
    lo, hi = Sugeno((e,), (big,), (Rule((1,), (1,)),)).output_bounds()
    assert lo == pytest.approx(-100, rel=1e-11) and lo <= -100
    assert hi == pytest.approx(100, rel=1e-11) and hi >= 100
    summed = Sugeno((e,), (big,), (Rule((1,), (1,)), Rule((1,), (1,))), defuzz_method="wtsum")
    assert summed.output_bounds()[1] >= 200
