"""Reading a user's file within a size limit, and quoting a bad line briefly.

Every file a user names (a ``.fis``, a TOML configuration, a sweep
specification) is checked before it is read: it must be a regular file (not a
directory, a device such as ``/dev/zero`` or a pipe) no larger than the
reader's limit, and at most that many bytes (plus one) are ever read.  Error
messages quote at most :data:`EXCERPT` characters of a line.
"""

from __future__ import annotations

import difflib
import os
import stat
from collections.abc import Callable, Iterable
from pathlib import Path

from fuzzytrack.controller.errors import FuzzyTrackError

__all__ = [
    "excerpt",
    "label",
    "names",
    "read_limited",
    "suggest",
]

#: Characters of a user's text that an error message quotes.
EXCERPT = 60
#: No "did you mean" hint for a key or a list of candidates longer than this.
SUGGEST_LIMIT = 1_000


def excerpt(text: str, width: int = EXCERPT, *, quote: bool = True) -> str:
    """``text`` quoted (``repr``), cut to ``width`` characters and ``...`` if longer.

    A cut text is followed by its length: ``'[Input1111'... (1000006 characters)``.
    With ``quote=False`` the text is shown as it is.

    Parameters
    ----------
    text : str
        The text.
    width : int, optional
        Most characters shown [characters].
    quote : bool, optional
        Whether the text is shown as its ``repr`` (False: as it is).

    Returns
    -------
    str
        The excerpt, on one line.
    """
    show = repr if quote else str
    if len(text) <= width:
        return show(text)
    return f"{show(text[:width])}... ({len(text)} characters)"


def label(name: str, width: int = EXCERPT) -> str:
    """A name from a user's file (a key, a term) for a message: as it is, or quoted and cut.

    A short name of printable characters is shown as it is (``near``); any
    other (longer than ``width``, or holding a newline or another control
    character) as :func:`excerpt` shows it, so a message stays one short line.

    Parameters
    ----------
    name : str
        The name.
    width : int, optional
        Most characters shown [characters].

    Returns
    -------
    str
        ``name`` if it is a short printable word, else :func:`excerpt` of it.
    """
    if len(name) <= width and name.isprintable():
        return name
    return excerpt(name, width)


def names(items: Iterable[str], width: int = EXCERPT, *, quote: bool = False) -> str:
    """Names joined by commas, cut to ``width`` characters.

    Each name is shown as :func:`label` shows it, or with ``quote=True`` as
    :func:`excerpt` does (always quoted).

    Parameters
    ----------
    items : iterable of str
        The names.
    width : int, optional
        Most characters shown [characters].
    quote : bool, optional
        Whether each name is shown as its ``repr``.

    Returns
    -------
    str
        The names, on one line.
    """
    show = excerpt if quote else label
    return excerpt(", ".join(show(str(item), width) for item in items), width, quote=False)


def suggest(key: str, allowed: Iterable[str], *, ignore_case: bool = False) -> str:
    """``" (did you mean 'x'?)"`` for the allowed name closest to ``key``, or ``""``.

    Parameters
    ----------
    key : str
        The name that was not recognised.
    allowed : iterable of str
        The names that are.
    ignore_case : bool
        Compare case-insensitively (``nu_r`` -> ``nu_R``).

    Returns
    -------
    str
        The hint with the suggestion cut short (:func:`excerpt`), or ``""`` when nothing
        is close or ``key`` or ``allowed`` is longer than :data:`SUGGEST_LIMIT`.
    """
    allowed = list(allowed)
    if len(key) > SUGGEST_LIMIT or len(allowed) > SUGGEST_LIMIT:
        return ""
    fold = str.lower if ignore_case else str
    by_fold = {fold(a): a for a in allowed}
    close = difflib.get_close_matches(fold(key), list(by_fold), n=1, cutoff=0.6)
    return f" (did you mean {excerpt(by_fold[close[0]])}?)" if close else ""


def read_limited(
    path: str | Path, max_bytes: int, error: Callable[[str], FuzzyTrackError]
) -> bytes:
    """The bytes of a regular file of at most ``max_bytes`` bytes.

    Parameters
    ----------
    path : str or Path
        The file.
    max_bytes : int
        The largest size accepted [bytes].
    error : callable
        Makes the error to raise from a reason (the caller names the file).

    Returns
    -------
    bytes
        The file's content.

    Raises
    ------
    FuzzyTrackError
        ``error(reason)`` if the file cannot be opened, is not a regular file,
        or is larger than ``max_bytes`` (checked before reading, and again
        while reading, reading at most ``max_bytes + 1`` bytes).
    """
    too_large = f"larger than the limit of {max_bytes} bytes"
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):  # before open: a pipe would block it
            raise error("cannot read: not a regular file")
        with open(path, "rb") as file:
            size = os.fstat(file.fileno()).st_size
            if size > max_bytes:
                raise error(f"{too_large} ({size} bytes)")
            data = file.read(max_bytes + 1)
    except OSError as exc:
        raise error(f"cannot read: {exc.strerror or exc}") from None
    if len(data) > max_bytes:
        raise error(too_large)
    return data
