"""An independent brute-force Mamdani reference for the controller tests.

Nothing here uses the engine's numerics: the membership functions are
written from the MATLAB Fuzzy Logic Toolbox documentation, inference follows
MATLAB's ``evalfis`` description rule by rule (no merging of rules, no
breakpoints), and defuzzification samples the output universe densely.  The
tests compare :mod:`controller` against it.  Only the *data* of a system (its
variables, terms, rules and method names) is read from a
:class:`fuzzytrack.controller.engine.Mamdani`.

The module also locates the shared conformance data (``../shared``).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.membership import SHAPES
from fuzzytrack.controller.rules import Rule
from fuzzytrack.controller.variable import Term, Variable
from hypothesis import reject
from hypothesis import strategies as st

# --- MATLAB's documented membership functions ------------------------------------------


def _ramp(x: np.ndarray, a: float, b: float) -> np.ndarray:
    """(x - a) / (b - a) for a != b."""
    return (x - a) / (b - a)


def matlab_mf(shape: str, params: tuple[float, ...], x: np.ndarray) -> np.ndarray:
    """Membership of ``x`` in a MATLAB MF, from the documented piecewise formulas.

    Degenerate feet/shoulders (a == b etc.) follow MATLAB's implementation:
    the membership is 1 at the peak/shoulder point itself.  (Branches not taken
    may overflow; that is silenced here, the selected values are finite.)
    """
    with np.errstate(over="ignore", invalid="ignore"):
        return _matlab_mf(shape, params, np.asarray(x, dtype=float))


def _matlab_mf(shape: str, params: tuple[float, ...], x: np.ndarray) -> np.ndarray:
    p = [float(v) for v in params]
    if shape == "trimf":
        a, b, c = p
        left = np.where(x < a, 0.0, np.where(x >= b, 1.0, _ramp(x, a, b) if b > a else 1.0))
        right = np.where(x > c, 0.0, np.where(x <= b, 1.0, (c - x) / (c - b) if c > b else 1.0))
        return np.minimum(left, right)
    if shape == "trapmf":
        a, b, c, d = p
        left = np.where(x < a, 0.0, np.where(x >= b, 1.0, _ramp(x, a, b) if b > a else 1.0))
        right = np.where(x > d, 0.0, np.where(x <= c, 1.0, (d - x) / (d - c) if d > c else 1.0))
        return np.minimum(left, right)
    if shape == "gaussmf":
        sigma, c = p
        return np.exp(-((x - c) ** 2) / (2.0 * sigma**2))
    if shape == "gauss2mf":
        s1, c1, s2, c2 = p
        f1 = np.where(x <= c1, np.exp(-((x - c1) ** 2) / (2.0 * s1**2)), 1.0)
        f2 = np.where(x >= c2, np.exp(-((x - c2) ** 2) / (2.0 * s2**2)), 1.0)
        return f1 * f2
    if shape == "gbellmf":
        a, b, c = p
        return 1.0 / (1.0 + np.abs((x - c) / a) ** (2.0 * b))
    if shape == "sigmf":
        a, c = p
        return 1.0 / (1.0 + np.exp(-a * (x - c)))
    if shape == "dsigmf":
        a1, c1, a2, c2 = p
        return np.abs(_matlab_mf("sigmf", (a1, c1), x) - _matlab_mf("sigmf", (a2, c2), x))
    if shape == "psigmf":
        a1, c1, a2, c2 = p
        return _matlab_mf("sigmf", (a1, c1), x) * _matlab_mf("sigmf", (a2, c2), x)
    if shape == "smf":
        a, b = p
        if a >= b:
            return (x >= (a + b) / 2.0).astype(float)
        m = (a + b) / 2.0
        return np.select(
            [x <= a, x <= m, x <= b],
            [0.0, 2.0 * ((x - a) / (b - a)) ** 2, 1.0 - 2.0 * ((x - b) / (b - a)) ** 2],
            1.0,
        )
    if shape == "zmf":
        a, b = p
        if a >= b:
            return (x <= (a + b) / 2.0).astype(float)
        m = (a + b) / 2.0
        return np.select(
            [x <= a, x <= m, x <= b],
            [1.0, 1.0 - 2.0 * ((x - a) / (b - a)) ** 2, 2.0 * ((x - b) / (b - a)) ** 2],
            0.0,
        )
    if shape == "pimf":
        a, b, c, d = p
        return _matlab_mf("smf", (a, b), x) * _matlab_mf("zmf", (c, d), x)
    raise ValueError(f"unknown MF {shape}")


# --- inference, rule by rule -----------------------------------------------------------


def ref_firing(fis, x: np.ndarray) -> np.ndarray:
    """Firing strength of each rule, ``(N, R)``, MATLAB's way (inputs already clipped)."""
    x = np.asarray(x, dtype=float)
    out = np.empty((x.shape[0], len(fis.rules)))
    for r, rule in enumerate(fis.rules):
        degrees = []
        for i, code in enumerate(rule.antecedent):
            if code == 0:
                degrees.append(np.full(x.shape[0], 1.0 if rule.connective == "and" else 0.0))
                continue
            term = fis.inputs[i].terms[abs(code) - 1]
            mu = matlab_mf(term.shape, term.params, x[:, i])
            degrees.append(1.0 - mu if code < 0 else mu)
        acc = degrees[0]
        for deg in degrees[1:]:
            if rule.connective == "and":
                acc = np.minimum(acc, deg) if fis.and_method == "min" else acc * deg
            else:
                acc = np.maximum(acc, deg) if fis.or_method == "max" else acc + deg - acc * deg
        out[:, r] = rule.weight * acc
    return out


