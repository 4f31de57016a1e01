"""``linkopt plot``: maps of f_sing (paper Fig. 2, 4, 6, 8), drawings and animations of a mechanism.

`linkopt.viz` (matplotlib, ≈0.3 s to import) is imported when the command runs, not at start-up.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Optional

import typer

from ..errors import MechanismError
from .app import EXIT_FAIL, _guard, app, assigned, flag_error, parsed
from .outputs import check_output, write_output
from .progress import task
from .render import NO_LIMIT, err, fmt, out

__all__ = ["plot", "FLAGS"]

#: library parameter → flag ("": none, the message alone after ``command line:``)
FLAGS = {"resolution": "--resolution", "slice": "--slice", "sections": "--sections", "workers": "--workers",
         "space": "--space", "spaces": "--space", "samples": "--samples", "motors": "--motors", "before": "--before",
         "variable": ""}

_SPACES = {"motor": ("motor",), "ee": ("ee",), "both": ("motor", "ee"), "none": ()}


def _same_mechanism(mech, orig, before: Path):
    """--before must be the same mechanism (a redesign keeps the names of its bodies, joints, motors and
    end-effector variables), else exit 2 naming the first difference; returns ``orig``."""
    for what, names in (("bodies", lambda m: list(m.bodies)), ("joints", lambda m: [j.name for j in m.joints]),
                        ("motors", lambda m: [x.name for x in m.motors]),
                        ("end-effector variables", lambda m: [v.name for v in m.end_effector])):
        a, b = names(orig), names(mech)
        if a != b:
            raise flag_error(f"{before} is not the same mechanism as {mech.source}: its {what} are "
                             f"{', '.join(a) or 'none'}, not {', '.join(b) or 'none'}; give the design {mech.source} was "
                             "optimized from", "--before")
    return orig


@app.command(epilog="Examples:\n\n- `linkopt plot mechanisms/five_bar.yaml --samples --draw`\n- `linkopt plot mechanisms/optimized/five_bar.yaml --before mechanisms/five_bar.yaml -o before_after.png`")
@_guard(flags=FLAGS)
def plot(
    file: Path = typer.Argument(..., help="Mechanism file (YAML): the design to plot (the optimized one with --before)."),
    space: str = typer.Option("both", "--space", help="Maps: motor, ee, both, or none (only the drawing, with --draw)."),
    samples: bool = typer.Option(False, "--samples", help="Mark the IK (white) and adversarial (magenta) samples."),
    slice_: Optional[str] = typer.Option(None, "--slice", help="NAME=V,... fixed values (file units) of end-effector variables or motors not plotted (3 variables); with 4-6 variables, the point every section of the grid goes through (default: the rest pose, clipped into the ranges)."),
    sections: Optional[int] = typer.Option(None, "--sections", min=1, help="A panel of N sections of the last variable not fixed (3 or more variables; with 4-6, instead of the grid of sections)."),
    resolution: Optional[int] = typer.Option(None, "--resolution", min=4, help="Cells per axis of each map (default 60; 30 per section of a grid, 4-6 variables)."),
    workers: int = typer.Option(0, "--workers", "-w", min=0, help="Processes for the maps (0: one per core); the result does not depend on it."),
    draw: bool = typer.Option(False, "--draw", help="Also draw the mechanism: at rest, at --motors and at the worst adversarial sample."),
    motors: Optional[str] = typer.Option(None, "--motors", help="NAME=V,... a pose (file units, others at 0) to draw and to mark on the maps."),
    before: Optional[Path] = typer.Option(None, "--before", help="The original design: a before/after figure, FILE being the result (the same mechanism: names of bodies, joints, motors and end-effector variables alike, else exit 2)."),
    data: Optional[Path] = typer.Option(None, "--data", help="Also write the map arrays: OUT.npz (arrays per map) or OUT.csv (one row per cell)."),
    output: Optional[Path] = typer.Option(None, "-o", "--output", help="OUT.png, OUT.svg or OUT.pdf (default: NAME_plot.png here); OUT.gif: an animation of the mechanism along the target box's boundary."),
    force: bool = typer.Option(False, "--force", help="Overwrite an existing output file."),
    no_limit: bool = typer.Option(False, "--no-limit", help="Draw even maps estimated to take over 1 h or 4 GB (refused by default)."),
):
    """Maps of f_sing over motor and end-effector space (paper Fig. 2, 4, 6, 8) and drawings of the mechanism.

    With 4 to 6 variables, each space is a grid of sections, one per pair of variables (15 for 6),
    the lower triangle of a matrix (a corner plot), the other variables at the section point: the
    --slice values, else the rest pose's clipped into the target and motor ranges (printed).

    The map cells (resolution² × maps × sections) are bounded: maps estimated to take over 1 h or
    4 GB (`linkopt.analysis.estimate`) are refused with the estimate and the largest --resolution or
    --sections within the limits, unless --no-limit. -o is checked before any work: a folder, a
    read-only or full disk is refused (exit 2); a write that still fails is one line, exit 2.

    --data OUT.npz|OUT.csv writes the map arrays beside the figure (checked like -o): the axes'
    values in file units, f_sing, σ_min of FK and BK and the reachable mask, per map. The .npz
    holds map{k}_x, map{k}_y, map{k}_f_sing, map{k}_sigma_min_fk, map{k}_sigma_min_bk,
    map{k}_reachable and the string arrays names, x_names, y_names, x_units, y_units, spaces;
    the CSV one row per cell: map, x_name, x, y_name, y, f_sing, sigma_min_fk, sigma_min_bk,
    reachable (0/1; f_sing and σ empty where unreachable).

    The maps show α− (the pass/fail threshold of `linkopt check`) as a cyan contour and on the
    colour bar, and the targets of the check: + reached, red × out of reach (with --samples;
    the target grid alone otherwise). A 1-motor mechanism gets a curve of f_sing along its
    motor and its end-effector variable instead of maps.
    """
    from ..io import load_mechanism, resolve_config
    from ..maps import GRID_RESOLUTION, is_grid, map_count
    # matplotlib: see the module docstring
    from ..viz import DATA_FORMATS, FORMATS, boundary_motion_gif, design_figure, map_data, render

    spaces = _SPACES.get(space)
    if spaces is None:
        raise flag_error(f"unknown --space {space!r}; expected motor, ee, both or none", "--space")
    if not spaces and not draw:
        raise flag_error("--space none leaves nothing to plot; add --draw", "--space")
    out_path, fmt_ = _figure_path(file, output, force, FORMATS)
    data_fmt = _check_data(data, force, bool(spaces) and fmt_ != "gif", DATA_FORMATS)
    mech = load_mechanism(file)
    if fmt_ == "gif":
        return _write_gif(mech, out_path, boundary_motion_gif)
    orig = _same_mechanism(mech, load_mechanism(before), before) if before is not None else None
    grid = is_grid(mech, sections)
    resolution = resolution or (GRID_RESOLUTION if grid else 60)
    if spaces and not no_limit:
        _within_limits(mech, orig, map_count(mech, len(spaces), sections), resolution, sections, workers)
    sl = _slice(mech, slice_) if slice_ else {}
    poses = [(None, _pose(mech, motors))] if motors is not None else []  # titled "pose at motor_l = 10°, …"
    configs = {"config": resolve_config(mech, None), "before_config": None if orig is None else resolve_config(orig)}
    if spaces:  # the maps' clearance kernels compiled (once, said) here, not under the progress line or in workers
        from ..analysis import warm_up
        warm_up(mech, configs["config"], parts=True)
    with task(f"plot {mech.name}", unit="map halves") as bar:
        fig, rasters = design_figure(mech, spaces, resolution, slice=sl, sections=sections, workers=workers,
                                     samples=samples, draw=draw, poses=poses, before=orig, progress=bar.callback,
                                     **configs)
        bar.update(0, 0, stage=f"writing {out_path.name}")
        write_output(out_path, render(fig, fmt_), "-o")
    if data is not None:
        write_output(data, map_data(rasters, data_fmt), "--data")
    _print_grids(rasters) if grid else [_print_raster(r) for r in rasters]
    out.print(f"wrote {out_path}" + (f" and {data}" if data is not None else ""), highlight=False)


def _figure_path(file: Path, output: Path | None, force: bool, formats) -> tuple[Path, str]:
    """``-o`` (default NAME_plot.png here) and its format, checked before any work: not a folder,
    writable, space left, a known format, not an existing file without --force."""
    out_path = output if output is not None else Path(file.name.removesuffix(".yaml").removesuffix(".yml") + "_plot.png")
    check_output(out_path, "-o")
    fmt_ = out_path.suffix.lower().lstrip(".")
    if fmt_ not in formats + ("gif",):
        raise flag_error(f"cannot tell the figure format from {out_path.name!r}; name it .png, .svg, .pdf or .gif", "-o")
    if out_path.exists() and not force:
        raise MechanismError(f"{out_path} exists; use --force to overwrite it", file=str(out_path))
    return out_path, fmt_


def _write_gif(mech, out_path: Path, boundary_motion_gif) -> None:
    """``-o OUT.gif``: the motion along the target box's boundary; exit 1 if none of it is reachable."""
    with task(f"plot {mech.name}: the motion along the box"):
        try:
            data = boundary_motion_gif(mech)
        except ValueError as e:
            err.print(f"[red]cannot animate:[/] {e}", highlight=False)
            raise typer.Exit(EXIT_FAIL)
    write_output(out_path, data, "-o")
    out.print(f"wrote {out_path}", highlight=False)


