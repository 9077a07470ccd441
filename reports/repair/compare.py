"""The two stability reports side by side: each section's badge and verdict, the simulations.

Reads what the two reports computed, nothing is run again:

* :func:`section_rows`: each section's badge and verdict, as the report wrote them
  (:class:`SectionVerdict`, recorded while the report was built, see
  :func:`fuzzytrack.reports.repair.output.recording_steps`);
* :func:`scenario_rows`: for every scenario of the simulation section and every noise
  level of the noise study, the fuzzy controller's smallest distance, its share of runs
  below ``d_s`` with the 95 % interval
  (:func:`~fuzzytrack.analysis.simulation.stats.wilson_interval`) and its settling,
  from each report's ``report.json`` data;
* :func:`safety_sentence`: where the repaired controller keeps the safe distance the
  original broke, and where it does not, over every scenario and noise level of the
  reports (the repair's own safety check, its smallest distances, is the result's:
  :attr:`~fuzzytrack.analysis.repair.pipeline.RepairResult.safety`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from fuzzytrack.reports.stability.sections.simulation import flag_count, share_text
from fuzzytrack.reports.text import num, num3

__all__ = [
    "ARROW",
    "ScenarioRow",
    "SectionVerdict",
    "safety_sentence",
    "scenario_rows",
    "section_rows",
]

#: The controller of a report's simulations that is the fuzzy system analysed.
FUZZY = "fuzzy"
#: "before -> after" in the page's sentences: an arrow a line never breaks inside.
ARROW = "→"
#: Badges as the reports show them.
BADGES = {
    "pass": "PASS",
    "fail": "FAIL",
    "mixed": "MIXED",
    "info": "INFO",
    "undecided": "UNDECIDED",
}


@dataclass(frozen=True)
class SectionVerdict:
    """One section of a report as written: its key, title, badge and verdict.

    Attributes
    ----------
    key, title : str
        The step's.
    status : str
        Its badge (``"pass"``, ``"fail"``, ``"mixed"``, ``"info"``, ``"undecided"``).
    verdict : str
        The verdict's inline document text.
    """

    key: str
    title: str
    status: str
    verdict: str

    def as_dict(self) -> dict[str, str]:
        """Plain data for ``repair.json``."""
        return {
            "key": self.key,
            "title": self.title,
            "status": self.status,
            "verdict": self.verdict,
        }


def section_rows(
    original: Sequence[SectionVerdict], repaired: Sequence[SectionVerdict]
) -> list[tuple[str, SectionVerdict | None, SectionVerdict | None]]:
    """The sections of both reports, paired by key, in the original report's order.

    Parameters
    ----------
    original, repaired : sequence of SectionVerdict
        Each report's sections in reading order.

    Returns
    -------
    list of (title, SectionVerdict or None, SectionVerdict or None)
        A section one report lacks is None on its side (the repaired report's own come last).
    """
    theirs = {s.key: s for s in repaired}
    mine = {s.key for s in original}
    rows = [(s.title, s, theirs.get(s.key)) for s in original]
    return rows + [(s.title, None, s) for s in repaired if s.key not in mine]


@dataclass(frozen=True)
class ScenarioRow:
    """The fuzzy controller's runs of one scenario (or noise level) in one report.

    Attributes
    ----------
    scenario : str
        The scenario's key (``"sudden"``), or ``"spiral, noise 50 %"`` for the noise study.
    title : str
        What a reader sees.
    n_runs : int
        Runs.
    below : int
        Runs whose distance fell below ``d_s`` (the safe distance violated).
    min_distance : float or None
        Smallest distance of the runs that started outside ``d_s`` [m].
    settled : int
        Runs that settled (stayed within the settling band to the end).
    settling_mean : float or None
        Mean settling time of those [s].
    """

    scenario: str
    title: str
    n_runs: int
    below: int
    min_distance: float | None
    settled: int
    settling_mean: float | None

    def cells(self) -> tuple[str, str, str]:
        """Min distance, share below ``d_s`` (95 % interval) and settling, as text."""
        settled = f"{self.settled}/{self.n_runs}"
        if self.settling_mean is not None:
            settled += f", mean {num3(self.settling_mean)} s"
        return num3(self.min_distance), share_text(self.below, self.n_runs, ""), settled

    def as_dict(self) -> dict[str, Any]:
        """Plain data for ``repair.json``."""
        return {
            "scenario": self.scenario,
            "title": self.title,
            "n_runs": self.n_runs,
            "below_d_s": self.below,
            "min_distance": self.min_distance,
            "settled": self.settled,
            "settling_mean": self.settling_mean,
        }


def _row(scenario: str, title: str, agg: Mapping[str, Any]) -> ScenarioRow:
    settling = agg.get("settling_time_steady", {})
    return ScenarioRow(
        scenario,
        title,
        int(agg["n_runs"]),
        flag_count(agg, "safe_distance_violated"),
        agg["min_distance"].get("min_outside"),
        int(settling.get("n_finite", 0)),
        settling.get("mean"),
    )


def _scenarios(document: Mapping[str, Any]) -> dict[str, ScenarioRow]:
    """Each scenario's and noise level's row of one report (none for a section not computed)."""
    sections = document["sections"]
    rows = {}
    for name, sc in sections.get("simulation", {}).get("scenarios", {}).items():
        rows[name] = _row(name, sc.get("title", name), sc["aggregates"][FUZZY])
    noise = sections.get("noise", {})
    for level in noise.get("levels", []):
        key = f"spiral, noise {num3(100 * level)} %"
        agg = noise["aggregates"][FUZZY][num(level)]
        title = f"spiral with {num3(100 * level)} % noise" if level else "spiral, no noise"
        rows[key] = _row(key, f"{title} (noise study)", agg)
    return rows


def scenario_rows(
    original: Mapping[str, Any], repaired: Mapping[str, Any]
) -> list[tuple[str, ScenarioRow | None, ScenarioRow | None]]:
    """Every scenario and noise level of both reports, paired.

    Parameters
    ----------
    original, repaired : mapping
        The two reports' ``report.json`` documents.

    Returns
    -------
    list of (key, ScenarioRow or None, ScenarioRow or None)
        The scenarios of the simulation section, then the noise study's levels, in the
        original report's order; None where a report did not compute it.
    """
    a, b = _scenarios(original), _scenarios(repaired)
    keys = list(a) + [k for k in b if k not in a]
    return [(k, a.get(k), b.get(k)) for k in keys]


def _joined(names: list[str]) -> str:
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def _paired(rows: Sequence[tuple[str, ScenarioRow | None, ScenarioRow | None]]):
    return [(k, a, b) for k, a, b in rows if a is not None and b is not None]


def safety_sentence(rows: Sequence[tuple[str, ScenarioRow | None, ScenarioRow | None]]) -> str:
    """Where, in the two reports' simulations, the repaired controller keeps the safe distance.

    Parameters
    ----------
    rows : sequence
        :func:`scenario_rows`.

    Returns
    -------
    str
        Document text: how many of the scenarios and noise levels in both reports have a
        run below ``d_s``, original :data:`ARROW` repaired; then the scenarios where the
        repaired controller keeps the safe distance the original broke, those where it
        goes below it, and those where it holds for both; empty when no scenario is in
        both reports.
    """
    both = _paired(rows)
    if not both:
        return ""
    before = sum(a.below > 0 for _, a, _ in both)
    after = sum(b.below > 0 for _, _, b in both)
    parts = [
        f"In the two reports' runs, scenarios and noise levels with a run below $d_s$, "
        f"original {ARROW} repaired: {before} {ARROW} {after} of {len(both)}."
    ]
    kept = [b.title for k, a, b in both if a.below > 0 and b.below == 0]
    broken = [
        f"{b.title} ({b.below}/{b.n_runs} runs, original {a.below}/{a.n_runs})"
        for k, a, b in both
        if b.below > 0
    ]
    held = [b.title for k, a, b in both if a.below == 0 and b.below == 0]
    if kept:
        parts.append(
            f"The repaired controller keeps the safe distance where the original broke it: "
            f"{_joined(kept)}."
        )
    else:
        parts.append("There is no scenario where the repaired controller keeps the safe "
                     "distance the original broke.")  # fmt: skip
    if broken:
        parts.append(f"It still goes below $d_s$ in: {_joined(broken)}.")
    if held:
        parts.append(f"Both keep it in: {_joined(held)}.")
    return " ".join(parts)
