"""The three tiers of region results, always labelled, and their check against simulation.

========== ================================================ ==========================
tier       how ``dW/dt < 0`` on the annulus is established  what the result is
========== ================================================ ==========================
sampled    exact engine on a grid; a node where the          evidence (a narrow set of
           derivative is ``>= 0`` covers its cell's levels   increase between nodes can
                                                             be missed)
optimised  multi-start IPOPT on the surrogate, with its      evidence (local optima)
           measured error as a margin (:mod:`worst_case`)
certified  interval branch and bound on the actual fuzzy     a proof (for the
           controller (:mod:`certify`)                       continuous-time loop)
========== ================================================ ==========================

Nothing is called a proof unless its tier is ``certified``.  Every tier yields
the ROA level ``c*`` and ultimate bound ``b*`` of the corrected candidate
(:mod:`fuzzytrack.analysis.regions.levels`), the guaranteed band on ``d`` and ``phi``, and the
counterexamples to the paper's claim that its ``V_L`` decreases everywhere
(Theorem 1), each re-evaluated with the exact engine.

:func:`simulation_check` runs the batch simulator (:mod:`fuzzytrack.analysis.simulation.simulate`,
the paper's Euler loop (20)) from starts inside ``{W <= 0.95 c*}`` and just
outside ``{W = 1.1 c*}`` against targets with speed ``nu_T`` and checks the
statements along the trajectories: from inside, ``W(t) <= max(W(0), b*)``; in
the long run, ``W <= b*`` and ``|d - d_s|`` within the band.  A violation is
reported with its size, never dropped (the certificate is for the
continuous-time loop; the simulation is sampled-data).

:func:`gain_curve` is the ISS-style gain: ``b*`` and the distance band as
functions of the target speed bound ``nu_T`` (each with its best lambda);
:func:`noise_gain_curve` the same against the amplitude of bounded relative
measurement noise.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
from fuzzytrack.analysis import speeds
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import Certificate, certify, exact_vdot
from fuzzytrack.analysis.regions.enclosure import Enclosure, enclose_omega, enclose_velocity
from fuzzytrack.analysis.regions.interval import Interval
from fuzzytrack.analysis.regions.levels import (
    Domain,
    Levels,
    band,
    exclusion_floor,
    level_cap,
    level_gap,
    sublevel_area,
)
from fuzzytrack.analysis.regions.settings import TIERS
from fuzzytrack.analysis.regions.surrogate import Surrogate
from fuzzytrack.analysis.regions.worst_case import (
    DEFAULT_LAMBDAS,
    LambdaResult,
    LambdaSearch,
    candidate_profile,
    max_vdot,
    polish_levels,
    search_lambda,
)
from fuzzytrack.analysis.simulation.scenarios import start_from
from fuzzytrack.analysis.simulation.simulate import simulate
from fuzzytrack.analysis.simulation.targets import Circle, Stationary, sudden_turns
from fuzzytrack.analysis.surface.pipeline import DEFAULT_LAMBDA as PAPER_LAMBDA
from fuzzytrack.analysis.surface.sampling import Surface
from fuzzytrack.analysis.surface.sector import node_cells
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import TrackingController, TrackingParams
from numpy.typing import NDArray

Array = NDArray[np.float64]

TIER_LABELS = {
    "sampled": "sampled (exact engine on a grid: evidence, not proof)",
    "optimised": "optimised (CasADi/IPOPT on a surrogate, local: evidence, not proof)",
    "certified": "certified (interval branch and bound on the actual controller: proof)",
}
#: Grid (d [m], phi [rad]) and lambdas of :func:`noise_gain_curve`.
NOISE_GRID = (0.05, math.radians(2.0))
NOISE_LAMBDAS = tuple(float(x) for x in np.geomspace(0.05, 5.0, 13))


def check_tier(tier: str) -> str:
    if tier not in TIERS:
        raise ConfigError(f"tier must be one of {', '.join(TIERS)}, got {tier!r}")
    return tier


@dataclass(frozen=True)
class RegionResult:
    """The corrected candidate's region at one tier.

    Attributes
    ----------
    tier : str
        One of :data:`TIERS`.
    candidate : Candidate
        With the lambda used.
    domain : Domain
    levels : Levels
        ``b*`` (ultimate bound) and ``c*`` (ROA level), or none.
    limiting_points : list of dict
        Points where the derivative is ``>= 0`` that fix ``b*`` and ``c*``
        (exactly re-evaluated), when the tier has them.
    undecided_boxes : list of dict
        Boxes neither proven nor refuted (certified tier only).
    details : dict
        Tier-specific data (grid, surrogate, certificate statistics).
    seconds : float
    note : str
        What the statement must add about the controller (:func:`standstill_note`), or
        empty.
    """

    tier: str
    candidate: Candidate
    domain: Domain
    levels: Levels
    limiting_points: list[dict] = field(default_factory=list)
    undecided_boxes: list[dict] = field(default_factory=list)
    details: dict = field(default_factory=dict)
    seconds: float = 0.0
    note: str = ""

    @property
    def reason(self) -> str | None:
        """Why the statement does not apply (``nu_T >= nu_R``, :mod:`fuzzytrack.analysis.speeds`),
        or None."""
        p = self.candidate.params
        return speeds.reason(p.nu_R, p.nu_T) if speeds.target_not_slower(p.nu_R, p.nu_T) else None

    @property
    def claimed(self) -> bool:
        """Whether a region is claimed: an annulus of decrease found, and the statement applies."""
        return self.levels.exists and self.reason is None

    @property
    def is_proof(self) -> bool:
        """True only for a certified tier that found an annulus of decrease, and applies."""
        return self.tier == "certified" and self.claimed

    def bands(self) -> dict:
        """Guaranteed bands at ``b*`` (tracking band) and ``c*`` (region)."""
        if not self.claimed:
            return {"ultimate": None, "region": None}
        return {
            "ultimate": band(self.candidate, self.levels.ultimate_bound),
            "region": band(self.candidate, self.levels.roa_level),
        }

    def statement(self) -> str:
        """One sentence of what is (and is not) claimed (and the note), without a tier label.

        The verb says whether it is proven; a reader names the tier once, from
        :attr:`tier` (the ``region`` command prints :data:`TIER_LABELS` before it, the
        report its tier text).
        """
        text = self._claim()
        return f"{text} {self.note}" if self.note else text

    def _claim(self) -> str:
        lam = self.candidate.lam
        if self.reason is not None:
            return (
                f"lambda = {lam:.4g}: the corrected statement {self.reason}; no "
                "region and no tracking band are claimed."
            )
        if not self.levels.exists:
            return (
                f"lambda = {lam:.4g}: no annulus {{b* < W < c*}} of decrease was "
                "found inside the domain, so no region and no tracking band are claimed."
            )
        b = self.bands()
        u, r = b["ultimate"], b["region"]
        verb = "proven" if self.is_proof else "estimated (not proven)"
        return (
            f"lambda = {lam:.4g}: dW/dt < 0 {verb} on "
            f"b* = {self.levels.ultimate_bound:.4g} < W < c* = {self.levels.roa_level:.4g} "
            "for every target with speed <= "
            f"{self.candidate.params.nu_T:g} m/s ({self.candidate.disturbance} model). Every "
            f"solution starting with W < c* (e.g. |d - d_s| < {r['distance_error']:.3g} m at "
            f"phi = 0, |phi| < {math.degrees(r['phi'][1]):.3g} deg at d = d_s) stays there and "
            f"ends in W <= b*: |d - d_s| <= {u['distance_error']:.3g} m, |phi| <= "
            f"{math.degrees(u['phi'][1]):.3g} deg."
        )

    def as_dict(self) -> dict:
        """JSON-ready."""
        b = self.bands()
        return {
            "tier": self.tier,
            "tier_label": TIER_LABELS[self.tier],
            "is_proof": self.is_proof,
            "applies": self.reason is None,
            "reason": self.reason,
            "candidate": self.candidate.label,
            "lambda": self.candidate.lam,
            "disturbance": self.candidate.disturbance,
            "roa_level": self.levels.roa_level if self.claimed else None,
            "ultimate_bound": self.levels.ultimate_bound if self.claimed else None,
            "level_floor": self.levels.floor,
            "level_cap": self.levels.cap,
            "distance_band": b["ultimate"],
            "roa_band": b["region"],
            "roa_area": (
                sublevel_area(self.candidate, self.levels.roa_level, self.domain)
                if self.claimed
                else None
            ),
            "limiting_points": self.limiting_points,
            "undecided_boxes": self.undecided_boxes,
            "statement": self.statement(),
            "details": self.details,
            "seconds": self.seconds,
        }


def standstill_note(controller: TrackingController) -> str:
    """Why a bicycle's region cannot hold the tracking point, or empty for a unicycle.

    Parameters
    ----------
    controller : TrackingController

    Returns
    -------
    str
        For a bicycle: its ``Omega = V tan(gamma) / L`` vanishes wherever ``V = 0``
        (at ``d = d_s`` for the velocity rule), so there the worst-case ``dW/dt`` is
        ``nu_T |phi| / d >= 0`` for every ``phi`` and no annulus of decrease can
        separate the tracking point from ``|phi| = pi``.
    """
    if controller.plant != "bicycle":
        return ""
    where = "d = d_s" if controller.uses_speed_rule else "the distances where V(d, phi) = 0"
    return (
        "A bicycle turns at Omega = V tan(gamma)/L, which vanishes with V (at "
        f"{where}): standing still it cannot turn, so there the worst-case dW/dt is "
        "nu_T |phi|/d >= 0 at every phi, and the bound on phi is only what the sublevel "
        "sets reaching |phi| = pi allow."
    )


# --- sampled tier -------------------------------------------------------------------------


def _grid_vdot(candidate: Candidate, surface: Surface) -> tuple[Array, Array, Array]:
    D, P = surface.mesh()
    return D, P, candidate.vdot(D, P, surface.omega, surface.velocity)


def _excluded(candidate: Candidate, domain: Domain, D: Array, P: Array) -> NDArray[np.bool_]:
    box = domain.excluded_box(candidate)
    if box is None:
        return np.zeros(D.shape, dtype=bool)
    (d0, d1), (p0, p1) = box
    return (D >= d0) & (D <= d1) & (P >= p0) & (P <= p1)


def _cell_levels(candidate: Candidate, d: Array, phi: Array) -> tuple[Array, Array]:
    """Range of the candidate over each node's cell of the grid ``d x phi``, ``(nd, nphi)``."""
    dl, dh = node_cells(d)
    pl, ph = node_cells(phi)
    DL, PL = np.meshgrid(dl, pl, indexing="ij")
    DH, PH = np.meshgrid(dh, ph, indexing="ij")
    r = candidate.value_range(Interval(DL, DH), Interval(PL, PH))
    return r.lo, r.hi


