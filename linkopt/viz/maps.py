r"""f_sing maps drawn (paper Fig. 2(f)(g), 4, 6, 8): one panel per `Raster`, and a figure of them.

Pure drawing on `matplotlib.figure.Figure` objects with the Agg canvas (no
pyplot, no global state); the rasters come from `linkopt.maps.raster`. A panel
shows f_sing = 1/σ_min(FK) + 1/σ_min(BK) (eq. 3) of its ``(ny, nx)`` cells on
the log colour scale of `linkopt.viz.style` (black: infeasible), motors beyond
their range hatched (////), passive joints beyond their limits hatched the other
way (`beyond_limits`), cells whose solid parts come closer than ``clearance.min`` crossed in red
(xx, outlined), the target box as a **magenta** contour in end-effector
space (solid: the boundary of its feasible part; dashed: the whole box) and
its BK image in motor space (dash-dotted), IK samples as **white** markers and
adversarial samples as **magenta** markers, joined by thin white lines, the
targets of the check (k^d grid points) as ``+`` (reached) and red ``×`` (out of
reach), and the pass/fail threshold f_sing = α− as a **cyan** contour (and a
line on the colour bar). Axes are in the file's units (SI × scale).
"""

from __future__ import annotations

import matplotlib
import numpy as np
from matplotlib import patheffects
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Rectangle

from ..model import Mechanism
from .samples import Samples, samples_on
from .style import MAGENTA, f_sing_cmap, f_sing_norm, with_unit

__all__ = ["draw_map", "beyond_limits", "maps_figure", "panel_title", "section_sets", "colourbar", "figure_legend", "LEGEND",
           "ALPHA_COLOUR", "COLLISION_COLOUR"]

#: the legend's labels, in their order
LEGEND = {"box": "target box", "feasible": "feasible part of the target box",
          "image": "its image in motor space (BK)", "alpha": "f_sing = α− (pass/fail threshold)",
          "ik": "IK samples", "adv": "adversarial samples", "pair": "IK sample → its adversarial sample",
          "reached": "target reached", "missed": "target out of reach", "target": "targets of the check",
          "infeasible": "infeasible", "range": "motor beyond its range",
          "joint_limit": "joint beyond its limit", "collision": "parts closer than clearance.min"}
ALPHA_COLOUR = "#00e5ff"
COLLISION_COLOUR = "#ff3030"
_IMAGE_LS = (0, (6, 2, 1.5, 2))  # dash-dot: the box's image in motor space


def panel_title(r) -> str:
    """The space of raster ``r`` and its section's fixed values (file units)."""
    space = "end-effector space" if r.space == "ee" else "motor space"
    if not r.fixed:
        return space
    scales = _fixed_scales(r)
    fixed = ", ".join(f"{k} = {with_unit(v * scales[k][0], scales[k][1])}" for k, v in r.fixed.items())
    return f"{space}, {fixed}"


def _fixed_scales(r) -> dict:
    return {k: (r.fixed_scales.get(k, 1.0), r.fixed_units.get(k, "SI")) for k in r.fixed}


def beyond_limits(r) -> tuple[np.ndarray, np.ndarray]:
    """Per cell ``(ny, nx)`` of a raster: feasible with a motor beyond its range, and feasible with a
    passive joint beyond its limit (what `draw_map` hatches)."""
    motors = (~r.motors_in_range) & r.feasible
    joints = np.zeros_like(motors) if r.joints_in_limits is None else (~r.joints_in_limits) & r.feasible
    return motors, joints


