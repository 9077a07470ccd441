"""``fuzzytrack check-gains``: do the proof's hypotheses hold for this fuzzy controller, and where?

Samples Omega_F on a grid (``--grid ND NPHI``, default 201 x 361: 0.1 m by 1 deg
on the paper's ranges) and checks, with
:func:`fuzzytrack.analysis.surface.pipeline.check_gains`:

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
``required_gain.png``, ``vdot_paper.png``, ``vdot_corrected.png``
(:func:`fuzzytrack.reports.plots.surface.plot_gain_check`) and ``check_gains.json``
(the document ``--json`` prints: :meth:`~fuzzytrack.analysis.surface.pipeline.GainCheck.to_dict`
and the files written).
"""

from __future__ import annotations

import argparse
import math
import sys
import time

from fuzzytrack.analysis import speeds
from fuzzytrack.analysis.surface.pipeline import DEFAULT_GRID, DEFAULT_K_BOUND, DEFAULT_LAMBDA
from fuzzytrack.reports.cli.source import add_source_arguments, config_from_args
from fuzzytrack.reports.cli.surface import check_grid_argument, prepare_out
from fuzzytrack.reports.text import num, num3, num4

#: Boxes printed per set in the text verdict (the JSON has them all).
BOXES_SHOWN = 4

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
        default=DEFAULT_K_BOUND,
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
    """The configuration with ``--nu-r``/``--nu-t`` applied (checked again by ``check_gains``)."""
    from fuzzytrack.controller.errors import ConfigError

    config = config_from_args(args)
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


def _zs(values: list[list[float]]) -> str:
    """Complex numbers given as ``[re, im]`` pairs, compactly."""
    return ", ".join(f"{num4(re)}{im:+.4g}j" if im else f"{num4(re)}" for re, im in values)


def _deg(x: float) -> str:
    return f"{x if isinstance(x, str) else num4(math.degrees(x))} deg"


def _domain(box: dict) -> str:
    """``d in [0, 20] m x phi in [-180, 180] deg``."""
    d, phi = box["d"], box["phi"]
    return f"d in [{num4(d[0])}, {num4(d[1])}] m x phi in [{_deg(phi[0])}, {_deg(phi[1])}]"


