r"""Figures computed from a design: this module **computes** (unlike the drawing modules).

`design_figure` computes the rasters of f_sing (eq. 3, `linkopt.maps.raster`)
of a design (and of its original), **evaluates the design**
(`linkopt.analysis.evaluate_design`: IK samples, eq. 4, and adversarial
samples, eq. 5, under the run configuration it is given) and draws them
(`linkopt.viz.figures`). `write_before_after` writes such a before/after
figure into a run folder; `boundary_motion_gif` solves the motion along the
target box's boundary (BK, `linkopt.maps.contour`) and animates it.

The run configuration is an argument (a `linkopt.runconfig.RunConfig`, e.g. from
`linkopt.io.resolve_config`): viz does not read configuration files.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..analysis import design_thresholds, evaluate_design, target_grid
from ..atomic import write_atomic
from ..errors import ParameterError
from ..kinematics import end_effector_values, motor_values, rest_state
from ..maps import boundary_states, compute_rasters, is_grid, map_specs
from ..model import Mechanism
from ..runconfig import RunConfig
from .animation import motion_gif
from .draw import mechanism_figure, pose_label
from .figures import DesignRow, before_after_figure, overview_figure, render
from .grid import grid_figure
from .line import line_curve, line_figure
from .maps import maps_figure
from .samples import Samples, samples_from_evaluation, targets_only
from .style import fmt

__all__ = ["design_figure", "write_before_after", "boundary_motion_gif", "BEFORE_AFTER"]

#: the file `write_before_after` writes into the run folder
BEFORE_AFTER = "before_after.png"


def _samples(mech: Mechanism, config: RunConfig | None):
    """``(evaluation, Samples)`` of ``mech`` under ``config``."""
    if config is None:
        raise ParameterError("config", "marking the samples needs the run configuration "
                                       "(e.g. linkopt.io.resolve_config(mechanism))")
    ev = evaluate_design(mech, config)
    return ev, samples_from_evaluation(ev, mech)


def _yardstick(mech: Mechanism, config: RunConfig | None, samples: bool) -> tuple[float | None, Samples | None]:
    """``(α−, the target grid to mark without samples)`` of ``mech`` under ``config`` (None, None without)."""
    if config is None:
        return None, None
    am = design_thresholds(mech, config).alpha_minus
    k = int(config.sampling.per_dimension)
    return am, None if samples else targets_only(target_grid(mech, k), mech)


def _line_figure(mech, spaces, resolution, margin, config, samples, draw, poses, before):
    """`design_figure` of a 1-motor mechanism: curves (`linkopt.viz.line`), with the samples, the original
    design's curves and drawings as asked."""
    curves = [line_curve(mech, sp, 2 * resolution, margin) for sp in spaces]
    ev, smp = _samples(mech, config) if samples else (None, None)
    original = [line_curve(before, sp, 2 * resolution, margin) for sp in spaces] if before is not None else None
    drawings = []
    if draw:
        drawings = [("rest pose", rest_state(mech))]
        drawings += [(pose_label(mech, st) if label is None else label, st) for label, st in poses]
        if ev is not None and len(ev.adversarial):
            f = np.array([a.measure.f_sing for a in ev.adversarial], dtype=float)
            k = int(np.argmax(np.where(np.isfinite(f), f, np.inf)))
            drawings.append((f"adversarial sample, f_sing = {fmt(f[k])}", ev.adversarial[k].state))
    title = (f"{mech.name}: original and optimized design along its one motor" if before is not None else None)
    return line_figure(mech, curves, _yardstick(mech, config, True)[0], title, samples=smp, before=original,
                       drawings=drawings)


def _staged(progress, stage: str):
    """``progress`` with its stage named ``stage`` (None stays None)."""
    return None if progress is None else (lambda done, total, _stage: progress(done, total, stage))


