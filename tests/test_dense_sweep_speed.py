"""The dense check's faster flood (issue 25, kernels-speed) computes what the plain one did, bit for bit.

`dense_check` computes σ_min and ds/dv of each cell once (not per neighbour started from it), keeps J_FK
of each cell for the two-way flood, re-accepts one `Continuation` per start, and answers "does the FK
step land on the BK state" for every cell from its predecessor in one compiled call (`lands_on_k`).
The reference here is the plain algorithm of the module docstring written out with the public
building blocks (a new `Continuation` per attempt, every σ recomputed, the Python test per pair), on
shipped designs that pass and on ones that fail (unreachable cells, cells over α−, two-way failures).
"""

from pathlib import Path

import numpy as np
import pytest

from linkopt.analysis import dense_check, design_thresholds
from linkopt.analysis._sweep_kernels import lands_on_k
from linkopt.analysis.sweep import _flood, _fk_step_lands_on, _grid, _same_pose
from linkopt.io import load_mechanism, resolve_config
from linkopt.kinematics import (
    CONTINUATION_RULES,
    Continuation,
    end_effector_values,
    evaluate,
    homogenization,
    layout,
    motor_values,
    rest_state,
    target_jacobian,
)
from linkopt.solvers import reciprocal, sigma_min

ROOT = Path(__file__).resolve().parents[1] / "mechanisms"
#: (file, cells per variable): fails with unreachable cells, cells over α− and two-way failures; passes;
#: a 3-DOF one that fails (one cell out of reach)
CASES = [("five_bar.yaml", 14), ("optimized/five_bar.yaml", 12), ("finger.yaml", 12), ("neck_3dof.yaml", 4)]


def _plain_dense(mech, n):
    """The dense sweep as first written: per cell (reached, σ_FK, σ_BK, f_sing, motors, state) and the
    FK flood's result per cell (None or its state)."""
    pts, nbrs = _grid(mech, n)
    N = len(pts)
    s0 = rest_state(mech)
    lay_f = layout(mech, "fk")
    b0, a0 = end_effector_values(mech, s0), np.zeros(mech.n_motors)
    kw = dict(min_step=1e-3, corrector_iterations=8)

    def solve_bk(k, j, got):
        start = (b0, s0) if j < 0 else (pts[j], *got[j])
        return Continuation(mech, "bk", *start, **kw, limits=True).solve(pts[k])

    got = _flood(nbrs, np.ones(N, bool), solve_bk)
    reached = np.array([g is not None for g in got])
    sf, sb, motors, states = np.full(N, np.nan), np.full(N, np.nan), np.zeros((N, mech.n_motors)), [None] * N
    for k, g in enumerate(got):
        if g is not None:
            sf[k] = sigma_min(evaluate(lay_f, g[0], None)[1])
            sb[k] = sigma_min(g[1])
            motors[k], states[k] = motor_values(mech, g[0]), g[0]
    G, v = target_jacobian(lay_f), homogenization(lay_f)

    def solve_fk(k, j, got):
        s_j, J_j = (s0, evaluate(lay_f, s0, a0)[1]) if j < 0 else got[j]
        a_j = a0 if j < 0 else motors[j]
        if j >= 0 and s_j is states[j] and _fk_step_lands_on(mech, s_j, J_j, sigma_min(J_j), a_j, motors[k],
                                                             states[k], G, v):
            return states[k], evaluate(lay_f, states[k], motors[k])[1]
        res = Continuation(mech, "fk", a_j, s_j, J_j, **kw).solve(motors[k])
        if res is not None and _same_pose(mech, res[0], states[k]):
            res = (states[k], res[1])
        return res

    fk = _flood(nbrs, reached, solve_fk)
    f = np.array([reciprocal(a) + reciprocal(b) if r else np.nan for a, b, r in zip(sf, sb, reached)])
    return reached, sf, sb, f, motors, states, fk


