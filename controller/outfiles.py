"""Output files: the one atomic writer, the manifest and the ownership check.

Every file fuzzytrack writes goes through :func:`atomic_write`: the content is
written to a temporary file in the destination folder, synced, and renamed over
the destination, so a file appears complete or not at all.

What fuzzytrack wrote is marked.  Each output folder holds a small JSON manifest,
:data:`MANIFEST`, naming the command whose output the folder is, the fuzzytrack
version, and every file written there with the command that wrote it.  A command
first *claims* its destination:

* :func:`claim_folder` (``--out DIR``): the folder may not exist yet, be empty,
  or hold the earlier output of the same command (its manifest names it);
* :func:`claim_file` (``--out FILE``): the file may not exist yet, or be listed
  in its folder's manifest as written by the same command.

Anything else is refused with an :class:`~fuzzytrack.controller.errors.OutputError` naming
the path and what to do.  Within a claimed folder :func:`atomic_write` replaces
a file only when the manifest lists it as written by the claiming command, and
records each file in the manifest before it appears.  Claims are held by the
process (and inherited by the worker processes it forks), so the plotting code
needs no knowledge of them.

Operating-system errors (a full disk, a read-only folder, a file in the way)
become an :class:`~fuzzytrack.controller.errors.OutputError` whose one-line message names
the path, the reason and what to do.  This module uses the standard library only,
so every layer can write through it.
"""

from __future__ import annotations

import errno
import fcntl
import json
import os
import tempfile
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import IO

from fuzzytrack.controller.errors import OutputError
from fuzzytrack.controller.textfile import label

__all__ = [
    "BOOKKEEPING",
    "MANIFEST",
    "Manifest",
    "atomic_write",
    "claim_file",
    "claim_folder",
    "lock_folder",
    "make_folder",
    "open_append",
    "os_error",
    "read_manifest",
    "shown",
    "version",
    "write_manifest",
    "write_text",
]

#: Name of the manifest in every folder fuzzytrack writes to.
MANIFEST = ".fuzzytrack.json"
#: Name of the lock file a command holds while it writes a folder (:func:`lock_folder`).
LOCK = ".fuzzytrack.lock"
#: Entries of an output folder that are bookkeeping, not output.
BOOKKEEPING = (MANIFEST, LOCK)
#: How many foreign entries a refusal names.
NAMES_SHOWN = 3

#: Folders and files claimed by this process: absolute path -> command.
_folder_claims: dict[Path, str] = {}
_file_claims: dict[Path, str] = {}


@cache
def version() -> str:
    """The installed fuzzytrack version (``unknown`` when run from an uninstalled tree).

    Returns
    -------
    str
        The version string.
    """
    try:
        return metadata.version("fuzzytrack")
    except metadata.PackageNotFoundError:
        return "unknown"


@dataclass
class Manifest:
    """What fuzzytrack wrote in one folder.

    Attributes
    ----------
    command : str or None
        The command whose output the folder is; None for a folder of the user's
        into which commands wrote single files (``fis-eval --out FILE``).
    files : dict
        Path relative to the folder (``/``-separated) -> the command that wrote it.
    version : str
        The fuzzytrack version that wrote the manifest last.
    """

    command: str | None
    files: dict[str, str] = field(default_factory=dict)
    version: str = field(default_factory=version)

    def as_dict(self) -> dict:
        return {
            "written_by": "fuzzytrack",
            "version": self.version,
            "command": self.command,
            "files": dict(sorted(self.files.items())),
        }


def absolute(path: Path | str) -> Path:
    """``path`` made absolute and normalised (``.``, ``..``, trailing ``/``), links kept."""
    return Path(os.path.abspath(path))


def advice(exc: OSError) -> str:
    """What a user can do about ``exc``, as the end of an error message."""
    if exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return "free some disk space or choose another --out"
    if exc.errno in (errno.EACCES, errno.EPERM, errno.EROFS):
        return "choose a folder you can write to with --out"
    return "choose another --out"


def os_error(path: Path | str, action: str, exc: OSError) -> OutputError:
    """``exc`` as an :class:`OutputError`: ``PATH: cannot ACTION (reason); what to do``.

    Parameters
    ----------
    path : Path or str
        The file or folder concerned.
    action : str
        What was tried (``"write the file"``, ``"create the folder"``).
    exc : OSError
        The error.

    Returns
    -------
    OutputError
        The error to raise, with advice for the common ``errno`` values.
    """
    reason = exc.strerror or str(exc)
    return OutputError(f"{path}: cannot {action} ({reason}); {advice(exc)}")


