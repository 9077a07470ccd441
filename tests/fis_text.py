"""MATLAB ``.fis`` texts of the tests' small systems, written by one function.

:func:`fis_text` writes the ``[System]`` section and the numbered variable sections,
so a test names only what its system is made of.  :data:`DIMMER` is the one-input
system whose outputs are known by hand (see ``test_cmd_fis_eval``).
"""

from __future__ import annotations

from collections.abc import Sequence

#: A variable: name, range as the file writes it (``"0 1"``), and its MF lines'
#: right-hand sides (``"'DARK':'trimf',[0 0.25 0.5]"``).
Variable = tuple[str, str, Sequence[str]]


def fis_text(
    name: str,
    inputs: Sequence[Variable],
    outputs: Sequence[Variable],
    rules: Sequence[str],
    *,
    defuzz: str = "centroid",
    kind: str = "mamdani",
    methods: Sequence[str] = ("min", "max", "min", "max"),
) -> str:
    """The text of a ``.fis`` file (Mamdani, min/max/min/max, as MATLAB's default).

    Parameters
    ----------
    name : str
        The system's name.
    inputs, outputs : sequence of (str, str, sequence of str)
        Each variable's name, range (``"0 20"``) and membership functions.
    rules : sequence of str
        The rule lines (``"1 2, 1 (1) : 1"``).
    defuzz : str, optional
        The defuzzification method.
    kind : str, optional
        The ``Type`` (``"sugeno"`` for a Sugeno system).
    methods : sequence of str, optional
        AndMethod, OrMethod, ImpMethod and AggMethod.

    Returns
    -------
    str
        The file's text, ending in a newline.
    """
    lines = [
        "[System]",
        f"Name='{name}'",
        f"Type='{kind}'",
        f"NumInputs={len(inputs)}",
        f"NumOutputs={len(outputs)}",
        f"NumRules={len(rules)}",
        *(
            f"{key}='{value}'"
            for key, value in zip(
                ("AndMethod", "OrMethod", "ImpMethod", "AggMethod"), methods, strict=True
            )
        ),
        f"DefuzzMethod='{defuzz}'",
    ]
    for kind, variables in (("Input", inputs), ("Output", outputs)):
        for number, (var, span, mfs) in enumerate(variables, start=1):
            lines += ["", f"[{kind}{number}]", f"Name='{var}'", f"Range=[{span}]"]
            lines.append(f"NumMFs={len(mfs)}")
            lines += [f"MF{i}={mf}" for i, mf in enumerate(mfs, start=1)]
    lines += ["", "[Rules]", *rules]
    return "\n".join(lines) + "\n"


#: Three triangles a side: DARK/MEDIUM/BRIGHT ambient light -> HIGH/MEDIUM/LOW power.
DIMMER = fis_text(
    "dimmer",
    [
        (
            "Ambient",
            "0 1",
            (
                "'DARK':'trimf',[0 0.25 0.5]",
                "'MEDIUM':'trimf',[0.25 0.5 0.75]",
                "'BRIGHT':'trimf',[0.5 0.75 1]",
            ),
        )
    ],
    [
        (
            "Power",
            "0 1",
            (
                "'LOW':'trimf',[0 0.25 0.5]",
                "'MEDIUM':'trimf',[0.25 0.5 0.75]",
                "'HIGH':'trimf',[0.5 0.75 1]",
            ),
        )
    ],
    ["1, 3 (1) : 1", "2, 2 (1) : 1", "3, 1 (1) : 1"],
)


#: The paper's variables (``controller/default.toml``): distance [m], angle [deg] in,
#: steering [deg] out.
PAPER_INPUTS: tuple[Variable, ...] = (
    (
        "d",
        "0 20",
        (
            "'near':'trapmf',[0 0 0.5 2]",
            "'middle':'trimf',[0.5 2 3.5]",
            "'far':'trapmf',[2 3.5 20 20]",
        ),
    ),
    (
        "phi",
        "-180 180",
        (
            "'rb':'trapmf',[-180 -180 -135 -90]",
            "'r':'trimf',[-135 -90 -45]",
            "'rf':'trimf',[-90 -45 0]",
            "'f':'trimf',[-45 0 45]",
            "'lf':'trimf',[0 45 90]",
            "'l':'trimf',[45 90 135]",
            "'lb':'trapmf',[90 135 180 180]",
        ),
    ),
)
PAPER_OUTPUTS: tuple[Variable, ...] = (
    (
        "dtheta",
        "-45 45",
        (
            "'vr':'trapmf',[-45 -45 -30 -15]",
            "'r':'trimf',[-30 -15 0]",
            "'z':'trimf',[-15 0 15]",
            "'l':'trimf',[0 15 30]",
            "'vl':'trapmf',[15 30 45 45]",
        ),
    ),
)
#: Table 1 and its mirror image, as rule lines over :data:`PAPER_INPUTS`.
PAPER_RULES: tuple[str, ...] = tuple(
    f"{d} {phi}, {out} (1) : 1"
    for d, phi, out in (
        (1, 1, 1), (1, 2, 1), (1, 3, 2), (1, 4, 3), (2, 1, 1), (2, 2, 2), (2, 3, 2),
        (2, 4, 3), (3, 1, 1), (3, 2, 2), (3, 3, 3), (3, 4, 3), (1, 7, 5), (1, 6, 5),
        (1, 5, 4), (2, 7, 5), (2, 6, 4), (2, 5, 4), (3, 7, 5), (3, 6, 4), (3, 5, 3),
    )
)  # fmt: skip

#: The paper's system without its rule "far and rb -> vr": no rule fires where d > 3.5 m
#: (only "far" is non-zero) and phi <= -135 deg (only "rb" is).
GAPPY = fis_text(
    "gappy", PAPER_INPUTS, PAPER_OUTPUTS, [r for r in PAPER_RULES if r != "3 1, 1 (1) : 1"]
)

#: The paper's system with "near and f -> l" (not "z"): Omega_F(d, 0) != 0 for d < 2 m.
LEANING = fis_text(
    "leaning",
    PAPER_INPUTS,
    PAPER_OUTPUTS,
    ["1 4, 4 (1) : 1" if r == "1 4, 3 (1) : 1" else r for r in PAPER_RULES],
)