def design_figure(mech: Mechanism, spaces=("motor", "ee"), resolution=60, *, slice: dict | None = None,
                  sections: int | None = None, workers: int = 1, config: RunConfig | None = None, samples: bool = False,
                  draw: bool = False, poses=(), before: Mechanism | None = None, margin: float = 0.25,
                  before_config: RunConfig | None = None, progress=None):
    """Compute what is needed and draw one figure; returns ``(figure, rasters)``.

    ``spaces``: maps to draw ("motor", "ee"; empty: only the drawing). ``slice``
    ({name: SI}), ``sections``: see `linkopt.maps.sections.map_specs`. ``samples``: mark the
    IK and adversarial samples of `linkopt.analysis.evaluate_design` under ``config``
    (the resolved run configuration; required with ``samples``). ``draw``: the mechanism
    at rest, at ``poses`` ([(label, State)], also marked on the maps) and, with samples,
    at the adversarial sample nearest a singularity. ``before``: the original design — a
    before/after figure (one row per design, the same axes and colour scale), its samples
    under ``before_config`` (default ``config``). With ``config``, the maps show each design's
    α− (`linkopt.analysis.design_thresholds`, as `linkopt check`) as a contour and on the
    colour bar, and, without samples, the target grid. A pose labelled None is titled by its
    motors ("pose at motor_l = 10°, …"). A 1-motor mechanism gets curves of f_sing along its
    motor and end-effector variable (`linkopt.viz.line`), no rasters (the other options unused).
    4 to 6 variables (without ``sections``) give a grid of sections, one per pair of variables
    (`linkopt.viz.grid`). ``progress(done, total, stage)``: told the half-maps computed, then the samples.
    """
    tell = progress or (lambda done, total, stage: None)
    spaces = tuple(spaces or ())
    if spaces and mech.n_motors == 1:  # no map: a curve along the one motor (or end-effector variable)
        return _line_figure(mech, spaces, resolution, margin, config, samples, draw, poses, before), []
    others = (before,) if before is not None else ()
    rasters = compute_rasters(mech, map_specs(mech, spaces, resolution, margin, slice, sections, others),
                              workers, progress=_staged(progress, "maps" if before is None else "maps, result")) \
        if spaces else []
    tell(0, 0, "samples")
    ev, smp = _samples(mech, config) if samples else (None, None)
    if before is not None:
        rb = compute_rasters(before, map_specs(before, spaces, resolution, margin, slice, sections, (mech,)),
                             workers, progress=_staged(progress, "maps, original")) if spaces else []
        cfg_b = config if before_config is None else before_config
        _, smp_b = _samples(before, cfg_b) if samples else (None, None)
    tell(0, 0, "drawing")
    if before is not None:
        (am_b, t_b), (am, t) = _yardstick(before, cfg_b, samples), _yardstick(mech, config, samples)
        if rasters and is_grid(mech, sections):
            rows = [DesignRow(before, rb, smp_b, label="original", alpha_minus=am_b, targets=t_b),
                    DesignRow(mech, rasters, smp, label="optimized", alpha_minus=am, targets=t)]
            return grid_figure(rows, f"{mech.name}: original and optimized design", draw=draw), rb + rasters
        fig = before_after_figure(before, mech, rb, rasters, smp_b, smp, draw=draw or not spaces,
                                  alpha_minus=(am_b, am), targets=(t_b, t))
        return fig, rb + rasters
    poses = [(pose_label(mech, st) if label is None else label, st) for label, st in poses]
    marks = [(label, motor_values(mech, st), end_effector_values(mech, st)) for label, st in poses]
    states = [st for _, st in poses]
    labels = [label for label, _ in poses]
    if ev is not None and draw and len(ev.adversarial):
        k = int(np.nanargmax(np.where(np.isfinite(smp.adv_f_sing), smp.adv_f_sing, np.inf)))
        states.append(ev.adversarial[k].state)
        labels.append(f"adversarial sample, f_sing = {fmt(smp.adv_f_sing[k])}")
    if not rasters:
        return mechanism_figure(mech, states, labels), []
    am, tg = _yardstick(mech, config, samples)
    if is_grid(mech, sections):
        row = DesignRow(mech, rasters, smp, states, labels, marks, alpha_minus=am, targets=tg)
        return grid_figure([row], draw=draw), rasters
    if draw:
        return overview_figure(mech, rasters, smp, states, labels, marks, alpha_minus=am, targets=tg), rasters
    return maps_figure(mech, rasters, smp, marks, alpha_minus=am, targets=tg), rasters


def write_before_after(before: Mechanism, after: Mechanism, config: RunConfig, folder, resolution: int = 60,
                       workers: int | None = None) -> list:
    """Before/after maps (with samples) and drawings as PNG into ``folder``
    (``before_after.png``); returns the paths written. For ``linkopt optimize --plots``."""
    if workers is None:
        workers = int(config.optimizer.workers or 0)
    fig, _ = design_figure(after, ("motor", "ee"), resolution, workers=workers, config=config, samples=True,
                           draw=True, before=before)
    path = Path(folder) / BEFORE_AFTER
    write_atomic(path, render(fig, "png"))
    return [path]


def boundary_motion_gif(mech: Mechanism, n: int = 60, fps: int = 12) -> bytes:
    """A GIF of the mechanism moving along the boundary of its target box."""
    states = boundary_states(mech, n)
    if not states:
        raise ValueError(f"{mech.name}: no point of the target box's boundary is reachable")
    return motion_gif(mech, states, fps=fps, title=f"{mech.name}: along the target box's boundary")

