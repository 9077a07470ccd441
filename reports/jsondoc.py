"""What every command's ``--json`` document shares: one frame, then the command's own keys.

Every document starts with the same four keys::

    {"command": "surface", "version": "0.1.0", "config_hash": "...",
     "files": {"surface_map": "out/surface/surface_map.png", ...}, ...}

``config_hash`` is the hash of the configuration analysed (``None`` for a command
that analyses none), ``files`` maps a short name to the path of every file the
command wrote (empty when it wrote none).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from fuzzytrack.controller.jsonable import to_jsonable
from fuzzytrack.controller.outfiles import version

__all__ = ["FRAME", "framed", "json_document", "json_text"]

#: The keys every ``--json`` document starts with, in this order.
FRAME = ("command", "version", "config_hash", "files")


def json_document(
    command: str,
    body: Mapping[str, Any],
    *,
    config_hash: str | None = None,
    files: Mapping[str, str | Path] | None = None,
) -> dict[str, Any]:
    """The command's document: the frame of :data:`FRAME`, then ``body``'s keys.

    Parameters
    ----------
    command : str
        The subcommand (``"check-gains"``).
    body : mapping
        The command's own keys; none of them may be a key of the frame.
    config_hash : str, optional
        :meth:`Config.hash` of the configuration analysed.
    files : mapping of str to path, optional
        Every file written, by a short name.

    Returns
    -------
    dict
        Plain JSON data (:func:`~fuzzytrack.controller.jsonable.to_jsonable`).

    Raises
    ------
    ValueError
        If ``body`` repeats a key of the frame (a programming error).
    """
    clash = [k for k in FRAME if k in body]
    if clash:
        raise ValueError(f"the document's own keys repeat the frame's: {clash}")
    frame = {
        "command": command,
        "version": version(),
        "config_hash": config_hash,
        "files": {name: str(path) for name, path in (files or {}).items()},
    }
    return to_jsonable({**frame, **body})


def json_text(document: Mapping[str, Any]) -> str:
    """``document`` as strict JSON text (no NaN or infinity), indented by two spaces.

    Parameters
    ----------
    document : mapping
        From :func:`json_document`.

    Returns
    -------
    str
        The text, without a final newline.
    """
    return json.dumps(document, indent=2, allow_nan=False)


def framed(
    command: str, document: Mapping[str, Any], files: Mapping[str, str | Path] | None = None
) -> dict[str, Any]:
    """A result's document in the frame: its ``config_hash`` moved into the frame.

    Parameters
    ----------
    command : str
        The subcommand.
    document : mapping
        A result's ``to_dict()``; its own ``command``, ``config_hash`` and ``files``
        keys, if any, are replaced by the frame's.
    files : mapping of str to path, optional
        Every file written, by a short name.

    Returns
    -------
    dict
        As :func:`json_document`.
    """
    body = {k: v for k, v in document.items() if k not in FRAME}
    return json_document(command, body, config_hash=document.get("config_hash"), files=files)
