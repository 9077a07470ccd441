"""A smooth model of the Mamdani law in the repair's continuous coordinates, and IPOPT on it.

The sampled score (:func:`fuzzytrack.analysis.repair.score.sampled_score`) is not smooth
in the breakpoints and gains: the exact engine's min/max, the lambda search and the
sampled level sets all have kinks and steps.  This module gives the continuous search a
stage that is: ``Omega_F`` on the score grid's nodes ``(d_i, phi_j)`` as a CasADi
function of the design coordinates (:func:`smooth_model`), a smooth proxy of the
objective and the constraints on it, and IPOPT from several starts
(:func:`ipopt_designs`).  The exact sampled score then judges what IPOPT returns
(:func:`fuzzytrack.analysis.repair.search.continuous_search`); the model never scores a
design.

**The smooth Mamdani model.**  With temperature ``tau`` (:data:`TEMPERATURE`,
dimensionless, in membership units) and ``s(z) = tau log(1 + exp(z / tau))``:

* a ramp ``r = (x - a) / (b - a)`` of a ``trimf``/``trapmf`` term, whose breakpoints
  ``a``, ``b`` move with the design, is clipped to ``[0, 1]`` smoothly,
  ``s(r) - s(r - 1)``; a term is the smooth min of its two ramps.  A vertical edge
  (``a = b``, which no design opens) stays a step; the steering output's terms that no
  design moves, and the held inputs, keep the engine's exact membership;
* AND (min), the implication (min) and the aggregation (max) are smooth min/max by
  log-sum-exp, ``max_n(a) = tau log(mean_i exp(a_i / tau))`` (the mean, not the sum,
  so that an aggregate of zeros stays zero), ``min_n(a) = -max_n(-a)``; a product
  AND or implication is the product; OR is the smooth max; NOT is ``1 - mu``;
* the centroid is the trapezoidal quadrature of the aggregate over
  :data:`OUTPUT_POINTS` fixed points of the output's universe;
* ``Omega = K_omega * dtheta`` (heading) or the output itself (turn rate), in SI.

Each of these is within about ``tau log n`` of its exact counterpart (``n`` the number
of arguments) and the quadrature within ``O(h^2)``; :func:`model_error` measures the
whole against the exact engine (:func:`fuzzytrack.analysis.surface.sampling.sample_surface`).
On the paper's controller, on the quick score grid (103 x 61 nodes with ``phi >= 0``),
``tau = 0.005`` and 61 quadrature points give a largest error of 0.05 rad/s (4 % of
the largest ``|Omega_F|``, 1.16 rad/s; RMS 0.022 rad/s), at ``phi`` near 135 deg where
three sets meet; on designs elsewhere in the bounds (random, or every coordinate at
the middle with another rule choice) up to 0.1 rad/s (5 % of their largest
``|Omega_F|``; RMS up to 0.04 rad/s).  The error is a bias of the smooth min and max
and falls in proportion to ``tau`` (a quarter at ``tau / 4``); a smaller ``tau`` makes
the model stiffer for IPOPT.

Supported: Mamdani systems whose distance, bearing and steering variables have
``trimf``/``trapmf`` terms, min or product AND and implication, max aggregation, the centroid, a
heading or turn-rate steering output and the velocity rule; :func:`smooth_unavailable`
says why another is not.

**The proxy.**  For the corrected Lyapunov function ``W = phi^2/2 + lambda/2 (d - d_s)^2``
at the start's lambda, the worst-case ``dW/dt`` at each node
(:func:`fuzzytrack.proofs.callables.corrected_vdot_worst`, ``A - phi Omega``,
disturbances at their bounds) must be negative between the ultimate bound and the edge
of the region.  The band and region objectives minimise the ``W``-weighted, cell-area
weighted mass of its positive part over the start's region ``{W <= c}``,
``sum a_ij W_ij s_sigma(Wdot_ij) / sum a_ij`` (:data:`WDOT_TEMPERATURE` ``sigma``),
divided by its value at the start: a positive ``dW/dt`` at a high level ``W`` widens
the bound more, and outside the region (far away, or behind the robot) ``dW/dt > 0``
cannot be helped and would swamp the rest.  The effort objective minimises the mean
square of ``Omega`` with that mass no larger than the start's.  Constraints, on the
nodes ``phi != 0`` (``phi > 0`` only on a mirrored grid, whose other half is the
image): ``Omega / phi >= k_lo`` and the wheel speed ``(|V| + |Omega| l / 2) / r_w``
within the limit, each aggregated over the nodes by a smooth least value (a lower
bound within ``rho log n``, :data:`CONSTRAINT_TEMPERATURE`), so that IPOPT's
Jacobian is a few gradients; the scaled coordinates stay in ``[0, 1]``.  IPOPT sees
every :data:`IPOPT_STRIDE`-th node of each axis (a ninth of the grid, about 700 nodes).

IPOPT runs with ``print_level 0``, the limited-memory Hessian, at most
:data:`MAX_ITER` iterations and a wall-clock limit the caller gives
(``max_wall_time``, checked between iterations), from the start design and
:data:`RANDOM_STARTS` seeded random points (uniform in the bounds).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, replace

import numpy as np
from fuzzytrack.analysis.repair.score import ScoreGrid
from fuzzytrack.analysis.repair.space import Design, RepairSpace, apply_design
from fuzzytrack.analysis.surface.sector import node_cells
from fuzzytrack.controller.config import Config
from fuzzytrack.controller.engine import Mamdani
from fuzzytrack.controller.errors import ConfigError
from fuzzytrack.controller.tracking import TrackingController
from fuzzytrack.controller.variable import Term
from fuzzytrack.proofs import callables as pc
from numpy.typing import NDArray

__all__ = [
    "CONSTRAINT_TEMPERATURE",
    "IPOPT_STRIDE",
    "MAX_ITER",
    "OUTPUT_POINTS",
    "RANDOM_STARTS",
    "TEMPERATURE",
    "WDOT_TEMPERATURE",
    "IpoptRun",
    "SmoothModel",
    "ipopt_designs",
    "model_error",
    "smooth_model",
    "smooth_unavailable",
]

Array = NDArray[np.float64]

#: Temperature ``tau`` of the smooth ramps, min and max (membership units).
TEMPERATURE = 0.005
#: Quadrature points of the centroid over the output's universe.
OUTPUT_POINTS = 61
#: Temperature ``sigma`` of the positive part of ``dW/dt`` [rad^2/s].
WDOT_TEMPERATURE = 0.01
#: IPOPT's iteration limit per start.
MAX_ITER = 200
#: Temperature ``rho`` of the smooth least value that aggregates each constraint over the
#: nodes (``k - k_lo`` [1/s], the wheel speed's room as a share of the limit).
CONSTRAINT_TEMPERATURE = 0.005
#: IPOPT sees every ``IPOPT_STRIDE``-th node of each axis of the score grid.
IPOPT_STRIDE = 3
#: Random starts besides the start design.
RANDOM_STARTS = 2
#: Shapes the model smooths (the repair's breakpoints are theirs).
_LINEAR = ("trimf", "trapmf")


@dataclass(frozen=True)
class SmoothModel:
    """``Omega`` on the score grid's nodes as a CasADi function of the design coordinates.

    Attributes
    ----------
    function : casadi.Function
        ``omega(x) -> Omega``: ``x`` the :attr:`Design.x` vector, shape (n,); ``Omega``
        [rad/s] at the nodes, shape (1, m).
    d, phi : ndarray, (m,)
        The nodes [m], [rad] (for a mirrored grid those with ``phi >= 0``).
    shape : (int, int)
        The nodes as a ``(nd, nphi)`` grid (``d`` major).
    choices : tuple of int
        The rule choices the model is built for.
    temperature : float
        ``tau`` (module docstring).
    """

    function: object
    d: Array
    phi: Array
    shape: tuple[int, int]
    choices: tuple[int, ...]
    temperature: float

    def omega(self, x: Array) -> Array:
        """``Omega`` at the nodes for the coordinates ``x`` [rad/s], shape ``shape``."""
        return np.asarray(self.function(np.asarray(x, dtype=float))).reshape(self.shape)


@dataclass(frozen=True)
class IpoptRun:
    """One IPOPT run of :func:`ipopt_designs`.

    Attributes
    ----------
    design : Design
        The design at IPOPT's last iterate (coordinates clipped to their bounds).
    status : str
        IPOPT's return status (``"Solve_Succeeded"``, ``"Maximum_Iterations_Exceeded"``,
        ...).
    objective : float
        The proxy's value there (1 at the start for the band and region objectives).
    iterations : int
        IPOPT's iterations.
    seconds : float
        Wall-clock time of the run [s].
    """

    design: Design
    status: str
    objective: float
    iterations: int
    seconds: float


def smooth_unavailable(config: Config) -> str | None:
    """Why :func:`smooth_model` cannot model ``config``'s controller, or None.

    Parameters
    ----------
    config : Config

    Returns
    -------
    str or None
        One sentence naming what is not supported (module docstring).
    """
    ctl = config.controller
    fis = ctl.fis
    if not isinstance(fis, Mamdani):
        return "the smooth model is of Mamdani systems only"
    if fis.and_method not in ("min", "prod") or fis.imp_method not in ("min", "prod"):
        return "the smooth model takes min or product AND and implication only"
    if fis.or_method != "max" or fis.agg_method != "max" or fis.defuzz_method != "centroid":
        return "the smooth model takes max OR and aggregation and the centroid only"
    if not ctl.uses_speed_rule or ctl.wiring.steer_kind not in ("heading", "turn_rate"):
        return (
            "the smooth model takes a heading or turn-rate steering output and the "
            "velocity rule only"
        )
    w = ctl.wiring
    variables = (
        fis.inputs[w.distance.index],
        fis.inputs[w.bearing.index],
        fis.outputs[w.steer.index],
    )
    if any(t.shape not in _LINEAR for v in variables for t in v.terms):
        return (
            "the smooth model takes trimf and trapmf terms of the distance, the bearing "
            "and the steering output only"
        )
    return None


# --- smooth primitives ------------------------------------------------------------------------


def _smax(args: list, tau: float):
    """``tau log(mean exp(a / tau))`` of CasADi scalars (exact for one argument)."""
    import casadi as ca

    if len(args) == 1:
        return args[0]
    return tau * (ca.logsumexp(ca.vertcat(*args) / tau) - math.log(len(args)))


def _smin(args: list, tau: float):
    """``-max_n(-a)`` (:func:`_smax`)."""
    return -_smax([-a for a in args], tau)


def _softplus(z, tau: float):
    """``tau log(1 + exp(z / tau))``, evaluated without overflow."""
    import casadi as ca

    return ca.fmax(z, 0.0) + tau * ca.log1p(ca.exp(-ca.fabs(z) / tau))


def _ramp(x, a, b, vertical: bool, rising: bool, tau: float):
    """A term's rising (0 at ``a`` to 1 at ``b``) or falling (1 at ``a`` to 0 at ``b``) ramp."""
    import casadi as ca

    if vertical:
        return ca.if_else(x >= a, 1.0, 0.0) if rising else ca.if_else(x <= b, 1.0, 0.0)
    r = (x - a) / (b - a)
    clipped = _softplus(r, tau) - _softplus(r - 1.0, tau)
    return clipped if rising else 1.0 - clipped