def sampled_levels(
    candidate: Candidate,
    domain: Domain,
    surface: Surface,
    cells: tuple[Array, Array] | None = None,
) -> tuple[Levels, dict]:
    """``(b*, c*)`` from the grid: bad nodes cover their cells' levels.

    ``cells`` are the cells' level ranges (:func:`_cell_levels`, which depend on
    lambda only), when already computed.

    Returns
    -------
    levels : Levels
    info : dict
        ``bad_nodes``, ``nodes`` and the grid spacing.
    """
    D, P, vdot = _grid_vdot(candidate, surface)
    bad = ~(vdot < 0.0) & ~_excluded(candidate, domain, D, P)
    lo, hi = _cell_levels(candidate, surface.d, surface.phi) if cells is None else cells
    levels = level_gap(
        lo[bad], hi[bad], exclusion_floor(candidate, domain), level_cap(candidate, domain)
    )
    info = {
        "nodes": int(vdot.size),
        "bad_nodes": int(bad.sum()),
        "spacing_min": [float(np.min(np.diff(surface.d))), float(np.min(np.diff(surface.phi)))],
        "spacing_max": [float(np.max(np.diff(surface.d))), float(np.max(np.diff(surface.phi)))],
    }
    return levels, info


def sampled_lambda_search(
    candidate: Candidate,
    domain: Domain,
    surface: Surface,
    lambdas=DEFAULT_LAMBDAS,
    cells: dict | None = None,
) -> LambdaSearch:
    """The lambda search of :func:`fuzzytrack.analysis.regions.worst_case.search_lambda`, on the
    grid.

    ``cells`` maps lambda to :func:`_cell_levels` (a cache shared between searches).
    """
    results = []
    cells = {} if cells is None else cells
    for lam in lambdas:
        c = candidate.with_lam(lam)
        if lam not in cells:
            cells[lam] = _cell_levels(c, surface.d, surface.phi)
        levels, _ = sampled_levels(c, domain, surface, cells[lam])
        if levels.exists:
            dist = band(c, levels.ultimate_bound)["distance_error"]
            area = sublevel_area(c, levels.roa_level, domain, n=201)
            results.append(LambdaResult(lam, levels, dist, area))
        else:
            results.append(LambdaResult(lam, levels, None, None))
    ok = [r for r in results if r.levels.exists]
    if not ok:
        return LambdaSearch(results)
    return LambdaSearch(
        results,
        min(ok, key=lambda r: r.distance_band).lam,
        max(ok, key=lambda r: r.roa_area).lam,
    )


