"""Errors that are findings against the controller, not failures of the analysis.

An analysis that needs a property the controller lacks (some rule firing everywhere,
``Omega_F(d, 0) = 0``) raises :class:`ControllerFinding`; the report shows its section
FAIL with the reason and where, and computes every other section.  Numpy-free, so
that the report's framework imports it before forking its workers.
"""

from __future__ import annotations

from fuzzytrack.controller.errors import ConfigError

__all__ = ["ControllerFinding"]


class ControllerFinding(ConfigError):
    """An analysis cannot be done because the controller lacks what it needs: a finding.

    For example no rule fires in a part of the (d, phi) plane, or ``Omega_F(d, 0) != 0``
    (the law is not of the form ``k phi``).  A report shows the section FAIL with the
    reason, not as a crash.

    Parameters
    ----------
    message : str
        What the controller lacks, and where.
    where : str
        Where, on its own (for example ``"d in [3.5, 20] m, phi in [-180, -135] deg"``).
    """

    def __init__(self, message: str, where: str) -> None:
        super().__init__(message)
        self.where = where

    def __reduce__(self):
        """Pickle with both arguments (the error crosses from a worker process)."""
        return (type(self), (str(self), self.where))