def _term(shape: str, params: list, original: tuple[float, ...], x, tau: float):
    """Smooth membership of a ``trimf``/``trapmf`` term with CasADi parameters at ``x``."""
    if shape == "trimf":
        a, b, c = params
        up = _ramp(x, a, b, original[0] == original[1], True, tau)
        down = _ramp(x, b, c, original[1] == original[2], False, tau)
    else:
        a, b, c, d = params
        up = _ramp(x, a, b, original[0] == original[1], True, tau)
        down = _ramp(x, c, d, original[2] == original[3], False, tau)
    return _smin([up, down], tau)


def _parameters(space: RepairSpace, x) -> dict[tuple[bool, int], dict[tuple[int, int], object]]:
    """Each moving term parameter's shift ``x_k - value_k`` (twins the opposite), symbolic;
    keyed by ``(output, variable index)``, then ``(term, parameter)``."""
    shifts: dict[tuple[bool, int], dict[tuple[int, int], object]] = {}
    for k, bp in enumerate(space.breakpoints):
        delta = x[k] - bp.value
        moves = shifts.setdefault((bp.output, bp.index), {})
        for use in bp.uses:
            moves[use] = delta
        for use in bp.twin_uses:
            moves[use] = -delta
    return shifts


def _membership(term: Term, t: int, moves: dict, at, tau: float):
    """Term ``t``'s membership at ``at``: the engine's at a number (a held input, an
    output point) for a term no design moves, else the smooth one, parameters moved."""
    moving = any((t, p) in moves for p in range(len(term.params)))
    if not moving and isinstance(at, float):
        return float(term.membership(np.array([at]))[0])
    params = [x + moves.get((t, p), 0.0) for p, x in enumerate(term.params)]
    return _term(term.shape, params, term.params, at, tau)


