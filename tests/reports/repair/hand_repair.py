"""Test data of the repair's output: a repair built by hand, without a search.

The paper's controller and the hand repair of its dead zone, rules (far, rf) -> r and
(far, lf) -> l.  The original's numbers and the repair's band, region area and lambda
are the ones ``find_region(config, RegionSettings.full(), tier="certified")`` measures;
the repair's other numbers, and its safety check, are made up for the tests.
"""

from __future__ import annotations

import dataclasses
import math

from fuzzytrack.analysis.repair.pipeline import FrontPoint, RepairResult
from fuzzytrack.analysis.repair.safety import SafetyCheck, ScenarioSafety
from fuzzytrack.analysis.repair.score import DesignScore
from fuzzytrack.controller.config import Config, default_config

#: The certified numbers of the paper's controller and of the hand repair (module docstring).
BEFORE = DesignScore(
    "certified", 0.993139781225975, 0.5922776931315171, 2.0146392615091555,
    1.038374974449604, 0.3556558820077846, 0.0, 0.20625, 0.7522414712341229, False,
    ("k_min = 0 1/s is below k_lo = 0.05 1/s (k <= 0 on 20.6 % of the domain)",),
    math.nan, False, 1e-3,
)  # fmt: skip
AFTER = DesignScore(
    "certified", 0.7935543698551397, 0.52, 2.97, 0.95, 1.4997884186649117, 0.12, 0.0,
    0.81, True, (), math.nan, True, 1e-3,
)  # fmt: skip


#: What the search's stages did, as :attr:`RepairResult.search_notes` says it.
SEARCH_NOTE = "IPOPT stage: 3 run(s) (Solve_Succeeded) did not improve on Powell's sampled loss"


def hand_repair(config: Config) -> Config:
    """``config`` with rules (far, rf) -> r and (far, lf) -> l."""
    d, phi = config.fis.inputs
    out = config.fis.outputs[0]
    rules = list(config.fis.rules)
    for angle, steer in (("rf", "r"), ("lf", "l")):
        key = (d.term_index("far") + 1, phi.term_index(angle) + 1)
        i = next(i for i, r in enumerate(rules) if r.antecedent == key)
        rules[i] = dataclasses.replace(rules[i], consequent=(out.term_index(steer) + 1,))
    fis = dataclasses.replace(config.fis, rules=tuple(rules))
    return Config(dataclasses.replace(config.controller, fis=fis), "repaired")


def safety(b: float, closing: float, sudden: tuple, spiral: tuple) -> SafetyCheck:
    """A safety check with ``(below, smallest distance)`` of each scenario (12 runs)."""
    runs = (
        ScenarioSafety("sudden", "sudden turns", 0.0, 12, *sudden),
        ScenarioSafety("spiral", "spiral with 50 % noise", 0.5, 12, *spiral),
    )
    return SafetyCheck(2.0, b, closing, runs, 0.5)


#: The original's safety check (as measured) and the hand repair's (made up).
SAFETY_BEFORE = safety(1.0, 1.5, (12, 1.576), (3, 1.823))
SAFETY_AFTER = safety(1.0, 1.5, (12, 1.61), (2, 1.9))


def hand_result(improved: bool = True) -> RepairResult:
    """A :class:`RepairResult` of the hand repair (the original kept if not ``improved``)."""
    original = default_config()
    repaired = hand_repair(original) if improved else original
    after = AFTER if improved else BEFORE
    front = (FrontPoint(original, BEFORE),) + ((FrontPoint(repaired, AFTER),) if improved else ())
    return RepairResult(
        original, repaired, "band", BEFORE, after, improved, front, 120, 60.0, 120.0,
        {"search": 30.0}, None, SAFETY_BEFORE, SAFETY_AFTER if improved else SAFETY_BEFORE,
        (SEARCH_NOTE,),
    )  # fmt: skip
