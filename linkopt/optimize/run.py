"""The run folder of an optimization: default paths, checkpoint and history, resume/force policy,
and the optimized design file (its header and description), all written atomically.

``NAME.yaml`` is optimized into ``NAME.optimized.yaml`` with its run in ``NAME.optimized.run/``:
``history.csv`` (one row per iteration) and ``checkpoint.json`` (JSON of the PSO state, warm
starts, history, initial and best designs; written after each iteration) from which
`optimize_design(..., resume=True)` continues with the same result as an uninterrupted run.

Conflicts raise `RunFolderError` (a `MechanismError`); its ``reason`` says which, so a front end
can add how to resolve it in its own terms.
"""

from __future__ import annotations

import csv
import datetime
import json
import shutil
import signal
from contextlib import contextmanager
from dataclasses import dataclass, replace
from io import StringIO
from pathlib import Path
from typing import Callable, Iterator

from .. import __version__
from ..atomic import write_atomic
from ..errors import MechanismError
from ..model import Mechanism

__all__ = ["CHECKPOINT", "HISTORY", "RunFolder", "RunFolderError", "default_output", "default_run_dir",
           "prepare_run", "read_checkpoint", "write_run_files", "history_csv", "sigterm_as_interrupt",
           "optimized_header", "optimized_description", "write_optimized"]

CHECKPOINT = "checkpoint.json"
HISTORY = "history.csv"


class RunFolderError(MechanismError):
    """The output or run folder conflicts with the request. ``reason``: ``"output_is_input"``,
    ``"output_exists"``, ``"checkpoint_exists"`` or ``"nothing_to_resume"``."""

    def __init__(self, reason: str, message: str, *, file: str):
        self.reason = reason
        super().__init__(message, file=file)


@dataclass(frozen=True)
class RunFolder:
    """Where one optimization writes: the optimized design and the folder of its run."""

    output: Path
    run_dir: Path

    @property
    def checkpoint(self) -> Path:
        return self.run_dir / CHECKPOINT


def default_output(file: Path) -> Path:
    """``NAME.optimized.yaml`` beside ``NAME.yaml`` (or ``NAME.yml``)."""
    return file.with_name(file.name.removesuffix(".yaml").removesuffix(".yml") + ".optimized.yaml")


def default_run_dir(output: Path) -> Path:
    """``OUT.run`` beside the output ``OUT.yaml``."""
    return output.with_name(output.name.removesuffix(".yaml") + ".run")


def prepare_run(file: Path, output: Path | None = None, run_dir: Path | None = None, *,
                resume: bool = False, force: bool = False) -> RunFolder:
    """The run of optimizing ``file``, its folder created. An existing output is kept unless
    ``force`` or ``resume`` (or it is the input, named explicitly); a folder holding a checkpoint
    is continued with ``resume`` or removed first with ``force``."""
    out_path = output if output is not None else default_output(file)
    if output is None and out_path.resolve() == file.resolve():
        raise RunFolderError("output_is_input", "the default output would overwrite the input", file=str(file))
    if out_path.exists() and not (force or resume or output is not None and out_path.resolve() == file.resolve()):
        raise RunFolderError("output_exists", f"{out_path} exists", file=str(out_path))
    run = RunFolder(out_path, run_dir if run_dir is not None else default_run_dir(out_path))
    rdir, ck = run.run_dir, run.checkpoint
    if ck.exists() and not resume:
        if not force:
            raise RunFolderError("checkpoint_exists", f"{rdir} holds a checkpoint of an earlier run", file=str(rdir))
        shutil.rmtree(rdir)
    if resume and not ck.exists():
        raise RunFolderError("nothing_to_resume", f"nothing to resume: no checkpoint in {rdir}", file=str(rdir))
    rdir.mkdir(parents=True, exist_ok=True)
    return run


def read_checkpoint(path: Path) -> dict:
    """The state saved by `write_run_files`."""
    return json.loads(Path(path).read_text())


def history_csv(rows: list[dict]) -> str:
    """The history rows as CSV (header from the first row; empty without rows)."""
    buf = StringIO()
    if rows:
        w = csv.DictWriter(buf, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return buf.getvalue()


def write_run_files(run_dir: Path, history: list[dict], state: dict) -> None:
    """``history.csv``, then ``checkpoint.json`` holding ``state``, each written atomically."""
    write_atomic(run_dir / HISTORY, history_csv(history))
    write_atomic(run_dir / CHECKPOINT, json.dumps(state))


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
            f"(reachability {res.reachability:.3g}, singularity {res.singularity:.3g}); "
            f"{'passes' if res.success else 'does NOT pass'}; {res.iterations} iterations, {res.evaluations} evaluations, "
            f"{res.seconds:.0f} s.\n"
            "singularity: holds the initial design's reference length and alpha_minus.")


def optimized_description(file: Path, res) -> str:
    """The optimized file's description: what it is, then the initial design's own words."""
    verdict = "passes linkopt check" if res.success else "does NOT pass linkopt check yet"
    first = (f"The design of {file}, optimized by linkopt ({res.iterations} iterations); it {verdict}. "
             "What follows describes the initial design.")
    return first + ("\n" + res.mech.description if res.mech.description else "")


def write_optimized(path: Path, res, origin: Path, dump: Callable[[Mechanism, str], str], note: str = "") -> Mechanism:
    """Write ``res``'s best design (optimized from the file ``origin``) to ``path`` atomically, with
    its header (plus ``note``) and description; ``dump(mech, header)``: the YAML writer
    (`linkopt.io.dump_mechanism`). Returns the design written."""
    header = optimized_header(origin, res) + note
    best = replace(res.mech, source=str(path), description=optimized_description(origin, res))
    write_atomic(path, dump(best, header))
    return best
