"""Optimised tier: worst-case search with CasADi/IPOPT on the surrogate, and the lambda search.

All searches use the surrogate ``Omega_S`` of :mod:`fuzzytrack.analysis.regions.surrogate` and
the conservative derivative

.. math::  g(d, \\varphi) = \\dot V_{worst}(d, \\varphi, \\Omega_S) + \\epsilon |\\varphi|,

where ``epsilon(d, phi)`` is the surrogate's local measured error
(:mod:`fuzzytrack.analysis.regions.surrogate`; ``-phi Omega`` is the only place ``Omega``
enters), so ``g >= 0`` wherever the exact derivative is (up to the error
between the check points).  The results are **optimised**: local
optima of a multi-start search, evidence and not proof.

* :func:`max_vdot`: the maximum of ``g`` over the domain minus the excluded
  box around the target set (IPOPT from the best points of a coarse sample and
  from seeded random points, on each of the rectangles that tile the domain
  minus the exclusion), re-evaluated exactly with the engine at the maximiser.
* :func:`level_profile`: ``f(c) = max g`` over the level curve ``{W = c}`` of
  the corrected candidate (dense sampling of the ellipse
  ``d = d_s + sqrt(2c/lambda) cos t``, ``phi = sqrt(2c) sin t``); the bad levels
  ``f >= 0`` give ``(b*, c*)`` by :func:`fuzzytrack.analysis.regions.levels.level_gap`.
* :func:`polish_levels`: the two NLPs behind ``(b*, c*)`` solved with IPOPT,
  ``b* = max W s.t. g >= 0, W <= c_mid`` (the smallest sublevel set outside
  which the derivative is negative) and ``c* = min W s.t. g >= 0, W >= c_mid``
  (the largest sublevel set inside the set of decrease, capped by the domain).
* :func:`search_lambda`: the profile for every lambda of a grid; which lambda
  gives the smallest guaranteed distance band and which the largest region.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import pairwise

import numpy as np
from fuzzytrack.analysis.regions.candidates import Candidate
from fuzzytrack.analysis.regions.certify import exact_vdot
from fuzzytrack.analysis.regions.levels import (
    Domain,
    Levels,
    band,
    exclusion_floor,
    level_cap,
    level_gap,
    sublevel_area,
)
from fuzzytrack.analysis.regions.settings import RegionSettings
from fuzzytrack.analysis.regions.surrogate import Surrogate
from fuzzytrack.controller.tracking import TrackingController
from numpy.typing import NDArray

Array = NDArray[np.float64]

#: IPOPT options: quiet, limited-memory Hessian (the linear surrogate has none).
IPOPT_OPTIONS = {
    "ipopt.print_level": 0,
    "ipopt.sb": "yes",
    "print_time": False,
    "ipopt.max_iter": 200,
    "ipopt.tol": 1e-9,
    "ipopt.hessian_approximation": "limited-memory",
}
#: IPOPT iterations per start of the level NLPs of :func:`polish_levels`.
POLISH_ITERATIONS = 30
#: lambdas of the search by default (:meth:`RegionSettings.full`), [1/m^2].
DEFAULT_LAMBDAS = RegionSettings.full().lambda_values()


def conservative_vdot(surrogate: Surrogate, candidate: Candidate, d, phi) -> Array:
    """``g``: the worst-case derivative with ``Omega_S``, plus the surrogate margin [1/s]."""
    omega = surrogate.omega(d, phi)
    return candidate.vdot(d, phi, omega) + surrogate.margin(d, phi)


def _casadi_g(surrogate: Surrogate, candidate: Candidate):
    import casadi as ca

    x = ca.MX.sym("x", 2)
    omega = surrogate.function(x[0], x[1])
    vdot = candidate.casadi_vdot()(x[0], x[1], omega)
    margin = surrogate.error_function(x[0], x[1]) * ca.fabs(x[1])
    return x, vdot + margin, candidate.casadi_value()(x[0], x[1])


def _inside(x, lbx, ubx) -> tuple[float, float]:
    """IPOPT's solution clipped to the bounds (IPOPT relaxes them by about 1e-8)."""
    d, phi = np.clip(np.asarray(x, dtype=float).ravel(), lbx, ubx)
    return float(d), float(phi)