def _strengths(fis: Mamdani, inputs: list, shifts: dict, tau: float) -> list:
    """Every rule's firing strength (weight included) as a smooth expression."""
    out = []
    for rule in fis.rules:
        grades = []
        for v, code in enumerate(rule.antecedent):
            if code == 0:  # don't care: 1 under AND, 0 under OR, so left out of either
                continue
            var = fis.inputs[v]
            mu = _membership(var.terms[abs(code) - 1], abs(code) - 1,
                             shifts.get((False, v), {}), inputs[v], tau)  # fmt: skip
            grades.append(1.0 - mu if code < 0 else mu)
        if not grades:
            fired = 0.0 if rule.connective == "or" else 1.0
        elif rule.connective == "or":
            fired = _smax(grades, tau)
        elif fis.and_method == "min":
            fired = _smin(grades, tau)
        else:
            fired = math.prod(grades[1:], start=grades[0])
        out.append(rule.weight * fired)
    return out


def _output_curves(fis: Mamdani, o: int, shifts: dict, y: Array, tau: float, x):
    """The output's units ``(term, negated)`` and a ``casadi.Function`` of ``x`` giving
    their (possibly negated) memberships at ``y``, shape ``(len(y), units)``."""
    import casadi as ca

    var = fis.outputs[o]
    keys = sorted({(abs(r.consequent[o]) - 1, r.consequent[o] < 0)
                   for r in fis.rules if r.consequent[o] != 0})  # fmt: skip
    moves = shifts.get((True, o), {})
    columns = []
    for t, negated in keys:
        mu = ca.vertcat(*[ca.SX(_membership(var.terms[t], t, moves, float(v), tau)) for v in y])
        columns.append(1.0 - mu if negated else mu)
    return keys, ca.Function("output_terms", [x], [ca.horzcat(*columns)])