def _limiting_points(candidate: Candidate, D, P, vdot, levels: Levels) -> list[dict]:
    """The bad nodes closest in level to ``b*`` (from below) and ``c*`` (from above)."""
    if not levels.exists:
        return []
    W = candidate.value(D, P)
    bad = ~(vdot < 0.0)
    out = []
    for which, mask in (
        ("ultimate_bound", bad & (W <= levels.ultimate_bound)),
        ("roa_level", bad & (W >= levels.roa_level)),
    ):
        if not mask.any():
            continue
        idx = np.flatnonzero(mask.ravel())
        key = W.ravel()[idx]
        i = idx[np.argmax(key) if which == "ultimate_bound" else np.argmin(key)]
        out.append(
            {
                "level": which,
                "d": float(D.ravel()[i]),
                "phi": float(P.ravel()[i]),
                "vdot": float(vdot.ravel()[i]),
                "value": float(W.ravel()[i]),
            }
        )
    return out


def sampled_region(candidate: Candidate, domain: Domain, surface: Surface) -> RegionResult:
    """The sampled tier for ``candidate`` (its lambda)."""
    start = time.perf_counter()
    levels, info = sampled_levels(candidate, domain, surface)
    D, P, vdot = _grid_vdot(candidate, surface)
    points = _limiting_points(candidate, D, P, vdot, levels)
    return RegionResult(
        "sampled", candidate, domain, levels, points, [], info, time.perf_counter() - start
    )


