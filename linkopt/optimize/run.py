"""The run folder of an optimization: default paths, checkpoint and history, resume/force policy,
and the optimized design file (its header and description), all written atomically.

``NAME.yaml`` is optimized into ``NAME.optimized.yaml`` with its run in ``NAME.optimized.run/``:
``history.csv`` (one row per iteration) and ``checkpoint.json`` (JSON of the PSO state, warm
starts, history, initial and best designs; written after each iteration) from which
`optimize_design(..., resume=True)` continues with the same result as an uninterrupted run
(after `linkopt.optimize.checkpoint` has checked it is the same problem). Beside them the
manifest ``.linkopt-run.json`` (the files linkopt wrote there, the resolved configuration, the
command lines) and, while a run is alive, its ``.lock`` (`linkopt.optimize.folder`: starting
over removes only what the manifest lists; a second run on the same folder or output is refused).

Conflicts raise `RunFolderError` (a `MechanismError`); its ``reason`` says which, so a front end
can add how to resolve it in its own terms.
"""

from __future__ import annotations

import csv
import datetime
import json
import signal
from contextlib import contextmanager
from dataclasses import dataclass, field, replace
from io import StringIO
from pathlib import Path
from typing import Callable, Iterator

from ..version import __version__
from ..atomic import check_name, file_kind, read_regular, write_atomic
from ..analysis import describe_certificate
from ..model import Mechanism
from ..runconfig import RunConfig
from .folder import (
    LOCK,
    RUN_FILES,
    Lock,
    RunFolderError,
    acquire_lock,
    add_to_manifest,
    check_run_folder,
    clear_run_folder,
    output_lock_path,
    probe_writable,
    record_output,
    write_manifest,
    wrote_output,
)

__all__ = ["CHECKPOINT", "HISTORY", "RunFolder", "RunWriteError", "default_output", "default_run_dir",
           "prepare_run", "read_checkpoint", "write_run_files", "history_csv", "sigterm_as_interrupt",
           "optimized_header", "optimized_description", "write_optimized", "write_design", "DesignWritten"]

CHECKPOINT, HISTORY = RUN_FILES


@dataclass(frozen=True)
class RunFolder:
    """Where one optimization writes: the optimized design and the folder of its run, with the
    locks this process holds on both until `release` (or the end of a ``with`` block)."""

    output: Path
    run_dir: Path
    locks: tuple[Lock, ...] = field(default=(), compare=False, repr=False)

    @property
    def checkpoint(self) -> Path:
        return self.run_dir / CHECKPOINT

    def release(self) -> None:
        """Give up the locks (every exit path of a run must)."""
        for lock in self.locks:
            lock.release()

    def record(self, *paths: Path) -> None:
        """Add files written into the run folder (plots, a design) to its manifest."""
        add_to_manifest(self.run_dir, *paths)

    def __enter__(self) -> RunFolder:
        return self

    def __exit__(self, *exc) -> None:
        self.release()


def default_output(file: Path) -> Path:
    """``NAME.optimized.yaml`` beside ``NAME.yaml`` (or ``NAME.yml``)."""
    return file.with_name(file.name.removesuffix(".yaml").removesuffix(".yml") + ".optimized.yaml")


def default_run_dir(output: Path) -> Path:
    """``OUT.run`` beside the output ``OUT.yaml``."""
    return output.with_name(output.name.removesuffix(".yaml") + ".run")


def _path_error(e: OSError, path: Path, flag_reason: str = "bad_name") -> RunFolderError:
    return RunFolderError(flag_reason, f"cannot use this path: {e.strerror or e}", file=str(path))


