"""``fuzzytrack check-gains``: do the proof's hypotheses hold for this fuzzy controller, and where?

Samples Omega_F on a grid (``--grid ND NPHI``, default 201 x 361: 0.1 m by 1 deg
on the paper's ranges) and checks, with the functions of :mod:`analysis`:

* (19): ``k = Omega_F / phi > 0`` (``k > 0`` steers towards the target under
  the convention of docs/design.md; the paper's (19) writes ``-k phi``), ``k_min``, ``k_max``,
  the boxes where ``k <= --k-bound`` (:mod:`fuzzytrack.analysis.surface.sector`,
  :mod:`fuzzytrack.analysis.surface.gain`);
  the fitted smooth model of ``k`` and Remark 3's epsilon;
* Lemma 1: its conditions, the centroid denominator, continuity; ``|Omega_F|`` against
  the output range;
* the proof's gain bound ``k > k_min(d)`` and the corrected condition
  ``k > k_req(d, phi)`` (:mod:`fuzzytrack.analysis.surface.gain_bounds`), with the fraction of the
  domain
  where each holds and the boxes where it fails;
* worst-case V-dot maps for both candidates (:mod:`fuzzytrack.analysis.surface.lyapunov_maps`);
* the rest point's poles and the Euler loop (20) at period T
(:mod:`fuzzytrack.analysis.surface.local`).

Writes to ``--out`` (default ``out/check-gains``): ``gain_map.png``,
``required_gain.png``, ``vdot_paper.png``, ``vdot_corrected.png`` and
``check_gains.json`` (the document ``--json`` prints).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path
from typing import Any

from fuzzytrack.analysis import speeds
from fuzzytrack.controller.background import Background
from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.reports.cli.surface import add_source_arguments, check_grid_argument, prepare_out

DEFAULT_GRID = (201, 361)
DEFAULT_LAMBDA = 1.0
#: Boxes printed per set in the text verdict (the JSON has them all).
BOXES_SHOWN = 4

CONVENTION = (
    "k = Omega_F / phi [1/s]; k > 0 steers towards the target (stabilising) under "
    "the convention of docs/design.md (phi > 0: target on the left; Omega > 0: turn left). The "
    "paper's (19) writes Omega_F = -k phi with k > 0, which under (4) and (11) turns away "
    "from the target (see the proofs' verdict on (19))."
)
#: What check-gains does when nu_T >= nu_R (:mod:`fuzzytrack.analysis.speeds`).
FASTER_TARGET = (
    "checking k, Lemma 1, the V-dot maps and the rest point; the proof's gain bound, the "
    "corrected condition and its annulus do not apply"
)


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "check-gains",
        help="check the proof's hypotheses (k > 0, gain bounds, V-dot) on the control surface",
        description=(
            "Sample Omega_F(d, phi) with the exact engine and report whether and where the "
            "hypotheses of the paper's Theorem 1 hold: k = Omega_F/phi > 0, Lemma 1, the "
            "proof's gain bound k > k_min(d), the corrected condition k > k_req(d, phi), "
            "worst-case V-dot maps for the paper's and the corrected candidate, and the "
            "rest point's poles with the Euler loop (20). Sampled results are evidence, not "
            "proof. Without --config/--fis the paper's controller is checked."
        ),
        epilog=speeds.HELP,
    )
    add_source_arguments(parser)
    parser.add_argument(
        "--nu-r", type=float, metavar="V", help="robot's maximum speed nu_R [m/s] (config)"
    )
    parser.add_argument(
        "--nu-t", type=float, metavar="V", help="target speed bound nu_T [m/s] (config)"
    )
    parser.add_argument(
        "--lambda",
        dest="lam",
        type=float,
        default=DEFAULT_LAMBDA,
        metavar="L",
        help="weight lambda of both Lyapunov candidates, > 0: V = phi^2/2 + lambda d "
        "[1/m] and W = phi^2/2 + lambda/2 (d - d_s)^2 [1/m^2] (default %(default)g)",
    )
    parser.add_argument(
        "--grid",
        nargs=2,
        type=int,
        metavar=("ND", "NPHI"),
        default=list(DEFAULT_GRID),
        help="nodes along d (over the distance input's range) and phi (over [-180, 180] "
        f"deg); default {DEFAULT_GRID[0]} {DEFAULT_GRID[1]}; d = 0 is dropped where (16) is "
        "used",
    )
    parser.add_argument(
        "--k-bound",
        type=float,
        default=0.0,
        metavar="K",
        help="report the set where k <= K [1/s] as sector_violations (default 0: where "
        "(19) fails)",
    )
    parser.add_argument(
        "--out", metavar="DIR", default="out/check-gains", help="output folder (out/check-gains)"
    )
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.set_defaults(func=run)


def _progress(message: str, start: float) -> None:
    print(
        f"fuzzytrack check-gains: [{time.perf_counter() - start:5.1f} s] {message}",
        file=sys.stderr,
    )


def _configure(args: argparse.Namespace):
    """The configuration with ``--nu-r``/``--nu-t`` applied (checked in :func:`analyse`)."""
    from fuzzytrack.controller.config import resolve_config
    from fuzzytrack.controller.errors import ConfigError

    config = resolve_config(args.config, args.fis)
    nu_R = config.params.nu_R if args.nu_r is None else args.nu_r
    nu_T = config.params.nu_T if args.nu_t is None else args.nu_t
    checked = (
        ("--nu-r", nu_R),
        ("--nu-t", nu_T),
        ("--lambda", args.lam),
        ("--k-bound", args.k_bound),
    )
    for flag, value in checked:
        if not math.isfinite(value):
            raise ConfigError(f"{flag} = {value} must be finite")
    if not nu_R > 0:
        raise ConfigError(f"--nu-r = {nu_R} must be positive")
    return config.with_params(nu_R=nu_R, nu_T=nu_T)


def _fit(surface, k) -> dict[str, Any]:
    from fuzzytrack.analysis.surface.gain import fit_gain, fit_residuals
    from fuzzytrack.controller.errors import InputError

    try:
        fit = fit_gain(surface, k)
        res = fit_residuals(fit, surface, k)
    except InputError as exc:
        return {"model": None, "epsilon": None, "note": str(exc)}
    return {
        "model": fit.model,
        "epsilon": res.epsilon,
        "epsilon_rms": res.epsilon_rms,
        "epsilon_at": list(res.at),
        "k_residual_max": res.k_max,
        "k_residual_rms": res.k_rms,
        "n_holdout": res.n_points,
        "note": "epsilon = max |Omega_F - k_fit phi| [rad/s] over the held-out nodes "
        "(Remark 3: distance of the fuzzy law from the smooth reference law k_fit phi)",
    }


def _local(controller) -> dict[str, Any]:
    from fuzzytrack.analysis.surface.local import linearise, local_document, sampled_analysis
    from fuzzytrack.controller.errors import InputError

    try:
        lin = linearise(controller)
    except InputError as exc:
        return {"verdict": "no rest point", "notes": [str(exc)]}
    return local_document(lin, sampled_analysis(controller, lin))


def surface_stage(config, grid: tuple[int, int], k_bound: float, gain_map: Path) -> dict:
    """Everything that needs only the engine, and the k map (runs in the worker process)."""
    from fuzzytrack.analysis.surface import sector
    from fuzzytrack.analysis.surface.gain import gain_grid, zero_slope
    from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface

    ctl = config.controller
    surface = sample_surface(ctl, *default_grid(ctl, *grid))
    slope = zero_slope(ctl, surface.d)
    k = gain_grid(surface, slope)
    sc = sector.sector_check(surface, k, slope, k_bound)
    plot_gain_map(config, surface, k, sc.flagged, k_bound, gain_map)
    return {
        "surface": surface,
        "slope": slope,
        "k": k,
        "sector": sc,
        "continuity": sector.continuity(ctl, surface),
        "structure": sector.lemma1_structure(config.fis),
        "denominator": sector.centroid_denominator(surface),
        "output_range": sector.output_range(surface, ctl),
        "fit": _fit(surface, k),
    }


def proofs_stage(config, grid: tuple[int, int], lam: float) -> dict:
    """The required gains of :mod:`fuzzytrack.analysis.surface.gain_bounds` on the grid's ``d > 0``
    part.

    They need only the grid, so they run while the worker samples the surface; this
    is also where the sympy expressions behind :mod:`fuzzytrack.proofs.callables` are built.
    """
    from fuzzytrack.analysis.surface import gain_bounds as gb
    from fuzzytrack.analysis.surface.sampling import default_grid, positive_d

    p = config.params
    d, phi = default_grid(config.controller, *grid)
    dpos, _ = positive_d(d)
    return {
        "paper": gb.paper_required(dpos, p.nu_R, p.nu_T, lam),
        "corrected": gb.corrected_required(dpos, phi, p.d_s, p.b, p.nu_R, p.nu_T, lam),
    }


def _document(
    config, lam: float, k_bound: float, surf: dict, conditions: dict, maps: dict, local: dict
) -> dict:
    """The JSON-ready document from the stages' results."""
    import numpy as np
    from fuzzytrack.analysis.surface import sector
    from fuzzytrack.analysis.surface.gain_bounds import paper_required

    p = config.params
    surface, slope, k, sc = surf["surface"], surf["slope"], surf["k"], surf["sector"]
    cont, structure, denominator = surf["continuity"], surf["structure"], surf["denominator"]
    paper, corrected = conditions["paper"], conditions["corrected"]
    keep = surface.d > 0
    return {
        "command": "check-gains",
        "config": config.source,
        "config_hash": config.hash(),
        speeds.FLAG: speeds.target_not_slower(p.nu_R, p.nu_T),
        "convention": CONVENTION,
        "units": {"d": "m", "phi": "rad", "k": "1/s", "omega": "rad/s"},
        "params": {
            "nu_R": p.nu_R, "nu_T": p.nu_T, "lambda": lam, "d_s": p.d_s, "b": p.b,
            "K_omega": p.K_omega, "T": p.T,
        },
        "grid": {
            "nd": int(surface.d.size),
            "nphi": int(surface.phi.size),
            "d": [float(surface.d[0]), float(surface.d[-1])],
            "phi": [float(surface.phi[0]), float(surface.phi[-1])],
            "excluded": (
                f"{int((~keep).sum())} node row(s) at d = 0 excluded from the gain bounds "
                "and V-dot maps: (16) is singular there" if (~keep).any() else "none"
            ),
        },
        "k_min": sc.k_min,
        "k_min_at": list(sc.k_min_at),
        "k_max": sc.k_max,
        "k_max_at": list(sc.k_max_at),
        "k_positive_everywhere": bool((k > 0).all() and (slope.k0 > 0).all()),
        "k_bound": k_bound,
        "sector_violations": sc.violations,
        "sector_violation_fraction": sc.fraction,
        "k_zero_limit": {
            "k0_min": float(np.nanmin(slope.k0)),
            "k0_max": float(np.nanmax(slope.k0)),
            "k0_nonpositive_for_d_in": sector.line_boxes(~(slope.k0 > 0), surface.d),
            "asymmetric_at_d": surface.d[slope.asymmetric].tolist(),
            "omega0_nonzero_at_d": surface.d[np.isneginf(slope.k0)].tolist(),
            "max_slope_error": float(np.nanmax(slope.error)),
        },
        "fit": surf["fit"],
        "lemma1": {
            "conditions": structure,
            "centroid_denominator": denominator,
            "continuity": {
                "holds": cont.holds,
                "lipschitz_d": cont.lipschitz_d,
                "lipschitz_phi": cont.lipschitz_phi,
                "max_jump_d": cont.max_jump_d,
                "max_jump_phi": cont.max_jump_phi,
                "residual_jump": cont.residual_jump,
                "discontinuities": cont.discontinuities,
                "pairs_tested": cont.pairs_tested,
                "bisections": cont.bisections,
                "wrap_jump": cont.wrap_jump,
            },
            "holds": bool(
                all(c["holds"] for c in structure.values()) and denominator["holds"] and cont.holds
            ),
        },
        "output_range": surf["output_range"],
        "paper_condition": paper.as_dict() | {
            "k_min_required_at_d_s": float(
                paper_required(np.array([p.d_s]), p.nu_R, p.nu_T, lam)[0]
            ),
        },
        "corrected_condition": corrected.as_dict() | {"annulus": conditions["annulus"]},
        "lyapunov": {key: m.as_dict() for key, m in maps.items()},
        "local": local,
    }  # fmt: skip


