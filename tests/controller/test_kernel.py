"""The compiled kernel (:mod:`fuzzytrack.controller.kernel`) against the numpy reference path.

Required (stated once, used everywhere): on every row the kernel's output, area and
firing strengths differ from ``kernel="numpy"``'s by at most ``1e-12`` of the output's
range (areas: ``1e-12`` of the range, relative to the largest area; firing: ``1e-15``,
they are grades in [0, 1]), rows where nothing fired give the same default (NaN or the
configured value) in both, and ``fired`` is identical.  The systems: the paper's
controller (and a variant with gaussmf inputs, which numpy fuzzifies), every ``.fis`` of
the corpus and of the FuzzyLite conformance data that the kernel supports, and random
systems with every operator the kernel takes (AND min/prod,
OR max/probor, implication min/prod, aggregation max/sum), NOT terms on both sides,
"don't care" inputs, weights, rules that never fire, several outputs, universes that
need rescaling; inputs drawn over and beyond the ranges, on the edges and on the knots.

Without numba these tests skip, except those of the dispatch without it.
"""

from __future__ import annotations

import dataclasses
import importlib.util
from pathlib import Path

import numpy as np
import pytest
from fuzzy_reference import shared_dir
from fuzzytrack.controller import engine, kernel
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import FisError, InputError
from fuzzytrack.controller.fis import read_fis
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.variable import Term, Variable

HAS_NUMBA = importlib.util.find_spec("numba") is not None
needs_numba = pytest.mark.skipif(not HAS_NUMBA, reason="numba is not installed")

TOLERANCE = 1e-12  # of the output range
CORPUS = Path(__file__).resolve().parents[1] / "corpus"
SHARED = shared_dir()
FIS_FILES = sorted(CORPUS.glob("*.fis")) + (
    sorted((SHARED / "conformance").glob("*.fis")) if SHARED else []
)


def assert_same(fis: Mamdani, x: np.ndarray, **kw) -> int:
    """Kernel and numpy agree on ``x`` (see the module docstring); returns the rows that fired."""
    assert fis.kernel_for("compiled") == "compiled"
    ref = fis.infer(x, kernel="numpy", **kw)
    got = fis.infer(x, kernel="compiled", **kw)
    np.testing.assert_array_equal(got.fired, ref.fired)
    np.testing.assert_array_equal(np.isnan(got.output), np.isnan(ref.output))
    assert np.max(np.abs(got.firing - ref.firing), initial=0.0) <= 1e-15
    for o, var in enumerate(fis.outputs):
        span = var.hi - var.lo
        both = ~np.isnan(ref.output[:, o])
        error = np.abs(got.output[both, o] - ref.output[both, o])
        assert np.max(error, initial=0.0) <= TOLERANCE * span, (fis.name, o, error.max())
        scale = max(float(np.max(ref.area[:, o], initial=0.0)), np.finfo(float).tiny)
        area_error = np.abs(got.area[:, o] - ref.area[:, o]) / scale
        assert np.max(area_error, initial=0.0) <= TOLERANCE * max(span, 1.0)
    return int(ref.fired.sum())


