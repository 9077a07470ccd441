"""The repair's search on the sampled score: rule consequents first, then the continuous part.

:class:`Evaluator` scores designs (:func:`fuzzytrack.analysis.repair.score.sampled_score`),
remembers every one it scored (:attr:`Evaluator.trials`) and stops the search, by raising
:class:`OutOfTime`, once its deadline has passed.  Its :func:`loss` puts every feasible
design before every infeasible one (a penalty that grows with how far each constraint
fails, so the search can find its way back), and orders feasible designs by the
objective:

``"band"``    the sampled distance band [m] (smaller is better), less
              :data:`SECONDARY` times the region's area [m rad];
``"roa"``     minus the sampled area of the region of attraction [m rad], plus
              :data:`SECONDARY` times the band [m];
``"effort"``  the RMS of ``Omega_F`` [rad/s], with the sampled band allowed no wider
              than the original's less :data:`EFFORT_MARGIN` (each metre wider costs
              10).

:func:`rule_search` is a greedy local search over the free rule groups (each tried with
every allowed consequent, the others fixed; the best move taken; repeated until no
move improves).  :func:`continuous_search` works on the free continuous coordinates
(breakpoints and gains, scaled to ``[0, 1]``): scipy's bounded Powell method on the
sampled score, restarting from a random step away from the best point until restarts
stop improving; then, in the time left, IPOPT on a smooth surrogate of the fuzzy law and
a smooth proxy of the objective and constraints
(:mod:`fuzzytrack.analysis.repair.smooth`) from Powell's design and a few seeded random
points, its designs judged by the sampled score, and Powell again from the best if one
of them is better (:attr:`Evaluator.notes` says what the stage did).  :func:`pareto`
keeps the designs no other design beats on band, region and effort together.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from fuzzytrack.analysis.repair.score import DesignScore, ScoreGrid, sampled_score
from fuzzytrack.analysis.repair.space import Design, RepairSpace, apply_design
from fuzzytrack.controller.config import Config
from fuzzytrack.controller.errors import ConfigError

__all__ = [
    "Evaluator",
    "OutOfTime",
    "Trial",
    "continuous_search",
    "loss",
    "pareto",
    "rule_search",
]

#: Loss of a design that cannot be built (a reason is recorded instead of a score).
REJECTED = 1e6
#: Penalty of an infeasible design, before what grows with its violations.
PENALTY = 100.0
#: What a design without a region scores on the band objective [m].
NO_BAND = 10.0
#: Weight of the other of band [m] and region [m rad] in the band and region objectives:
#: of two designs with about the same band, the one with the larger region wins.
SECONDARY = 1e-3
#: Restarts of :func:`continuous_search` in a row without improvement before it stops.
RESTARTS = 3
#: Random step of a restart, a fraction of each coordinate's range.
RESTART_STEP = 0.1
#: The effort objective's sampled band stays this fraction inside the original's, so that
#: the certified band (a little wider than the sampled one) is no wider either.
EFFORT_MARGIN = 0.05
#: Share of the time left that the IPOPT stage of :func:`continuous_search` may take.
SMOOTH_SHARE = 0.5
#: How often :class:`Evaluator` reports progress [designs].
PROGRESS_EVERY = 20


class OutOfTime(Exception):
    """The search's deadline has passed."""


@dataclass(frozen=True)
class Trial:
    """One design the inner loop scored.

    Attributes
    ----------
    design : Design
    config : Config or None
        None when the design could not be built (``reason`` says why).
    score : DesignScore or None
    loss : float
        :func:`loss` (:data:`REJECTED` for a design that could not be built).
    reason : str
        Why it could not be built, or empty.
    """

    design: Design
    config: Config | None
    score: DesignScore | None
    loss: float
    reason: str = ""


