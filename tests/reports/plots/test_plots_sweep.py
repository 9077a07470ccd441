"""Tests of the sweep figures' data preparation and labels."""

from __future__ import annotations

import numpy as np
from fuzzytrack.analysis.sweeps.figures import cell_edges, metric_label, parameter_label, pivot


def test_pivot_averages_other_parameters_and_leaves_missing_cells_nan():
    rows = [
        {"x": 1.0, "y": 0.0, "k": 1.0, "m": 2.0},
        {"x": 1.0, "y": 0.0, "k": 2.0, "m": 4.0},
        {"x": 2.0, "y": 0.0, "k": 1.0, "m": None},  # a failed point
        {"x": 1.0, "y": 0.5, "k": 1.0, "m": 1.0},
    ]
    xs, ys, z = pivot(rows, "x", "y", "m")
    assert xs.tolist() == [1.0, 2.0] and ys.tolist() == [0.0, 0.5]
    assert z[0, 0] == 3.0 and z[1, 0] == 1.0
    assert np.isnan(z[0, 1]) and np.isnan(z[1, 1])


def test_cell_edges_are_midpoints_linear_or_geometric():
    edges, log = cell_edges(np.array([0.0, 1.0, 2.0]))
    assert not log and edges.tolist() == [-0.5, 0.5, 1.5, 2.5]
    edges, log = cell_edges(np.array([1.0, 2.0, 4.0]))
    assert log
    np.testing.assert_allclose(edges, [2**-0.5, 2**0.5, 2**1.5, 2**2.5])


def test_labels_carry_units():
    assert metric_label("simulate.violation_depth.max") == "violation_depth (max) [m]"
    assert metric_label("simulate.safe_distance_violated.fraction").endswith("[% of runs]")
    assert parameter_label("nu_T") == "target speed nu_T [m/s]"
    assert parameter_label("fuzzy.inputs.d.terms.middle.params[1]").endswith("[m]")
    assert parameter_label("fuzzy.inputs.phi.terms.f.params[0]").endswith("[deg]")
