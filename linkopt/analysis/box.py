r"""A proposed target box: the largest box centred at rest whose corners and faces ``check`` reaches.

For a mechanism whose end-effector variables have no range yet (`linkopt import` without
``--box``), with b₀ the variables at rest and h ``(d,)`` half-widths, the box is
B(h) = [b₀ − h, b₀ + h]. A target is *reached* as ``check`` reaches it: its IK sample (eq. 4,
`linkopt.analysis.ik_sample` with the design's thresholds α−, α+, from rest) meets it,
½‖C_BK‖² ≤ `REACH_TOL`, within the motors' ranges and the joints' limits, f_sing kept below α−
by the barrier. Two searches, each starting at 2^-steps of its largest value, doubling while
reached, then halving the bracket ``steps`` times:

1. per variable i, the largest h_i ∈ [2^-steps h_max,i, h_max,i] with both b₀ ± h_i e_i reached (h_max: the
   reference length for a coordinate; 85° for a pitch, 170° for a roll, a yaw or a joint angle);
2. then the largest t ∈ [2^-steps, 1] with every corner and every face centre of B(t h) reached
   (2^d + 2d targets).

Every level tried is a set of IK samples from rest; the search stops at ``seconds`` (the last box
whose targets were all reached is kept, and the result says it was cut short). The box returned is
one whose tested targets were all reached; its interior is what ``check`` then samples.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass

import numpy as np

from ..kinematics import end_effector_values, rest_state
from ..model import Mechanism
from .design import REACH_TOL, design_thresholds
from .samples import ik_sample

__all__ = ["BoxProposal", "propose_box", "box_targets"]


@dataclass
class BoxProposal:
    """The proposed box (SI): ``lower``/``upper`` ``(d,)``, ``rest`` b₀, the per-variable reach
    ``extent`` (step 1), ``scale`` t (step 2), IK samples tried, seconds, and whether the search
    finished within its time (``complete``)."""

    lower: np.ndarray
    upper: np.ndarray
    rest: np.ndarray
    extent: np.ndarray
    scale: float
    samples: int
    seconds: float
    complete: bool


def box_targets(rest: np.ndarray, half: np.ndarray) -> np.ndarray:
    """The corners and face centres of [rest − half, rest + half], ``(2^d + 2d, d)``."""
    d = len(rest)
    corners = [rest + half * np.array(s) for s in itertools.product((-1.0, 1.0), repeat=d)]
    faces = [rest + s * half[i] * np.eye(d)[i] for i in range(d) for s in (-1.0, 1.0)]
    return np.array(corners + faces)


def _maximum(mech: Mechanism) -> np.ndarray:
    out = []
    for v in mech.end_effector:
        if v.is_length:
            out.append(mech.reference_length)
        elif v.kind == "rotation" and v.angle == 1:
            out.append(math.radians(85.0))
        else:
            out.append(math.radians(170.0))
    return np.array(out)


class _Search:
    def __init__(self, mech: Mechanism, config: dict, seconds: float):
        self.mech, self.th = mech, design_thresholds(mech, config)
        self.deadline = time.perf_counter() + seconds
        self.samples = 0

    def late(self) -> bool:
        return time.perf_counter() > self.deadline

    def reached(self, targets) -> bool:
        for t in targets:
            self.samples += 1
            if ik_sample(self.mech, t, self.th).f_bk > REACH_TOL:
                return False
        return True

    def bisect(self, ok, hi: float, steps: int) -> tuple[float, bool]:
        """The largest x in (0, hi] with ok(x): from hi / 2^steps, doubled while ok, then halving the
        bracket (small steps first: they are quick, so a cut-short search still has a box):
        (x, finished within the time)."""
        x = hi / 2 ** steps
        if not ok(x):
            return 0.0, True
        lo = x
        while lo < hi:
            if self.late():
                return lo, False
            x = min(2 * lo, hi)
            if not ok(x):
                hi = x
                break
            lo = x
        for _ in range(steps if lo < hi else 0):
            if self.late():
                return lo, False
            mid = 0.5 * (lo + hi)
            if ok(mid):
                lo = mid
            else:
                hi = mid
        return lo, True


def propose_box(mech: Mechanism, config: dict, *, steps: int = 8, seconds: float = 60.0) -> BoxProposal:
    """The proposed box of ``mech`` (module docstring); ``config``: a resolved run configuration."""
    t0 = time.perf_counter()
    search = _Search(mech, config, seconds)
    b0 = end_effector_values(mech, rest_state(mech))
    d = len(b0)
    hmax = _maximum(mech)
    extent, complete = np.zeros(d), True
    for i in range(d):
        e = np.eye(d)[i]
        extent[i], done = search.bisect(lambda h: search.reached([b0 - h * e, b0 + h * e]), hmax[i], steps)
        complete &= done
    scale = 0.0
    if np.all(extent > 0):
        scale, done = search.bisect(lambda t: search.reached(box_targets(b0, t * extent)), 1.0, steps)
        complete &= done
    half = scale * extent
    return BoxProposal(b0 - half, b0 + half, b0, extent, float(scale), search.samples,
                       time.perf_counter() - t0, bool(complete))
