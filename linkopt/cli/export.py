"""``linkopt export``: a design as a simulator model (MJCF for MuJoCo; URDF for the tree only)."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape

from ..errors import MechanismError
from .app import _guard, app, flag_error
from .outputs import check_output, write_output
from .render import out

__all__ = ["export"]

#: flag → export format (`linkopt.io.EXPORT_FORMATS`)
_FLAGS = {"--mjcf": "mjcf", "--urdf": "urdf"}


@app.command(epilog="Examples:\n\n- `linkopt export mechanisms/optimized/five_bar.yaml --mjcf five_bar.xml`\n- `linkopt export FILE --urdf tree.urdf`")
@_guard
def export(
    file: Path = typer.Argument(..., help="Mechanism file (YAML): the initial or an optimized design."),
    mjcf: Optional[Path] = typer.Option(None, "--mjcf", help="OUT.xml (or .mjcf): an MJCF model MuJoCo loads and simulates."),
    urdf: Optional[Path] = typer.Option(None, "--urdf", help="OUT.urdf: the kinematic tree only (URDF cannot close loops; the cut joints are listed)."),
    force: bool = typer.Option(False, "--force", help="Overwrite existing output files."),
):
    """Export the design to a simulator: --mjcf OUT.xml (MuJoCo), --urdf OUT.urdf (tree only), or both.

    The model is in metres and radians, every body at the world origin with the identity rotation at
    qpos = 0 (the file's rest pose). A spanning tree of the joints from the ground becomes MuJoCo
    joints (revolute → hinge, prismatic → slide, cylindrical → slide + hinge, universal → two hinges
    through a small body, spherical → ball, fixed → none); the joints it leaves out (one per loop,
    spherical where possible) close the loops exactly: spherical → one connect, revolute → two
    connects on its axis, fixed → weld, others → their joints on a small body welded to the other
    body. Bodies are capsules between their joint points; sites ee_NAMES mark the end-effector
    points; motors are position actuators (ctrl = the motor value in rad or m) with the file's
    ranges as ctrlrange and joint range. URDF has no loops: it gets the tree, and the joints it
    must leave out are listed in an XML comment and here (add them as constraints in your simulator).
    An existing output is refused unless --force; exit 2 for bad input.
    """
    from ..io import EXPORT_FORMATS, export_design, load_mechanism, suffix_problem
    outputs = [(flag, path) for flag, path in (("--mjcf", mjcf), ("--urdf", urdf)) if path is not None]
    if not outputs:
        raise MechanismError("nothing to export: give --mjcf OUT.xml and/or --urdf OUT.urdf", file="command line")
    for flag, path in outputs:
        check_output(path, flag, "OUT" + EXPORT_FORMATS[_FLAGS[flag]].suffixes[0])  # first: "." is a folder
        problem = suffix_problem(path, _FLAGS[flag])
        if problem:
            raise flag_error(problem, flag)
        if path.exists() and not force:
            raise flag_error(f"{path} exists; use --force to overwrite it", flag)
    if mjcf is not None and urdf is not None and mjcf.absolute() == urdf.absolute():
        raise flag_error("--mjcf and --urdf name the same file; name two files", "--urdf")
    mech = load_mechanism(file)
    for flag, path in outputs:
        fmt = EXPORT_FORMATS[_FLAGS[flag]]
        text, notes = export_design(mech, fmt.name)  # and one line per loop closure
        write_output(path, text, flag)
        out.print(f"wrote {escape(str(path))} ({fmt.title})", highlight=False)
        if notes:
            out.print(f"  {fmt.notes}:", highlight=False)
            for line in notes:
                out.print(f"    {escape(line)}", highlight=False, soft_wrap=True)
