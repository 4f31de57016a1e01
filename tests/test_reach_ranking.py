"""Issue 13, item 5: the optimizer never buys singularity margin with reach. Of two failing
designs, the one that reaches more targets ranks first whatever their F (the key
(fails?, unreached, F) of `linkopt.optimize.problem` (O3)); the 3-RRR whose box crosses its type II
singularity is repaired by `optimize` (mechanisms/optimized/planar_3rrr.yaml), confirmed by
the closed-form type I and II conditions of tests/reference/parallel_closed_forms.py."""

import itertools
from pathlib import Path

import numpy as np
import parallel_closed_forms as cf
import pytest

from linkopt.analysis import design_thresholds, evaluate_design, target_grid
from linkopt.io import load_mechanism, resolve_config
from linkopt.optimize import PSO, DesignProblem, PSOConfig, best_of, better
from linkopt.optimize.driver import _Run, _step
from linkopt.usecases import check_design

ROOT = Path(__file__).parent.parent
INITIAL = ROOT / "mechanisms" / "planar_3rrr.yaml"
OPTIMIZED = ROOT / "mechanisms" / "optimized" / "planar_3rrr.yaml"
#: two failing designs of the 3-RRR (platform radius, elbow_radial, elbow_tangential): the first
#: reaches more targets, the second has the smaller f_design (fewer samples near the singularity)
REACHES_MORE, REACHES_LESS = (30.0, 0.0, 0.0), (45.0, -15.0, -35.0)


def test_fewer_unreached_targets_rank_first_whatever_their_values():
    rng = np.random.default_rng(3)
    n = 40
    f = rng.uniform(0, 30, n)
    passes = rng.uniform(size=n) < 0.2
    unreached = np.where(passes, 0, rng.integers(0, 27, n))
    for i, j in itertools.permutations(range(n), 2):
        if not passes[i] and not passes[j] and unreached[i] < unreached[j]:
            assert better(f[i], False, f[j], False, unreached[i], unreached[j])
            assert not better(f[j], False, f[i], False, unreached[j], unreached[i])
        if passes[i] and not passes[j]:
            assert better(f[i], True, f[j], False, 0, unreached[j])
    b = best_of(f, passes, unreached)
    assert passes[b] and f[b] == f[passes].min()
    fail = ~passes
    b = best_of(f[fail], passes[fail], unreached[fail])
    u = unreached[fail]
    assert u[b] == u.min() and f[fail][b] == f[fail][u == u.min()].min()


def test_a_particle_keeps_the_design_that_reaches_more_and_survives_a_checkpoint():
    pso = PSO([0.0], [1.0], [0.5], PSOConfig(particles=2, iterations=3), 0)
    pso.ask()
    pso.tell([29.4, 0.5], None, [False, False], [9, 3])
    assert pso.best_index() == 1
    pso.ask()
    pso.tell([0.098, 0.098], None, [False, False], [26, 26])  # much smaller F, far less reach
    np.testing.assert_array_equal(pso.best_f, [29.4, 0.5])
    np.testing.assert_array_equal(pso.best_violation, [[9], [3]])  # one ranking term: (P, 1)
    again = PSO.from_state_dict(pso.state_dict())
    np.testing.assert_array_equal(again.best_violation, pso.best_violation)
    assert again.best_index() == 1


def test_violations_of_several_terms_rank_lexicographically():
    """A second ranking term's violation decides only between equal first ones (reach first)."""
    pso = PSO([0.0], [1.0], [0.5], PSOConfig(particles=3, iterations=3), 0)
    pso.ask()
    pso.tell([5.0, 1.0, 9.0], None, [False, False, False], [[2, 0.5], [2, 0.7], [1, 9.0]])
    assert pso.best_index() == 2  # fewer targets out of reach, whatever the rest
    assert best_of([5.0, 1.0], [False, False], [[2, 0.5], [2, 0.7]]) == 0  # then the second violation
    assert best_of([5.0, 1.0], [False, False], [[2, 0.5], [2, 0.5]]) == 1  # then F
    again = PSO.from_state_dict(pso.state_dict())
    np.testing.assert_array_equal(again.best_violation, [[2, 0.5], [2, 0.7], [1, 9.0]])


@pytest.fixture(scope="module")
def rrr():
    mech = load_mechanism(INITIAL)
    cfg = resolve_config(mech, None)
    return mech, cfg, design_thresholds(mech, cfg)