def analyse(
    config, lam: float, grid: tuple[int, int], k_bound: float, out: Path, start: float
) -> tuple[dict, dict[str, str]]:
    """Run every check and write the figures; returns the document and the figure paths.

    Concurrency (two cores): the engine stage (:func:`surface_stage`) runs in a forked
    child while this process imports sympy and builds the proofs' callables
    (:func:`proofs_stage`); later a child draws the two V-dot maps while this process
    linearises and draws the gain curves.  The speeds and lambda are checked as soon as
    the engine stage has started; on any error it is stopped.
    """
    files = {name: out / f"{name}.png" for name in FIGURES}
    engine = Background(surface_stage, config, grid, k_bound, files["gain_map"])
    plots = None
    try:
        from fuzzytrack.analysis.surface import gain_bounds as gb
        from fuzzytrack.analysis.surface import lyapunov_maps as lm

        p = config.params
        gb.check_speeds(p.nu_R, p.nu_T, lam)
        _progress(
            f"sampling Omega_F on {grid[0]} x {grid[1]} nodes; building the proofs' callables",
            start,
        )
        required = proofs_stage(config, grid, lam)
        surf = engine.result()
        _progress("gain bounds and V-dot maps", start)
        surface, k = surf["surface"], surf["k"]
        keep = surface.d > 0
        dpos, kpos, phi = surface.d[keep], k[keep], surface.phi
        paper = gb.paper_condition(kpos, dpos, phi, p.nu_R, p.nu_T, lam, required["paper"])
        corrected = gb.corrected_condition(
            kpos, dpos, phi, p.d_s, p.b, p.nu_R, p.nu_T, lam, required=required["corrected"]
        )
        conditions = {
            "paper": paper,
            "corrected": corrected,
            "annulus": gb.sampled_annulus(corrected, p.d_s, p.b, p.nu_R, p.nu_T, lam),
        }
        maps = {
            "paper": lm.paper_vdot_map(surface, config.controller, lam),
            "corrected": lm.corrected_vdot_map(surface, config.controller, lam),
        }
        _progress("plotting; rest point and the Euler loop (python-control)", start)
        plots = Background(plot_vdot_maps, config.fis.name, p.d_s, maps, files)
        local = _local(config.controller)
        plot_required(config, surface, k, paper, corrected, lam, files["required_gain"])
        plots.result()
    except BaseException:
        engine.cancel()
        if plots is not None:
            plots.cancel()
        raise
    document = _document(config, lam, k_bound, surf, conditions, maps, local)
    return document, {key: str(path) for key, path in files.items()}