def _centroid(fis: Mamdani, o: int, keys: list, strengths: list, mu, y: Array, tau: float):
    """The smooth centroid of output ``o``: implication, aggregation and the trapezoidal
    quadrature over ``y`` of the units' memberships ``mu`` (``(len(y), units)``)."""
    import casadi as ca

    curves = []
    for j, (t, negated) in enumerate(keys):
        code = -(t + 1) if negated else t + 1
        alpha = _smax([a for a, r in zip(strengths, fis.rules, strict=True)
                       if r.consequent[o] == code], tau)  # fmt: skip
        if fis.imp_method == "min":
            curves.append([_smin([mu[i, j], alpha], tau) for i in range(y.size)])
        else:
            curves.append([mu[i, j] * alpha for i in range(y.size)])
    agg = ca.vertcat(*[_smax([c[i] for c in curves], tau) for i in range(y.size)])
    weights = np.full(y.size, y[1] - y[0])
    weights[[0, -1]] *= 0.5
    area = ca.dot(ca.DM(weights), agg)
    return ca.dot(ca.DM(weights * y), agg) / (area + 1e-12)


# --- the model ----------------------------------------------------------------------------------


def _nodes(grid: ScoreGrid, stride: int) -> tuple[Array, Array]:
    """The grid's nodes the model evaluates: every ``stride``-th of each axis (the ends
    kept), ``phi >= 0`` only on a mirrored grid."""
    phi = grid.phi[grid.phi >= 0.0] if grid.mirrored else grid.phi

    def every(a: Array) -> Array:
        return np.unique(np.concatenate([a[::stride], a[-1:]]))

    return every(grid.d), every(phi)


