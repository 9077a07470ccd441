"""Tests of fuzzytrack.controller.fll: the FuzzyLite language writer, checked against the peers.

The .fll text is loaded by pyfuzzylite and by the C++ ``fuzzylite`` tool, and
their outputs are compared with fuzzytrack's ``resolution=R`` mode (FuzzyLite's
midpoint rule at the same R): equal within 1e-9 of the output range.  The
exact mode is compared with the peers within the error bound of the midpoint
rule (see :func:`midpoint_bound`), and, on the paper's controller, the peers
at a high resolution must converge to it.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.engine import FUZZYLITE_EPSILON, Mamdani
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.fis import read_fis
from fuzzytrack.controller.fll import (
    FLL_TERMS,
    fll_rule,
    fll_term,
    format_fld,
    format_fll,
    parse_fld,
    write_fll,
)
from fuzzytrack.controller.membership import SHAPES
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.variable import Term, Variable

PEER_TOL = 1e-9  # of the output range: same arithmetic, different summation order


def shared_dir() -> Path | None:
    """``$FUZZYTRACK_SHARED``, else ``../shared`` beside the clone; None if absent."""
    env = os.environ.get("FUZZYTRACK_SHARED")
    path = Path(env) if env else Path(__file__).resolve().parents[3] / "shared"
    return path if path.is_dir() else None


def conformance_files() -> list[Path]:
    root = shared_dir()
    return sorted((root / "conformance").glob("*.fis")) if root else []


def need_conformance() -> list[Path]:
    files = conformance_files()
    if not files:
        pytest.skip(
            "no conformance data: set FUZZYTRACK_SHARED to the shared folder "
            "(with conformance/*.fis and *.fld) or place it at ../shared beside the clone"
        )
    return files


def need_cli() -> str:
    exe = shutil.which("fuzzylite")
    if exe is None:
        pytest.skip("the C++ FuzzyLite tool 'fuzzylite' is not on the PATH (Debian: fuzzylite)")
    return exe


def pyfuzzylite_outputs(text: str, x: np.ndarray) -> np.ndarray:
    fl = pytest.importorskip("fuzzylite")
    engine = fl.FllImporter().from_string(text)
    engine.input_values = x
    engine.process()
    return np.asarray(engine.output_values, dtype=float).reshape(x.shape[0], -1)


def cli_outputs(exe: str, fis: Mamdani, text: str, x: np.ndarray, folder: Path) -> np.ndarray:
    (folder / "model.fll").write_text(text)
    (folder / "inputs.fld").write_text(format_fld(fis.input_names, x))
    command = ["-i", "model.fll", "-of", "fld", "-d", "inputs.fld", "-o", "out.fld"]
    subprocess.run(
        [exe, *command, "-decimals", "17"],
        cwd=folder,
        check=True,
        capture_output=True,
        timeout=300,
    )
    names, values = parse_fld((folder / "out.fld").read_text())
    assert names[: len(fis.inputs)] == list(fis.input_names)
    return values[:, [names.index(v.name) for v in fis.outputs]]


def spans(fis: Mamdani) -> np.ndarray:
    return np.array([v.hi - v.lo for v in fis.outputs])


def assert_close(y: np.ndarray, ref: np.ndarray, fis: Mamdani, tol: float, rows=None) -> None:
    """``|y - ref| <= tol * range`` where both are finite, and NaN in the same places."""
    rows = np.ones(y.shape[0], dtype=bool) if rows is None else rows
    y, ref = y[rows], ref[rows]
    np.testing.assert_array_equal(np.isnan(y), np.isnan(ref))
    both = np.isfinite(y) & np.isfinite(ref)
    err = np.where(both, np.abs(y - ref), 0.0) / spans(fis)
    assert err.max(initial=0.0) <= tol, f"max deviation {err.max():.3e} of the range > {tol:.0e}"


def weakly_fired(fis: Mamdani, x: np.ndarray) -> np.ndarray:
    """Rows where a rule fires below FuzzyLite's epsilon: the C++ tool (and fuzzytrack's
    resolution mode) skip such a rule, pyfuzzylite 8 does not."""
    firing = fis.infer(x).firing
    return ((firing > 0) & (firing < FUZZYLITE_EPSILON)).any(axis=1)


def midpoint_bound(fis: Mamdani, x: np.ndarray, resolution: int) -> np.ndarray:
    """Bound on ``|centroid_R - centroid|`` per row, output 0 (trimf/trapmf, max-min).

    The midpoint rule integrates a linear piece exactly, and x * (a linear
    piece) with error -s h^3 / 12 per panel, which telescopes to at most h^2 / 12
    overall (memberships lie in [0, 1]); a panel holding a kink with slope jump
    D adds at most |D| h^2 / 8 to the area and |x_k| |D| h^2 / 8 to the moment.
    So |dc| <= h^2 / A * (span * TV(f') / 8 + 1 / 12), with TV(f') <= 2 s_max K for
    K kinks: at most 4 per implied set (its feet and its cut corners) and 2 per
    pair of overlapping sets (where the maximum switches).  A factor 2 covers the
    O(h^3) terms and the area's own error in the denominator.  The sampled mode
    also drops sets cut below FuzzyLite's epsilon: each moves the centroid by at
    most epsilon * span^2 / A.
    """
    var = fis.outputs[0]
    span = var.hi - var.lo
    h = span / resolution
    slopes, supports = [], []
    for term in var.terms:
        xs, ys = term.knots()
        slopes += [
            abs(y1 - y0) / (x1 - x0)
            for x0, x1, y0, y1 in zip(xs[:-1], xs[1:], ys[:-1], ys[1:], strict=True)
            if x1 > x0
        ]
        supports.append((xs[0], xs[-1]))
    pairs = sum(
        1
        for i, (a0, a1) in enumerate(supports)
        for b0, b1 in supports[i + 1 :]
        if a0 < b1 and b0 < a1
    )
    kinks = 4 * len(var.terms) + 2 * pairs
    tv = 2.0 * max(slopes) * kinks
    area = fis.infer(x).area[:, 0]
    with np.errstate(divide="ignore"):  # nothing fired: no bound (and no value)
        dropped = FUZZYLITE_EPSILON * span**2 * len(var.terms) / area
        return 2.0 * h**2 / area * (span * tv / 8.0 + 1.0 / 12.0) + dropped


# --- the text ---------------------------------------------------------------------------


# (MATLAB shape, MATLAB params, expected FuzzyLite term text), from FuzzyLite's definitions
# (fuzzylite/src/term/*.cpp, pyfuzzylite's term.py): name, class, its parameter order.
TERM_CASES = [
    ("trimf", (1, 2, 3.5), "t Triangle 1 2 3.5"),
    ("trapmf", (0, 1, 2, 4), "t Trapezoid 0 1 2 4"),
    ("gaussmf", (1.5, 5), "t Gaussian 5 1.5"),  # [sigma c] -> mean sd
    ("gauss2mf", (0.5, 4, 1.5, 6), "t GaussianProduct 4 0.5 6 1.5"),  # meanA sdA meanB sdB
    ("gbellmf", (2, 3, 5), "t Bell 5 2 3"),  # [a b c] -> center width slope
    ("gbellmf", (-2, 3, 5), "t Bell 5 2 3"),  # MATLAB uses |a|
    ("sigmf", (2, 5), "t Sigmoid 5 2"),  # [a c] -> inflection slope
    ("dsigmf", (3, 2, 4, 7), "t SigmoidDifference 2 3 4 7"),  # left rising falling right
    ("psigmf", (3, 2, -4, 7), "t SigmoidProduct 2 3 -4 7"),
    ("smf", (2, 6), "t SShape 2 6"),
    ("zmf", (3, 8), "t ZShape 3 8"),
    ("pimf", (1, 3, 6, 9), "t PiShape 1 3 6 9"),
]


def test_every_matlab_shape_has_a_fuzzylite_term():
    assert set(FLL_TERMS) == set(SHAPES)
    assert {shape for shape, _, _ in TERM_CASES} == set(SHAPES)


@pytest.mark.parametrize(("shape", "params", "expected"), TERM_CASES)
def test_term_maps_to_fuzzylite_class_and_parameter_order(shape, params, expected):
    assert fll_term(Term("t", shape, params)) == expected


def test_numbers_read_back_exactly():
    text = fll_term(Term("t", "trimf", (2e-7, 0.1, 1 / 3)))
    assert [float(v) for v in text.split()[2:]] == [2e-7, 0.1, 1 / 3]


def two_input_system(**methods) -> Mamdani:
    x = Variable("x", 0, 10, (Term("lo", "trimf", (0, 0, 5)), Term("hi", "trimf", (5, 10, 10))))
    z = Variable("z", -1, 1, (Term("neg", "zmf", (-1, 0)), Term("pos", "smf", (0, 1))))
    y = Variable("y", 0, 1, (Term("small", "trimf", (0, 0, 1)), Term("big", "trimf", (0, 1, 1))))
    w = Variable(
        "w", -5, 5, (Term("left", "trimf", (-5, -5, 5)), Term("right", "trimf", (-5, 5, 5)))
    )
    rules = (
        Rule((1, 1), (1, 2)),
        Rule((2, -2), (2, 0), weight=0.25),
        Rule((-1, 0), (0, 1), connective="or"),
        Rule((1, 2), (2, 1), connective="or"),
    )
    return Mamdani((x, z), (y, w), rules, name="two in, two out", **methods)


def test_rules_negation_weights_dont_care_and_or():
    fis = two_input_system()
    assert fll_rule(fis, 0) == "if x is lo and z is neg then y is small and w is right"
    assert fll_rule(fis, 1) == "if x is hi and z is not pos then y is big with 0.25"
    assert fll_rule(fis, 2) == "if x is not lo then w is left"
    assert fll_rule(fis, 3) == "if x is lo or z is pos then y is big and w is left"


@pytest.mark.parametrize(
    ("methods", "lines"),
    [
        (
            {},
            ["conjunction: Minimum", "disjunction: Maximum", "implication: Minimum",
             "aggregation: Maximum", "defuzzifier: Centroid 300"],
        ),
        (
            {"and_method": "prod", "or_method": "probor", "imp_method": "prod",
             "agg_method": "probor", "defuzz_method": "bisector"},
            ["conjunction: AlgebraicProduct", "disjunction: AlgebraicSum",
             "implication: AlgebraicProduct", "aggregation: AlgebraicSum",
             "defuzzifier: Bisector 300"],
        ),
        ({"agg_method": "sum", "defuzz_method": "mom"},
         ["aggregation: UnboundedSum", "defuzzifier: MeanOfMaximum 300"]),
        ({"defuzz_method": "som"}, ["defuzzifier: SmallestOfMaximum 300"]),
        ({"defuzz_method": "lom"}, ["defuzzifier: LargestOfMaximum 300"]),
    ],
)  # fmt: skip
def test_norms_and_defuzzifiers(methods, lines):
    text = format_fll(two_input_system(**methods), resolution=300)
    for line in lines:
        assert f"  {line}\n" in text
    assert text.count("aggregation:") == 2 and text.count("defuzzifier:") == 2


def test_layout_defaults_and_engine_name():
    base = two_input_system()
    fis = Mamdani(base.inputs, base.outputs, base.rules, defaults=(0.5, math.nan))
    text = format_fll(fis)
    assert text.startswith("Engine: fis\nInputVariable: x\n  enabled: true\n  range: 0 10\n")
    assert "  default: 0.5\n" in text and "  default: nan\n" in text
    assert "defuzzifier: Centroid 1000" in text  # the default resolution
    assert format_fll(two_input_system()).startswith("Engine: two_in__two_out\n")
    assert text.count("lock-range: true") == 2  # inputs clipped, as fuzzytrack's default
    assert format_fll(fis, clip_inputs=False).count("lock-range: true") == 0


def test_write_fll(tmp_path):
    fis = default_config().fis
    path = write_fll(fis, tmp_path / "paper.fll", resolution=200)
    assert path.read_text() == format_fll(fis, resolution=200)


def test_negated_consequent_is_refused():
    x = Variable("x", 0, 1, (Term("a", "trimf", (0, 0, 1)),))
    y = Variable("y", 0, 1, (Term("b", "trimf", (0, 1, 1)),))
    fis = Mamdani((x,), (y,), (Rule((1,), (-1,)),))
    with pytest.raises(FisError, match=r"consequent 'not b'.*activation degree"):
        format_fll(fis)


@pytest.mark.parametrize("name", ["very", "and", "not", "two words", "1st", "a#b"])
def test_names_fuzzylite_cannot_parse_are_refused(name):
    x = Variable("x", 0, 1, (Term(name, "trimf", (0, 0, 1)),))
    y = Variable("y", 0, 1, (Term("b", "trimf", (0, 1, 1)),))
    with pytest.raises(FisError, match=f"term {name!r} cannot be written"):
        format_fll(Mamdani((x,), (y,), (Rule((1,), (1,)),)))


@pytest.mark.parametrize("resolution", [0, -5, 2.5, True])
def test_bad_resolution(resolution):
    with pytest.raises(FisError, match="resolution must be a positive integer"):
        format_fll(default_config().fis, resolution=resolution)


def test_fld_round_trip_is_exact():
    values = np.array([[0.1, -1 / 3], [math.nan, 1e-300], [20.0, -180.0]])
    names, back = parse_fld("# a comment\n" + format_fld(["d", "phi"], values))
    assert names == ["d", "phi"]
    np.testing.assert_array_equal(back, values)
    with pytest.raises(FisError, match="expected 2 numbers, got 1"):
        parse_fld("a b\n1 2\n3\n")
    with pytest.raises(FisError, match="shape"):
        format_fld(["a"], values)


# --- against the peers ---------------------------------------------------------------------


def all_shapes_system(imp="min", agg="max", and_m="min", or_m="max") -> Mamdani:
    """Every MATLAB shape on one input, a second input for OR and NOT, weights."""
    shapes = [(s, p) for s, p, _ in TERM_CASES]
    x = Variable("x", 0, 10, tuple(Term(f"t{i}", s, p) for i, (s, p) in enumerate(shapes)))
    z = Variable("z", -1, 1, (Term("lo", "zmf", (-1, 0.5)), Term("hi", "smf", (-0.5, 1))))
    y = Variable(
        "y",
        -2,
        12,
        (
            Term("o0", "trimf", (-2, 0, 3)),
            Term("o1", "trapmf", (1, 2, 4, 6)),
            Term("o2", "gaussmf", (1, 6)),
            Term("o3", "gbellmf", (1, 2, 8)),
            Term("o4", "pimf", (7, 9, 10, 12)),
        ),
    )
    rules = [Rule((i + 1, 0), (i % 5 + 1,), weight=(1.0, 0.7, 0.35)[i % 3]) for i in range(12)]
    rules += [Rule((-3, 2), (2,), connective="or"), Rule((5, -1), (4,), weight=0.5)]
    return Mamdani(
        (x, z), (y,), tuple(rules), and_method=and_m, or_method=or_m, imp_method=imp,
        agg_method=agg,
    )  # fmt: skip


ALL_SHAPES_CASES = [
    {},
    {"imp": "prod", "agg": "sum"},
    {"imp": "min", "agg": "probor", "and_m": "prod", "or_m": "probor"},
]


def random_inputs(fis: Mamdani, n: int, seed: int, margin: float = 0.05) -> np.ndarray:
    """Rows over the input ranges and a little outside them (both sides clip)."""
    rng = np.random.default_rng(seed)
    cols = [rng.uniform(v.lo - margin * (v.hi - v.lo), v.hi + margin * (v.hi - v.lo), n)
            for v in fis.inputs]  # fmt: skip
    return np.column_stack(cols)


@pytest.mark.parametrize("case", ALL_SHAPES_CASES)
def test_all_shapes_pyfuzzylite_equals_resolution_mode(case):
    fis = all_shapes_system(**case)
    x = random_inputs(fis, 300, seed=1)
    y = pyfuzzylite_outputs(format_fll(fis, resolution=500), x)
    strong = ~weakly_fired(fis, x)
    assert strong.sum() > 200  # not a vacuous comparison
    expected = fis.evaluate(x, resolution=500)
    assert_close(y, expected, fis, PEER_TOL, rows=strong)
    assert_close(y, expected, fis, 1e-5, rows=~strong)  # pyfuzzylite keeps rules below 1e-6


@pytest.mark.parametrize("case", ALL_SHAPES_CASES)
def test_all_shapes_cli_equals_resolution_mode(case, tmp_path):
    exe = need_cli()
    fis = all_shapes_system(**case)
    x = random_inputs(fis, 300, seed=2)
    y = cli_outputs(exe, fis, format_fll(fis, resolution=500), x, tmp_path)
    assert_close(y, fis.evaluate(x, resolution=500), fis, PEER_TOL)


@pytest.mark.parametrize("defuzz", ["som", "lom"])
def test_smallest_and_largest_of_maximum_match_the_cli(defuzz, tmp_path):
    # Piecewise-linear outputs under max-min: the maxima are exact plateaus, so the
    # programs' different "equal to the maximum" tolerances agree.  (Bisector and
    # mean of maximum are defined differently by FuzzyLite: not compared.)
    exe = need_cli()
    base = default_config().fis
    fis = Mamdani(base.inputs, base.outputs, base.rules, defuzz_method=defuzz)
    x = random_inputs(fis, 400, seed=3)
    y = cli_outputs(exe, fis, format_fll(fis, resolution=400), x, tmp_path)
    assert_close(y, fis.evaluate(x, resolution=400), fis, PEER_TOL)


def test_unclipped_inputs_extrapolate_in_pyfuzzylite():
    fis = all_shapes_system()
    x = random_inputs(fis, 300, seed=4, margin=0.3)
    y = pyfuzzylite_outputs(format_fll(fis, resolution=500, clip_inputs=False), x)
    ref = fis.evaluate(x, resolution=500, out_of_range="extrapolate")
    strong = ~weakly_fired(fis, x)
    assert_close(y, ref, fis, PEER_TOL, rows=strong)
    clipped = fis.evaluate(x, resolution=500)
    assert np.nanmax(np.abs(ref - clipped)) > 1e-3  # the policy matters for these rows


def conformance_cases():
    return [pytest.param(p, id=p.stem) for p in conformance_files()] or [
        pytest.param(None, id="no-conformance-data")
    ]


@pytest.mark.parametrize("path", conformance_cases())
def test_conformance_cli_reproduces_resolution_mode_and_reference(path, tmp_path):
    files = need_conformance()
    exe = need_cli()
    path = path or files[0]
    fis = read_fis(path)
    names, ref = parse_fld(path.with_suffix(".fld").read_text(), str(path))
    x = ref[:, : len(fis.inputs)]
    y = cli_outputs(exe, fis, format_fll(fis, resolution=200), x, tmp_path)
    assert_close(y, fis.evaluate(x, resolution=200), fis, PEER_TOL)
    # FuzzyLite's own reference outputs (resolution 200): our .fll is the same system.  The
    # file has inputs and outputs to 9 decimals, hence the 1e-6 of the range.
    expected = ref[:, [names.index(v.name) for v in fis.outputs]]
    assert_close(y, expected, fis, 1e-6)


@pytest.mark.parametrize("path", conformance_cases())
def test_conformance_pyfuzzylite_reproduces_resolution_mode(path):
    files = need_conformance()
    path = path or files[0]
    fis = read_fis(path)
    _, ref = parse_fld(path.with_suffix(".fld").read_text(), str(path))
    x = ref[:, : len(fis.inputs)]
    y = pyfuzzylite_outputs(format_fll(fis, resolution=200), x)
    expected = fis.evaluate(x, resolution=200)
    weak = weakly_fired(fis, x)
    assert_close(y, expected, fis, PEER_TOL, rows=~weak)
    # pyfuzzylite 8 keeps rules that fire below 1e-6 (tipper's Gaussians do at the
    # ends of the range), FuzzyLite and fuzzytrack drop them: a small, explained gap.
    assert_close(y, expected, fis, 1e-5, rows=weak)


@pytest.mark.parametrize("path", conformance_cases())
def test_conformance_exact_mode_within_midpoint_error(path, tmp_path):
    files = need_conformance()
    exe = need_cli()
    path = path or files[0]
    fis = read_fis(path)
    if not any(fis.is_exact(o) for o in range(len(fis.outputs))):
        pytest.skip(f"{path.name}: no output made of trimf/trapmf (quadrature, not exact)")
    _, ref = parse_fld(path.with_suffix(".fld").read_text(), str(path))
    x = ref[:, : len(fis.inputs)]
    y = cli_outputs(exe, fis, format_fll(fis, resolution=1000), x, tmp_path)
    exact = fis.evaluate(x)
    for o in range(len(fis.outputs)):
        if not fis.is_exact(o):
            continue
        err = np.abs(y[:, o] - exact[:, o])
        single = Mamdani(fis.inputs, (fis.outputs[o],), tuple(
            Rule(r.antecedent, (r.consequent[o],), r.weight, r.connective)
            for r in fis.rules if r.consequent[o] != 0))  # fmt: skip
        bound = midpoint_bound(single, x, 1000)
        ok = np.isfinite(exact[:, o])
        assert np.all(err[ok] <= bound[ok]), f"output {o}: {np.max(err[ok] - bound[ok]):.3e}"


# --- the paper's controller ---------------------------------------------------------------


def paper_grid() -> tuple[Mamdani, np.ndarray]:
    fis = default_config().fis
    d, phi = np.meshgrid(np.linspace(0, 20, 41), np.linspace(-180, 180, 73), indexing="ij")
    return fis, np.column_stack([d.ravel(), phi.ravel()])


def test_paper_cli_equals_resolution_mode_and_exact_within_bound(tmp_path):
    exe = need_cli()
    fis, x = paper_grid()
    y = cli_outputs(exe, fis, format_fll(fis, resolution=1000), x, tmp_path)
    assert_close(y, fis.evaluate(x, resolution=1000), fis, PEER_TOL)
    err = np.abs(y[:, 0] - fis.evaluate(x)[:, 0])
    assert np.all(err <= midpoint_bound(fis, x, 1000))


def test_paper_pyfuzzylite_equals_resolution_mode():
    fis, x = paper_grid()
    y = pyfuzzylite_outputs(format_fll(fis, resolution=1000), x)
    assert not weakly_fired(fis, x).any()
    assert_close(y, fis.evaluate(x, resolution=1000), fis, PEER_TOL)


def test_paper_exact_centroid_is_the_limit_of_pyfuzzylite():
    """pyfuzzylite at 1000 and 20000 samples: within the midpoint bound of fuzzytrack's
    exact centroid, and 20 times finer sampling shrinks the gap more than 100-fold
    (second order: 400), which it could not if the exact value were off."""
    fis, x = paper_grid()
    x = x[::3]
    exact = fis.evaluate(x)[:, 0]
    errors = {}
    for resolution in (1000, 20000):
        y = pyfuzzylite_outputs(format_fll(fis, resolution=resolution), x)[:, 0]
        errors[resolution] = np.abs(y - exact)
        assert np.all(errors[resolution] <= midpoint_bound(fis, x, resolution))
    assert errors[20000].max() < errors[1000].max() / 100
    assert errors[20000].max() < 1e-6  # deg
