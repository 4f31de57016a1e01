"""``linkopt solve``: the pose for motor values (FK) or end-effector values (BK)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import numpy as np
import typer
from rich.table import Table

from ..errors import MechanismError
from ..io import load_mechanism, pose_report
from ..kinematics import (
    end_effector_values,
    motor_values,
    rest_state,
    solve_backward_path,
    solve_forward_path,
)
from .app import EXIT_FAIL, _guard, app, assigned
from .render import finite, fmt, out, print_json

__all__ = ["solve"]


@app.command()
@_guard
def solve(
    file: Path = typer.Argument(..., help="Mechanism file (YAML)."),
    motors: Optional[str] = typer.Option(None, "--motors", help="Forward kinematics: NAME=V,... in the file's units (others stay at 0)."),
    ee: Optional[str] = typer.Option(None, "--ee", help="Backward kinematics: NAME=V,... in the file's units (others stay at rest)."),
    as_json: bool = typer.Option(False, "--json", help="Print the result as JSON (format spec)."),
):
    """Solve the pose for motor values (FK) or end-effector values (BK), following a path from rest."""
    if (motors is None) == (ee is None):
        raise MechanismError("give exactly one of --motors NAME=V,... or --ee NAME=V,...", file="command line")
    mech = load_mechanism(file)
    s0 = rest_state(mech)
    if motors is not None:
        names, scale = [m.name for m in mech.motors], mech.motor_scales()
        target = assigned(motors, names, "motors", "--motors", scale, motor_values(mech, s0))
        res = solve_forward_path(mech, target, s0)
        kind = "forward"
    else:
        names, scale = [v.name for v in mech.end_effector], mech.ee_scales()
        target = assigned(ee, names, "end-effector variables", "--ee", scale, end_effector_values(mech, s0))
        res = solve_backward_path(mech, target, s0)
        kind = "backward"
    rep = pose_report(mech, res.x)
    data = {"ok": bool(res.success), "kind": kind, **rep}
    data["f_sing"] = finite(rep["f_sing"])
    data["fraction"] = float(res.fraction)
    if not res.success:
        data["message"] = res.message
        data["target"] = {n: float(v) for n, v in zip(names, target * scale)}
    if as_json:
        print_json(data)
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
        t.add_row(f"motor {m.name}", fmt(data["motors"][m.name]), au if m.kind == "angle" else lu)
    for v in mech.end_effector:
        t.add_row(f"end effector {v.name}", fmt(data["end_effector"][v.name]), lu if v.is_length else au)
    t.add_row("f_sing", fmt(data["f_sing"] if data["f_sing"] is not None else np.inf), "")
    t.add_row("σ_min FK", fmt(data["sigma_min_fk"]), "")
    t.add_row("σ_min BK", fmt(data["sigma_min_bk"]), "")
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
