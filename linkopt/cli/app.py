"""The command line: ``linkopt solve | check | optimize | plot | bench``.

The only module that prints or exits. Exit status (spec): 0 done / passes,
1 the design fails or a solve could not be completed, 2 bad input or usage,
130 interrupted.
"""

from __future__ import annotations

import functools
import json
import sys
from contextlib import nullcontext
from pathlib import Path
from typing import List, Optional

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from ..errors import MechanismError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Singularity-aware design optimization of multi-motor linkages (Maloisel et al., RA-L 2021).",
)
out = Console()
if not out.is_terminal:  # CI logs: wide enough for the sample tables
    out = Console(width=140)
err = Console(stderr=True)
if not err.is_terminal:
    err = Console(stderr=True, width=140)

EXIT_FAIL, EXIT_USAGE, EXIT_INTERRUPT = 1, 2, 130


def _guard(fn):
    """Bad input → one message and exit 2; Ctrl-C → exit 130; never a traceback for those."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except MechanismError as e:
            err.print(f"[bold red]error:[/] {e}", highlight=False, markup=True, soft_wrap=True)
            raise typer.Exit(EXIT_USAGE)
        except KeyboardInterrupt:
            err.print("[yellow]interrupted[/]")
            raise typer.Exit(EXIT_INTERRUPT)

    return wrapper


def _fmt(x: float, digits: int = 6) -> str:
    if x is None:
        return "-"
    if not np.isfinite(x):
        return "inf"
    return f"{x:.{digits}g}"


def _print_json(data) -> None:
    sys.stdout.write(json.dumps(data, indent=2, allow_nan=False, default=_json_default) + "\n")


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


# --------------------------------------------------------------------------- solve
@app.command()
@_guard
def solve(
    file: Path = typer.Argument(..., help="Mechanism file (YAML)."),
    motors: Optional[str] = typer.Option(None, "--motors", help="Forward kinematics: NAME=V,... in the file's units (others stay at 0)."),
    ee: Optional[str] = typer.Option(None, "--ee", help="Backward kinematics: NAME=V,... in the file's units (others stay at rest)."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON (format spec)."),
):
    """Solve the pose for motor values (FK) or end-effector values (BK), following a path from rest."""
    from ..io import load_mechanism, pose_report
    from ..kinematics import (
        end_effector_values,
        motor_values,
        rest_state,
        solve_backward_path,
        solve_forward_path,
    )

    if (motors is None) == (ee is None):
        raise MechanismError("give exactly one of --motors NAME=V,... or --ee NAME=V,...", file="command line")
    mech = load_mechanism(file)
    s0 = rest_state(mech)
    if motors is not None:
        names, scale = [m.name for m in mech.motors], mech.motor_scales()
        target = _assigned(motors, names, "motors", "--motors", scale, motor_values(mech, s0))
        res = solve_forward_path(mech, target, s0)
        kind = "forward"
    else:
        names, scale = [v.name for v in mech.end_effector], mech.ee_scales()
        target = _assigned(ee, names, "end-effector variables", "--ee", scale, end_effector_values(mech, s0))
        res = solve_backward_path(mech, target, s0)
        kind = "backward"
    rep = pose_report(mech, res.x)
    data = {"ok": bool(res.success), "kind": kind, **rep}
    data["f_sing"] = _finite(rep["f_sing"])
    data["fraction"] = float(res.fraction)
    if not res.success:
        data["message"] = res.message
        data["target"] = {n: float(v) for n, v in zip(names, target * scale)}
    if as_json:
        _print_json(data)
    else:
        _render_solve(mech, data)
    raise typer.Exit(0 if res.success else EXIT_FAIL)


def _assigned(text: str, names: list, what: str, option: str, scale, current) -> np.ndarray:
    """SI target values: ``current`` with the ``NAME=V`` (file units) of ``text`` replacing theirs."""
    from ..io import parse_assignments

    try:
        given = parse_assignments(text, names, what)
    except ValueError as e:
        raise MechanismError(str(e), file="command line", path=option) from None
    target = np.array(current, dtype=float)
    for i, n in enumerate(names):
        if n in given:
            target[i] = given[n] / scale[i]
    return target


def _render_solve(mech, data) -> None:
    lu, au = mech.units.length, mech.units.angle
    title = f"{mech.name}: {data['kind']} kinematics"
    t = Table(title=title, show_header=True, header_style="bold")
    t.add_column("variable")
    t.add_column("value", justify="right")
    t.add_column("unit")
    for m in mech.motors:
        t.add_row(f"motor {m.name}", _fmt(data["motors"][m.name]), au if m.kind == "angle" else lu)
    for v in mech.end_effector:
        t.add_row(f"end effector {v.name}", _fmt(data["end_effector"][v.name]), lu if v.is_length else au)
    t.add_row("f_sing", _fmt(data["f_sing"] if data["f_sing"] is not None else np.inf), "")
    t.add_row("σ_min FK", _fmt(data["sigma_min_fk"]), "")
    t.add_row("σ_min BK", _fmt(data["sigma_min_bk"]), "")
    out.print(t)
    b = Table(title="body poses", header_style="bold")
    b.add_column("body")
    b.add_column(f"position ({lu})", justify="right")
    b.add_column("quaternion [w, x, y, z]", justify="right")
    for name, pose in data["bodies"].items():
        b.add_row(name, ", ".join(f"{x:.6g}" for x in pose["position"]), ", ".join(f"{x:.6f}" for x in pose["quaternion"]))
    out.print(b)
    if data["ok"]:
        out.print("[green]solved[/]")
    else:
        tgt = ", ".join(f"{k}={v:g}" for k, v in data["target"].items())
        out.print(f"[red]not solved:[/] {data['message']}; reached {100 * data['fraction']:.4g}% of the way to {tgt} "
                  "(the pose shown is the last one reached)")


# --------------------------------------------------------------------------- optimize
@app.command()
@_guard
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
    import shutil
    from dataclasses import replace

    from ..atomic import write_atomic
    from ..io import dump_mechanism, load_mechanism, resolve_config
    from ..optimize import CHECKPOINT, optimize_design

    mech = load_mechanism(file)
    if not mech.design:
        raise MechanismError("there is no design: block, so nothing may move; add design parameters (see the format spec)",
                             file=str(file), path="design")
    if executor not in ("local", "dask"):
        raise MechanismError(f"unknown executor {executor!r}; expected local or dask", file="command line", path="--executor")
    over: dict = {"optimizer": {}}
    if particles is not None:
        over["optimizer"]["particles"] = particles
    cfg = resolve_config(mech, config, over)
    out_path = output if output is not None else file.with_name(file.name.removesuffix(".yaml").removesuffix(".yml") + ".optimized.yaml")
    if output is None and out_path.resolve() == file.resolve():
        raise MechanismError("the default output would overwrite the input; name it with -o", file=str(file))
    if out_path.exists() and not (force or resume or output is not None and out_path.resolve() == file.resolve()):
        raise MechanismError(f"{out_path} exists; use --force to overwrite it (or -o to write elsewhere)", file=str(out_path))
    rdir = run_dir if run_dir is not None else out_path.with_name(out_path.name.removesuffix(".yaml") + ".run")
    ck = rdir / CHECKPOINT
    if ck.exists() and not resume:
        if not force:
            raise MechanismError(f"{rdir} holds a checkpoint of an earlier run; use --resume to continue it or --force to start over",
                                 file=str(rdir))
        shutil.rmtree(rdir)
    if resume and not ck.exists():
        raise MechanismError(f"nothing to resume: no checkpoint in {rdir}", file=str(rdir))
    rdir.mkdir(parents=True, exist_ok=True)
    use_scheduler = scheduler if scheduler else None
    if use_scheduler:
        executor = "dask"

    live = out.is_terminal and not as_json
    progress = None
    if live:
        from rich.progress import (
            BarColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        progress = Progress(TextColumn("[bold]{task.description}"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                            TextColumn("{task.fields[info]}"), TimeElapsedColumn(), TimeRemainingColumn(), console=out)
        task = progress.add_task("optimizing", total=iterations or cfg["optimizer"]["iterations"], info="")
        progress.start()

    def on_iteration(info: dict) -> None:
        line = (f"iteration {info['iteration']}/{info['iterations']}: best f_design {info['best_f_design']:.4g} "
                f"(reach {info['best_reachability']:.3g}, singular {info['best_singularity']:.3g}), "
                f"objective {info['best_objective']:.4g}, {info['evaluations_per_second']:.2f} evaluations/s, "
                f"ETA {info['eta']:.0f} s")
        if progress is not None:
            progress.update(task, completed=info["iteration"], total=info["iterations"],
                            info=f"f_design {info['best_f_design']:.4g}  objective {info['best_objective']:.4g}  "
                                 f"{info['evaluations_per_second']:.2f} eval/s")
        elif not as_json:
            err.print(line, highlight=False)

    def on_term(signum, frame):  # a batch system's stop (SIGTERM) ends the run like Ctrl-C: best design kept
        raise KeyboardInterrupt

    import signal

    old_term = signal.signal(signal.SIGTERM, on_term)
    try:
        res = optimize_design(mech, cfg, workers=workers, iterations=iterations, seed=seed, run_dir=rdir,
                              resume=resume, executor=executor, scheduler=use_scheduler, callback=on_iteration)
    finally:
        signal.signal(signal.SIGTERM, old_term)
        if progress is not None:
            progress.stop()
    header = _optimized_header(file, res)
    best = replace(res.mech, source=str(out_path), description=_optimized_description(file, res))
    write_atomic(out_path, dump_mechanism(best, header))
    if plots:
        _optimize_plots(mech, best, cfg, rdir)
    changed = {d.name: {"before": float(a), "after": float(b), "bounds": list(d.bounds)}
               for d, a, b in zip(mech.design, mech.parameter_values, res.x)}
    data = {"ok": bool(res.success), "status": res.status, "message": res.message, "output": str(out_path),
            "run_dir": str(rdir), "before": res.initial,
            "after": {"objective": res.objective, "f_design": res.f_design, "reachability": res.reachability,
                      "singularity": res.singularity, "passes": res.success},
            "parameters": changed, "iterations": res.iterations, "evaluations": res.evaluations,
            "seconds": res.seconds}
    if as_json:
        _print_json(data)
    else:
        t = Table(title=f"{mech.name}: before / after", header_style="bold")
        t.add_column("")
        t.add_column("before", justify="right")
        t.add_column("after", justify="right")
        for key in ("f_design", "reachability", "singularity"):
            t.add_row(key, _fmt(res.initial.get(key, float("nan")), 4), _fmt(data["after"][key], 4))
        t.add_row("passes", "yes" if res.initial.get("passes") else "no", "yes" if res.success else "no")
        for name, c in changed.items():
            mark = "" if abs(c["after"] - c["before"]) < 1e-12 else " *"
            t.add_row(f"{name}{mark}", _fmt(c["before"], 6), _fmt(c["after"], 6))
        out.print(t)
        out.print(f"{res.message}; {res.iterations} iterations, {res.evaluations} evaluations in {res.seconds:.1f} s")
        out.print(f"wrote {out_path} (history and checkpoint in {rdir})")
    if res.status == 2:
        raise typer.Exit(EXIT_INTERRUPT)
    raise typer.Exit(0 if res.success else EXIT_FAIL)


def _optimized_header(file: Path, res) -> str:
    """The comment block at the top of an optimized design."""
    import datetime

    from .. import __version__

    return (f"Optimized by linkopt {__version__} from {file} (seed {res.seed}) on "
            f"{datetime.datetime.now().astimezone().isoformat(timespec='seconds')}.\n"
            f"f_design {res.initial.get('f_design', float('nan')):.6g} -> {res.f_design:.6g} "
            f"(reachability {res.reachability:.3g}, singularity {res.singularity:.3g}); "
            f"{'passes' if res.success else 'does NOT pass'}; {res.iterations} iterations, {res.evaluations} evaluations, "
            f"{res.seconds:.0f} s.\n"
            "singularity: holds the initial design's reference length and alpha_minus.")


def _optimized_description(file: Path, res) -> str:
    """The optimized file's description: what it is, then the initial design's own words."""
    verdict = "passes linkopt check" if res.success else "does NOT pass linkopt check yet"
    first = (f"The design of {file}, optimized by linkopt ({res.iterations} iterations); it {verdict}. "
             "What follows describes the initial design.")
    return first + ("\n" + res.mech.description if res.mech.description else "")


def _optimize_plots(before, after, cfg, rdir: Path) -> None:
    """Before/after maps and drawings into the run folder (needs linkopt.plots)."""
    try:
        from ..viz import write_before_after
    except ImportError:  # pragma: no cover - plots module missing
        err.print("[yellow]plots are not available in this build[/]")
        return
    write_before_after(before, after, cfg, rdir)


# --------------------------------------------------------------------------- check
@app.command()
def check(
    files: List[Path] = typer.Argument(..., help="Mechanism files (YAML)."),
    config: Optional[Path] = typer.Option(None, "--config", "-c", help="Run configuration (default: built-in defaults = configs/default.yaml)."),
    as_json: bool = typer.Option(False, "--json", help="Print the results as JSON (one object per file; a list for several)."),
    samples: Optional[int] = typer.Option(None, "--samples", min=2, help="Targets per end-effector variable (overrides sampling.per_dimension)."),
    dense: Optional[int] = typer.Option(None, "--dense", min=2, help="Also sweep an N^d grid of the target box by continuation."),
):
    """Check designs: is every target reachable, away from singularities? Exit 0 if all pass, 1 if any fails."""
    from ..analysis import (
        dense_check,
        design_thresholds,
        evaluate_design,
        locate_singularities,
    )
    from ..io import check_report, load_mechanism, resolve_config

    results, bad = [], False
    try:
        for f in files:
            try:
                mech = load_mechanism(f)
                cfg = resolve_config(mech, config, {"sampling": {"per_dimension": samples}} if samples else None)
            except MechanismError as e:
                err.print(f"[bold red]error:[/] {e}", highlight=False, soft_wrap=True)
                bad = True
                continue
            th = design_thresholds(mech, cfg)
            with err.status(f"checking {f} …") if err.is_terminal and not as_json else nullcontext():
                ev = evaluate_design(mech, cfg, thresholds=th)
                dn = dense_check(mech, th.alpha_minus, dense) if dense else None
                located = locate_singularities(mech, ev)
            rep = check_report(mech, ev, dn, located)
            results.append((mech, rep))
            if not as_json:
                _render_check(mech, rep)
    except KeyboardInterrupt:
        err.print("[yellow]interrupted[/]")
        raise typer.Exit(EXIT_INTERRUPT)
    if as_json:
        reps = [r for _, r in results]
        _print_json(reps[0] if len(files) == 1 and len(reps) == 1 else reps)
    elif len(files) > 1:
        t = Table(title="summary", header_style="bold")
        for c in ("file", "verdict", "f_design", "reachability", "singularity", "dense"):
            t.add_column(c)
        for mech, r in results:
            d = r.get("dense")
            t.add_row(str(r["file"]), "[green]pass[/]" if r["ok"] else "[red]FAIL[/]", _fmt(r["f_design"], 4),
                      _fmt(r["reachability"], 4), _fmt(r["singularity"], 4),
                      "-" if d is None else ("pass" if d["ok"] else "FAIL"))
        out.print(t)
    if bad:
        raise typer.Exit(EXIT_USAGE)
    raise typer.Exit(0 if all(r["ok"] for _, r in results) else EXIT_FAIL)


def _render_check(mech, rep) -> None:
    names = [v.name for v in mech.end_effector]
    units = [mech.units.length if v.is_length else mech.units.angle for v in mech.end_effector]
    t = Table(title=f"{mech.name} ({rep['file']}): {len(rep['samples'])} samples, α− = {rep['alpha_minus']:.4g}",
              header_style="bold")
    t.add_column("target (" + ", ".join(f"{n} {u}" for n, u in zip(names, units)) + ")")
    t.add_column("reached")
    t.add_column("residual", justify="right")
    t.add_column("f_sing IK", justify="right")
    t.add_column("adversarial at", justify="right")
    t.add_column("f_sing adv", justify="right")
    t.add_column("culled", justify="right")
    for smp in rep["samples"]:
        tgt = ", ".join(f"{smp['target'][n]:.4g}" for n in names)
        ik, adv = smp["ik"], smp["adversarial"]
        where = ", ".join(f"{adv['end_effector'][n]:.4g}" for n in names)
        culled = adv["f_sing_culled"]
        t.add_row(tgt, "[green]yes[/]" if smp["reached"] else "[red]no[/]", _fmt(ik["residual"], 3),
                  _fmt(ik["f_sing"] if ik["f_sing"] is not None else np.inf, 4), where,
                  _fmt(adv["f_sing"] if adv["f_sing"] is not None else np.inf, 4),
                  "[red]" + _fmt(culled if culled is not None else np.inf, 3) + f" ({adv['kind']})[/]" if (culled is None or culled > 0) else "0")
    out.print(t)
    d = rep.get("dense")
    if d is not None:
        out.print(f"dense check: {d['cells']} cells in {d['seconds']:.1f} s; unreachable {d['unreachable']}, "
                  f"f_sing > α− {d['over_alpha_minus']}, two-way failures {d['two_way_failures']}; "
                  f"min σ_min FK {_fmt(d['min_sigma_fk'] or 0, 3)}, min σ_min BK {_fmt(d['min_sigma_bk'] or 0, 3)}, "
                  f"max f_sing {_fmt(d['max_f_sing'] if d['max_f_sing'] is not None else np.inf, 4)}")
    out.print(f"f_design = {rep['f_design']:.4g} (reachability {rep['reachability']:.4g}, singularity {rep['singularity']:.4g}); "
              f"{rep['seconds']:.2f} s")
    if rep["ok"]:
        out.print(f"[bold green]PASS[/] {rep['file']}")
    else:
        out.print(f"[bold red]FAIL[/] {rep['file']}: " + "; ".join(rep["verdict"]), soft_wrap=True)


# --------------------------------------------------------------------------- plot
@app.command()
@_guard
def plot(
    file: Path = typer.Argument(..., help="Mechanism file (YAML): the design to plot (the optimized one with --before)."),
    space: str = typer.Option("both", "--space", help="Maps: motor, ee, both, or none (only the drawing, with --draw)."),
    samples: bool = typer.Option(False, "--samples", help="Mark the IK (white) and adversarial (magenta) samples."),
    slice_: Optional[str] = typer.Option(None, "--slice", help="NAME=V,... fixed values (file units) of end-effector variables or motors not plotted (3 or more variables)."),
    sections: Optional[int] = typer.Option(None, "--sections", min=1, help="A panel of N sections of the last variable not fixed (3 or more variables)."),
    resolution: int = typer.Option(60, "--resolution", min=4, max=1000, help="Cells per axis of each map."),
    workers: int = typer.Option(0, "--workers", "-w", min=0, help="Processes for the maps (0: one per core); the result does not depend on it."),
    draw: bool = typer.Option(False, "--draw", help="Also draw the mechanism: at rest, at --motors and at the worst adversarial sample."),
    motors: Optional[str] = typer.Option(None, "--motors", help="NAME=V,... a pose (file units, others at 0) to draw and to mark on the maps."),
    before: Optional[Path] = typer.Option(None, "--before", help="The original design: a before/after figure, FILE being the result."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="OUT.png, OUT.svg or OUT.pdf (default: NAME_plot.png here); OUT.gif: an animation of the mechanism along the target box's boundary."),
    force: bool = typer.Option(False, "--force", help="Overwrite an existing output file."),
):
    """Maps of f_sing over motor and end-effector space (paper Fig. 2, 4, 6, 8) and drawings of the mechanism."""
    from ..atomic import write_atomic
    from ..io import load_mechanism, parse_assignments
    from ..kinematics import motor_values, rest_state, solve_forward_path
    from ..viz import FORMATS, boundary_motion_gif, design_figure, render

    spaces = {"motor": ("motor",), "ee": ("ee",), "both": ("motor", "ee"), "none": ()}.get(space)
    if spaces is None:
        raise MechanismError(f"unknown --space {space!r}; expected motor, ee, both or none", file="command line", path="--space")
    if not spaces and not draw:
        raise MechanismError("--space none leaves nothing to plot; add --draw", file="command line", path="--space")
    out_path = output if output is not None else Path(file.name.removesuffix(".yaml").removesuffix(".yml") + "_plot.png")
    fmt = out_path.suffix.lower().lstrip(".")
    if fmt not in FORMATS + ("gif",):
        raise MechanismError(f"cannot tell the figure format from {out_path.name!r}; name it .png, .svg, .pdf or .gif",
                             file="command line", path="-o")
    if out_path.exists() and not force:
        raise MechanismError(f"{out_path} exists; use --force to overwrite it", file=str(out_path))
    mech = load_mechanism(file)
    if fmt == "gif":
        with err.status("drawing the motion …") if err.is_terminal else nullcontext():
            try:
                data = boundary_motion_gif(mech)
            except ValueError as e:
                err.print(f"[red]cannot animate:[/] {e}", highlight=False)
                raise typer.Exit(EXIT_FAIL)
        write_atomic(out_path, data)
        out.print(f"wrote {out_path}", highlight=False)
        return
    orig = load_mechanism(before) if before is not None else None
    ee_names, m_names = [v.name for v in mech.end_effector], [m.name for m in mech.motors]
    sl = {}
    if slice_:
        try:
            given = parse_assignments(slice_, list(dict.fromkeys(ee_names + m_names)), "variables")
        except ValueError as e:
            raise MechanismError(str(e), file="command line", path="--slice") from None
        for k, v in given.items():  # file units -> SI
            sl[k] = v / (mech.ee_scales()[ee_names.index(k)] if k in ee_names else mech.motor_scales()[m_names.index(k)])
    poses = []
    if motors is not None:
        try:
            given = parse_assignments(motors, m_names, "motors")
        except ValueError as e:
            raise MechanismError(str(e), file="command line", path="--motors") from None
        target = motor_values(mech, rest_state(mech)).copy()
        for i, n in enumerate(m_names):
            if n in given:
                target[i] = given[n] / mech.motor_scales()[i]
        res = solve_forward_path(mech, target)
        if not res.success:
            err.print(f"[red]cannot draw --motors {motors}:[/] {res.message} (reached {100 * res.fraction:.4g}% of the way)",
                      highlight=False)
            raise typer.Exit(EXIT_FAIL)
        poses.append(("--motors pose", res.x))
    with err.status("computing the maps …") if err.is_terminal else nullcontext():
        fig, rasters = design_figure(mech, spaces, resolution, slice=sl, sections=sections, workers=workers,
                                     samples=samples, draw=draw, poses=poses, before=orig)
    write_atomic(out_path, render(fig, fmt))
    for r in rasters:
        feas = r.feasible
        rng = (f", f_sing {_fmt(float(np.min(r.f_sing[feas])), 4)} … {_fmt(float(np.max(r.f_sing[feas])), 4)}"
               if feas.any() else "")
        fixed = "".join(f", {k} = {_fmt(v * r.fixed_scales[k], 4)}" for k, v in r.fixed.items())
        out.print(f"{r.mechanism}: {'motor' if r.space == 'motor' else 'end-effector'} space "
                  f"({r.names[0]}, {r.names[1]}{fixed}): {int(feas.sum())} of {feas.size} cells feasible{rng}",
                  highlight=False)
    out.print(f"wrote {out_path}", highlight=False)


# --------------------------------------------------------------------------- bench
@app.command()
@_guard
def bench(
    repeat: int = typer.Option(200, "--repeat", min=3, help="Repetitions per kinematics timing (medians are reported)."),
    only: Optional[str] = typer.Option(None, "--only", help="Comma-separated parts: kinematics,sampling,plot,optimize (default: the first three)."),
    optimize: bool = typer.Option(False, "--optimize", help="Also run the full optimization of mechanisms/five_bar.yaml (minutes)."),
    table: bool = typer.Option(False, "--table", help="Reproduce the paper's Table I: optimize every shipped example it has (hours)."),
    examples: Optional[str] = typer.Option(None, "--examples", help="With --table: only these examples, comma-separated (e.g. five_bar,neck_2dof)."),
    write: Optional[Path] = typer.Option(None, "--write", help="With --table: write each optimized design to DIR/NAME.yaml (and its run to DIR/runs/NAME)."),
    force: bool = typer.Option(False, "--force", help="With --write: overwrite designs already there."),
    workers: Optional[int] = typer.Option(None, "--workers", min=0, help="Workers for the optimizations and maps (0: one per core)."),
    as_json: bool = typer.Option(False, "--json", help="Print the figures as JSON."),
):
    """Benchmarks (medians) of the kinematics core, sampling, maps and optimization on the shipped examples."""
    import os
    import platform

    from ..bench import (
        BENCH_CASES,
        kinematics_benchmark,
        plot_benchmark,
        sampling_benchmark,
        shipped,
    )
    from ..io import load_mechanism, resolve_config

    # --table / --optimize alone run only the optimizations (hours); --only adds other parts
    parts = set(only.split(",")) if only else (set() if (table or optimize) else {"kinematics", "sampling", "plot"})
    unknown = parts - {"kinematics", "sampling", "plot", "optimize"}
    if unknown:
        raise MechanismError(f"unknown part {sorted(unknown)[0]!r}; expected kinematics, sampling, plot or optimize",
                             file="command line", path="--only")
    if optimize:
        parts.add("optimize")
    result: dict = {"machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine(),
                                "python": platform.python_version()}}
    us = lambda x: f"{1e6 * x:.1f}"  # noqa: E731
    if "kinematics" in parts:
        rows = [kinematics_benchmark(load_mechanism(shipped(f)), far, repeat=repeat) for f, far in BENCH_CASES.items()]
        result["kinematics"] = rows
        if not as_json:
            t = Table(title=f"kinematics (medians of {repeat} runs, µs)", header_style="bold")
            t.add_column("")
            for r in rows:
                t.add_column(r["mechanism"], justify="right")
            for label, key, f in [("bodies", "bodies", str), ("rows × cols", None, None),
                                  ("warm FK solve, 1° step", "warm_fk", us), ("  its LM iterations", "warm_fk_iterations", str),
                                  ("one m×n lstsq step", "lstsq", us),
                                  ("ratio: warm FK / (iterations × lstsq)", "warm_fk_over_linear_algebra", lambda x: f"{x:.2f}"),
                                  ("one C + J evaluation", "eval_c_j", us), ("cold FK path from rest", "cold_path", us),
                                  ("  its steps", "cold_path_steps", str), ("one f_sing", "f_sing", us), ("one ds/da", "ds_da", us)]:
                cells = [f"{r['rows']}×{r['cols']}" if key is None else f(r[key]) for r in rows]
                t.add_row(label, *cells)
            out.print(t)
    if "sampling" in parts:
        sb = sampling_benchmark()
        result["sampling"] = sb
        if not as_json:
            t = Table(title=f"sampling (medians of {sb['repeat']} runs, s)", header_style="bold")
            for c in ("what", "seconds", "detail"):
                t.add_column(c, justify="left" if c != "seconds" else "right")
            for name, r in sb["evaluate_design"].items():
                t.add_row(f"evaluate_design, {name} ({r['targets']} targets)", f"{r['seconds']:.3f}",
                          f"f_design {r['f_design']:.4g}, {r['fk_solves']} FK solves")
            d = sb["dense_check"]
            t.add_row(f"check --dense {d['n']}, {d['mechanism']} ({d['cells']} cells)", f"{d['seconds']:.2f}",
                      f"{d['unreachable']} unreachable, {d['over_alpha_minus']} over α−")
            out.print(t)
    if "plot" in parts:
        n_w = workers if workers else (os.cpu_count() or 1)
        pb = plot_benchmark(workers=(1, n_w) if n_w > 1 else (1,))
        result["plot"] = pb
        if not as_json:
            secs = ", ".join(f"{w} worker{'s' if w > 1 else ''}: {t_:.1f} s" for w, t_ in pb["seconds"].items())
            out.print(f"maps: {pb['mechanism']} {pb['resolution']}×{pb['resolution']} in motor and end-effector space "
                      f"({pb['cells']} cells): {secs}" + ("; identical across workers" if pb.get("identical") else ""))
    if "optimize" in parts or table:
        from ..bench import PAPER_TABLE_I, optimization_benchmark, table_one

        def progress(info):
            if not as_json:
                err.print(f"  iteration {info['iteration']}: f_design {info['best_f_design']:.4g}, "
                          f"objective {info['best_objective']:.4g}, {info['seconds']:.0f} s", highlight=False)

        if table:
            only_set = None if not examples else {e.strip().removesuffix(".yaml") for e in examples.split(",") if e.strip()}
            if only_set:
                known = {f.removesuffix(".yaml") for f in PAPER_TABLE_I}
                if only_set - known:
                    raise MechanismError(f"unknown example {sorted(only_set - known)[0]!r}; expected one of "
                                         + ", ".join(sorted(known)), file="command line", path="--examples")
            on_result = None
            if write is not None:
                for f in PAPER_TABLE_I:
                    target = write / f
                    if (only_set is None or f.removesuffix(".yaml") in only_set) and target.exists() and not force:
                        raise MechanismError(f"{target} exists; use --force to overwrite it", file=str(target))
                write.mkdir(parents=True, exist_ok=True)

                def on_result(fname, res):
                    from dataclasses import replace

                    from ..atomic import write_atomic
                    from ..io import dump_mechanism

                    target = write / fname
                    header = _optimized_header(Path("mechanisms") / fname, res) + "\nWritten by linkopt bench --table."
                    write_atomic(target, dump_mechanism(replace(
                        res.mech, source=str(target),
                        description=_optimized_description(Path("mechanisms") / fname, res)), header))
                    err.print(f"wrote {target}", highlight=False)

            rows = table_one(shipped(""), load_mechanism, resolve_config, configs_dir=shipped("").parent / "configs",
                             workers=workers, callback=progress, only=only_set, on_result=on_result,
                             run_root=None if write is None else write / "runs")
        else:
            mech = load_mechanism(shipped("five_bar.yaml"))
            rows = [optimization_benchmark(mech, resolve_config(mech), workers=workers, callback=progress)]
            rows[0]["file"], rows[0]["paper"] = "five_bar.yaml", PAPER_TABLE_I["five_bar.yaml"]
        result["optimization"] = rows
        if table and write is not None:
            import json as _json

            from ..atomic import write_atomic

            write_atomic(write / "table.json", _json.dumps({"machine": result["machine"], "rows": rows}, indent=1,
                                                           default=str))
        if not as_json:
            t = Table(title="optimization (this machine) beside the paper's Table I (4-core i7-7700, C++)",
                      header_style="bold")
            for c in ("example", "|s|", "|p|", "#targets", "#iter.", "evals", "time", "f_design before → after",
                      "dense", "paper: #iter., time"):
                t.add_column(c, justify="left" if c in ("example", "dense") else "right")
            for r in rows:
                pp = r["paper"]
                dense_txt = "-" if "dense_passes" not in r else (
                    f"{'pass' if r['dense_passes'] else 'FAIL'} ({r['dense_cells']} cells, max f_sing "
                    f"{r['dense_max_f_sing']:.4g} vs α− {r['alpha_minus']:.4g})")
                t.add_row(r["file"], f"{r['s']} ({pp['s']})", f"{r['p']} ({pp['p']})", f"{r['targets']} ({pp['targets']})",
                          str(r["iterations"]), str(r["evaluations"]), _duration(r["seconds"]),
                          f"{r['f_design_before']:.3g} → {r['f_design_after']:.2g}", dense_txt,
                          f"{pp['iterations']}, {_duration(pp['seconds'])}")
            out.print(t)
    if as_json:
        _print_json(result)


def _duration(seconds: float) -> str:
    seconds = float(seconds)
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 3600:
        return f"{seconds / 60:.1f} min"
    return f"{int(seconds // 3600)} h {int(seconds % 3600 // 60):02d} min"


def main() -> None:  # console script
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
