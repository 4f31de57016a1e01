"""``linkopt optimize``: flags → `linkopt.optimize` (run folder, optimize_design, the optimized file) → tables."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.table import Table

from ..errors import MechanismError
from ..io import dump_mechanism, load_mechanism, resolve_config
from ..optimize import (
    RunFolderError,
    check_executor,
    optimize_design,
    prepare_run,
    sigterm_as_interrupt,
    write_optimized,
)
from .app import EXIT_FAIL, EXIT_INTERRUPT, _guard, app
from .render import err, fmt, out, print_json

__all__ = ["optimize", "FLAGS", "RUN_HINTS"]

#: library parameter → flag
FLAGS = {"executor": "--executor", "scheduler": "--scheduler", "workers": "--workers", "seed": "--seed",
         "iterations": "--iterations", "particles": "--particles", "run_dir": "--run-dir", "output": "-o"}

#: how to resolve a run-folder conflict with this command's flags (`RunFolderError.reason`)
RUN_HINTS = {
    "output_is_input": "; name it with -o",
    "output_exists": "; use --force to overwrite it (or -o to write elsewhere)",
    "checkpoint_exists": "; use --resume to continue it or --force to start over",
}


@app.command("optimize")
@_guard(flags=FLAGS)
def optimize(
    file: Path = typer.Argument(..., help="Mechanism file (YAML) with a design: block."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="Where to write the optimized design (default: NAME.optimized.yaml beside the input)."),
    config: Optional[Path] = typer.Option(None, "--config", "-c", help="Run configuration (default: configs/default.yaml values)."),
    workers: Optional[int] = typer.Option(None, "--workers", "-w", min=0, help="Worker processes (0: one per core)."),
    seed: Optional[int] = typer.Option(None, "--seed", help="Random seed (same seed, same result, whatever --workers)."),
    iterations: Optional[int] = typer.Option(None, "--iterations", min=1, help="Maximum PSO iterations."),
    particles: Optional[int] = typer.Option(None, "--particles", min=2, help="Number of particles."),
    run_dir: Optional[Path] = typer.Option(None, "--run-dir", help="Folder for the history and checkpoint (default: beside the output)."),
    resume: bool = typer.Option(False, "--resume", help="Continue an interrupted run from its checkpoint."),
    force: bool = typer.Option(False, "--force", help="Overwrite an existing output and start a new run over an old one."),
    plots: bool = typer.Option(False, "--plots", help="Also write before/after maps and drawings into the run folder."),
    executor: str = typer.Option("local", "--executor", help="local (processes on this machine) or dask."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address, e.g. tcp://host:8786 (implies --executor dask)."),
    as_json: bool = typer.Option(False, "--json", help="Print the outcome as JSON."),
):
    """Optimize the design so the whole target range is reachable and free of singularities."""
    mech = load_mechanism(file)
    if not mech.design:
        raise MechanismError("there is no design: block, so nothing may move; add design parameters (see the format spec)",
                             file=str(file), path="design")
    check_executor(executor)
    cfg = resolve_config(mech, config, {"optimizer": {} if particles is None else {"particles": particles}})
    try:
        run = prepare_run(file, output, run_dir, resume=resume, force=force)
    except RunFolderError as e:
        raise MechanismError(e.message + RUN_HINTS.get(e.reason, ""), file=e.file) from None
    use_scheduler = scheduler if scheduler else None
    if use_scheduler:
        executor = "dask"
    progress = _progress(iterations or cfg["optimizer"]["iterations"]) if out.is_terminal and not as_json else None
    with sigterm_as_interrupt():
        try:
            res = optimize_design(mech, cfg, workers=workers, iterations=iterations, seed=seed, run_dir=run.run_dir,
                                  resume=resume, executor=executor, scheduler=use_scheduler,
                                  callback=lambda info: _on_iteration(info, progress, as_json))
        finally:
            if progress is not None:
                progress.stop()
    best = write_optimized(run.output, res, file, dump_mechanism)
    if plots:
        _optimize_plots(mech, best, cfg, run.run_dir)
    data = _outcome(mech, res, run)
    if as_json:
        print_json(data)
    else:
        _render_outcome(mech, res, data)
    if res.status == 2:
        raise typer.Exit(EXIT_INTERRUPT)
    raise typer.Exit(0 if res.success else EXIT_FAIL)


def _progress(total: int):
    """A started live progress bar (terminal only)."""
    # rich.progress (with rich.live) adds ≈7-9 ms to every command's start-up: imported only for a live bar
    from rich.progress import (
        BarColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    progress = Progress(TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                        TextColumn("{task.fields[info]}"), TimeElapsedColumn(), TimeRemainingColumn(), console=out)
    progress.add_task("optimizing", total=total, info="")
    progress.start()
    return progress


def _on_iteration(info: dict, progress, as_json: bool) -> None:
    line = (f"iteration {info['iteration']}/{info['iterations']}: best f_design {info['best_f_design']:.4g} "
            f"(reach {info['best_reachability']:.3g}, singular {info['best_singularity']:.3g}), "
            f"objective {info['best_objective']:.4g}, {info['evaluations_per_second']:.2f} evaluations/s, "
            f"ETA {info['eta']:.0f} s")
    if progress is not None:
        progress.update(progress.task_ids[0], completed=info["iteration"], total=info["iterations"],
                        info=f"f_design {info['best_f_design']:.4g}  objective {info['best_objective']:.4g}  "
                             f"{info['evaluations_per_second']:.2f} eval/s")
    elif not as_json:
        err.print(line, highlight=False)


def _optimize_plots(before, after, cfg, rdir: Path) -> None:
    """Before/after maps and drawings into the run folder (needs linkopt.viz)."""
    try:  # matplotlib: imported only when asked for (≈0.3 s of start-up otherwise)
        from ..viz import write_before_after
    except ImportError:  # pragma: no cover - plots module missing
        err.print("[yellow]plots are not available in this build[/]")
        return
    write_before_after(before, after, cfg, rdir)


def _outcome(mech, res, run) -> dict:
    changed = {d.name: {"before": float(a), "after": float(b), "bounds": list(d.bounds)}
               for d, a, b in zip(mech.design, mech.parameter_values, res.x)}
    return {"ok": bool(res.success), "status": res.status, "message": res.message, "output": str(run.output),
            "run_dir": str(run.run_dir), "before": res.initial,
            "after": {"objective": res.objective, "f_design": res.f_design, "reachability": res.reachability,
                      "singularity": res.singularity, "passes": res.success},
            "parameters": changed, "iterations": res.iterations, "evaluations": res.evaluations,
            "seconds": res.seconds}


def _render_outcome(mech, res, data: dict) -> None:
    t = Table(title=f"{mech.name}: before / after", header_style="bold")
    t.add_column("")
    t.add_column("before", justify="right")
    t.add_column("after", justify="right")
    for key in ("f_design", "reachability", "singularity"):
        t.add_row(key, fmt(res.initial.get(key, float("nan")), 4), fmt(data["after"][key], 4))
    t.add_row("passes", "yes" if res.initial.get("passes") else "no", "yes" if res.success else "no")
    for name, c in data["parameters"].items():
        mark = "" if abs(c["after"] - c["before"]) < 1e-12 else " *"
        t.add_row(f"{name}{mark}", fmt(c["before"], 6), fmt(c["after"], 6))
    out.print(t)
    out.print(f"{res.message}; {res.iterations} iterations, {res.evaluations} evaluations in {res.seconds:.1f} s")
    out.print(f"wrote {data['output']} (history and checkpoint in {data['run_dir']})")