def _box_lines(bxs: list[dict], indent: str = "    ") -> list[str]:
    """The largest boxes first (by area), at most ``BOXES_SHOWN``."""
    from fuzzytrack.analysis.surface.sector import largest_boxes

    lines = [
        f"{indent}d in [{num4(b['d'][0])}, {num4(b['d'][1])}] m, phi in "
        f"[{num4(math.degrees(b['phi'][0]))}, {num4(math.degrees(b['phi'][1]))}] deg"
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
        f"check-gains: '{doc['config']}', nu_R = {num(p['nu_R'])} m/s, "
        f"nu_T = {num(p['nu_T'])} m/s, "
        f"lambda = {num(p['lambda'])}; grid {g['nd']} x {g['nphi']} (excluded: {g['excluded']}).",
        f"Convention: {doc['convention']}",
        "",
        f"(19) k > 0 everywhere: {yes[doc['k_positive_everywhere']]}. k_min = "
        f"{num4(float(doc['k_min']))} 1/s at (d, phi) = ({num4(doc['k_min_at'][0])} m, "
        f"{_deg(doc['k_min_at'][1])}); k_max = {num4(float(doc['k_max']))} 1/s at "
        f"({num4(doc['k_max_at'][0])} m, {_deg(doc['k_max_at'][1])}).",
        f"  k <= {num(doc['k_bound'])} (or undefined: no rule fires) on "
        f"{num3(100 * doc['sector_violation_fraction'])} % of the domain "
        f"{_domain(doc['dead_zone']['domain'])} ({doc['dead_zone']['method']}), "
        f"{len(doc['sector_violations'])} box(es):",
        *_box_lines(doc["sector_violations"]),
    ]
    zero = doc["k_zero_limit"]
    lines.append(
        f"  phi -> 0 (the slope dOmega_F/dphi, not a division): k(d, 0) in "
        f"[{num4(float(zero['k0_min']))}, {num4(float(zero['k0_max']))}] 1/s; k(d, 0) <= 0 for "
        + (
            ", ".join(
                f"d in [{num4(b['d'][0])}, {num4(b['d'][1])}] m"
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
    r3, fit = doc["remark3"], doc["fit"]
    if r3 is not None:
        lines.append(
            f"Remark 3: epsilon = max |Omega_F - k phi| = {num3(r3['epsilon'])} rad/s at the "
            f"best constant k = {num3(r3['k_best'])} 1/s (exact minimax over k on the grid; "
            "the paper states no k)."
        )
    else:
        lines.append("Remark 3: no node with an output at phi != 0: no epsilon.")
    if fit["fit_error"] is not None:
        lines.append(
            f"Spline fit error of a smooth model k_fit(d, phi): {num3(fit['fit_error'])} rad/s "
            f"(RMS {num3(fit['fit_error_rms'])}) on {fit['n_holdout']} held-out nodes; "
            f"model: {fit['model']}."
        )
    else:
        lines.append(f"No smooth model of k: {fit['note']}")
    lem = doc["lemma1"]
    failed = [f"{n} ({c['detail']})" for n, c in lem["conditions"].items() if not c["holds"]]
    cont = lem["continuity"]
    lines += [
        f"Lemma 1: {'holds on the grid' if lem['holds'] else 'FAILS'}; conditions 1-5 "
        + ("hold" if not failed else "fail: " + "; ".join(failed))
        + f"; no rule fires at {lem['centroid_denominator']['n_not_fired']} nodes (min "
        f"centroid denominator {num4(lem['centroid_denominator']['min_area'])}); "
        + ("no jump found" if cont["holds"] else f"{len(cont['discontinuities'])} jump(s) found")
        + f" ({cont['pairs_tested']} steepest neighbour pairs bisected {cont['bisections']} "
        f"times). On the circle, Omega_F jumps by {num4(cont['wrap_jump'])} rad/s at phi = "
        "+-180 deg (target straight behind), a point Lemma 1 (inputs in R^n) does not see.",
        f"Output: max |Omega_F| = {num4(doc['output_range']['max_abs_omega'])} rad/s, "
        f"{100 * doc['output_range']['ratio']:.0f}% of K_omega x the output range "
        f"({num4(doc['output_range']['range_limit'])} rad/s).",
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
            f"  corrected statement on the grid (needs c_min = {num4(ann['c_min'])} "
            "< c_in <= W <= "
            f"c_out <= c_max = {num4(ann['c_max'])}): the largest W at a failing node below c_max "
            f"is {num4(ann['c_in'])}, "
            + (
                f"so the grid supports the annulus [{num4(ann['c_in'])}, {num4(ann['c_out'])}]: "
                f"solutions from W <= {num4(ann['c_out'])} would end in W <= {num4(ann['c_in'])} "
                f"(|phi| <= {_deg(ann['phi_bound'])}, |d - d_s| <= {num4(ann['d_bound'])} m)."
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
            f"Local: rest point (d, phi) = ({num(loc['equilibrium']['d'])} m, "
            f"{_deg(loc['equilibrium']['phi'])}), poles {_zs(loc['poles'])} 1/s{left}, damping "
            f"{', '.join(f'{num3(z)}' for z in loc['damping'])}: {loc['verdict']}.",
            f"Euler loop (20) at T = {num(loc['T'])} s: eigenvalues "
            f"{_zs(loc['discrete_eigenvalues'])}; "
            + (f"stable for T < {num4(t_max)} s." if t_max else "no stable T."),
            *[f"  note: {n}" for n in loc["notes"]],
        ]
    else:
        lines.append(f"Local: {loc['verdict']}: {'; '.join(loc['notes'])}")
    lines += ["", "wrote " + ", ".join(doc["files"].values())]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:

    from fuzzytrack.analysis.surface.pipeline import check_gains
    from fuzzytrack.reports.jsondoc import framed, json_text
    from fuzzytrack.reports.output import write_text
    from fuzzytrack.reports.plots.figures import figure_files
    from fuzzytrack.reports.plots.surface import plot_gain_check

    start = time.perf_counter()
    config = _configure(args)
    warning = speeds.speed_warning(config.params.nu_R, config.params.nu_T, FASTER_TARGET)
    if warning:
        print(f"fuzzytrack check-gains: {warning}", file=sys.stderr)
    grid = check_grid_argument(args.grid)
    out = prepare_out(args.out, "check-gains")
    check = check_gains(
        config,
        grid=grid,
        k_bound=args.k_bound,
        lam=args.lam,
        progress=lambda message: _progress(message, start),
    )
    _progress("plotting", start)
    figures = figure_files(plot_gain_check(check, out).values())
    files = {key: str(path) for key, path in figures.items()}
    files["json"] = str(out / "check_gains.json")
    document = framed("check-gains", check.to_dict(), files)
    text = json_text(document)
    write_text(files["json"], text + "\n")
    _progress("done", start)
    print(text if args.json else verdict_text(document))
    return 0