def _draw_out_of_range(ax, r, handles: list) -> None:
    """Motor values outside their ranges (EE maps): hatched ////; joints beyond their limits: \\\\."""
    X = np.linspace(r.extent[0], r.extent[1], len(r.x) + 1)
    Y = np.linspace(r.extent[2], r.extent[3], len(r.y) + 1)
    for out, hatch, key in zip(beyond_limits(r), ("////", "\\\\"), ("range", "joint_limit")):
        if out.any():
            ax.contourf(0.5 * (X[1:] + X[:-1]), 0.5 * (Y[1:] + Y[:-1]), out.astype(float), levels=[0.5, 1.5],
                        colors="none", hatches=[hatch])
            handles.append(Patch(facecolor="0.55", edgecolor="black", hatch=hatch, label=LEGEND[key]))
    hit = r.colliding if getattr(r, "clearance", None) is not None else None
    if hit is not None and hit.any():  # cells where solid parts come closer than clearance.min: red crosses
        with matplotlib.rc_context({"hatch.color": COLLISION_COLOUR, "hatch.linewidth": 1.2}):
            ax.contourf(0.5 * (X[1:] + X[:-1]), 0.5 * (Y[1:] + Y[:-1]), hit.astype(float), levels=[0.5, 1.5],
                        colors="none", hatches=["xx"])
        ax.contour(0.5 * (X[1:] + X[:-1]), 0.5 * (Y[1:] + Y[:-1]), hit.astype(float), levels=[0.5],
                   colors=[COLLISION_COLOUR], linewidths=1.2)
        handles.append(Patch(facecolor="none", edgecolor=COLLISION_COLOUR, hatch="xx", label=LEGEND["collision"]))


def _draw_box(ax, r, show_full_box: bool, handles: list) -> None:
    """The target box (dashed) and the box trace (solid)."""
    sx, sy = r.x_scale, r.y_scale
    if r.space == "ee" and show_full_box and np.all(np.isfinite(r.target_lower)):
        lo, hi = r.target_lower, r.target_upper
        ax.add_patch(Rectangle((lo[0] * sx, lo[1] * sy), (hi[0] - lo[0]) * sx, (hi[1] - lo[1]) * sy, fill=False,
                               edgecolor=MAGENTA, lw=1.0, ls=(0, (4, 3)), zorder=3))
        handles.append(Line2D([], [], color=MAGENTA, lw=1.0, ls=(0, (4, 3)), label="target box"))
    if r.contour is not None:
        ls = "-" if r.space == "ee" else _IMAGE_LS
        stroke = [patheffects.withStroke(linewidth=3.5, foreground="black")]
        ax.plot(r.contour[:, 0] * sx, r.contour[:, 1] * sy, color=MAGENTA, lw=2.0, ls=ls, zorder=4,
                path_effects=stroke)
        handles.append(Line2D([], [], color=MAGENTA, lw=2.0, ls=ls, path_effects=stroke,
                              label=LEGEND["feasible" if r.space == "ee" else "image"]))


def _draw_alpha(ax, r, alpha_minus: float | None, handles: list) -> None:
    """The contour f_sing = α− (the pass/fail threshold of `linkopt check`)."""
    if alpha_minus is None or not r.feasible.any() or len(r.x) < 2 or len(r.y) < 2:
        return
    f = np.where(r.feasible, r.f_sing, np.nan)
    if not (np.nanmin(f) < alpha_minus < np.nanmax(f)):
        return
    ax.contour(r.x * r.x_scale, r.y * r.y_scale, f, levels=[alpha_minus], colors=[ALPHA_COLOUR], linewidths=1.4,
               zorder=4.5)
    handles.append(Line2D([], [], color=ALPHA_COLOUR, lw=1.4, label=LEGEND["alpha"]))


def _draw_samples(ax, r, samples: Samples, sections: dict | None, handles: list) -> None:
    """IK samples (white), adversarial samples (magenta), a line between each pair shown."""
    sx, sy = r.x_scale, r.y_scale
    P, Q, mp, mq = samples_on(r, samples, sections)
    i, j = r.index
    for k in np.flatnonzero(mp & mq):
        ax.plot([P[k, i] * sx, Q[k, i] * sx], [P[k, j] * sy, Q[k, j] * sy], color="white", lw=0.8, alpha=0.6,
                zorder=5)
    if (mp & mq).any():
        handles.append(Line2D([], [], color="white", lw=0.8, alpha=0.6, path_effects=[
            patheffects.withStroke(linewidth=2.0, foreground="0.35")], label=LEGEND["pair"]))
    ax.scatter(P[mp, i] * sx, P[mp, j] * sy, s=36, c="white", edgecolors="black", linewidths=0.8, zorder=6)
    ax.scatter(Q[mq, i] * sx, Q[mq, j] * sy, s=42, marker="D", c=MAGENTA, edgecolors="black", linewidths=0.8,
               zorder=7)
    handles.append(Line2D([], [], ls="", marker="o", mfc="white", mec="black", label=LEGEND["ik"]))
    handles.append(Line2D([], [], ls="", marker="D", mfc=MAGENTA, mec="black", label=LEGEND["adv"]))
    if samples.reached is not None and samples.targets is not None:
        # the targets: in end-effector space where they are, in motor space at their IK sample's motors
        T = samples.targets if r.space == "ee" else P
        _target_marks(ax, T[mp, i] * sx, T[mp, j] * sy, np.asarray(samples.reached, bool)[mp], handles)


