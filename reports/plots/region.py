"""Files of the region analysis: its figures as PNGs (and SVGs) and its document as JSON.

The figures are drawn by :class:`fuzzytrack.analysis.regions.pipeline.RegionAnalysis`
(:mod:`fuzzytrack.analysis.regions.figures`); :func:`save_region_figures` writes them
atomically (:func:`fuzzytrack.reports.plots.figures.save_figure`) and
:func:`write_region_files` writes them and ``region_<tier>.json`` (with the sampled-data
certificate and its sweep against ``T`` when given: ``region_sampled_sweep.png`` and
``region_sampled_sweep.json``), for ``fuzzytrack region`` and the report alike.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from fuzzytrack.analysis.regions.pipeline import RegionAnalysis
from fuzzytrack.analysis.regions.sampled_sweep import SampledPoint, SampledSweep
from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.reports.jsondoc import framed, json_text
from fuzzytrack.reports.output import write_text
from fuzzytrack.reports.plots.figures import figure_files, save_figure
from matplotlib.figure import Figure

__all__ = ["SWEEP_STEM", "save_region_figures", "write_region_files"]

#: The stem of the sampled-data sweep's figure and JSON file.
SWEEP_STEM = "region_sampled_sweep"


def save_region_figures(
    analysis: RegionAnalysis, out: Path, *, all_figures: bool = True
) -> list[Path]:
    """Write the figures of ``analysis`` into the folder ``out``.

    ``region_<tier>_signmap.png`` (the regions over the corrected derivative's sign,
    with simulated trajectories), ``region_<tier>_paper.png`` (the paper's
    derivative with its counterexamples), ``region_<tier>_lambda.png``,
    ``region_<tier>_levels.png`` (W along the simulated runs, when they ran),
    ``region_gain_curve.png``, ``region_noise_curve.png`` (when computed) and
    ``region_certified_boxes.png`` (certified tier).

    Parameters
    ----------
    analysis : RegionAnalysis
    out : Path
        The output folder.
    all_figures : bool
        False: without the lambda search and the noise gain curve (the quick report).

    Returns
    -------
    list of Path
        The files written, in that order.
    """
    tag = analysis.tag
    figures: list[tuple[str, Callable[[], Figure | None]]] = [
        (f"{tag}_signmap.png", analysis.plot),
        (f"{tag}_paper.png", analysis.plot_paper),
        (f"{tag}_lambda.png", analysis.plot_lambda_search if all_figures else _none),
        (f"{tag}_levels.png", analysis.plot_levels),
        ("region_gain_curve.png", analysis.plot_gain_curve),
        ("region_noise_curve.png", analysis.plot_noise_curve if all_figures else _none),
        ("region_certified_boxes.png", analysis.plot_certificate),
    ]
    files = []
    for name, draw in figures:
        fig = draw()
        if fig is not None:
            files.append(save_figure(fig, Path(out) / name))
    return files


def _none() -> None:
    """No figure."""
    return None


def write_region_files(
    analysis: RegionAnalysis,
    out: Path,
    *,
    all_figures: bool = True,
    sampled: SampledPoint | None = None,
    sweep: SampledSweep | None = None,
) -> dict[str, Any]:
    """Write the figures (:func:`save_region_figures`) and ``region_<tier>.json`` into ``out``.

    Parameters
    ----------
    analysis : RegionAnalysis
    out : Path
        The output folder.
    all_figures : bool
        See :func:`save_region_figures`.
    sampled : SampledPoint, optional
        The sampled-data certificate at one period: the document's ``sampled``.
    sweep : SampledSweep, optional
        The sampled-data certificate against ``T``: the document's ``sampled_sweep``,
        its figure ``region_sampled_sweep.png`` and ``region_sampled_sweep.json``.

    Returns
    -------
    dict
        The document written: :meth:`RegionAnalysis.to_dict` with the plotting time in
        ``timings["plots"]`` [s] (and the sampled-data certificate's and sweep's in
        ``timings["sampled"]``, ``timings["sampled_sweep"]``), ``elapsed_seconds``
        including them [s] and ``files`` (the
        figures, their SVG copies and the JSON files, as written:
        :func:`~fuzzytrack.reports.plots.figures.figure_files`), and ``sampled`` and
        ``sampled_sweep`` when given.
    """
    out = Path(out)
    started = time.perf_counter()
    files = save_region_figures(analysis, out, all_figures=all_figures)
    document = analysis.to_dict()
    extra: dict[str, Path] = {}
    if sampled is not None:
        document["sampled"] = to_jsonable(sampled.to_dict())
    if sweep is not None:
        files.append(save_figure(sweep.plot(), out / f"{SWEEP_STEM}.png"))
        document["sampled_sweep"] = to_jsonable(sweep.to_dict())
        extra[f"{SWEEP_STEM}_json"] = out / f"{SWEEP_STEM}.json"
        write_text(out / f"{SWEEP_STEM}.json", json_text(document["sampled_sweep"]) + "\n")
    plots = time.perf_counter() - started
    document["timings"]["plots"] = plots
    document["elapsed_seconds"] = analysis.elapsed_seconds + plots
    if sweep is not None:
        document["timings"]["sampled_sweep"] = sweep.seconds
        document["elapsed_seconds"] += sweep.seconds
    if sampled is not None:
        document["timings"]["sampled"] = sampled.seconds
        if sweep is None or sampled not in sweep.points:  # else counted with the sweep
            document["elapsed_seconds"] += sampled.seconds
    json_file = out / f"{analysis.tag}.json"
    named = figure_files(files) | extra | {json_file.stem: json_file}
    document = framed("region", document, named)
    text = json_text(document)
    write_text(out / f"{analysis.tag}.json", text + "\n")
    return document
