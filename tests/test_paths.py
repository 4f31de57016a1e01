"""Continuation paths and the assembly-branch guard (five-bar, closed-form reference).

The closed form (``tests/reference/five_bar_closed_form.py``, mm/deg) gives the
rest assembly branch at every point; along a straight path that stays
assemblable it is the continuous continuation of the rest pose. The guard in
``linkopt.kinematics.follow_path`` must never *silently* move the mechanism to another
branch: a path either ends on the closed-form rest branch, or reports
``success=False`` with ``fraction < 1`` and a state that is still on the rest
branch.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

import five_bar_closed_form as cf  # noqa: E402

import linkopt  # noqa: E402
from linkopt.kinematics import (  # noqa: E402  # noqa: E402
    State,
    difference,
    end_effector_values,
    motor_values,
    rest_state,
    retract,
)
from linkopt.solvers import STATUS  # noqa: E402

YAML = ROOT / "mechanisms" / "five_bar.yaml"
MM = 1e-3
REL = 1e-9
N_PATH = 20001


@pytest.fixture(scope="module")
def mech():
    return linkopt.load_mechanism(YAML)


@pytest.fixture(scope="module")
def geom():
    return cf.load_geometry(YAML)


def _quat_err(q1, q2):
    return float(min(np.max(np.abs(q1 - q2)), np.max(np.abs(q1 + q2))))


def pose_error(mech, state, ref_bodies):
    """max(position error / L, quaternion error up to sign) over all bodies."""
    L = mech.reference_length / MM
    e = 0.0
    for i, b in enumerate(mech.bodies):
        r = ref_bodies[b]
        e = max(e, float(np.max(np.abs(state.positions[i] / MM - np.asarray(r["position"])))) / L,
                _quat_err(state.quaternions[i], np.asarray(r["quaternion"])))
    return e


def fk_ref(g, a_rad):
    return cf.forward(g, *np.degrees(np.asarray(a_rad, float)))


def bk_ref(g, b_si):
    return cf.backward(g, *(np.asarray(b_si, float) / MM))


def fk_path_profile(g, a_deg, n=N_PATH):
    """(min |forward measure| along the straight motor path or -1 if it leaves the
    rest branch, first fraction t where it does (1.0 if never))."""
    t = np.linspace(0.0, 1.0, n)
    f = cf.forward(g, t * a_deg[0], t * a_deg[1])
    m = cf.forward_singularity_measure(g, f["tip"], f["elbow_l"], f["elbow_r"])
    bad = ~np.isfinite(m)
    if not bad.any():
        return float(np.min(np.abs(m))), 1.0
    k = int(np.argmax(bad))
    lo, hi = t[k - 1], t[k]
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if cf.forward(g, mid * a_deg[0], mid * a_deg[1]) is not None else (lo, mid)
    return -1.0, lo


def bk_path_profile(g, P, n=N_PATH):
    t = np.linspace(0.0, 1.0, n)[:, None]
    Q = g.T0 + t * (np.asarray(P, float) - g.T0)
    b = cf.backward(g, Q[:, 0], Q[:, 1])
    ml, mr = cf.backward_singularity_measure(g, Q, b["elbow_l"], b["elbow_r"])
    m = np.minimum(np.abs(ml), np.abs(mr))
    return float(np.min(m)) if np.all(np.isfinite(m)) else -1.0


def assert_on_rest_branch_or_failed(mech, res, ref_at, kind):
    """The guard's contract: success ⇒ the closed-form rest branch at the target;
    failure ⇒ fraction < 1 and the returned state on the rest branch at res.values."""
    if res.success:
        ref = ref_at(res.values)
        assert ref is not None, f"{kind}: success at a target the rest branch does not reach"
        err = pose_error(mech, res.x, ref["bodies"])
        assert err < 1e-6, (f"{kind}: path reported success but landed on ANOTHER assembly branch "
                            f"(pose error {err:.3g} relative to the closed-form rest branch)")
    else:
        assert 0.0 <= res.fraction < 1.0
        ref = ref_at(res.values)
        assert ref is not None, f"{kind}: stopped at a point where the rest branch does not exist"
        err = pose_error(mech, res.x, ref["bodies"])
        assert err < 1e-4, f"{kind}: failed path left the state on another branch (error {err:.3g})"


# ----------------------------------------------------------------------------
# (a) one long path == a chain of small steps == closed form
# ----------------------------------------------------------------------------
def test_long_fk_path_equals_chain_of_small_steps(mech, geom):
    a_far = np.array([-140.0, -100.0])
    margin, _ = fk_path_profile(geom, a_far)
    assert margin > 0.5  # well-conditioned all the way
    one = linkopt.solve_forward_path(mech, np.radians(a_far))
    assert one.success and one.fraction == 1.0
    prev, prev_a = rest_state(mech), np.zeros(2)
    n = 40
    for k in range(1, n + 1):
        a = np.radians(a_far) * k / n
        r = linkopt.solve_forward_path(mech, a, start=prev, start_motors=prev_a)
        assert r.success, f"step {k}: {r.message}"
        prev, prev_a = r.x, a
    d = float(np.max(np.abs(difference(mech, one.x, prev))))
    assert d < 1e-10, f"long path and chain of small steps differ by {d:.2e}"
    ref = cf.forward(geom, *a_far)
    assert pose_error(mech, one.x, ref["bodies"]) < REL
    assert pose_error(mech, prev, ref["bodies"]) < REL
    # a long way from rest: the cranks turned by more than 90°
    assert np.all(np.abs(motor_values(mech, one.x)) > np.radians(90))


# ----------------------------------------------------------------------------
# (b) the branch guard
# ----------------------------------------------------------------------------
@pytest.mark.parametrize("a_deg", [(40.0, -40.0), (50.0, 0.0), (125.0, 50.0), (150.0, 50.0), (170.0, -170.0)])
def test_fk_path_leaving_rest_branch_stops_at_the_fold(mech, geom, a_deg):
    """The straight motor path reaches a fold (rods collinear) where the rest branch ends;
    for (125, 50), (150, 50) and (170, -170) the target itself is assemblable again."""
    a_deg = np.array(a_deg)
    margin, t_fold = fk_path_profile(geom, a_deg)
    assert margin == -1.0 and 0.0 < t_fold < 1.0
    res = linkopt.solve_forward_path(mech, np.radians(a_deg))
    assert_on_rest_branch_or_failed(mech, res, lambda v: fk_ref(geom, v), f"FK to {a_deg}")
    assert not res.success  # nothing on the rest branch connects rest to the target
    assert res.status != 0 and res.message
    # it got as far as the fold, no further
    reach_deg = np.degrees(res.values)
    np.testing.assert_allclose(reach_deg, res.fraction * a_deg, atol=1e-9)
    assert res.fraction <= t_fold
    assert (t_fold - res.fraction) * np.max(np.abs(a_deg)) < 1e-3  # within 1e-3 deg of the fold
    assert linkopt.sigma_min_fk(mech, res.x) < 1e-2 * linkopt.sigma_min_fk(mech, rest_state(mech))


def test_a_sigma_floor_stops_the_path_early_and_cheaply(mech, geom):
    """``min_sigma`` (the samplers' wall, f_sing > WALL_FACTOR·α+): the path towards the fold
    stops where σ_min FK first falls below the floor, before the fold, in fewer steps."""
    a = np.radians([40.0, -40.0])
    full = linkopt.solve_forward_path(mech, a)
    sig0 = linkopt.sigma_min_fk(mech, rest_state(mech))
    floored = linkopt.solve_forward_path(mech, a, min_sigma=0.1 * sig0)
    assert not floored.success and "floor" in floored.message
    assert floored.fraction < full.fraction
    assert floored.steps + floored.rejected < full.steps + full.rejected
    s_end = linkopt.sigma_min_fk(mech, floored.x)
    assert s_end < 0.1 * sig0  # it stopped at the first accepted state below the floor ...
    assert_on_rest_branch_or_failed(mech, floored, lambda v: fk_ref(geom, v), "floored FK")  # ... on its branch


# Motors (-t, t) bring the elbows together: at sin t = 2/3 (t = 41.81°) they coincide, the
# rods overlap and the tip can turn freely about the common elbow (sigma_min_fk = 0).
# Past it the rods' signed angle (closed-form forward measure) of the "tip stays up"
# configuration has flipped sign: that configuration is the other assembly branch.
#  * exact:    the path goes exactly through the singular configuration;
#  * near:     the path misses it by a hair (closed-form measure stays > 0, so the rest
#              branch is continuous and unique along it: the tip swings down);
#  * control:  the path misses it by a bit more.
BRANCH_CASES = {
    "exact-50": (-50.0, 50.0),
    "exact-60": (-60.0, 60.0),
    "near-50.01": (-50.0, 50.01),
    "near-60.03": (-60.0, 60.03),
    "near-89.97": (-90.0, 89.97),
    "control-50.1": (-50.0, 50.1),
    "control-60.1": (-60.0, 60.1),
}


def fk_measure_of_state(mech, g, s):
    """The closed-form (signed) forward measure evaluated on a linkopt state."""
    R = s.rotations()
    i_l, i_r = mech.bodies.index("crank_l"), mech.bodies.index("crank_r")
    E_l = (s.positions[i_l] + R[i_l] @ np.r_[g.E_l0, 0.0] * MM)[:2] / MM
    E_r = (s.positions[i_r] + R[i_r] @ np.r_[g.E_r0, 0.0] * MM)[:2] / MM
    return float(cf.forward_singularity_measure(g, end_effector_values(mech, s) / MM, E_l, E_r))


def test_symmetric_path_meets_an_exact_forward_singularity(mech, geom):
    """Where the elbows coincide linkopt's own FK Jacobian is singular (the premise of the
    "exact" cases below). Continuation does not step onto the singular point itself (its
    steps shrink with σ_min); it stops just short of it, where σ_min_fk is already tiny."""
    t = np.degrees(np.arcsin(2.0 / 3.0))
    res = linkopt.solve_forward_path(mech, np.radians([-t, t]))
    assert not res.success and res.fraction > 0.999
    sf0 = linkopt.sigma_min_fk(mech, rest_state(mech))
    assert linkopt.sigma_min_fk(mech, res.x) < 1e-3 * sf0
    assert linkopt.sigma_min_bk(mech, res.x) > 0.1 * linkopt.sigma_min_bk(mech, rest_state(mech))
    # the exact singular configuration itself, from the closed form
    ref = cf.forward(geom, -t, t)
    if ref is not None and np.all(np.isfinite(ref["tip"])):
        s = State(np.array([ref["bodies"][b]["position"] for b in mech.bodies]) * MM,
                  np.array([ref["bodies"][b]["quaternion"] for b in mech.bodies]))
        assert linkopt.sigma_min_fk(mech, s) < 1e-9 * sf0


@pytest.mark.parametrize("a_deg", list(BRANCH_CASES.values()), ids=list(BRANCH_CASES))
def test_fk_path_across_forward_singularity_keeps_rest_branch(mech, geom, a_deg):
    a_deg = np.array(a_deg)
    margin, _ = fk_path_profile(geom, a_deg)
    assert margin >= 0.0  # the closed-form rest branch exists all along the path
    assert margin < 2e-3  # ... and passes (very) close to the singular configuration
    ref = cf.forward(geom, *a_deg)
    assert ref["tip"][1] < 0.0  # on the rest branch the tip has swung below the elbows
    m_rest = fk_measure_of_state(mech, geom, rest_state(mech))
    assert m_rest * geom.fk_sign > 0
    res = linkopt.solve_forward_path(mech, np.radians(a_deg))
    m_end = fk_measure_of_state(mech, geom, res.x)
    m_ref = float(cf.forward_singularity_measure(geom, ref["tip"], ref["elbow_l"], ref["elbow_r"]))
    assert_on_rest_branch_or_failed(
        mech, res, lambda v: fk_ref(geom, v),
        f"FK to {a_deg} (success={res.success}, {res.steps} steps, {res.rejected} rejected; signed rods "
        f"measure: rest {m_rest:+.3f}, linkopt end {m_end:+.3f}, closed-form rest branch {m_ref:+.3f})")


@pytest.mark.parametrize("offset", [0.0, 3.5, -3.5, 4.08, -4.08, 4.15, -4.15])
def test_bk_path_past_the_inner_workspace_hole(mech, geom, offset):
    """Tip paths from rest to beyond the left motor. Near M_l the left leg's reachable
    set has a hole of radius l1 - l2 (crank folded back on the rod, a backward
    singularity): offsets 0, ±3.5 cross it and come out reachable again (rest branch
    ceases to exist on the path); ±4.08 miss it by ~8 µm; ±4.15 by ~70 µm."""
    u = (geom.M_l - geom.T0) / np.linalg.norm(geom.M_l - geom.T0)
    n = np.array([-u[1], u[0]])
    P = geom.M_l + 20.0 * u + offset * n
    assert cf.backward(geom, *P) is not None  # the target itself is reachable
    margin = bk_path_profile(geom, P)
    crosses = abs(offset) < 4.0
    assert (margin == -1.0) == crosses
    res = linkopt.solve_backward_path(mech, P * MM)
    ref = cf.backward(geom, *P)
    mot = np.degrees(motor_values(mech, res.x))
    assert_on_rest_branch_or_failed(
        mech, res, lambda v: bk_ref(geom, v),
        f"BK to {P} mm (success={res.success}, {res.steps} steps, {res.rejected} rejected; motors "
        f"linkopt ({mot[0]:.3f}, {mot[1]:.3f}) deg, closed-form rest branch "
        f"({float(ref['motor_l']):.3f}, {float(ref['motor_r']):.3f}) deg)")
    if crosses:
        assert not res.success and 0.0 < res.fraction < 1.0


# ----------------------------------------------------------------------------
# (c) warm start of the plain solver
# ----------------------------------------------------------------------------
def test_solve_forward_warm_start_converges_fast(mech, geom):
    a0 = np.radians([20.0, 10.0])
    s0 = linkopt.solve_forward_path(mech, a0).x
    a1 = a0 + np.radians([0.5, -0.3])
    warm = linkopt.solve_forward(mech, a1, start=s0)
    assert warm.success and warm.status == 0
    assert warm.nit <= 5, f"warm start took {warm.nit} iterations"
    assert warm.residual <= 1e-12
    np.testing.assert_allclose(motor_values(mech, warm.x), a1, atol=1e-12)
    assert pose_error(mech, warm.x, fk_ref(geom, a1)["bodies"]) < REL
    path = linkopt.solve_forward_path(mech, a1)
    assert float(np.max(np.abs(difference(mech, warm.x, path.x)))) < 1e-10
    # warm starting at the solution itself: nothing to do
    again = linkopt.solve_forward(mech, a1, start=warm.x)
    assert again.success and again.nit <= 1


# ----------------------------------------------------------------------------
# (d) non-convergence is a result, not an exception
# ----------------------------------------------------------------------------
def _check_failed_result(res):
    assert res.success is False
    assert res.status in STATUS and res.status != 0
    assert isinstance(res.message, str) and res.message == STATUS[res.status]
    assert res.residual > 1e-6
    assert np.all(np.isfinite(res.x.positions)) and np.all(np.isfinite(res.x.quaternions))
    np.testing.assert_allclose(np.linalg.norm(res.x.quaternions, axis=1), 1.0, atol=1e-12)


def test_nonconvergence_is_a_result(mech):
    far = np.array([0.5, 0.5])  # 0.5 m away: the tip reaches ~0.12 m from the motors
    _check_failed_result(linkopt.solve_backward(mech, far))
    _check_failed_result(linkopt.solve_forward(mech, np.radians([90.0, -90.0])))  # elbows 200 mm apart
    path = linkopt.solve_backward_path(mech, far)
    assert path.success is False and path.status != 0 and path.message
    assert 0.0 <= path.fraction < 1.0


# ----------------------------------------------------------------------------
# (e) sensitivities predict the motion to first order
# ----------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["fk", "bk"])
def test_sensitivity_predicts_motion(mech, kind):
    a0 = np.radians([20.0, 10.0])
    s0 = linkopt.solve_forward_path(mech, a0).x
    if kind == "fk":
        v0, D, solve, hs = a0, linkopt.ds_da(mech, s0), linkopt.solve_forward, [1e-2, 5e-3, 2.5e-3, 1.25e-3]
    else:
        v0, D, solve, hs = end_effector_values(mech, s0), linkopt.ds_db(mech, s0), linkopt.solve_backward, \
            [1e-3, 5e-4, 2.5e-4, 1.25e-4]  # metres
    assert D.shape == (mech.n_state, 2)
    d = np.array([0.6, -0.8])
    errs, moves = [], []
    for h in hs:
        r = solve(mech, v0 + h * d, start=s0)
        assert r.success
        pred = retract(mech, s0, D @ (h * d))
        errs.append(float(np.max(np.abs(difference(mech, r.x, pred)))))
        moves.append(float(np.max(np.abs(difference(mech, r.x, s0)))))
    errs, moves = np.array(errs), np.array(moves)
    print(kind, "errors", errs, "moves", moves)
    assert np.all(errs < 0.05 * moves)  # the prediction captures the motion
    order = np.log2(errs[:-1] / errs[1:])
    assert np.all((order > 1.7) & (order < 2.3)), f"error is not O(|Δ|²): observed orders {order}"
