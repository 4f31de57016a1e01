"""``linkopt optimize``: flags → `linkopt.optimize` (run folder, optimize_design, the optimized file) → tables."""

from __future__ import annotations

import shlex
from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape
from rich.table import Table

from ..errors import MechanismError
from .app import EXIT_FAIL, EXIT_INTERRUPT, StopSignals, _guard, app, flag_error
from .progress import task
from .render import (
    NO_LIMIT,
    QUIET,
    duration,
    err,
    fmt,
    out,
    print_json,
    quiet_option,
    verbose_option,
    verbosity,
)

__all__ = ["optimize", "FLAGS", "RUN_HINTS"]

#: library parameter → flag
FLAGS = {"executor": "--executor", "scheduler": "--scheduler", "workers": "--workers", "seed": "--seed",
         "iterations": "--iterations", "particles": "--particles", "run_dir": "--run-dir", "output": "-o"}

#: how to resolve a run-folder conflict with this command's flags (`RunFolderError.reason`)
RUN_HINTS = {
    "output_is_input": "; name it with -o",
    "output_exists": "; use --force to overwrite it (or -o to write elsewhere)",
    "output_is_folder": "; name a file with -o",
    "output_not_a_file": "; name a file with -o",
    "bad_name": "; name it shorter (-o, --run-dir)",
    "run_dir_is_file": "; name a folder with --run-dir",
    "not_writable": "; make it writable or write elsewhere (-o, --run-dir)",
    "checkpoint_exists": "; use --resume to continue it or --force to start over",
    "checkpoint_corrupt": "; start over with --force",
    "checkpoint_old": "; start over with --force",
    "checkpoint_changed": "; start over with --force (or undo the change)",
}


def _run_error(e: RunFolderError) -> MechanismError:
    """A library run-folder error in this command's terms (its flags, how to resolve it)."""
    from ..optimize import CheckpointError
    message = e.message
    if isinstance(e, CheckpointError) and e.parameter and e.argument:
        message = f"cannot resume: {FLAGS[e.parameter]} {e.given} {e.rest}"
    return MechanismError(message + RUN_HINTS.get(e.reason, ""), file=e.file)