def read_manifest(folder: Path | str) -> Manifest | None:
    """The manifest of ``folder``, or None if it has none (or one fuzzytrack cannot read).

    Parameters
    ----------
    folder : Path or str
        An output folder.

    Returns
    -------
    Manifest or None
        Its manifest.
    """
    try:
        data = json.loads((Path(folder) / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError):
        return None
    if not isinstance(data, dict) or data.get("written_by") != "fuzzytrack":
        return None
    files, command = data.get("files"), data.get("command")
    if not isinstance(files, dict) or not all(
        isinstance(k, str) and isinstance(v, str) for k, v in files.items()
    ):
        return None
    if command is not None and not isinstance(command, str):
        return None
    return Manifest(command, files, str(data.get("version", "unknown")))


def make_folder(folder: Path | str, label: str | None = None) -> None:
    """Create ``folder`` and its parents if needed.

    Parameters
    ----------
    folder : Path or str
        The folder.
    label : str, optional
        What the folder is, for the error message (the folder's name if None).

    Raises
    ------
    OutputError
        If it cannot be created (a file in the way, no permission, no space),
        naming ``label`` (default: the folder).
    """
    try:
        Path(folder).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise os_error(label or folder, "create the folder", exc) from None


def _replace_with(path: Path, write: Callable[[Path], None]) -> None:
    """Write through a synced temporary file beside ``path``, then rename it over ``path``."""
    fd, name = tempfile.mkstemp(prefix=f".{path.name}.tmp-", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        write(tmp)
        with open(tmp, "rb") as handle:
            os.fsync(handle.fileno())
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def write_manifest(folder: Path | str, manifest: Manifest) -> None:
    """Write ``folder``'s manifest atomically (OSError passes through).

    Parameters
    ----------
    folder : Path or str
        The output folder.
    manifest : Manifest
        What it holds.
    """
    text = json.dumps(manifest.as_dict(), indent=2) + "\n"
    _replace_with(Path(folder) / MANIFEST, lambda tmp: tmp.write_text(text, encoding="utf-8"))


@contextmanager
def _folder_locked(folder: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``folder`` itself while its manifest is updated."""
    fd = os.open(folder, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX)
        yield
    finally:
        os.close(fd)


def _record(root: Path, name: str, command: str) -> None:
    """Add ``name`` (relative to ``root``) as written by ``command`` to ``root``'s manifest."""
    with _folder_locked(root):
        manifest = read_manifest(root) or Manifest(None)
        manifest.files[name] = command
        manifest.version = version()
        write_manifest(root, manifest)


def _owner(target: Path) -> tuple[Path, str, str] | None:
    """(claimed folder, path relative to it, command) covering ``target``, if any."""
    if target in _file_claims:
        return target.parent, target.name, _file_claims[target]
    for folder in target.parents:
        if folder in _folder_claims:
            return folder, target.relative_to(folder).as_posix(), _folder_claims[folder]
    return None


def _written_by(root: Path, name: str, command: str) -> bool:
    manifest = read_manifest(root)
    return manifest is not None and manifest.files.get(name) == command


def _entries(folder: Path) -> list[str]:
    """Names in ``folder`` other than fuzzytrack's bookkeeping, sorted."""
    return sorted(n for n in os.listdir(folder) if n not in BOOKKEEPING)


def shown(names: list[str]) -> str:
    """The first :data:`NAMES_SHOWN` of ``names``, and how many more, for a message.

    Each name as :func:`fuzzytrack.controller.textfile.label` shows it, so a file name holding a
    newline or a very long one still gives a one-line message.

    Parameters
    ----------
    names : list of str
        File names.

    Returns
    -------
    str
        E.g. ``a, b, c, and 2 more``.
    """
    more = f", and {len(names) - NAMES_SHOWN} more" if len(names) > NAMES_SHOWN else ""
    return ", ".join(label(name) for name in names[:NAMES_SHOWN]) + more


def claim_folder(folder: Path | str, command: str) -> Path:
    """Make ``folder`` the output folder of ``command`` in this process.

    Allowed: a folder that does not exist (it is created), an empty folder, or
    one whose manifest names ``command`` (its earlier output; files of the user's
    in it are kept).

    Parameters
    ----------
    folder : path
        The ``--out`` folder.
    command : str
        The command writing it (``surface``, ``sweep``, ...).

    Returns
    -------
    Path
        ``folder``, as given.

    Raises
    ------
    OutputError
        If ``folder`` is a file, holds anything ``command`` did not write, or
        cannot be created or marked.
    """
    path = absolute(folder)
    if os.path.lexists(path) and not path.is_dir():
        raise OutputError(
            f"--out {folder}: exists and is not a folder; choose another --out "
            "or remove it yourself"
        )
    make_folder(path, f"--out {folder}")
    manifest = read_manifest(path)
    try:
        foreign = _entries(path)
        if manifest is None or manifest.command != command:
            if foreign:
                raise OutputError(f"--out {folder}: {_not_ours(manifest, command, foreign)}")
            write_manifest(path, Manifest(command))
    except OSError as exc:
        raise os_error(f"--out {folder}", "mark the folder as fuzzytrack's", exc) from None
    _folder_claims[path] = command
    return Path(folder)


def _not_ours(manifest: Manifest | None, command: str, foreign: list[str]) -> str:
    """Why a folder holding ``foreign`` entries is refused, and what to do."""
    if manifest is not None and manifest.command is not None:
        what = f"holds the output of `fuzzytrack {manifest.command}`"
    else:
        what = f"holds files fuzzytrack {command} did not write ({shown(foreign)})"
    return f"{what}; choose another --out or remove it yourself"


def claim_file(file: Path | str, command: str) -> Path:
    """Make ``file`` a single-file output of ``command`` in this process.

    Allowed: a file that does not exist yet (in any folder, created if needed),
    or one its folder's manifest lists as written by ``command``.  The folder's
    manifest records the file when it is written.

    Returns
    -------
    Path
        ``file``, as given.

    Parameters
    ----------
    file : Path or str
        The output file.
    command : str
        The command that writes it (named in refusals).

    Raises
    ------
    OutputError
        If ``file`` is a folder, or an existing file ``command`` did not write.
    """
    target = absolute(file)
    if target.is_dir():
        raise OutputError(f"--out {file}: is a folder; give a file name")
    if os.path.lexists(target) and not _written_by(target.parent, target.name, command):
        raise OutputError(
            f"--out {file}: exists and was not written by fuzzytrack {command}; "
            "choose another --out or remove it yourself"
        )
    make_folder(target.parent, f"--out {file}")
    _file_claims[target] = command
    return Path(file)


def atomic_write(path: Path | str, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp)`` on a temporary file beside ``path``, then rename it over.

    The temporary file has ``path``'s suffix, for writers that pick the format
    from the name.  Inside a claimed folder (or for a claimed file) the
    destination may be replaced only if the manifest lists it as written by the
    claiming command, and it is recorded there before it appears.

    Parameters
    ----------
    path : path
        Destination; its folder is created if needed.
    write : callable
        ``write(tmp: Path) -> None`` writes the whole content to ``tmp``.

    Returns
    -------
    Path
        ``path``, as given.

    Raises
    ------
    OutputError
        If the destination is not the claiming command's to replace, or on any
        operating-system error (the destination is then left as it was).
    """
    path = Path(path)
    target = absolute(path)
    owner = _owner(target)
    if owner is not None:
        root, name, command = owner
        if os.path.lexists(target) and not _written_by(root, name, command):
            raise OutputError(
                f"{path}: exists and was not written by fuzzytrack {command}; "
                "move it away or choose another --out"
            )
    make_folder(target.parent)
    try:
        if owner is not None:
            _record(*owner)
        _replace_with(target, write)
    except OSError as exc:
        raise os_error(path, "write the file", exc) from None
    return path


def write_text(path: Path | str, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` with :func:`atomic_write`.

    Parameters
    ----------
    path : Path or str
        The file.
    text : str
        Its new content.

    Returns
    -------
    Path
        ``path``.
    """
    return atomic_write(path, lambda tmp: tmp.write_text(text, encoding="utf-8"))


def open_append(path: Path | str) -> IO[str]:
    """``path`` opened for appending text, with the ownership check of :func:`atomic_write`.

    For files that grow as results arrive (a sweep's rows); the caller closes it.

    Parameters
    ----------
    path : Path or str
        The file (created if missing).

    Returns
    -------
    file object
        Text stream open for appending (UTF-8); the caller closes it.

    Raises
    ------
    OutputError
        As :func:`atomic_write`.
    """
    path = Path(path)
    target = absolute(path)
    owner = _owner(target)
    if owner is not None and os.path.lexists(target) and not _written_by(*owner):
        raise OutputError(
            f"{path}: exists and was not written by fuzzytrack {owner[2]}; "
            "move it away or choose another --out"
        )
    make_folder(target.parent)
    try:
        if owner is not None:
            _record(*owner)
        return path.open("a", encoding="utf-8")
    except OSError as exc:
        raise os_error(path, "write the file", exc) from None


@contextmanager
def lock_folder(folder: Path | str, command: str) -> Iterator[None]:
    """Hold ``folder`` for ``command`` alone: a second holder is refused, not queued.

    The lock (``fcntl.flock`` on :data:`LOCK`) is released when the block ends or
    the process dies; the file holds the holder's process id for the message.

    Parameters
    ----------
    folder : Path or str
        The output folder (created if needed).
    command : str
        The command that holds it (named in the lock file and in refusals).

    Raises
    ------
    OutputError
        If another process holds the folder (naming it and its process id), or
        the lock file cannot be written.
    """
    path = absolute(folder) / LOCK
    try:
        handle = path.open("a+", encoding="utf-8")
    except OSError as exc:
        raise os_error(f"--out {folder}", "lock the folder", exc) from None
    with handle:
        try:
            fcntl.flock(handle.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            handle.seek(0)
            holder = handle.read().strip() or "unknown"
            raise OutputError(
                f"--out {folder}: another fuzzytrack {command} (process {holder}) is writing "
                "this folder; wait for it to finish or choose another --out"
            ) from None
        handle.seek(0)
        handle.truncate()
        handle.write(f"{os.getpid()}\n")
        handle.flush()
        yield