def loss(
    score: DesignScore, objective: str, reference: float | None, k_lo: float, limit: float
) -> float:
    """The search's loss of a sampled score (module docstring); smaller is better.

    Parameters
    ----------
    score : DesignScore
    objective : str
        One of :data:`fuzzytrack.analysis.repair.score.OBJECTIVES`.
    reference : float or None
        The original's sampled band [m] (the effort objective's cap; None: no cap).
    k_lo : float
        The least gain [1/s] the constraint asks for.
    limit : float
        The wheel-speed limit [rad/s].

    Returns
    -------
    float
    """
    if objective == "band":
        value = NO_BAND if score.band is None else score.band - SECONDARY * (score.roa_area or 0.0)
    elif objective == "roa":
        value = -(score.roa_area or 0.0) + SECONDARY * (
            NO_BAND if score.band is None else score.band
        )
    else:
        wider = 0.0
        if reference is not None:
            cap = (1.0 - EFFORT_MARGIN) * reference
            wider = NO_BAND if score.band is None else max(0.0, score.band - cap)
        value = score.effort + 10.0 * wider
    if score.feasible:
        return value
    shortfall = min(max(0.0, k_lo - score.k_min), 10.0)
    over = max(0.0, score.peak_wheel_speed - limit) / limit if math.isfinite(limit) else 0.0
    return PENALTY * (1.0 + len(score.violations) + score.dead_zone + shortfall + over) + value


@dataclass
class Evaluator:
    """Scores designs of ``space`` on ``grid`` until ``deadline`` (a ``perf_counter`` time).

    Attributes
    ----------
    config : Config
        The original configuration.
    space : RepairSpace
    grid : ScoreGrid
    objective : str
    deadline : float
        :func:`time.perf_counter` value after which :meth:`evaluate` raises
        :class:`OutOfTime` [s].
    reference : float or None
        The original's sampled band [m] (for the effort objective).
    progress : callable, optional
        ``progress(fraction, message)`` every :data:`PROGRESS_EVERY` designs, the
        fraction being the share of the time to the deadline used.
    trials : list of Trial
        Every design scored, in order.
    notes : list of str
        What the search's stages did, one sentence each (:meth:`note`).
    """

    config: Config
    space: RepairSpace
    grid: ScoreGrid
    objective: str
    deadline: float
    reference: float | None = None
    progress: Callable[[float, str], None] | None = None
    trials: list[Trial] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    _seen: dict = field(default_factory=dict, init=False, repr=False)
    _started: float = field(default_factory=time.perf_counter, init=False, repr=False)

    @property
    def evaluations(self) -> int:
        """How many designs were scored (repeats are looked up, not counted)."""
        return len(self.trials)

    def start(self, budget: float) -> None:
        """Start the clock: :meth:`evaluate` raises :class:`OutOfTime` after ``budget`` [s].

        Parameters
        ----------
        budget : float
            Seconds from now [s].
        """
        self._started = time.perf_counter()
        self.deadline = self._started + budget

    def note(self, message: str) -> None:
        """Record what a stage did (:attr:`notes`) and report it as progress.

        Parameters
        ----------
        message : str
            One sentence.
        """
        self.notes.append(message)
        if self.progress is not None:
            self.progress(self._share(), message)

    def _share(self) -> float:
        """The share of the time from :meth:`start` to the deadline used (0..1)."""
        now, total = time.perf_counter(), self.deadline - self._started
        return 1.0 if total <= 0 else min(1.0, (now - self._started) / total)

    def best(self) -> Trial:
        """The trial of least loss so far (the first of equals)."""
        return min(self.trials, key=lambda t: t.loss)

    def evaluate(self, design: Design) -> Trial:
        """Score ``design`` (or look it up).

        Parameters
        ----------
        design : Design

        Returns
        -------
        Trial

        Raises
        ------
        OutOfTime
            The deadline has passed (before scoring).
        """
        key = (design.choices, tuple(round(v, 12) for v in design.x))
        if key in self._seen:
            return self._seen[key]
        if time.perf_counter() > self.deadline:
            raise OutOfTime
        try:
            config = apply_design(self.config, self.space, design)
        except ConfigError as exc:
            trial = Trial(design, None, None, REJECTED, str(exc))
        else:
            score = sampled_score(
                config, self.grid, self.objective, self.space.k_lo, self.space.max_wheel_speed
            )
            space = self.space
            value = loss(score, self.objective, self.reference, space.k_lo, space.max_wheel_speed)
            trial = Trial(design, config, score, value)
        self.trials.append(trial)
        self._seen[key] = trial
        if self.progress is not None and len(self.trials) % PROGRESS_EVERY == 0:
            message = f"{len(self.trials)} designs scored, best loss {self.best().loss:.4g}"
            self.progress(self._share(), message)
        return trial


