"""Report section: certified regions, the ultimate bound and the guaranteed band.

Runs the region analysis (:func:`fuzzytrack.analysis.regions.pipeline.find_region`) in a
worker process at the tier of its settings (:attr:`RegionSettings.report_tier`): the full
report at the **certified** tier (interval branch-and-bound, a proof), ``--quick`` at the
**optimised** tier (CasADi, local), or the **sampled** one for a controller the
optimised tier cannot take (a fuzzy speed output).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from fuzzytrack.analysis.regions.pipeline import find_region, usable_tier
from fuzzytrack.controller.config import Config
from fuzzytrack.reports.plots.region import write_region_files
from fuzzytrack.reports.stability.assembly.builder import ReportContext, collect, submit
from fuzzytrack.reports.stability.assembly.document import Figure, Paragraph, Section, Table
from fuzzytrack.reports.stability.assembly.settings import ReportSettings
from fuzzytrack.reports.text import num3, num4, progress_printer

__all__ = ["TIMING_KEYS", "build", "prepare", "region_analysis", "region_predictions"]


def region_analysis(config: Config, quick: bool, seed: int, figures: Path) -> dict[str, Any]:
    """The document of ``fuzzytrack region`` for the report's tier, figures in ``figures``.

    Parameters
    ----------
    config : Config
    quick : bool
        :meth:`RegionSettings.quick` (optimised tier, without the lambda-search and
        noise figures) or :meth:`RegionSettings.full` (certified tier).
    seed : int
    figures : Path
        The report's figure folder (the figures and ``region_<tier>.json`` go there).

    Returns
    -------
    dict
        The document without its timings, ``files`` as bare file names.
    """
    settings = ReportSettings.of(quick, seed).region
    tier = usable_tier(config.controller, settings.report_tier)
    analysis = find_region(config, settings, tier=tier, progress=progress_printer("region"))
    written = write_region_files(analysis, figures, all_figures=not quick)
    document = _without_timings(analysis.to_dict())
    document["files"] = [Path(f).name for f in written["files"].values()]
    return document


#: Keys that hold wall-clock times; the report keeps timings only in its ``run`` field.
TIMING_KEYS = ("timings", "elapsed_seconds", "seconds")


def _without_timings(value: Any) -> Any:
    """``value`` with every timing key removed, at any depth (report.json is reproducible)."""
    if isinstance(value, dict):
        return {k: _without_timings(v) for k, v in value.items() if k not in TIMING_KEYS}
    if isinstance(value, list):
        return [_without_timings(v) for v in value]
    return value


def prepare(ctx: ReportContext) -> None:
    """Start the region analysis in a worker process.

    What it shares with the other steps is built here first: the modules it
    imports, the proofs' numerical callables and both candidates' symbolic
    derivatives.  The region worker and the derivation and surface workers
    (forked after it) inherit them instead of each re-deriving them with sympy.

    Parameters
    ----------
    ctx : ReportContext
        The report being built: its configuration, ``quick``, seed and figure folder;
        the work is submitted under the key ``"regions"``.
    """
    import numpy as np
    from fuzzytrack.analysis.regions import figures  # noqa: F401  (imported before the fork, for the worker)
    from fuzzytrack.analysis.regions.candidates import Candidate
    from fuzzytrack.proofs.callables import build_all
    from fuzzytrack.reports.plots import region  # noqa: F401  (imported before the fork, for the worker)

    build_all()
    params = ctx.config.params
    for name in ("corrected", "paper"):
        Candidate(name, 1.0, params, "box").vdot(np.array([params.d_s]), 0.1, 0.0)
    submit(ctx, "regions", region_analysis, ctx.config, ctx.quick, ctx.seed, ctx.figures)


def _band_text(band: dict | None) -> str:
    if not band:
        return "none"
    return (
        f"d in [{num3(band['d'][0])}, {num3(band['d'][1])}] m (|d - d_s| <= "
        f"{num3(band['distance_error'])} m), |phi| <= {num3(math.degrees(band['phi'][1]))} deg"
    )


def region_predictions(doc: dict[str, Any]) -> list[dict[str, Any]]:
    """The region's predictions with the simulated evidence (for the prediction section).

    Parameters
    ----------
    doc : dict
        What :func:`region_analysis` returns.

    Returns
    -------
    list of dict
        Empty when the simulation check did not run, else one row ``{"statement",
        "source", "prediction", "simulation", "agrees"}``: runs started in ``W <= c*``
        stay in it and enter ``W <= b*``; ``agrees`` is True when no run violated it.
    """
    sim = doc["simulation"]
    if not sim.get("checked"):
        return []
    rows = [
        {
            "statement": f"runs started in the ROA estimate stay in it and enter the ultimate "
            f"bound [{doc['tier_label']}]",
            "source": f"region analysis, tier {doc['tier']}",
            "prediction": f"W <= c* = {doc['roa_level']} along the run; W -> W <= b* = "
            f"{doc['ultimate_bound']}",
            "simulation": f"targets {', '.join(map(str, sim.get('targets', [])))}; violations: "
            + ("; ".join(sim["violations"]) if sim["violations"] else "none"),
            "agrees": not sim["violations"],
        }
    ]
    return rows


def build(ctx: ReportContext) -> tuple[Section, dict[str, Any]]:
    """The regions section: tier-labelled region, bound, band, counterexamples, plots.

    Collects the work :func:`prepare` started and keeps its predictions in
    ``ctx.cache["region_predictions"]`` (:func:`region_predictions`).

    Parameters
    ----------
    ctx : ReportContext
        The report being built.

    Returns
    -------
    (Section, dict)
        The section (status ``"pass"`` when an ultimate bound was found, else ``"fail"``)
        and its JSON data: the region document with ``undecided_boxes`` replaced by their
        count ``n_undecided_boxes``.
    """
    doc = collect(ctx, "regions")
    ctx.cache["region_predictions"] = region_predictions(doc)
    paper = doc["paper_claim"]
    worst = max(paper["counterexamples"], key=lambda c: c["vdot"], default=None)
    proof = "a proof" if doc["is_proof"] else "not a proof"
    verdict = f"Tier **{doc['tier']}** ({proof}): {doc['statement']} " + (
        f"The paper's V_L = phi^2/2 + lambda d does not decrease everywhere: "
        f"{paper['count']} counterexample(s), the worst dV_L/dt = {num3(worst['vdot'])} at "
        f"d = {num3(worst['d'])} m, phi = {num3(math.degrees(worst['phi']))} deg (re-evaluated "
        "with the exact engine)."
        if worst
        else ""
    )
    files = set(doc["files"])
    blocks: list = [
        Table(
            ("quantity", "value"),
            (
                ("tier", doc["tier_label"]),
                ("lambda", f"{num4(doc['lambda'])} ({doc['lambda_choice']})"),
                ("ROA level c*", str(doc["roa_level"])),
                ("ultimate bound b*", str(doc["ultimate_bound"])),
                ("guaranteed band", _band_text(doc["distance_band"])),
                ("ROA band", _band_text(doc.get("roa_band"))),
                ("undecided boxes", str(len(doc["undecided_boxes"] or []))),
                ("disturbance model", doc["disturbance"]),
            ),
            "The corrected candidate W = phi^2/2 + lambda (d - d_s)^2/2.",
        )
    ]
    captions = {
        f"region_{doc['tier']}_signmap.png": "Regions over the sign of the worst-case dW/dt, "
        "with simulated trajectories.",
        f"region_{doc['tier']}_paper.png": "The paper's V_L: its counterexamples.",
        f"region_{doc['tier']}_levels.png": "W along simulated runs from inside and just "
        "outside the region.",
        "region_certified_boxes.png": "Branch-and-bound boxes by status.",
        f"region_{doc['tier']}_lambda.png": "The lambda search.",
        "region_gain_curve.png": "Guaranteed band against the target speed (sampled).",
        "region_noise_curve.png": "Guaranteed band against bounded measurement noise (sampled).",
    }
    blocks += [Figure(name, text) for name, text in captions.items() if name in files]
    wheel = doc.get("wheel_saturation")
    if wheel:
        blocks.append(
            Paragraph(
                "The analysis ignores wheel saturation; "
                + (
                    "that is exact here: the wheel speeds are bounded by "
                    f"{num3(wheel['wheel_speed_bound'])} rad/s < the limit "
                    f"{num3(wheel['wheel_speed_max'])} rad/s."
                    if wheel["never_saturates"]
                    else f"the wheel speeds can reach {num3(wheel['wheel_speed_bound'])} rad/s, "
                    f"above the limit {num3(wheel['wheel_speed_max'])} rad/s: where the limit "
                    "acts the analysis does not apply."
                )
            )
        )
    status = "pass" if doc["ultimate_bound"] is not None else "fail"
    data = {k: v for k, v in doc.items() if k != "undecided_boxes"} | {
        "n_undecided_boxes": len(doc["undecided_boxes"] or []),
    }
    return Section("regions", "Regions and bounds", verdict, status, blocks), data
