"""Repairing a failing controller: one library call that ends with a certified improvement.

:func:`repair` searches the space of :mod:`fuzzytrack.analysis.repair.space` (the
configuration's ``[repair]`` table: rule consequents, membership-function
breakpoints, the gains ``K_omega`` and ``b``) for a controller that is better on one
objective (:data:`OBJECTIVES`) and meets every constraint of
:mod:`fuzzytrack.analysis.repair.score` (``k >= k_lo`` over the domain, a region of
the corrected candidate, the wheel-speed limit):

1. the original's certified score (in a forked child, on the second core, while the
   search runs) and its sampled score on the coarse grid;
2. the search on the sampled score within ``budget`` seconds
   (:mod:`fuzzytrack.analysis.repair.search`): the rule consequents by greedy local
   search, then the breakpoints and gains by bounded Powell on the sampled score and,
   in the time left, IPOPT on a smooth surrogate (:mod:`fuzzytrack.analysis.repair.smooth`);
3. the certification (interval tier) of the best designs in order of their sampled
   loss (:data:`CERTIFIED_CANDIDATES` of them) and, with ``front=True``, of the
   sampled Pareto front (at most :data:`FRONT_POINTS`); the repaired controller is the
   certified design best on the objective among the feasible ones (step 4).  The designs
   are certified two at a time (one in a forked child);
4. the safety check in simulation (:func:`fuzzytrack.analysis.repair.safety.safety_check`:
   the sudden turns and the noisiest spiral) of the original (in the same child as its
   certificate) and of each certified design better than it on the objective: the
   repaired controller is the best on the objective among those whose smallest distance
   is no smaller than the original's in every scenario ("safety no worse"), or, when
   none is, the best on the objective, and :attr:`RepairResult.goal` says that safety got
   worse.

:attr:`RepairResult.improved` compares certified numbers only: the repaired controller
is feasible (so ``k > 0`` everywhere) and strictly better than the original on the
objective, where "better" is a narrower certified band (``"band"``), a larger
certified region of attraction (``"roa"``), or a certified band no wider than the
original's with a smaller effort (``"effort"``; for an original that fails a
constraint, such as the paper's with its dead zone, whose effort is low because it
does not steer there, any effort: the least found).  When no design is, ``repaired`` is the
original and :attr:`RepairResult.goal` says so.

Everything runs under ``use_kernel("auto")``
(:func:`fuzzytrack.controller.kernel.use_kernel`): the compiled engine kernel where numba
is installed (the ``fast`` extra), the numpy path otherwise, with the same numbers.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from fuzzytrack.analysis.palette import FAILING, PASSING
from fuzzytrack.analysis.regions.enclosure import UnsupportedSystemError, check_controller
from fuzzytrack.analysis.regions.settings import RegionSettings
from fuzzytrack.analysis.repair.goal import PLAIN, Notation, goal_text
from fuzzytrack.analysis.repair.safety import SafetyCheck, ScenarioSafety, safety_check
from fuzzytrack.analysis.repair.score import (
    OBJECTIVES,
    DesignScore,
    certified_score,
    score_grid,
    surface_of,
)
from fuzzytrack.analysis.repair.search import (
    Evaluator,
    Trial,
    continuous_search,
    pareto,
    rule_search,
)
from fuzzytrack.analysis.repair.space import RepairSpace, repair_space
from fuzzytrack.controller.background import Background
from fuzzytrack.controller.config import Config
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.controller.kernel import use_kernel

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = [
    "CERTIFIED_CANDIDATES",
    "DEFAULT_BUDGET",
    "FRONT_POINTS",
    "OBJECTIVES",
    "DesignScore",
    "FrontPoint",
    "RepairResult",
    "RepairSpace",
    "SafetyCheck",
    "better",
    "certified_front",
    "choose",
    "repair",
]

#: Default search budget [s].
DEFAULT_BUDGET = 180.0
#: How many of the best sampled designs are certified, best first.
CERTIFIED_CANDIDATES = 3
#: Most points of the sampled Pareto front certified with ``front=True``.
FRONT_POINTS = 6


@dataclass(frozen=True)
class FrontPoint:
    """A certified design of the Pareto front.

    Attributes
    ----------
    config : Config
    score : DesignScore
        Certified.
    """

    config: Config
    score: DesignScore


@dataclass(frozen=True)
class RepairResult:
    """What :func:`repair` found.

    Attributes
    ----------
    original : Config
    repaired : Config
        The best certified design; ``original`` itself when nothing better was found.
    objective : str
        One of :data:`OBJECTIVES`.
    before : DesignScore
        The original's, certified.
    after : DesignScore
        The repaired's, certified.
    improved : bool
        ``after`` is feasible and strictly better than ``before`` on the objective
        (:func:`better`), both certified.
    front : tuple of FrontPoint
        The certified Pareto front (band, region, effort): the original and the
        certified designs no other certified design beats.
    evaluations : int
        Candidates scored in the inner loop (the original, its start, not counted).
    seconds : float
        The whole repair (search and certification) [s].
    throughput : float
        Inner-loop candidates per minute of the search (rules and continuous) [1/min].
    timings : dict of str to float
        Seconds of each step [s].
    space : RepairSpace
        The search space used.
    safety_before, safety_after : SafetyCheck or None
        The safety check in simulation of the original and of the repaired controller
        (None where it was not run).
    search_notes : tuple of str
        What the search's stages did, one sentence each (:attr:`Evaluator.notes`: for
        example whether the IPOPT stage ran and whether it improved on Powell).
    """

    original: Config
    repaired: Config
    objective: str
    before: DesignScore
    after: DesignScore
    improved: bool
    front: tuple[FrontPoint, ...]
    evaluations: int
    seconds: float
    throughput: float
    timings: dict[str, float] = field(default_factory=dict)
    space: RepairSpace | None = None
    safety_before: SafetyCheck | None = None
    safety_after: SafetyCheck | None = None
    search_notes: tuple[str, ...] = ()

    @property
    def safety(self) -> tuple[SafetyCheck, SafetyCheck] | None:
        """``(safety_before, safety_after)``, or None unless both were run."""
        if self.safety_before is None or self.safety_after is None:
            return None
        return self.safety_before, self.safety_after

    @property
    def safety_worse(self) -> tuple[ScenarioSafety, ...]:
        """The scenarios where the repaired controller's smallest distance is smaller than
        the original's (:meth:`SafetyCheck.worse_than`); empty unless both checks ran."""
        if self.safety is None:
            return ()
        return self.safety_after.worse_than(self.safety_before)

    @property
    def goal(self) -> str:
        """What was asked and whether it was achieved: the objective (one sentence),
        then the safe distance in simulation (:meth:`goal_in` in ASCII)."""
        return self.goal_in(PLAIN)

    def goal_in(self, notation: Notation) -> str:
        """:attr:`goal` with its formulas written in ``notation``.

        Parameters
        ----------
        notation : Notation
            :data:`fuzzytrack.analysis.repair.goal.PLAIN`, or a report's.

        Returns
        -------
        str
            :func:`fuzzytrack.analysis.repair.goal.goal_text`.
        """
        return goal_text(
            self.objective, self.before, self.after, self.improved, self.safety, notation
        )

    @property
    def changes(self) -> tuple[str, ...]:
        """The changes from ``original`` to ``repaired`` in words, one per change."""
        from fuzzytrack.analysis.repair.changes import describe_changes

        return describe_changes(self.original, self.repaired)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready (the command's ``repair.json``).

        Returns
        -------
        dict
            ``objective``, ``improved``, ``goal``, ``changes``, ``original`` and
            ``repaired`` (source and hash), ``before`` and ``after``
            (:meth:`DesignScore.to_dict`), ``safety`` (``original`` and ``repaired``:
            :meth:`SafetyCheck.to_dict`, None where not run; ``worse``: the scenarios
            where the repaired controller's smallest distance is smaller, by key), ``front``
            (each point's score and hash), ``space``, ``evaluations``, ``search_notes``,
            ``seconds``, ``throughput`` and ``timings``.
        """
        return to_jsonable(
            {
                "objective": self.objective,
                "improved": self.improved,
                "goal": self.goal,
                "changes": list(self.changes),
                "original": {"source": self.original.source, "hash": self.original.hash()},
                "repaired": {"source": self.repaired.source, "hash": self.repaired.hash()},
                "before": self.before.to_dict(),
                "after": self.after.to_dict(),
                "safety": {
                    "original": _check_dict(self.safety_before),
                    "repaired": _check_dict(self.safety_after),
                    "worse": [s.scenario for s in self.safety_worse],
                },
                "front": [
                    {"hash": p.config.hash(), "score": p.score.to_dict()} for p in self.front
                ],
                "space": None if self.space is None else self.space.to_dict(),
                "evaluations": self.evaluations,
                "search_notes": list(self.search_notes),
                "seconds": self.seconds,
                "throughput": self.throughput,
                "timings": self.timings,
            }
        )

    def plot(self, ax: Axes | None = None) -> Figure:
        """The front: certified band [m] against the region's area [m rad].

        Parameters
        ----------
        ax : matplotlib Axes, optional
            Where to draw (a new figure if None).

        Returns
        -------
        matplotlib.figure.Figure
            Each front point's marker size and colour show its effort (RMS
            ``Omega_F`` [rad/s]); the original and the repaired are outlined and named.
        """
        import matplotlib.pyplot as plt

        if ax is None:
            fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
        else:
            fig = ax.figure
        points = [p for p in self.front if p.score.band is not None]
        efforts = [p.score.effort for p in points] or [0.0]
        lo, hi = min(efforts), max(efforts)
        sizes = [40.0 + 160.0 * (e - lo) / (hi - lo) if hi > lo else 80.0 for e in efforts]
        if points:
            art = ax.scatter(
                [p.score.roa_area for p in points], [p.score.band for p in points],
                s=sizes, c=efforts, cmap="viridis", zorder=2,
            )  # fmt: skip
            fig.colorbar(art, ax=ax, label=r"effort: RMS $\Omega_F$ [rad/s]")
        marked = [
            (name, score, colour)
            for name, score, colour in (
                ("original", self.before, FAILING),
                ("repaired", self.after, PASSING),
            )
            if score.band is not None
        ]
        for _, score, colour in marked:
            ax.scatter([score.roa_area], [score.band], s=220, facecolors="none",
                       edgecolors=colour, linewidths=2, zorder=3)  # fmt: skip
        ax.set_xlabel("certified region of attraction: area [m rad]")
        ax.set_ylabel(r"certified band: max $|d - d_s|$ [m]")
        ax.set_title(f"Repair front (objective: {self.objective}), certified")
        ax.grid(True, alpha=0.3)
        ax.margins(0.15)
        (x0, x1), (y0, y1) = ax.get_xlim(), ax.get_ylim()
        for name, score, colour in marked:  # each name towards the middle of the axes
            right = score.roa_area < (x0 + x1) / 2
            low = score.band > (y0 + y1) / 2
            ax.annotate(
                name, (score.roa_area, score.band), textcoords="offset points",
                xytext=(12 if right else -12, -12 if low else 12), color=colour,
                ha="left" if right else "right", va="top" if low else "bottom",
            )  # fmt: skip
        return fig


def better(after: DesignScore, before: DesignScore, objective: str) -> bool:
    """Whether ``after`` is feasible and strictly better than ``before`` on ``objective``.

    Parameters
    ----------
    after, before : DesignScore
        At the same tier.
    objective : str
        One of :data:`OBJECTIVES` (the module docstring says what "better" is).

    Returns
    -------
    bool
    """
    if not after.feasible or after.band is None:
        return False
    if objective == "band":
        return before.band is None or after.band < before.band
    if objective == "roa":
        return before.roa_area is None or after.roa_area > before.roa_area
    no_wider = before.band is None or after.band <= before.band
    return no_wider and (after.effort < before.effort or not before.feasible)


def _rank(score: DesignScore, objective: str) -> tuple[float, float, float, float]:
    """The certified objective to minimise (feasible designs only), then band, region and
    effort, so that the best is on the front."""
    others = (score.band, -score.roa_area, score.effort)
    return (others[OBJECTIVES.index(objective)], *others)


def _check_dict(check: SafetyCheck | None) -> dict[str, Any] | None:
    return None if check is None else check.to_dict()


def _timed_original(
    config: Config, seed: int, *args: Any
) -> tuple[DesignScore, float, SafetyCheck]:
    """:func:`certified_score`, the seconds it took and :func:`safety_check` (run in a
    forked child)."""
    start = time.perf_counter()
    score = certified_score(config, *args)
    return score, time.perf_counter() - start, safety_check(config, seed)


def _check(config: Config, objective: str, budget: float) -> None:
    if objective not in OBJECTIVES:
        raise ConfigError(f"objective must be one of {', '.join(OBJECTIVES)}, got {objective!r}")
    if not (math.isfinite(budget) and budget >= 0.0):
        raise ConfigError(f"budget = {budget:g} s must be a non-negative number of seconds")


def _candidates(evaluator: Evaluator, front: bool) -> list[Trial]:
    """The designs to certify: the best few by sampled loss, then the front's."""
    ranked = sorted(
        (t for t in evaluator.trials if t.score is not None and t.score.feasible),
        key=lambda t: t.loss,
    )
    chosen: list[Trial] = []
    for t in ranked:
        if len(chosen) == CERTIFIED_CANDIDATES:
            break
        if all(t.config.hash() != c.config.hash() for c in chosen):
            chosen.append(t)
    if front:
        for t in pareto(evaluator.trials, FRONT_POINTS):
            if all(t.config.hash() != c.config.hash() for c in chosen):
                chosen.append(t)
    original = evaluator.config.hash()
    return [t for t in chosen if t.config.hash() != original]


def choose(
    winners: list[FrontPoint],
    checks: list[SafetyCheck],
    original: SafetyCheck,
    objective: str,
) -> tuple[FrontPoint | None, SafetyCheck | None]:
    """The repaired controller among the designs better than the original: safety first.

    Parameters
    ----------
    winners : list of FrontPoint
        The certified designs better than the original on ``objective`` (:func:`better`).
    checks : list of SafetyCheck
        Their safety checks, in the same order.
    original : SafetyCheck
        The original's.
    objective : str
        One of :data:`OBJECTIVES`.

    Returns
    -------
    (FrontPoint, SafetyCheck) or (None, None)
        The best on the objective among the winners whose safety is no worse than the
        original's (no smallest distance smaller: :meth:`SafetyCheck.worse_than` empty);
        when none is, the best on the objective; (None, None) without winners.
    """
    pairs = list(zip(winners, checks, strict=True))
    safe = [(p, c) for p, c in pairs if not c.worse_than(original)]
    return min(safe or pairs, key=lambda pc: _rank(pc[0].score, objective), default=(None, None))


def certified_front(points: list[FrontPoint]) -> tuple[FrontPoint, ...]:
    """The original and the feasible certified points no other feasible point beats.

    A point beats another when its band is no wider, its region no smaller and its
    effort no larger, one of them strictly.

    Parameters
    ----------
    points : list of FrontPoint
        The original first, then the certified designs.

    Returns
    -------
    tuple of FrontPoint
        The original, then the undominated feasible designs in the given order.
    """

    def key(p: FrontPoint) -> tuple[float, float, float]:
        s = p.score
        band = math.inf if s.band is None else s.band
        return (band, -(s.roa_area or 0.0), s.effort)

    kept = [points[0]]
    for p in points[1:]:
        if not p.score.feasible:
            continue
        k = key(p)
        if not any(
            q.score.feasible and all(a <= b for a, b in zip(key(q), k, strict=True))
            and key(q) != k
            for q in points[1:]
        ):  # fmt: skip
            kept.append(p)
    return tuple(kept)


def repair(
    config: Config,
    *,
    objective: str = "band",
    budget: float = DEFAULT_BUDGET,
    front: bool = False,
    seed: int = 0,
    progress: Callable[[float, str], None] | None = None,
    settings: RegionSettings | None = None,
) -> RepairResult:
    """Search for a better controller than ``config`` and certify it (module docstring).

    Parameters
    ----------
    config : Config
        A Mamdani controller; its ``[repair]`` table (:attr:`Config.repair`) gives the
        search space (:mod:`fuzzytrack.analysis.repair.space`).
    objective : str
        One of :data:`OBJECTIVES`.
    budget : float
        Seconds the search may take (the certification after it is extra) [s].
    front : bool
        Also certify the sampled Pareto front (band, region, effort).
    seed : int
        Seed of the search (the order of Powell's directions, its restarts and the
        IPOPT stage's random starts).
    progress : callable, optional
        ``progress(fraction, message)`` as the steps start and as the search goes on.
    settings : RegionSettings, optional
        Settings of the certified tier (default :meth:`RegionSettings.full`, as
        ``find_region``); the inner loop uses :meth:`RegionSettings.quick`'s grid.

    Returns
    -------
    RepairResult

    Raises
    ------
    ConfigError
        A Sugeno or other non-Mamdani system, one the certified tier cannot bound
        (:func:`fuzzytrack.analysis.regions.enclosure.check_enclosable`), a bad
        ``[repair]`` table (naming the key), an unknown objective, a negative budget.
    """
    with use_kernel("auto"):  # many systems evaluated many times: the compiled kernel pays
        return _repair(config, objective, budget, front, seed, progress, settings)


def _repair(
    config: Config,
    objective: str,
    budget: float,
    front: bool,
    seed: int,
    progress: Callable[[float, str], None] | None,
    settings: RegionSettings | None,
) -> RepairResult:
    """:func:`repair` under the compiled kernel."""
    start = time.perf_counter()
    say = progress or (lambda fraction, message: None)
    settings = RegionSettings.full() if settings is None else settings
    timings: dict[str, float] = {}
    lap = [start]

    def mark(name: str) -> None:
        now = time.perf_counter()
        timings[name] = now - lap[0]
        lap[0] = now

    _check(config, objective, budget)
    grid = score_grid(config)
    space = repair_space(config, surface_of(config.controller, grid))
    try:
        check_controller(config.controller)
    except UnsupportedSystemError as exc:
        raise ConfigError(
            f"{config.source}: the repair certifies its result with the interval tier, which "
            f"cannot bound this system: {exc}"
        ) from None
    mark("space")
    say(0.0, "certifying the original controller (in the background) ...")
    limits = (objective, space.k_lo, space.max_wheel_speed, settings)
    original_job = Background(_timed_original, config, seed, *limits)
    try:
        evaluator = Evaluator(
            config, space, grid, objective, math.inf, None,
            lambda share, message: say(0.05 + 0.75 * share, f"search: {message}"),
        )  # fmt: skip
        # the original's sampled score is the search's start, outside the budget; its band
        # caps the effort objective (the original's own loss is the same either way)
        evaluator.reference = evaluator.evaluate(space.original()).score.band
        evaluator.start(budget)
        deadline = evaluator.deadline
        mark("original_sampled")
        say(0.05, f"searching {len(space.rules)} rule group(s) ...")
        design = rule_search(evaluator, space.original())
        mark("rules")
        used = 1.0 if budget <= 0 else min(1.0, 1.0 - (deadline - time.perf_counter()) / budget)
        say(0.05 + 0.75 * used, f"searching {int(space.free.sum())} breakpoint(s) and gain(s) ...")
        continuous_search(evaluator, design, seed)
        mark("continuous")
        before, timings["original_certified"], safety_before = original_job.result()
        timings["original_safety"] = safety_before.seconds
    except BaseException:
        original_job.cancel()
        raise
    mark("waiting")
    searched = evaluator.evaluations - 1  # the original is the start, not a candidate
    search_seconds = timings["rules"] + timings["continuous"]
    chosen = _candidates(evaluator, front)
    points = [FrontPoint(config, before)]
    say(0.8, f"certifying {len(chosen)} design(s), two at a time ...")
    for i in range(0, len(chosen), 2):
        pair = chosen[i : i + 2]
        job = Background(certified_score, pair[1].config, *limits) if len(pair) == 2 else None
        try:
            scores = [certified_score(pair[0].config, *limits)]
            if job is not None:
                scores.append(job.result())
        except BaseException:
            if job is not None:
                job.cancel()
            raise
        points += [FrontPoint(t.config, sc) for t, sc in zip(pair, scores, strict=True)]
        say(
            0.8 + 0.2 * (i + len(pair)) / len(chosen),
            f"certified {i + len(pair)} of {len(chosen)}",
        )
    mark("certify")
    winners = [p for p in points[1:] if better(p.score, before, objective)]
    say(0.98, f"simulating {len(winners)} better design(s) for the safe distance ...")
    checks = [safety_check(p.config, seed) for p in winners]
    mark("safety")
    best, safety_after = choose(winners, checks, safety_before, objective)
    if best is None:
        best, safety_after = points[0], safety_before
    improved = best is not points[0]
    say(1.0, "done")
    return RepairResult(
        original=config,
        repaired=best.config,
        objective=objective,
        before=before,
        after=best.score,
        improved=improved,
        front=certified_front(points),
        evaluations=searched,
        seconds=time.perf_counter() - start,
        throughput=60.0 * searched / search_seconds if search_seconds > 0 else math.nan,
        timings=timings,
        space=space,
        search_notes=tuple(evaluator.notes),
        safety_before=safety_before,
        safety_after=safety_after,
    )
