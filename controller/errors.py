"""Error types of fuzzytrack.

Every error a user can cause (a bad file, a bad parameter, a bad input array)
is raised as a subclass of :class:`FuzzyTrackError`, with a message that names
the input and the reason.  The command-line interface prints these messages
without a traceback.
"""

from __future__ import annotations

__all__ = [
    "ConfigError",
    "FisError",
    "FuzzyTrackError",
    "InputError",
    "OutputError",
]


class FuzzyTrackError(Exception):
    """Base class of all errors fuzzytrack raises on purpose."""


class ConfigError(FuzzyTrackError, ValueError):
    """A configuration value (TOML key, parameter, argument) is missing or invalid."""


class FisError(FuzzyTrackError, ValueError):
    """A MATLAB ``.fis`` file (or an inference system) is malformed.

    Parameters
    ----------
    message : str
        What was wrong and what was expected.
    path : str, optional
        The file that was being read.
    line : int, optional
        The 1-based line number in that file.
    """

    def __init__(self, message: str, path: str | None = None, line: int | None = None):
        self.path = path
        self.line = line
        where = ""
        if path is not None:
            where = f"{path}:{line}: " if line is not None else f"{path}: "
        super().__init__(f"{where}{message}")


class InputError(FuzzyTrackError, ValueError):
    """An input array has the wrong shape or holds NaN or infinite values."""


class OutputError(FuzzyTrackError):
    """An output path cannot be written, or holds something fuzzytrack did not write.

    The message names the path, the reason and what to do (choose another
    ``--out``, remove the file yourself, free disk space).
    """
