"""One pass over the hot path, so that every compiled kernel is compiled (and cached) at once.

numba compiles a kernel on its first call; `warm_up` makes those first calls on a small design
(IK and adversarial samples of a 2^d grid, a short dense sweep, a located singularity), so that
the cost is paid in one place, with a message, rather than inside the first sample or in every
spawned worker at the same time.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..kinematics import layout, pose_of, rest_state, solve_backward, solve_forward, solve_forward_path
from ..model import Mechanism
from ..solvers import prime
from ._kernels import clearances_k, effort_jacobian_k, efforts_k
from .design import design_thresholds, evaluate_design
from .singularity import f_sing
from .sweep import dense_check

__all__ = ["warm_up"]


def warm_up(mech: Mechanism, config, progress: Callable[[int, int, str], None] | None = None) -> None:
    """Call every kernel once on ``mech`` (any valid design; ``config`` resolved); ``progress(done, total,
    stage)`` is told each step as it starts."""
    tell = progress or (lambda done, total, stage: None)
    s0 = rest_state(mech)
    steps = [
        ("linear algebra", prime),
        ("constraints and f_sing", lambda: f_sing(mech, s0)),
        ("forward kinematics", lambda: solve_forward(mech, np.zeros(mech.n_motors), start=s0)),
        ("backward kinematics", lambda: solve_backward(mech, (mech.target_lower + mech.target_upper) / 2, start=s0)),
        ("continuation", lambda: solve_forward_path(mech, np.full(mech.n_motors, 0.01))),
        ("clearance and efforts", lambda: _physical(mech)),
    ]
    for i, (stage, step) in enumerate(steps):
        tell(i, len(steps) + 3, stage)
        step()
    th = design_thresholds(mech, config)
    tell(len(steps), len(steps) + 3, "IK and adversarial samples")
    ev = evaluate_design(mech, config, thresholds=th, per_dimension=2)
    tell(len(steps) + 1, len(steps) + 3, "singular points")
    for term in ev.objective:  # what a check computes beyond the evaluation (locating singular points, …)
        term.detail(mech, ev)
    tell(len(steps) + 2, len(steps) + 3, "dense check")
    dense_check(mech, th.alpha_minus, 3)
    tell(len(steps) + 3, len(steps) + 3, "done")


def _physical(mech: Mechanism) -> None:
    """The clearance and effort kernels, on one capsule pair and a load on the first body (whatever the
    file declares: they are compiled once for every design)."""
    s0 = rest_state(mech)
    pose = pose_of(s0)
    ends = np.zeros((2, 3))
    clearances_k((np.array([0, -1]), ends, ends + 1.0, np.ones(2)), np.array([[0, 1]]), pose, 1.0, True)
    lay = layout(mech, "fk")
    D = np.zeros((mech.n_state, mech.n_motors))
    for torque in (True, False):
        load = (0, torque, np.ones(3), np.zeros(3))
        tau = efforts_k(pose, D, load, 1.0)
        effort_jacobian_k(lay.packed, pose, lay.G, D, load, tau, lay.no_targets)
