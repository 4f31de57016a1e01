"""``linkopt info``: a quick look at a mechanism file, no sampling."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape
from rich.table import Table

from .app import _guard, app
from .render import fmt, out, print_json

__all__ = ["info"]


@app.command(epilog="Example:\n\n- `linkopt info mechanisms/five_bar.yaml`")
@_guard
def info(
    file: Path = typer.Argument(..., help="Mechanism file (YAML)."),
    config: Optional[Path] = typer.Option(None, "--config", "-c", help="Run configuration (for α−: sampling.alpha_factor; default: built-in defaults)."),
    as_json: bool = typer.Option(False, "--json", help="Print it as one JSON object."),
):
    """What a mechanism file declares, at a glance, without sampling (well under a second): name, description,
    units, bodies, joints, motors with their ranges, end-effector variables with their target ranges, design
    parameters with their bounds, the degrees of freedom at rest with the motors free and locked, f_sing at
    rest, α− and the reference length (file units). Exit 0, 2 on a file that cannot be read.
    """
    from ..io import info_report, load_mechanism, resolve_config
    mech = load_mechanism(file)
    rep = info_report(mech, resolve_config(mech, config))
    if as_json:
        print_json(rep)
        return
    _render(rep)


def _range(r) -> str:
    return "none" if r is None else f"[{fmt(r[0], 6)}, {fmt(r[1], 6)}]"


def _render(rep: dict) -> None:
    from ..model import joint_spec
    u = rep["units"]
    out.print(f"[bold]{escape(rep['name'])}[/] ({escape(str(rep['file']))})" + (f": {escape(rep['description'])}" if rep["description"] else ""),
              soft_wrap=True)
    out.print(f"units: {u['length']}, {u['angle']}; ground {escape(rep['ground'])}; "
              f"{len(rep['bodies'])} moving bodies: {escape(', '.join(rep['bodies']))}", soft_wrap=True)
    t = Table(title=f"{len(rep['joints'])} joints", header_style="bold")
    for c in ("joint", "type", "allows", "bodies", "motor"):
        t.add_column(c)
    for j in rep["joints"]:
        t.add_row(escape(j["name"]), j["type"], joint_spec(j["type"]).allows, escape(" → ".join(j["bodies"])),
                  escape(j["motor"] or "-"))
    out.print(t)
    t = Table(title="motors and end effector", header_style="bold")
    for c in ("", "name", "kind", "range"):
        t.add_column(c)
    for m in rep["motors"]:
        unit = u["angle"] if m["kind"] == "angle" else u["length"]
        t.add_row("motor", escape(m["name"]), f"{m['kind']} of {escape(m['joint'])}",
                  f"{_range(m['range'])} {unit}" if m["range"] is not None else "none (not limited)")
    for v in rep["end_effector"]:
        t.add_row("end effector", escape(v["name"]), v["kind"], f"{_range(v['range'])} {v['unit']} (targets)")
    out.print(t)
    if rep["design"]:
        t = Table(title=f"{len(rep['design'])} design parameters (file units)", header_style="bold")
        for c in ("name", "value", "bounds"):
            t.add_column(c)
        for d in rep["design"]:
            t.add_row(escape(d["name"]), fmt(d["value"], 6), _range(d["bounds"]))
        out.print(t)
    else:
        out.print("no design parameters (nothing to optimize)")
    dof, r = rep["dof"], rep["rest"]
    out.print(f"degrees of freedom at rest: {dof['motors_free']} with the motors free, {dof['motors_locked']} with "
              f"them locked")
    out.print(f"at rest: f_sing {fmt(r['f_sing'] if r['f_sing'] is not None else float('inf'), 4)} "
              f"(σ_min FK {fmt(r['sigma_min_fk'], 3)}, σ_min BK {fmt(r['sigma_min_bk'], 3)}); "
              f"α− {fmt(rep['alpha_minus'], 4)} ({'the file' if rep['alpha_minus_given'] else 'alpha_factor × f_sing at rest'}); "
              f"reference length {fmt(rep['reference_length'], 6)} {u['length']}", soft_wrap=True)
