"""linkopt on the planar five-bar against the closed-form reference.

Reference: ``tests/reference/five_bar_closed_form.py`` (numpy only, mm/deg).
linkopt works in SI, so lengths are converted with 1e-3 and angles with
``np.radians``. Bodies are compared in ``mech.bodies`` order.

Which points are tested. The closed form gives the *rest branch* (the
assembly mode of the rest pose) in closed form at any single point. linkopt
reaches a point by continuation along the straight line from rest, so it can
only be required to land on the rest branch when that whole line stays on the
assemblable rest branch. This is checked with the closed form on a fine
sampling of the line: every sample must be assemblable and the closed-form
singularity measure must stay above ``PATH_MARGIN`` (paths grazing a
singularity are exercised separately in test_paths.py). For such points
linkopt must succeed and agree to 1e-9 relative.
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
    end_effector_values,
    evaluate,
    layout,
    motor_values,
    rest_state,
)

YAML = ROOT / "mechanisms" / "five_bar.yaml"
MM = 1e-3
REL = 1e-9  # relative accuracy required against the closed form
PATH_MARGIN = 1e-2  # min |closed-form singularity measure| along the straight path
N_PATH = 20001  # samples of the straight path checked with the closed form


@pytest.fixture(scope="module")
def mech():
    return linkopt.load_mechanism(YAML)


@pytest.fixture(scope="module")
def geom():
    return cf.load_geometry(YAML)


# ----------------------------------------------------------------------------
# helpers
# ----------------------------------------------------------------------------
def wrap(x):
    """Wrap radians to (-pi, pi]."""
    return (np.asarray(x) + np.pi) % (2 * np.pi) - np.pi


def quat_err(q1, q2):
    q1, q2 = np.asarray(q1, float), np.asarray(q2, float)
    return float(min(np.max(np.abs(q1 - q2)), np.max(np.abs(q1 + q2))))


def pose_errors(mech, state, ref_bodies):
    """(max position error in mm, max quaternion error up to sign) over all bodies."""
    ep = eq = 0.0
    for i, name in enumerate(mech.bodies):
        ref = ref_bodies[name]
        ep = max(ep, float(np.max(np.abs(state.positions[i] / MM - np.asarray(ref["position"])))))
        eq = max(eq, quat_err(state.quaternions[i], ref["quaternion"]))
    return ep, eq


def fk_path_margin(g, a_deg, n=N_PATH):
    """min |forward measure| of the closed-form rest branch along t*a, t in [0, 1]; -1 if
    the rest branch stops existing somewhere on the path."""
    t = np.linspace(0.0, 1.0, n)
    f = cf.forward(g, t * a_deg[0], t * a_deg[1])
    m = cf.forward_singularity_measure(g, f["tip"], f["elbow_l"], f["elbow_r"])
    return float(np.min(np.abs(m))) if np.all(np.isfinite(m)) else -1.0


def bk_path_margin(g, P_mm, n=N_PATH):
    """min over legs of |backward measure| along the straight tip path T0 -> P; -1 if
    the path leaves the reachable region."""
    t = np.linspace(0.0, 1.0, n)[:, None]
    Q = g.T0 + t * (np.asarray(P_mm, float) - g.T0)
    b = cf.backward(g, Q[:, 0], Q[:, 1])
    ml, mr = cf.backward_singularity_measure(g, Q, b["elbow_l"], b["elbow_r"])
    m = np.minimum(np.abs(ml), np.abs(mr))
    return float(np.min(m)) if np.all(np.isfinite(m)) else -1.0


def check_fk_points(mech, g, points_deg, *, min_tested):
    L = mech.reference_length / MM
    failures, tested = [], 0
    worst = dict(tip=0.0, pos=0.0, quat=0.0)
    for a in points_deg:
        a = np.asarray(a, float)
        if fk_path_margin(g, a) < PATH_MARGIN:
            continue  # the straight path leaves the rest branch (or grazes a singularity)
        tested += 1
        ref = cf.forward(g, a[0], a[1])
        res = linkopt.solve_forward_path(mech, np.radians(a))
        if not res.success:
            failures.append(f"a={a} deg: solve_forward_path failed ({res.message}, fraction {res.fraction})")
            continue
        tip = end_effector_values(mech, res.x) / MM
        e_tip = float(np.max(np.abs(tip - ref["tip"]))) / L
        e_pos, e_q = pose_errors(mech, res.x, ref["bodies"])
        e_pos /= L
        e_mot = float(np.max(np.abs(wrap(motor_values(mech, res.x) - np.radians(a)))))
        worst = {k: max(worst[k], v) for k, v in dict(tip=e_tip, pos=e_pos, quat=e_q).items()}
        if max(e_tip, e_pos, e_q, e_mot) > REL:
            failures.append(f"a={a} deg: tip {e_tip:.2e} pos {e_pos:.2e} quat {e_q:.2e} motors {e_mot:.2e}")
    assert tested >= min_tested, f"only {tested} points on the rest branch: test not meaningful"
    assert not failures, f"{len(failures)}/{tested} FK points disagree:\n" + "\n".join(failures[:20])
    return tested, worst


def check_bk_points(mech, g, points_mm, *, min_tested):
    L = mech.reference_length / MM
    failures, tested = [], 0
    worst = dict(motor=0.0, pos=0.0, quat=0.0)
    for P in points_mm:
        P = np.asarray(P, float)
        if bk_path_margin(g, P) < PATH_MARGIN:
            continue
        tested += 1
        ref = cf.backward(g, P[0], P[1])
        res = linkopt.solve_backward_path(mech, P * MM)
        if not res.success:
            failures.append(f"P={P} mm: solve_backward_path failed ({res.message}, fraction {res.fraction})")
            continue
        e_mot = float(np.max(np.abs(wrap(motor_values(mech, res.x)
                                         - np.radians([ref["motor_l"], ref["motor_r"]])))))
        e_tip = float(np.max(np.abs(end_effector_values(mech, res.x) / MM - P))) / L
        e_pos, e_q = pose_errors(mech, res.x, ref["bodies"])
        e_pos /= L
        worst = {k: max(worst[k], v) for k, v in dict(motor=e_mot, pos=e_pos, quat=e_q).items()}
        if max(e_mot, e_tip, e_pos, e_q) > REL:
            failures.append(f"P={P} mm: motors {e_mot:.2e} rad, tip {e_tip:.2e}, pos {e_pos:.2e}, quat {e_q:.2e}")
    assert tested >= min_tested, f"only {tested} reachable points: test not meaningful"
    assert not failures, f"{len(failures)}/{tested} BK points disagree:\n" + "\n".join(failures[:20])
    return tested, worst


def state_from_reference(mech, ref_bodies) -> State:
    return State(np.array([ref_bodies[b]["position"] for b in mech.bodies], float) * MM,
                 np.array([ref_bodies[b]["quaternion"] for b in mech.bodies], float))


# ----------------------------------------------------------------------------
# 1. FK / BK against the closed form
# ----------------------------------------------------------------------------
def test_reference_geometry_matches_model(mech, geom):
    """Sanity: the closed form and linkopt read the same file the same way."""
    assert mech.bodies == ("crank_l", "crank_r", "rod_l", "rod_r")
    assert [m.name for m in mech.motors] == ["motor_l", "motor_r"]
    assert [v.name for v in mech.end_effector] == ["x", "y"]
    at = {j.name: j.at / MM for j in mech.joints}
    np.testing.assert_allclose(at["motor_l"][:2], geom.M_l, atol=1e-12)
    np.testing.assert_allclose(at["tip"][:2], geom.T0, atol=1e-12)
    s0 = rest_state(mech)
    np.testing.assert_allclose(end_effector_values(mech, s0) / MM, geom.T0, atol=1e-12)
    np.testing.assert_allclose(motor_values(mech, s0), 0.0, atol=1e-15)


def test_fk_matches_closed_form_grid_and_random(mech, geom):
    axis = np.arange(-150.0, 151.0, 37.5)
    grid = [(al, ar) for al in axis for ar in axis]
    rnd = list(np.random.default_rng(12345).uniform(-150.0, 150.0, (24, 2)))
    tested, worst = check_fk_points(mech, geom, grid + rnd, min_tested=40)
    print(f"FK: {tested} points, worst relative errors {worst}")


def test_bk_matches_closed_form_grid_and_random(mech, geom):
    xs, ys = np.arange(-120.0, 121.0, 30.0), np.arange(-60.0, 161.0, 30.0)
    grid = [(x, y) for x in xs for y in ys]
    rnd = list(np.random.default_rng(54321).uniform([-120.0, -60.0], [120.0, 160.0], (24, 2)))
    tested, worst = check_bk_points(mech, geom, grid + rnd, min_tested=25)
    print(f"BK: {tested} points, worst errors {worst}")


def test_modified_design_matches_closed_form(mech):
    p = np.array([50.0, 70.0, 110.0])  # half_base, elbow_y, tip_y (file units, mm)
    assert [d.name for d in mech.design] == ["half_base", "elbow_y", "tip_y"]
    m2 = mech.with_parameters(p)
    at = {j.name: j.at / MM for j in m2.joints}
    expected = {"motor_l": (-50, 0), "motor_r": (50, 0), "elbow_l": (-40, 70), "elbow_r": (40, 70), "tip": (0, 110)}
    for name, xy in expected.items():
        np.testing.assert_allclose(at[name], [xy[0], xy[1], 0.0], atol=1e-12, err_msg=name)
    g2 = cf.geometry_from_points(at["motor_l"], at["motor_r"], at["elbow_l"], at["elbow_r"], at["tip"])
    np.testing.assert_allclose(end_effector_values(m2, rest_state(m2)) / MM, g2.T0, atol=1e-12)

    fk_pts = [(10, -5), (30, 20), (-40, -60), (25, 25), (-20, 15), (60, 80), (-70, -30), (5, 40)]
    n_fk, _ = check_fk_points(m2, g2, fk_pts, min_tested=6)
    bk_pts = [(0, 110), (10, 100), (-25, 95), (30, 70), (-15, 60), (40, 120), (0, 40), (-50, 90)]
    n_bk, _ = check_bk_points(m2, g2, bk_pts, min_tested=6)

    # the new design really is different: same motors, a different tip
    g1 = cf.load_geometry(YAML)
    r2 = linkopt.solve_forward_path(m2, np.radians([30.0, 20.0]))
    assert r2.success
    tip2 = end_effector_values(m2, r2.x) / MM
    assert np.linalg.norm(tip2 - cf.forward(g1, 30.0, 20.0)["tip"]) > 1.0
    print(f"modified design: {n_fk} FK and {n_bk} BK points")


# ----------------------------------------------------------------------------
# 2. singular limits
# ----------------------------------------------------------------------------
def _bisect(pred, lo, hi, iters=200):
    """Largest x in [lo, hi] with pred(x) (pred(lo) true, pred(hi) false)."""
    for _ in range(iters):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if pred(mid) else (lo, mid)
    return lo


def _residual(mech, kind, state, values):
    C, _ = evaluate(layout(mech, kind), state, np.asarray(values, float), jac=False)
    return float(np.max(np.abs(C)))


def test_forward_singular_limit(mech, geom):
    """Motors (t, -t) spread the elbows until the rods are collinear at t*: sigma_min_fk -> 0
    linearly in the closed-form measure, sigma_min_bk stays bounded away from 0."""
    L = mech.reference_length / MM
    s_rest = rest_state(mech)
    sf0, sb0 = linkopt.sigma_min_fk(mech, s_rest), linkopt.sigma_min_bk(mech, s_rest)
    t_star = _bisect(lambda t: cf.forward(geom, t, -t) is not None, 0.0, 90.0)
    assert 10.0 < t_star < 30.0

    eps_list = [10.0 ** -k for k in range(0, 12)]  # deg below t*
    meas, sf, sb = [], [], []
    prev = linkopt.solve_forward_path(mech, np.radians([t_star - 3.0, -(t_star - 3.0)])).x
    for eps in eps_list:
        t = t_star - eps
        a = np.radians([t, -t])
        ref = cf.forward(geom, t, -t)
        m = abs(float(cf.forward_singularity_measure(geom, ref["tip"], ref["elbow_l"], ref["elbow_r"])))
        s_ref = state_from_reference(mech, ref["bodies"])
        # the closed-form state is an exact FK solution for linkopt's constraints too
        assert _residual(mech, "fk", s_ref, a) < 1e-12
        meas.append(m)
        sf.append(linkopt.sigma_min_fk(mech, s_ref))
        sb.append(linkopt.sigma_min_bk(mech, s_ref))
        if m > 3e-4:
            # linkopt's own FK (plain LM, warm-started along the way) converges and agrees
            r = linkopt.solve_forward(mech, a, start=prev)
            assert r.success, f"eps={eps}: {r.message}"
            e_pos, _ = pose_errors(mech, r.x, ref["bodies"])
            assert e_pos <= REL * L / m, f"eps={eps}: {e_pos:.2e} mm (measure {m:.1e})"
            assert abs(linkopt.sigma_min_fk(mech, r.x) - sf[-1]) <= 1e-2 * sf[-1]
            prev = r.x
    meas, sf, sb = map(np.array, (meas, sf, sb))
    print("measure", meas, "\nsigma_fk/rest", sf / sf0, "\nsigma_bk/rest", sb / sb0)
    assert meas[-1] < 2e-6
    assert np.all(np.diff(sf) < 0), "sigma_min_fk does not decrease monotonically"
    assert sf[-1] < 1e-3 * sf0
    ratio = sf / meas  # sigma_min_fk vanishes linearly with the rods' angle
    assert ratio.max() / ratio.min() < 1.5
    assert np.all(sb > 0.5 * sb0), "sigma_min_bk should stay bounded away from 0 at a forward singularity"


def _boundary_on_ray(g, phi_deg):
    u = np.array([np.cos(np.radians(phi_deg)), np.sin(np.radians(phi_deg))])
    r_star = _bisect(lambda r: cf.backward(g, *(g.T0 + r * u)) is not None, 0.0, 400.0)
    return u, r_star


def test_backward_singular_limit(mech, geom):
    """Tip along a ray to the workspace boundary (left crank and rod collinear):
    sigma_min_bk -> 0 linearly in the closed-form measure, sigma_min_fk stays bounded."""
    L = mech.reference_length / MM
    s_rest = rest_state(mech)
    sf0, sb0 = linkopt.sigma_min_fk(mech, s_rest), linkopt.sigma_min_bk(mech, s_rest)
    u, r_star = _boundary_on_ray(geom, 60.0)
    meas, sf, sb = [], [], []
    prev = linkopt.solve_backward_path(mech, (geom.T0 + (r_star - 2.0) * u) * MM).x
    for eps in [10.0 ** -k for k in range(0, 12)]:  # mm inside the boundary
        P = geom.T0 + (r_star - eps) * u
        ref = cf.backward(geom, *P)
        ml, mr = cf.backward_singularity_measure(geom, P, ref["elbow_l"], ref["elbow_r"])
        m = abs(float(ml))
        assert abs(float(mr)) > 0.3  # only the left leg is singular on this ray
        s_ref = state_from_reference(mech, ref["bodies"])
        assert _residual(mech, "bk", s_ref, P * MM) < 1e-12
        meas.append(m)
        sf.append(linkopt.sigma_min_fk(mech, s_ref))
        sb.append(linkopt.sigma_min_bk(mech, s_ref))
        if m > 3e-4:
            r = linkopt.solve_backward(mech, P * MM, start=prev)
            assert r.success, f"eps={eps}: {r.message}"
            e_pos, _ = pose_errors(mech, r.x, ref["bodies"])
            assert e_pos <= REL * L / m
            assert abs(linkopt.sigma_min_bk(mech, r.x) - sb[-1]) <= 1e-2 * sb[-1]
            prev = r.x
    meas, sf, sb = map(np.array, (meas, sf, sb))
    print("measure", meas, "\nsigma_bk/rest", sb / sb0, "\nsigma_fk/rest", sf / sf0)
    assert meas[-1] < 2e-6
    assert np.all(np.diff(sb) < 0), "sigma_min_bk does not decrease monotonically"
    assert sb[-1] < 1e-3 * sb0
    ratio = sb / meas
    assert ratio.max() / ratio.min() < 1.5
    assert np.all(sf > 0.5 * sf0), "sigma_min_fk should stay bounded away from 0 at a backward singularity"


@pytest.mark.parametrize("phi", [60.0, 200.0, 270.0])
def test_bk_path_beyond_reach_stops_at_boundary(mech, geom, phi):
    L = mech.reference_length / MM
    u, r_star = _boundary_on_ray(geom, phi)
    P_star = geom.T0 + r_star * u
    target = geom.T0 + (r_star + 20.0) * u
    res = linkopt.solve_backward_path(mech, target * MM)
    assert not res.success
    assert res.status != 0 and res.message
    assert 0.0 < res.fraction < 1.0
    reached = end_effector_values(mech, res.x) / MM
    # the returned state satisfies the returned targets, which lie on the ray
    np.testing.assert_allclose(reached, res.values / MM, atol=REL * L)
    np.testing.assert_allclose(res.values / MM, geom.T0 + res.fraction * (target - geom.T0), atol=REL * L)
    dist = float(np.linalg.norm(reached - P_star))
    print(f"phi={phi}: stopped {dist:.2e} mm from the closed-form boundary point")
    assert dist < 1e-3
    # ... on the rest branch, and at a backward singularity
    ref = cf.backward(geom, *reached)
    assert ref is not None
    e_pos, _ = pose_errors(mech, res.x, ref["bodies"])
    assert e_pos < 1e-4 * L
    assert linkopt.sigma_min_bk(mech, res.x) < 1e-2 * linkopt.sigma_min_bk(mech, rest_state(mech))
