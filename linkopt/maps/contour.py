r"""The target box's boundary, traced by backward kinematics (the magenta contour of Fig. 2(f)).

The boundary of the target box of two end-effector variables (at the
section's fixed values, SI) is traced by BK along rays from a reachable
centre (the rest values, clipped to the box, or the box's centre): each ray
ends at its boundary point or, where that is out of reach, where the
continuation stops — the edge of the workspace, or a passive joint's limit
(`kinematics.follow_within_limits`: a pose beyond a limit is infeasible, so a
ray stops at the limit it crosses, marked in ``at_limit``). The closed polyline
so found (K points: end effector (K, n_b), motors (K, n_m)) bounds the
*feasible part* of the box (for a star-shaped part); its motors are its image
in motor space.
"""

from __future__ import annotations

import numpy as np

from ..analysis import sweep_backward
from ..errors import MechanismError
from ..kinematics import (
    State,
    end_effector_values,
    motor_values,
    rest_state,
    solve_backward_path,
)
from ..model import Mechanism
from .data import BoxTrace, ee_middle
from .rows import solve_cell

__all__ = ["trace_box", "boundary_states"]


def _rect(lo: np.ndarray, hi: np.ndarray, n: int) -> np.ndarray:
    """Closed rectangle boundary (counter-clockwise from (lo, lo)), ~n points, corners included."""
    k = max(2, n // 4)
    t = np.linspace(0.0, 1.0, k, endpoint=False)
    (x0, y0), (x1, y1) = lo, hi
    pts = np.vstack([
        np.c_[x0 + t * (x1 - x0), np.full(k, y0)],
        np.c_[np.full(k, x1), y0 + t * (y1 - y0)],
        np.c_[x1 - t * (x1 - x0), np.full(k, y1)],
        np.c_[np.full(k, x0), y1 - t * (y1 - y0)],
    ])
    return np.vstack([pts, pts[:1]])


def _centre(mech: Mechanism, base: np.ndarray, ix: int, iy: int):
    """(state, values) of the first reachable centre of the box, or None."""
    lo, hi = mech.target_lower, mech.target_upper
    s0 = rest_state(mech)
    rest_b = end_effector_values(mech, s0)
    centres = []
    c = base.copy()
    c[[ix, iy]] = np.clip(rest_b[[ix, iy]], lo[[ix, iy]], hi[[ix, iy]])
    centres.append(c)
    c = base.copy()
    c[[ix, iy]] = 0.5 * (lo[[ix, iy]] + hi[[ix, iy]])
    centres.append(c)
    for c in centres:
        x = solve_cell(mech, "bk", c, s0, None, limits=True)
        if x is not None:
            return x, c
    return None


def trace_box(mech: Mechanism, ee_fixed: np.ndarray | None, pair: tuple[int, int] = (0, 1),
              n_points: int = 160) -> BoxTrace | None:
    """The boundary of the feasible part of the target box of end-effector variables
    ``pair`` at the section ``ee_fixed`` (SI; default the middle of the ranges), by BK
    rays from a reachable centre (module docstring), none crossing a joint limit. None if no
    centre is reachable."""
    ix, iy = pair
    lo, hi = mech.target_lower, mech.target_upper
    base = ee_middle(mech, ee_fixed)
    centre = _centre(mech, base, ix, iy)
    if centre is None:
        return None
    rect = _rect(lo[[ix, iy]], hi[[ix, iy]], n_points)
    K = len(rect)
    box = np.repeat(base[None, :], K, axis=0)
    box[:, ix], box[:, iy] = rect[:, 0], rect[:, 1]
    B = np.full((K, len(mech.end_effector)), np.nan)
    A = np.full((K, mech.n_motors), np.nan)
    ok, at_limit = np.zeros(K, bool), np.zeros(K, bool)
    prev = None  # (state, values) of the last box point reached along the boundary
    for k in range(K - 1):
        x = None
        if prev is not None:
            x = solve_cell(mech, "bk", box[k], prev[0], prev[1], limits=True)
        if x is not None:
            ok[k] = True
        else:  # from the centre: the box point, or where the ray leaves the workspace
            res = solve_backward_path(mech, box[k], centre[0], centre[1], min_step=1e-5, limits=True)
            x, ok[k], at_limit[k] = res.x, res.success, bool(res.limits)
        prev = (x, box[k]) if ok[k] else None
        B[k] = end_effector_values(mech, x)
        A[k] = motor_values(mech, x)
    B[-1], A[-1], ok[-1], at_limit[-1] = B[0], A[0], ok[0], at_limit[0]
    return BoxTrace(B, A, ok, box, at_limit)


def boundary_states(mech: Mechanism, n: int = 60, ee_fixed=None) -> list[State]:
    """States along the boundary of the target box of the first two end-effector variables
    (the others at ``ee_fixed`` or the middle of their range), by BK continuation from
    rest (`linkopt.analysis.sweep_backward`), the unreachable points left out; for animations."""
    if len(mech.end_effector) < 2:
        raise MechanismError("a motion along the target box needs at least 2 end-effector variables", file=mech.source)
    lo, hi = mech.target_lower, mech.target_upper
    base = ee_middle(mech, ee_fixed)
    rect = _rect(lo[:2], hi[:2], n)
    pts = np.repeat(base[None, :], len(rect), axis=0)
    pts[:, :2] = rect
    sw = sweep_backward(mech, pts)
    return [s for s in sw.states if s is not None]
