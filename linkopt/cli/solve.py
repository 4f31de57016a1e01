"""``linkopt solve``: the pose for motor values (FK) or end-effector values (BK)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape
from rich.table import Table

from ..errors import MechanismError
from .app import EXIT_FAIL, _guard, app, assigned, flag_error, parsed
from .render import (
    QUIET,
    err,
    finite,
    fmt,
    out,
    print_json,
    quiet_option,
    verbose_option,
    verbosity,
)

__all__ = ["solve"]


@app.command(epilog="Examples:\n\n- `linkopt solve mechanisms/five_bar.yaml --motors motor_l=10,motor_r=-5`\n- `linkopt solve mechanisms/five_bar.yaml --ee x=10,y=90 --json`")
@_guard
def solve(
    file: Path = typer.Argument(..., help="Mechanism file (YAML)."),
    motors: Optional[str] = typer.Option(None, "--motors", help="Forward kinematics: NAME=V,... in the file's units (others stay at 0)."),
    ee: Optional[str] = typer.Option(None, "--ee", help="Backward kinematics: NAME=V,... in the file's units (others stay at rest)."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON (format spec)."),
    allow_out_of_range: bool = typer.Option(False, "--allow-out-of-range", help="Solve for --motors beyond a motor's range (refused by default)."),
    quiet: bool = quiet_option(),
    verbose: bool = verbose_option("the path followed (steps, how far)"),
):
    """Solve the pose for motor values (FK) or end-effector values (BK), following a path from rest.

    A --motors value beyond the motor's range (joints.NAME.motor.range) is refused (exit 2) unless
    --allow-out-of-range. An --ee value outside the target box (end_effector.NAME.range) is solved,
    with a warning on stderr: the box is what the design should reach, not a limit of the mechanism.
    A passive joint's limit (joints.NAME.range, ranges, cone) is: the path stops at the first limit it
    crosses and the result names the joint and its limit (not solved, exit 1; JSON: limit.joints).

    --quiet prints only the result line (solved, or how far it got) and errors; --verbose adds a line on
    stderr saying how far the path from rest went. Piped, the tables are plain tab-separated lines.
    """
    level = verbosity(quiet, verbose)
    if (motors is None) == (ee is None):  # before the layers below load: a usage error is answered at once
        raise MechanismError("give exactly one of --motors NAME=V,... or --ee NAME=V,...", file="command line")
    from ..analysis import backward_document, design_thresholds, judge_backward
    from ..io import load_mechanism, pose_report, resolve_config
    from ..kinematics import end_effector_values, motor_values, rest_state, solve_backward_path, solve_forward_path
    from ..model import joint_hits
    mech = load_mechanism(file)
    s0 = rest_state(mech)
    if motors is not None:
        names, scale = [m.name for m in mech.motors], mech.motor_scales()
        target = assigned(motors, names, "motors", "--motors", scale, motor_values(mech, s0))
        if not allow_out_of_range:
            _motors_in_range(mech, parsed(motors, names, "motors", "--motors"))
        res = solve_forward_path(mech, target, s0, limits=True)
        kind = "forward"
    else:
        names, scale = [v.name for v in mech.end_effector], mech.ee_scales()
        target = assigned(ee, names, "end-effector variables", "--ee", scale, end_effector_values(mech, s0))
        _warn_outside_box(mech, parsed(ee, names, "end-effector variables", "--ee"))
        res = solve_backward_path(mech, target, s0, limits=True)
        kind = "backward"
    rep = pose_report(mech, res.x)
    data = {"ok": bool(res.success), "kind": kind, **rep}
    data["f_sing"] = finite(rep["f_sing"])
    data["fraction"] = float(res.fraction)
    if res.success and kind == "backward":  # the BK path does not see the FK's folds: do its motors give the pose?
        judged = judge_backward(mech, target, res.x, design_thresholds(mech, resolve_config(mech)))
        if not judged.ok:
            data["ok"], data["branch"] = False, backward_document(mech, judged, res.x)
            data["message"] = data["branch"]["text"]
    if not data["ok"]:
        data.setdefault("message", res.message)
        data["target"] = {n: float(v) for n, v in zip(names, target * scale)}
    if res.limits:
        data["limit"] = {"kind": "joint_limit", "joints": joint_hits(mech, res.limits)}
    if level > 0:
        err.print(f"{kind} path from rest: {100 * res.fraction:.4g}% of the way, {res.steps} steps "
                  f"({res.rejected} rejected), {res.nit} solver iterations", highlight=False)
    if as_json:
        print_json(data)
    else:
        _render_solve(mech, data, level)
    raise typer.Exit(0 if data["ok"] else EXIT_FAIL)


def _outside(value: float, lo: float, hi: float) -> bool:
    tol = 1e-9 * max(1.0, abs(lo), abs(hi))
    return not (lo - tol <= value <= hi + tol)


def _motors_in_range(mech, given: dict) -> None:
    """Refuse (exit 2) a given motor value (file units) beyond its motor's range."""
    scale = mech.motor_scales()
    for i, m in enumerate(mech.motors):
        if m.name not in given or m.range is None:
            continue
        lo, hi = m.range[0] * scale[i], m.range[1] * scale[i]
        if _outside(given[m.name], lo, hi):
            unit = mech.units.angle if m.kind == "angle" else mech.units.length
            raise flag_error(f"{m.name}={given[m.name]:g} is beyond the motor's range [{lo:g}, {hi:g}] {unit} "
                             f"(joints.{mech.joints[m.joint].name}.motor.range in {mech.source}); "
                             "add --allow-out-of-range to solve there anyway", "--motors")


