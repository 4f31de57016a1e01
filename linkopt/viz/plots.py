r"""Figures: f_sing maps (paper Fig. 2(f)(g), 4, 6, 8) and the mechanism drawn.

The only module that imports matplotlib. It draws on `matplotlib.figure.Figure`
objects with the Agg canvas — no pyplot, no global state — and only draws: the
data come from `linkopt.raster` (maps) and from solved `State`\ s (drawings).

Maps: log-scale colour map of f_sing (bright near singularities, dark far from
them; the dark end of 'magma' is cut off so that **black** can mean
*infeasible*), one colour bar shared by all panels of a figure, the target box
as a **magenta** contour in end-effector space (solid: the boundary of its
feasible part; dashed: the whole box) and its BK image in motor space, IK
samples as **white** markers and adversarial samples as **magenta** markers.
Axes are in the file's units.

Drawings: every body as lines between its joint locations (a filled polygon
for three or more), joints marked by type, motors ringed, end-effector points
as stars; in 3-D (mplot3d), or in 2-D for a planar mechanism (all z equal).
"""

from __future__ import annotations

import io
from dataclasses import dataclass

import numpy as np
from matplotlib import colormaps, patheffects
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import ListedColormap, LogNorm
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch, Polygon, Rectangle

from ..kinematics import State, rest_state
from ..model import GROUND, Mechanism

__all__ = [
    "Samples",
    "samples_from_evaluation",
    "f_sing_cmap",
    "f_sing_norm",
    "draw_map",
    "maps_figure",
    "draw_mechanism",
    "mechanism_figure",
    "overview_figure",
    "before_after_figure",
    "render",
    "FORMATS",
    "motion_gif",
]

FORMATS = ("png", "svg", "pdf")
MAGENTA = "#ff00ff"
_OUTLINE = [patheffects.withStroke(linewidth=3.2, foreground="black")]

#: joint type -> (marker, colour, size)
JOINT_STYLE = {
    "revolute": ("o", "#1f77b4", 7),
    "prismatic": ("s", "#2ca02c", 7),
    "cylindrical": ("D", "#17becf", 7),
    "universal": ("^", "#ff7f0e", 8),
    "spherical": ("o", "#d62728", 9),
    "fixed": ("X", "#333333", 8),
}
BODY_COLOURS = ["#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3", "#8c8c8c",
                "#ccb974", "#64b5cd"]
GROUND_COLOUR = "#7f7f7f"


# --------------------------------------------------------------------------- samples
@dataclass
class Samples:
    """IK and adversarial samples to mark (SI, model order): motors and end effector."""

    ik_a: np.ndarray  # (k, n_m)
    ik_b: np.ndarray  # (k, n_b)
    adv_a: np.ndarray
    adv_b: np.ndarray
    adv_f_sing: np.ndarray  # (k,)
    targets: np.ndarray | None = None  # (k, n_b): each sample's target on the grid
    ee_names: tuple = ()


def samples_from_evaluation(ev, mech: Mechanism | None = None) -> Samples:
    """From a `linkopt.design.DesignEvaluation` (of ``mech``, whose variable names let single
    sections show only their layer of targets)."""
    k = len(ev.ik)
    st = lambda xs, n: np.array(xs, dtype=float).reshape(k, n)  # noqa: E731
    n_m = len(ev.ik[0].a) if k else 0
    n_b = len(ev.ik[0].b) if k else 0
    return Samples(
        ik_a=st([s.a for s in ev.ik], n_m), ik_b=st([s.b for s in ev.ik], n_b),
        adv_a=st([s.a for s in ev.adversarial], n_m), adv_b=st([s.b for s in ev.adversarial], n_b),
        adv_f_sing=np.array([s.measure.f_sing for s in ev.adversarial], dtype=float),
        targets=np.asarray(ev.targets, dtype=float).reshape(k, n_b),
        ee_names=tuple(v.name for v in mech.end_effector) if mech is not None else (),
    )


def _target_layer_mask(samples: Samples, fixed_ee: dict) -> np.ndarray:
    """Samples whose target lies on the grid layer nearest to each fixed end-effector value
    (a single section shows the samples of its layer of the target grid, not all projected)."""
    ok = np.ones(len(samples.targets), bool)
    for name, v in fixed_ee.items():
        if name not in samples.ee_names:
            continue
        col = samples.targets[:, samples.ee_names.index(name)]
        layers = np.unique(col)
        ok &= np.isclose(col, layers[np.argmin(np.abs(layers - v))])
    return ok


