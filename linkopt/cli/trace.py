"""``linkopt trace``: a trajectory of end-effector values turned into motor commands (or back).

`linkopt.viz` (matplotlib) is imported only with ``--plot``.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape

from ..errors import MechanismError
from .app import EXIT_FAIL, _guard, app
from .outputs import check_output, write_output
from .progress import task
from .render import NO_LIMIT, err, fmt, out

__all__ = ["trace"]


@app.command(epilog="Examples:\n\n- `linkopt trace mechanisms/optimized/five_bar.yaml --ee circle.csv -o motors.csv`\n- `linkopt trace FILE --motors motors.csv`")
@_guard(flags={"resolution": "--resolution"})
def trace(
    file: Path = typer.Argument(..., help="Mechanism file (YAML)."),
    ee: Optional[Path] = typer.Option(None, "--ee", help="PATH.csv of end-effector values (file units; optional t or time column): find the motor commands."),
    motors: Optional[Path] = typer.Option(None, "--motors", help="PATH.csv of motor values (file units; optional t or time column): find the end effector."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="OUT.csv to write (default: the CSV on stdout)."),
    plot: Optional[Path] = typer.Option(None, "--plot", help="OUT.png: the path over the end-effector map of f_sing."),
    partial: bool = typer.Option(False, "--partial", help="On a refused path, still write the rows before the failing one."),
    resolution: int = typer.Option(40, "--resolution", min=4, help="Cells per axis of the --plot map."),
    force: bool = typer.Option(False, "--force", help="Overwrite existing output files."),
    no_limit: bool = typer.Option(False, "--no-limit", help="Trace even a CSV estimated to take over 1 h or 4 GB (refused by default)."),
):
    """Map a trajectory to motor commands (--ee) or motor commands to the end effector (--motors).

    Each row is continued from the previous row's state (the first from the rest pose), so the
    whole path stays on the rest pose's assembly branch. The input CSV has a header naming the
    columns: every end-effector variable (--ee) or motor (--motors) of FILE, in the file's units,
    and optionally a time column t or time; blank lines and lines starting with # are skipped.
    The output CSV has the time column when the input had one, then one column per motor (or
    end-effector variable) named as in FILE, in its units, one row per input row.

    Exit 0: every row went through. Exit 1: the path was refused at a row that cannot be reached
    from the previous one (it leaves the reachable set or runs into a singularity), whose pose is
    within α− of a singularity (f_sing > α−, the design's pass/fail threshold), that needs a
    motor beyond its range, or that lies beyond a passive joint's limit (joints.NAME.range, ranges,
    cone: the path stops where it crosses the limit, even between two rows); the message names
    the row, its line, time and values (and the joint and its limit). Nothing is
    written then, unless --partial: the rows before the failing one. Exit 2: bad input (a CSV
    error names file:line).
    """
    import numpy as np
    from ..io import format_table, load_mechanism, read_table, resolve_config
    from ..usecases import refusal, trace_rows, variables
    if (ee is None) == (motors is None):
        raise MechanismError("give exactly one of --ee PATH.csv or --motors PATH.csv", file="command line")
    for path, flag, example in ((output, "-o", "OUT.csv"), (plot, "--plot", "OUT.png")):
        if path is not None:
            check_output(path, flag, example)
            if path.exists() and not force:
                raise MechanismError(f"{path} exists; use --force to overwrite it", file=str(path))
    mech = load_mechanism(file)
    kind = "bk" if ee is not None else "fk"
    ins, outs = variables(mech, kind), variables(mech, "fk" if kind == "bk" else "bk")
    if not no_limit:
        _within_limits(mech, ee if ee is not None else motors)
    table = read_table(ee if ee is not None else motors, ins[0],
                       "end-effector variables" if kind == "bk" else "motors")
    with task(f"trace {mech.name}", len(table.values)) as bar:
        res = trace_rows(mech, resolve_config(mech), table.values, kind, progress=bar.callback)
    rows = len(table.values) if res.ok else (res.done if partial else 0)
    if rows and (res.ok or partial):
        text = format_table(outs[0], res.outputs[:rows] * outs[1],
                            None if table.time is None else table.time[:rows], table.time_name or "t")
        if output is None:
            sys.stdout.write(text)
        else:
            write_output(output, text, "-o")
    if plot is not None:
        _plot(mech, table, ins, res, plot, resolution)
    if not res.ok:
        err.print(f"[red]refused:[/] {escape(refusal(mech, table, res))}", highlight=False, soft_wrap=True,
                  markup=True)
        raise typer.Exit(EXIT_FAIL)
    if output is not None:
        fmax = float(np.max(res.f_sing)) if len(res.f_sing) else 0.0
        out.print(f"[green]traced[/] {len(table.values)} rows to {output}: f_sing ≤ {fmt(fmax)} "
                  f"(α− = {fmt(res.alpha_minus)})",
                  highlight=False, soft_wrap=True)


def _within_limits(mech, path: Path) -> None:
    """Refuse, before it is parsed, a CSV whose rows (at most its lines) are estimated beyond the limits."""
    from ..analysis import estimate
    from ..io import count_lines
    try:
        lines = count_lines(path)
    except OSError:
        return  # reading it will say why
    e = estimate("trace rows", max(lines - 1, 0), 1, mech.n_bodies, over="", unit="rows")
    if not e.within:
        raise MechanismError(f"up to {e.n} rows give, on {mech.name}, {e.describe()}; split the path or {NO_LIMIT}",
                             file=str(path))


def _plot(mech, table, ins, res, path: Path, resolution: int) -> None:
    """The path (end-effector values) over the end-effector map(s) of f_sing, as PNG."""
    from ..viz import design_figure, render

    ee = table.values / ins[1] if res.kind == "bk" else res.outputs  # SI, NaN where FK did not get
    with task(f"trace {mech.name}: the map") as bar:
        fig, rasters = design_figure(mech, ("ee",), resolution, progress=bar.callback)
    for ax, r in zip(fig.axes, rasters):
        i, j = r.index
        ax.plot(ee[:, i] * r.x_scale, ee[:, j] * r.y_scale, "-", color="cyan", lw=2.0, label="path")
        if not res.ok and res.kind == "bk":
            ax.plot([ee[res.done, i] * r.x_scale], [ee[res.done, j] * r.y_scale], "x", color="red", ms=12, mew=3,
                    label="refused here")
        ax.legend(loc="upper right", fontsize=8)
    fig.suptitle(f"{mech.name}: the path of {Path(table.file).name} over the end-effector map of f_sing", fontsize=12)
    write_output(path, render(fig, path.suffix or ".png"), "--plot")
