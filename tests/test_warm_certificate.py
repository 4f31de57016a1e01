"""The warm-started certificate (issue 25, item 4): each perturbed copy's IK and adversarial samples
start from the nominal design's, projected onto the copy (`linkopt.analysis.warm`, W1), and cold
where that fails. Judged against the cold certificate copy by copy (every copy of every level of the
margin search, on the shipped optimized examples), against the five-bar's closed form, and where a
warm start fails.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import linkopt.analysis.warm as warm
from linkopt.analysis import certify, design_thresholds, evaluate_design, perturbed_copy
from linkopt.analysis.robustness import CopyJudge
from linkopt.analysis.warm import SampleStarts
from linkopt.io import load_mechanism, parse_mechanism, resolve_config

from test_tolerance import closed_form_passes, five_bar

ROOT = Path(__file__).resolve().parents[1]
OPTIMIZED = sorted(p for p in (ROOT / "mechanisms" / "optimized").glob("*.yaml") if "\ntolerance:" in p.read_text())


def _recorded(judge: CopyJudge, log: list):
    """A certificate mapper that keeps every verdict it makes (the margin levels' too)."""
    def mapper(tasks, done=None):
        out = [judge.evaluate(*t) for t in tasks]
        log.extend(out)
        return out
    return mapper


def _certificates(mech, cfg):
    th = design_thresholds(mech, cfg)
    ev = evaluate_design(mech, cfg, thresholds=th)
    out = []
    for starts in (None, SampleStarts.of(ev)):
        judge = CopyJudge(mech, cfg, th, mech.tolerance.axis, int(cfg.robustness.seed), terms=ev.objective,
                          starts=starts)
        log: list = []
        cert = certify(mech, cfg, thresholds=th, judge=judge, mapper=_recorded(judge, log), batch=2)
        out.append((cert, log))
    return out


#: the cold copies of the Stewart platform's 729 targets take minutes: a 2^6 grid, fewer copies and levels
SMALLER = {"stewart": {"robustness": {"trials": 2, "margin_steps": 1}, "sampling": {"per_dimension": 2}}}


@pytest.mark.slow
@pytest.mark.parametrize("path", OPTIMIZED, ids=lambda p: p.stem)
def test_warm_and_cold_certificates_agree_copy_by_copy(path):
    """The same copies (at the tolerance and at every margin level tried) get the same verdicts and reasons."""
    mech = load_mechanism(path)
    cfg = resolve_config(mech, None, SMALLER.get(path.stem, {"robustness": {"trials": 3, "margin_steps": 2}}))
    (cold, cold_log), (hot, hot_log) = _certificates(mech, cfg)
    key = [(v.index, v.position, v.passes, v.found, v.locked, bool(v.error)) for v in cold_log]
    assert [(v.index, v.position, v.passes, v.found, v.locked, bool(v.error)) for v in hot_log] == key
    assert hot.levels == cold.levels and hot.margin == cold.margin and hot.passed == cold.passed
    assert len(cold.levels) >= 2 and len(cold_log) > cold.trials  # the margin search ran


def test_warm_certificate_matches_the_closed_form():
    """The five-bar at ±8 mm (copies fail by reach): warm verdicts and unreached targets as the closed form's."""
    mech = parse_mechanism(five_bar(8, alpha_minus="1.0e+6"), "fb.yaml")
    cfg = resolve_config(mech, None, {"robustness": {"trials": 12, "margin_steps": 0, "seed": 0}})
    ev = evaluate_design(mech, cfg)
    cert = certify(mech, cfg, starts=SampleStarts.of(ev), margin=False)
    reference = [closed_form_passes(mech, 8.0, 0, i) for i in range(12)]
    assert [v.passes for v in cert.verdicts] == [r[0] for r in reference]
    assert [[i for kind, i in v.reasons if kind == "unreached"] for v in cert.verdicts] == [r[1] for r in reference]
    assert 0 < cert.passed < 12


def test_a_copy_whose_warm_start_fails_is_judged_cold(monkeypatch):
    """Where no nominal state projects onto the copy, every sample starts cold: the cold evaluation, bit for bit."""
    mech = load_mechanism(ROOT / "mechanisms" / "optimized" / "neck_2dof.yaml")
    cfg = resolve_config(mech)
    th = design_thresholds(mech, cfg)
    ev = evaluate_design(mech, cfg, thresholds=th)
    copy = perturbed_copy(mech, 1, mech.tolerance.position, mech.tolerance.axis, 0)
    cold = evaluate_design(copy, cfg, thresholds=th)
    monkeypatch.setattr(warm, "projected_state", lambda *a: None)
    failed = evaluate_design(copy, cfg, thresholds=th, starts=SampleStarts.of(ev))
    assert failed.f_design == cold.f_design
    assert all(np.array_equal(a.a, b.a) for a, b in zip(failed.adversarial, cold.adversarial))


def test_projection_moves_the_nominal_state_onto_the_copy():
    """(WS1): the projected state solves the copy's FK at the nominal motors, a small move from the nominal's."""
    from linkopt.kinematics import difference, evaluate, layout

    mech = load_mechanism(ROOT / "mechanisms" / "optimized" / "neck_3dof.yaml")
    cfg = resolve_config(mech)
    ev = evaluate_design(mech, cfg)
    copy = perturbed_copy(mech, 0, mech.tolerance.position, mech.tolerance.axis, 0)
    for s in ev.ik[:5]:
        s1 = warm.projected_state(copy, s.a, s.state)
        assert s1 is not None
        C = evaluate(layout(copy, "fk"), s1, s.a, jac=False)[0]
        assert np.abs(C).max() <= 1e-12
        moved = np.abs(difference(copy, s1, s.state)).max()
        assert 0 < moved <= 0.05  # a fraction of a millimetre of the copy: a small move
        assert np.abs(evaluate(layout(mech, "fk"), s.state, s.a, jac=False)[0]).max() <= 1e-10
