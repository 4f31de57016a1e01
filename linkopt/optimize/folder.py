"""What keeps a run folder safe: its manifest (the files linkopt wrote there), its lock, and the
writability probe made before any work starts.

``.linkopt-run.json`` (the manifest) names the linkopt version, when the folder was first used,
whether linkopt created the folder, every file a run wrote into it, the resolved configuration
of the run and the command lines that started and resumed it (as a front end passes them). Starting over
(``force``) removes only those files (and the manifest), never the folder and never a file it
does not list: a folder holding anything else is refused, naming the unknown files. A run
folder of an older linkopt (no manifest) may be started over only when it holds nothing but
``checkpoint.json`` and ``history.csv``. Before a run writes into a folder (`check_run_folder`),
each file it would write there must be absent or listed (a ``history.csv`` of the user's is
refused, never overwritten) and a regular file (a FIFO is never opened). The manifest also records
the outputs a run wrote (resolved path and digest), so a resumed run replaces only its own,
unchanged design.

``.lock`` is held by ``flock`` (POSIX): the kernel drops it when its process dies, so a stale lock
is taken over atomically, by exactly one of any number of contenders; its text (JSON: PID, host,
start time) names the holder in the others' messages, and a lock of an older linkopt (which did not
``flock``) still counts while its PID lives. A file of that name that is not a lock linkopt wrote
(not that JSON) is left alone and refused. A lock is also taken beside the output (``.NAME.lock``,
beside the file a symbolic link names), so two runs writing one design are refused whatever their
run folders and whatever name they give it.
"""

from __future__ import annotations

import datetime
import hashlib
import json
import os
import socket
import stat
from dataclasses import dataclass
from pathlib import Path

try:  # POSIX: the kernel's advisory lock (released when its holder dies)
    import fcntl
except ImportError:  # pragma: no cover - Windows: the PID in the file alone
    fcntl = None

from ..version import __version__
from ..atomic import NAME_MAX, TEMP_PREFIX, existing_ancestor, file_kind, read_regular, write_atomic
from ..atomic import probe_writable as atomic_probe
from ..errors import MechanismError

__all__ = ["MANIFEST", "LOCK", "RUN_FILES", "RunFolderError", "Lock", "acquire_lock", "probe_writable",
           "clear_run_folder", "write_manifest", "add_to_manifest", "output_lock_path", "check_run_folder",
           "record_output", "wrote_output"]

MANIFEST = ".linkopt-run.json"
LOCK = ".lock"
#: the files every run writes into its folder (in the manifest from the start)
RUN_FILES = ("checkpoint.json", "history.csv")
_LEGACY = frozenset(RUN_FILES)  # all that a run folder of an older linkopt held


class RunFolderError(MechanismError):
    """The output or run folder conflicts with the request. ``reason``: ``"output_is_input"``,
    ``"output_exists"``, ``"output_is_folder"``, ``"output_not_a_file"``, ``"run_dir_is_file"``,
    ``"not_writable"``, ``"bad_name"``, ``"locked"``, ``"foreign_lock"``, ``"not_a_file"``,
    ``"checkpoint_exists"``, ``"unknown_files"``, ``"nothing_to_resume"`` (and the
    checkpoint's: ``"checkpoint_corrupt"``, ``"checkpoint_old"``, ``"checkpoint_changed"``)."""

    def __init__(self, reason: str, message: str, *, file: str):
        self.reason = reason
        super().__init__(message, file=file)


def _now() -> str:
    return datetime.datetime.now().astimezone().isoformat(timespec="seconds")


@dataclass
class Lock:
    """A lock held by this process: the lock file open (and ``flock``ed) as ``fd``; `release` removes
    the file and closes it. Failing to remove it (a folder remounted read-only) is harmless: once
    closed, nobody holds it, and the next run takes the stale file over."""

    path: Path
    fd: int | None = None

    def release(self) -> None:
        if self.fd is None:
            return
        try:
            if _same_file(self.fd, self.path):
                self.path.unlink()
        except OSError:
            pass  # read-only, gone: stale from now on
        finally:
            try:
                os.close(self.fd)
            except OSError:
                pass
            self.fd = None


