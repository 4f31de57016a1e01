"""The certificate's levels (`linkopt.analysis.levels`, issue 25 item 4): each level's verdict is the
exact count's (rate(D) ≥ required over all n copies, checked against the five-bar's closed form at
every level), whatever the order in which the copies are judged, the batch or the number of workers;
a level stops at the deciding copy; the copies likeliest to fail are judged first; each copy of a margin
level starts from its own samples at the nearest level.
"""

from __future__ import annotations

import math

import pytest

from linkopt.analysis import certify, design_thresholds, evaluate_design
from linkopt.analysis.levels import LevelHistory, level_holds, needed
from linkopt.analysis.robustness import CopyJudge, CopyVerdict
from linkopt.analysis.warm import SampleStarts
from linkopt.io import parse_mechanism, resolve_config

from test_tolerance import closed_form_passes, five_bar


def _logged(judge: CopyJudge, log: list):
    def mapper(tasks, done=None):
        out = [judge.evaluate(*t) for t in tasks]
        log.append((len(tasks), out))
        return out
    return mapper


@pytest.fixture(scope="module")
def five_bar_at_8mm():
    """The five-bar at ±8 mm, α− out of reach: verdicts by reachability alone, the closed form's."""
    mech = parse_mechanism(five_bar(8, alpha_minus="1.0e+6"), "fb.yaml")
    cfg = resolve_config(mech, None, {"robustness": {"trials": 12, "margin_steps": 4, "seed": 0, "required": 0.75}})
    th = design_thresholds(mech, cfg)
    return mech, cfg, th, evaluate_design(mech, cfg, thresholds=th)


def test_every_level_is_the_exact_count_of_the_closed_form(five_bar_at_8mm):
    """Each level tried holds exactly when ≥ ⌈required·n⌉ of all n copies pass by the closed form, for any batch."""
    mech, cfg, th, ev = five_bar_at_8mm
    n, need = 12, needed(0.75, 12)
    runs = []
    for batch in (1, 3, 7):
        judge = CopyJudge.of(mech, cfg, th, ev)
        log: list = []
        cert = certify(mech, cfg, thresholds=th, judge=judge, mapper=_logged(judge, log), batch=batch)
        runs.append((cert.levels, cert.margin, [(v.index, v.position, v.passes) for _, b in log for v in b]))
        for d, holds in cert.levels:
            exact = sum(closed_form_passes(mech, d * 1e3, 0, i)[0] for i in range(n))
            assert holds == (exact >= need), (d, exact)
        assert log[0][0] == n and all(size <= batch for size, _ in log[1:])  # the tolerance's copies: all at once
    assert runs[0] == runs[1] == runs[2]  # the same copies judged, in the same order, whatever the batch
    levels = runs[0][0]
    assert len(levels) == 5 and {h for _, h in levels} == {True, False}  # the bisection bracketed the margin
    judged = runs[0][2][n:]  # the margin levels' copies
    assert len(judged) < 4 * n  # stopped early at some level


def test_a_level_stops_at_the_deciding_copy(five_bar_at_8mm):
    """No copy past the one that settles the count is judged: the last copy judged decides it."""
    mech, cfg, th, ev = five_bar_at_8mm
    judge = CopyJudge.of(mech, cfg, th, ev)
    for d in (2e-3, 8e-3, 12e-3):
        for batch in (1, 4):
            log: list = []
            holds = level_holds(_logged(judge, log), LevelHistory(), 12, 0.75, d, batch)
            verdicts = [v for _, b in log for v in b]
            p = sum(v.passes for v in verdicts)
            q = len(verdicts) - p
            need = needed(0.75, 12)
            assert (p == need and q <= 12 - need) if holds else (q == 12 - need + 1 and p < need)


def test_the_copies_likeliest_to_fail_come_first():
    """Order: a copy that failed at the nearest level first, then the largest usage, then the index."""
    h = LevelHistory()
    h.record([CopyVerdict(0, 1e-3, True, 0.0, usage=0.2), CopyVerdict(1, 1e-3, True, 0.0, usage=0.9),
              CopyVerdict(2, 1e-3, False, 1.0), CopyVerdict(3, 1e-3, True, 0.0, usage=0.9)])
    assert h.order(5, 2e-3) == [2, 4, 1, 3, 0]  # copy 4 never judged: with the failures
    h.record([CopyVerdict(0, 3e-3, False, 1.0)])
    assert h.order(4, 2.5e-3)[0] == 0  # its verdict at 3e-3 is the nearest to 2.5e-3
    assert h.order(4, 1.5e-3)[0] == 2  # at 1e-3 for 1.5e-3: copy 0 passed there


def test_margin_copies_start_from_their_own_samples_at_the_nearest_level(five_bar_at_8mm):
    """With keep, a copy's samples travel with its verdict, and the next level's task carries them where
    that level is nearer than the nominal design; never at the tolerance; without keep, never."""
    mech, cfg, th, ev = five_bar_at_8mm
    judge = CopyJudge.of(mech, cfg, th, ev)
    h = LevelHistory(keep=True)
    assert h.task(3, 8e-3) == (3, 8e-3, None, True)  # nothing judged yet: the nominal's starts
    v = judge.evaluate(3, 8e-3, None, True)
    assert isinstance(v.starts, SampleStarts) and len(v.starts.ik) == 9
    h.record([v])
    assert h.task(3, 12e-3)[2] is v.starts  # 4 mm from 8 mm, nearer than the nominal (12 mm)
    assert h.task(3, 3e-3)[2] is None  # 5 mm from 8 mm, the nominal is 3 mm away
    warm = judge.evaluate(*h.task(3, 12e-3))
    cold = judge.evaluate(3, 12e-3)
    assert (warm.passes, warm.found) == (cold.passes, cold.found)
    assert math.isclose(warm.f_design, cold.f_design, rel_tol=1e-6, abs_tol=1e-12)
    plain = LevelHistory()
    plain.record([judge.evaluate(3, 8e-3, None, True)])
    assert plain.task(3, 12e-3)[2] is None and plain.seen[3][0].starts is None
