"""The paper's rule base: Table 1 and its mirror image.

Table 1 of the paper lists the rules for the right and front half-plane; the
left-side rules "are obtained by reflection": right-hand angle sets map to
their left-hand twins (rb -> lb, r -> l, rf -> lf, f -> f) and right-hand
steering sets to theirs (vr -> vl, r -> l, z -> z).  :data:`TABLE_1` is the
table as printed; :func:`paper_rules` adds the reflection, 21 rules in all.
"""

from __future__ import annotations

from collections.abc import Sequence

from fuzzytrack.controller.rules import Rule, rule_from_names
from fuzzytrack.controller.variable import Variable

__all__ = [
    "MIRROR_ANGLE",
    "MIRROR_STEERING",
    "TABLE_1",
    "paper_rules",
    "paper_table",
]

#: Table 1 as printed: (distance, target angle (LOS), steering output).
TABLE_1: tuple[tuple[str, str, str], ...] = (
    # distance  angle  steering
    ("near",    "rb",  "vr"),
    ("near",    "r",   "vr"),
    ("near",    "rf",  "r"),
    ("near",    "f",   "z"),
    ("middle",  "rb",  "vr"),
    ("middle",  "r",   "r"),
    ("middle",  "rf",  "r"),
    ("middle",  "f",   "z"),
    ("far",     "rb",  "vr"),
    ("far",     "r",   "r"),
    ("far",     "rf",  "z"),
    ("far",     "f",   "z"),
)  # fmt: skip

#: Left-right reflection of the angle sets and of the steering sets.
MIRROR_ANGLE = {"rb": "lb", "r": "l", "rf": "lf", "f": "f"}
MIRROR_STEERING = {"vr": "vl", "r": "l", "z": "z"}


def paper_table() -> list[tuple[str, str, str]]:
    """Table 1 followed by its mirror image (front rules are not repeated): 21 rows.

    Returns
    -------
    list of tuple of str
        ``(distance set, angle set, steering set)`` per rule.
    """
    mirrored = [
        (dist, MIRROR_ANGLE[angle], MIRROR_STEERING[steer])
        for dist, angle, steer in TABLE_1
        if angle != "f"
    ]
    return list(TABLE_1) + mirrored


def paper_rules(inputs: Sequence[Variable], outputs: Sequence[Variable]) -> list[Rule]:
    """The 21 rules as :class:`~fuzzytrack.controller.rules.Rule` objects over the given variables.

    ``inputs`` are (distance, angle) and ``outputs`` is (steering,); their term
    names must be those of the paper (near/middle/far, rb..lb, vr..vl).

    Parameters
    ----------
    inputs : sequence of Variable
        The distance [m] and angle variables.
    outputs : sequence of Variable
        The steering variable.

    Returns
    -------
    list of Rule
        One rule per row of :func:`paper_table`.
    """
    dist, angle = inputs[0].name, inputs[1].name
    steer = outputs[0].name
    return [
        rule_from_names({dist: d, angle: a}, {steer: s}, inputs, outputs)
        for d, a, s in paper_table()
    ]