# --------------------------------------------------------------------------- colour
def f_sing_cmap():
    """'magma' without its darkest fifth (black is kept for infeasible cells)."""
    base = colormaps["magma"]
    cm = ListedColormap(base(np.linspace(0.2, 1.0, 256)), name="magma_f_sing")
    return cm.with_extremes(bad="black", over=base(1.0), under=base(0.2))


def f_sing_norm(rasters, vmin: float | None = None, vmax: float | None = None, decades: float = 2.0) -> LogNorm:
    """A log norm shared by ``rasters``: from the smallest f_sing (the most regular
    configuration) to ``decades`` decades above it (or to the largest, if smaller)."""
    vals = [r.f_sing[np.isfinite(r.f_sing)] for r in rasters]
    vals = np.concatenate(vals) if vals else np.zeros(0)
    lo = float(vals.min()) if vals.size else 1.0
    hi = float(vals.max()) if vals.size else 10.0
    vmin = lo if vmin is None else vmin
    vmax = min(hi, vmin * 10**decades) if vmax is None else vmax
    if not vmax > vmin:
        vmax = vmin * 10.0
    return LogNorm(vmin=vmin, vmax=vmax, clip=False)


def _fmt(v: float) -> str:
    return f"{v:.4g}"


def _val(v: float, unit: str) -> str:
    """A value with its unit: 20°, 35 mm."""
    return f"{_fmt(v)}°" if unit == "deg" else f"{_fmt(v)} {unit}"


def _panel_title(r) -> str:
    space = "end-effector space" if r.space == "ee" else "motor space"
    if not r.fixed:
        return space
    scales = _fixed_scales(r)
    fixed = ", ".join(f"{k} = {_val(v * scales[k][0], scales[k][1])}" for k, v in r.fixed.items())
    return f"{space}, {fixed}"


def _fixed_scales(r) -> dict:
    return {k: (r.fixed_scales.get(k, 1.0), r.fixed_units.get(k, "SI")) for k in r.fixed}


# --------------------------------------------------------------------------- maps
def _section_mask(r, values: np.ndarray, sets: dict | None) -> np.ndarray:
    """Which samples to show on the section of raster r (3 or more variables): those
    nearest to it among the sections of the figure; with a single section, all
    (projected onto it)."""
    if not r.fixed or values.size == 0:
        return np.ones(len(values), bool)
    ok = np.ones(len(values), bool)
    names = list(r.all_names)
    for k, v in r.fixed.items():
        vals = np.asarray((sets or {}).get(k, [v]))
        if len(vals) < 2:
            continue
        i = names.index(k)
        nearest = vals[np.argmin(np.abs(values[:, i][:, None] - vals[None, :]), axis=1)]
        ok &= nearest == v
    return ok