def _warn_outside_box(mech, given: dict) -> None:
    """A warning on stderr for a given end-effector value (file units) outside the target box."""
    scale = mech.ee_scales()
    for i, v in enumerate(mech.end_effector):
        lo, hi = v.range[0] * scale[i], v.range[1] * scale[i]
        if v.name in given and _outside(given[v.name], lo, hi):
            unit = mech.units.length if v.is_length else mech.units.angle
            err.print(f"[yellow]warning:[/] --ee {v.name}={given[v.name]:g} is outside the target box "
                      f"[{lo:g}, {hi:g}] {unit} (end_effector.{v.name}.range); solving anyway", highlight=False,
                      soft_wrap=True)


def _render_solve(mech, data, level: int) -> None:
    if level == QUIET:
        _result_line(data)
        return
    lu, au = mech.units.length, mech.units.angle
    title = f"{mech.name}: {data['kind']} kinematics"
    t = Table(title=title, show_header=True, header_style="bold")
    t.add_column("variable")
    t.add_column("value", justify="right")
    t.add_column("unit")
    for m in mech.motors:
        t.add_row(f"motor {m.name}", fmt(data["motors"][m.name]), au if m.kind == "angle" else lu)
    for v in mech.end_effector:
        t.add_row(f"end effector {v.name}", fmt(data["end_effector"][v.name]), lu if v.is_length else au)
    t.add_row("f_sing", fmt(data["f_sing"] if data["f_sing"] is not None else float("inf")), "")
    t.add_row("σ_min FK", fmt(data["sigma_min_fk"]), "")
    t.add_row("σ_min BK", fmt(data["sigma_min_bk"]), "")
    if "clearance" in data:
        c = data["clearance"]
        pair = f" ({c['bodies'][0]} and {c['bodies'][1]})" if c["bodies"] else " (no pair to check)"
        t.add_row(f"clearance{pair}", fmt(c["min"] if c["min"] is not None else np.inf), lu)
    for m in mech.motors if "efforts" in data else ():
        t.add_row(f"effort {m.name}", fmt(data["efforts"][m.name]), "N·m" if m.kind == "angle" else "N")
    out.print(t)
    b = Table(title="body poses", header_style="bold")
    b.add_column("body")
    b.add_column(f"position ({lu})", justify="right")
    b.add_column(escape("quaternion [w, x, y, z]"), justify="right")
    for name, pose in data["bodies"].items():
        b.add_row(name, ", ".join(f"{x:.6g}" for x in pose["position"]), ", ".join(f"{x:.6f}" for x in pose["quaternion"]))
    out.print(b)
    _result_line(data)


def _result_line(data) -> None:
    if data["ok"]:
        out.print("[green]solved[/]")
    else:
        tgt = ", ".join(f"{k}={v:g}" for k, v in data["target"].items())
        if "limit" in data:
            out.print(f"[red]not solved:[/] {data['message']} on the way to {tgt} (the pose shown is the one at "
                      "the limit)")
            return
        if "branch" in data:
            out.print(f"[red]not solved:[/] {escape(data['message'])} (target {tgt}; the pose shown is the one the "
                      "backward path found)", soft_wrap=True)
            return
        out.print(f"[red]not solved:[/] {data['message']}; reached {100 * data['fraction']:.4g}% of the way to {tgt} "
                  "(the pose shown is the last one reached)")