def _target_marks(ax, x, y, reached, handles: list) -> None:
    """Targets: ``+`` reached, red ``×`` out of reach (``reached`` None: all as ``+``, unjudged)."""
    if reached is None:
        ax.scatter(x, y, s=30, marker="+", c="white", linewidths=1.0, zorder=6.5)
        handles.append(Line2D([], [], ls="", marker="+", mec="0.3", ms=7, label=LEGEND["target"]))
        return
    if reached.any():
        ax.scatter(x[reached], y[reached], s=30, marker="+", c="black", linewidths=1.1, zorder=8.5)
        handles.append(Line2D([], [], ls="", marker="+", mec="black", ms=7, label=LEGEND["reached"]))
    if (~reached).any():
        ax.scatter(x[~reached], y[~reached], s=70, marker="X", c="red", edgecolors="white", linewidths=0.8,
                   zorder=8.6)
        handles.append(Line2D([], [], ls="", marker="X", mfc="red", mec="white", ms=8, label=LEGEND["missed"]))


def _draw_marks(ax, r, marks, handles: list) -> None:
    sx, sy = r.x_scale, r.y_scale
    for label, a, b in marks or []:
        v = b if r.space == "ee" else a
        if v is None:
            continue
        i, j = r.index
        ax.scatter([v[i] * sx], [v[j] * sy], s=160, marker="*", c="cyan", edgecolors="black", linewidths=0.8,
                   zorder=8)
        handles.append(Line2D([], [], ls="", marker="*", ms=11, mfc="cyan", mec="black", label=label))


def _finish_axes(ax, r, handles: list, legend: bool) -> None:
    """Limits, labels, aspect, title and (with ``legend``) the legend below the axes."""
    ax.set_xlim(r.extent[0], r.extent[1])
    ax.set_ylim(r.extent[2], r.extent[3])
    ax.set_xlabel(f"{r.names[0]} ({r.units[0]})")
    ax.set_ylabel(f"{r.names[1]} ({r.units[1]})")
    spans = (abs(r.extent[1] - r.extent[0]), abs(r.extent[3] - r.extent[2]))
    if r.units[0] == r.units[1] and max(spans) <= 2.5 * min(spans):
        ax.set_aspect("equal", adjustable="box")
    ax.set_title(panel_title(r), fontsize=10)
    if legend and handles:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=7.5,
                  frameon=False, handlelength=1.6, columnspacing=1.0)


def draw_map(ax, r, norm: LogNorm, samples: Samples | None = None, marks=None, sections: dict | None = None,
             legend: bool = False, show_full_box: bool = True, alpha_minus: float | None = None,
             targets: Samples | None = None):
    """Draw raster ``r`` on ``ax``; returns ``(image, legend handles)`` (the image for a
    colour bar; the handles for a figure legend, or drawn below the axes with ``legend``).

    ``marks``: list of (label, motors SI, end effector SI) to mark with cyan stars.
    ``sections``: {(space, fixed variable): the figure's section values}: samples are
    shown on the nearest section. ``alpha_minus``: the contour f_sing = α−. ``targets``:
    without ``samples``, the target grid to mark in end-effector space (`Samples` of
    `targets_only`).
    """
    im = ax.imshow(r.f_sing, origin="lower", extent=r.extent, cmap=f_sing_cmap(), norm=norm,
                   interpolation="nearest", aspect="auto")
    handles: list = []
    _draw_out_of_range(ax, r, handles)
    _draw_box(ax, r, show_full_box, handles)
    _draw_alpha(ax, r, alpha_minus, handles)
    if samples is not None and len(samples.ik_a):
        _draw_samples(ax, r, samples, sections, handles)
    elif targets is not None and r.space == "ee" and len(targets.ik_b):
        P, _, mp, _ = samples_on(r, targets, sections)
        i, j = r.index
        _target_marks(ax, P[mp, i] * r.x_scale, P[mp, j] * r.y_scale, None, handles)
    _draw_marks(ax, r, marks, handles)
    if not r.feasible.all():
        handles.append(Patch(facecolor="black", edgecolor="0.6", label=LEGEND["infeasible"]))
    _finish_axes(ax, r, handles, legend)
    return im, handles


