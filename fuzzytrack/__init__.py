"""fuzzytrack: stability analysis of fuzzy tracking controllers for non-holonomic robots."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("fuzzytrack")
except PackageNotFoundError:  # imported from a source tree that is not installed
    __version__ = "0+unknown"
