"""``fuzzytrack region``: where the closed loop provably converges, and how close it tracks.

For the corrected candidate ``W = phi^2/2 + lambda/2 (d - d_s)^2`` (the actual
fuzzy controller, the actual velocity rule, the worst target motion with speed
``<= nu_T``) at the chosen tier (:mod:`fuzzytrack.analysis.regions.tiers`):

* the lambda search (which lambda gives the smallest guaranteed band, which the
  largest region), the ROA level ``c*``, the ultimate bound ``b*`` and the
  guaranteed bands on ``d`` and ``phi``;
* the counterexamples to the paper's Theorem 1 (its ``V_L`` does not decrease),
  each re-evaluated with the exact engine;
* the simulation check from inside and just outside the region;
* the ISS-style gain curves (``b*`` and the band against ``nu_T``, and against the
  amplitude of bounded relative measurement noise; sampled tier).

Writes to ``--out`` (default ``out/region``): ``region_<tier>.json`` (what
``--json`` prints), ``region_<tier>_signmap.png`` (the corrected derivative's
sign with the regions and simulated trajectories), ``region_<tier>_paper.png``
(the paper's derivative with its counterexamples), ``region_<tier>_lambda.png``,
``region_<tier>_levels.png`` (W along the simulated runs),
``region_gain_curve.png``, ``region_noise_curve.png`` and, for the certified tier,
``region_certified_boxes.png`` (the branch-and-bound boxes by status).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from fuzzytrack.analysis import speeds
from fuzzytrack.reports.cli.surface import add_source_arguments

TIER_CHOICES = (
    "sampled",
    "optimised",
    "certified",
)  #: kept equal to fuzzytrack.analysis.regions.tiers.TIERS
DISTURBANCE_CHOICES = (
    "box",
    "disc",
)  #: kept equal to fuzzytrack.analysis.regions.candidates.DISTURBANCES
#: Gain-curve speeds as fractions of nu_R.
GAIN_CURVE_FRACTIONS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.99)
#: What region does when nu_T >= nu_R (:mod:`fuzzytrack.analysis.speeds`).
FASTER_TARGET = (
    "analysing anyway: the region and the tracking band do not apply (none is claimed); the "
    "counterexamples to Theorem 1 and the gain curves below nu_R are computed"
)

#: Analysis settings: the default, and ``--quick`` (coarse, for a first look and tests).
#: grid: node spacing (d [m], phi [deg]); lambdas: (lo, hi, n) geometric; min_width and
#: paper_min_width: branch-and-bound boxes (d [m], phi [rad]) for the corrected candidate
#: and for the paper's claim; sim: simulation starts and horizon [s]; noise_fractions:
#: amplitudes of the noise gain curve (none with --quick).
SETTINGS = {
    "default": {
        "grid": (0.025, 1.0),
        "lambdas": (0.02, 20.0, 25),
        "min_width": (1.0 / 256.0, 1.0 / 256.0),
        "paper_min_width": (1.0 / 32.0, 1.0 / 32.0),
        "sim": {"n_starts": 8, "duration": 40.0},
        "gain_fractions": GAIN_CURVE_FRACTIONS,
        "noise_fractions": (0.0, 0.02, 0.05, 0.1, 0.2, 0.5),
    },
    "quick": {
        "grid": (0.1, 3.0),
        "lambdas": (0.05, 5.0, 9),
        "min_width": (1.0 / 64.0, 1.0 / 64.0),
        "paper_min_width": (1.0 / 8.0, 1.0 / 8.0),
        "sim": {"n_starts": 3, "duration": 15.0},
        "gain_fractions": (0.0, 0.25, 0.5, 0.75),
        "noise_fractions": (),
    },
}


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "region",
        help="certified regions: ROA and ultimate-bound estimates, counterexamples",
        description=(
            "Region of attraction, ultimate bound and guaranteed tracking band of the "
            "corrected Lyapunov candidate, and counterexamples to the paper's Theorem 1, at "
            "the chosen tier: sampled (grid), optimised (CasADi/IPOPT on a surrogate) or "
            "certified (interval branch and bound on the actual fuzzy controller)."
        ),
        epilog=speeds.HELP,
    )
    add_source_arguments(parser)
    parser.add_argument("--tier", choices=TIER_CHOICES, default="certified")
    parser.add_argument(
        "--disturbance",
        choices=DISTURBANCE_CHOICES,
        default="box",
        help="target-motion set: box |w_r|, |w_t| <= nu_T (the paper's bounds) or disc "
        "w_r^2 + w_t^2 <= nu_T^2 (exact for (7)); default box",
    )
    parser.add_argument(
        "--lambda",
        dest="lam",
        type=float,
        metavar="L",
        help="use this lambda instead of searching for the one with the smallest band",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the multi-start search (0)")
    parser.add_argument("--out", metavar="DIR", default="out/region", help="output folder")
    parser.add_argument("--json", action="store_true", help="print the results as one JSON")
    parser.add_argument(
        "--quick",
        action="store_true",
        help="coarse settings (grid, lambda search, boxes, simulation) for a first look",
    )
    parser.set_defaults(func=run)


def _say(message: str) -> None:
    print(f"fuzzytrack region: {message}", file=sys.stderr, flush=True)


def _config(args: argparse.Namespace):
    from fuzzytrack.controller.config import resolve_config

    if args.config and args.config.lower().endswith(".fis"):
        return resolve_config(None, args.config)
    return resolve_config(args.config, args.fis)


def wheel_saturation(controller) -> dict:
    """Whether the wheel-speed limit can ever be active (the analysis ignores it).

    ``|V| <= nu_R`` and ``|Omega_F| <= K_omega * max |output universe|``, so the
    faster wheel turns at most ``(nu_R + Omega_max l / 2) / r_w``.
    """
    import math

    p = controller.params
    out = controller.fis.outputs[0]
    top = max(abs(out.lo), abs(out.hi))
    omega_max = p.K_omega * (math.radians(top) if controller.angle_unit == "deg" else top)
    bound = (p.nu_R + omega_max * p.l / 2.0) / p.r_w
    return {
        "wheel_speed_bound": bound,
        "wheel_speed_max": p.wheel_speed_max,
        "never_saturates": bool(bound <= p.wheel_speed_max),
    }


def _check_lambda(args: argparse.Namespace) -> None:
    import math

    from fuzzytrack.controller.errors import ConfigError

    if args.lam is not None and not (math.isfinite(args.lam) and args.lam > 0):
        raise ConfigError(f"--lambda must be a positive number, got {args.lam}")


def _nodes(lo: float, hi: float, spacing: float) -> float:
    """Nodes of :func:`fuzzytrack.analysis.regions.surrogate.region_grid` over ``[lo, hi]`` (inf if
    too many)."""
    import math

    steps = (hi - lo) / spacing - 1e-9
    return max(2, math.ceil(steps)) + 1 if math.isfinite(steps) else math.inf


def check_sizes(config, quick: bool) -> None:
    """Refuse a configuration whose analysis would be over the limits of
    :mod:`fuzzytrack.analysis.limits`.

    The region grid's nodes along ``d`` follow the distance universe and ``d_s``
    (the grid's spacing up to ``2 d_s``, a coarser one beyond); the simulation
    check's robot-steps follow ``T``.  Checked before any work starts.

    Raises
    ------
    ConfigError
        Naming the configuration keys, the size and the limit.
    """
    import math

    from fuzzytrack.analysis.limits import check_grid_nodes, check_robot_steps
    from fuzzytrack.analysis.regions.levels import default_domain
    from fuzzytrack.analysis.regions.surrogate import COARSE_D_SPACING

    settings = SETTINGS["quick" if quick else "default"]
    params, domain = config.params, default_domain(config.controller)
    (d_lo, d_hi), spacing = domain.d, settings["grid"]
    split = min(max(2.0 * params.d_s, d_lo), d_hi)
    n_d = _nodes(d_lo, split, spacing[0]) + _nodes(split, d_hi, max(COARSE_D_SPACING, spacing[0]))
    n_phi = _nodes(*domain.phi, math.radians(spacing[1]))
    name = config.controller.fis.inputs[0].name
    check_grid_nodes(
        n_d,
        n_phi,
        f"the region grid over d in [{d_lo:g}, {d_hi:g}] m (fuzzy.inputs.{name}.range, "
        f"tracking.d_s = {params.d_s:g} m) and phi",
        f"a smaller distance universe (fuzzy.inputs.{name}.range) in the configuration",
    )
    sim = settings["sim"]
    check_robot_steps(
        sim["n_starts"] + max(2, sim["n_starts"] // 3),
        sim["duration"],
        params.T,
        "the simulation check from inside and outside the region",
        "a larger tracking.T in the configuration",
    )


def _lam_choice(args, search) -> tuple[float, str]:
    if args.lam is not None:
        return float(args.lam), "given (--lambda)"
    if search.best_bound is not None:
        return search.best_bound, "smallest guaranteed distance band of the lambda search"
    return 1.0, "no lambda of the search gave a region; lambda = 1 shown"


def region_document(args: argparse.Namespace, config, *, all_figures: bool = True) -> dict:
    """Run the analysis the arguments ask for on ``config``; figures and JSON to ``args.out``.

    Returns the JSON document (also what ``--json`` prints); :func:`run` and the
    stability report both call it.  With ``all_figures=False`` (the quick report)
    the lambda search and the noise gain curve are not plotted; their numbers stay
    in the document.
    """
    import json
    import math

    import numpy as np
    from fuzzytrack.analysis.regions import tiers as R
    from fuzzytrack.analysis.regions.candidates import Candidate
    from fuzzytrack.analysis.regions.enclosure import UnsupportedSystemError, check_enclosable
    from fuzzytrack.analysis.regions.levels import Levels, default_domain
    from fuzzytrack.analysis.regions.surrogate import build_surrogate, region_grid
    from fuzzytrack.analysis.surface.sampling import sample_surface
    from fuzzytrack.reports.output import write_text
    from fuzzytrack.reports.plots import region as plots

    started = time.perf_counter()
    timings: dict[str, float] = {}
    settings = SETTINGS["quick" if args.quick else "default"]

    def lap(name: str, since: float) -> float:
        now = time.perf_counter()
        timings[name] = now - since
        return now

    controller = config.controller
    params = config.params
    if args.tier == "certified":
        check_enclosable(controller.fis)
    domain = default_domain(controller)
    t = time.perf_counter()
    _say("deriving the Lyapunov derivatives (proofs) ...")
    base = Candidate("corrected", 1.0, params, args.disturbance)
    base.vdot(np.array([params.d_s]), 0.1, 0.0)
    t = lap("derivation", t)
    _say("sampling the fuzzy surface with the exact engine ...")
    spacing = (settings["grid"][0], math.radians(settings["grid"][1]))
    surface = sample_surface(controller, *region_grid(controller, domain, spacing))
    t = lap("surface", t)
    surrogate = None
    if args.tier != "sampled":
        _say("building the surrogate ...")
        surrogate = build_surrogate(controller, surface)
        t = lap("surrogate", t)
    _say("searching lambda ...")
    lambdas = tuple(float(x) for x in np.geomspace(*settings["lambdas"]))
    search = R.search(args.tier, base, domain, surface, surrogate, lambdas)
    lam, why = _lam_choice(args, search)
    cand = base.with_lam(lam)
    t = lap("lambda_search", t)
    if args.tier == "sampled":
        result = R.sampled_region(cand, domain, surface)
        cert = None
    else:
        _say(f"optimised levels at lambda = {lam:.4g} ...")
        result = R.optimised_region(controller, surrogate, cand, domain, seed=args.seed)
        cert = None
        if args.tier == "certified":
            t = lap("optimised", t)
            _say("interval branch and bound (corrected candidate) ...")
            optimised = result
            result, cert = R.certified_region(
                controller, cand, domain, hint=optimised.levels, min_width=settings["min_width"]
            )
            result.details["optimised_hint"] = {
                "ultimate_bound": optimised.levels.ultimate_bound,
                "roa_level": optimised.levels.roa_level,
            }
    t = lap(args.tier, t)
    _say("counterexamples to the paper's Theorem 1 ...")
    paper = R.paper_counterexamples(
        controller,
        params,
        domain,
        args.tier,
        surface=surface,
        surrogate=surrogate,
        disturbance=args.disturbance,
        certify_options={"min_width": settings["paper_min_width"]},
    )
    t = lap("paper_claim", t)
    _say("simulating from inside and just outside the region ...")
    sim = R.simulation_check(controller, result, seed=args.seed, **settings["sim"])
    t = lap("simulation", t)
    _say("gain curve against nu_T ...")
    targets = [f * params.nu_R for f in settings["gain_fractions"]]
    curve = R.gain_curve(base, domain, surface, np.array(targets), lambdas)
    t = lap("gain_curve", t)
    noise_curve = {"skipped": "not computed with --quick (run without it)"}
    if settings["noise_fractions"]:
        _say("gain curve against bounded measurement noise ...")
        try:
            check_enclosable(controller.fis)
            noise_curve = R.noise_gain_curve(
                controller, base, domain, np.array(settings["noise_fractions"])
            )
        except UnsupportedSystemError as exc:
            noise_curve = {"skipped": str(exc)}
    t = lap("noise_gain_curve", t)

    out = Path(args.out)
    label = R.TIER_LABELS[args.tier]
    tag = f"region_{args.tier}"
    files = []
    D, P = surface.mesh()
    vdot = cand.vdot(D, P, surface.omega)
    files.append(
        plots.plot_sign_map(
            surface.d,
            surface.phi,
            vdot,
            cand,
            domain,
            result.levels,
            f"Corrected W, lambda = {lam:.3g}, {args.disturbance} disturbance model: regions\n"
            f"[{label}]\ncolours: worst-case dW/dt on the exact-engine grid; trajectories: "
            "simulated, circle target at nu_T",
            out / f"{tag}_signmap.png",
            sim=sim,
        )
    )
    paper_cand = Candidate("paper", R.PAPER_LAMBDA, params, args.disturbance)
    files.append(
        plots.plot_sign_map(
            surface.d,
            surface.phi,
            paper_cand.vdot(D, P, surface.omega),
            paper_cand,
            domain,
            Levels(None, None, 0.0, 0.0),
            f"Paper's V_L = phi^2/2 + lambda d (lambda = {R.PAPER_LAMBDA:g}): counterexamples to "
            f"Theorem 1\n[{label}]\ncolours: worst-case dV_L/dt on the exact-engine grid",
            out / f"{tag}_paper.png",
            points=paper["counterexamples"],
        )
    )
    if all_figures:
        files.append(
            plots.plot_lambda_search(
                search.as_dict(), f"Lambda search\n[{label}]", out / f"{tag}_lambda.png"
            )
        )
    if sim.get("checked"):
        files.append(
            plots.plot_level_traces(
                sim,
                cand,
                result.levels,
                f"W along simulated runs (Euler loop (20), T = {params.T:g} s); region [{label}]",
                out / f"{tag}_levels.png",
            )
        )
    files.append(
        plots.plot_gain_curve(
            curve,
            "ISS-style gain: guaranteed band vs target speed (best lambda per speed)\n"
            f"[{R.TIER_LABELS['sampled']}]",
            out / "region_gain_curve.png",
            limit=(params.nu_R, f"nu_R = {params.nu_R:g} m/s"),
        )
    )
    if all_figures and "skipped" not in noise_curve:
        files.append(
            plots.plot_gain_curve(
                noise_curve,
                f"Guaranteed band vs bounded relative noise on d and phi (nu_T = {params.nu_T:g} "
                f"m/s)\n[{R.TIER_LABELS['sampled']}; rigorous in the noise at each node]",
                out / "region_noise_curve.png",
                x="fraction",
                x_label="noise amplitude (fraction of the true d and |phi|, uniform)",
            )
        )
    if cert is not None:
        files.append(
            plots.plot_certificate(
                cert,
                result.levels,
                f"Branch-and-bound boxes, corrected W, lambda = {lam:.3g}\n[{label}]",
                out / "region_certified_boxes.png",
                sim=sim,
            )
        )
    lap("plots", t)
    region = result.as_dict()
    document = {
        "tier": args.tier,
        "tier_label": label,
        "is_proof": result.is_proof,
        "config_source": config.source,
        "params": config.describe()["params"],
        speeds.FLAG: speeds.target_not_slower(params.nu_R, params.nu_T),
        "disturbance": args.disturbance,
        "settings": "quick" if args.quick else "default",
        "domain": domain.as_dict(),
        "lambda": lam,
        "lambda_choice": why,
        "roa_level": region["roa_level"],
        "ultimate_bound": region["ultimate_bound"],
        "distance_band": region["distance_band"],
        "roa_band": region["roa_band"],
        "statement": region["statement"],
        "counterexamples": paper["counterexamples"],
        "undecided_boxes": region["undecided_boxes"],
        "region": region,
        "paper_claim": paper,
        "lambda_search": search.as_dict(),
        "simulation": {k: v for k, v in sim.items() if k != "trajectories"},
        "gain_curve": curve,
        "noise_gain_curve": noise_curve,
        "wheel_saturation": wheel_saturation(controller),
        "timings": timings,
        "elapsed_seconds": time.perf_counter() - started,
        "files": [str(f) for f in files] + [str(out / f"{tag}.json")],
    }
    text = json.dumps(document, indent=2, default=_plain)
    write_text(out / f"{tag}.json", text + "\n")
    document["text"] = text
    return document


def run(args: argparse.Namespace) -> int:
    import math

    from fuzzytrack.analysis.regions import tiers as R
    from fuzzytrack.reports.output import claim_folder

    _check_lambda(args)
    config = _config(args)
    check_sizes(config, args.quick)
    claim_folder(args.out, "region")
    warning = speeds.speed_warning(config.params.nu_R, config.params.nu_T, FASTER_TARGET)
    if warning:
        _say(warning)
    document = region_document(args, config)
    if args.json:
        print(document["text"])
        return 0
    region, paper, sim = document["region"], document["paper_claim"], document["simulation"]
    print(region["statement"])
    if paper["counterexamples"]:
        worst = max(paper["counterexamples"], key=lambda c: c["vdot"])
        print(
            f"Paper's Theorem 1 fails [{R.TIER_LABELS[args.tier]}]: dV_L/dt = {worst['vdot']:.3g} "
            f">= 0 at d = {worst['d']:.3g} m, phi = {math.degrees(worst['phi']):.3g} deg "
            f"({paper['count']} counterexample points/boxes found)."
        )
    for v in sim.get("violations", []):
        print(f"SIMULATION VIOLATION: {v}")
    if sim.get("checked") and not sim["violations"]:
        print("Simulation check: every statement held along the simulated runs.")
    print(f"done in {document['elapsed_seconds']:.1f} s; wrote:")
    for f in document["files"]:
        print(f"  {f}")
    return 0


def _plain(value):
    import numpy as np

    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    return str(value)