def _check_paths(file: Path, output: Path | None, run_dir: Path | None, resume: bool, force: bool,
                 writes: tuple[str, ...] = ()) -> RunFolder:
    """The paths of the run, checked before anything is created."""
    out_path = output if output is not None else default_output(file)
    run = RunFolder(out_path, run_dir if run_dir is not None else default_run_dir(out_path))
    for path in (run.output, run.run_dir, output_lock_path(run.output)):
        try:
            check_name(path)
        except OSError as e:
            raise _path_error(e, path) from None
    try:
        return _check_kinds(file, run, output is not None, resume, force, writes)
    except OSError as e:  # a path that cannot even be looked up (no permission on a folder on the way)
        raise _path_error(e, Path(e.filename or run.output), "not_writable") from None


def _check_kinds(file: Path, run: RunFolder, named: bool, resume: bool, force: bool, writes: tuple[str, ...]) -> RunFolder:
    """What the output and the run folder are: a regular file (or nothing) and a folder (or nothing)
    whose run files are linkopt's (`check_run_folder`); an existing output replaced only if asked
    (``force``), if it is the input named with -o, or on resume if it is the design this run folder's
    run wrote and nobody changed since."""
    out_path = run.output
    if run.run_dir.is_dir():
        check_run_folder(run.run_dir, writes)
    if not named and out_path.resolve() == file.resolve():
        raise RunFolderError("output_is_input", "the default output would overwrite the input", file=str(file))
    if out_path.is_dir():
        raise RunFolderError("output_is_folder", "is a folder, not a file to write the design to",
                             file=str(out_path))
    if out_path.exists() and not out_path.resolve().is_file():
        mode = out_path.resolve().stat().st_mode
        raise RunFolderError("output_not_a_file", f"is {file_kind(mode)}, not a regular file; linkopt writes a design "
                             "only to a regular file or a new path, even with --force", file=str(out_path))
    if run.run_dir.exists() and not run.run_dir.is_dir():
        raise RunFolderError("run_dir_is_file", "is a file, not a folder for the run",
                             file=str(run.run_dir))
    theirs = out_path.exists() and not (force or named and out_path.resolve() == file.resolve())
    if theirs and resume and run.run_dir.is_dir() and wrote_output(run.run_dir, out_path):
        theirs = False  # the design this run wrote before it was interrupted
    if theirs:
        why = " and is not the design this run wrote (or it changed since)" if resume else ""
        raise RunFolderError("output_exists", f"{out_path} exists{why}", file=str(out_path))
    if resume and not run.checkpoint.exists():
        raise RunFolderError("nothing_to_resume", f"nothing to resume: no checkpoint in {run.run_dir}",
                             file=str(run.run_dir))
    return run


def prepare_run(file: Path, output: Path | None = None, run_dir: Path | None = None, *,
                resume: bool = False, force: bool = False, config: RunConfig | None = None,
                command: str | None = None, writes: tuple[str, ...] = ()) -> RunFolder:
    """The run of optimizing ``file``: its paths checked, the output's folder and the run folder
    checked writable, both locked (see `linkopt.optimize.folder`), the run folder created or
    started over, its manifest written (with ``config``, the resolved configuration, and
    ``command``, the command line). An existing output is kept unless ``force`` (or it is the
    input, named explicitly; or, on ``resume``, the design this run folder's run wrote, unchanged);
    a folder holding a checkpoint is continued with ``resume`` or started over with ``force`` (only
    linkopt's own files removed); a folder holding files of the run's names (`RUN_FILES`, ``writes``:
    the other files this run will write there) that linkopt did not write is refused. Release the
    returned run's locks when done (``with prepare_run(...) as run:``)."""
    run = _check_paths(Path(file), output, run_dir, resume, force, writes)
    rdir = run.run_dir
    probe_writable(run.output.parent)
    created = not rdir.exists()
    try:
        rdir.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise RunFolderError("not_writable", f"cannot create the run folder ({e.strerror or e})",
                             file=str(rdir)) from None
    locks: list[Lock] = []
    try:
        probe_writable(rdir)
        locks.append(acquire_lock(rdir / LOCK, f"the run folder {rdir}"))
        locks.append(acquire_lock(output_lock_path(run.output), f"the output {run.output}"))
        outputs = None
        if run.checkpoint.exists() and not resume:
            if not force:
                raise RunFolderError("checkpoint_exists", f"{rdir} holds a checkpoint of an earlier run", file=str(rdir))
            check_run_folder(rdir)
            created_before, outputs = clear_run_folder(rdir, keep=tuple(lock.path.name for lock in locks
                                                                        if lock.path.parent.resolve() == rdir.resolve()))
            created = created_before or created
        check_run_folder(rdir, writes)
        write_manifest(rdir, created, config=None if config is None else config.as_dict(), command=command,
                       outputs=outputs)
    except BaseException:
        for lock in locks:
            lock.release()
        if created and rdir.is_dir() and not any(rdir.iterdir()):
            rdir.rmdir()
        raise
    return replace(run, locks=tuple(locks))