def smooth_model(
    config: Config,
    space: RepairSpace,
    grid: ScoreGrid,
    choices: tuple[int, ...],
    temperature: float = TEMPERATURE,
    points: int = OUTPUT_POINTS,
    stride: int = 1,
) -> SmoothModel:
    """The smooth Mamdani model of ``config``'s controller on ``grid`` (module docstring).

    Parameters
    ----------
    config : Config
        The original configuration (the space's).
    space : RepairSpace
    grid : ScoreGrid
    choices : tuple of int
        The rule choices (one option per :attr:`RepairSpace.rules` group), fixed.
    temperature : float
        ``tau`` > 0 (membership units).
    points : int
        Quadrature points of the centroid, >= 3.
    stride : int
        Every ``stride``-th node of each axis of the grid (the last kept), >= 1.

    Returns
    -------
    SmoothModel

    Raises
    ------
    ConfigError
        A controller :func:`smooth_unavailable` refuses, or a bad ``temperature``,
        ``points`` or ``stride``.
    """
    import casadi as ca

    reason = smooth_unavailable(config)
    if reason is not None:
        raise ConfigError(f"{config.source}: {reason}")
    if not (0.0 < temperature < math.inf):
        raise ConfigError(f"temperature = {temperature:g} must be positive and finite")
    if points < 3:
        raise ConfigError(f"points = {points} must be at least 3")
    if stride < 1:
        raise ConfigError(f"stride = {stride} must be at least 1")
    ctl = apply_design(config, space, Design(choices, space.original().x)).controller
    fis, w = ctl.fis, ctl.wiring
    tau = float(temperature)
    n = len(space.breakpoints) + len(space.gains)
    x = ca.SX.sym("x", n)
    node = ca.SX.sym("node", 2)  # d [m], phi [rad]
    shifts = _parameters(space, x)
    inputs: list = [float(v) for v in w.fis_inputs(np.zeros(1), np.zeros(1))[0]]
    for signal, value in ((w.distance, node[0]), (w.bearing, node[1])):
        var = fis.inputs[signal.index]  # clipped to the universe, as the engine does
        inputs[signal.index] = ca.fmin(ca.fmax(signal.from_si(1.0) * value, var.lo), var.hi)
    o = w.steer.index
    out = fis.outputs[o]
    y = np.linspace(out.lo, out.hi, points)
    keys, shapes = _output_curves(fis, o, shifts, y, tau, x)
    mu = ca.SX.sym("mu", points, len(keys))
    steer = w.steer.to_si(1.0) * _centroid(fis, o, keys, _strengths(fis, inputs, shifts, tau),
                                            mu, y, tau)  # fmt: skip
    gains = {g.name: x[len(space.breakpoints) + i] for i, g in enumerate(space.gains)}
    k_omega = gains.get("K_omega", ctl.params.K_omega)
    omega = k_omega * steer if w.steer_kind == "heading" else steer
    one = ca.Function("omega_node", [x, node, mu], [omega])
    d, phi = _nodes(grid, stride)
    D, P = np.meshgrid(d, phi, indexing="ij")
    xs = ca.MX.sym("x", n)
    nodes = ca.DM(np.vstack([D.ravel(), P.ravel()]))
    mapped = one.map(D.size)(xs, nodes, shapes(xs))
    function = ca.Function("omega", [xs], [mapped], ["x"], ["omega"])
    return SmoothModel(function, d, phi, (d.size, phi.size), tuple(choices), tau)