@pytest.mark.parametrize("name,n", CASES)
def test_dense_check_is_the_plain_sweep_bit_for_bit(name, n):
    mech = load_mechanism(ROOT / name)
    th = design_thresholds(mech, resolve_config(mech))
    d = dense_check(mech, th.alpha_minus, n)
    reached, sf, sb, f, motors, states, fk = _plain_dense(mech, n)
    sw = d.sweep
    assert np.array_equal(sw.reached, reached)
    for new, old in ((sw.sigma_fk, sf), (sw.sigma_bk, sb), (sw.f_sing, f)):
        assert np.array_equal(new, old, equal_nan=True)
    assert np.array_equal(sw.motors[reached], motors[reached])
    for k in np.flatnonzero(reached):
        assert np.array_equal(sw.states[k].positions, states[k].positions)
        assert np.array_equal(sw.states[k].quaternions, states[k].quaternions)
    # the two-way flood: the same cells fail FK, the same ones land on their BK state
    err = d.two_way_error
    assert np.array_equal(np.isinf(err[reached]), np.array([fk[k] is None for k in np.flatnonzero(reached)]))
    same = np.array([fk[k] is not None and fk[k][0] is states[k] for k in np.flatnonzero(reached)])
    assert np.all(err[reached][same] == 0.0)


def _pairs(mech, n):
    """Every reached predecessor pair of a dense sweep, with what `lands_on_k` takes."""
    th = design_thresholds(mech, resolve_config(mech))
    sw = dense_check(mech, th.alpha_minus, n).sweep
    lay_f = layout(mech, "fk")
    ks = [k for k in range(1, len(sw.reached)) if sw.reached[k] and sw.reached[k - 1]]
    J = np.zeros((len(sw.reached), lay_f.m, lay_f.n))
    for k in np.flatnonzero(sw.reached):
        J[k] = evaluate(lay_f, sw.states[k], None)[1]
    return sw, ks, J, lay_f


@pytest.mark.parametrize("name,n", CASES)
def test_lands_on_k_answers_as_the_python_test(name, n):
    """(LO1) compiled against `_fk_step_lands_on` on every predecessor pair, and also on pairs two cells apart
    (longer steps: more refusals)."""
    mech = load_mechanism(ROOT / name)
    sw, ks, J, lay_f = _pairs(mech, n)
    G, v = target_jacobian(lay_f), homogenization(lay_f)
    N = len(sw.reached)
    pairs = [(k - 1, k) for k in ks] + [(k - 2, k) for k in ks if k >= 2 and sw.reached[k - 2]]
    pos = np.zeros((N, mech.n_bodies, 3))
    quat = np.zeros((N, mech.n_bodies, 4))
    for k in np.flatnonzero(sw.reached):
        pos[k], quat[k] = sw.states[k].positions, sw.states[k].quaternions
    motors = np.where(sw.reached[:, None], sw.motors, 0.0)
    r = CONTINUATION_RULES
    got = lands_on_k(pos, quat, J, np.where(sw.reached, sw.sigma_fk, 0.0), motors, np.array(pairs, dtype=np.int64),
                     G, v, float(mech.reference_length), (r.max_step, r.branch_factor, r.max_state_step, r.kappa))
    want = [_fk_step_lands_on(mech, sw.states[j], J[j], sw.sigma_fk[j], motors[j], motors[k], sw.states[k], G, v)
            for j, k in pairs]
    assert list(got) == want


def test_the_pairs_above_see_both_answers():
    mech = load_mechanism(ROOT / "five_bar.yaml")
    sw, ks, J, lay_f = _pairs(mech, 14)
    G, v = target_jacobian(lay_f), homogenization(lay_f)
    answers = [_fk_step_lands_on(mech, sw.states[k - 1], J[k - 1], sw.sigma_fk[k - 1], sw.motors[k - 1], sw.motors[k],
                                 sw.states[k], G, v) for k in ks]
    assert any(answers) and not all(answers)
