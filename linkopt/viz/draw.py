r"""The mechanism drawn: every body as lines between its joint locations (a filled polygon
for three or more), joints marked by type, motors ringed, end-effector points as stars;
in 3-D (mplot3d), or in 2-D for a planar mechanism (all z equal, hinges along z).

Pure drawing of solved `State`\ s on `matplotlib.figure.Figure` objects (Agg
canvas, no pyplot). A point r (3,) of body i is drawn at its world position
p_i + R_i r (m; ground points as given), scaled to the file's length unit
(× 1 / length_scale); axis limits ``(3, 2)`` are a padded cube around every
drawn point.
"""

from __future__ import annotations

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon, Rectangle
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

from ..kinematics import State, motor_values, rest_state
from ..model import GROUND, Mechanism, is_planar_joint, joint_spec
from .style import BODY_COLOURS, GROUND_COLOUR, MAGENTA, with_unit

__all__ = ["is_planar", "draw_mechanism", "mechanism_figure", "limits_of", "state_title", "add_mech_axes",
           "pose_label"]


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
    return all(is_planar_joint(j) for j in mech.joints)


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


def limits_of(mechs_states, pad: float = 0.12, extra=()) -> np.ndarray:
    """(3, 2) axis limits (m) over all (mech, state) pairs, padded, as a cube."""
    P = np.vstack([_mechanism_points(m, s) for m, s in mechs_states] + [np.asarray(e).reshape(-1, 3) for e in extra])
    lo, hi = P.min(axis=0), P.max(axis=0)
    c, h = 0.5 * (lo + hi), 0.5 * (hi - lo)
    L = max(float(h.max()), 1e-6) * (1 + pad)
    return np.c_[c - L, c + L]



def _coords(p, s: float, planar: bool):
    return (p[0] * s, p[1] * s) if planar else (p[0] * s, p[1] * s, p[2] * s)


def _draw_bodies(ax, anchors: dict, st: State, colour_of, lw, alpha, z0, planar: bool, s: float,
                 fill: bool = True) -> None:
    """Every body of ``st`` as lines between its anchors (a filled polygon for three or more)."""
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
                pc = Poly3DCollection([seq[:-1] * s], facecolor=col, alpha=0.15 * alpha, edgecolor="none")
                ax.add_collection3d(pc)


def _draw_joints(ax, mech: Mechanism, state: State, planar: bool, s: float, motor_joints: set) -> list:
    """The joints marked by type (motors ringed; in 3-D, their axes); returns the types drawn."""
    seen_types = []
    for ji, j in enumerate(mech.joints):
        p = _world(state, j.body_b, j.at)
        mk, col, ms = j.spec.marker
        if j.type not in seen_types:
            seen_types.append(j.type)
        kw = dict(marker=mk, ms=ms, mfc=col, mec="black", mew=0.8, ls="", zorder=6)
        ax.plot(*[[c] for c in _coords(p, s, planar)], **kw)
        if ji in motor_joints:
            ax.plot(*[[c] for c in _coords(p, s, planar)], marker="o", ms=ms + 8, mfc="none", mec="black", mew=1.6,
                    ls="", zorder=5)
        if not planar and j.spec.drawn_axes:
            Ra, Rb = _rotation(state, j.body_a), _rotation(state, j.body_b)
            axes = [(Ra if b == "a" else Rb) @ j.axes[i] for i, b in enumerate(j.spec.drawn_axes)]
            half = 0.08 * mech.reference_length
            for ax_dir in axes:
                q0, q1 = p - half * ax_dir, p + half * ax_dir
                ax.plot([q0[0] * s, q1[0] * s], [q0[1] * s, q1[1] * s], [q0[2] * s, q1[2] * s], color=col, lw=1.2)
    return seen_types


def _set_view(ax, mech: Mechanism, planar: bool, limits: np.ndarray | None, s: float) -> None:
    """Limits (file units), axis labels and aspect."""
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


def _mechanism_legend(ax, mech: Mechanism, state: State, planar: bool, seen_types: list, motor_joints: set,
                      ghost: State | None, box: bool) -> None:
    hs = [Line2D([], [], ls="", marker=joint_spec(t).marker[0], ms=joint_spec(t).marker[2],
                 mfc=joint_spec(t).marker[1], mec="black", label=t) for t in seen_types]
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


