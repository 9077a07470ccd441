"""Repairing a failing rule base: a search over its rules, sets and gains that ends with a
certified improvement (:func:`~fuzzytrack.analysis.repair.pipeline.repair`)."""