FIGURES = ("gain_map", "required_gain", "vdot_paper", "vdot_corrected")


def plot_gain_map(config, surface, k, flagged, k_bound: float, path: Path) -> None:
    """k(d, phi) with the set ``k <= k_bound`` outlined."""
    from fuzzytrack.reports.plots.figures import plain_text
    from fuzzytrack.reports.plots.surface import plot_gain_map as draw

    draw(
        surface.d, surface.phi, k, flagged, k_bound, path,
        rf"$k(d, \varphi) = \Omega_F/\varphi$ of '{plain_text(config.fis.name)}', "
        rf"$k \leq$ {k_bound:g} outlined",
        config.params.d_s,
    )  # fmt: skip


def plot_required(config, surface, k, paper, corrected, lam: float, path: Path) -> None:
    """The required-gain curves against the controller's k_min(d) and k_max(d).

    When the conditions do not apply (``nu_T >= nu_R``) only the controller's gains
    are drawn, and the title says why.
    """
    import numpy as np
    from fuzzytrack.analysis.surface.gain_bounds import achieved_gain
    from fuzzytrack.proofs import callables as pc
    from fuzzytrack.reports.plots.figures import plain_text
    from fuzzytrack.reports.plots.surface import plot_required_gain

    p = config.params
    k_pos = k[surface.d > 0]
    lateral = (np.abs(surface.phi) > 0) & (np.abs(surface.phi) < math.pi / 2)
    with np.errstate(invalid="ignore"):
        corrected_max = np.max(np.where(lateral[None, :], corrected.required, -np.inf), axis=1)
    band = pc.corrected_distance_band(nu_R=p.nu_R, nu_T=p.nu_T, b=p.b)
    applies = paper.reason is None and corrected.reason is None
    required = {
        r"paper: required $k_{min}(d)$ (proof of Theorem 1)": paper.required[:, 0],
        r"corrected: $\max_{0 < |\varphi| < 90°} k_{req}(d, \varphi)$ on the grid":
            corrected_max,
    } if applies else {}  # fmt: skip
    title = (
        f"Required gains against the gains of '{plain_text(config.fis.name)}' "
        f"($\\nu_R$ = {p.nu_R:g} m/s, $\\nu_T$ = {p.nu_T:g} m/s, $\\lambda$ = {lam:g})"
    )
    if not applies:
        title += "\nno required gain: $\\nu_T \\geq \\nu_R$, the gain conditions do not apply"
    plot_required_gain(
        paper.d,
        {
            r"controller: $\min_{|\varphi| < 90°} k(d, \varphi)$": achieved_gain(
                k_pos, surface.phi),
            r"controller: $\max_{|\varphi| < 90°} k(d, \varphi)$": -achieved_gain(
                -k_pos, surface.phi),
        },
        required,
        path,
        title,
        p.d_s,
        band=(p.d_s - band, p.d_s + band) if applies else None,
        band_label=r"$|d - d_s| \leq b \nu_T / \nu_R$: near $\varphi = 0$ no gain makes "
        r"$\dot W < 0$",
    )  # fmt: skip


