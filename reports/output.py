"""Output of every command: claims, the atomic writer, the report's folder swap, recovery.

The one place fuzzytrack writes through.  File writing, the manifest and the
ownership rules live in :mod:`fuzzytrack.controller.outfiles` (so the analysis layer can
write through them too) and are re-exported here; this module adds what only
whole-folder outputs need:

* :func:`stage` and :func:`seal`: a report is built in a temporary folder
  ``.NAME.tmp-PID`` beside ``--out``, marked with a manifest from its first
  instant, and sealed with the list of every file it holds;
* :func:`swap_in`: the sealed folder replaces ``--out``.  On Linux the two are
  exchanged in one step (``renameat2(RENAME_EXCHANGE)``), so at every instant
  ``--out`` holds either the old complete report or the new one; elsewhere the
  old one is renamed to ``.NAME.old-PID`` first;
* :func:`recover`: what a killed run left beside ``--out`` is cleaned up (and
  an old copy put back when ``--out`` is missing) at the start of the next run.
  Only folders carrying fuzzytrack's manifest, or empty ones, are ever removed.
"""

from __future__ import annotations

import ctypes
import errno
import os
import re
import shutil
import sys
from pathlib import Path

from fuzzytrack.controller.errors import OutputError
from fuzzytrack.controller.outfiles import (
    BOOKKEEPING,
    MANIFEST,
    Manifest,
    atomic_write,
    claim_file,
    claim_folder,
    lock_folder,
    make_folder,
    open_append,
    os_error,
    read_manifest,
    shown,
    write_manifest,
    write_text,
)

__all__ = [
    "MANIFEST",
    "OutputError",
    "atomic_write",
    "check_replaceable",
    "claim_file",
    "claim_folder",
    "lock_folder",
    "make_folder",
    "open_append",
    "read_manifest",
    "recover",
    "remove_owned",
    "seal",
    "stage",
    "swap_in",
    "whole_folder_target",
    "write_text",
]

#: ``renameat2`` flag and "relative to the current folder" (Linux ``<fcntl.h>``).
RENAME_EXCHANGE = 2
AT_FDCWD = -100
#: Errors meaning "this system or filesystem cannot exchange": fall back to two renames.
NO_EXCHANGE = {errno.EINVAL, errno.ENOSYS, errno.ENOTSUP, errno.EOPNOTSUPP}


def whole_folder_target(out: Path | str) -> Path:
    """The real folder ``--out`` names, for a command that replaces it as a whole.

    Links are resolved (the folder they point to is replaced, not the link).

    Parameters
    ----------
    out : Path or str
        ``--out`` as the user gave it.

    Returns
    -------
    Path
        The absolute path of ``out`` with every link resolved.

    Raises
    ------
    OutputError
        If ``out`` is the root, the current folder or one holding it (replacing
        it would pull the folder from under the shell).
    """
    target = Path(os.path.realpath(out))
    cwd = Path(os.path.realpath(os.getcwd()))
    if target == cwd or target in cwd.parents:
        raise OutputError(
            f"--out {out}: is the current folder or holds it, and the report replaces its "
            "folder as a whole; choose a new subfolder, e.g. --out out/report"
        )
    return target


def _files(folder: Path) -> list[str]:
    """Every file and link under ``folder`` (relative, ``/``-separated), bookkeeping excluded."""
    names = []
    for root, dirs, files in os.walk(folder):
        base = Path(root).relative_to(folder)
        names += [(base / n).as_posix() for n in files]
        names += [(base / d).as_posix() for d in dirs if os.path.islink(Path(root) / d)]
    return sorted(n for n in names if n not in BOOKKEEPING)


def _top(files: list[str]) -> str:
    """The first few top-level entries ``files`` lie in, for a message."""
    return shown(sorted({f.split("/")[0] for f in files}))


