r"""1-motor mechanisms: f_sing (eq. 3) along the one motor, or the one end-effector variable, as a curve.

A map needs two variables; a mechanism with one motor (and so one end-effector
variable) gets a curve instead. `line_curve` samples ``n`` points over the
motor's range (``"motor"``, FK) or the target range enlarged by ``margin`` on each
side (``"ee"``, BK), solved by continuation outward from the point nearest the
rest value, each point from its solved neighbour (`linkopt.maps.solve_cell`),
so that the curve stays on the rest pose's branch; a point the path does not reach
(and every point beyond it) is NaN. `line_figure` draws the curves (log scale) with
α− as a horizontal line, the unreachable parts shaded and the target range marked.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from ..analysis import f_sing as f_sing_at
from ..kinematics import end_effector_values, motor_values, rest_state
from ..maps import solve_cell, space_kind, space_names, space_scales, space_units
from ..model import Mechanism
from .draw import add_mech_axes, draw_mechanism, is_planar, limits_of, state_title
from .maps import ALPHA_COLOUR
from .samples import Samples
from .style import MAGENTA

__all__ = ["Curve", "line_curve", "line_figure"]


@dataclass
class Curve:
    """f_sing along one variable: ``x`` (n,) SI, ``f_sing`` (n,) (NaN: not reached)."""

    space: str
    name: str
    unit: str
    scale: float  # file units per SI unit
    x: np.ndarray
    f_sing: np.ndarray
    lower: float | None = None  # the target range (end-effector curves), SI
    upper: float | None = None

    @property
    def reachable(self) -> np.ndarray:
        return ~np.isnan(self.f_sing)


def line_curve(mech: Mechanism, space: str, n: int = 120, margin: float = 0.25) -> Curve:
    """f_sing along the one motor (``"motor"``) or end-effector variable (``"ee"``) of ``mech``."""
    if space == "motor":
        lo, hi = (float(v[0]) for v in mech.motor_bounds())
        tl = th = None
    else:
        tl, th = float(mech.target_lower[0]), float(mech.target_upper[0])
        lo, hi = tl - margin * (th - tl), th + margin * (th - tl)
    x = np.linspace(lo, hi, max(int(n), 2))
    rest = rest_state(mech)
    values = (motor_values if space == "motor" else end_effector_values)
    v0 = float(values(mech, rest)[0])
    f = np.full(len(x), np.nan)
    k0 = int(np.argmin(np.abs(x - v0)))
    kind = space_kind(space)
    for step in (1, -1):
        st, sv = rest, np.array([v0])
        for k in range(k0 if step == 1 else k0 - 1, len(x) if step == 1 else -1, step):
            st = solve_cell(mech, kind, np.array([x[k]]), st, sv)
            if st is None:
                break
            sv, f[k] = np.array([x[k]]), f_sing_at(mech, st)
    return Curve(space, space_names(mech, space)[0], space_units(mech, space)[0],
                 float(space_scales(mech, space)[0]), x, f, tl, th)


def _drawings(fig, mech: Mechanism, drawings, first: int, n: int) -> None:
    if not drawings:
        return
    planar = is_planar(mech)
    states = [st for _, st in drawings]
    lim = limits_of([(mech, st) for st in states])
    for k, (label, st) in enumerate(drawings):
        ax = add_mech_axes(fig, 2, n, first + k + 1, planar)
        draw_mechanism(ax, mech, st, planar=planar, ghost=None if k == 0 else states[0], limits=lim,
                       legend=(k == 0), title=state_title(mech, st, label))


def _shade_unreachable(ax, c: Curve, xs) -> bool:
    """Shade the runs of unreached points (half a step beyond each); True if any."""
    bad = ~c.reachable
    h = 0.5 * (xs[1] - xs[0]) if len(xs) > 1 else 0.5
    k, any_ = 0, False
    while k < len(xs):
        if bad[k]:
            e = k
            while e + 1 < len(xs) and bad[e + 1]:
                e += 1
            ax.axvspan(xs[k] - h, xs[e] + h, color="0.15", alpha=0.85, lw=0)
            any_, k = True, e + 1
        else:
            k += 1
    return any_


def _mark_samples(ax, c: Curve, samples: Samples, handles: dict) -> None:
    """The IK samples (white, on the curve) and the adversarial samples (magenta, at their f_sing)."""
    ik = (samples.ik_a if c.space == "motor" else samples.ik_b)[:, 0]
    adv = (samples.adv_a if c.space == "motor" else samples.adv_b)[:, 0]
    ok = c.reachable
    if ok.sum() >= 2:
        y_ik = np.interp(ik, c.x[ok], c.f_sing[ok])
        ax.plot(ik * c.scale, y_ik, "o", mfc="white", mec="black", ms=6, zorder=5)
        handles["ik"] = Line2D([], [], ls="", marker="o", mfc="white", mec="black", label="IK samples")
    fin = np.isfinite(samples.adv_f_sing)
    ax.plot(adv[fin] * c.scale, samples.adv_f_sing[fin], "D", color=MAGENTA, ms=5, zorder=6)
    handles["adv"] = Line2D([], [], ls="", marker="D", color=MAGENTA, label="adversarial samples")


def line_figure(mech: Mechanism, curves: list[Curve], alpha_minus: float | None = None,
                title: str | None = None, *, samples: Samples | None = None, before: list[Curve] | None = None,
                drawings=()) -> Figure:
    """One panel per curve: f_sing (log scale) against the variable (file units). ``samples``: the IK and
    adversarial samples marked on the curves; ``before``: the original design's curves (one per curve,
    dashed, for a before/after figure); ``drawings``: ``[(label, State)]`` drawn beside the curves (the
    first is the rest pose's, ghosted behind the others)."""
    # the curves in a row; the drawings, if any, in a row below
    rows, n = (2 if drawings else 1), max(len(curves), len(drawings))
    fig = Figure(figsize=(5.6 * n + 0.6, 4.6 * rows), layout="constrained")
    FigureCanvasAgg(fig)
    handles: dict = {}
    for i, c in enumerate(curves):
        ax = fig.add_subplot(rows, n, i + 1)
        xs = c.x * c.scale
        if before is not None:
            b = before[i]
            ax.plot(b.x * b.scale, b.f_sing, color="0.45", lw=1.4, ls=(0, (5, 3)))
            handles["before"] = Line2D([], [], color="0.45", lw=1.4, ls=(0, (5, 3)), label="original design")
        ax.plot(xs, c.f_sing, color="#5b2a86", lw=1.8)
        handles["f_sing"] = Line2D([], [], color="#5b2a86", lw=1.8, label="f_sing = 1/σ_min(FK) + 1/σ_min(BK)"
                                   + (" (optimized)" if before is not None else ""))
        if samples is not None:
            _mark_samples(ax, c, samples, handles)
        if _shade_unreachable(ax, c, xs):
            handles["unreachable"] = Patch(facecolor="0.15", alpha=0.85, label="unreachable")
        if c.lower is not None:
            ax.axvline(c.lower * c.scale, color=MAGENTA, ls=(0, (4, 3)), lw=1.2)
            ax.axvline(c.upper * c.scale, color=MAGENTA, ls=(0, (4, 3)), lw=1.2)
            handles["box"] = Line2D([], [], color=MAGENTA, ls=(0, (4, 3)), lw=1.2, label="target range")
        if alpha_minus is not None:
            ax.axhline(alpha_minus, color=ALPHA_COLOUR, lw=1.6)
            handles["alpha"] = Line2D([], [], color=ALPHA_COLOUR, lw=1.6, label="α− (pass/fail threshold)")
        if np.isfinite(c.f_sing).any():
            ax.set_yscale("log")
        ax.set_xlim(xs[0], xs[-1])
        ax.set_xlabel(f"{c.name} ({c.unit})")
        ax.set_ylabel("f_sing (log scale)")
        ax.set_title("motor space" if c.space == "motor" else "end-effector space", fontsize=10)
        ax.grid(True, lw=0.3, alpha=0.5)
    _drawings(fig, mech, drawings, n, n)
    fig.legend(handles=list(handles.values()), loc="outside lower center", ncol=len(handles), fontsize=8.5,
               frameon=False)
    fig.suptitle(title or f"{mech.name}: proximity to singularities along its one motor", fontsize=12)
    return fig