# --- optimised tier -----------------------------------------------------------------------


def optimised_region(
    controller: TrackingController,
    surrogate: Surrogate,
    candidate: Candidate,
    domain: Domain,
    *,
    seed: int = 0,
) -> RegionResult:
    """The optimised tier for ``candidate``: profile levels polished by IPOPT."""
    start = time.perf_counter()
    profile, rough = candidate_profile(surrogate, candidate, domain)
    levels, points = polish_levels(surrogate, candidate, domain, profile, rough, seed=seed)
    limiting = []
    for which, pt in points.items():
        if pt is None:
            continue
        d, phi = pt
        exact = float(exact_vdot(controller, candidate, d, phi))
        value = float(candidate.value(d, phi))
        limiting.append({"level": which, "d": d, "phi": phi, "vdot": exact, "value": value})
    worst = max_vdot(controller, surrogate, candidate, domain, seed=seed)
    details = {
        "surrogate": surrogate.as_dict(),
        "profile_levels": {"ultimate_bound": rough.ultimate_bound, "roa_level": rough.roa_level},
        "max_vdot": worst.as_dict(),
    }
    return RegionResult(
        "optimised", candidate, domain, levels, limiting, [], details, time.perf_counter() - start
    )


# --- certified tier -----------------------------------------------------------------------


def certified_region(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    *,
    hint: Levels | None = None,
    **certify_options,
) -> tuple[RegionResult, Certificate]:
    """The certified tier: branch and bound, refined around the ``hint`` levels if given.

    With a hint ``(b, c)`` only boxes with levels in ``[0.8 b, 1.25 c]`` are refined
    (sound either way, see :func:`fuzzytrack.analysis.regions.certify.certify`); if that window
    yields no annulus, the whole range ``[0, cap]`` is refined.  Only what the levels
    need is refined (``levels_only``, unless ``certify_options`` says otherwise).
    """
    start = time.perf_counter()
    options = {"levels_only": True, **certify_options}
    cert = None
    if hint is not None and hint.exists:
        window = (0.8 * hint.ultimate_bound, min(hint.cap, 1.25 * hint.roa_level))
        cert = certify(controller, candidate, domain, refine_levels=window, **options)
    if cert is None or not cert.levels.exists:
        cert = certify(controller, candidate, domain, **options)
    levels = cert.levels
    limiting = []
    if levels.exists:
        bad = cert.mask("counterexample")
        vals = cert.point_vdot
        W = cert.value
        for which, mask, key in (
            ("ultimate_bound", bad & (W.hi <= levels.ultimate_bound), W.hi),
            ("roa_level", bad & (W.lo >= levels.roa_level), -W.lo),
        ):
            if mask.any():
                i = np.flatnonzero(mask)[np.argmax(key[mask])]
                d, phi = cert.point[i]
                limiting.append(
                    {
                        "level": which,
                        "d": float(d),
                        "phi": float(phi),
                        "vdot": float(vals[i]),
                        "value": float(candidate.value(d, phi)),
                    }
                )
    details = {"certificate": {**cert.stats, "area_fractions": cert.area_fractions()}}
    result = RegionResult(
        "certified",
        candidate,
        domain,
        levels,
        limiting,
        cert.undecided_boxes(),
        details,
        time.perf_counter() - start,
    )
    return result, cert


