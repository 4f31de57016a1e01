"""Atomic file writes: a temporary file in the same folder, fsync, then rename.

A reader (or a run interrupted mid-write) sees the old file or the new one,
never half of one. Used by io (mechanism files), the optimizer (checkpoints,
history) and plots. `probe_writable` tells, before any work, whether a folder can be
written at all.

Only regular files are written: an existing target that is anything else (a device node
such as ``/dev/null``, a FIFO, a socket) is refused with `NotRegularFileError`, whatever the
caller's ``--force``, since replacing it would replace something that is not a file of the
user's data. A target that is a symbolic link is written through (the file it names is
replaced, the link kept). ``exclusive=True`` never replaces anything: the file is linked into
place only if no file of that name exists (`FileExistsError` otherwise). `check_name` refuses,
before any work, a name longer than the file system takes.
"""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from pathlib import Path

__all__ = ["write_atomic", "existing_ancestor", "probe_writable", "NotRegularFileError", "check_name",
           "file_kind", "read_regular", "TEMP_PREFIX", "NAME_MAX"]

#: the longest file name (bytes) where the file system does not say (POSIX's usual)
NAME_MAX = 255
#: the temporary file of a name too long to prefix (`write_atomic`)
TEMP_PREFIX = ".linkopt-write."
_TEMP_ROOM = 24  # bytes a temporary name adds to the target's: "." + name + "." + 8 random + ".tmp"


class NotRegularFileError(OSError):
    """The target exists and is not a regular file (a device, a FIFO, a socket, a folder)."""


def file_kind(mode: int) -> str:
    """What a ``st_mode`` is, in words: "a regular file", "a FIFO", "a character device", …"""
    for test, name in ((stat.S_ISREG, "a regular file"), (stat.S_ISDIR, "a folder"), (stat.S_ISFIFO, "a FIFO"),
                       (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
                       (stat.S_ISSOCK, "a socket"), (stat.S_ISLNK, "a symbolic link")):
        if test(mode):
            return name
    return "not a regular file"


def _name_max(folder: Path) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError, AttributeError):
        return NAME_MAX


def check_name(path: str | os.PathLike) -> None:
    """`OSError` (ENAMETOOLONG, naming the part) if a part of ``path`` is longer than its file system
    takes (``NAME_MAX``, usually 255 bytes). Looks nothing up but the nearest existing folder."""
    path = Path(path)
    limit = _name_max(existing_ancestor(path.absolute().parent))
    for part in path.parts:
        size = len(os.fsencode(part))
        if size > limit:
            shown = part if len(part) <= 40 else part[:20] + "…" + part[-12:]
            raise OSError(errno.ENAMETOOLONG, f"the name {shown!r} is {size} bytes long, more than the {limit} "
                          "its file system takes", str(path))


def _resolve_target(path: Path) -> Path:
    """The file to replace: ``path``, or the file a symbolic link ``path`` names; refused if not regular."""
    if path.is_symlink():
        path = Path(os.path.realpath(path))
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return path
    if not stat.S_ISREG(st.st_mode):
        raise NotRegularFileError(errno.EEXIST, f"it is {file_kind(st.st_mode)}, not a regular file; linkopt writes "
                                  "only regular files", str(path))
    return path


def read_regular(path: str | os.PathLike, limit: int = 1 << 30) -> bytes:
    """The bytes of the regular file ``path`` (at most ``limit``); `NotRegularFileError` for anything else
    (a FIFO is opened without blocking and refused, never read)."""
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise NotRegularFileError(errno.EINVAL, f"it is {file_kind(mode)}, not a regular file", os.fspath(path))
        chunks, left = [], limit
        while left > 0:
            chunk = os.read(fd, min(left, 1 << 20))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
        return b"".join(chunks)
    finally:
        os.close(fd)


def write_atomic(path: str | os.PathLike, data: str | bytes, *, exclusive: bool = False) -> None:
    """Write ``data`` (text or bytes) to ``path`` atomically, creating parent folders.
    ``exclusive``: only if ``path`` does not exist (`FileExistsError`, nothing written, otherwise)."""
    path = _resolve_target(Path(path))
    path.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fits = len(os.fsencode(path.name)) + _TEMP_ROOM <= _name_max(path.parent)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}." if fits else TEMP_PREFIX, suffix=".tmp", dir=path.parent)
    try:
        # mkstemp makes the file private (0600); give it the permissions a plain open() would
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, path.stat().st_mode & 0o7777 if path.exists() and not exclusive else 0o666 & ~umask)
        with os.fdopen(fd, mode, **({} if mode == "wb" else {"encoding": "utf-8"})) as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        if exclusive:
            _link_new(tmp, path)
        else:
            os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


def _link_new(tmp: str, path: Path) -> None:
    """Put the written ``tmp`` at ``path`` only if nothing is there (a hard link fails on an existing name)."""
    try:
        os.link(tmp, path)
    except FileExistsError:
        raise
    except OSError as e:  # no hard links on this file system: an exclusive create, then the bytes
        if e.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EXDEV, errno.EMLINK):
            raise
        fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        try:
            with open(tmp, "rb") as src, os.fdopen(fd, "wb") as dst:
                dst.write(src.read())
                dst.flush()
                os.fsync(dst.fileno())
        except BaseException:
            path.unlink(missing_ok=True)  # ours: just created
            raise
    os.unlink(tmp)


def existing_ancestor(path: str | os.PathLike) -> Path:
    """``path`` if it exists, else its nearest existing ancestor (where ``mkdir -p`` would start); a
    part that cannot be looked up (a name too long, no permission) counts as missing."""
    here = Path(path)
    while here != here.parent:
        try:
            if here.exists():
                return here
        except OSError:
            pass
        here = here.parent
    return here


def probe_writable(folder: str | os.PathLike) -> None:
    """Create and remove an empty file in ``folder``: `OSError` if it cannot be written there."""
    probe = Path(folder) / f".linkopt-probe-{os.getpid()}"
    fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    os.close(fd)
    os.unlink(probe)