def plot_vdot_maps(name: str, d_s: float, maps: dict, files: dict[str, Path]) -> None:
    """The sign maps of both candidates' worst-case derivatives."""
    from fuzzytrack.reports.plots.figures import plain_text
    from fuzzytrack.reports.plots.surface import plot_vdot_sign

    labels = {
        "paper": ("V", r"the paper's $V = \varphi^2/2 + \lambda d$"),
        "corrected": ("W", r"the corrected $W = \varphi^2/2 + \lambda (d - d_s)^2/2$"),
    }
    for key, vmap in maps.items():
        symbol, label = labels[key]
        plot_vdot_sign(
            vmap.d, vmap.phi, vmap.vdot, vmap.margin, files[f"vdot_{key}"],
            f"Worst-case $\\dot {symbol}$ of {label} for '{plain_text(name)}'\n(target velocity "
            f"at its bounds, worst sign; {vmap.disturbance} model)", d_s, symbol,
        )  # fmt: skip


def _zs(values: list[list[float]]) -> str:
    """Complex numbers given as ``[re, im]`` pairs, compactly."""
    return ", ".join(f"{re:.4g}{im:+.4g}j" if im else f"{re:.4g}" for re, im in values)


def _deg(x: float) -> str:
    return f"{math.degrees(x):.4g} deg"