def _check_data(data: Path | None, force: bool, maps: bool, formats) -> str | None:
    """``--data``: its format (npz or csv), checked before any work; None without it."""
    if data is None:
        return None
    if not maps:
        raise flag_error("writes the maps' arrays, and there are none with --space none or a .gif -o; "
                         "drop --data or plot maps", "--data")
    check_output(data, "--data", "NAME.npz")
    fmt_ = data.suffix.lower().lstrip(".")
    if fmt_ not in formats:
        raise flag_error(f"cannot tell the data format from {data.name!r}; name it .npz or .csv", "--data")
    if data.exists() and not force:
        raise MechanismError(f"{data} exists; use --force to overwrite it", file=str(data))
    return fmt_


def _within_limits(mech, orig, n_design: int, resolution: int, sections: int | None, workers: int) -> None:
    """Refuse (`MechanismError`) maps estimated beyond the limits (`linkopt.analysis.estimate`);
    ``n_design``: the maps of one design (`linkopt.maps.map_count`)."""
    from ..analysis import estimate
    n_maps = n_design * (2 if orig is not None else 1)
    maps = n_maps // (sections or 1)
    bodies = max(m.n_bodies for m in (mech, orig) if m is not None)
    w = min(workers or (os.cpu_count() or 1), 2 * n_maps)  # compute_rasters shares out the halves of the maps
    e = estimate("raster cells", resolution, 2, bodies, multiplier=n_maps, workers=w, over="")
    if e.within:
        return
    if sections:  # name the flag whose reduction helps most: the sections, unless the maps are too large alone
        es = estimate("raster cells", sections, 1, bodies, multiplier=maps * resolution ** 2, workers=w)
        if es.largest >= 1:
            raise flag_error(f"{sections} sections of {maps} map{'s' if maps > 1 else ''} at --resolution {resolution} "
                             f"give {es.describe()}; {NO_LIMIT}", "--sections")
    raise flag_error(f"{resolution} cells per axis of {n_maps} map{'s' if n_maps > 1 else ''} give {e.describe()}; "
                     f"{NO_LIMIT}", "--resolution")