def draw_map(ax, r, norm: LogNorm, samples: Samples | None = None, marks=None, sections: dict | None = None,
             legend: bool = False, show_full_box: bool = True):
    """Draw raster ``r`` on ``ax``; returns ``(image, legend handles)`` (the image for a
    colour bar; the handles for a figure legend, or drawn below the axes with ``legend``).

    ``marks``: list of (label, motors SI, end effector SI) to mark with cyan stars.
    ``sections``: {(space, fixed variable): the figure's section values}: samples are
    shown on the nearest section.
    """
    im = ax.imshow(r.f_sing, origin="lower", extent=r.extent, cmap=f_sing_cmap(), norm=norm,
                   interpolation="nearest", aspect="auto")
    handles = []
    sx, sy = r.x_scale, r.y_scale
    # motor values outside their ranges (EE maps): hatched
    out = (~r.motors_in_range) & r.feasible
    if out.any():
        X = np.linspace(r.extent[0], r.extent[1], len(r.x) + 1)
        Y = np.linspace(r.extent[2], r.extent[3], len(r.y) + 1)
        ax.contourf(0.5 * (X[1:] + X[:-1]), 0.5 * (Y[1:] + Y[:-1]), out.astype(float), levels=[0.5, 1.5],
                    colors="none", hatches=["////"])
        handles.append(Patch(facecolor="0.55", edgecolor="black", hatch="////", label="motor beyond its range"))
    if r.space == "ee" and show_full_box and np.all(np.isfinite(r.target_lower)):
        lo, hi = r.target_lower, r.target_upper
        ax.add_patch(Rectangle((lo[0] * sx, lo[1] * sy), (hi[0] - lo[0]) * sx, (hi[1] - lo[1]) * sy, fill=False,
                               edgecolor=MAGENTA, lw=1.0, ls=(0, (4, 3)), zorder=3))
        handles.append(Line2D([], [], color=MAGENTA, lw=1.0, ls=(0, (4, 3)), label="target box"))
    if r.contour is not None:
        ax.plot(r.contour[:, 0] * sx, r.contour[:, 1] * sy, color=MAGENTA, lw=2.0, zorder=4,
                path_effects=[patheffects.withStroke(linewidth=3.5, foreground="black")])
        handles.append(Line2D([], [], color=MAGENTA, lw=2.0,
                              label="feasible part of the target box" if r.space == "ee"
                              else "its image in motor space (BK)"))
    if samples is not None and len(samples.ik_a):
        if r.space == "ee":
            P, Q = samples.ik_b, samples.adv_b
        else:
            P, Q = samples.ik_a, samples.adv_a
        i, j = r.index
        sets = {k: v for (sp, k), v in (sections or {}).items() if sp == r.space}
        mp, mq = _section_mask(r, P, sets), _section_mask(r, Q, sets)
        if samples.targets is not None and samples.ee_names:
            # single sections: the samples of the target layer at the end-effector slice
            single = {k: float(v[0]) for (sp, k), v in (sections or {}).items() if sp == "ee" and len(v) == 1}
            if r.space == "ee":
                single = {k: v for k, v in r.fixed.items() if len(sets.get(k, [v])) < 2}
            if single:
                layer = _target_layer_mask(samples, single)
                mp, mq = mp & layer, mq & layer
        for k in np.flatnonzero(mp & mq):
            ax.plot([P[k, i] * sx, Q[k, i] * sx], [P[k, j] * sy, Q[k, j] * sy], color="white", lw=0.8, alpha=0.6,
                    zorder=5)
        ax.scatter(P[mp, i] * sx, P[mp, j] * sy, s=36, c="white", edgecolors="black", linewidths=0.8, zorder=6)
        ax.scatter(Q[mq, i] * sx, Q[mq, j] * sy, s=42, marker="D", c=MAGENTA, edgecolors="black", linewidths=0.8,
                   zorder=7)
        handles.append(Line2D([], [], ls="", marker="o", mfc="white", mec="black", label="IK samples"))
        handles.append(Line2D([], [], ls="", marker="D", mfc=MAGENTA, mec="black", label="adversarial samples"))
    for label, a, b in marks or []:
        v = b if r.space == "ee" else a
        if v is None:
            continue
        i, j = r.index
        ax.scatter([v[i] * sx], [v[j] * sy], s=160, marker="*", c="cyan", edgecolors="black", linewidths=0.8,
                   zorder=8)
        handles.append(Line2D([], [], ls="", marker="*", ms=11, mfc="cyan", mec="black", label=label))
    if not r.feasible.all():
        handles.append(Patch(facecolor="black", edgecolor="0.6", label="infeasible"))
    ax.set_xlim(r.extent[0], r.extent[1])
    ax.set_ylim(r.extent[2], r.extent[3])
    ax.set_xlabel(f"{r.names[0]} ({r.units[0]})")
    ax.set_ylabel(f"{r.names[1]} ({r.units[1]})")
    spans = (abs(r.extent[1] - r.extent[0]), abs(r.extent[3] - r.extent[2]))
    if r.units[0] == r.units[1] and max(spans) <= 2.5 * min(spans):
        ax.set_aspect("equal", adjustable="box")
    ax.set_title(_panel_title(r), fontsize=10)
    if legend and handles:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2, fontsize=7.5,
                  frameon=False, handlelength=1.6, columnspacing=1.0)
    return im, handles


def _figure_legend(fig: Figure, handles) -> None:
    seen, hs = set(), []
    order = ["target box", "feasible part of the target box", "its image in motor space (BK)", "IK samples",
             "adversarial samples", "infeasible", "motor beyond its range"]
    for h in sorted(handles, key=lambda h: order.index(h.get_label()) if h.get_label() in order else 99):
        if h.get_label() not in seen:
            seen.add(h.get_label())
            hs.append(h)
    if hs:
        fig.legend(handles=hs, loc="outside lower center", ncol=min(len(hs), 4), fontsize=8.5, frameon=False)


def _section_sets(rasters) -> dict:
    """The section values of each fixed variable, per space: {(space, variable): values}."""
    out: dict = {}
    for r in rasters:
        for k, v in r.fixed.items():
            out.setdefault((r.space, k), set()).add(v)
    return {key: np.array(sorted(v)) for key, v in out.items()}


def _colourbar(fig: Figure, im, axes) -> None:
    cb = fig.colorbar(im, ax=axes, extend="max", shrink=0.9, pad=0.02, fraction=0.04)
    cb.set_label("f_sing = 1/σ_min(FK) + 1/σ_min(BK)   (log scale)")


