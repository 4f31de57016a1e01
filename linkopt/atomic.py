"""Atomic file writes: a temporary file in the same folder, fsync, then rename.

A reader (or a run interrupted mid-write) sees the old file or the new one,
never half of one. Used by io (mechanism files), the optimizer (checkpoints,
history) and plots. `probe_writable` tells, before any work, whether a folder can be
written at all.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

__all__ = ["write_atomic", "existing_ancestor", "probe_writable"]


def write_atomic(path: str | os.PathLike, data: str | bytes) -> None:
    """Write ``data`` (text or bytes) to ``path`` atomically, creating parent folders."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        # mkstemp makes the file private (0600); give it the permissions a plain open() would
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, path.stat().st_mode & 0o7777 if path.exists() else 0o666 & ~umask)
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8"})) as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def existing_ancestor(path: str | os.PathLike) -> Path:
    """``path`` if it exists, else its nearest existing ancestor (where ``mkdir -p`` would start)."""
    here = Path(path)
    while not here.exists() and here != here.parent:
        here = here.parent
    return here


def probe_writable(folder: str | os.PathLike) -> None:
    """Create and remove an empty file in ``folder``: `OSError` if it cannot be written there."""
    probe = Path(folder) / f".linkopt-probe-{os.getpid()}"
    fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    os.close(fd)
    os.unlink(probe)
