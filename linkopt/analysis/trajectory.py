r"""Trajectories: a path of end-effector values mapped to motor commands (or back) by continuation.

`trace_path` takes the rows of a trajectory in order. Row 0 is continued from the rest pose
(`kinematics.solve_backward_path` / `solve_forward_path`), every later row from the state of the
row before it, so the whole path stays on the rest pose's assembly branch: the continuation's
branch guard (K6) makes a path stop at a singular point rather than cross it onto another branch.

The path is refused at the first row that

* cannot be reached (``failure == "unreachable"``): the continuation from the previous row's
  state stopped short (the path leaves the reachable set, or runs into a singular point); or
* is reached but comes within α− of a singularity (``failure == "singular"``): f_sing (eq. 3)
  of the row's state is above α− (the design's pass/fail threshold, `design_thresholds`); or
* needs a motor beyond its range (``failure == "motor_range"``; joints.NAME.motor.range), unless
  ``motor_ranges=False``; or
* lies beyond a passive joint's limit (``failure == "joint_limit"``; joints.NAME.range, ranges,
  cone), unless ``joint_limits=False``: the continuation into the row stops at the first limit
  it crosses (`kinematics.follow_within_limits`), so a limit passed between two rows counts too; or
* (end-effector rows) lies beyond a fold of the FK (``failure == "fold"``): the backward
  continuation goes through a forward singularity without seeing it, to the mirror assembly,
  where the motors would not take the mechanism; det(da/db) changes sign between the rows
  (`kinematics.fold_sign`, FS1).

Values are SI (rad, m) in model order; reading and writing files is the io layer's business.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..errors import ParameterError
from ..kinematics import (
    State,
    end_effector_values,
    fold_sign,
    motor_values,
    rest_state,
    solve_backward_path,
    solve_forward_path,
)
from ..model import Mechanism
from .singularity import SingularityMeasure, singularity_measure

__all__ = ["TraceResult", "trace_path"]


@dataclass(frozen=True)
class TraceResult:
    """A trajectory followed row by row (SI, model order).

    ``kind``: "bk" (end-effector rows in, motors out) or "fk" (motor rows in, end effector out).
    ``inputs`` ``(N, k)``; ``outputs`` ``(N, n_out)``, NaN from the failing row on; ``f_sing``
    ``(N,)`` at each row's state (NaN where not reached); ``done``: the rows that went through
    (all N when ``ok``); ``failure``: None, "unreachable", "singular", "motor_range",
    "joint_limit" or "fold" (at row ``done``); ``motor``: the index of the motor beyond its range
    ("motor_range"); ``joints``: the limits crossed ("joint_limit": `kinematics.LimitHit` s);
    ``fraction``: how far the continuation into the failing row got; ``message``: the
    continuation's own message; ``measure``: f_sing and both σ_min at the failing row's state
    (the last state reached for "unreachable", the pose at the limit for "joint_limit");
    ``alpha_minus``: the threshold applied.
    """

    kind: str
    inputs: np.ndarray
    outputs: np.ndarray
    f_sing: np.ndarray
    done: int
    failure: str | None
    fraction: float
    message: str
    measure: SingularityMeasure | None
    alpha_minus: float
    motor: int | None = None
    joints: tuple = ()

    @property
    def ok(self) -> bool:
        return self.failure is None


def _beyond_range(mech: Mechanism, a: np.ndarray) -> int | None:
    """The first motor whose value ``a`` (SI) is beyond its range, if any."""
    lo, hi = mech.motor_bounds()
    tol = 1e-9 * np.maximum(1.0, np.abs(np.where(np.isfinite(lo), lo, 0.0)) + np.abs(np.where(np.isfinite(hi), hi, 0.0)))
    bad = np.flatnonzero((a < lo - tol) | (a > hi + tol))
    return int(bad[0]) if len(bad) else None


def trace_path(mech: Mechanism, rows, alpha_minus: float, kind: str = "bk", start: State | None = None,
               motor_ranges: bool = True, joint_limits: bool = True,
               progress: Callable[[int, int, str], None] | None = None) -> TraceResult:
    """Follow ``rows`` ``(N, k)`` (end-effector values for ``kind="bk"``, motor values for "fk";
    SI, model order) from ``start`` (default: rest), each row continued from the previous row's
    state; stop at the first row that is not reached, whose f_sing exceeds ``alpha_minus`` or
    (with ``motor_ranges``) whose motors are beyond their ranges, or (with ``joint_limits``) that
    lies beyond a passive joint's limit. ``progress(done, total, stage)``: told after each row."""
    if kind not in ("bk", "fk"):
        raise ParameterError("kind", f"expected 'bk' or 'fk', got {kind!r}")
    k = len(mech.end_effector) if kind == "bk" else mech.n_motors
    rows = np.asarray(rows, dtype=float)
    if rows.ndim != 2 or rows.shape[1] != k:
        raise ParameterError("rows", f"expected an array of shape (N, {k}), got shape {rows.shape}")
    follow = solve_backward_path if kind == "bk" else solve_forward_path
    read_in = end_effector_values if kind == "bk" else motor_values
    read_out = motor_values if kind == "bk" else end_effector_values
    n_out = mech.n_motors if kind == "bk" else len(mech.end_effector)
    N = len(rows)
    outputs, fs = np.full((N, n_out), np.nan), np.full(N, np.nan)
    s = rest_state(mech) if start is None else start
    v = read_in(mech, s)
    fold = fold_sign(mech, s) if kind == "bk" else 0
    for i, row in enumerate(rows):
        res = follow(mech, row, s, v, limits=joint_limits)
        if res.limits:
            return TraceResult(kind, rows, outputs, fs, i, "joint_limit", float(res.fraction), res.message,
                               singularity_measure(mech, res.x), float(alpha_minus), joints=res.limits)
        if not res.success:
            return TraceResult(kind, rows, outputs, fs, i, "unreachable", float(res.fraction), res.message,
                               singularity_measure(mech, res.x), float(alpha_minus))
        if fold:
            now = fold_sign(mech, res.x)
            if now != fold:
                return TraceResult(kind, rows, outputs, fs, i, "fold", 1.0, res.message,
                                   singularity_measure(mech, res.x), float(alpha_minus))
        s, v = res.x, np.array(row)
        m = singularity_measure(mech, s)
        if not m.f_sing <= alpha_minus:
            return TraceResult(kind, rows, outputs, fs, i, "singular", 1.0, res.message, m, float(alpha_minus))
        j = _beyond_range(mech, motor_values(mech, s)) if motor_ranges else None
        if j is not None:
            return TraceResult(kind, rows, outputs, fs, i, "motor_range", 1.0, res.message, m, float(alpha_minus), j)
        outputs[i], fs[i] = read_out(mech, s), m.f_sing
        if progress is not None:
            progress(i + 1, N, "rows")
    return TraceResult(kind, rows, outputs, fs, N, None, 1.0, "", None, float(alpha_minus))
