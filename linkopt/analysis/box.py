r"""A proposed target box: the largest box around rest whose corners and faces ``check`` reaches.

For a mechanism whose end-effector variables have no range yet (`linkopt import` without
``--box``), with b₀ the variables at rest, the box is B(t) = [b₀ − t h⁻, b₀ + t h⁺], h⁻, h⁺ ``(d,)``
the reach below and above rest per variable. A target is *reached* as ``check`` reaches it: its
IK sample (eq. 4, `linkopt.analysis.ik_sample` with the design's thresholds α−, α+, from rest)
meets it, ½‖C_BK‖² ≤ `REACH_TOL`, within the motors' ranges and the joints' limits, f_sing kept
below α− by the barrier. Two searches:

1. per variable i and side ± (2d searches), the largest h with b₀ ± h e_i reached: from
   h_max,i / 16 doubling while reached up to h_max,i (half the reference length L for a
   coordinate, 60° for a pitch, 90° for a roll, a yaw or a joint angle: a box a robot serves),
   then ``steps`` (3) bisections of the bracket, each sample started from the side's last reached
   one (a continuation along the axis: a guide only, step 2 samples from rest); a side whose
   first step is not reached is halved down to h_max,i · 2⁻²⁰ before its reach is taken as 0
   (rest at a singularity or a limit on that side). Why a side stopped is read off its first
   unreached IK sample: the singularity barrier (f_c active, or f_sing ≥ α−), a
   motor at a bound of its range, a joint limit (margin ≤ `LIMIT_NEAR`), else the edge of the
   workspace on the rest pose's assembly branch;
2. the largest t ∈ (0, 1] with every corner and every face centre of B(t) reached (2^d + 2d
   targets): t = 1, halved until reached (down to 2⁻²⁰), then ``steps`` bisections above it.

The box is centred at rest where the reach is symmetric and leans to the side the mechanism
reaches where it is not: a rest pose near a singularity (one side's reach under an eighth of the
other's, stopped by the singularity barrier) is named in ``near_singular`` and still gets the box
it reaches. Every level tried is a set of IK samples from rest (the targets of a level stop at the
first unreached one, and the next level tries that one first). After ``seconds`` (30) only the
searches still without a reached level go on, by eighths instead of halves, and only one side of
each variable not yet searched (so that the box is never empty for a mechanism that moves); the
result says it was cut short, and which sides the time limit stopped. The box returned is one
whose tested targets were all reached; its interior is what ``check`` then samples.
"""

from __future__ import annotations

import itertools
import math
import time
from dataclasses import dataclass, field

import numpy as np

from ..kinematics import LIMIT_NEAR, end_effector_values, joint_limit_margins, rest_state
from ..model import Mechanism
from ..runconfig import RunConfig
from .design import design_thresholds
from .samples import REACH_TOL, ik_sample

__all__ = ["BoxProposal", "propose_box", "box_targets"]

_DEEP = 20  # halvings below the first step before a side's reach is 0
_SIDE_WORDS = {"singularity": "singularity barrier", "motor_range": "motor range", "joint_limit": "joint limit",
               "workspace_boundary": "workspace edge", "time": "time limit", None: "search limit"}


@dataclass
class BoxProposal:
    """The proposed box (SI): ``lower``/``upper`` ``(d,)``, ``rest`` b₀, the per-variable reach
    ``below``/``above`` rest (step 1) and why each side stopped (``stops``: (below, above) per
    variable, keys of the module's words, None where the search reached its largest step), the
    ``scale`` t (step 2), the variables whose rest pose is near a singularity on one side
    (``near_singular``: (index, "below" | "above")), IK samples tried, seconds, and whether the
    search finished within its time (``complete``)."""

    lower: np.ndarray
    upper: np.ndarray
    rest: np.ndarray
    below: np.ndarray
    above: np.ndarray
    scale: float
    samples: int
    seconds: float
    complete: bool
    stops: list = field(default_factory=list)
    near_singular: list = field(default_factory=list)

    @staticmethod
    def why(stop: str | None) -> str:
        """What a stop key means, in words."""
        return _SIDE_WORDS[stop]


