"""fuzzytrack's controller: the Mamdani engine, .fis files and the paper's tracking law.

This package depends on numpy only.  The main entry points:

- :class:`controller.engine.Mamdani` - a fuzzy inference system, vectorised;
- :func:`controller.fis.read_fis` / :func:`controller.fis.write_fis` - MATLAB files;
- :func:`controller.config.default_config` - the paper's controller;
- :class:`controller.tracking.TrackingController` - Omega, V and wheel speeds.
"""