def maps_figure(mech: Mechanism, rasters, samples: Samples | None = None, marks=None, title: str | None = None,
                norm: LogNorm | None = None, ncols: int | None = None) -> Figure:
    """The maps of ``rasters`` side by side (motor space first, as in the paper);
    several sections of one space fill a row each."""
    norm = norm or f_sing_norm(rasters)
    groups = [[r for r in rasters if r.space == s] for s in ("motor", "ee")]
    groups = [g for g in groups if g]
    if all(len(g) == 1 for g in groups):
        groups = [[g[0] for g in groups]]
    nc = ncols or max(len(g) for g in groups)
    nr = len(groups)
    fig = Figure(figsize=(4.6 * nc + 1.2, 4.6 * nr + 0.8), layout="constrained")
    FigureCanvasAgg(fig)
    tol = _section_sets(rasters)
    axes, im, handles = [], None, []
    for gi, g in enumerate(groups):
        for k, r in enumerate(g):
            ax = fig.add_subplot(nr, nc, gi * nc + k + 1)
            im, hs = draw_map(ax, r, norm, samples, marks, tol)
            handles += hs
            axes.append(ax)
    _colourbar(fig, im, axes)
    _figure_legend(fig, handles)
    fig.suptitle(title or f"{mech.name}: proximity to singularities", fontsize=12)
    return fig


# --------------------------------------------------------------------------- mechanism
def _body_anchors(mech: Mechanism) -> dict[int, list[tuple[np.ndarray, int | None]]]:
    """Per body index: its anchors at rest (rest-world coordinates), with the joint index (None: EE point)."""
    out: dict[int, list] = {GROUND: []}
    for i in range(mech.n_bodies):
        out[i] = []
    for ji, j in enumerate(mech.joints):
        out[j.body_a].append((np.asarray(j.at, float), ji))
        out[j.body_b].append((np.asarray(j.at, float), ji))
    for v in mech.end_effector:
        if v.kind == "point" and v.at is not None:
            if not any(np.allclose(v.at, p) for p, _ in out[v.body]):
                out[v.body].append((np.asarray(v.at, float), None))
    return out


def _world(state: State, body: int, r: np.ndarray) -> np.ndarray:
    if body == GROUND:
        return np.asarray(r, float)
    R = state.rotations()[body]
    return state.positions[body] + R @ r


def _rotation(state: State, body: int) -> np.ndarray:
    return np.eye(3) if body == GROUND else state.rotations()[body]


def is_planar(mech: Mechanism, tol: float = 1e-9) -> bool:
    """All joint locations (and end-effector points) at one z, all hinge axes along z."""
    P = mech.rest_points()
    if np.ptp(P[:, 2]) > tol * max(1.0, mech.reference_length):
        return False
    for j in mech.joints:
        if j.type in ("revolute", "cylindrical") and abs(abs(j.axis[2]) - 1.0) > 1e-9:
            return False
        if j.type == "prismatic" and abs(j.axis[2]) > 1e-9:
            return False
        if j.type in ("universal", "spherical"):
            return False
    return True


def _order_polygon(P: np.ndarray) -> np.ndarray:
    """Order points around their centroid in their best-fit plane."""
    c = P.mean(axis=0)
    Q = P - c
    _, _, Vt = np.linalg.svd(Q)
    u, v = Vt[0], Vt[1]
    ang = np.arctan2(Q @ v, Q @ u)
    return np.argsort(ang)


def _ee_points(mech: Mechanism, state: State) -> list[np.ndarray]:
    pts = []
    for v in mech.end_effector:
        if v.kind != "point":
            continue
        r = v.at if v.at is not None else mech.joints[v.joint].at
        p = _world(state, v.body, r)
        if not any(np.allclose(p, q) for q in pts):
            pts.append(p)
    return pts


def _mechanism_points(mech: Mechanism, state: State) -> np.ndarray:
    anchors = _body_anchors(mech)
    pts = [_world(state, b, r) for b, lst in anchors.items() for r, _ in lst]
    return np.array(pts).reshape(-1, 3)


def _limits(mechs_states, pad: float = 0.12, extra=()) -> np.ndarray:
    """(3, 2) axis limits (m) over all (mech, state) pairs, padded, as a cube."""
    P = np.vstack([_mechanism_points(m, s) for m, s in mechs_states] + [np.asarray(e).reshape(-1, 3) for e in extra])
    lo, hi = P.min(axis=0), P.max(axis=0)
    c, h = 0.5 * (lo + hi), 0.5 * (hi - lo)
    L = max(float(h.max()), 1e-6) * (1 + pad)
    return np.c_[c - L, c + L]


