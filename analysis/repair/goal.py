"""The repair's goal in words: what was asked, and whether it was achieved.

:func:`goal_text` writes two parts: the objective, certified (:func:`objective_goal`),
and the safe distance in simulation (:func:`safety_goal`, from the two controllers'
:class:`~fuzzytrack.analysis.repair.safety.SafetyCheck`).  The formulas are written in a
:class:`Notation`: :data:`PLAIN` ASCII for the command line, ``changes.md`` and
``repair.json``; a report passes its own (LaTeX for its pages).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from fuzzytrack.analysis.repair.safety import SafetyCheck, ScenarioSafety
from fuzzytrack.analysis.repair.score import DesignScore

__all__ = [
    "PLAIN",
    "Notation",
    "goal_text",
    "objective_goal",
    "safety_goal",
    "safety_numbers",
]


@dataclass(frozen=True)
class Notation:
    """How the goal's sentences write their formulas.

    Attributes
    ----------
    k_bound : str
        The gain constraint ``k >= k_lo``.
    arrow : str
        Between a number before and after.
    kept : str
        The safety goal ``d >= d_s``.
    d_s : str
        The safe distance.
    at_d_s : str
        ``d = d_s``.
    stopped : str
        ``V = 0``.
    rate : str
        The distance rate ``d'`` of (12).
    nu_T : str
        The target's top speed.
    b : str
        The velocity band.
    closing : str
        ``d_s - b nu_T / nu_R`` (:func:`~fuzzytrack.analysis.repair.safety.closing_distance`).
    """

    k_bound: str
    arrow: str
    kept: str
    d_s: str
    at_d_s: str
    stopped: str
    rate: str
    nu_T: str
    b: str
    closing: str


#: ASCII formulas.
PLAIN = Notation(
    "k >= k_lo", "->", "d >= d_s", "d_s", "d = d_s", "V = 0", "d'", "nu_T", "b",
    "d_s - b nu_T / nu_R",
)  # fmt: skip


def _joined(names: list[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def _the(names: list[str]) -> str:
    return _joined([f"the {name}" for name in names])


def _m(x: float | None) -> str:
    return "none" if x is None else f"{x:.4g} m"


def objective_goal(
    objective: str, before: DesignScore, after: DesignScore, improved: bool, n: Notation = PLAIN
) -> str:
    """The objective asked and its certified result, in one sentence.

    Parameters
    ----------
    objective : str
        ``"band"``, ``"roa"`` or ``"effort"``.
    before, after : DesignScore
        The original's and the repaired's, certified.
    improved : bool
        Whether ``after`` is better on the objective.
    n : Notation
        How formulas are written.

    Returns
    -------
    str
    """
    if objective == "band":
        asked, old, new = "a narrower certified band", before.band, after.band
        unit = " m"
    elif objective == "roa":
        asked, old, new = (
            "a larger certified region of attraction",
            before.roa_area,
            after.roa_area,
        )
        unit = " m rad"
    else:
        asked, old, new = (
            "a certified band no wider with a smaller control effort"
            + ("" if before.feasible else " (any effort, the original failing a constraint)"),
            before.effort,
            after.effort,
        )
        unit = " rad/s"

    def shown(x: float | None) -> str:
        return "none" if x is None else f"{x:.4g}{unit}"

    if improved:
        proven = (
            f" {n.k_bound} is proven by interval branch and bound at every bearing more than "
            f"{math.degrees(after.k_strip):.3g} deg from 0."
            if after.k_certified and after.k_strip is not None
            else ""
        )
        return (
            f"Asked for {asked} with {n.k_bound} everywhere: achieved, {shown(old)} {n.arrow} "
            f"{shown(new)} (certified).{proven}"
        )
    return (
        f"Asked for {asked} with {n.k_bound} everywhere: not achieved within the bounds of "
        f"the search space; the original ({shown(old)}, certified) is kept."
    )


def _pairs(before: SafetyCheck, after: SafetyCheck) -> list[tuple[ScenarioSafety, ScenarioSafety]]:
    return list(zip(before.scenarios, after.scenarios, strict=True))


def safety_numbers(before: SafetyCheck, after: SafetyCheck, n: Notation = PLAIN) -> str:
    """Each scenario's smallest distance and runs below ``d_s``, before and after.

    Parameters
    ----------
    before, after : SafetyCheck
        The original's and the repaired's.
    n : Notation
        How formulas are written.

    Returns
    -------
    str
        ``"sudden turns: smallest distance 1.576 m -> 1.93 m, runs below d_s 12/12 ->
        12/12; ..."``.
    """
    return "; ".join(
        f"{a.label}: smallest distance {_m(a.min_distance)} {n.arrow} {_m(b.min_distance)}, "
        f"runs below {n.d_s} {a.below}/{a.n_runs} {n.arrow} {b.below}/{b.n_runs}"
        for a, b in _pairs(before, after)
    )


def _why_not(before: SafetyCheck, after: SafetyCheck, n: Notation) -> str:
    """The derived reason no design keeps ``d >= d_s`` where a noiseless run broke it."""
    closed_in = [s.label for s in after.broken if s.noise == 0]
    if not closed_in or before.closing is None or after.closing is None:
        return ""
    if before.b == after.b:
        held = f"{_m(after.closing)} for both controllers' {n.b} = {_m(after.b)}"
    else:
        held = (
            f"{_m(before.closing)} with the original's {n.b} = {_m(before.b)} and "
            f"{_m(after.closing)} with the repaired's {n.b} = {_m(after.b)}"
        )
    return (
        f" No design of the search space can keep it against a target that closes in, as "
        f"in {_the(closed_in)}: at {n.at_d_s} the velocity rule gives {n.stopped}, so the "
        f"distance rate {n.rate} of (12) is the target's radial velocity alone, and a target "
        f"closing at {n.nu_T} holds the robot at {n.closing} = {held}."
    )


def safety_goal(before: SafetyCheck, after: SafetyCheck, n: Notation = PLAIN) -> str:
    """The safe distance in simulation: kept where the original broke it, or not, and why.

    Parameters
    ----------
    before, after : SafetyCheck
        The original's and the repaired's, of the same scenarios and starts.
    n : Notation
        How formulas are written.

    Returns
    -------
    str
        Whether ``d >= d_s`` holds in every scenario where the original went below
        ``d_s``; where not, the reason no design of the space can (a noiseless run
        below ``d_s``, :func:`~fuzzytrack.analysis.repair.safety.closing_distance` for
        both controllers' ``b``) and the best found; then each scenario's smallest
        distance and runs below ``d_s``, original and repaired; and, when the repaired
        controller's smallest distance is smaller somewhere, that safety got worse.
    """
    pairs = _pairs(before, after)
    broke = [(a, b) for a, b in pairs if a.below > 0]
    numbers = safety_numbers(before, after, n)
    if not broke:
        lost = [b.label for _, b in pairs if b.below > 0]
        text = f"In simulation the original keeps {n.kept} in {_the([a.label for a, _ in pairs])}"
        text += (
            f"; the repaired controller goes below {n.d_s} in {_the(lost)}"
            if lost
            else ", and so does the repaired controller"
        )
        text += f" ({numbers})."
    else:
        kept = [b.label for a, b in broke if b.below == 0]
        asked = (
            f"Asked also to keep {n.kept} in simulation where the original broke it "
            f"({_the([a.label for a, _ in broke])})"
        )
        if len(kept) == len(broke):
            text = f"{asked}: achieved (original {n.arrow} repaired: {numbers})."
        else:
            result = f"achieved in {_the(kept)} only" if kept else "not achieved"
            text = f"{asked}: {result}.{_why_not(before, after, n)}"
            text += f" Best found, original {n.arrow} repaired: {numbers}."
    worse = after.worse_than(before)
    if worse:
        text += (
            f" Safety got worse in {_the([s.label for s in worse])}: no certified "
            "design better on the objective keeps every smallest distance at least the "
            "original's, so the best on the objective is kept."
        )
    return text


def goal_text(
    objective: str,
    before: DesignScore,
    after: DesignScore,
    improved: bool,
    safety: tuple[SafetyCheck, SafetyCheck] | None,
    n: Notation = PLAIN,
) -> str:
    """:func:`objective_goal`, then :func:`safety_goal` when both checks were run.

    Parameters
    ----------
    objective, before, after, improved
        The objective and its certified scores, as :func:`objective_goal` takes them.
    safety : (SafetyCheck, SafetyCheck) or None
        The original's and the repaired's checks.
    n : Notation
        How formulas are written.

    Returns
    -------
    str
    """
    text = objective_goal(objective, before, after, improved, n)
    return text if safety is None else f"{text} {safety_goal(*safety, n)}"
