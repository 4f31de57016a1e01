"""One pass over the hot path, so that every compiled kernel is compiled (and cached) at once.

numba compiles a kernel on its first call; `warm_up` makes those first calls on a small design
(IK and adversarial samples of a 2^d grid, a short dense sweep, a located singularity), so that
the cost is paid in one place, with a message, rather than inside the first sample or in every
spawned worker at the same time. The clearance and effort kernels, which only designs with solid
parts or a load run, are compiled apart, the first time a process needs them
(`linkopt.analysis.physical_kernels`), so that a design without them does not wait for them.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..kinematics import rest_state, solve_backward, solve_forward, solve_forward_path
from ..model import Mechanism
from ..solvers import prime
from .design import design_thresholds, evaluate_design
from .physical_kernels import prepare_physical
from .singularity import f_sing
from .sweep import dense_check

__all__ = ["warm_up"]


def warm_up(mech: Mechanism, config, progress: Callable[[int, int, str], None] | None = None, *,
            parts: bool = False) -> None:
    """Call every kernel once on ``mech`` (any valid design; ``config`` resolved); ``progress(done, total,
    stage)`` is told each step as it starts. ``parts``: instead, compile (unless cached) the parts of the
    kernels that ``mech`` itself runs and this warm-up leaves out (`prepare_physical`), ``config`` unused:
    for a command to call before it shows progress, which would stand still during that compile."""
    if parts:
        prepare_physical(mech)
        return
    tell = progress or (lambda done, total, stage: None)
    s0 = rest_state(mech)
    steps = [
        ("linear algebra", prime),
        ("constraints and f_sing", lambda: f_sing(mech, s0)),
        ("forward kinematics", lambda: solve_forward(mech, np.zeros(mech.n_motors), start=s0)),
        ("backward kinematics", lambda: solve_backward(mech, (mech.target_lower + mech.target_upper) / 2, start=s0)),
        ("continuation", lambda: solve_forward_path(mech, np.full(mech.n_motors, 0.01))),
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
