"""The command line: ``linkopt solve | check | optimize | plot | bench``.

The only module that prints or exits. Exit status (spec): 0 done / passes,
1 the design fails or a solve could not be completed, 2 bad input or usage,
130 interrupted.
"""

from __future__ import annotations

import functools
import json
import sys
from pathlib import Path
from typing import List, Optional

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from .errors import MechanismError

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    help="Singularity-aware design optimization of multi-motor linkages (Maloisel et al., RA-L 2021).",
)
out = Console()
if not out.is_terminal:  # CI logs: wide enough for the sample tables
    out = Console(width=140)
err = Console(stderr=True)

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
    from .constraints import end_effector_values, motor_values
    from .io import load_mechanism
    from .kinematics import solve_backward_path, solve_forward_path
    from .report import parse_assignments, pose_report
    from .state import rest_state

    if (motors is None) == (ee is None):
        raise MechanismError("give exactly one of --motors NAME=V,... or --ee NAME=V,...", file="command line")
    mech = load_mechanism(file)
    s0 = rest_state(mech)
    if motors is not None:
        names = [m.name for m in mech.motors]
        try:
            given = parse_assignments(motors, names, "motors")
        except ValueError as e:
            raise MechanismError(str(e), file="command line", path="--motors") from None
        scale = mech.motor_scales()
        target = motor_values(mech, s0).copy()
        for i, n in enumerate(names):
            if n in given:
                target[i] = given[n] / scale[i]
        res = solve_forward_path(mech, target, s0)
        kind = "forward"
    else:
        names = [v.name for v in mech.end_effector]
        try:
            given = parse_assignments(ee, names, "end-effector variables")
        except ValueError as e:
            raise MechanismError(str(e), file="command line", path="--ee") from None
        scale = mech.ee_scales()
        target = end_effector_values(mech, s0).copy()
        for i, n in enumerate(names):
            if n in given:
                target[i] = given[n] / scale[i]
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
    from .design import design_thresholds, evaluate_design
    from .io import load_mechanism, resolve_config
    from .report import check_report
    from .sweep import dense_check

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
            with err.status(f"checking {f} …") if err.is_terminal and not as_json else _nullcontext():
                ev = evaluate_design(mech, cfg, thresholds=th)
                dn = dense_check(mech, th.alpha_minus, dense) if dense else None
            rep = check_report(mech, ev, dn)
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


class _nullcontext:
    def __enter__(self):
        return self

    def __exit__(self, *a):
        return False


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


# --------------------------------------------------------------------------- bench
@app.command()
@_guard
def bench(
    repeat: int = typer.Option(200, "--repeat", min=3, help="Repetitions per timing (medians are reported)."),
    as_json: bool = typer.Option(False, "--json", help="Print the figures as JSON."),
):
    """Benchmarks: medians of the kinematics core on the shipped examples."""
    from .bench import BENCH_CASES, kinematics_benchmark, shipped
    from .io import load_mechanism

    rows = []
    for fname, far in BENCH_CASES.items():
        mech = load_mechanism(shipped(fname))
        rows.append(kinematics_benchmark(mech, far, repeat=repeat))
    if as_json:
        _print_json({"kinematics": rows})
        return
    t = Table(title=f"kinematics (medians of {repeat} runs, microseconds)", header_style="bold")
    for col in ["mechanism", "bodies", "rows×cols", "warm FK (1°)", "iters", "lstsq", "ratio", "C+J eval",
                "cold path", "steps", "f_sing", "ds/da"]:
        t.add_column(col, justify="right" if col != "mechanism" else "left")
    us = lambda x: f"{1e6 * x:.1f}"  # noqa: E731
    for r in rows:
        t.add_row(r["mechanism"], str(r["bodies"]), f"{r['rows']}×{r['cols']}", us(r["warm_fk"]),
                  str(r["warm_fk_iterations"]), us(r["lstsq"]), f"{r['warm_fk_over_linear_algebra']:.2f}",
                  us(r["eval_c_j"]), us(r["cold_path"]), str(r["cold_path_steps"]), us(r["f_sing"]), us(r["ds_da"]))
    out.print(t)
    out.print("ratio = warm FK solve / (iterations × one m×n least-squares step with numpy.linalg.lstsq)")


def main() -> None:  # console script
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
