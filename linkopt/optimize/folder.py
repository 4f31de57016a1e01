"""What keeps a run folder safe: its manifest (the files linkopt wrote there), its lock, and the
writability probe made before any work starts.

``.linkopt-run.json`` (the manifest) names the linkopt version, when the folder was first used,
whether linkopt created the folder, every file a run wrote into it, the resolved configuration
of the run and the command lines that started and resumed it (as a front end passes them). Starting over
(``force``) removes only those files (and the manifest), never the folder and never a file it
does not list: a folder holding anything else is refused, naming the unknown files. A run
folder of an older linkopt (no manifest) may be started over only when it holds nothing but
``checkpoint.json`` and ``history.csv``.

``.lock`` (JSON: PID, host, start time) is taken with an exclusive create; a lock whose PID is
dead on this host is stale and taken over. A lock is also taken beside the output
(``.NAME.lock``), so two runs writing one design are refused whatever their run folders.
"""

from __future__ import annotations

import datetime
import json
import os
import socket
import time
from dataclasses import dataclass
from pathlib import Path

from ..version import __version__
from ..atomic import existing_ancestor, write_atomic
from ..atomic import probe_writable as atomic_probe
from ..errors import MechanismError

__all__ = ["MANIFEST", "LOCK", "RUN_FILES", "RunFolderError", "Lock", "acquire_lock", "probe_writable",
           "clear_run_folder", "write_manifest", "add_to_manifest", "output_lock_path"]

MANIFEST = ".linkopt-run.json"
LOCK = ".lock"
#: the files every run writes into its folder (in the manifest from the start)
RUN_FILES = ("checkpoint.json", "history.csv")
_LEGACY = frozenset(RUN_FILES)  # all that a run folder of an older linkopt held
_FRESH_SECONDS = 5.0  # an unreadable lock younger than this is being written, not stale


class RunFolderError(MechanismError):
    """The output or run folder conflicts with the request. ``reason``: ``"output_is_input"``,
    ``"output_exists"``, ``"output_is_folder"``, ``"run_dir_is_file"``, ``"not_writable"``,
    ``"locked"``, ``"checkpoint_exists"``, ``"unknown_files"``, ``"nothing_to_resume"`` (and the
    checkpoint's: ``"checkpoint_corrupt"``, ``"checkpoint_old"``, ``"checkpoint_changed"``)."""

    def __init__(self, reason: str, message: str, *, file: str):
        self.reason = reason
        super().__init__(message, file=file)


def _now() -> str:
    return datetime.datetime.now().astimezone().isoformat(timespec="seconds")


@dataclass
class Lock:
    """A lock held by this process; `release` removes it (if it is still ours)."""

    path: Path

    def release(self) -> None:
        holder = _read_lock(self.path)
        if holder is not None and holder.get("pid") == os.getpid() and holder.get("host") == socket.gethostname():
            self.path.unlink(missing_ok=True)


def _read_lock(path: Path) -> dict | None:
    try:
        data = json.loads(path.read_text())
        return data if isinstance(data, dict) else {}
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return {}


def _alive(holder: dict, path: Path) -> bool:
    """Whether the lock ``holder`` (read from ``path``) belongs to a live process."""
    pid, host = holder.get("pid"), holder.get("host")
    if not isinstance(pid, int) or not isinstance(host, str):  # being written, or garbled
        try:
            return time.time() - path.stat().st_mtime < _FRESH_SECONDS
        except OSError:
            return False
    if host != socket.gethostname():
        return True  # cannot tell: assume it runs
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def acquire_lock(path: Path, what: str) -> Lock:
    """Take the lock ``path`` for ``what`` (e.g. "the run folder F"); a live holder → `RunFolderError`."""
    text = json.dumps({"pid": os.getpid(), "host": socket.gethostname(), "started": _now(),
                       "linkopt": __version__})
    for _ in range(3):
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        except FileExistsError:
            holder = _read_lock(path)
            if holder is not None and _alive(holder, path):
                who = (f"PID {holder['pid']} on {holder['host']}, since {holder.get('started', '?')}"
                       if isinstance(holder.get("pid"), int) else "a run starting now")
                raise RunFolderError("locked", f"{what} is in use by another linkopt run ({who}); wait for it to "
                                     f"end (if no such run is alive, remove {path})", file=str(path)) from None
            path.unlink(missing_ok=True)  # stale: its run died
            continue
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        return Lock(path)
    raise RunFolderError("locked", f"{what}: cannot take the lock {path}", file=str(path))


def output_lock_path(output: Path) -> Path:
    """The lock taken beside an output while a run may write it."""
    return output.with_name(f".{output.name}.lock")


def probe_writable(folder: Path) -> None:
    """Create and remove a file in ``folder`` (or, if it does not exist yet, its nearest existing
    parent); `RunFolderError` ``"not_writable"`` if that fails."""
    here = existing_ancestor(folder)
    try:
        atomic_probe(here)
    except OSError as e:
        raise RunFolderError("not_writable", f"is not writable ({e.strerror or e})", file=str(here)) from None


def _manifest(folder: Path) -> dict | None:
    try:
        data = json.loads((folder / MANIFEST).read_text())
    except FileNotFoundError:
        return None
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def _ours(name: str, listed: set) -> bool:
    """A file a run wrote: listed, the manifest or lock, or the temporary file of an atomic write."""
    if name in listed or name in (MANIFEST, LOCK) or name.startswith(".linkopt-probe-"):
        return True
    return name.startswith(".") and name.endswith(".tmp") and any(name.startswith(f".{n}.") for n in
                                                                   listed | {MANIFEST})


def clear_run_folder(folder: Path, keep: tuple[str, ...] = ()) -> bool:
    """Remove the files an earlier run wrote into ``folder`` (the manifest's, and the manifest),
    keeping the folder and the files named in ``keep`` (this run's locks); `RunFolderError`
    ``"unknown_files"`` (nothing removed) when it holds anything else. Returns whether linkopt had
    created the folder."""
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
    return bool(manifest.get("created_folder")) if manifest else False


def write_manifest(folder: Path, created_folder: bool, extra: tuple[str, ...] = (), *, config: dict | None = None,
                   command: str | None = None) -> None:
    """The manifest of a run starting (or resuming) in ``folder``; an existing one keeps its files and
    configuration (a resumed run has the checkpoint's), ``command`` is added to its commands."""
    old = _manifest(folder) or {}
    commands = [c for c in old.get("commands", []) if isinstance(c, str)] if isinstance(old.get("commands"), list) else []
    files = [n for n in old.get("files", []) if isinstance(n, str)] if isinstance(old.get("files"), list) else []
    for n in (*RUN_FILES, *extra):
        if n not in files:
            files.append(n)
    data = {"linkopt": __version__, "created": old.get("created", _now()), "updated": _now(),
            "created_folder": bool(old.get("created_folder", created_folder)), "files": files,
            "config": old.get("config", config), "commands": commands + ([command] if command is not None else [])}
    write_atomic(folder / MANIFEST, json.dumps(data, indent=1) + "\n")


def add_to_manifest(folder: Path, *paths: Path) -> None:
    """Record files a run wrote into ``folder`` beyond `RUN_FILES` (plots, a design written there)."""
    names = tuple(Path(p).name for p in paths if Path(p).parent.resolve() == folder.resolve())
    write_manifest(folder, False, names)