def _rectangles(domain: Domain, candidate: Candidate) -> list[tuple[tuple[float, float], ...]]:
    """The rectangles tiling the domain minus the excluded box."""
    excl = domain.excluded_box(candidate)
    if excl is None:
        return [(domain.d, domain.phi)]
    (e_d0, e_d1), (e_p0, e_p1) = excl
    d_cuts = sorted({domain.d[0], e_d0, e_d1, domain.d[1]})
    p_cuts = sorted({domain.phi[0], e_p0, e_p1, domain.phi[1]})
    return [
        ((d0, d1), (p0, p1))
        for d0, d1 in pairwise(d_cuts)
        for p0, p1 in pairwise(p_cuts)
        if not (d0 >= e_d0 and d1 <= e_d1 and p0 >= e_p0 and p1 <= e_p1)
    ]


@dataclass(frozen=True)
class WorstPoint:
    """The largest conservative derivative found, and its exact re-evaluation.

    Attributes
    ----------
    value : float
        ``g`` at the point (surrogate + margin) [1/s].
    d, phi : float
        The point [m, rad].
    exact_vdot : float
        The worst-case derivative there with the exact engine's ``Omega_F`` [1/s].
    starts : int
        IPOPT starts used.
    """

    value: float
    d: float
    phi: float
    exact_vdot: float
    starts: int

    def as_dict(self) -> dict:
        return {
            "value": self.value,
            "d": self.d,
            "phi": self.phi,
            "exact_vdot": self.exact_vdot,
            "starts": self.starts,
        }


