"""``linkopt import``: a robot description people already have (URDF + loop closures, MJCF) as a mechanism file."""

from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer
from rich.markup import escape

from .app import _guard, app, flag_error
from .outputs import check_output, write_output
from .progress import task
from .render import out

__all__ = ["import_"]


@app.command("import")
@_guard(flags={"ee": "--ee", "box": "--box", "design": "--design", "closures": "--closures"})
def import_(
    model: Path = typer.Argument(..., help="The robot: a URDF (its loop closures in NAME.yaml or robot.yaml beside it) or an MJCF model (.xml)."),
    ee: List[str] = typer.Option([], "--ee", help="The end effector: FRAME (variables chosen for you), FRAME:x,y,z (a point's coordinates) or BODY:roll,pitch,yaw; repeat for several frames."),
    output: Optional[Path] = typer.Option(None, "--output", "-o", help="The mechanism file to write (default: MODEL's name + .linkopt.yaml beside it)."),
    box: Optional[str] = typer.Option(None, "--box", help="Target ranges in mm and deg, x=-10..10,y=...: default, the largest box around rest whose corners and faces check reaches."),
    design: Optional[str] = typer.Option(None, "--design", help="JOINT,...: joints whose locations the optimizer may move (default: none)."),
    closures: Optional[Path] = typer.Option(None, "--closures", help="The URDF's loop-closure file (closed_loop, type, name_mot), if not beside it."),
    box_seconds: float = typer.Option(30.0, "--box-seconds", min=1.0, help="Time limit of the proposed box's search (s)."),
    force: bool = typer.Option(False, "--force", help="Overwrite the output file if it exists."),
):
    """Import a closed-loop robot: a URDF with its loop closures (the extended-URDF convention for parallel
    robots: closed_loop, type 3d/6d, name_mot, joint_name/joint_type) or an MJCF model (loops closed by
    equality connect/weld, motors its actuators). Writes a commented linkopt mechanism file (mm, deg)
    whose rest pose is the robot's assembled pose (loops that do not close at zero joint values, or at
    qpos0, are assembled), without what does not carry the end effector (a biped's other leg), after
    making DOF equal the motors (a weld that over-constrains its loop is relaxed, a joint that turns
    with no motor to drive it is tightened; each change is printed and written beside the joint). Then `linkopt info`, `check` or `export --mjcf` the file. Exit 0, or 2
    for bad input (a missing file, malformed XML, an unknown frame, a floating joint: one line, with
    file:line where known); MJCF needs MuJoCo (pip install "linkopt\\[mujoco]").
    """
    from ..io import box_sentence, find_closures_file, import_mechanism, info_report, resolve_config
    if not ee:
        raise flag_error("name the end effector: --ee FRAME (variables chosen for you), --ee FRAME:x,y,z "
                         "or --ee BODY:roll,pitch,yaw", "--ee")
    target = output if output is not None else model.with_name(model.stem + ".linkopt.yaml")
    found = closures if closures is not None else find_closures_file(model)
    inputs = {model.absolute()} | ({Path(found).absolute()} if found is not None else set())
    if target.absolute() in inputs:
        raise flag_error(f"{target} is an input; name another file", "-o")
    if target.suffix.lower() not in (".yaml", ".yml"):
        raise flag_error(f"name the mechanism file NAME.yaml, got {target.name!r}", "-o")
    check_output(target, "-o", "NAME.yaml")
    if target.exists() and not force:
        raise flag_error(f"{target} exists; use --force to overwrite it", "-o")
    joints = [j.strip() for j in (design or "").split(",") if j.strip()]
    with task(f"import {model}", unit="IK samples") as bar:
        res = import_mechanism(model, ee, box=box, design=joints, closures=closures, box_seconds=box_seconds,
                               progress=bar.callback)
    mech = res.mechanism
    write_output(target, res.text, "-o")
    m = res.model
    out.print(f"read {escape(m.source)} ({m.format}): {len(m.bodies)} bodies, {len(m.joints)} joints, "
              f"{len(m.closures)} loop closure{'s' if len(m.closures) != 1 else ''}, "
              f"{mech.n_motors} motor{'s' if mech.n_motors != 1 else ''}", highlight=False, soft_wrap=True)
    for line in m.notes:
        out.print(f"  note: {escape(line)}", highlight=False, soft_wrap=True)
    for line in res.changes:
        out.print(f"  changed: {escape(line)}", highlight=False, soft_wrap=True)
    for line in res.ee:
        out.print(f"  {escape(line)}", highlight=False, soft_wrap=True)
    u = mech.units
    ranges = ", ".join(f"{v.name} {v.range[0] * s:.6g}..{v.range[1] * s:.6g} {u.length if v.is_length else u.angle}"
                       for v, s in zip(mech.end_effector, mech.ee_scales()))
    how = "given" if res.box is None else box_sentence(mech, res.box)
    out.print(f"  target box: {escape(ranges)}; {escape(how)}", highlight=False, soft_wrap=True)
    dof = info_report(mech, resolve_config(mech))["dof"]
    out.print(f"  degrees of freedom at rest: {dof['motors_free']} with the motors free ({mech.n_motors} motors), "
              f"{dof['motors_locked']} with them locked", highlight=False)
    out.print(f"wrote {escape(str(target))}", highlight=False, soft_wrap=True)
