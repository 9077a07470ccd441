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