def check_replaceable(target: Path, out: Path | str, command: str) -> None:
    """Refuse unless ``target`` may be replaced as a whole by ``command``'s new output.

    Allowed: ``target`` missing, an empty folder (empty subfolders included), or
    a folder whose manifest names ``command`` and lists every file in it.

    Parameters
    ----------
    target : Path
        The folder to be replaced (:func:`whole_folder_target` of ``out``).
    out : Path or str
        ``--out`` as the user gave it, for messages.
    command : str
        The subcommand whose output replaces it (``"report"``).

    Raises
    ------
    OutputError
        Naming ``out`` (as the user gave it) and what is in the way.
    """
    if not os.path.lexists(target):
        return
    if not target.is_dir():
        raise OutputError(
            f"--out {out}: exists and is not a folder; choose another --out or remove it yourself"
        )
    try:
        files = _files(target)
    except OSError as exc:
        raise os_error(f"--out {out}", "read the folder", exc) from None
    manifest = read_manifest(target)
    if not files:
        return
    if manifest is None or manifest.command != command:
        what = (
            f"holds the output of `fuzzytrack {manifest.command}`"
            if manifest is not None and manifest.command is not None
            else f"holds files fuzzytrack {command} did not write ({_top(files)})"
        )
        raise OutputError(f"--out {out}: {what}; choose another --out or remove it yourself")
    foreign = [f for f in files if manifest.files.get(f) != command]
    if foreign:
        raise OutputError(
            f"--out {out}: holds {_top(foreign)}, which fuzzytrack {command} did not "
            "write and would delete with its old output; move it away or choose another --out"
        )


def _staging_name(target: Path, kind: str, pid: int) -> Path:
    return target.with_name(f".{target.name}.{kind}-{pid}")


def stage(target: Path, out: Path | str, command: str) -> Path:
    """A new temporary folder ``.NAME.tmp-PID`` beside ``target``, marked as ``command``'s.

    A leftover of that name owned by fuzzytrack is removed first; the parent of
    ``target`` is created if missing.

    Parameters
    ----------
    target : Path
        The folder the output will replace (``NAME`` is its name).
    out : Path or str
        ``--out`` as the user gave it, for messages.
    command : str
        The subcommand the manifest names.

    Returns
    -------
    Path
        The new, empty folder (its manifest aside).

    Raises
    ------
    OutputError
        If it cannot be created or marked (naming ``out``, as the user gave it).
    """
    make_folder(target.parent, f"--out {out}")
    tmp = _staging_name(target, "tmp", os.getpid())
    try:
        remove_owned(tmp)
        tmp.mkdir()
        write_manifest(tmp, Manifest(command))
    except OSError as exc:
        remove_owned(tmp)
        raise os_error(f"--out {out}", f"create {tmp.name} beside it", exc) from None
    return tmp


def seal(folder: Path, command: str) -> None:
    """Write ``folder``'s manifest listing every file in it as ``command``'s.

    Parameters
    ----------
    folder : Path
        The staged output (from :func:`stage`), complete.
    command : str
        The subcommand the manifest names as the writer of every file.

    Raises
    ------
    OutputError
        If the manifest cannot be written.
    """
    try:
        write_manifest(folder, Manifest(command, dict.fromkeys(_files(folder), command)))
    except OSError as exc:
        raise os_error(folder, "write the manifest", exc) from None


def remove_owned(folder: Path) -> bool:
    """Delete ``folder`` if it carries fuzzytrack's manifest, or is empty; True if deleted.

    The manifest is deleted last, so a removal cut short still carries it and the
    next :func:`recover` finishes the job.  Links are removed, never followed.

    Parameters
    ----------
    folder : Path
        The folder to delete; a link or a non-folder is left alone.

    Returns
    -------
    bool
        True if ``folder`` was deleted, False if it was left (a link, missing, not a
        folder, or without the manifest and not empty).
    """
    if os.path.islink(folder) or not folder.is_dir():
        return False
    if read_manifest(folder) is None:
        try:
            folder.rmdir()
        except OSError:
            return False
        return True
    for entry in os.scandir(folder):
        if entry.name == MANIFEST:
            continue
        if entry.is_dir(follow_symlinks=False):
            shutil.rmtree(entry.path)
        else:
            os.unlink(entry.path)
    (folder / MANIFEST).unlink()
    folder.rmdir()
    return True


