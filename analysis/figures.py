"""Helpers shared by the figures drawn in the analysis layer (and by :mod:`fuzzytrack.reports`)."""

from __future__ import annotations

__all__ = ["plain_text"]


def plain_text(text: str) -> str:
    """``text`` escaped so that matplotlib draws it as written, never as mathtext.

    Every ``$`` becomes ``\\$``, which matplotlib draws as a dollar sign both in
    plain labels and between the ``$...$`` parts of a mathtext label; other
    characters (backslashes included) are drawn as they are outside ``$...$``.

    Parameters
    ----------
    text : str
        A user's text, e.g. the name of a ``.fis`` system, variable or term.

    Returns
    -------
    str
        The label to give matplotlib, alone or inside a longer label.
    """
    return text.replace("$", "\\$")