def draw_mechanism(ax, mech: Mechanism, state: State | None = None, *, planar: bool | None = None,
                   ghost: State | None = None, limits: np.ndarray | None = None, legend: bool = True,
                   title: str | None = None, box: bool = True) -> None:
    """Draw the mechanism at ``state`` (default rest) on ``ax`` (2-D or 3-D axes),
    with ``ghost`` (e.g. the rest pose) in light grey behind it; lengths in file units."""
    state = rest_state(mech) if state is None else state
    planar = is_planar(mech) if planar is None else planar
    s = 1.0 / mech.units.length_scale
    anchors = _body_anchors(mech)
    motor_joints = {m.joint for m in mech.motors}

    def coords(p):
        return (p[0] * s, p[1] * s) if planar else (p[0] * s, p[1] * s, p[2] * s)

    def body_lines(st: State, colour_of, lw, alpha, z0, fill=True):
        for b, lst in anchors.items():
            P = np.array([_world(st, b, r) for r, _ in lst]).reshape(-1, 3)
            if len(P) < 2:
                continue
            col = colour_of(b)
            if len(P) == 2:
                seq = P
            else:
                seq = P[_order_polygon(P)]
                seq = np.vstack([seq, seq[:1]])
            ls = "--" if b == GROUND else "-"
            if b == GROUND and lw > 2.5:
                lw_b, a_b = 1.8, 0.8 * alpha
            else:
                lw_b, a_b = lw, alpha
            if planar:
                ax.plot(seq[:, 0] * s, seq[:, 1] * s, color=col, lw=lw_b, alpha=a_b, ls=ls, zorder=z0,
                        solid_capstyle="round")
                if fill and len(P) > 2 and b != GROUND:
                    ax.add_patch(Polygon(seq[:, :2] * s, closed=True, facecolor=col, alpha=0.18 * alpha,
                                         edgecolor="none", zorder=z0 - 0.5))
            else:
                ax.plot(seq[:, 0] * s, seq[:, 1] * s, seq[:, 2] * s, color=col, lw=lw_b, alpha=a_b, ls=ls)
                if fill and len(P) > 2 and b != GROUND:
                    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

                    pc = Poly3DCollection([seq[:-1] * s], facecolor=col, alpha=0.15 * alpha, edgecolor="none")
                    ax.add_collection3d(pc)

    if ghost is not None:
        body_lines(ghost, lambda b: "0.75", 2.0, 0.8, 1, fill=False)
    colours = {b: (GROUND_COLOUR if b == GROUND else BODY_COLOURS[b % len(BODY_COLOURS)]) for b in anchors}
    body_lines(state, colours.get, 3.0, 1.0, 2)
    # joints
    seen_types = []
    for ji, j in enumerate(mech.joints):
        p = _world(state, j.body_b, j.at)
        mk, col, ms = JOINT_STYLE.get(j.type, ("o", "k", 7))
        if j.type not in seen_types:
            seen_types.append(j.type)
        kw = dict(marker=mk, ms=ms, mfc=col, mec="black", mew=0.8, ls="", zorder=6)
        ax.plot(*[[c] for c in coords(p)], **kw)
        if ji in motor_joints:
            ax.plot(*[[c] for c in coords(p)], marker="o", ms=ms + 8, mfc="none", mec="black", mew=1.6, ls="",
                    zorder=5)
        if not planar and j.type in ("revolute", "prismatic", "cylindrical", "universal"):
            Ra, Rb = _rotation(state, j.body_a), _rotation(state, j.body_b)
            axes = [Ra @ j.axes[0]] if j.type != "universal" else [Ra @ j.axes[0], Rb @ j.axes[1]]
            half = 0.08 * mech.reference_length
            for ax_dir in axes:
                q0, q1 = p - half * ax_dir, p + half * ax_dir
                ax.plot([q0[0] * s, q1[0] * s], [q0[1] * s, q1[1] * s], [q0[2] * s, q1[2] * s], color=col, lw=1.2)
    for p in _ee_points(mech, state):
        ax.plot(*[[c] for c in coords(p)], marker="*", ms=15, mfc="gold", mec="black", mew=0.8, ls="", zorder=7)
    # the target box, where the end effector is a point's coordinates in the view
    if box:
        _draw_target_box(ax, mech, planar, s)
    if limits is not None:
        ax.set_xlim(*(limits[0] * s))
        ax.set_ylim(*(limits[1] * s))
        if not planar:
            ax.set_zlim(*(limits[2] * s))
    lu = mech.units.length
    ax.set_xlabel(f"x ({lu})")
    ax.set_ylabel(f"y ({lu})")
    if planar:
        ax.set_aspect("equal", adjustable="box")
        ax.grid(True, lw=0.3, alpha=0.5)
    else:
        ax.set_zlabel(f"z ({lu})")
        ax.set_box_aspect((1, 1, 1), zoom=0.9)
    if title:
        ax.set_title(title, fontsize=10)
    if legend:
        hs = [Line2D([], [], ls="", marker=JOINT_STYLE[t][0], ms=JOINT_STYLE[t][2], mfc=JOINT_STYLE[t][1],
                     mec="black", label=t) for t in seen_types]
        if motor_joints:
            hs.append(Line2D([], [], ls="", marker="o", ms=13, mfc="none", mec="black", mew=1.6, label="motor"))
        if _ee_points(mech, state):
            hs.append(Line2D([], [], ls="", marker="*", ms=13, mfc="gold", mec="black", label="end effector"))
        hs.append(Line2D([], [], color=GROUND_COLOUR, ls="--", lw=2, label="ground"))
        if ghost is not None:
            hs.append(Line2D([], [], color="0.75", lw=2, label="rest pose"))
        if box and _box_in_view(mech, planar) is not None:
            hs.append(Line2D([], [], color=MAGENTA, lw=1.5, label="target box"))
        ax.legend(handles=hs, fontsize=7.5, loc="upper left", framealpha=0.85, ncol=1)