def _slice(mech, text: str) -> dict:
    """``--slice NAME=V,...`` in SI, for end-effector variables or motors."""
    ee_names, m_names = [v.name for v in mech.end_effector], [m.name for m in mech.motors]
    given = parsed(text, list(dict.fromkeys(ee_names + m_names)), "variables", "--slice")
    sl = {}
    for k, v in given.items():  # file units -> SI
        sl[k] = v / (mech.ee_scales()[ee_names.index(k)] if k in ee_names else mech.motor_scales()[m_names.index(k)])
    return sl


def _pose(mech, motors: str):
    """The state at ``--motors`` (by a path from rest); exit 1 if it cannot be reached."""
    from ..kinematics import motor_values, rest_state, solve_forward_path
    m_names = [m.name for m in mech.motors]
    target = assigned(motors, m_names, "motors", "--motors", mech.motor_scales(), motor_values(mech, rest_state(mech)))
    res = solve_forward_path(mech, target)
    if not res.success:
        err.print(f"[red]cannot draw --motors {motors}:[/] {res.message} (reached {100 * res.fraction:.4g}% of the way)",
                  highlight=False)
        raise typer.Exit(EXIT_FAIL)
    return res.x


def _cells(r) -> str:
    import numpy as np
    feas = r.feasible
    rng = (f", f_sing {fmt(float(np.min(r.f_sing[feas])), 4)} … {fmt(float(np.max(r.f_sing[feas])), 4)}"
           if feas.any() else "")
    return f"{int(feas.sum())} of {feas.size} cells feasible{rng}"


def _print_grids(rasters) -> None:
    """Per grid (consecutive rasters of one space): the section point (file units), then a line per section."""
    groups: list[list] = []
    for r in rasters:
        if groups and groups[-1][0].space == r.space:
            groups[-1].append(r)
        else:
            groups.append([r])
    for g in groups:
        point = {}
        for r in g:
            point.update({k: f"{fmt(v * r.fixed_scales[k], 4)} {r.fixed_units[k]}" for k, v in r.fixed.items()})
        names = [k for k in g[0].all_names if k in point]
        out.print(f"{g[0].mechanism}: {'motor' if g[0].space == 'motor' else 'end-effector'} space, "
                  f"{len(g)} sections through {', '.join(f'{k} = {point[k]}' for k in names)}:", highlight=False)
        for r in g:
            out.print(f"  ({r.names[0]}, {r.names[1]}): {_cells(r)}", highlight=False)


def _print_raster(r) -> None:
    fixed = "".join(f", {k} = {fmt(v * r.fixed_scales[k], 4)}" for k, v in r.fixed.items())
    out.print(f"{r.mechanism}: {'motor' if r.space == 'motor' else 'end-effector'} space "
              f"({r.names[0]}, {r.names[1]}{fixed}): {_cells(r)}", highlight=False)