# --- the paper's claim ----------------------------------------------------------------------


def paper_counterexamples(
    controller: TrackingController,
    params: TrackingParams,
    domain: Domain,
    tier: str,
    *,
    surface: Surface | None = None,
    surrogate: Surrogate | None = None,
    disturbance: str = "box",
    limit: int = 10,
    limit_boxes: int = 200,
    certify_options: dict | None = None,
) -> dict:
    """Counterexamples to Theorem 1's ``dV_L/dt < 0`` (``V_L = phi^2/2 + lambda d``).

    At ``phi = 0`` the derivative is ``lambda (nu_T - V(d))`` with the worst target
    motion, and ``V(d) <= 0`` for ``d <= d_s``: it is ``>= 0`` there for every
    ``lambda > 0``, so the tiers look for the worst points at :data:`PAPER_LAMBDA`.

    Returns
    -------
    dict
        ``tier``, ``lambda``, ``claim``, ``counterexamples`` (each re-evaluated with
        the exact engine: ``d``, ``phi``, ``vdot``, ``value``), ``count`` and, for
        the certified tier, the area fractions and the undecided boxes (their
        ``undecided_count`` and the first ``limit_boxes`` of them).
    """
    cand = Candidate("paper", PAPER_LAMBDA, params, disturbance)
    out = {
        "tier": tier,
        "tier_label": TIER_LABELS[tier],
        "lambda": PAPER_LAMBDA,
        "claim": "Theorem 1: dV_L/dt < 0 for all d > 0, (d, phi) != (0, 0)",
    }
    if tier == "sampled":
        D, P, vdot = _grid_vdot(cand, surface)
        bad = ~(vdot < 0.0)
        idx = np.flatnonzero(bad.ravel())
        idx = idx[np.argsort(-vdot.ravel()[idx])][:limit]
        pts = [(float(D.ravel()[i]), float(P.ravel()[i])) for i in idx]
        out["count"] = int(bad.sum())
        out["nodes"] = int(bad.size)
    elif tier == "optimised":
        worst = max_vdot(controller, surrogate, cand, domain)
        pts = [(worst.d, worst.phi)] if worst.exact_vdot >= 0.0 else []
        out["count"] = len(pts)
        out["max_vdot"] = worst.as_dict()
    else:
        cert = certify(
            controller, cand, domain, refine_levels=(0.0, math.inf), **(certify_options or {})
        )
        pts = [(c["d"], c["phi"]) for c in cert.counterexamples(limit)]
        out["count"] = int(cert.mask("counterexample").sum())
        out["area_fractions"] = cert.area_fractions()
        undecided = cert.undecided_boxes()
        out["undecided_count"] = len(undecided)
        out["undecided_boxes"] = undecided[:limit_boxes]
        out["certificate"] = cert.stats
    d_s = params.d_s
    pts.append((0.5 * d_s, 0.0))  # the family at phi = 0, d < d_s (any lambda)
    out["counterexamples"] = [
        {
            "d": d,
            "phi": phi,
            "vdot": float(exact_vdot(controller, cand, d, phi)),
            "value": float(cand.value(d, phi)),
        }
        for d, phi in pts
    ]
    return out


# --- simulation check -------------------------------------------------------------------------


def _targets(params: TrackingParams) -> dict:
    nu_T = params.nu_T
    out = {"stationary": Stationary((0.0, 0.0))}
    if nu_T > 0:
        out["circle"] = Circle((0.0, 0.0), 5.0, nu_T)
        out["sudden"] = sudden_turns(
            (0.0, 0.0), np.radians([0.0, 90.0, -45.0, 45.0, -90.0]), 12.0, nu_T
        )
    return out


def _level_starts(candidate: Candidate, domain: Domain, level: float, n: int) -> Array:
    """``n`` points ``(d, phi)`` on the level curve ``{W = level}`` inside the domain."""
    from fuzzytrack.analysis.regions.worst_case import level_curve

    d, phi = level_curve(candidate, domain, level, 8 * n)
    keep = np.linspace(0, d.size - 1, n).astype(int) if d.size else np.array([], int)
    return np.stack([d[keep], phi[keep]], axis=1)