def _box_in_view(mech: Mechanism, planar: bool):
    """(i_x, i_y) of end-effector variables that are the x and y coordinates of one point, for a 2-D view."""
    if not planar:
        return None
    by_point: dict = {}
    for i, v in enumerate(mech.end_effector):
        if v.kind == "point":
            key = (v.body, v.joint, None if v.at is None else tuple(v.at))
            by_point.setdefault(key, {})[v.coordinate] = i
    for d in by_point.values():
        if 0 in d and 1 in d:
            return d[0], d[1]
    return None


def _draw_target_box(ax, mech: Mechanism, planar: bool, s: float) -> None:
    ij = _box_in_view(mech, planar)
    if ij is None:
        return
    i, j = ij
    lo, hi = mech.target_lower, mech.target_upper
    ax.add_patch(Rectangle((lo[i] * s, lo[j] * s), (hi[i] - lo[i]) * s, (hi[j] - lo[j]) * s, fill=False,
                           edgecolor=MAGENTA, lw=1.5, zorder=3))


def _state_title(mech: Mechanism, state: State, label: str | None) -> str:
    from ..kinematics import motor_values

    a = motor_values(mech, state) * mech.motor_scales()
    u = mech.units
    parts = [f"{m.name} = {_val(x, u.angle if m.kind == 'angle' else u.length)}" for m, x in zip(mech.motors, a)]
    head = label or "pose"
    return f"{head}\n" + ", ".join(parts)


def _add_mech_axes(fig: Figure, nr: int, nc: int, k: int, planar: bool):
    if planar:
        return fig.add_subplot(nr, nc, k)
    ax = fig.add_subplot(nr, nc, k, projection="3d")
    ax.view_init(elev=22, azim=-58)
    return ax


def mechanism_figure(mech: Mechanism, states=None, labels=None, title: str | None = None) -> Figure:
    """The mechanism at rest and at each of ``states`` (panels with the same limits;
    the rest pose is ghosted behind the others)."""
    states = list(states or [])
    labels = list(labels or [None] * len(states))
    planar = is_planar(mech)
    rest = rest_state(mech)
    allst = [rest] + states
    lim = _limits([(mech, s) for s in allst])
    n = len(allst)
    fig = Figure(figsize=(5.2 * n, 5.2), layout="constrained")
    FigureCanvasAgg(fig)
    for k, st in enumerate(allst):
        ax = _add_mech_axes(fig, 1, n, k + 1, planar)
        lab = "rest pose" if k == 0 else labels[k - 1]
        draw_mechanism(ax, mech, st, planar=planar, ghost=None if k == 0 else rest, limits=lim, legend=(k == 0),
                       title=_state_title(mech, st, lab))
    fig.suptitle(title or f"{mech.name}", fontsize=12)
    return fig


def overview_figure(mech: Mechanism, rasters, samples: Samples | None = None, states=None, labels=None,
                    marks=None, title: str | None = None, norm: LogNorm | None = None) -> Figure:
    """Drawings (rest, then ``states``) in the first row, maps in the second."""
    return _design_rows(None, [(mech, rasters, samples, states, labels, marks, None)], title, norm)