def _draw_labels(ax, mech: Mechanism, state: State, anchors: dict, planar: bool, s: float) -> None:
    """Body names at their centroids (bold, on a white box) and joint names in small text
    beside the joint (joints at one point share one label)."""
    box = dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.7)
    for b, lst in anchors.items():
        if b == GROUND or not lst:
            continue
        c = np.mean([_world(state, b, r) for r, _ in lst], axis=0)
        ax.text(*_coords(c, s, planar), mech.body_name(b), fontsize=7.5, fontweight="bold", ha="center",
                va="center", color=BODY_COLOURS[b % len(BODY_COLOURS)], bbox=box, zorder=9)
    at: list = []  # [(point, [names])]
    for j in mech.joints:
        p = _world(state, j.body_b, j.at)
        for q, names in at:
            if np.allclose(p, q, atol=1e-9 + 1e-3 * mech.reference_length):
                names.append(j.name)
                break
        else:
            at.append((p, [j.name]))
    for p, names in at:
        if planar:
            ax.annotate(", ".join(names), xy=_coords(p, s, planar), xytext=(5, -9), textcoords="offset points",
                        fontsize=6.5, color="0.15", zorder=9)
        else:
            ax.text(*_coords(p, s, planar), "  " + ", ".join(names), fontsize=6.5, color="0.15", zorder=9)


def draw_mechanism(ax, mech: Mechanism, state: State | None = None, *, planar: bool | None = None,
                   ghost: State | None = None, limits: np.ndarray | None = None, legend: bool = True,
                   title: str | None = None, box: bool = True, labels: bool = True) -> None:
    """Draw the mechanism at ``state`` (default rest) on ``ax`` (2-D or 3-D axes),
    with ``ghost`` (e.g. the rest pose) in light grey behind it; lengths in file units.
    ``labels``: name the bodies (at their centroids) and the joints (False: no names)."""
    state = rest_state(mech) if state is None else state
    planar = is_planar(mech) if planar is None else planar
    s = 1.0 / mech.units.length_scale
    anchors = _body_anchors(mech)
    motor_joints = {m.joint for m in mech.motors}
    if ghost is not None:
        _draw_bodies(ax, anchors, ghost, lambda b: "0.75", 2.0, 0.8, 1, planar, s, fill=False)
    colours = {b: (GROUND_COLOUR if b == GROUND else BODY_COLOURS[b % len(BODY_COLOURS)]) for b in anchors}
    _draw_bodies(ax, anchors, state, colours.get, 3.0, 1.0, 2, planar, s)
    seen_types = _draw_joints(ax, mech, state, planar, s, motor_joints)
    for p in _ee_points(mech, state):
        ax.plot(*[[c] for c in _coords(p, s, planar)], marker="*", ms=15, mfc="gold", mec="black", mew=0.8, ls="",
                zorder=7)
    # the target box, where the end effector is a point's coordinates in the view
    if box:
        _draw_target_box(ax, mech, planar, s)
    if labels:
        _draw_labels(ax, mech, state, anchors, planar, s)
    _set_view(ax, mech, planar, limits, s)
    if title:
        ax.set_title(title, fontsize=10)
    if legend:
        _mechanism_legend(ax, mech, state, planar, seen_types, motor_joints, ghost, box)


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



def _motor_text(mech: Mechanism, state: State) -> str:
    """The motor values of ``state`` in file units: "motor_l = 10°, motor_r = −5°"."""
    a = motor_values(mech, state) * mech.motor_scales()
    u = mech.units
    unit = lambda m: u.angle if m.kind == "angle" else u.length  # noqa: E731
    return ", ".join(f"{m.name} = {with_unit(x, unit(m)).replace('-', '−')}" for m, x in zip(mech.motors, a))


def pose_label(mech: Mechanism, state: State) -> str:
    """A pose named by its motors: "pose at motor_l = 10°, motor_r = −5°"."""
    return f"pose at {_motor_text(mech, state)}"


def state_title(mech: Mechanism, state: State, label: str | None) -> str:
    """``label`` over the motor values of ``state`` (file units); without a label (or with a
    `pose_label`), "pose at …" on one line."""
    if label is None or label.startswith("pose at "):
        return pose_label(mech, state)
    return f"{label}\n{_motor_text(mech, state)}"


def add_mech_axes(fig: Figure, nr: int, nc: int, k: int, planar: bool):
    """Subplot k of an nr × nc grid: 2-D axes for a planar mechanism, else 3-D."""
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
    lim = limits_of([(mech, s) for s in allst])
    n = len(allst)
    fig = Figure(figsize=(5.2 * n, 5.2), layout="constrained")
    FigureCanvasAgg(fig)
    for k, st in enumerate(allst):
        ax = add_mech_axes(fig, 1, n, k + 1, planar)
        lab = "rest pose" if k == 0 else labels[k - 1]
        draw_mechanism(ax, mech, st, planar=planar, ghost=None if k == 0 else rest, limits=lim, legend=(k == 0),
                       title=state_title(mech, st, lab))
    fig.suptitle(title or f"{mech.name}", fontsize=12)
    return fig
