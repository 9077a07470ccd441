"""fuzzytrack's controller: the Mamdani and Sugeno engines, .fis files and the tracking law.

This package depends on numpy only.  The main entry points:

- :class:`fuzzytrack.controller.engine.Mamdani` - a fuzzy inference system, vectorised;
- :class:`fuzzytrack.controller.sugeno.Sugeno` - a zero- or first-order Sugeno system;
- :func:`fuzzytrack.controller.fis.read_fis` / :func:`fuzzytrack.controller.fis.write_fis` - MATLAB
files;
- :func:`fuzzytrack.controller.config.default_config` - the paper's controller;
- :class:`fuzzytrack.controller.tracking.TrackingController` - Omega, V and wheel speeds.
"""