def _libc_renameat2():
    """libc's ``renameat2``, or None where there is none."""
    if sys.platform != "linux":
        return None
    function = getattr(ctypes.CDLL(None, use_errno=True), "renameat2", None)
    if function is not None:
        function.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p]
        function.argtypes += [ctypes.c_uint]
        function.restype = ctypes.c_int
    return function


def exchange(a: Path, b: Path) -> bool:
    """Exchange the folders ``a`` and ``b`` in one atomic step; False where unsupported.

    Raises
    ------
    OSError
        On any other failure (nothing was changed).
    """
    renameat2 = _libc_renameat2()
    if renameat2 is None:
        return False
    if renameat2(AT_FDCWD, os.fsencode(a), AT_FDCWD, os.fsencode(b), RENAME_EXCHANGE) == 0:
        return True
    code = ctypes.get_errno()
    if code in NO_EXCHANGE:
        return False
    raise OSError(code, os.strerror(code), str(b))


def swap_in(new: Path, target: Path, out: Path | str) -> None:
    """Put the sealed folder ``new`` at ``target``, replacing (and deleting) the old output.

    Parameters
    ----------
    new : Path
        The complete new output (from :func:`stage`, sealed), beside ``target``.
    target : Path
        Destination; missing, or checked with :func:`check_replaceable`.
    out : path
        ``--out`` as the user gave it, for messages.

    Raises
    ------
    OutputError
        If the folder cannot be moved; ``target`` then holds the old output.
    """
    try:
        if not os.path.lexists(target):
            os.rename(new, target)
            return
        if exchange(new, target):
            old = new  # the old output, now at the temporary name
        else:
            old = _staging_name(target, "old", os.getpid())
            os.rename(target, old)
            try:
                os.rename(new, target)
            except BaseException:
                os.rename(old, target)
                raise
    except OSError as exc:
        raise os_error(f"--out {out}", "move the new output into place", exc) from None
    try:
        remove_owned(old)
    except OSError:
        pass  # the new output is in place; the next run's recover() removes the old one


def _alive(pid: int) -> bool:
    """Whether process ``pid`` runs (this process's own id counts as a dead earlier run)."""
    if pid == os.getpid():
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def _leftovers(target: Path) -> list[tuple[str, Path]]:
    """(kind, path) of ``.NAME.tmp-PID`` / ``.NAME.old-PID`` beside ``target`` of dead runs."""
    pattern = re.compile(rf"\.{re.escape(target.name)}\.(tmp|old)-(\d+)")
    found = []
    for entry in sorted(os.listdir(target.parent)):
        match = pattern.fullmatch(entry)
        if match and not _alive(int(match.group(2))):
            found.append((match.group(1), target.parent / entry))
    return found


def recover(target: Path, out: Path | str) -> str | None:
    """Clean up what killed runs left beside ``target``; one line saying what was done.

    If ``target`` is missing and a killed run left the old output aside
    (``.NAME.old-PID``), it is put back; every other leftover carrying
    fuzzytrack's manifest (or empty) is deleted.  Leftovers of running processes
    and folders without the manifest are not touched.

    Parameters
    ----------
    target : Path
        The output folder whose ``.NAME.tmp-PID`` / ``.NAME.old-PID`` siblings are
        looked for.
    out : Path or str
        ``--out`` as the user gave it, for the message and errors.

    Returns
    -------
    str or None
        What was restored and removed, or None if there was nothing to do.

    Raises
    ------
    OutputError
        If a leftover cannot be moved or removed.
    """
    if not target.parent.is_dir():
        return None
    try:
        found = _leftovers(target)
        restored = None
        if not os.path.lexists(target):
            olds = [p for kind, p in found if kind == "old" and read_manifest(p) is not None]
            if olds:
                restored = max(olds, key=lambda p: p.stat().st_mtime)
                os.rename(restored, target)
        removed = [p.name for _, p in found if p != restored and remove_owned(p)]
    except OSError as exc:
        raise os_error(f"--out {out}", "clean up what an interrupted run left", exc) from None
    parts = []
    if restored is not None:
        parts.append(f"restored {out} from {restored.name}")
    if removed:
        parts.append(f"removed {', '.join(removed)}")
    if not parts:
        return None
    return "; ".join(parts) + f" (left beside {out} by an interrupted run)"