def _box_lines(bxs: list[dict], indent: str = "    ") -> list[str]:
    """The largest boxes first (by area), at most ``BOXES_SHOWN``."""
    from fuzzytrack.analysis.surface.sector import largest_boxes

    lines = [
        f"{indent}d in [{b['d'][0]:.4g}, {b['d'][1]:.4g}] m, phi in "
        f"[{math.degrees(b['phi'][0]):.4g}, {math.degrees(b['phi'][1]):.4g}] deg"
        for b in largest_boxes(bxs, BOXES_SHOWN)
    ]
    if len(bxs) > BOXES_SHOWN:
        lines.append(f"{indent}... and {len(bxs) - BOXES_SHOWN} more boxes (see the JSON)")
    return lines


def verdict_text(doc: dict) -> str:
    """The human-readable verdict (one paragraph per check)."""
    p, g = doc["params"], doc["grid"]
    yes = {True: "yes", False: "NO"}
    lines = [
        f"check-gains: '{doc['config']}', nu_R = {p['nu_R']:g} m/s, nu_T = {p['nu_T']:g} m/s, "
        f"lambda = {p['lambda']:g}; grid {g['nd']} x {g['nphi']} (excluded: {g['excluded']}).",
        f"Convention: {doc['convention']}",
        "",
        f"(19) k > 0 everywhere: {yes[doc['k_positive_everywhere']]}. k_min = "
        f"{float(doc['k_min']):.4g} 1/s at (d, phi) = ({doc['k_min_at'][0]:.4g} m, "
        f"{_deg(doc['k_min_at'][1])}); k_max = {float(doc['k_max']):.4g} 1/s at "
        f"({doc['k_max_at'][0]:.4g} m, {_deg(doc['k_max_at'][1])}).",
        f"  k <= {doc['k_bound']:g} (or undefined: no rule fires) on "
        f"{100 * doc['sector_violation_fraction']:.1f}% of the domain, "
        f"{len(doc['sector_violations'])} box(es):",
        *_box_lines(doc["sector_violations"]),
    ]
    zero = doc["k_zero_limit"]
    lines.append(
        f"  phi -> 0 (the slope dOmega_F/dphi, not a division): k(d, 0) in "
        f"[{float(zero['k0_min']):.4g}, {float(zero['k0_max']):.4g}] 1/s; k(d, 0) <= 0 for "
        + (
            ", ".join(
                f"d in [{b['d'][0]:.4g}, {b['d'][1]:.4g}] m"
                for b in zero["k0_nonpositive_for_d_in"]
            )
            or "no d"
        )
        + f"; one-sided slopes differ at {len(zero['asymmetric_at_d'])} distances"
        + (
            f"; Omega_F(d, 0) != 0 at {len(zero['omega0_nonzero_at_d'])} distances (k has a "
            "pole there)"
            if zero["omega0_nonzero_at_d"]
            else ""
        )
        + "."
    )
    fit = doc["fit"]
    if fit["epsilon"] is not None:
        lines.append(
            f"Remark 3: epsilon = {fit['epsilon']:.4g} rad/s (RMS {fit['epsilon_rms']:.3g}) on "
            f"{fit['n_holdout']} held-out nodes; model: {fit['model']}."
        )
    else:
        lines.append(f"Remark 3: no smooth model of k: {fit['note']}")
    lem = doc["lemma1"]
    failed = [f"{n} ({c['detail']})" for n, c in lem["conditions"].items() if not c["holds"]]
    cont = lem["continuity"]
    lines += [
        f"Lemma 1: {'holds on the grid' if lem['holds'] else 'FAILS'}; conditions 1-5 "
        + ("hold" if not failed else "fail: " + "; ".join(failed))
        + f"; no rule fires at {lem['centroid_denominator']['n_not_fired']} nodes (min "
        f"centroid denominator {lem['centroid_denominator']['min_area']:.4g}); "
        + ("no jump found" if cont["holds"] else f"{len(cont['discontinuities'])} jump(s) found")
        + f" ({cont['pairs_tested']} steepest neighbour pairs bisected {cont['bisections']} "
        f"times). On the circle, Omega_F jumps by {cont['wrap_jump']:.4g} rad/s at phi = "
        "+-180 deg (target straight behind), a point Lemma 1 (inputs in R^n) does not see.",
        f"Output: max |Omega_F| = {doc['output_range']['max_abs_omega']:.4g} rad/s, "
        f"{100 * doc['output_range']['ratio']:.0f}% of K_omega x the output range "
        f"({doc['output_range']['range_limit']:.4g} rad/s).",
        "",
    ]
    for key, title in (("paper_condition", "Paper's gain bound"),
                       ("corrected_condition", "Corrected condition")):  # fmt: skip
        c = doc[key]
        if not c["applies"]:
            lines += [f"{title}: {c['statement']}.", f"  {c['reason']}."]
            continue
        lines += [
            f"{title}: {c['statement']}.",
            f"  holds on {100 * c['fraction']:.1f}% of the domain "
            f"({100 * c['fraction_in_scope']:.1f}% of its scope); fails in "
            f"{len(c['failing_boxes'])} box(es):",
            *_box_lines(c["failing_boxes"]),
        ]
    ann = doc["corrected_condition"]["annulus"]
    if ann["reason"]:
        lines.append(f"  corrected statement on the grid: {ann['reason']}.")
    else:
        lines.append(
            f"  corrected statement on the grid (needs c_min = {ann['c_min']:.4g} < c_in <= W <= "
            f"c_out <= c_max = {ann['c_max']:.4g}): the largest W at a failing node below c_max "
            f"is {ann['c_in']:.4g}, "
            + (
                f"so the grid supports the annulus [{ann['c_in']:.4g}, {ann['c_out']:.4g}]: "
                f"solutions from W <= {ann['c_out']:.4g} would end in W <= {ann['c_in']:.4g} "
                f"(|phi| <= {_deg(ann['phi_bound'])}, |d - d_s| <= {ann['d_bound']:.4g} m)."
                if ann["found"]
                else "so no annulus is free of failing nodes: the corrected statement is not "
                "supported for this lambda."
            )
        )
    lines.append("")
    for key in ("paper", "corrected"):
        lines.append(doc["lyapunov"][key]["statement"])
    loc = doc["local"]
    lines.append("")
    if "poles" in loc:
        t_max = loc["largest_stable_T"]
        left = "" if loc["differentiable"] else f" (phi, d decreasing: {_zs(loc['poles_left'])})"
        lines += [
            f"Local: rest point (d, phi) = ({loc['equilibrium']['d']:g} m, "
            f"{_deg(loc['equilibrium']['phi'])}), poles {_zs(loc['poles'])} 1/s{left}, damping "
            f"{', '.join(f'{z:.3g}' for z in loc['damping'])}: {loc['verdict']}.",
            f"Euler loop (20) at T = {loc['T']:g} s: eigenvalues "
            f"{_zs(loc['discrete_eigenvalues'])}; "
            + (f"stable for T < {t_max:.4g} s." if t_max else "no stable T."),
            *[f"  note: {n}" for n in loc["notes"]],
        ]
    else:
        lines.append(f"Local: {loc['verdict']}: {'; '.join(loc['notes'])}")
    lines += ["", "wrote " + ", ".join(doc["files"].values())]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    import json

    from fuzzytrack.reports.output import write_text

    start = time.perf_counter()
    config = _configure(args)
    warning = speeds.speed_warning(config.params.nu_R, config.params.nu_T, FASTER_TARGET)
    if warning:
        print(f"fuzzytrack check-gains: {warning}", file=sys.stderr)
    grid = check_grid_argument(args.grid)
    out = prepare_out(args.out, "check-gains")
    document, files = analyse(config, args.lam, grid, args.k_bound, out, start)
    files["json"] = str(out / "check_gains.json")
    document = to_jsonable(document | {"files": files})
    text = json.dumps(document, indent=2, allow_nan=False)
    write_text(files["json"], text + "\n")
    _progress("done", start)
    print(text if args.json else verdict_text(document))
    return 0
