"""FuzzyLite language (``.fll``): write a Mamdani or Sugeno system.

The text is read by the C++ FuzzyLite tool (Debian's ``fuzzylite`` 6) and by
pyfuzzylite 8, so a system built here can be evaluated by both peers::

    Engine: paper
    InputVariable: d
      enabled: true
      range: 0 20
      lock-range: true
      term: near Trapezoid 0 0 0.5 2
    ...
    OutputVariable: dtheta
      enabled: true
      range: -45 45
      lock-range: false
      aggregation: Maximum
      defuzzifier: Centroid 1000
      default: nan
      lock-previous: false
      term: vr Trapezoid -45 -45 -30 -15
    ...
    RuleBlock: rules
      enabled: true
      conjunction: Minimum
      disjunction: Maximum
      implication: Minimum
      activation: General
      rule: if d is near and phi is rb then dtheta is vr

Mapping from MATLAB (checked against FuzzyLite's term definitions):

========  ======================  ==========================================
MATLAB    FuzzyLite term          FuzzyLite parameters (from MATLAB's)
========  ======================  ==========================================
trimf     Triangle                a b c
trapmf    Trapezoid               a b c d
gaussmf   Gaussian                mean=c sd=sigma
gauss2mf  GaussianProduct         meanA=c1 sdA=sig1 meanB=c2 sdB=sig2
gbellmf   Bell                    center=c width=|a| slope=b
sigmf     Sigmoid                 inflection=c slope=a
dsigmf    SigmoidDifference       left=c1 rising=a1 falling=a2 right=c2
psigmf    SigmoidProduct          left=c1 rising=a1 falling=a2 right=c2
smf       SShape                  start=a end=b
zmf       ZShape                  start=a end=b
pimf      PiShape                 a b c d
========  ======================  ==========================================

Norms: min -> Minimum, prod -> AlgebraicProduct, max -> Maximum, probor ->
AlgebraicSum, sum -> UnboundedSum.  Defuzzifiers: centroid -> Centroid,
bisector -> Bisector, mom -> MeanOfMaximum, som -> SmallestOfMaximum, lom ->
LargestOfMaximum, each with the sampling ``resolution``.  Rules: a negated
antecedent is written ``is not``, a weight other than 1 as ``with w``, a
"don't care" input is left out, OR rules use ``or``.

A :class:`~fuzzytrack.controller.sugeno.Sugeno` system is written as FuzzyLite's
importer writes a MATLAB Sugeno ``.fis``: output terms ``Constant c`` and
``Linear a_1 ... a_n c`` (the same order as MATLAB's), ``defuzzifier:
WeightedAverage Automatic`` (``wtaver``) or ``WeightedSum Automatic``
(``wtsum``), and the aggregation and implication of ``AggMethod`` and
``ImpMethod`` (``UnboundedSum``, ``AlgebraicProduct`` for MATLAB's
``sum``/``prod``).  FuzzyLite 6's weighted defuzzifiers use neither (checked
with the C++ tool: ``Maximum``, ``UnboundedSum`` and ``none`` give the same
numbers when two rules conclude one term), so its results are MATLAB's.

Known differences between the peers and fuzzytrack (none affects the paper's
controller or the conformance systems):

* FuzzyLite applies a hedge in a *consequent* to the activation degree, not to
  the output set, so MATLAB's negated consequent (``1 - mu``) cannot be written;
  :func:`format_fll` refuses such a system.
* ``smf``/``zmf`` with ``a >= b`` (a step) and ``mom`` when the maximum is
  reached on disjoint plateaus are defined differently by the three programs.
* FuzzyLite's C++ Triangle/Trapezoid compare ``x`` with the vertices within
  1e-6, so an input within 1e-6 of a vertex can get a slightly different degree.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from fuzzytrack.controller.errors import FisError
from fuzzytrack.controller.sugeno import Consequent, FuzzySystem, Sugeno
from fuzzytrack.controller.variable import Term, Variable
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "FLL_TERMS",
    "fll_rule",
    "fll_term",
    "format_fld",
    "format_fll",
    "parse_fld",
    "write_fll",
]

#: FuzzyLite term and, for each of its parameters, the index of the MATLAB parameter.
FLL_TERMS: dict[str, tuple[str, tuple[int, ...]]] = {
    "trimf": ("Triangle", (0, 1, 2)),
    "trapmf": ("Trapezoid", (0, 1, 2, 3)),
    "gaussmf": ("Gaussian", (1, 0)),
    "gauss2mf": ("GaussianProduct", (1, 0, 3, 2)),
    "gbellmf": ("Bell", (2, 0, 1)),
    "sigmf": ("Sigmoid", (1, 0)),
    "dsigmf": ("SigmoidDifference", (1, 0, 2, 3)),
    "psigmf": ("SigmoidProduct", (1, 0, 2, 3)),
    "smf": ("SShape", (0, 1)),
    "zmf": ("ZShape", (0, 1)),
    "pimf": ("PiShape", (0, 1, 2, 3)),
}

#: FuzzyLite class of each MATLAB norm name.
FLL_TNORMS = {"min": "Minimum", "prod": "AlgebraicProduct"}
FLL_SNORMS = {"max": "Maximum", "probor": "AlgebraicSum", "sum": "UnboundedSum"}
#: FuzzyLite class of each MATLAB defuzzification method.
FLL_DEFUZZIFIERS = {
    "centroid": "Centroid",
    "bisector": "Bisector",
    "mom": "MeanOfMaximum",
    "som": "SmallestOfMaximum",
    "lom": "LargestOfMaximum",
}
#: FuzzyLite class of each MATLAB Sugeno defuzzification method and output function.
FLL_SUGENO_DEFUZZIFIERS = {"wtaver": "WeightedAverage", "wtsum": "WeightedSum"}
FLL_CONSEQUENTS = {"constant": "Constant", "linear": "Linear"}
#: Default number of samples of the output range (pyfuzzylite's default resolution).
DEFAULT_RESOLUTION = 1000

# Words FuzzyLite's rule parser gives a meaning: a name equal to one is misread.
_RESERVED = frozenset("if is then and or with not very somewhat seldom extremely any".split())
_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*$")


def _fmt(value: float) -> str:
    """Shortest text that reads back as the same float (``nan``, ``inf`` as FuzzyLite has them)."""
    if math.isnan(value):
        return "nan"
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def _check_name(name: str, what: str) -> str:
    if not _NAME.match(name):
        raise FisError(
            f"{what} {name!r} cannot be written as FuzzyLite language: a name must be a letter "
            "or '_' followed by letters, digits, '_' or '.'"
        )
    if name in _RESERVED:
        raise FisError(
            f"{what} {name!r} cannot be written as FuzzyLite language: it is a keyword or hedge "
            f"of FuzzyLite's rule parser ({', '.join(sorted(_RESERVED))})"
        )
    return name


def fll_term(term: Term | Consequent) -> str:
    """The FuzzyLite term of a MATLAB term: ``"name Class p1 p2 ..."``.

    Parameters
    ----------
    term : Term or Consequent
        A MATLAB membership function, or a Sugeno output function (``Constant c``,
        ``Linear a_1 ... a_n c``).

    Returns
    -------
    str
        FuzzyLite's term line (without ``term:``).

    Raises
    ------
    FisError
        If the name cannot be written or the shape has no FuzzyLite equivalent.
    """
    _check_name(term.name, "term")
    if isinstance(term, Consequent):
        return " ".join([term.name, FLL_CONSEQUENTS[term.shape], *(_fmt(p) for p in term.params)])
    if term.shape not in FLL_TERMS:
        raise FisError(f"term {term.name!r}: {term.shape} has no FuzzyLite equivalent")
    cls, order = FLL_TERMS[term.shape]
    params = [term.params[i] for i in order]
    if term.shape == "gbellmf":
        # MATLAB uses |(x - c) / a|, FuzzyLite |x - c| / width: the sign of a is irrelevant.
        params[1] = abs(params[1])
    return " ".join([term.name, cls, *(_fmt(p) for p in params)])


def _input_lines(var: Variable, clip_inputs: bool) -> list[str]:
    lines = [
        f"InputVariable: {_check_name(var.name, 'input variable')}",
        "  enabled: true",
        f"  range: {_fmt(var.lo)} {_fmt(var.hi)}",
        f"  lock-range: {'true' if clip_inputs else 'false'}",
    ]
    return lines + [f"  term: {fll_term(t)}" for t in var.terms]


def _output_lines(fis: FuzzySystem, o: int, resolution: int) -> list[str]:
    var = fis.outputs[o]
    if isinstance(fis, Sugeno):
        defuzzifier = f"{FLL_SUGENO_DEFUZZIFIERS[fis.defuzz_method]} Automatic"
    else:
        defuzzifier = f"{FLL_DEFUZZIFIERS[fis.defuzz_method]} {resolution}"
    lines = [
        f"OutputVariable: {_check_name(var.name, 'output variable')}",
        "  enabled: true",
        f"  range: {_fmt(var.lo)} {_fmt(var.hi)}",
        "  lock-range: false",
        f"  aggregation: {FLL_SNORMS[fis.agg_method]}",
        f"  defuzzifier: {defuzzifier}",
        f"  default: {_fmt(fis.defaults[o])}",
        "  lock-previous: false",
    ]
    return lines + [f"  term: {fll_term(t)}" for t in var.terms]


def _proposition(var: Variable, code: int) -> str:
    term = var.terms[abs(code) - 1].name
    return f"{var.name} is {'not ' if code < 0 else ''}{term}"


def fll_rule(fis: FuzzySystem, number: int) -> str:
    """The FuzzyLite text of rule ``number`` (0-based): ``"if ... then ... [with w]"``.

    Parameters
    ----------
    fis : Mamdani or Sugeno
        The system.
    number : int
        Index of the rule in ``fis.rules``.

    Returns
    -------
    str
        The rule in FuzzyLite's language.

    Raises
    ------
    FisError
        If the rule negates a consequent (FuzzyLite has no equivalent).
    """
    rule = fis.rules[number]
    joiner = f" {rule.connective} "
    premises = [
        _proposition(var, code)
        for var, code in zip(fis.inputs, rule.antecedent, strict=True)
        if code != 0
    ]
    conclusions = []
    for var, code in zip(fis.outputs, rule.consequent, strict=True):
        if code < 0:
            raise FisError(
                f"rule {number + 1}: the consequent 'not {var.terms[-code - 1].name}' of "
                f"output {var.name!r} cannot be written as FuzzyLite language (FuzzyLite "
                "applies a consequent's hedge to the activation degree, MATLAB negates the set)"
            )
        if code > 0:
            conclusions.append(_proposition(var, code))
    text = f"if {joiner.join(premises)} then {' and '.join(conclusions)}"
    if rule.weight != 1.0:
        text += f" with {_fmt(rule.weight)}"
    return text


def format_fll(
    fis: FuzzySystem, *, resolution: int = DEFAULT_RESOLUTION, clip_inputs: bool = True
) -> str:
    """The FuzzyLite language text of a Mamdani or Sugeno system.

    Parameters
    ----------
    fis : Mamdani or Sugeno
        The system.
    resolution : int
        Samples of each output range used by FuzzyLite's defuzzifier (midpoint
        rule); fuzzytrack's ``evaluate(..., resolution=resolution)`` computes the
        same numbers.  Checked, but not written, for a Sugeno system (its
        weighted defuzzifiers sample nothing).
    clip_inputs : bool
        Write ``lock-range: true`` for the inputs, so FuzzyLite clips inputs to
        their range as fuzzytrack does by default (``out_of_range="clip"``); with
        False FuzzyLite extrapolates (fuzzytrack's ``"extrapolate"``).

    Returns
    -------
    str
        The ``.fll`` text, ending with a newline.

    Raises
    ------
    FisError
        If a name cannot be written, a consequent is negated, or ``resolution``
        is not a positive integer.
    """
    if isinstance(resolution, bool) or not isinstance(resolution, int) or resolution < 1:
        raise FisError(f"resolution must be a positive integer, got {resolution!r}")
    name = re.sub(r"[^A-Za-z0-9_.]", "_", fis.name) or "fis"
    lines = [f"Engine: {name}"]
    for var in fis.inputs:
        lines += _input_lines(var, clip_inputs)
    for o in range(len(fis.outputs)):
        lines += _output_lines(fis, o, resolution)
    lines += [
        "RuleBlock: rules",
        "  enabled: true",
        f"  conjunction: {FLL_TNORMS[fis.and_method]}",
        f"  disjunction: {FLL_SNORMS[fis.or_method]}",
        f"  implication: {FLL_TNORMS[fis.imp_method]}",
        "  activation: General",
    ]
    lines += [f"  rule: {fll_rule(fis, r)}" for r in range(len(fis.rules))]
    return "\n".join(lines) + "\n"


def write_fll(
    fis: FuzzySystem,
    path: str | Path,
    *,
    resolution: int = DEFAULT_RESOLUTION,
    clip_inputs: bool = True,
) -> Path:
    """Write a system as a FuzzyLite ``.fll`` file (see :func:`format_fll`); returns the path.

    Parameters
    ----------
    fis : Mamdani or Sugeno
        The system.
    path : str or Path
        The file written.
    resolution : int, optional
        FuzzyLite's defuzzifier resolution (samples of the output universe).
    clip_inputs : bool, optional
        Whether inputs outside their range are clipped to it (``lock-range``).

    Returns
    -------
    Path
        ``path``.
    """
    p = Path(path)
    p.write_text(format_fll(fis, resolution=resolution, clip_inputs=clip_inputs), encoding="utf-8")
    return p


def format_fld(names: Sequence[str], values: ArrayLike) -> str:
    """A FuzzyLite data set (``.fld``): a header of ``names`` and one row per line.

    Values are written with 17 significant digits, so FuzzyLite reads back the
    very same doubles.

    Parameters
    ----------
    names : sequence of str
        Column names (the variables).
    values : array_like, shape (N, len(names))
        One row per data point.

    Returns
    -------
    str
        The ``.fld`` text.
    """
    rows = np.asarray(values, dtype=float)
    if rows.ndim != 2 or rows.shape[1] != len(names):
        raise FisError(f"values must have shape (N, {len(names)}), got {rows.shape}")
    lines = [" ".join(names)]
    lines += [" ".join(f"{v:.17g}" for v in row) for row in rows]
    return "\n".join(lines) + "\n"


def parse_fld(text: str, path: str = "<string>") -> tuple[list[str], NDArray[np.float64]]:
    """Read a FuzzyLite data set: ``(names, values)`` with ``values`` of shape (N, len(names)).

    Lines starting with ``#`` are skipped; ``nan`` reads as NaN.

    Parameters
    ----------
    text : str
        The ``.fld`` text.
    path : str, optional
        Name of the document, for error messages.

    Returns
    -------
    names : list of str
        Column names.
    values : ndarray, shape (N, len(names))
        The data, one row per line.

    Raises
    ------
    FisError
        If there is no header or a row has the wrong number of numbers.
    """
    lines = [ln.split() for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    if not lines:
        raise FisError("the data set is empty (expected a header of variable names)", path)
    names, rows = lines[0], []
    for number, parts in enumerate(lines[1:], start=2):
        if len(parts) != len(names):
            raise FisError(f"expected {len(names)} numbers, got {len(parts)}", path, number)
        try:
            rows.append([float(p) for p in parts])
        except ValueError:
            raise FisError(f"expected numbers, got {' '.join(parts)!r}", path, number) from None
    return names, np.array(rows, dtype=float).reshape(len(rows), len(names))