def read_checkpoint(path: Path) -> dict:
    """The state saved by `write_run_files` (a regular file only: a FIFO is refused, never read)."""
    return json.loads(read_regular(path).decode("utf-8"))


def history_csv(rows: list[dict]) -> str:
    """The history rows as CSV (header from the first row; empty without rows)."""
    buf = StringIO()
    if rows:
        w = csv.DictWriter(buf, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return buf.getvalue()


class RunWriteError(OSError):
    """A run file could not be written (disk full, folder gone); ``filename`` names it."""


def write_run_files(run_dir: Path, history: list[dict], state: dict) -> None:
    """``history.csv``, then ``checkpoint.json`` holding ``state``, each written atomically
    (`RunWriteError` naming the file if that fails: the previous checkpoint is then intact)."""
    for path, text in ((run_dir / HISTORY, history_csv(history)), (run_dir / CHECKPOINT, json.dumps(state))):
        try:
            write_atomic(path, text)
        except OSError as e:
            raise RunWriteError(e.errno, e.strerror or str(e), str(path)) from e


def _raise_interrupt(signum, frame):
    raise KeyboardInterrupt


@contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """A batch system's stop (SIGTERM) ends the run like Ctrl-C, the best design kept; the
    previous handler is put back after. Main thread only."""
    old_term = signal.signal(signal.SIGTERM, _raise_interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, old_term)


def optimized_header(file: Path, res) -> str:
    """The comment block at the top of an optimized design (``res``: an `OptimizeResult`)."""
    return (f"Optimized by linkopt {__version__} from {file} (seed {res.seed}) on "
            f"{datetime.datetime.now().astimezone().isoformat(timespec='seconds')}.\n"
            f"f_design {res.initial.get('f_design', float('nan')):.6g} -> {res.f_design:.6g} "
            f"({', '.join(f'{name} {value:.3g}' for name, value in res.parts.items())}); "
            f"{_verdict(res)}; {res.iterations} iterations, {res.evaluations} evaluations, "
            f"{res.seconds:.0f} s.\n"
            "singularity: holds the initial design's reference length and alpha_minus."
            + _certificate_line(res))


def _uncertified(res) -> str | None:
    """Why a design with a tolerance that passes nominally has no certificate ("": it has one, or fails)."""
    if getattr(res, "certificate", None) is not None or res.mech.tolerance is None or not getattr(res, "nominal", False):
        return None
    if getattr(res, "certificate_interrupted", False):
        return "its tolerance certificate was interrupted"
    if res.status == 2:
        return "the run was interrupted before its tolerance certificate"
    return f"the run stopped before its tolerance certificate ({res.message})"


def _verdict(res) -> str:
    """The header's verdict: passes, does NOT pass, or passes nominally with the certificate not made."""
    why = _uncertified(res)
    if why is not None:
        return f"passes nominally, but {why}: run linkopt check --tolerance on it"
    return "passes" if res.success else "does NOT pass"


def _certificate_line(res) -> str:
    """The header's line on the certificate of a design with a tolerance ("" without one)."""
    cert = getattr(res, "certificate", None)
    return "" if cert is None else f"\ntolerance certificate (linkopt check --tolerance): {describe_certificate(cert, res.mech)}."


def optimized_description(file: Path, res) -> str:
    """The optimized file's description: what it is, then the initial design's own words."""
    cert = getattr(res, "certificate", None)
    verdict = "passes linkopt check" if res.success else "does NOT pass linkopt check yet"
    if cert is not None:
        verdict = ("passes linkopt check --tolerance (at its fabrication tolerance)" if res.success else
                   "does NOT pass linkopt check --tolerance (at its fabrication tolerance) yet")
    why = _uncertified(res)
    if why is not None:
        verdict = f"passes linkopt check, but {why}: run linkopt check --tolerance on it"
    first = (f"The design of {file}, optimized by linkopt ({res.iterations} iterations); it {verdict}. "
             "What follows describes the initial design.")
    return first + ("\n" + res.mech.description if res.mech.description else "")


def write_optimized(path: Path, res, origin: Path, dump: Callable[[Mechanism, str], str], note: str = "", *,
                    exclusive: bool = False) -> Mechanism:
    """Write ``res``'s best design (optimized from the file ``origin``) to ``path`` atomically, with
    its header (plus ``note``) and description; ``dump(mech, header)``: the YAML writer
    (`linkopt.io.dump_mechanism`); ``exclusive``: only if no file ``path`` exists (`FileExistsError`).
    Returns the design written."""
    header = optimized_header(origin, res) + note
    best = replace(res.mech, source=str(path), description=optimized_description(origin, res))
    write_atomic(path, dump(best, header), exclusive=exclusive)
    return best


@dataclass(frozen=True)
class DesignWritten:
    """What `write_design` did: the design, where it went (None: nowhere), the output's error (None:
    written there) and, if the fallback into the run folder failed too, its error."""

    best: Mechanism
    path: Path | None
    error: OSError | None = None
    fallback_error: OSError | None = None

    def problem(self, run: RunFolder) -> str:
        """One line on what went wrong ("" if the design is at the output): written into the run folder
        instead, or nowhere (the checkpoint is kept)."""
        if self.error is None:
            return ""
        first = f"{run.output}: cannot write the design ({self.error.strerror or self.error})"
        if self.path is not None:
            return f"{first}; wrote it to {self.path} instead (the checkpoint is kept in {run.run_dir})"
        e = self.fallback_error
        return (f"{first}, nor into {run.run_dir} ({e.strerror or e}); the checkpoint is kept: make room and run "
                "again with --resume to write it")


def _fallback_names(run: RunFolder):
    """``OUT.yaml`` in the run folder, then ``OUT-1.yaml``, ``OUT-2.yaml``, …: names to try."""
    name = run.output.name
    stem, dot, suffix = name.rpartition(".") if "." in name else (name, "", "")
    yield run.run_dir / name
    for i in range(1, 1000):
        yield run.run_dir / f"{stem}-{i}{dot}{suffix}"


def write_design(run: RunFolder, res, origin: Path, dump: Callable[[Mechanism, str], str]) -> DesignWritten:
    """The optimized design into ``run.output`` (recorded in the run's manifest as written by it), or,
    if that fails (disk full, read-only), into the run folder under a name nothing has yet (never over
    an existing file, the input or a file of the user's; listed in the manifest, since linkopt created
    it)."""
    try:
        best = write_optimized(run.output, res, origin, dump)
    except OSError as e:
        first = e
    else:
        try:
            record_output(run.run_dir, run.output)
        except OSError:
            pass  # the design is written; a resume would then need --force to replace it
        return DesignWritten(best, run.output)
    for fallback in _fallback_names(run):
        try:
            best = write_optimized(fallback, res, origin, dump, exclusive=True)
        except FileExistsError:
            continue
        except OSError as e:
            return DesignWritten(res.mech, None, first, e)
        try:
            run.record(fallback)
        except OSError:
            pass
        return DesignWritten(best, fallback, first)
    return DesignWritten(res.mech, None, first, FileExistsError(17, "every fallback name is taken"))