def rule_search(evaluator: Evaluator, start: Design) -> Design:
    """Greedy local search over the free rule groups (module docstring).

    Parameters
    ----------
    evaluator : Evaluator
    start : Design

    Returns
    -------
    Design
        The best design found (``start`` if no move improves); stops early, with the
        best so far, when time runs out.
    """
    best = evaluator.evaluate(start)
    try:
        while True:
            moves = []
            for g, group in enumerate(evaluator.space.rules):
                for option in range(len(group.options)):
                    if option == best.design.choices[g]:
                        continue
                    choices = list(best.design.choices)
                    choices[g] = option
                    moves.append(evaluator.evaluate(replace(best.design, choices=tuple(choices))))
            better = min(moves, key=lambda t: t.loss, default=None)
            if better is None or not better.loss < best.loss:
                return best.design
            best = better
    except OutOfTime:
        return evaluator.best().design


def _smooth_stage(evaluator: Evaluator, start: Design, seed: int) -> bool:
    """IPOPT on the smooth proxy (:func:`fuzzytrack.analysis.repair.smooth.ipopt_designs`)
    from ``start``, its designs scored by ``evaluator``; what happened goes to
    :attr:`Evaluator.notes`.  True when one of them beats ``start``.

    Raises
    ------
    OutOfTime
        The deadline passed (before or while its designs are scored).
    """
    from fuzzytrack.analysis.repair.smooth import ipopt_designs, smooth_unavailable

    reason = smooth_unavailable(evaluator.config)
    if reason is not None:
        evaluator.note(f"IPOPT stage skipped ({reason}): Powell alone")
        return False
    left = evaluator.deadline - time.perf_counter()
    if left <= 0.0:
        raise OutOfTime
    first = evaluator.evaluate(start)
    score = first.score
    lam, level = 1.0, math.inf
    if score is not None and score.lam is not None and score.roa_band is not None:
        # the region {W < c} reaches |d - d_s| = roa_band on phi = 0
        lam, level = score.lam, 0.5 * score.lam * score.roa_band**2
    try:
        runs = ipopt_designs(
            evaluator.config, evaluator.space, evaluator.grid, evaluator.objective, start,
            lam, level, SMOOTH_SHARE * left, seed,
        )  # fmt: skip
    except (ConfigError, RuntimeError) as exc:
        evaluator.note(f"IPOPT stage failed ({exc}): Powell alone")
        return False
    trials = [evaluator.evaluate(run.design) for run in runs]
    best = min(trials, key=lambda t: t.loss, default=None)
    statuses = ", ".join(sorted({run.status for run in runs})) or "no run (no time left)"
    if best is not None and best.loss < first.loss:
        evaluator.note(
            f"IPOPT stage: {len(runs)} run(s) ({statuses}), best sampled loss "
            f"{best.loss:.6g} against Powell's {first.loss:.6g}; Powell polishes from it"
        )
        return True
    evaluator.note(
        f"IPOPT stage: {len(runs)} run(s) ({statuses}) did not improve on Powell's "
        f"sampled loss {first.loss:.6g}: Powell's design stands"
    )
    return False