def ref_aggregate(fis, o: int, firing: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Aggregated output set of output ``o`` at the points ``x`` (1-D), ``(N, len(x))``."""
    x = np.asarray(x, dtype=float)
    total = np.zeros((firing.shape[0], x.size))
    for r, rule in enumerate(fis.rules):
        code = rule.consequent[o]
        if code == 0:
            continue
        term = fis.outputs[o].terms[abs(code) - 1]
        mu = matlab_mf(term.shape, term.params, x)[None, :]
        if code < 0:
            mu = 1.0 - mu
        a = firing[:, r : r + 1]
        implied = np.minimum(mu, a) if fis.imp_method == "min" else mu * a
        if fis.agg_method == "max":
            total = np.maximum(total, implied)
        elif fis.agg_method == "sum":
            total = total + implied
        else:
            total = total + implied - total * implied
    return total


def midpoints(lo: float, hi: float, n: int) -> np.ndarray:
    """``n`` midpoints of a uniform grid on ``[lo, hi]`` (FuzzyLite's sampling)."""
    return lo + (np.arange(n) + 0.5) * ((hi - lo) / n)


#: Relative tolerance for "is a maximum" on samples, as MATLAB's max of samples is exact.
MAX_REL = 1e-12


def ref_defuzz(method: str, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Defuzzify sampled aggregates ``y`` (``(N, P)``) at the points ``x`` (``(P,)``).

    Centroid: sum(x y) / sum(y).  Bisector: the first sample at which the running
    area reaches half the total.  som/lom: first/last maximising sample; mom: their
    midpoint (FuzzyLite's definition).  NaN where the area is zero.
    """
    area = y.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        if method == "centroid":
            value = (y * x).sum(axis=1) / area
        elif method == "bisector":
            cum = np.cumsum(y, axis=1)
            value = x[np.argmax(cum >= cum[:, -1:] / 2.0, axis=1)]
        else:
            ymax = y.max(axis=1, keepdims=True)
            at = y >= ymax - MAX_REL * np.maximum(ymax, 1.0)
            som = x[np.argmax(at, axis=1)]
            lom = x[x.size - 1 - np.argmax(at[:, ::-1], axis=1)]
            value = {"som": som, "lom": lom, "mom": (som + lom) / 2.0}[method]
    return np.where(area > 0, value, np.nan)


def clip_inputs(fis, x: np.ndarray) -> np.ndarray:
    """Inputs clipped to their ranges (MATLAB's policy), written out per column."""
    x = np.array(x, dtype=float)
    for i, var in enumerate(fis.inputs):
        x[:, i] = np.minimum(np.maximum(x[:, i], var.lo), var.hi)
    return x


# --- error bounds of the dense midpoint reference --------------------------------------


def slope_variation(y: np.ndarray, h: float) -> np.ndarray:
    """Estimate of the total variation of ``f'`` per row from samples ``y`` (spacing ``h``).

    ``2 sum |second difference| / h`` (doubled for safety: a kink spreads its slope
    change over neighbouring second differences), plus ``4 max |slope|`` for up to
    two kinks in the end half-cells, which no second difference sees.  Valid when
    every ramp inside the range is wider than a couple of cells.
    """
    inner = 2.0 * np.abs(np.diff(y, n=2, axis=1)).sum(axis=1) / h
    ends = 4.0 * np.abs(np.diff(y, axis=1)).max(axis=1) / h
    return inner + ends


def area_error_bound(tv: np.ndarray, h: float) -> np.ndarray:
    """Bound ``TV(f') h^2 / 8`` on the midpoint-rule error of ``int f``, per row."""
    return tv * h**2 / 8.0


def centroid_error_bound(y: np.ndarray, h: float, span: float, tv: np.ndarray) -> np.ndarray:
    """Bound on |exact centroid - midpoint-rule centroid| per row of samples ``y``.

    For an aggregate ``f`` that is continuous on the open output range with ``f'``
    of bounded variation (piecewise linear, or piecewise smooth), the midpoint rule
    with cell width ``h`` is exact for ``int f`` on every cell where ``f`` is linear;
    a kink with slope change ``ds`` inside a cell costs at most ``|ds| h^2 / 8``
    (curvature likewise, per unit of slope change).  Hence
    ``E_A <= TV(f') h^2 / 8``.  For ``int (x - xc) f`` (``xc`` the centre), the
    linear cells add ``-(h^2 / 12) (f(hi) - f(lo))`` in total, and each kink at
    most ``|ds| (span / 2 + h) h^2 / 8``.  The centroid then errs by at most
    ``(E_M + (span / 2) E_A) / (A - E_A)``; a rounding floor of ``1e-12 span``
    is added.  ``tv`` is :func:`slope_variation` of ``y``.
    """
    fmax = y.max(axis=1)
    e_area = area_error_bound(tv, h)
    e_moment = fmax * h**2 / 6.0 + tv * (span / 2.0 + h) * h**2 / 8.0
    area = y.sum(axis=1) * h
    with np.errstate(divide="ignore"):
        bound = (e_moment + 0.5 * span * e_area) / np.maximum(area - e_area, 0.0)
    return bound + 1e-12 * span


# --- hypothesis strategies: random valid systems ------------------------------------


@st.composite
def terms(draw, lo: float, hi: float, name: str, linear_only: bool) -> Term:
    """A valid term of a random shape over ``[lo, hi]`` (parameters may reach beyond it)."""
    span = hi - lo
    shape = draw(st.sampled_from(["trimf", "trapmf"] if linear_only else sorted(SHAPES)))
    k = len(SHAPES[shape].params)
    u = st.floats(lo - 0.3 * span, hi + 0.3 * span, allow_nan=False)
    width = st.floats(0.02 * span, span, allow_nan=False)
    if shape in ("trimf", "trapmf", "pimf"):
        params = sorted(draw(st.lists(u, min_size=k, max_size=k)))
    elif shape in ("gaussmf",):
        params = [draw(width), draw(u)]
    elif shape == "gauss2mf":
        params = [draw(width), draw(u), draw(width), draw(u)]
    elif shape == "gbellmf":
        params = [draw(width), draw(st.floats(0.3, 5)), draw(u)]
    elif shape in ("sigmf",):
        params = [draw(st.floats(-20, 20).map(lambda a: a / span)), draw(u)]
    elif shape in ("dsigmf", "psigmf"):
        params = [draw(st.floats(-20, 20).map(lambda a: a / span)), draw(u)] * 1 + [
            draw(st.floats(-20, 20).map(lambda a: a / span)),
            draw(u),
        ]
    else:  # smf, zmf
        params = draw(st.lists(u, min_size=2, max_size=2))
    return Term(name, shape, tuple(params))


@st.composite
def systems(draw, linear: bool | None = None) -> Mamdani:
    """A random valid Mamdani system: 1-3 inputs, 1-2 outputs, 1-6 rules, any methods.

    ``linear=True`` draws trimf/trapmf outputs only (``None``: either, at random).
    """

    def variable(name: str, linear_only: bool) -> Variable:
        lo = draw(st.floats(-100, 100))
        hi = lo + draw(st.floats(0.1, 200))
        n = draw(st.integers(1, 4))
        return Variable(
            name, lo, hi, tuple(draw(terms(lo, hi, f"{name}t{k}", linear_only)) for k in range(n))
        )

    linear = draw(st.booleans()) if linear is None else linear
    inputs = tuple(variable(f"in{i}", False) for i in range(draw(st.integers(1, 3))))
    outputs = tuple(variable(f"out{i}", linear) for i in range(draw(st.integers(1, 2))))
    code = lambda var: st.integers(-len(var.terms), len(var.terms))  # noqa: E731
    rules = []
    for _ in range(draw(st.integers(1, 6))):
        ante = [draw(code(v)) for v in inputs]
        cons = [draw(code(v)) for v in outputs]
        if all(a == 0 for a in ante):
            ante[0] = 1
        if all(c == 0 for c in cons):
            cons[0] = 1
        rules.append(Rule(ante, cons, draw(st.floats(0, 1)), draw(st.sampled_from(["and", "or"]))))
    try:
        return Mamdani(
            inputs,
            outputs,
            tuple(rules),
            and_method=draw(st.sampled_from(["min", "prod"])),
            or_method=draw(st.sampled_from(["max", "probor"])),
            imp_method=draw(st.sampled_from(["min", "prod"])),
            agg_method=draw(st.sampled_from(["max", "sum", "probor"])),
            defuzz_method=draw(st.sampled_from(["centroid", "bisector", "mom", "som", "lom"])),
        )
    except FisError:  # an output term with no area in its range: never defuzzified
        reject()


# --- shared conformance data -----------------------------------------------------------


def shared_dir() -> Path | None:
    """The shared data folder, ``$FUZZYTRACK_SHARED`` or ``<clone>/../shared``; None if absent."""
    env = os.environ.get("FUZZYTRACK_SHARED")
    path = Path(env) if env else Path(__file__).resolve().parents[1].parent / "shared"
    return path if (path / "conformance").is_dir() else None


def read_fld(path: Path) -> tuple[list[str], np.ndarray]:
    """Header and values of a FuzzyLite ``.fld`` file (``nan`` allowed)."""
    lines = [ln.split() for ln in path.read_text().splitlines() if ln.strip()]
    return lines[0], np.array([[float(v) for v in row] for row in lines[1:]])