def before_after_figure(before: Mechanism, after: Mechanism, rasters_before, rasters_after,
                        samples_before: Samples | None = None, samples_after: Samples | None = None,
                        draw: bool = True, title: str | None = None, labels=("original", "optimized")) -> Figure:
    """Original (top row) and optimized (bottom row) design: drawing and maps, the same
    axes limits and colour scale in each column."""
    rows = [(before, rasters_before, samples_before, None, None, None, labels[0]),
            (after, rasters_after, samples_after, None, None, None, labels[1])]
    return _design_rows(draw, rows, title or f"{after.name}: {labels[0]} and {labels[1]} design", None,
                        one_row_each=True)


def _design_rows(draw, rows, title, norm, one_row_each: bool = False) -> Figure:
    """Rows of panels: per design, [drawings…] + [maps…]. With ``one_row_each`` every design
    is one row; otherwise a single design's drawings and maps form two rows."""
    all_r = [r for row in rows for r in row[1]]
    norm = norm or (f_sing_norm(all_r) if all_r else None)
    tol = _section_sets(all_r) if all_r else {}
    # shared drawing limits
    pairs = []
    for mech, _, _, states, *_ in rows:
        pairs += [(mech, rest_state(mech))] + [(mech, s) for s in (states or [])]
    lim = _limits(pairs)
    if one_row_each:
        n_draw = 1 if draw else 0
        nc = n_draw + max(len(r[1]) for r in rows)
        nr = len(rows)
        layout = []
        for mech, rasters, samples, states, labels, marks, label in rows:
            cells = [("mech", mech, rest_state(mech), None, f"{label}: rest pose")] if draw else []
            cells += [("map", r, samples, marks, label) for r in rasters]
            layout.append(cells)
    else:
        mech, rasters, samples, states, labels, marks, label = rows[0]
        states = list(states or [])
        labels = list(labels or [None] * len(states))
        drawings = [("mech", mech, rest_state(mech), None, "rest pose")]
        drawings += [("mech", mech, s, rest_state(mech), lab) for s, lab in zip(states, labels)]
        maps = [("map", r, samples, marks, None) for r in rasters]
        layout = [c for c in (drawings, maps) if c]
        nc = max(len(c) for c in layout)
        nr = len(layout)
    fig = Figure(figsize=(4.9 * nc + 1.2, 4.9 * nr + 0.8), layout="constrained")
    FigureCanvasAgg(fig)
    map_axes, im, handles = [], None, []
    first_mech = True
    for ri, cells in enumerate(layout):
        for ci, cell in enumerate(cells):
            k = ri * nc + ci + 1
            if cell[0] == "mech":
                _, mech, st, ghost, lab = cell
                planar = is_planar(mech)
                ax = _add_mech_axes(fig, nr, nc, k, planar)
                draw_mechanism(ax, mech, st, planar=planar, ghost=ghost, limits=lim, legend=first_mech,
                               title=_state_title(mech, st, lab))
                first_mech = False
            else:
                _, r, samples, marks, lab = cell
                ax = fig.add_subplot(nr, nc, k)
                im, hs = draw_map(ax, r, norm, samples, marks, tol)
                handles += hs
                if lab:
                    ax.set_title(f"{lab}: {_panel_title(r)}", fontsize=10)
                map_axes.append(ax)
    if im is not None:
        _colourbar(fig, im, map_axes)
    _figure_legend(fig, handles)
    if title is None:
        title = f"{rows[0][0].name}"
    fig.suptitle(title, fontsize=12)
    return fig


# --------------------------------------------------------------------------- output
def render(fig: Figure, fmt: str, dpi: int = 110) -> bytes:
    """The figure as bytes in ``fmt`` (png, svg or pdf)."""
    fmt = fmt.lower().lstrip(".")
    if fmt not in FORMATS:
        raise ValueError(f"unknown figure format {fmt!r}; expected one of {', '.join(FORMATS)}")
    buf = io.BytesIO()
    meta = {"Software": None} if fmt == "png" else ({"Date": None} if fmt == "svg" else {"CreationDate": None})
    fig.savefig(buf, format=fmt, dpi=dpi, metadata=meta)
    return buf.getvalue()