def continuous_search(
    evaluator: Evaluator, start: Design, seed: int = 0, smooth: bool = True
) -> Design:
    """Bounded Powell on the free continuous coordinates, then IPOPT on a smooth proxy.

    Powell starts at ``start``; each restart begins at the best point so far, moved by a
    random step (normal, :data:`RESTART_STEP` of each coordinate's range, clipped to the
    bounds), with the directions in a random order, until :data:`RESTARTS` restarts in
    a row do not improve.  With ``smooth`` and time left, IPOPT then solves the smooth
    proxy of :mod:`fuzzytrack.analysis.repair.smooth` from Powell's best design and a
    few seeded random points, within :data:`SMOOTH_SHARE` of the time left; the exact
    sampled score judges its designs (they are trials of ``evaluator`` like any other),
    and if one beats Powell's, Powell polishes from it the same way.  Powell comes first
    because its result is then exactly the one without the stage: the stage only adds
    designs, in time Powell leaves unused (IPOPT first led Powell to worse local optima
    on the paper's controller).  Everything stops when time runs out;
    :attr:`Evaluator.notes` says what the stage did (and why it did not run, failed or
    did not improve).

    Parameters
    ----------
    evaluator : Evaluator
    start : Design
        Its rule choices are kept.
    seed : int
        Seed of the restarts' steps and direction orders and of IPOPT's random starts.
    smooth : bool
        Run the IPOPT stage after Powell.

    Returns
    -------
    Design
        The best design found with ``start``'s rule choices.
    """
    from scipy.optimize import minimize

    space = evaluator.space
    free = np.flatnonzero(space.free)
    if free.size == 0:
        return start
    lo, hi = space.lower[free], space.upper[free]
    rng = np.random.default_rng(seed)

    def design(u: np.ndarray) -> Design:
        x = np.array(start.x, dtype=float)
        x[free] = lo + np.clip(u, 0.0, 1.0) * (hi - lo)
        return replace(start, x=tuple(float(v) for v in x))

    def f(u: np.ndarray) -> float:
        return evaluator.evaluate(design(u)).loss

    def best() -> Trial:
        return min(
            (t for t in evaluator.trials if t.design.choices == start.choices),
            key=lambda t: t.loss,
        )

    def scaled(trial: Trial) -> np.ndarray:
        return (np.asarray(trial.design.x, dtype=float)[free] - lo) / (hi - lo)

    def powell() -> None:
        u, stalled = scaled(best()), 0
        while stalled < RESTARTS:
            before = best().loss
            direc = np.eye(free.size)[rng.permutation(free.size)]
            minimize(
                f, u, method="Powell", bounds=[(0.0, 1.0)] * free.size,
                options={"direc": direc, "xtol": 1e-3, "ftol": 1e-5, "maxfev": 4000},
            )  # fmt: skip
            stalled = stalled + 1 if not best().loss < before else 0
            u = np.clip(scaled(best()) + rng.normal(0.0, RESTART_STEP, free.size), 0.0, 1.0)

    evaluator.evaluate(start)
    staged = False
    try:
        powell()
        staged = smooth
        if smooth and _smooth_stage(evaluator, best().design, seed):
            powell()
    except OutOfTime:
        if smooth and not staged:
            evaluator.note("IPOPT stage not run: Powell used all the time")
    return best().design


def pareto(trials: list[Trial], limit: int) -> list[Trial]:
    """The feasible trials no other beats on band, region and effort, at most ``limit``.

    A trial dominates another when its band is no wider, its region no smaller and its
    effort no larger, one of them strictly.  Of a front longer than ``limit``, evenly
    spaced points along the band are kept (the narrowest band and the largest region
    among them).

    Parameters
    ----------
    trials : list of Trial
    limit : int
        Most points kept, >= 2.

    Returns
    -------
    list of Trial
        Ordered by band.
    """
    points = []
    for t in trials:
        s = t.score
        if s is None or not s.feasible or s.band is None:
            continue
        points.append((s.band, -(s.roa_area or 0.0), s.effort, t))
    front = []
    for p in points:
        dominated = any(
            q[0] <= p[0] and q[1] <= p[1] and q[2] <= p[2] and q[:3] != p[:3] for q in points
        )
        if not dominated and all(q[:3] != p[:3] for q in front):
            front.append(p)
    front.sort(key=lambda p: p[:3])
    if len(front) > limit:
        keep = {0, len(front) - 1, min(range(len(front)), key=lambda i: front[i][1])}
        keep |= {round(x) for x in np.linspace(0, len(front) - 1, limit - len(keep) + 2)}
        front = [front[i] for i in sorted(keep)][:limit]
    return [p[3] for p in front]