def max_vdot(
    controller: TrackingController,
    surrogate: Surrogate,
    candidate: Candidate,
    domain: Domain,
    *,
    starts: int = 8,
    seed: int = 0,
) -> WorstPoint:
    """Multi-start IPOPT maximum of ``g`` over the domain minus the excluded box.

    Parameters
    ----------
    controller : TrackingController
        For the exact re-evaluation at the maximiser.
    surrogate, candidate, domain
    starts : int
        Starts: half from the best points of a coarse sample, half random (seeded).
    seed : int

    Returns
    -------
    WorstPoint
    """
    import casadi as ca

    rng = np.random.default_rng(seed)
    x, g, _ = _casadi_g(surrogate, candidate)
    solver = ca.nlpsol("max_vdot", "ipopt", {"x": x, "f": -g}, IPOPT_OPTIONS)
    rects = _rectangles(domain, candidate)
    pts = []
    for (d0, d1), (p0, p1) in rects:
        D, P = np.meshgrid(np.linspace(d0, d1, 24), np.linspace(p0, p1, 24), indexing="ij")
        pts.append(np.stack([D.ravel(), P.ravel(), np.full(D.size, len(pts))], axis=1))
    sample = np.concatenate(pts)
    values = conservative_vdot(surrogate, candidate, sample[:, 0], sample[:, 1])
    best = sample[np.argsort(-values)[: max(1, starts // 2)]]
    rand_rect = rng.integers(0, len(rects), size=max(0, starts - len(best)))
    random = [(rng.uniform(*rects[r][0]), rng.uniform(*rects[r][1]), r) for r in rand_rect]
    top = (-math.inf, float(sample[0, 0]), float(sample[0, 1]))
    for d0, p0, r in [*map(tuple, best), *random]:
        (dl, dh), (pl, ph) = rects[int(r)]
        sol = solver(x0=[d0, p0], lbx=[dl, pl], ubx=[dh, ph])
        xd, xp = _inside(sol["x"], [dl, pl], [dh, ph])
        value = float(conservative_vdot(surrogate, candidate, xd, xp))
        if value > top[0]:
            top = (value, xd, xp)
    exact = float(exact_vdot(controller, candidate, top[1], top[2]))
    return WorstPoint(top[0], top[1], top[2], exact, len(best) + len(random))


@dataclass(frozen=True)
class Profile:
    """``f(c) = max g`` on the level curves ``{W = c}``.

    Attributes
    ----------
    levels : ndarray, shape (L,)
    worst : ndarray, shape (L,)
        ``f(c)`` [1/s] (``-inf`` where the curve has no point in the domain).
    at : ndarray, shape (L, 2)
        Maximisers ``(d, phi)``.
    """

    levels: Array
    worst: Array
    at: Array


def level_curve(candidate: Candidate, domain: Domain, level: float, n: int) -> tuple[Array, Array]:
    """Points of the corrected candidate's level curve ``{W = level}`` inside the domain."""
    d, phi, _ = level_curves(candidate, domain, np.array([float(level)]), n)
    return d, phi


def level_curves(
    candidate: Candidate, domain: Domain, levels: Array, n: int
) -> tuple[Array, Array, list[int]]:
    """The level curves ``{W = level}`` of the corrected candidate inside the domain, every
    level at once: the points in level order, and how many of each.

    Parameters
    ----------
    candidate : Candidate
        The corrected candidate.
    domain : Domain
    levels : ndarray, shape (m,)
        Levels of ``W``.
    n : int
        Points per curve before those outside the domain are dropped.

    Returns
    -------
    d, phi : ndarray
        The kept points [m], [rad], curve after curve.
    sizes : list of int
        The number of points of each curve, shape (m,).
    """
    t = np.linspace(-math.pi, math.pi, n, endpoint=False)
    d = candidate.params.d_s + np.sqrt(2.0 * levels / candidate.lam)[:, None] * np.cos(t)
    phi = np.sqrt(2.0 * levels)[:, None] * np.sin(t)
    keep = (
        (d >= domain.d[0]) & (d <= domain.d[1]) & (phi >= domain.phi[0]) & (phi <= domain.phi[1])
    )
    return d[keep], phi[keep], [int(k) for k in keep.sum(axis=1)]


def level_profile(
    surrogate: Surrogate,
    candidate: Candidate,
    domain: Domain,
    levels: Array,
    n_curve: int = 720,
) -> Profile:
    """``f(c)`` for each level by dense sampling of the level curve (corrected candidate)."""
    if candidate.name != "corrected":
        raise ValueError("level profiles are defined for the corrected candidate only")
    d, phi, sizes = level_curves(candidate, domain, np.asarray(levels, dtype=float), n_curve)
    g = conservative_vdot(surrogate, candidate, d, phi)
    worst = np.full(len(levels), -math.inf)
    at = np.full((len(levels), 2), np.nan)
    start = 0
    for i, size in enumerate(sizes):
        if size:
            j = start + int(np.argmax(g[start : start + size]))
            worst[i], at[i] = g[j], (d[j], phi[j])
        start += size
    return Profile(np.asarray(levels, dtype=float), worst, at)


def profile_levels(profile: Profile, floor: float, cap: float) -> Levels:
    """``(b*, c*)`` from a profile: each bad level covers itself and the grid step below it.

    A grid of levels cannot see between its points: a bad level ``c_i`` is taken
    to cover ``[c_{i-1}, c_i]`` and a good one only itself, so the gap found is
    bracketed by grid levels (refined by :func:`polish_levels`).
    """
    lv = profile.levels
    bad = profile.worst >= 0.0
    below = np.concatenate([[0.0], lv[:-1]])
    return level_gap(below[bad], lv[bad], floor, cap)


def _level_grid(floor: float, cap: float, n: int) -> Array:
    """Levels from just above ``floor`` to ``cap``, uniform in ``sqrt(c)`` (in distance)."""
    r = np.linspace(math.sqrt(max(floor, 0.0)), math.sqrt(cap), n + 1)[1:]
    levels = r**2
    levels[-1] = cap
    return levels


def polish_levels(
    surrogate: Surrogate,
    candidate: Candidate,
    domain: Domain,
    profile: Profile,
    levels: Levels,
    *,
    starts: int = 3,
    seed: int = 0,
) -> tuple[Levels, dict]:
    """Refine the profile's ``(b*, c*)`` with the two NLPs of the module docstring.

    The profile brackets each end of the gap between grid levels: a bad level
    ``c_i`` (``f(c_i) >= 0``) at the top of the inner run and the first bad level
    ``c_j`` above the gap.  ``b* = max W s.t. g >= 0, W <= c_mid`` (at least
    ``c_i``) and ``c* = min W s.t. g >= 0, W >= c_mid`` (at most ``c_j``, or the
    cap) are solved by IPOPT from the profile's bad points at the nearest
    levels (feasible starts) and seeded perturbations of them.

    Returns
    -------
    levels : Levels
        The polished ``(b*, c*)``; no gap if they cross.
    points : dict
        ``{"ultimate_bound": (d, phi), "roa_level": (d, phi)}``: the bad points that
        fix the two levels (None where the level is not fixed by a point).
    """
    import casadi as ca

    points: dict = {"ultimate_bound": None, "roa_level": None}
    if not levels.exists:
        return levels, points
    rng = np.random.default_rng(seed)
    x, g, w = _casadi_g(surrogate, candidate)
    c_mid = 0.5 * (levels.ultimate_bound + levels.roa_level)
    bad = (profile.worst >= 0.0) & np.isfinite(profile.at[:, 0])
    below = np.flatnonzero(bad & (profile.levels <= c_mid))
    above = np.flatnonzero(bad & (profile.levels >= c_mid))
    b_star, c_star = levels.ultimate_bound, levels.cap
    if below.size:
        points["ultimate_bound"] = tuple(profile.at[below[-1]])
    if above.size:
        c_star = float(profile.levels[above[0]])
        points["roa_level"] = tuple(profile.at[above[0]])
    nlp = {"x": x, "g": ca.vertcat(g, w)}
    bounds = {"lbx": [domain.d[0], domain.phi[0]], "ubx": [domain.d[1], domain.phi[1]]}
    # The active constraint g = 0 is non-smooth (|phi|, sat): IPOPT creeps near the optimum,
    # so the iterate after POLISH_ITERATIONS is taken if it is a bad point.
    options = {**IPOPT_OPTIONS, "ipopt.max_iter": POLISH_ITERATIONS}
    for which, sense, idx, w_lo, w_hi in (
        ("ultimate_bound", -1.0, below[::-1][:starts], 0.0, c_mid),
        ("roa_level", 1.0, above[:starts], c_mid, levels.cap),
    ):
        if not idx.size:
            continue
        solver = ca.nlpsol(which, "ipopt", {**nlp, "f": sense * w}, options)
        x0 = profile.at[idx]
        jitter = x0 + rng.normal(scale=[0.02, 0.02], size=x0.shape)
        for d_init, p_init in np.concatenate([x0, jitter]):
            sol = solver(x0=[d_init, p_init], lbg=[0.0, w_lo], ubg=[ca.inf, w_hi], **bounds)
            xd, xp = _inside(sol["x"], bounds["lbx"], bounds["ubx"])
            if conservative_vdot(surrogate, candidate, xd, xp) < -1e-9:
                continue  # IPOPT did not reach a bad point
            value = float(candidate.value(xd, xp))
            if which == "ultimate_bound" and b_star < value <= c_mid:
                b_star, points[which] = value, (xd, xp)
            if which == "roa_level" and c_mid <= value < c_star:
                c_star, points[which] = value, (xd, xp)
    if b_star >= c_star * (1.0 - 1e-9):
        return Levels(None, None, levels.floor, levels.cap), points
    return Levels(b_star, c_star, levels.floor, levels.cap), points


@dataclass(frozen=True)
class LambdaResult:
    """The profile-based levels for one lambda."""

    lam: float
    levels: Levels
    distance_band: float | None
    roa_area: float | None

    def as_dict(self) -> dict:
        return {
            "lambda": self.lam,
            "ultimate_bound": self.levels.ultimate_bound,
            "roa_level": self.levels.roa_level,
            "distance_band": self.distance_band,
            "roa_area": self.roa_area,
        }


def candidate_profile(
    surrogate: Surrogate, candidate: Candidate, domain: Domain, n_levels: int = 64
) -> tuple[Profile, Levels]:
    """The profile on levels from the exclusion floor to the cap, and its ``(b*, c*)``."""
    floor, cap = exclusion_floor(candidate, domain), level_cap(candidate, domain)
    profile = level_profile(surrogate, candidate, domain, _level_grid(floor, cap, n_levels))
    return profile, profile_levels(profile, floor, cap)


def lambda_levels(
    surrogate: Surrogate, candidate: Candidate, domain: Domain, n_levels: int = 64
) -> LambdaResult:
    """Profile-based ``(b*, c*)``, distance band and region area for ``candidate.lam``."""
    _, levels = candidate_profile(surrogate, candidate, domain, n_levels)
    if not levels.exists:
        return LambdaResult(candidate.lam, levels, None, None)
    dist = band(candidate, levels.ultimate_bound)["distance_error"]
    area = sublevel_area(candidate, levels.roa_level, domain, n=201)
    return LambdaResult(candidate.lam, levels, dist, area)


@dataclass(frozen=True)
class LambdaSearch:
    """Which lambda won.

    Attributes
    ----------
    results : list of LambdaResult
    best_bound : float or None
        The lambda with the smallest guaranteed distance band.
    best_region : float or None
        The lambda with the largest region (area of ``{W < c*}`` in the domain).
    """

    results: list[LambdaResult] = field(default_factory=list)
    best_bound: float | None = None
    best_region: float | None = None

    def as_dict(self) -> dict:
        return {
            "best_bound": self.best_bound,
            "best_region": self.best_region,
            "grid": [r.as_dict() for r in self.results],
        }


def search_lambda(
    surrogate: Surrogate,
    candidate: Candidate,
    domain: Domain,
    lambdas: tuple[float, ...] = DEFAULT_LAMBDAS,
) -> LambdaSearch:
    """Profile levels for every lambda; the winners for the bound and for the region."""
    results = [lambda_levels(surrogate, candidate.with_lam(lam), domain) for lam in lambdas]
    ok = [r for r in results if r.levels.exists]
    if not ok:
        return LambdaSearch(results)
    best_bound = min(ok, key=lambda r: r.distance_band).lam
    best_region = max(ok, key=lambda r: r.roa_area).lam
    return LambdaSearch(results, best_bound, best_region)
