"""The control surface Omega_F(d, phi), its gain k(d, phi) and the proof's hypotheses on it
(:func:`~fuzzytrack.analysis.surface.pipeline.check_gains`)."""