def simulation_check(
    controller: TrackingController,
    result: RegionResult,
    *,
    n_starts: int = 8,
    duration: float = 40.0,
    seed: int = 0,
) -> dict:
    """Simulate from inside and just outside the region and check the statements.

    Returns
    -------
    dict
        Per target: the inside runs' largest excess ``W(t) - max(W(0), b*)``
        (``> 0`` is a violation of the invariance statement), the long-run maximum
        of ``W`` and of ``|d - d_s|`` over the last third against ``b*`` and the
        band, the outside runs' outcome (no claim is made for them), and
        ``violations`` (a list of sentences; empty when everything holds).
        ``trajectories`` holds ``t``, and ``(d, phi)`` of every run (the first
        ``inside`` start inside), subsampled to about 400 samples, for plotting.
    """
    if not result.claimed:
        return {"checked": False, "reason": "no region to check", "violations": []}
    cand, lv = result.candidate, result.levels
    inside = _level_starts(cand, result.domain, 0.95 * lv.roa_level, n_starts)
    if not len(inside):
        return {
            "checked": False,
            "reason": "no start found inside the region (it is smaller than the start search)",
            "violations": [],
        }
    outside_level = 1.1 * lv.roa_level
    outside = (
        _level_starts(cand, result.domain, outside_level, max(2, n_starts // 3))
        if outside_level < lv.cap
        else np.empty((0, 2))
    )
    rng = np.random.default_rng(seed)
    starts_dp = np.concatenate([inside, outside])
    n_in = len(inside)
    out: dict = {"checked": True, "violations": [], "targets": {}, "trajectories": {}}
    d_s, r_band = cand.params.d_s, band(cand, lv.ultimate_bound)["distance_error"]
    for name, target in _targets(cand.params).items():
        p0 = target.position(0.0)
        v0 = target.velocity(0.0)
        psi0 = float(np.arctan2(v0[1], v0[0])) if np.hypot(*v0) > 0 else 0.0
        bearing = rng.uniform(-np.pi, np.pi, len(starts_dp))
        states = start_from(p0, psi0, starts_dp[:, 0], bearing, starts_dp[:, 1])
        traj = simulate(controller, target, states, duration, seed=seed)
        W = cand.value(traj.d, traj.phi)
        tail = traj.t >= traj.t[-1] * (2.0 / 3.0)
        w_in = W[:, :n_in]
        excess = w_in - np.maximum(w_in[0], lv.ultimate_bound)[None, :]
        long_w = float(w_in[tail].max())
        long_d = float(np.abs(traj.d[tail][:, :n_in] - d_s).max())
        rec = {
            "starts_inside": n_in,
            "starts_outside": len(outside),
            "max_invariance_excess": float(excess.max()),
            "long_run_max_W": long_w,
            "long_run_max_distance_error": long_d,
            "ultimate_bound": lv.ultimate_bound,
            "distance_band": r_band,
            "min_distance": float(traj.d[:, :n_in].min()),
            "outside_end_W": [float(x) for x in W[-1, n_in:]],
            "outside_converged": [bool(x <= lv.ultimate_bound) for x in W[-1, n_in:]],
        }
        out["targets"][name] = rec
        every = max(1, len(traj.t) // 400)
        out["trajectories"][name] = {
            "t": traj.t[::every].tolist(),
            "d": traj.d[::every].T.tolist(),
            "phi": traj.phi[::every].T.tolist(),
            "inside": n_in,
        }
        if rec["max_invariance_excess"] > 1e-9:
            out["violations"].append(
                f"{name}: a trajectory from inside {{W <= 0.95 c*}} reached W = "
                f"{rec['max_invariance_excess']:.3g} above max(W(0), b*) (sampled-data loop (20), "
                f"T = {cand.params.T:g} s; the certificate is for the continuous-time loop)"
            )
        if long_w > lv.ultimate_bound:
            out["violations"].append(
                f"{name}: over the last third of {duration:g} s, W reached {long_w:.4g} > b* = "
                f"{lv.ultimate_bound:.4g} (|d - d_s| up to {long_d:.3g} m, band {r_band:.3g} m)"
            )
    return out


# --- gain curves ---------------------------------------------------------------------------


def gain_curve(
    candidate: Candidate,
    domain: Domain,
    surface: Surface,
    nu_T_values: Array,
    lambdas=DEFAULT_LAMBDAS,
) -> dict:
    """``b*`` and the distance band against ``nu_T`` (sampled tier, best lambda each).

    Returns
    -------
    dict
        ``tier`` ("sampled"), ``nu_T``, ``lambda``, ``ultimate_bound``,
        ``distance_band``, ``phi_band`` (lists; None where no annulus exists).
    """
    rows = {"nu_T": [], "lambda": [], "ultimate_bound": [], "distance_band": [], "phi_band": []}
    cells: dict = {}
    for nu_T in nu_T_values:
        params = replace(candidate.params, nu_T=float(nu_T))
        c = Candidate(candidate.name, candidate.lam, params, candidate.disturbance)
        search = sampled_lambda_search(c, domain, surface, lambdas, cells)
        rows["nu_T"].append(float(nu_T))
        if search.best_bound is None:
            for key in ("lambda", "ultimate_bound", "distance_band", "phi_band"):
                rows[key].append(None)
            continue
        best = next(r for r in search.results if r.lam == search.best_bound)
        bnd = band(c.with_lam(best.lam), best.levels.ultimate_bound)
        rows["lambda"].append(best.lam)
        rows["ultimate_bound"].append(best.levels.ultimate_bound)
        rows["distance_band"].append(bnd["distance_error"])
        rows["phi_band"].append(bnd["phi"][1])
    return {"tier": "sampled", "tier_label": TIER_LABELS["sampled"], **rows}


def curve_limits(values: list[float], bounds: list[float | None]) -> dict[str, float | None]:
    """Where a gain curve stops finding a region: the last value with one, the first without.

    Parameters
    ----------
    values : list of float
        The curve's abscissa (``nu_T`` [m/s], or a noise fraction), any order.
    bounds : list of float or None, same length
        The ultimate bound ``b*`` at each value, None where no annulus of decrease exists.

    Returns
    -------
    dict
        ``largest_with_region``: the largest value with a region; ``smallest_without``:
        the smallest value without one (None when there is no such value).  A curve whose
        regions come and go has ``largest_with_region > smallest_without``.
    """
    if len(values) != len(bounds):
        raise ConfigError(f"a gain curve has {len(values)} values but {len(bounds)} bounds")
    found = [v for v, b in zip(values, bounds, strict=True) if b is not None]
    missing = [v for v, b in zip(values, bounds, strict=True) if b is None]
    return {
        "largest_with_region": max(found) if found else None,
        "smallest_without": min(missing) if missing else None,
    }


def _noisy_enclosure(
    enclose: Callable[[TrackingController, Interval, Interval], Enclosure],
    controller: TrackingController,
    d: Array,
    phi: Array,
    fraction: float,
) -> tuple[Interval, Interval]:
    """``enclose`` over every measurement of ``(d, phi)`` under the noise, and ``d_m``'s range."""
    dm = Interval(np.maximum(d * (1.0 - fraction), 0.0), d * (1.0 + fraction))
    dm = Interval(np.maximum(dm.lo - 1e-12, 0.0), dm.hi + 1e-12)
    lo, hi = phi - fraction * np.abs(phi), phi + fraction * np.abs(phi)
    main = Interval(np.maximum(lo, -math.pi), np.minimum(hi, math.pi))
    out = enclose(controller, dm, main).output
    for over, piece in (
        (
            hi > math.pi,
            Interval(np.full_like(hi, -math.pi), np.maximum(hi - 2 * math.pi, -math.pi)),
        ),
        (
            lo < -math.pi,
            Interval(np.minimum(lo + 2 * math.pi, math.pi), np.full_like(lo, math.pi)),
        ),
    ):
        if over.any():
            extra = enclose(controller, dm[over], piece[over]).output
            out = Interval(out.lo.copy(), out.hi.copy())
            out.lo[over] = np.minimum(out.lo[over], extra.lo)
            out.hi[over] = np.maximum(out.hi[over], extra.hi)
    return out, dm


def noisy_omega(
    controller: TrackingController, d: Array, phi: Array, fraction: float
) -> tuple[Interval, Interval]:
    """Enclosures of what the controller can command under bounded relative noise.

    The sensing model of scenario 3 (:class:`fuzzytrack.analysis.simulation.sensing.NoiseModel`,
    uniform):
    ``d_m = max(d (1 + f u_d), 0)`` and ``phi_m = wrap(phi + f |phi| u_phi)`` with
    ``|u| <= 1``.  Returns the enclosure of ``Omega_F(d_m, phi_m)`` (both pieces of a
    wrapped angle range) and the range of ``d_m`` (for the velocity rule), at each point.

    Parameters
    ----------
    controller : TrackingController
    d, phi : ndarray, shape (N,)
        True distances [m] and angles [rad].
    fraction : float
        Noise amplitude, a fraction of the true values.

    Returns
    -------
    omega : Interval, shape (N,)
        Contains ``Omega_F`` at every admissible measurement [rad/s].
    measured_d : Interval, shape (N,)
        The range of ``d_m`` [m].
    """
    return _noisy_enclosure(enclose_omega, controller, d, phi, fraction)


def noisy_velocity(
    controller: TrackingController, d: Array, phi: Array, fraction: float
) -> Interval:
    """Enclosure of a fuzzy speed output ``V(d_m, phi_m)`` under the noise of :func:`noisy_omega`.

    Parameters
    ----------
    controller : TrackingController
        With a fuzzy speed output.
    d, phi : ndarray, shape (N,)
        True distances [m] and angles [rad].
    fraction : float
        Noise amplitude, a fraction of the true values.

    Returns
    -------
    Interval, shape (N,)
        Contains ``V`` at every admissible measurement [m/s].
    """
    return _noisy_enclosure(enclose_velocity, controller, d, phi, fraction)[0]


def noise_gain_curve(
    controller: TrackingController,
    candidate: Candidate,
    domain: Domain,
    fractions: Array,
    spacing: tuple[float, float] = NOISE_GRID,
    lambdas=NOISE_LAMBDAS,
) -> dict:
    """``b*`` and the distance band against the relative noise amplitude (best lambda each).

    At every node of a grid over ``d <= 2 d_s`` (where every admissible sublevel
    set lies) the derivative is bounded over *all* admissible measurement errors
    (uniform noise of amplitude ``fraction``, see :func:`noisy_omega`) with the
    enclosure of the fuzzy output: rigorous in the noise, sampled in the state,
    so the tier is ``sampled``.  Gaussian noise is unbounded and has no such curve.

    Parameters
    ----------
    fractions : ndarray
        Noise amplitudes, fractions of the true values.
    spacing : (float, float)
        Grid spacing (d [m], phi [rad]).
    lambdas : sequence of float
    """
    d_hi = min(domain.d[1], 2.0 * candidate.params.d_s)
    d = np.linspace(domain.d[0], d_hi, max(2, math.ceil((d_hi - domain.d[0]) / spacing[0])) + 1)
    phi = np.linspace(*domain.phi, max(2, math.ceil(2 * math.pi / spacing[1])) + 1)
    D, P = np.meshgrid(d, phi, indexing="ij")
    excluded = _excluded(candidate, domain, D, P)
    rows = {
        "fraction": [],
        "lambda": [],
        "ultimate_bound": [],
        "distance_band": [],
        "phi_band": [],
    }
    cells = {lam: _cell_levels(candidate.with_lam(lam), d, phi) for lam in lambdas}
    for fraction in fractions:
        omega, dm = noisy_omega(controller, D.ravel(), P.ravel(), float(fraction))
        speed = (
            None
            if controller.uses_speed_rule
            else noisy_velocity(controller, D.ravel(), P.ravel(), float(fraction))
        )
        best = None
        for lam in lambdas:
            c = candidate.with_lam(lam)
            bound = c.vdot_range(
                Interval.point(D.ravel()), Interval.point(P.ravel()), omega, dm, speed
            ).hi.reshape(D.shape)
            bad = ~(bound < 0.0) & ~excluded
            lo, hi = cells[lam]
            lv = level_gap(lo[bad], hi[bad], exclusion_floor(c, domain), level_cap(c, domain))
            if lv.exists:
                dist = band(c, lv.ultimate_bound)["distance_error"]
                if best is None or dist < best[1]:
                    best = (lam, dist, lv, c)
        rows["fraction"].append(float(fraction))
        if best is None:
            for key in ("lambda", "ultimate_bound", "distance_band", "phi_band"):
                rows[key].append(None)
            continue
        lam, dist, lv, c = best
        rows["lambda"].append(lam)
        rows["ultimate_bound"].append(lv.ultimate_bound)
        rows["distance_band"].append(dist)
        rows["phi_band"].append(band(c, lv.ultimate_bound)["phi"][1])
    return {
        "tier": "sampled",
        "tier_label": TIER_LABELS["sampled"],
        "noise": "uniform, relative (fuzzytrack.analysis.simulation.sensing.NoiseModel)",
        "grid": [float(spacing[0]), float(spacing[1])],
        **rows,
    }


def search(
    tier: str,
    candidate: Candidate,
    domain: Domain,
    surface: Surface,
    surrogate: Surrogate | None,
    lambdas=DEFAULT_LAMBDAS,
) -> LambdaSearch:
    """The lambda search of a tier: on the grid (sampled, or no surrogate) or the surrogate."""
    if check_tier(tier) == "sampled" or surrogate is None:
        return sampled_lambda_search(candidate, domain, surface, lambdas)
    return search_lambda(surrogate, candidate, domain, lambdas)
