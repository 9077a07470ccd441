"""The tests' Sugeno systems, as ``.fis`` texts (:func:`fis_text.fis_text`).

* :data:`ZERO` - zero order, one input, ``wtaver``, weights;
* :data:`FIRST` - first order, two inputs, ``wtaver``, min/max, NOT, OR, don't care,
  weights, a gaussmf input;
* :data:`WTSUM` - first order, two inputs, ``wtsum``, prod/probor, NOT, OR, weights,
  and inputs where no rule fires;
* :data:`TIPPER` - a tipper-like system (service and food, gaussmf and trapmf
  inputs, two outputs: a linear tip and a constant rating), prod/probor;
* :data:`MIXED` - first order, three inputs, sigmoid/bell/pimf inputs, ``wtaver``,
  a linear consequent with negative coefficients and a rule that shares a
  consequent term with another.
"""

from __future__ import annotations

from fis_text import fis_text
from fuzzytrack.controller.config import default_config
from fuzzytrack.controller.sugeno import Consequent, Sugeno, SugenoOutput

SUGENO = ("prod", "probor", "prod", "sum")

ZERO = fis_text(
    "zero_order",
    [("x", "0 10", ("'lo':'trimf',[0 0 6]", "'hi':'trimf',[4 10 10]", "'mid':'trimf',[3 5 7]"))],
    [("z", "-5 5", ("'c':'constant',[2]", "'d':'constant',[-1]", "'e':'constant',[4.5]"))],
    ["1, 1 (1) : 1", "3, 2 (0.7) : 1", "2, 3 (1) : 1"],
    defuzz="wtaver",
    kind="sugeno",
    methods=SUGENO,
)

FIRST = fis_text(
    "first_order",
    [
        ("e", "-1 1", ("'neg':'trimf',[-1 -1 0.2]", "'pos':'trimf',[-0.2 1 1]")),
        ("de", "-2 2", ("'slow':'gaussmf',[0.8 0]", "'fast':'trapmf',[0.5 1.5 2 2]")),
    ],
    [
        (
            "u",
            "-10 10",
            (
                "'a':'linear',[2 -1 0.5]",
                "'b':'linear',[-3 0.25 1]",
                "'c':'constant',[-2]",
            ),
        )
    ],
    ["1 1, 1 (1) : 1", "2 -1, 2 (0.6) : 1", "0 2, 3 (1) : 1", "-1 2, 1 (0.8) : 2"],
    defuzz="wtaver",
    kind="sugeno",
)

WTSUM = fis_text(
    "weighted_sum",
    [
        ("p", "0 4", ("'small':'trimf',[0 0 1.5]", "'large':'trapmf',[2.5 3 4 4]")),
        ("q", "-3 3", ("'left':'zmf',[-3 -1]", "'right':'smf',[1 3]")),
    ],
    [("y", "-20 20", ("'f':'linear',[1.5 -2 0.25]", "'g':'constant',[3]"))],
    ["1 1, 1 (1) : 1", "2 -2, 2 (0.5) : 1", "1 2, 2 (0.9) : 2"],
    defuzz="wtsum",
    kind="sugeno",
    methods=SUGENO,
)

TIPPER = fis_text(
    "tipper_sugeno",
    [
        (
            "service",
            "0 10",
            (
                "'poor':'gaussmf',[1.5 0]",
                "'good':'gaussmf',[1.5 5]",
                "'excellent':'gaussmf',[1.5 10]",
            ),
        ),
        ("food", "0 10", ("'rancid':'trapmf',[-2 0 1 3]", "'delicious':'trapmf',[7 9 10 12]")),
    ],
    [
        (
            "tip",
            "0 30",
            (
                "'cheap':'linear',[0.2 0.1 3]",
                "'average':'linear',[0.5 0.5 10]",
                "'generous':'linear',[1 0.8 15]",
            ),
        ),
        ("rating", "0 1", ("'low':'constant',[0.1]", "'high':'constant',[0.9]")),
    ],
    ["1 1, 1 1 (1) : 2", "2 0, 2 0 (1) : 1", "3 2, 3 2 (1) : 2"],
    defuzz="wtaver",
    kind="sugeno",
    methods=SUGENO,
)

MIXED = fis_text(
    "mixed",
    [
        ("a", "0 1", ("'up':'sigmf',[12 0.5]", "'down':'sigmf',[-12 0.5]")),
        ("b", "-5 5", ("'mid':'gbellmf',[2 3 0]", "'edge':'pimf',[-5 -4 -3 -1]")),
        ("c", "0 100", ("'cold':'trimf',[0 0 60]", "'hot':'trimf',[40 100 100]")),
    ],
    [
        (
            "out",
            "-50 50",
            (
                "'k1':'linear',[-4 1.5 0.1 -2]",
                "'k2':'linear',[3 -0.5 -0.2 7]",
                "'k3':'constant',[0]",
            ),
        )
    ],
    [
        "1 1 1, 1 (1) : 1",
        "2 2 0, 2 (0.75) : 1",
        "1 -2 2, 2 (1) : 2",
        "0 1 2, 3 (0.5) : 1",
        "2 0 1, 1 (1) : 1",
    ],
    defuzz="wtaver",
    kind="sugeno",
)

#: Every system, by name.
SYSTEMS = {"zero": ZERO, "first": FIRST, "wtsum": WTSUM, "tipper": TIPPER, "mixed": MIXED}


def paper_like(order: int) -> Sugeno:
    """The paper's controller with each output set replaced by its peak (order 0), or by
    the peak plus a small linear term in d and phi (order 1): a real-looking system."""
    mamdani = default_config().fis
    out = mamdani.outputs[0]
    terms = []
    for k, t in enumerate(out.terms):
        peak = 0.5 * (t.params[1] + t.params[-2])
        params = (peak,) if order == 0 else (0.1 * (k - 3), -0.05 + 0.02 * k, peak)
        terms.append(Consequent(t.name, "constant" if order == 0 else "linear", params))
    output = SugenoOutput(out.name, out.lo, out.hi, tuple(terms))
    return Sugeno(mamdani.inputs, (output,), mamdani.rules, and_method="min", name="paper_tsk")
