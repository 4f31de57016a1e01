"""Output files of the commands: checked before any work starts, written with one line on failure.

`check_output` refuses, before the work, an output that names a folder, one that exists and is
not a regular file (a device node such as /dev/null, a FIFO, a socket: refused even with --force),
a name longer than its file system takes, one whose folder is not a folder, cannot be written
(read-only, no permission) or sits on a full disk; any other failure to look the path up is one
line too. `write_output` writes atomically (`linkopt.atomic.write_atomic`; an output that is a
symbolic link is written through) and turns a failure that still happens (the disk filled up
meanwhile) into one message naming the file and the flag: exit 2, never a traceback, the old file
(if any) left as it was.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from ..atomic import check_name, existing_ancestor, file_kind, write_atomic
from ..atomic import (
    probe_writable as _probe,  # a name of its own here: tests replace it
)
from .app import flag_error

__all__ = ["check_output", "check_folder", "write_output", "MIN_FREE"]

#: refuse an output folder whose disk has less free space than this (bytes)
MIN_FREE = 1 << 20


def _existing_folder(path: Path) -> Path:
    """The nearest existing ancestor of ``path``'s folder (what write_atomic's mkdir starts from)."""
    return existing_ancestor(path.absolute().parent)


def _writable(base: Path, flag: str) -> None:
    try:
        _probe(base)
        free = shutil.disk_usage(base).free
    except OSError as e:
        raise flag_error(f"cannot write into {base}: {e.strerror or e}; name another place with {flag}", flag) from None
    if free < MIN_FREE:
        raise flag_error(f"cannot write into {base}: its disk is full ({free} bytes free); free some space or name "
                         f"another place with {flag}", flag)


def _looked_up(check, path: Path, flag: str) -> None:
    """``check(path, flag)``, an `OSError` on the way (a name too long, a folder that cannot be searched)
    being one line naming the flag."""
    try:
        check_name(path)
        check(Path(path), flag)
    except OSError as e:
        raise flag_error(f"cannot write {_shown(path)}: {e.strerror or e}; name another place", flag) from None


def _shown(path: Path) -> str:
    """``path`` for a message: whole, or its ends around "…" when it is very long."""
    text = str(path)
    return text if len(text) <= 120 else text[:60] + "…" + text[-40:]


def check_folder(folder: Path, flag: str) -> None:
    """Before any work: ``folder`` is a folder or can be made one, writable, with space left."""
    _looked_up(_check_folder, folder, flag)


def _check_folder(folder: Path, flag: str) -> None:
    if folder.exists() and not folder.is_dir():
        raise flag_error(f"{folder} is a file, not a folder; name a folder", flag)
    base = folder if folder.exists() else _existing_folder(folder)
    if not base.is_dir():
        raise flag_error(f"cannot make the folder {folder}: {base} is a file", flag)
    _writable(base, flag)


def check_output(path: Path, flag: str, example: str = "NAME.png") -> None:
    """Before any work: ``path`` names a regular file or a new one (not a folder, a device, a FIFO) whose
    folder can be written."""
    _looked_up(lambda p, f: _check_output(p, f, example), path, flag)


def _check_output(path: Path, flag: str, example: str) -> None:
    if path.is_dir():
        raise flag_error(f"{path} is a folder; name a file in it, e.g. {path / example}", flag)
    if path.exists() and not path.resolve().is_file():
        raise flag_error(f"{path} is {file_kind(path.resolve().stat().st_mode)}, not a regular file; linkopt writes "
                         "only regular files (or a new path), even with --force: name another file", flag)
    base = _existing_folder(path)
    if not base.is_dir():
        raise flag_error(f"cannot write {path}: {base} is a file, not a folder", flag)
    _writable(base, flag)


def write_output(path: Path, data: str | bytes, flag: str) -> None:
    """`write_atomic`, a failure being one `MechanismError` naming ``path`` and ``flag`` (exit 2)."""
    try:
        write_atomic(path, data)
    except OSError as e:
        raise flag_error(f"cannot write {path}: {e.strerror or e}; nothing was written (free some space, or name "
                         f"another file with {flag})", flag) from None