def motion_gif(mech: Mechanism, states, fps: int = 12, title: str | None = None) -> bytes:
    """A GIF of the mechanism through ``states`` (e.g. along the target box's boundary)."""
    import os
    import tempfile

    from matplotlib.animation import FuncAnimation, PillowWriter

    states = list(states)
    planar = is_planar(mech)
    lim = _limits([(mech, s) for s in states])
    fig = Figure(figsize=(5, 5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = _add_mech_axes(fig, 1, 1, 1, planar)
    rest = rest_state(mech)

    def frame(k):
        ax.clear()
        draw_mechanism(ax, mech, states[k], planar=planar, ghost=rest, limits=lim, legend=False,
                       title=title or mech.name)
        return []

    anim = FuncAnimation(fig, frame, frames=len(states), blit=False)
    fd, tmp = tempfile.mkstemp(suffix=".gif")
    os.close(fd)
    try:
        anim.save(tmp, writer=PillowWriter(fps=fps))
        with open(tmp, "rb") as f:
            return f.read()
    finally:
        os.unlink(tmp)


# --------------------------------------------------------------------------- whole figures
def design_figure(mech: Mechanism, spaces=("motor", "ee"), resolution=60, *, slice: dict | None = None,
                  sections: int | None = None, workers: int = 1, config: dict | None = None, samples: bool = False,
                  draw: bool = False, poses=(), before: Mechanism | None = None, margin: float = 0.25):
    """Compute what is needed and draw one figure; returns ``(figure, rasters)``.

    ``spaces``: maps to draw ("motor", "ee"; empty: only the drawing). ``slice``
    ({name: SI}), ``sections``: see `linkopt.raster.map_specs`. ``samples``: mark the
    IK and adversarial samples of `linkopt.design.evaluate_design` (``config``: the run
    configuration, default the mechanism's). ``draw``: the mechanism at rest, at
    ``poses`` ([(label, State)], also marked on the maps) and, with samples, at the
    adversarial sample nearest a singularity. ``before``: the original design — a
    before/after figure (one row per design, the same axes and colour scale).
    """
    from ..kinematics import end_effector_values, motor_values
    from .raster import compute_rasters, map_specs

    def evaluate(m):
        from ..analysis import evaluate_design
        from ..io import resolve_config

        return evaluate_design(m, config if config is not None else resolve_config(m, None))

    spaces = tuple(spaces or ())
    others = (before,) if before is not None else ()
    rasters = compute_rasters(mech, map_specs(mech, spaces, resolution, margin, slice, sections, others),
                              workers) if spaces else []
    ev = evaluate(mech) if samples else None
    smp = samples_from_evaluation(ev, mech) if ev is not None else None
    if before is not None:
        rb = compute_rasters(before, map_specs(before, spaces, resolution, margin, slice, sections, (mech,)),
                             workers) if spaces else []
        evb = evaluate(before) if samples else None
        fig = before_after_figure(before, mech, rb, rasters, samples_from_evaluation(evb, before) if evb else None, smp,
                                  draw=draw or not spaces)
        return fig, rb + rasters
    marks = [(label, motor_values(mech, st), end_effector_values(mech, st)) for label, st in poses]
    states = [st for _, st in poses]
    labels = [label for label, _ in poses]
    if ev is not None and draw and len(ev.adversarial):
        k = int(np.nanargmax(np.where(np.isfinite(smp.adv_f_sing), smp.adv_f_sing, np.inf)))
        states.append(ev.adversarial[k].state)
        labels.append(f"adversarial sample, f_sing = {_fmt(smp.adv_f_sing[k])}")
    if not rasters:
        return mechanism_figure(mech, states, labels), []
    if draw:
        return overview_figure(mech, rasters, smp, states, labels, marks), rasters
    return maps_figure(mech, rasters, smp, marks), rasters


def write_before_after(before: Mechanism, after: Mechanism, config: dict, folder, resolution: int = 60,
                       workers: int | None = None) -> list:
    """Before/after maps (with samples) and drawings as PNG into ``folder``
    (``before_after.png``); returns the paths written. For ``linkopt optimize --plots``."""
    from pathlib import Path

    from ..atomic import write_atomic

    if workers is None:
        workers = int(config.get("optimizer", {}).get("workers", 1) or 0)
    fig, _ = design_figure(after, ("motor", "ee"), resolution, workers=workers, config=config, samples=True,
                           draw=True, before=before)
    path = Path(folder) / "before_after.png"
    write_atomic(path, render(fig, "png"))
    return [path]


__all__ += ["design_figure", "write_before_after", "is_planar"]


def boundary_motion_gif(mech: Mechanism, n: int = 60, fps: int = 12) -> bytes:
    """A GIF of the mechanism moving along the boundary of its target box."""
    from .raster import boundary_states

    states = boundary_states(mech, n)
    if not states:
        raise ValueError(f"{mech.name}: no point of the target box's boundary is reachable")
    return motion_gif(mech, states, fps=fps, title=f"{mech.name}: along the target box's boundary")


__all__ += ["boundary_motion_gif"]