@app.command("optimize", epilog="Examples:\n\n- `linkopt optimize mechanisms/five_bar.yaml`\n- `linkopt optimize mechanisms/five_bar.yaml -c five_bar_quick`\n- `linkopt optimize FILE --resume`")
@_guard(flags=FLAGS)
def optimize(
    file: Path = typer.Argument(..., help="Mechanism file (YAML) with a design: block."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Where to write the optimized design (default: NAME.optimized.yaml beside the input)."),
    config: Optional[Path] = typer.Option(None, "--config", "-c", help="Run configuration: a file, or the name of a shipped one (e.g. five_bar_quick; see linkopt examples). Default: configs/default.yaml values."),
    workers: Optional[int] = typer.Option(None, "--workers", "-w", min=0, help="Worker processes (0: one per core)."),
    seed: Optional[int] = typer.Option(None, "--seed", help="Random seed, a non-negative integer (same seed, same result, whatever --workers)."),
    iterations: Optional[int] = typer.Option(None, "--iterations", min=1, help="Maximum PSO iterations (with --resume: a new limit, at least the iterations done)."),
    patience: Optional[int] = typer.Option(None, "--patience", min=0, help="Stop once the best design passes and has not improved for this many iterations (overrides optimizer.patience)."),
    particles: Optional[int] = typer.Option(None, "--particles", min=2, help="Number of particles."),
    run_dir: Optional[Path] = typer.Option(None, "--run-dir", help="Folder for the history and checkpoint (default: beside the output)."),
    resume: bool = typer.Option(False, "--resume", help="Continue an interrupted run from its checkpoint (same mechanism, config and seed)."),
    force: bool = typer.Option(False, "--force", help="Overwrite an existing output and start a new run over an old one (removing only linkopt's own files)."),
    plots: bool = typer.Option(False, "--plots", help="Also write before/after maps and drawings into the run folder."),
    executor: str = typer.Option("local", "--executor", help="local (processes on this machine) or dask."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address, e.g. tcp://host:8786 (implies --executor dask). An empty or malformed address, or one where nothing answers within 5 s, is refused before any work; a scheduler lost mid-run keeps the best design so far and the checkpoint (exit 1; continue with --resume)."),
    as_json: bool = typer.Option(False, "--json", help="Print the outcome as JSON."),
    no_limit: bool = typer.Option(False, "--no-limit", help="Run even an optimization estimated to take over 1 h an iteration (or for its certificate) or 4 GB (refused by default)."),
    quiet: bool = quiet_option(),
    verbose: bool = verbose_option("a line per iteration (instead of the bar on a terminal; with --json too)"),
):
    """Optimize the design so the whole target range is reachable and free of singularities.

    The run folder (default NAME.optimized.run/ beside the output) holds history.csv, checkpoint.json and
    the manifest .linkopt-run.json (the files linkopt wrote there, the resolved configuration, the command
    lines that started and resumed the run). --force removes only the files the manifest lists,
    never the folder: a folder that also holds other files is refused, naming them. While a run is alive,
    a .lock in its folder (and .NAME.lock beside the output) makes a second run on the same folder or output
    stop with the first one's PID; a lock whose process is gone is taken over.

    Before any work the output's folder and the run folder are checked writable, -o must not be a folder and
    --run-dir not a file. If the design cannot be written at the end (disk full), it is written into the run
    folder instead and the command exits 1 with one line; the checkpoint is kept.

    --resume refuses (exit 2, naming what changed) a mechanism, config or seed other than the checkpoint's,
    and a corrupt checkpoint or one written by an older linkopt. What cannot change the result may differ:
    --workers, --executor, --scheduler (the same seed gives the same run whatever the workers). --iterations
    on resume sets a new limit (larger: the run goes on to it, ending where an uninterrupted run with that
    limit ends; smaller than the iterations done: refused); a run that had stopped by patience stays stopped.
    The last line says why the run stopped: patience, the iteration limit, or interrupted.

    Progress: a live line on a terminal (stderr), a line per iteration on stderr when piped (none with
    --json); --verbose gives the lines always, --quiet none and prints only the result line (why it stopped,
    where the design is) and errors. What it shows of the best design is what the optimizer ranks by, so it
    only falls: passing, then fewer targets out of reach, then the objective. The ETA is that of the
    iteration limit (patience may stop it earlier); once the best design passes, the time left if it does
    not improve again. A line on stderr says when the maps of --plots are being written and, on Ctrl-C or
    SIGTERM, that the run is stopping: the best design so far is written and the exit status is 130 (more
    Ctrl-Cs change nothing).
    --json: the values are in the file's units (before.reference_length as in check --json).

    A file with a tolerance: block is optimized for designs that survive being built: each candidate is
    also judged on robustness.copies perturbed copies, and a design that works is pushed away from the
    edge of failure; the best one is certified like check --tolerance (exit 0 only if it holds; the
    certificate is printed, in --json's `robustness` and in the optimized file's header).
    """
    from ..optimize import RunFolderError, prepare_run
    level = verbosity(quiet, verbose)
    if seed is not None and seed < 0:
        raise flag_error("expected a non-negative integer", "--seed")
    mech, cfg = _load_design(file, config, particles, patience)
    _before_work(mech, cfg, file, config, no_limit, (executor, scheduler), (workers, iterations, particles))
    try:
        run = prepare_run(file, output, run_dir, resume=resume, force=force, config=cfg,
                          command=_command_line(file, {"-o": output, "--config": config, "--workers": workers,
                                                       "--seed": seed, "--iterations": iterations,
                                                       "--patience": patience, "--particles": particles, "--run-dir": run_dir,
                                                       "--resume": resume, "--force": force, "--plots": plots,
                                                       "--executor": None if executor == "local" else executor,
                                                       "--scheduler": scheduler, "--json": as_json,
                                                       "--quiet": quiet, "--verbose": verbose}),
                          writes=_plot_files() if plots else ())
    except RunFolderError as e:
        raise _run_error(e) from None
    with run:
        _run_and_write(run, mech, cfg, file, workers=workers, iterations=iterations, seed=seed, resume=resume,
                       executor=executor, scheduler=scheduler, plots=plots, as_json=as_json, level=level)


def _load_design(file: Path, config, particles: int | None, patience: int | None):
    """(the mechanism, its resolved configuration with the flags' overrides); no design: block is bad input."""
    from ..io import load_mechanism, resolve_config
    mech = load_mechanism(file)
    if not mech.design:
        raise MechanismError("there is no design: block, so nothing may move; add design parameters (see the format spec)",
                             file=str(file), path="design")
    cfg = resolve_config(mech, config, {"optimizer": {**({} if particles is None else {"particles": particles}),
                                                      **({} if patience is None else {"patience": patience})}})
    return mech, cfg


def _before_work(mech, cfg, file: Path, config, no_limit: bool, executor: tuple, size: tuple) -> None:
    """Before the run folder, so that nothing is made: refuse a bad or dead executor (``(executor,
    scheduler)``), a run that could never pass (a tolerance no copy of which can move) and, unless
    ``no_limit``, one beyond the limits (`_within_limits` of ``(workers, iterations, particles)``)."""
    from ..analysis import locked_tolerance
    from ..io import key_line
    from ..optimize import check_executor
    check_executor(*executor)
    locked = locked_tolerance(mech, cfg)
    if locked is not None:  # every robust copy would be locked: the run could never pass
        raise MechanismError(f"{locked}: a robust optimization cannot work on it; remove the tolerance: block to "
                             "optimize the design without one", file=str(file), path="tolerance",
                             line=key_line(file, ["tolerance"]))
    if not no_limit:
        _within_limits(mech, cfg, config, workers=size[0], iterations=size[1], particles=size[2])


def _within_limits(mech, cfg, config, *, workers, iterations, particles) -> None:
    """Refuse, before anything is made, a run estimated beyond the limits (`linkopt.optimize.estimate_run`),
    naming the setting at its flag or its file and line."""
    from ..io import DEFAULT_CONFIG, config_error
    from ..optimize import estimate_run, over_limit_key
    e = estimate_run(mech, cfg, workers=workers, iterations=iterations)
    if e.within:
        return
    key = over_limit_key(mech, cfg, DEFAULT_CONFIG, workers=workers, iterations=iterations)
    block, name = key.split(".")
    message = f"{name} {getattr(getattr(cfg, block), name)} gives, on {mech.name}, {e.describe()}; {NO_LIMIT}"
    if key == "optimizer.particles" and particles is not None:
        raise flag_error(message, "--particles")
    raise config_error(mech, config, key, message)


def _command_line(file: Path, options: dict) -> str:
    """The command as given (its options that are not at their defaults), for the run folder's manifest."""
    parts = ["linkopt", "optimize", str(file)]
    for flag, value in options.items():
        parts += [flag] if value is True else [] if value in (None, False) else [flag, str(value)]
    return shlex.join(parts)


def _run_and_write(run, mech, cfg, file: Path, *, workers, iterations, seed, resume, executor, scheduler, plots,
                   as_json, level) -> None:
    """Optimize in ``run`` (locked), write the design (into the run folder if the output cannot be written), report.

    Ctrl-C or SIGTERM: the first stops the run (the best design so far is written, exit 130); later ones
    change nothing (`StopSignals`): however busy the machine, the design is written and no worker is left."""
    from ..analysis import active_terms
    from ..io import dump_mechanism, optimize_document
    from ..optimize import EXECUTOR_LOST, INTERRUPTED, RunFolderError, RunWriteError, optimize_design, write_design
    use_scheduler = scheduler  # check_executor refused an empty one
    if use_scheduler is not None:
        executor = "dask"
    stops = StopSignals("stopping: writing the best design so far …" if level > QUIET else None,
                        "already stopping: the best design is being written" if level > QUIET else None)
    limit = iterations or int(cfg.optimizer.iterations)
    terms = active_terms(mech, cfg)
    with stops.installed(), task(f"optimize {mech.name}", limit, level=level, as_json=as_json) as bar:
        bar.update(0, stage="initial design")
        try:
            res = optimize_design(mech, cfg, workers=workers, iterations=iterations, seed=seed, run_dir=run.run_dir,
                                  resume=resume, executor=executor, scheduler=use_scheduler,
                                  callback=lambda info: _on_iteration(info, bar, terms),
                                  on_certify=lambda n: _on_certify(n, bar, mech.name),
                                  certify_progress=bar.callback)
        except RunFolderError as e:
            raise _run_error(e) from None
        except RunWriteError as e:
            kept = (f"the checkpoint of the last completed iteration is kept in {run.run_dir}: make room and run "
                    "again with --resume" if run.checkpoint.exists() else "no checkpoint was written: make room and "
                    "run again")
            _fail(f"{e.filename}: cannot write the run's files ({e.strerror}); {kept}")
        bar.close()
        with stops.held():  # a Ctrl-C now must not lose the design
            w = write_design(run, res, file, dump_mechanism)
            best, written, problem = w.best, w.path, w.problem(run)
        interrupted = res.status == INTERRUPTED or stops.stopped
        if plots and not interrupted:
            if level > QUIET:
                err.print(f"writing before/after maps into {run.run_dir} … (Ctrl-C stops it; the design is written)",
                          highlight=False, markup=False)
            _optimize_plots(mech, best, cfg, run)
        with stops.held():
            data = optimize_document(mech, res, run.run_dir, written, cfg)
            if as_json:
                print_json(data)
            else:
                _render_outcome(mech, res, data, level)
    if problem:
        _fail(problem)
    if interrupted:
        raise typer.Exit(EXIT_INTERRUPT)
    if res.status == EXECUTOR_LOST:  # the best design so far and the checkpoint are kept
        _fail(f"command line: {'--scheduler' if use_scheduler else '--executor'}: {res.message}; the best design "
              "so far is written; resume with --resume")
    raise typer.Exit(0 if res.success else EXIT_FAIL)


def _fail(text: str):
    """One line ``error: text`` on stderr, exit 1 (the run's outcome, not bad input)."""
    err.print(f"[bold red]error:[/] {escape(text)}", highlight=False, soft_wrap=True)
    raise typer.Exit(EXIT_FAIL)


def _eta(info: dict) -> tuple[float, str, str]:
    """(seconds, "≤" or "≈", words) of the time left, honestly: that of the iteration limit is an upper
    bound (patience may stop earlier); once the best passes, the time left if it does not improve again."""
    if info.get("eta_patience") is None:
        return info["eta"], "≤", f"≤ {duration(info['eta'])} (the iteration limit; patience may stop it earlier)"
    return info["eta_patience"], "≈", (f"≈ {duration(info['eta_patience'])} if the best does not improve again "
                                       f"({info['stale']}/{info['patience']} iterations without improvement)")


def _on_iteration(info: dict, bar, terms) -> None:
    from ..optimize import parts_words, standing_words
    eta, bound, words = _eta(info)
    if bar.mode == "lines":  # piped: a line per iteration (the live line says the same in short)
        bar.line(f"iteration {info['iteration']}/{info['iterations']}: {standing_words(terms, info)} "
                 f"({parts_words(terms, info)}), {info['evaluations_per_second']:.2f} evaluations/s, ETA {words}")
    bar.update(info["iteration"], info["iterations"], stage="iteration", detail=standing_words(terms, info),
               eta=eta, eta_bound=bound)


def _on_certify(trials: int, bar, name: str) -> None:
    bar.line(f"certifying the best design at its tolerance ({trials} perturbed copies) …")
    bar.restart(f"certify {name}", trials, "copies", stage="tolerance")


def _plot_files() -> tuple[str, ...]:
    """The files --plots writes into the run folder (checked before the run: none of the user's is replaced)."""
    try:
        from ..viz import BEFORE_AFTER
    except ImportError:  # pragma: no cover - plots module missing
        return ()
    return (BEFORE_AFTER,)


def _optimize_plots(before, after, cfg, run) -> None:
    """Before/after maps and drawings into the run folder (needs linkopt.viz), listed in its manifest."""
    try:  # matplotlib: imported only when asked for (≈0.3 s of start-up otherwise)
        from ..viz import write_before_after
    except ImportError:  # pragma: no cover - plots module missing
        err.print("[yellow]plots are not available in this build[/]")
        return
    run.record(*write_before_after(before, after, cfg, run.run_dir))


def _render_outcome(mech, res, data: dict, level: int) -> None:
    from ..optimize import design_warnings, design_words
    done = (f"{res.message}; {res.iterations} iteration{'' if res.iterations == 1 else 's'}, {res.evaluations} "
            f"evaluations in {res.seconds:.1f} s")
    if level == QUIET:
        out.print(done + ("" if data["output"] is None else f"; wrote {data['output']}"), highlight=False)
        return
    t = Table(title=f"{mech.name}: before / after", header_style="bold")
    t.add_column("")
    t.add_column("before", justify="right")
    t.add_column("after", justify="right")
    for key in ("f_design", *res.parts):
        t.add_row(key, fmt(res.initial.get(key, float("nan")), 4), fmt(data["after"][key], 4))
    if res.certificate is not None and not res.certificate.ok:
        after_words = "passes, but not at its tolerance"
    else:
        after_words = design_words(res.terms, {**res.best, "passes": res.success}, res.initial.get("targets"))
    t.add_row("passes", design_words(res.terms, res.initial, res.initial.get("targets")), after_words)
    for name, c in data["parameters"].items():
        mark = "" if abs(c["after"] - c["before"]) < 1e-12 else " *"
        t.add_row(f"{name}{mark}", fmt(c["before"], 6), fmt(c["after"], 6))
    out.print(t)
    if "robustness" in data:
        out.print(f"tolerance: {data['robustness']['summary']}", highlight=False, markup=False,
                  soft_wrap=True)
    out.print(done)
    if data["output"] is not None:
        out.print(f"wrote {data['output']} (history and checkpoint in {data['run_dir']})")
    for w in design_warnings(res.terms, mech, {**res.best, "passes": res.success}, res.thresholds):
        err.print("warning: " + w, highlight=False, markup=False, soft_wrap=True)
