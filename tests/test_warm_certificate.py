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
    # cold, then the certificate's own judge (`CopyJudge.of`: the nominal's samples, continued where BFGS's
    # iteration limit stopped them; the margin levels' copies from their own samples too)
    for judge in (CopyJudge(mech, cfg, th, mech.tolerance.axis, int(cfg.robustness.seed), terms=ev.objective),
                  CopyJudge.of(mech, cfg, th, ev)):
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
    # the same copies judged (a margin level judges its likeliest failures first, by their usage: the
    # same order unless two copies' usages tie to the solvers' tolerance, hence compared as sets)
    key = sorted((v.index, v.position, v.passes, v.found, v.locked, bool(v.error)) for v in cold_log)
    assert sorted((v.index, v.position, v.passes, v.found, v.locked, bool(v.error)) for v in hot_log) == key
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


def test_the_robust_objective_judges_its_copies_warm_like_the_cold_evaluation():
    """The robust objective's K copies (`RobustProblem`) go through the certificate's judge, warm-started
    from the particle's nominal evaluation: the cold evaluations' verdicts, f_design and headroom."""
    from linkopt.analysis.robustness import perturbed_copy as copy_of
    from linkopt.optimize.robust import ROBUST_STREAM, design_problem

    mech = load_mechanism(ROOT / "mechanisms" / "optimized" / "neck_2dof.yaml")
    cfg = resolve_config(mech, None, {"robustness": {"copies": 3, "inflate": 2.0}})
    th = design_thresholds(mech, cfg)
    problem = design_problem(mech, cfg, th)
    nominal = evaluate_design(mech, cfg, thresholds=th, terms=problem.terms)
    verdicts = problem._copies(mech, nominal)
    assert len(verdicts) == 3
    tol = mech.tolerance
    for k, v in enumerate(verdicts):
        cold = evaluate_design(copy_of(mech, k, 2.0 * tol.position, 2.0 * tol.axis, problem.seed, ROBUST_STREAM),
                               cfg, thresholds=th, terms=problem.terms)
        assert v.passes == cold.passes
        assert v.f_design == pytest.approx(cold.f_design, rel=1e-6, abs=1e-12)
        assert v.usage == pytest.approx(cold.headroom, rel=1e-6)


def test_the_optimizers_certificate_starts_its_copies_from_the_best_designs_samples(monkeypatch):
    """`optimize_design`'s final certificate: its judge carries the best design's samples (warm copies)."""
    import linkopt.optimize.driver as driver
    from linkopt.optimize import optimize_design

    seen = []
    real = driver.certify

    def spy(mech, config, **kw):
        seen.append(kw["judge"])
        return real(mech, config, **kw)

    monkeypatch.setattr(driver, "certify", spy)
    mech = parse_mechanism(five_bar(0.25), "fb.yaml")
    cfg = resolve_config(mech, None, {"optimizer": {"particles": 2, "iterations": 1, "patience": 1},
                                      "robustness": {"trials": 2, "margin_steps": 0, "copies": 1}})
    res = optimize_design(mech, cfg, workers=1, seed=0)
    assert res.certificate is not None and len(seen) == 1
    judge = seen[0]
    assert judge.starts is not None and len(judge.starts.ik) == len(judge.starts.adversarial) == 9  # 3×3 targets
    assert res.certificate.passed == 2


def test_a_warm_adversarial_sample_above_the_ik_samples_objective_is_judged_cold():
    """(WS2): copy 5 of the five-bar at ±5.5 mm moves its IK sample of target 2 onto a backward singularity
    (the cold adversarial sample, descending from it, is flagged); the nominal's adversarial sample,
    projected, descends into another basin away from it (f_sing 17.5, F above F at the IK sample), which
    passed the copy before (WS2): now the cold start decides, and the verdict is the cold one."""
    mech = parse_mechanism(five_bar(8, alpha_minus="1.0e+6"), "fb.yaml")
    cfg = resolve_config(mech)
    th = design_thresholds(mech, cfg)
    ev = evaluate_design(mech, cfg, thresholds=th)
    copy = perturbed_copy(mech, 5, 5.5e-3, 0.0, 0)
    cold = evaluate_design(copy, cfg, thresholds=th)
    hot = evaluate_design(copy, cfg, thresholds=th, starts=SampleStarts.of(ev))
    assert not cold.passes and cold.terms["singularity"].facts["singular"] == ["bk"]
    assert cold.ik[2].reached and cold.ik[2].measure.f_sing >= 0.99 * th.alpha_minus  # the IK sample on the edge
    hf, cf = hot.terms["singularity"].facts, cold.terms["singularity"].facts
    assert hot.passes == cold.passes and hf["singular"] == cf["singular"] and hf["edge"] == pytest.approx(cf["edge"], rel=1e-3)
    # near the singularity f_sing is steep: the same sample to the solvers' tolerance
    assert hot.adversarial[2].measure.f_sing == pytest.approx(cold.adversarial[2].measure.f_sing, rel=1e-3)


def test_the_certificates_starts_continue_the_samples_stopped_by_the_iteration_limit():
    """`CopyJudge.of`: where the nominal's adversarial samples stopped at BFGS's iteration limit, the copies
    start from those samples continued (F no higher, the same IK motors); otherwise from the samples as they are."""
    from linkopt.analysis.samples import adversarial_value
    from linkopt.analysis.terms.singularity import adversarial_weights

    mech = load_mechanism(ROOT / "mechanisms" / "optimized" / "neck_3dof.yaml")
    cfg = resolve_config(mech)
    th = design_thresholds(mech, cfg)
    ev = evaluate_design(mech, cfg, thresholds=th)
    limited = [i for i, s in enumerate(ev.adversarial) if s.nit >= 25]
    assert limited  # the neck's samples do stop there
    judge = CopyJudge.of(mech, cfg, th, ev)
    w = adversarial_weights(mech, cfg, ev.ik, cfg.sampling.per_dimension)
    for i, s in enumerate(ev.adversarial):
        a, state, _ = judge.starts.adversarial[i]
        F = adversarial_value(mech, state, a, ev.ik[i].a, th, w, want_grad=False)[0]
        assert F <= s.objective * (1 + 1e-12)
        assert np.array_equal(judge.starts.ik[i][0], ev.ik[i].a) or np.allclose(judge.starts.ik[i][0], ev.ik[i].a, atol=1e-9)
    assert any(not np.array_equal(judge.starts.adversarial[i][0], ev.adversarial[i].a) for i in limited)
