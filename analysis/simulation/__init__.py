"""The closed loop in simulation: plant, targets, sensing, scenarios, baselines, metrics
(:func:`~fuzzytrack.analysis.simulation.pipeline.simulate`)."""
