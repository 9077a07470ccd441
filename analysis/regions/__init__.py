"""Where the closed loop provably converges: candidates, sublevel sets, the three tiers
(:func:`~fuzzytrack.analysis.regions.pipeline.find_region`)."""
