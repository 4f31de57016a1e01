r"""Paths that stop at the joint limits: continuation segment by segment, the limits checked at
every segment's end, a crossing located to the last pose inside (paper §II-A/B with the
passive joints' limits, `limits` (M1)).

A path v(t) = v0 + t (v1 − v0), t ∈ [0, 1] (`continuation.follow_path`: same steps, same
rules) is followed in n = ⌈ℓ / ℓ_max⌉ segments [i/n, (i+1)/n] of homogenized length ℓ/n ≤ ℓ_max
(ℓ the path's length, ℓ_max its largest step, `StepRules.max_step`: 0.05, about 3° of a joint),
each from the state the one before ended at. At each segment's end, or at the last state a
segment that cannot be completed reached, every limit is checked (a margin (M1) below
−`LIMIT_TOL`). Where one is violated, the crossing lies in the segment between the last state
inside (t_in) and that state (t_out); regula falsi (the Illinois variant) on the smallest margin
m(t), each trial a path from the last state inside, brings t_in to the limit (0 ≤ m ≤ `LIMIT_TOL`,
in a handful of trials). The path stops there:

    ``status`` 3, ``success`` False, ``x`` the last pose inside, ``fraction`` its t,
    ``limits`` the limits crossed at t_out (`LimitHit`), ``message`` "stopped by joint
    elbow_l at its limit -45° at 63.2% of the path".

A limit crossed and left again within one segment is missed. A mechanism without limits
follows the plain path (`follow_path`: nothing is checked, the results are the same).
"""

from __future__ import annotations

import numpy as np

from ..model import Mechanism
from .continuation import PATH_RULES, PathResult, StepRules, _path_message, _path_start, _walk, follow_path
from .limits import LIMIT_TOL, joint_limit_margins, limit_phrase, limits_crossed
from .state import State

__all__ = ["follow_within_limits"]

_TRIALS = 40  # the crossing's trials at most (regula falsi takes a handful)


def follow_within_limits(mech: Mechanism, kind: str, target, start: State | None, start_values,
                         rules: StepRules = PATH_RULES, *, max_steps: int = 20000,
                         min_sigma: float = 0.0) -> PathResult:
    """`follow_path` (same arguments) that stops at the first joint limit the path crosses
    (module docstring: status 3, ``limits``); without limits, `follow_path` itself."""
    if not mech.joint_limits:
        return follow_path(mech, kind, target, start, start_values, rules, max_steps=max_steps, min_sigma=min_sigma)
    lay, s, v0, D, total = _path_start(mech, kind, target, start, start_values)
    hits = limits_crossed(mech, s)
    if hits:  # the start is beyond a limit already
        return _stopped(mech, s, v0, 0.0, hits, np.zeros(4, int), None)
    if total == 0.0:
        res = follow_path(mech, kind, target, s, v0, rules, max_steps=max_steps, min_sigma=min_sigma)
        hits = limits_crossed(mech, res.x)
        return _stopped(mech, s, v0, 0.0, hits, np.array([res.steps, res.rejected, res.nit, res.nfev]),
                        None) if hits else res
    n = max(1, int(np.ceil(total / rules.max_step - 1e-9)))
    tally = np.zeros(4, int)  # steps, rejected, nit, nfev
    J = None
    for i in range(n):
        a = v0 + (i / n) * D
        pose, J1, sig, t, status, reason, *counts = _walk(lay, s, a, D / n, total / n, rules,
                                                          max_steps - int(tally[:2].sum()), min_sigma)
        tally += counts
        end = State(*pose)
        hits = limits_crossed(mech, end)
        if hits:
            return _locate(mech, lay, (v0, D, total), (i, n, s), (t if status else 1.0, _margin(mech, end)), hits,
                           tally, rules)
        if status:
            frac = (i + t) / n
            return PathResult(end, v0 + frac * D, frac, False, int(status),
                              _path_message(int(reason), frac, sig, max_steps, min_sigma), *map(int, tally), J1)
        s, J = end, J1
    return PathResult(s, v0 + D, 1.0, True, 0, "done", *map(int, tally), J)


def _margin(mech: Mechanism, s: State) -> float:
    """The smallest margin (M1) at ``s`` (homogenized; negative: a limit is violated)."""
    return float(joint_limit_margins(mech, s).min())


def _locate(mech: Mechanism, lay, path: tuple, seg: tuple, out: tuple, hits, tally: np.ndarray,
            rules: StepRules) -> PathResult:
    """The path stopped at the last pose inside the limits on segment ``seg = (i, n, state at its
    start)`` of ``path = (v0, D, total)``, the limits ``hits`` crossed at ``out = (t_out, m_out)``
    (the segment's fraction and the smallest margin there): regula falsi (Illinois) on m(t)
    between the last state inside and the first beyond, each trial a path from the last state
    inside, until m ≤ `LIMIT_TOL` inside (or the bracket is below 2⁻⁴⁰ of a segment)."""
    v0, D, total = path
    i, n, s_in = seg
    t_out, m_out = out
    t_in, m_in, J_in = 0.0, _margin(mech, s_in), None
    f_in, f_out, side = m_in, m_out, 0  # the secant's values (Illinois: a kept end's value halved)
    at = lambda t: v0 + ((i + t) / n) * D  # noqa: E731  (the targets at the segment's fraction t)
    for _ in range(_TRIALS):
        if m_in <= LIMIT_TOL or t_out - t_in <= 2.0 ** -40:
            break
        t = t_in + (t_out - t_in) * min(max(f_in / (f_in - f_out), 0.01), 0.99)
        pose, J, _, tr, status, _, *counts = _walk(lay, s_in, at(t_in), at(t) - at(t_in), (t - t_in) * total / n,
                                                   rules, 20000, 0.0)
        tally += counts
        mid, t = State(*pose), (t_in + tr * (t - t_in) if status else t)
        m = _margin(mech, mid)
        crossed = limits_crossed(mech, mid)
        if crossed:
            t_out, m_out, f_out, hits = t, m, m, crossed
            f_in, side = (0.5 * f_in if side < 0 else f_in), -1
        elif t > t_in:  # inside (a trial that stops short: as far as it got)
            t_in, s_in, J_in, m_in = t, mid, J, m
            f_in, f_out, side = m, (0.5 * f_out if side > 0 else f_out), 1
        else:  # no progress from the last state inside
            break
    frac = (i + t_in) / n
    return _stopped(mech, s_in, at(t_in), frac, hits, tally, J_in)


def _stopped(mech: Mechanism, x: State, values: np.ndarray, frac: float, hits, tally, jac) -> PathResult:
    """The result of a path stopped at ``x`` (fraction ``frac``) by the joint limits ``hits``."""
    words = " and ".join(limit_phrase(mech, h) for h in hits)
    return PathResult(x, values, float(frac), False, 3, f"stopped by {words} at {100 * frac:.4g}% of the path",
                      *map(int, tally), jac, limits=tuple(hits))