def figure_legend(fig: Figure, handles) -> None:
    """One legend below the figure: each label once, in a fixed order."""
    seen, hs = set(), []
    order = list(LEGEND.values())
    for h in sorted(handles, key=lambda h: order.index(h.get_label()) if h.get_label() in order else 99):
        if h.get_label() not in seen:
            seen.add(h.get_label())
            hs.append(h)
    if hs:
        # about 2.6 in per entry at this size: a one-column figure takes two per row, not four
        per_row = max(1, min(4, int(fig.get_figwidth() // 2.6)))
        fig.legend(handles=hs, loc="outside lower center", ncol=min(len(hs), per_row), fontsize=8.5, frameon=False)


def section_sets(rasters) -> dict:
    """The section values of each fixed variable, per space: {(space, variable): values}."""
    out: dict = {}
    for r in rasters:
        for k, v in r.fixed.items():
            out.setdefault((r.space, k), set()).add(v)
    return {key: np.array(sorted(v)) for key, v in out.items()}


def colourbar(fig: Figure, im, axes, alpha_minus=(), cax=None) -> None:
    """One colour bar with one label; each α− (a number or several) a cyan line with the tick label "α−".
    ``cax``: the colour bar's own axes (else it takes room beside ``axes``)."""
    cb = fig.colorbar(im, ax=None if cax is not None else axes, cax=cax, extend="max", shrink=0.9, pad=0.02,
                      fraction=0.04)
    cb.set_label("f_sing = 1/σ_min(FK) + 1/σ_min(BK), log scale")
    values = []
    for a in sorted(float(a) for a in np.atleast_1d(alpha_minus if alpha_minus is not None else ()) if a):
        if not values or a > values[-1] * (1.0 + 1e-3):  # equal on the bar (e.g. a design that holds the other's α−)
            values.append(a)
    for k, a in enumerate(values):
        cb.ax.axhline(a, color=ALPHA_COLOUR, lw=2.0)
        name = "α−" if len(values) == 1 else f"α−{k + 1}"
        cb.ax.annotate(name, xy=(0.0, a), xycoords=("axes fraction", "data"), xytext=(-3, 0),
                       textcoords="offset points", ha="right", va="center", fontsize=9, color="black")


def maps_figure(mech: Mechanism, rasters, samples: Samples | None = None, marks=None, title: str | None = None,
                norm: LogNorm | None = None, ncols: int | None = None, alpha_minus: float | None = None,
                targets: Samples | None = None) -> Figure:
    """The maps of ``rasters`` side by side (motor space first, as in the paper);
    several sections of one space fill a row each. ``alpha_minus``: the threshold's
    contour and colour-bar line; ``targets``: the target grid (without ``samples``)."""
    norm = norm or f_sing_norm(rasters, include=() if alpha_minus is None else (alpha_minus,))
    groups = [[r for r in rasters if r.space == s] for s in ("motor", "ee")]
    groups = [g for g in groups if g]
    if all(len(g) == 1 for g in groups):
        groups = [[g[0] for g in groups]]
    nc = ncols or max(len(g) for g in groups)
    nr = len(groups)
    fig = Figure(figsize=(4.6 * nc + 1.2, 4.6 * nr + 0.8), layout="constrained")
    FigureCanvasAgg(fig)
    tol = section_sets(rasters)
    axes, im, handles = [], None, []
    for gi, g in enumerate(groups):
        for k, r in enumerate(g):
            ax = fig.add_subplot(nr, nc, gi * nc + k + 1)
            im, hs = draw_map(ax, r, norm, samples, marks, tol, alpha_minus=alpha_minus, targets=targets)
            handles += hs
            axes.append(ax)
    colourbar(fig, im, axes, alpha_minus)
    figure_legend(fig, handles)
    fig.suptitle(title or f"{mech.name}: proximity to singularities", fontsize=12)
    return fig