def box_targets(lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """The corners and face centres of [lower, upper], ``(2^d + 2d, d)``, corners first."""
    d = len(lower)
    mid = 0.5 * (lower + upper)
    corners = [np.where(np.array(s) > 0, upper, lower) for s in itertools.product((-1.0, 1.0), repeat=d)]
    faces = []
    for i in range(d):
        for v in (lower[i], upper[i]):
            f = mid.copy()
            f[i] = v
            faces.append(f)
    return np.array(corners + faces)


def _maximum(mech: Mechanism) -> np.ndarray:
    out = []
    for v in mech.end_effector:
        if v.is_length:
            out.append(0.5 * mech.reference_length)
        elif v.kind == "rotation" and v.angle == 1:
            out.append(math.radians(60.0))
        else:
            out.append(math.radians(90.0))
    return np.array(out)


class _Search:
    def __init__(self, mech: Mechanism, config: RunConfig, seconds: float, progress=None):
        self.mech, self.th = mech, design_thresholds(mech, config)
        self.progress, self.stage = progress, "box"
        self.deadline = time.perf_counter() + seconds
        self.samples = 0
        self.failed = None  # the last unreached IK sample
        self.first = 0  # the index of the last level's unreached target: tried first
        self.warm = None  # step 1: the last reached sample of this side, the next one's start

    def late(self) -> bool:
        return time.perf_counter() > self.deadline

    def reached(self, targets, stoppable: bool = False) -> bool:
        """Whether every target is reached (stops at the first that is not); ``stoppable``: past the
        deadline, False at once (a search that already has a level)."""
        order = sorted(range(len(targets)), key=lambda k: k != self.first)  # last level's unreached first
        for k in order:
            if stoppable and self.late():
                return False
            self.samples += 1
            if self.progress is not None:
                self.progress(self.samples, None, self.stage)
            warm = self.warm if self.warm is not None and len(targets) == 1 else None
            s = ik_sample(self.mech, targets[k], self.th, start_a=None if warm is None else warm.a,
                          start_state=None if warm is None else warm.state)
            if s.f_bk > REACH_TOL:
                self.failed, self.first = s, k
                return False
            if len(targets) == 1:
                self.warm = s
        return True

    def largest(self, targets_of, start: float, hi: float, steps: int, up: bool) -> tuple[float, bool]:
        """The largest x in (0, hi] whose targets ``targets_of(x)`` are reached: from ``start``, halved
        down until reached, then (``up``, if ``start`` was) doubled while reached, then ``steps``
        bisections of the bracket: (x or 0, finished in time)."""
        x, k = start, 0
        while x >= start * 2.0 ** -_DEEP:
            if self.reached(targets_of(x)):
                break
            hi, x, k = x, x / (8.0 if self.late() else 2.0), k + 1  # late: fewer, coarser levels
        else:
            return 0.0, True
        lo = x
        while up and k == 0 and lo < hi:
            x = min(2 * lo, hi)
            if not self.reached(targets_of(x), stoppable=True):
                hi = x
                break
            lo = x
        for _ in range(steps if lo < hi else 0):
            mid = 0.5 * (lo + hi)
            if self.reached(targets_of(mid), stoppable=True):
                lo = mid
            else:
                hi = mid
        return lo, not self.late()


def _side(search: _Search, b0: np.ndarray, i: int, sign: float, hmax: float, steps: int):
    """Step 1 for one variable and side: (reach, finished in time, stop key)."""
    e = np.eye(len(b0))[i] * sign
    search.failed = search.warm = None
    search.stage = f"box: {search.mech.end_effector[i].name} {'below' if sign < 0 else 'above'} rest"
    h, done = search.largest(lambda x: [b0 + x * e], hmax / 16, hmax, steps, up=True)
    stop = None
    if h < hmax and search.late():
        stop = "time"
    elif search.failed is not None and h < hmax:
        stop = _stopped_by(search.mech, search.failed, search.th)
    return h, done, stop


def _stopped_by(mech: Mechanism, s, th) -> str:
    """What stopped an unreached IK sample: the singularity barrier (f_c active), a motor at a bound
    of its range, a passive joint at a limit, else the workspace's edge on this assembly branch."""
    if s.f_sing_culled > 0.0 or s.measure.f_sing >= th.alpha_minus:
        return "singularity"
    lo, hi = mech.motor_bounds()
    if np.any(np.isclose(s.a, lo, rtol=0, atol=1e-9)) or np.any(np.isclose(s.a, hi, rtol=0, atol=1e-9)):
        return "motor_range"
    if mech.joint_limits and float(np.min(joint_limit_margins(mech, s.state))) <= LIMIT_NEAR:
        return "joint_limit"
    return "workspace_boundary"


def propose_box(mech: Mechanism, config: RunConfig, *, steps: int = 3, seconds: float = 30.0,
                progress=None) -> BoxProposal:
    """The proposed box of ``mech`` (module docstring); ``config``: a resolved run configuration;
    ``progress(samples, None, stage)`` after each IK sample."""
    t0 = time.perf_counter()
    search = _Search(mech, config, seconds, progress)
    b0 = end_effector_values(mech, rest_state(mech))
    d = len(b0)
    hmax = _maximum(mech)
    below, above, stops, complete = np.zeros(d), np.zeros(d), [], True
    for i in range(d):
        below[i], done_b, stop_b = _side(search, b0, i, -1.0, hmax[i], steps)
        if below[i] > 0 and search.late():  # cut short: one side per variable keeps the box from being empty
            above[i], done_a, stop_a = 0.0, False, "time"
        else:
            above[i], done_a, stop_a = _side(search, b0, i, 1.0, hmax[i], steps)
        stops.append((stop_b, stop_a))
        complete &= done_b and done_a
    near = []
    for i, (stop_b, stop_a) in enumerate(stops):
        if stop_b == "singularity" and below[i] < above[i] / 8:
            near.append((i, "below"))
        if stop_a == "singularity" and above[i] < below[i] / 8:
            near.append((i, "above"))
    scale = 0.0
    search.stage = "box: corners and faces"
    if np.all(below + above > 0):
        scale, done = search.largest(lambda t: box_targets(b0 - t * below, b0 + t * above), 1.0, 1.0, steps, up=False)
        complete &= done
    return BoxProposal(b0 - scale * below, b0 + scale * above, b0, below, above, float(scale), search.samples,
                       time.perf_counter() - t0, bool(complete), stops, near)
