"""fuzzytrack's controller: the Mamdani engine, .fis files and the paper's tracking law.

This package depends on numpy only.  The main entry points:

- :class:`fuzzytrack.controller.engine.Mamdani` - a fuzzy inference system, vectorised;
- :func:`fuzzytrack.controller.fis.read_fis` / :func:`fuzzytrack.controller.fis.write_fis` - MATLAB
files;
- :func:`fuzzytrack.controller.config.default_config` - the paper's controller;
- :class:`fuzzytrack.controller.tracking.TrackingController` - Omega, V and wheel speeds.
"""