def model_error(model: SmoothModel, config: Config, space: RepairSpace, design: Design) -> float:
    """Largest ``|Omega_smooth - Omega_F|`` over the model's nodes for ``design`` [rad/s].

    Parameters
    ----------
    model : SmoothModel
        Built for ``design.choices``.
    config : Config
        The original configuration.
    space : RepairSpace
    design : Design

    Returns
    -------
    float
        Against the exact engine (:func:`fuzzytrack.analysis.surface.sampling.sample_surface`)
        on the same nodes; NaN nodes of the engine (nothing fires) left out.
    """
    from fuzzytrack.analysis.surface.sampling import sample_surface

    if design.choices != model.choices:
        raise ConfigError("the design's rule choices are not the model's")
    exact = sample_surface(apply_design(config, space, design).controller, model.d, model.phi)
    err = np.abs(model.omega(np.asarray(design.x)) - exact.omega)
    return float(np.nanmax(err))


# --- the proxy and IPOPT ------------------------------------------------------------------------


def _smooth_least(values, rho: float):
    """``-rho log(sum exp(-v / rho))``: a smooth lower bound of ``min v``, within
    ``rho log n`` of it."""
    import casadi as ca

    return -rho * ca.logsumexp(-values / rho)


def _proxy(
    model: SmoothModel,
    controller: TrackingController,
    space: RepairSpace,
    disturbance: str,
    objective: str,
    lam: float,
    level: float,
    x,
):
    """``(f, g, mass)`` of the NLP as CasADi MX of the coordinates ``x``: the objective,
    the aggregated constraints (each ``>= 0``) and the positive ``dW/dt`` mass."""
    import casadi as ca

    p = controller.params
    names = [g.name for g in space.gains]
    b = x[len(space.breakpoints) + names.index("b")] if "b" in names else p.b
    D, P = np.meshgrid(model.d, model.phi, indexing="ij")
    d, phi = D.ravel(), P.ravel()
    omega = model.function(x).T
    worst = pc.casadi_function(f"corrected_vdot_worst_{disturbance}", "MX").map(d.size)
    wdot = worst(d, phi, omega.T, lam, p.d_s, p.nu_R, p.nu_T, b).T
    lyap = 0.5 * phi**2 + 0.5 * lam * (d - p.d_s) ** 2
    d_lo, d_hi = node_cells(model.d)
    p_lo, p_hi = node_cells(model.phi)
    area = np.outer(d_hi - d_lo, p_hi - p_lo).ravel()
    area = area / area.sum()
    inside = np.where(lyap <= level, area * lyap, 0.0)
    mass = ca.dot(ca.DM(inside), _softplus(wdot, WDOT_TEMPERATURE))
    off = np.flatnonzero(phi != 0.0)
    gain = omega[off.tolist()] / ca.DM(phi[off]) - space.k_lo
    g = [_smooth_least(gain, CONSTRAINT_TEMPERATURE)]
    limit = space.max_wheel_speed
    if math.isfinite(limit):
        wp = controller.wheel_params
        V = p.nu_R * ca.fmin(ca.fmax((ca.DM(d) - p.d_s) / b, -1.0), 1.0)
        room = 1.0 - (ca.fabs(V) + ca.fabs(omega) * wp.l / 2.0) / (wp.r_w * limit)
        g.append(_smooth_least(room, CONSTRAINT_TEMPERATURE))
    f = ca.dot(ca.DM(area), omega**2) if objective == "effort" else mass
    return f, g, mass