def _same_file(fd: int, path: Path) -> bool:
    """Whether ``path`` still names the file open as ``fd``."""
    try:
        a, b = os.fstat(fd), os.stat(path, follow_symlinks=False)
    except FileNotFoundError:
        return False
    return (a.st_dev, a.st_ino) == (b.st_dev, b.st_ino)


def _holder(text: str) -> dict | None:
    """The holder a lock's text names ({} while it is being written: empty), None if the text is not a
    lock linkopt writes (someone else's file)."""
    if not text.strip():
        return {}
    try:
        data = json.loads(text)
    except ValueError:
        return None
    if not isinstance(data, dict) or not isinstance(data.get("pid"), int) or not isinstance(data.get("host"), str):
        return None
    return data


def _read_fd(fd: int) -> str:
    os.lseek(fd, 0, os.SEEK_SET)
    return os.read(fd, 1 << 16).decode("utf-8", "replace")


def _alive(holder: dict) -> bool:
    """Whether the lock ``holder`` names a live process (a run of an older linkopt, which did not
    ``flock``, holds its lock by its PID alone)."""
    pid, host = holder.get("pid"), holder.get("host")
    if not isinstance(pid, int) or not isinstance(host, str):
        return False
    if host != socket.gethostname():
        return True  # cannot tell: assume it runs
    if pid == os.getpid():  # with flock: this process got it, so none of its locks holds it (one left behind)
        return fcntl is None
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return pid > 0
    return True


def _refuse_locked(path: Path, what: str, holder: dict | None) -> RunFolderError:
    who = (f"PID {holder['pid']} on {holder['host']}, since {holder.get('started', '?')}"
           if holder and isinstance(holder.get("pid"), int) else "a run starting now")
    return RunFolderError("locked", f"{what} is in use by another linkopt run ({who}); wait for it to end (if no "
                          f"such run is alive, remove {path})", file=str(path))


def _open_lock(path: Path) -> tuple[int, bool]:
    """(descriptor, created) of the lock file; `RunFolderError` if ``path`` is not a regular file."""
    flags = os.O_RDWR | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
    try:
        return os.open(path, flags | os.O_CREAT | os.O_EXCL, 0o644), True
    except FileExistsError:
        pass
    try:
        fd = os.open(path, flags)
    except FileNotFoundError:
        return -1, False  # its holder just released it: try again
    except OSError as e:  # a symbolic link (ELOOP), a folder, no permission
        raise RunFolderError("foreign_lock", f"cannot open the lock file ({e.strerror or e}); it is not a lock "
                             "linkopt wrote: linkopt leaves it alone", file=str(path)) from None
    mode = os.fstat(fd).st_mode
    if not stat.S_ISREG(mode):
        os.close(fd)
        raise RunFolderError("foreign_lock", f"is {file_kind(mode)}, not a lock linkopt wrote: linkopt leaves it "
                             "alone", file=str(path))
    return fd, False


def acquire_lock(path: Path, what: str) -> Lock:
    """Take the lock ``path`` for ``what`` (e.g. "the run folder F"); a live holder → `RunFolderError`
    ``"locked"``; a file there that is not a linkopt lock → ``"foreign_lock"`` (it is left as it was).

    The lock is an ``flock`` on the file (released by the kernel when its holder dies, so a stale lock
    is taken over atomically: of any number of processes, exactly one gets it); the file's text
    (PID, host, start time) only names the holder in the others' messages."""
    text = json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "started": _now(),
                       "linkopt": __version__})
    for _ in range(20):
        fd, created = _open_lock(path)
        if fd < 0:
            continue
        try:
            if fcntl is not None:
                try:
                    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    raise _refuse_locked(path, what, _holder(_read_fd(fd))) from None
            if not _same_file(fd, path):  # released (removed) between our open and our flock
                os.close(fd)
                continue
            if not created:
                holder = _holder(_read_fd(fd))
                if holder is None:
                    raise RunFolderError("foreign_lock", "is not a lock linkopt wrote (not its JSON of a PID and "
                                         "host); linkopt leaves it alone: remove it if it is yours and not needed, "
                                         "or choose another place", file=str(path))
                if _alive(holder):
                    raise _refuse_locked(path, what, holder)
            os.ftruncate(fd, 0)
            os.pwrite(fd, text.encode("utf-8"), 0)
            return Lock(path, fd)
        except BaseException:
            try:
                os.close(fd)
            except OSError:
                pass
            raise
    raise RunFolderError("locked", f"{what}: cannot take the lock {path}", file=str(path))


