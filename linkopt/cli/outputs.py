"""Output files of the commands: checked before any work starts, written with one line on failure.

`check_output` refuses, before the work, an output that names a folder, one whose folder is not
a folder, cannot be written (read-only, no permission) or sits on a full disk. `write_output`
writes atomically (`linkopt.atomic.write_atomic`) and turns a failure that still happens
(the disk filled up meanwhile) into one message naming the file and the flag: exit 2, never a
traceback, the old file (if any) left as it was.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from ..atomic import existing_ancestor, write_atomic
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


def check_folder(folder: Path, flag: str) -> None:
    """Before any work: ``folder`` is a folder or can be made one, writable, with space left."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise flag_error(f"{folder} is a file, not a folder; name a folder", flag)
    base = folder if folder.exists() else _existing_folder(folder)
    if not base.is_dir():
        raise flag_error(f"cannot make the folder {folder}: {base} is a file", flag)
    _writable(base, flag)


def check_output(path: Path, flag: str, example: str = "NAME.png") -> None:
    """Before any work: ``path`` names a file (not a folder) whose folder can be written."""
    path = Path(path)
    if path.is_dir():
        raise flag_error(f"{path} is a folder; name a file in it, e.g. {path / example}", flag)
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