def sample_inputs(fis: Mamdani, rng: np.random.Generator, n: int) -> np.ndarray:
    """Rows over and 10 % beyond the input ranges, plus the range edges and the term knots."""
    cols = []
    for var in fis.inputs:
        span = var.hi - var.lo
        knots = [p for t in var.terms for p in t.params]
        special = np.array([var.lo, var.hi, *knots])
        col = rng.uniform(var.lo - 0.1 * span, var.hi + 0.1 * span, n)
        col[: n // 4] = rng.choice(special, n // 4)
        cols.append(col)
    return np.column_stack(cols)


# --- the paper's controller ------------------------------------------------------------


@needs_numba
def test_paper_controller_runs_compiled_and_agrees_with_numpy():
    fis = default_config().fis
    assert fis.kernel_for("auto") == "compiled"
    rng = np.random.default_rng(3)
    x = sample_inputs(fis, rng, 40_000)
    assert assert_same(fis, x) > 30_000
    assert assert_same(fis, x, out_of_range="extrapolate") > 30_000
    grid = np.array([[d, phi] for d in (0.0, 0.5, 2.0, 3.5, 20.0) for phi in range(-180, 181, 5)])
    assert_same(fis, grid)


@needs_numba
def test_paper_controller_compiled_is_bitwise_antisymmetric():
    fis = default_config().fis
    rng = np.random.default_rng(8)
    x = np.column_stack([rng.uniform(0, 20, 50_000), rng.uniform(-180, 180, 50_000)])
    x[:2000, 1] = rng.integers(-36, 37, 2000) * 5.0
    y = fis.evaluate(x, kernel="compiled")[:, 0]
    np.testing.assert_array_equal(fis.evaluate(x * [1.0, -1.0], kernel="compiled")[:, 0], -y)
    assert np.abs(y).max() > 20


@needs_numba
def test_one_row_and_empty_batches():
    fis = default_config().fis
    row = np.array([6.0, -100.0])
    np.testing.assert_array_equal(
        fis.evaluate(row, kernel="compiled").shape, fis.evaluate(row, kernel="numpy").shape
    )
    assert abs(fis.evaluate(row, kernel="compiled")[0] - fis.evaluate(row, kernel="numpy")[0]) <= (
        TOLERANCE * 180
    )
    assert fis.evaluate(np.zeros((0, 2)), kernel="compiled").shape == (0, 1)


# --- real .fis files -------------------------------------------------------------------


def fis_cases():
    cases = []
    for path in FIS_FILES:
        try:
            fis = read_fis(path)
        except FisError:  # files the corpus marks as refused
            continue
        if isinstance(fis, Mamdani):
            cases.append(pytest.param(path, id=path.stem))
    return cases


@needs_numba
@pytest.mark.parametrize("path", fis_cases())
def test_real_fis_files(path):
    fis = read_fis(path)
    reason = kernel.unsupported_reason(fis)
    if reason is not None:
        assert fis.kernel_for("auto") == "numpy"
        with pytest.raises(InputError, match="cannot evaluate system"):
            fis.evaluate(np.zeros((1, len(fis.inputs))), kernel="compiled")
        return
    rng = np.random.default_rng(len(path.stem))
    assert fis.kernel_for("auto") == "compiled"
    x = sample_inputs(fis, rng, 3000)
    assert assert_same(fis, x) > 0
    assert_same(fis, x, out_of_range="extrapolate")


def _supported(cases) -> tuple[list, list]:
    """The cases the kernel runs, and those of them whose inputs numpy fuzzifies."""
    supported = [p for p in cases if kernel.unsupported_reason(read_fis(p.values[0])) is None]
    by_numpy = [p for p in supported if not read_fis(p.values[0])._kernel_plan.fuzzify]
    return supported, by_numpy


@needs_numba
def test_most_real_files_are_supported():
    """Of the corpus's 13 Mamdani files the kernel runs 11 (not the bisector one, nor the
    one whose output has terms it cannot integrate exactly); one has inputs of other
    shapes (gaussmf, psigmf) that numpy fuzzifies before the kernel fires the rules."""
    corpus = [p for p in fis_cases() if p.values[0].parent == CORPUS]
    supported, by_numpy = _supported(corpus)
    assert len(corpus) == 13 and len(supported) >= 11
    assert len(by_numpy) >= 1


@needs_numba
def test_most_shared_conformance_files_are_supported():
    if SHARED is None:
        pytest.skip(
            "shared conformance data not found (set FUZZYTRACK_SHARED or clone beside ../shared)"
        )
    supported, by_numpy = _supported(fis_cases())
    assert len(supported) >= 14
    assert len(by_numpy) >= 3  # gaussmf, psigmf... inputs: numpy fires the rules


@needs_numba
def test_inputs_of_other_shapes_are_fired_by_numpy():
    base = default_config().fis
    d = base.inputs[0]
    gauss = tuple(Term(t.name, "gaussmf", (0.8, t.params[1])) for t in d.terms)
    fis = dataclasses.replace(base, inputs=(dataclasses.replace(d, terms=gauss), base.inputs[1]))
    assert not fis._kernel_plan.fuzzify and fis.kernel_for("auto") == "compiled"
    assert assert_same(fis, sample_inputs(fis, np.random.default_rng(4), 5000)) > 4000


# --- random systems --------------------------------------------------------------------


def random_term(rng: np.random.Generator, lo: float, hi: float, name: str) -> Term:
    """trimf/trapmf with knots inside and past ``[lo, hi]``, sometimes shoulders and spikes."""
    span = hi - lo
    shape = "trimf" if rng.random() < 0.5 else "trapmf"
    p = np.sort(rng.uniform(lo - 0.2 * span, hi + 0.2 * span, 3 if shape == "trimf" else 4))
    if rng.random() < 0.2:
        p[1] = p[0]
    if rng.random() < 0.2:
        p[-1] = p[-2]
    if rng.random() < 0.3:
        p = lo + np.round((p - lo) / span * 8) * span / 8
    return Term(name, shape, tuple(p))


def random_system(rng: np.random.Generator, **operators) -> Mamdani:
    """2-3 inputs, 1-2 outputs, NOT on both sides, don't-cares, weights, AND and OR rules."""
    n_in, n_out = int(rng.integers(1, 4)), int(rng.integers(1, 3))
    inputs = tuple(
        Variable(f"x{i}", -1.0, 2.0, tuple(random_term(rng, -1, 2, f"a{k}") for k in range(4)))
        for i in range(n_in)
    )
    scale = [1.0, 1e300, 1e-305][int(rng.integers(0, 3))]  # the last two are rescaled
    outputs = tuple(
        Variable(
            f"y{o}",
            -scale,
            scale,
            tuple(
                random_term(rng, -scale, scale, f"t{k}") for k in range(int(rng.integers(1, 6)))
            ),
        )
        for o in range(n_out)
    )
    rules = []
    for _ in range(int(rng.integers(1, 9))):
        ante = tuple(
            int(rng.integers(0, 5)) * (1 if rng.random() < 0.8 else -1) for _ in range(n_in)
        )
        if not any(ante):
            ante = (1, *ante[1:])
        cons = tuple(
            int(rng.integers(0, len(v.terms) + 1)) * (1 if rng.random() < 0.85 else -1)
            for v in outputs
        )
        if not any(cons):
            cons = (1, *cons[1:])
        weight = 1.0 if rng.random() < 0.5 else float(rng.random())
        connective = "or" if rng.random() < 0.3 else "and"
        rules.append(Rule(ante, cons, weight=weight, connective=connective))
    try:
        return Mamdani(inputs, outputs, tuple(rules), **operators)
    except FisError:  # a consequent with no area in its range: draw another
        return random_system(rng, **operators)


OPERATORS = [
    {"and_method": a, "or_method": o, "imp_method": i, "agg_method": g}
    for a, o, i, g in [
        ("min", "max", "min", "max"),
        ("prod", "probor", "prod", "max"),
        ("min", "probor", "min", "sum"),
        ("prod", "max", "prod", "sum"),
        ("min", "max", "prod", "max"),
        ("prod", "probor", "min", "sum"),
    ]
]


@needs_numba
@pytest.mark.parametrize("operators", OPERATORS, ids=lambda d: "-".join(d.values()))
def test_random_systems(operators):
    rng = np.random.default_rng(sum(map(ord, "".join(operators.values()))))
    fired = 0
    for _ in range(25):
        fis = random_system(rng, **operators)
        x = sample_inputs(fis, rng, 400)
        fired += assert_same(fis, x)
        assert_same(fis, x, out_of_range="extrapolate")
    assert fired > 2000  # not vacuous


@needs_numba
def test_rules_that_never_fire_give_the_default():
    x = Variable("x", 0, 1, (Term("lo", "trimf", (0, 0, 0.5)), Term("far", "trimf", (2, 3, 4))))
    y = Variable("y", -1, 1, (Term("neg", "trimf", (-1, -1, 0)), Term("pos", "trimf", (0, 1, 1))))
    rules = (Rule((2,), (1,)), Rule((1,), (-2,), weight=0.5))
    rows = np.array([[0.0], [0.3], [0.7], [1.0]])
    for default in (float("nan"), 0.25):
        fis = Mamdani((x,), (y,), rules, defaults=(default,))
        got = fis.infer(rows, kernel="compiled")
        assert not got.fired[2:, 0].any() and (got.firing[:, 0] == 0).all()
        np.testing.assert_array_equal(got.output[2:, 0], [default, default])
        assert_same(fis, rows)


@needs_numba
def test_a_large_plan_with_lines_per_interval(monkeypatch):
    """Plans too large for the dense layout keep their lines per interval: forced here."""
    monkeypatch.setattr(engine, "PLAN_BLOCK", 1)
    rng = np.random.default_rng(17)
    for operators in OPERATORS:
        fis = random_system(rng, **operators)
        assert all(p.interval_slots is not None for p in fis._exact_plans)
        assert_same(fis, sample_inputs(fis, rng, 300))


# --- the dispatch ------------------------------------------------------------------------


def test_auto_falls_back_to_numpy_for_what_the_kernel_lacks():
    fis = default_config().fis
    assert fis.kernel_for("numpy") == "numpy"
    assert fis.kernel_for("auto", resolution=200) == "numpy"
    with pytest.raises(InputError, match="exact only"):
        fis.kernel_for("compiled", resolution=200)
    bisector = dataclasses.replace(fis, defuzz_method="bisector")
    assert bisector.kernel_for() == "numpy"
    assert "centroid" in kernel.unsupported_reason(bisector)
    np.testing.assert_array_equal(
        bisector.evaluate([[6.0, 40.0]]), bisector.evaluate([[6.0, 40.0]], kernel="numpy")
    )
    with pytest.raises(InputError, match="kernel must be one of"):
        fis.evaluate([[6.0, 40.0]], kernel="fast")


def test_the_environment_sets_the_default(monkeypatch):
    fis = default_config().fis
    monkeypatch.setenv("FUZZYTRACK_KERNEL", "numpy")
    assert fis.kernel_for() == "numpy" and fis.kernel_for("auto") == kernel.choose_kernel(
        fis, "auto", None
    )
    monkeypatch.setenv("FUZZYTRACK_KERNEL", "fast")
    with pytest.raises(InputError, match="FUZZYTRACK_KERNEL must be one of"):
        fis.evaluate([[6.0, 40.0]])
    assert fis.evaluate([[6.0, 40.0]], kernel="numpy").shape == (1, 1)
    monkeypatch.delenv("FUZZYTRACK_KERNEL")
    assert fis.kernel_for() == "numpy"
    with kernel.use_kernel("auto"):
        assert fis.kernel_for() == ("compiled" if HAS_NUMBA else "numpy")
        with kernel.use_kernel("numpy"):
            assert fis.kernel_for() == "numpy"
        monkeypatch.setenv("FUZZYTRACK_KERNEL", "numpy")
        assert fis.kernel_for() == "numpy"  # the environment takes precedence
        monkeypatch.delenv("FUZZYTRACK_KERNEL")
        assert fis.kernel_for() == ("compiled" if HAS_NUMBA else "numpy")
    assert fis.kernel_for() == "numpy"
    with pytest.raises(InputError, match="kernel must be one of"), kernel.use_kernel("fast"):
        pass


def test_compiled_without_numba_is_a_clear_error(monkeypatch):
    monkeypatch.setattr(kernel, "AVAILABLE", False)
    fis = default_config().fis
    assert fis.kernel_for("auto") == "numpy"
    with pytest.raises(InputError, match="numba is not installed"):
        fis.evaluate([[6.0, 40.0]], kernel="compiled")
    np.testing.assert_array_equal(
        fis.evaluate([[6.0, 40.0]]), fis.evaluate([[6.0, 40.0]], kernel="numpy")
    )


@needs_numba
def test_without_a_cache_folder_the_kernel_still_compiles():
    """A function numba cannot cache (here: no source file) is compiled without a cache."""
    from fuzzytrack.controller import kernel_jit

    namespace: dict = {}
    exec("def double(x):\n    return 2.0 * x\n", namespace)
    compiled = kernel_jit._jit(namespace["double"])
    assert compiled(1.5) == 3.0