def ipopt_designs(
    config: Config,
    space: RepairSpace,
    grid: ScoreGrid,
    objective: str,
    start: Design,
    lam: float,
    level: float,
    seconds: float,
    seed: int = 0,
    model: SmoothModel | None = None,
) -> list[IpoptRun]:
    """IPOPT on the smooth proxy from ``start`` and :data:`RANDOM_STARTS` random points.

    Parameters
    ----------
    config : Config
        The original configuration.
    space : RepairSpace
    grid : ScoreGrid
    objective : str
        One of :data:`fuzzytrack.analysis.repair.score.OBJECTIVES`.
    start : Design
        Its rule choices are kept; its coordinates are the first start.
    lam : float
        lambda of ``W`` [1/m^2] (the start's sampled one).
    level : float
        The proxy's mass counts the nodes with ``W <= level`` [rad^2] (the start's
        region and a margin; ``inf``: every node).
    seconds : float
        Wall-clock limit of all the runs together, the model's construction included
        [s]: each run gets what is left, and none starts once it is spent.
    seed : int
        Seed of the random starts (uniform in the scaled bounds).
    model : SmoothModel, optional
        Built for ``start.choices`` (default: :func:`smooth_model` with
        :data:`IPOPT_STRIDE`).

    Returns
    -------
    list of IpoptRun
        One per run, in the order of the starts; empty when nothing can move or no
        time is left.

    Raises
    ------
    ConfigError
        A controller :func:`smooth_unavailable` refuses, or a ``model`` built for other
        rule choices.
    RuntimeError
        CasADi or IPOPT failed (an evaluation error, a missing plugin).
    """
    import casadi as ca

    began = time.perf_counter()
    free = np.flatnonzero(space.free)
    if free.size == 0 or seconds <= 0.0:
        return []
    if model is None:
        model = smooth_model(config, space, grid, start.choices, stride=IPOPT_STRIDE)
    elif model.choices != start.choices:
        raise ConfigError("the start's rule choices are not the model's")
    lo, hi = space.lower[free], space.upper[free]
    x0 = np.asarray(start.x, dtype=float)
    u = ca.MX.sym("u", free.size)
    scale = np.zeros((x0.size, free.size))
    scale[free, np.arange(free.size)] = hi - lo
    fixed = x0.copy()
    fixed[free] = lo
    x = ca.DM(fixed) + ca.mtimes(ca.DM(scale), u)
    ctl = apply_design(config, space, start).controller
    f, g, mass = _proxy(model, ctl, space, grid.disturbance, objective, lam, level, x)
    u_start = (x0[free] - lo) / (hi - lo)
    reach = max(float(ca.Function("mass", [u], [mass])(u_start)), 1e-12)
    if objective == "effort":  # the effort may not buy a larger positive mass
        g.append(1.0 - mass / reach)
    else:
        f = f / reach  # 1 at the start: IPOPT's tolerances see a well-scaled objective
    nlp = {"x": u, "f": f, "g": ca.vertcat(*g)}
    rng = np.random.default_rng(seed)
    starts = [u_start] + [rng.uniform(0.0, 1.0, free.size) for _ in range(RANDOM_STARTS)]
    runs = []
    for u0 in starts:
        left = seconds - (time.perf_counter() - began)
        if left <= 0.0:
            break
        options = {
            "print_time": False,
            "ipopt.print_level": 0,
            "ipopt.sb": "yes",
            "ipopt.max_iter": MAX_ITER,
            "ipopt.max_wall_time": left,
            "ipopt.hessian_approximation": "limited-memory",
        }
        solver = ca.nlpsol("repair", "ipopt", nlp, options)
        t0 = time.perf_counter()
        sol = solver(x0=u0, lbx=0.0, ubx=1.0, lbg=0.0, ubg=np.inf)
        best = np.clip(np.asarray(sol["x"]).ravel(), 0.0, 1.0)
        xs = x0.copy()
        xs[free] = lo + best * (hi - lo)
        runs.append(
            IpoptRun(
                replace(start, x=tuple(float(v) for v in xs)),
                str(solver.stats()["return_status"]),
                float(sol["f"]),
                int(solver.stats()["iter_count"]),
                time.perf_counter() - t0,
            )
        )
    return runs
