"""Parameter sweeps: specifications, the task at one point, the runner, the store
(:func:`~fuzzytrack.analysis.sweeps.pipeline.run_sweep`)."""
