"""``fuzzytrack surface``: the control surface Omega_F(d, phi) of a fuzzy tracking controller.

Samples Omega_F (rad/s, through the tracking law, with the exact engine:
:func:`fuzzytrack.analysis.surface.sampling.sample_surface`) on a uniform grid over the distance
input's universe and ``phi`` in ``[-180, 180]`` deg, and writes to ``--out``
(default ``out/surface``):

* ``surface_3d.png``: the surface in 3-D;
* ``surface_map.png``: the same as a heat map with contour lines;
* ``surface.npz``: the grid, ``d`` [m], ``phi`` [rad], ``omega`` [rad/s]
  (``(nd, nphi)``, ``d`` along axis 0), ``fired``, ``area`` (centroid
  denominator) and the configuration's hash;
* ``surface.json``: the document ``--json`` prints.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fuzzytrack.reports.cli.source import add_source_arguments, config_from_args

DEFAULT_GRID = (101, 181)


def check_grid_argument(grid: list[int]) -> tuple[int, int]:
    """``--grid ND NPHI`` as a pair, each at least 2, of at most
    :data:`fuzzytrack.analysis.limits.MAX_GRID_NODES` nodes.

    Raises
    ------
    ConfigError
        Naming ``--grid`` and the reason.
    """
    from fuzzytrack.analysis.limits import check_grid_nodes
    from fuzzytrack.controller.errors import ConfigError

    nd, nphi = grid
    if nd < 2 or nphi < 2:
        raise ConfigError(f"--grid {nd} {nphi}: ND and NPHI must both be at least 2")
    check_grid_nodes(nd, nphi, f"--grid {nd} {nphi}", "fewer nodes along d or phi")
    return int(nd), int(nphi)


def prepare_out(out: str, command: str) -> Path:
    """The ``--out`` folder, claimed for ``command``
    (:func:`fuzzytrack.reports.output.claim_folder`).

    Raises
    ------
    OutputError
        If it holds anything else than ``command``'s earlier output, or cannot be
        created (naming ``--out`` and the reason).
    """
    from fuzzytrack.reports.output import claim_folder

    return claim_folder(out, command)


def register(sub: argparse._SubParsersAction) -> None:
    parser = sub.add_parser(
        "surface",
        help="sample the control surface Omega_F(d, phi) and plot it",
        description=(
            "Sample the fuzzy angular velocity Omega_F(d, phi) = K_omega * dtheta [rad/s] "
            "with the exact engine on a uniform grid (d over the distance input's range, "
            "phi over [-180, 180] deg) and write a 3-D surface plot, a heat map and the grid "
            "(.npz). Without --config/--fis the paper's controller is used."
        ),
    )
    add_source_arguments(parser)
    parser.add_argument(
        "--out", metavar="DIR", default="out/surface", help="output folder (out/surface)"
    )
    parser.add_argument(
        "--grid",
        nargs=2,
        type=int,
        metavar=("ND", "NPHI"),
        default=list(DEFAULT_GRID),
        help=f"nodes along d and along phi (default {DEFAULT_GRID[0]} {DEFAULT_GRID[1]}: "
        "0.2 m and 2 deg on the paper's ranges; 201 361 gives 0.1 m and 1 deg, about four "
        "times slower)",
    )
    parser.add_argument("--json", action="store_true", help="print one JSON document")
    parser.set_defaults(func=run)


def surface_document(config, surface, files: dict[str, str]) -> dict:
    """The JSON document of the command: grid, extremes, where no rule fired, files."""
    import numpy as np
    from fuzzytrack.analysis.surface.sector import centroid_denominator, output_range
    from fuzzytrack.reports.jsondoc import json_document

    body = {
        "config": config.source,
        "units": {"d": "m", "phi": "rad", "omega": "rad/s"},
        "grid": {
            "nd": int(surface.d.size),
            "nphi": int(surface.phi.size),
            "d": [float(surface.d[0]), float(surface.d[-1])],
            "phi": [float(surface.phi[0]), float(surface.phi[-1])],
        },
        "omega_min": float(np.nanmin(surface.omega)),
        "omega_max": float(np.nanmax(surface.omega)),
        "output_range": output_range(surface, config.controller),
        "centroid_denominator": centroid_denominator(surface),
    }
    return json_document("surface", body, config_hash=config.hash(), files=files)


def run(args: argparse.Namespace) -> int:

    import numpy as np
    from fuzzytrack.analysis.surface.sampling import default_grid, sample_surface
    from fuzzytrack.reports.jsondoc import json_text
    from fuzzytrack.reports.output import atomic_write, write_text
    from fuzzytrack.reports.plots.figures import figure_files, plain_text
    from fuzzytrack.reports.plots.surface import plot_surface_3d, plot_surface_map

    config = config_from_args(args)
    nd, nphi = check_grid_argument(args.grid)
    d, phi = default_grid(config.controller, nd, nphi)
    out = prepare_out(args.out, "surface")
    print(f"fuzzytrack surface: sampling {nd} x {nphi} nodes ...", file=sys.stderr)
    surface = sample_surface(config.controller, d, phi)
    name = config.fis.name
    shown = plain_text(name)
    figures = figure_files([out / "surface_3d.png", out / "surface_map.png"])
    files = {
        **{key: str(path) for key, path in figures.items()},
        "grid": str(out / "surface.npz"),
        "json": str(out / "surface.json"),
    }
    print("fuzzytrack surface: plotting ...", file=sys.stderr)
    plot_surface_3d(
        surface,
        Path(files["surface_3d"]),
        f"Control surface $\\Omega_F(d, \\varphi)$ of '{shown}'",
    )
    plot_surface_map(
        surface,
        Path(files["surface_map"]),
        f"Control surface $\\Omega_F(d, \\varphi)$ of '{shown}' [rad/s]",
        config.params.d_s,
    )

    def write_npz(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            np.savez_compressed(
                fh,
                d=surface.d,
                phi=surface.phi,
                omega=surface.omega,
                fired=surface.fired,
                area=surface.area,
                config_hash=np.array(config.hash()),
            )

    atomic_write(Path(files["grid"]), write_npz)
    document = surface_document(config, surface, files)
    text = json_text(document)
    write_text(files["json"], text + "\n")
    if args.json:
        print(text)
    else:
        print(
            f"Omega_F of '{name}' on {nd} x {nphi} nodes: "
            f"[{document['omega_min']:.4f}, {document['omega_max']:.4f}] rad/s; "
            f"no rule fires at {document['centroid_denominator']['n_not_fired']} nodes.\n"
            f"wrote {', '.join(files.values())}"
        )
    return 0