@pytest.fixture(scope="module")
def two_designs(rrr):
    mech, cfg, th = rrr
    prob = DesignProblem(mech, cfg, th)
    return prob, [prob.evaluate(np.array(p)) for p in (REACHES_MORE, REACHES_LESS)]


def test_the_optimizer_ranks_the_3rrr_design_that_reaches_more_first(rrr, two_designs):
    mech, cfg, th = rrr
    prob, (more, less) = two_designs
    assert not more.passes and not less.passes
    assert more.violation < less.violation  # 9 against 25 targets out of reach
    assert less.f_design < more.f_design and less.objective < more.objective  # F alone would pick `less`
    # the driver's step, with these two as the swarm's evaluations, keeps `more` as the best design
    pso = PSO(*mech.parameter_bounds.T, mech.parameter_values, PSOConfig(particles=2, iterations=2), 0)
    run = _Run(pso, [None, None], [], None, None, 0, 0.0)

    class Pool:
        def map(self, tasks):
            return [more, less]

    _step(run, prob, Pool(), 1e-3)
    assert run.best["unreached"] == more.violation[0] and run.best["objective"] == more.objective
    assert pso.best_index() == 0
    # either order
    run = _Run(PSO(*mech.parameter_bounds.T, mech.parameter_values, PSOConfig(particles=2, iterations=2), 0),
               [None, None], [], None, None, 0, 0.0)
    Pool.map = lambda self, tasks: [less, more]
    _step(run, prob, Pool(), 1e-3)
    assert run.best["unreached"] == more.violation[0] and run.pso.best_index() == 1


def test_early_rejection_keeps_a_design_that_may_reach_more(rrr, two_designs):
    mech, cfg, th = rrr
    prob, (more, less) = two_designs
    p = np.array(REACHES_LESS)  # its first target is out of reach
    # a best missing 9 targets: a design missing the first may still reach more: evaluated in full
    r = prob.evaluate(p, cutoff=-1.0, cutoff_passes=False, cutoff_violation=(9,))
    assert not r.partial and r.violation == less.violation
    # a best missing at most one target: missing the first with a worse bound is surely worse
    r = prob.evaluate(p, cutoff=-1.0, cutoff_passes=False, cutoff_violation=(1,))
    assert r.partial and r.violation == (1,) and not better(r.objective, False, -1.0, False, r.violation, (1,))


def _box_grid(mech, n):
    """The n^d targets of the box, file units (`target_grid`, the grid check samples)."""
    return target_grid(mech, n) * mech.ee_scales()


def test_optimized_3rrr_passes_and_the_closed_form_keeps_its_box_off_both_singularities(rrr):
    initial, cfg, th = rrr
    mech = load_mechanism(OPTIMIZED)
    ev = evaluate_design(mech, cfg, thresholds=th)
    assert ev.passes and all(s.reached for s in ev.ik), check_design(mech, cfg, evaluation=ev).verdict
    assert mech.alpha_minus == pytest.approx(th.alpha_minus)  # the initial design's yardstick
    assert [d.name for d in mech.design] == [d.name for d in initial.design]
    np.testing.assert_allclose(mech.target_lower, initial.target_lower)  # the box unchanged
    np.testing.assert_allclose(mech.target_upper, initial.target_upper)
    J0, J = cf.joints_of(INITIAL), cf.joints_of(OPTIMIZED)
    # the initial design: the type II determinant changes sign inside the box
    d0 = [cf.rrr_type2(J0, x, y, 0.0) for x, y in ((0, 0), (15, 15))] + [cf.rrr_type2(J0, 0, 0, -30.0)]
    assert min(d0) < 0 < max(d0)
    # the optimized design: every pose of a 9^3 grid of the box assembles on the rest branch, within
    # the motor ranges, with both conditions away from zero
    det2, sin1 = [], []
    for x, y, phi in _box_grid(mech, 9):
        assert cf.rrr_ik(J, x, y, phi) is not None
        assert np.all(np.abs(cf.rrr_ik(J, x, y, phi)) < 120)
        det2.append(cf.rrr_type2(J, x, y, phi))
        sin1.append(np.min(np.abs(cf.rrr_type1(J, x, y, phi))))
    det2 = np.array(det2)
    assert np.all(np.sign(det2) == np.sign(cf.rrr_type2(J, 0, 0, 0)))
    assert np.abs(det2).min() > 0.2 and min(sin1) > 0.3  # 0.34 and 0.58 on a 25^3 grid (rest: 0.92)