def output_lock_path(output: Path) -> Path:
    """The lock taken beside an output while a run may write it: beside the file it resolves to (through
    symbolic links), so that two runs writing one file through different names are refused; a name
    too long to prefix is shortened, with a digest of the whole."""
    real = Path(os.path.realpath(output))
    name = f".{real.name}.lock"
    if len(os.fsencode(name)) > NAME_MAX:
        digest = hashlib.sha256(os.fsencode(real.name)).hexdigest()[:16]
        name = f".{os.fsencode(real.name)[:NAME_MAX - 40].decode('utf-8', 'ignore')}-{digest}.lock"
    return real.with_name(name)


def probe_writable(folder: Path) -> None:
    """Create and remove a file in ``folder`` (or, if it does not exist yet, its nearest existing
    parent); `RunFolderError` ``"not_writable"`` if that fails."""
    here = existing_ancestor(folder)
    try:
        atomic_probe(here)
    except OSError as e:
        raise RunFolderError("not_writable", f"is not writable ({e.strerror or e})", file=str(here)) from None


def _manifest(folder: Path) -> dict | None:
    """The folder's manifest; None without one, {} for a file of that name that is not a linkopt manifest."""
    try:
        data = json.loads(read_regular(folder / MANIFEST, 1 << 24).decode("utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict) or not isinstance(data.get("files"), list):
        return {}
    return data


def _ours(name: str, listed: set) -> bool:
    """A file a run wrote: listed, the manifest or lock, or the temporary file of an atomic write."""
    if name in listed or name in (MANIFEST, LOCK) or name.startswith(".linkopt-probe-"):
        return True
    if name.startswith(TEMP_PREFIX) and name.endswith(".tmp"):
        return True
    return name.startswith(".") and name.endswith(".tmp") and any(name.startswith(f".{n}.") for n in
                                                                   listed | {MANIFEST})


def check_run_folder(folder: Path, writes: tuple[str, ...] = ()) -> None:
    """Before a run writes into ``folder``: each file it will write there (`RUN_FILES`, ``writes``, the
    manifest) is absent or linkopt's own, and a regular file; `RunFolderError` otherwise, nothing touched.

    linkopt's own: listed in the folder's manifest, or (a folder of an older linkopt, without one)
    ``checkpoint.json`` and ``history.csv`` beside a checkpoint."""
    present = set()
    for name in (MANIFEST, *RUN_FILES, *writes):
        try:
            mode = os.lstat(folder / name).st_mode
        except FileNotFoundError:
            continue
        if not stat.S_ISREG(mode):
            raise RunFolderError("not_a_file", f"is {file_kind(mode)}, not a file linkopt wrote; a run writes only "
                                 "regular files and leaves this one alone: move it away or choose another run folder",
                                 file=str(folder / name))
        present.add(name)
    manifest = _manifest(folder) if MANIFEST in present else None
    if manifest == {}:
        raise RunFolderError("unknown_files", "is not a linkopt manifest; linkopt leaves it alone: move it away or "
                             "choose another run folder", file=str(folder / MANIFEST))
    listed = set(n for n in manifest["files"] if isinstance(n, str)) if manifest else (
        set(_LEGACY) if RUN_FILES[0] in present else set())
    theirs = [n for n in (*RUN_FILES, *writes) if n in present and n not in listed]
    if theirs:
        raise RunFolderError("unknown_files", f"holds {', '.join(theirs)}, which linkopt did not write (its manifest "
                             f"does not list {'it' if len(theirs) == 1 else 'them'}); a run would overwrite "
                             f"{'it' if len(theirs) == 1 else 'them'}: move {'it' if len(theirs) == 1 else 'them'} "
                             "away or choose another run folder", file=str(folder))


def _digest(path: Path) -> str | None:
    try:
        return hashlib.sha256(read_regular(path)).hexdigest()
    except OSError:
        return None


def record_output(folder: Path, output: Path) -> None:
    """Record in ``folder``'s manifest that this run wrote ``output`` (its resolved path and a digest of
    what it holds now), so that a resumed run may replace it, and only while it is unchanged."""
    old = _manifest(folder) or {}
    outputs = dict(old["outputs"]) if isinstance(old.get("outputs"), dict) else {}
    outputs[os.path.realpath(output)] = _digest(output)
    write_manifest(folder, False, outputs=outputs)


def wrote_output(folder: Path, output: Path) -> bool:
    """Whether ``output`` is a design a run in ``folder`` wrote and nobody changed since (`record_output`)."""
    outputs = (_manifest(folder) or {}).get("outputs")
    digest = outputs.get(os.path.realpath(output)) if isinstance(outputs, dict) else None
    return digest is not None and digest == _digest(output)


def clear_run_folder(folder: Path, keep: tuple[str, ...] = ()) -> tuple[bool, dict]:
    """Remove the files an earlier run wrote into ``folder`` (the manifest's, and the manifest),
    keeping the folder and the files named in ``keep`` (this run's locks); `RunFolderError`
    ``"unknown_files"`` (nothing removed) when it holds anything else. Returns whether linkopt had
    created the folder, and the outputs its runs wrote (`record_output`: still theirs)."""
    manifest = _manifest(folder)
    files = manifest.get("files") if manifest else None
    if manifest is None:
        listed = set(_LEGACY)
    elif isinstance(files, list) and all(isinstance(n, str) and "/" not in n and n not in ("", ".", "..")
                                         for n in files):
        listed = set(files)
    else:
        raise RunFolderError("unknown_files", f"{folder / MANIFEST} is not a linkopt manifest; remove the "
                             "folder's files yourself or choose another run folder", file=str(folder))
    unknown = sorted(p.name + ("/" if p.is_dir() else "") for p in folder.iterdir()
                     if p.name not in keep and (not _ours(p.name, listed) or p.is_dir()))
    if unknown:
        shown = ", ".join(unknown[:6]) + (f" and {len(unknown) - 6} more" if len(unknown) > 6 else "")
        older = "" if manifest is not None else " (a run folder of an older linkopt, without a manifest)"
        raise RunFolderError("unknown_files", f"the run folder{older} also holds files linkopt did not write "
                             f"({shown}); starting over removes only linkopt's own files: move those away or choose "
                             "another run folder", file=str(folder.resolve()))
    for p in folder.iterdir():
        if p.name not in keep and p.name != LOCK and not p.name.startswith(".linkopt-probe-"):
            p.unlink(missing_ok=True)
    outputs = manifest.get("outputs") if manifest else None
    return (bool(manifest.get("created_folder")) if manifest else False), (outputs if isinstance(outputs, dict) else {})


def write_manifest(folder: Path, created_folder: bool, extra: tuple[str, ...] = (), *, config: dict | None = None,
                   command: str | None = None, outputs: dict | None = None) -> None:
    """The manifest of a run starting (or resuming) in ``folder``; an existing one keeps its files,
    outputs and configuration (a resumed run has the checkpoint's), ``command`` is added to its
    commands, ``outputs`` (`record_output`) replaces its record of the outputs."""
    old = _manifest(folder) or {}
    commands = [c for c in old.get("commands", []) if isinstance(c, str)] if isinstance(old.get("commands"), list) else []
    files = [n for n in old.get("files", []) if isinstance(n, str)] if isinstance(old.get("files"), list) else []
    for n in (*RUN_FILES, *extra):
        if n not in files:
            files.append(n)
    data = {"linkopt": __version__, "created": old.get("created", _now()), "updated": _now(),
            "created_folder": bool(old.get("created_folder", created_folder)), "files": files,
            "config": old.get("config", config), "commands": commands + ([command] if command is not None else []),
            "outputs": outputs if outputs is not None else (old["outputs"] if isinstance(old.get("outputs"), dict)
                                                            else {})}
    write_atomic(folder / MANIFEST, json.dumps(data, indent=1) + "\n")


def add_to_manifest(folder: Path, *paths: Path) -> None:
    """Record files a run wrote into ``folder`` beyond `RUN_FILES` (plots, a design written there)."""
    names = tuple(Path(p).name for p in paths if Path(p).parent.resolve() == folder.resolve())
    write_manifest(folder, False, names)
