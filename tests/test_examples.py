"""The shipped examples: the paper's five (issue 6) and four classic parallel mechanisms (issue 13).
Each initial design in mechanisms/ fails `check` for the reason its description gives; each
optimized design in mechanisms/optimized/ passes `check` by the initial design's α−, and the fast
ones pass `check --dense` here (scripts/verify_examples.py runs the dense check of all of them, and
the Stewart platform's `check` of all 729 targets)."""

from pathlib import Path

import pytest

from linkopt.analysis import dense_check, design_thresholds, evaluate_design, target_grid
from linkopt.bench import example_config
from linkopt.io import load_mechanism, resolve_config
from linkopt.usecases import check_design
from linkopt.model import SINGULARITY_WORD

ROOT = Path(__file__).parent.parent
#: what each initial design's description says is wrong: kinds of singularity, and unreachable targets
EXPECTED = {
    "five_bar": {"forward", "unreachable"},
    "finger": {"forward"},
    "neck_2dof": {"forward"},
    "jansen_2motor": {"forward", "backward"},
    "neck_3dof": {"forward", "backward", "unreachable"},
}
FAST = ("five_bar", "neck_2dof", "finger")
DENSE = 20



def _verdict(mech, ev) -> list[str]:
    """check's verdict of an evaluation already made."""
    return check_design(mech, resolve_config(mech, None), evaluation=ev).verdict

def _config(name, mech):
    return resolve_config(mech, example_config(ROOT / "configs", name))


def _evaluate(path, name):
    mech = load_mechanism(path)
    cfg = _config(name, mech)
    th = design_thresholds(mech, cfg)
    return mech, th, evaluate_design(mech, cfg, thresholds=th)


@pytest.mark.parametrize("name", sorted(EXPECTED))
def test_initial_design_fails_for_the_stated_reason(name):
    mech, th, ev = _evaluate(ROOT / "mechanisms" / f"{name}.yaml", name)
    assert not ev.passes
    found = {SINGULARITY_WORD[a.measure.kind] for a in ev.adversarial if a.f_sing_culled > 0}
    if not np.array([s.reached for s in ev.ik]).all():
        found.add("unreachable")
    assert EXPECTED[name] <= found, f"{name}: expected {EXPECTED[name]}, check found {found}"
    verdict = " ".join(_verdict(mech, ev))
    for kind in EXPECTED[name] - {"unreachable"}:
        assert f"{kind} singularity" in verdict
    if "unreachable" in EXPECTED[name]:
        assert "out of reach" in verdict


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(EXPECTED) + ["planar_3rrr", "delta", "spherical_wrist", "stewart"])
def test_optimized_design_passes_check(name):
    """(The Stewart platform on its 64 box corners, the configuration it was optimized with:
    `linkopt check` of all 729 targets takes about two minutes, scripts/verify_examples.py runs it.)"""
    path = ROOT / "mechanisms" / "optimized" / f"{name}.yaml"
    assert path.exists(), f"{path} is not shipped"
    mech, th, ev = _evaluate(path, name)
    initial = load_mechanism(ROOT / "mechanisms" / f"{name}.yaml")
    # judged by the initial design's yardstick, which the optimized file carries
    assert th.alpha_minus == pytest.approx(design_thresholds(initial, _config(name, initial)).alpha_minus)
    assert ev.passes, _verdict(mech, ev)
    # only design parameters moved, within their bounds
    assert [d.name for d in mech.design] == [d.name for d in initial.design]
    lo_, hi = initial.parameter_bounds.T
    assert all(lo_ <= mech.parameter_values) and all(mech.parameter_values <= hi)


@pytest.mark.slow
@pytest.mark.parametrize("name, n", [(f, DENSE) for f in FAST] + [("planar_3rrr", 20), ("spherical_wrist", 20), ("delta", 12)])
def test_fast_optimized_designs_pass_the_dense_check(name, n):
    mech, th, _ = _evaluate(ROOT / "mechanisms" / "optimized" / f"{name}.yaml", name)
    dn = dense_check(mech, th.alpha_minus, n)
    assert dn.passes and dn.unreachable == 0 and dn.over_alpha == 0 and dn.two_way_failures == 0
    assert dn.cells == n ** len(mech.end_effector) and dn.max_f_sing < th.alpha_minus


# ---------------------------------------------------------------------------------------------
# Issue 13, item 6: four classic parallel mechanisms against independent closed forms
# (tests/reference/parallel_closed_forms.py, numpy + pyyaml only). linkopt's IK (BK solve) and FK
# (FK solve) agree with them to 1e-8 of the mechanism's size (lengths: 1e-8 · L; angles: 1e-8 rad).

import numpy as np  # noqa: E402
import parallel_closed_forms as cf  # noqa: E402

import linkopt  # noqa: E402
from linkopt.analysis import singularity_measure  # noqa: E402
from linkopt.kinematics import State, ds_db, end_effector_values, evaluate, layout, motor_values  # noqa: E402

NEW = {n: ROOT / "mechanisms" / f"{n}.yaml" for n in ("planar_3rrr", "delta", "spherical_wrist", "stewart")}


def _tol(mech):
    """Per-variable tolerances in file units: 1e-8 of the size (L) for lengths, 1e-8 rad for angles."""
    return 1e-8 * np.where([v.is_length for v in mech.end_effector], mech.reference_length, 1.0) * mech.ee_scales()


def _motor_tol(mech):
    return 1e-8 * np.where([m.kind == "displacement" for m in mech.motors], mech.reference_length, 1.0) \
        * mech.motor_scales()


def _targets(mech, n, seed, lo=None, hi=None):
    lo = mech.target_lower if lo is None else lo
    hi = mech.target_upper if hi is None else hi
    return lo + (hi - lo) * np.random.default_rng(seed).random((n, len(lo)))


def _ik_fk_agree(name, reference_ik, n=4, seed=0, lo=None, hi=None, path=None):
    """linkopt's IK = the reference's at random targets, and its FK at those motors gives the target back."""
    path = NEW[name] if path is None else path
    mech = linkopt.load_mechanism(path)
    J = cf.joints_of(path)
    es, ms = mech.ee_scales(), mech.motor_scales()
    worst = 0.0
    for b in _targets(mech, n, seed, lo, hi):
        res = linkopt.solve_backward_path(mech, b)
        assert res.success, res.message
        a = motor_values(mech, res.x)
        ref = reference_ik(J, mech, b * es)
        assert ref is not None
        np.testing.assert_allclose(a * ms, ref, rtol=0, atol=_motor_tol(mech).max())
        fk = linkopt.solve_forward_path(mech, a)
        assert fk.success, fk.message
        np.testing.assert_allclose(end_effector_values(mech, fk.x) * es, b * es, rtol=0, atol=_tol(mech).max())
        worst = max(worst, float(np.max(np.abs(a * ms - ref) / _motor_tol(mech))))
    return mech, J, worst


def _p0(mech):
    return np.asarray(mech.end_effector[0].at) / mech.units.length_scale


def test_3rrr_ik_and_fk_match_the_per_leg_closed_form():
    # on this side of the type II singularity (yaw > -25), where FK from rest stays on its assembly mode
    mech = linkopt.load_mechanism(NEW["planar_3rrr"])
    lo = mech.target_lower.copy()
    lo[2] = np.radians(-20)
    _ik_fk_agree("planar_3rrr", lambda J, m, b: cf.rrr_ik(J, *b), lo=lo)


def _rrr_state(mech, J, x, y, phi):
    poses = cf.rrr_bodies(J, x, y, phi)
    pos = np.array([[t[0], t[1], 0.0] for _, t in poses]) * mech.units.length_scale
    quat = np.array([[np.cos(a / 2), 0, 0, np.sin(a / 2)] for a, _ in poses])
    s = State(pos, quat)
    C, _ = evaluate(layout(mech, "fk"), s, motor_values(mech, s), jac=False)
    assert np.max(np.abs(C)) < 1e-12  # the closed form's pose is on the mechanism
    np.testing.assert_allclose(end_effector_values(mech, s) * mech.ee_scales(), [x, y, phi], atol=1e-9)
    return s


def test_3rrr_type_one_and_two_singularities_are_linkopts():
    from scipy.optimize import brentq

    mech = linkopt.load_mechanism(NEW["planar_3rrr"])
    J = cf.joints_of(NEW["planar_3rrr"])
    rest = singularity_measure(mech, linkopt.rest_state(mech))
    # type II: the rods' lines concurrent, at yaw between -25 and -30 (the box's -30 layer is beyond it)
    phi2 = brentq(lambda p: cf.rrr_type2(J, 0, 0, p), -30, -25, xtol=1e-13)
    assert -30 < phi2 < -25
    sm = singularity_measure(mech, _rrr_state(mech, J, 0, 0, phi2))
    assert sm.sigma_min_fk < 1e-7 * rest.sigma_min_fk and sm.sigma_min_bk > 0.5 * rest.sigma_min_bk
    # type I: leg a folded (|C_a - A_a| = l2 - l1), platform moved up towards motor a
    A, B0, C0 = J["motor_a"][0][:2], J["elbow_a"][0][:2], J["wrist_a"][0][:2]
    fold = abs(np.linalg.norm(C0 - B0) - np.linalg.norm(B0 - A))
    y1 = brentq(lambda y: np.linalg.norm(C0 + [0, y] - A) - fold * (1 + 1e-15), 0, 60, xtol=1e-13)
    assert abs(cf.rrr_type1(J, 0, y1, 0)[0]) < 1e-6
    sm = singularity_measure(mech, _rrr_state(mech, J, 0, y1, 0))
    assert sm.sigma_min_bk < 1e-5 * rest.sigma_min_bk and sm.sigma_min_fk > 0.1 * rest.sigma_min_fk


def test_delta_ik_and_fk_match_the_three_sphere_closed_form():
    mech = linkopt.load_mechanism(NEW["delta"])
    hi = mech.target_upper.copy()
    hi[2] -= 0.4 * (hi[2] - mech.target_lower[2])  # below the workspace's top boundary
    mech, J, _ = _ik_fk_agree("delta", lambda J, m, b: cf.delta_ik(J, _p0(m), b), hi=hi)
    es = mech.ee_scales()
    for a in np.radians([[10, -20, 5], [-15, 0, 25], [30, 20, 10]]):
        fk = linkopt.solve_forward_path(mech, a)
        assert fk.success, fk.message
        ref = cf.delta_fk(J, _p0(mech), np.degrees(a))
        np.testing.assert_allclose(end_effector_values(mech, fk.x) * es, ref, rtol=0, atol=_tol(mech).max())


def test_wrist_ik_and_fk_match_the_per_leg_closed_form():
    _ik_fk_agree("spherical_wrist", lambda J, m, b: cf.wrist_ik(J, *b))


def test_stewart_ik_fk_and_jacobian_match_the_leg_lengths():
    mech, J, _ = _ik_fk_agree("stewart", lambda J, m, b: cf.stewart_ik(J, _p0(m), b[:3], b[3:]), n=3)
    es, ms = mech.ee_scales(), mech.motor_scales()
    for b in _targets(mech, 2, 5):
        res = linkopt.solve_backward_path(mech, b)
        assert res.success, res.message
        ref = cf.stewart_jacobian(J, _p0(mech), (b * es)[:3], (b * es)[3:])  # mm/mm, mm/rad
        # linkopt's da/db = (∂a/∂s)(ds/db): the FK layout's motor rows times the BK sensitivity (SI)
        fk = layout(mech, "fk")
        _, Jfk = evaluate(fk, res.x, motor_values(mech, res.x))
        da_db = (Jfk[fk.target_rows] / -fk.target_scale[:, None]) @ ds_db(mech, res.x)
        per_file = ms[:, None] * da_db / np.where([v.is_length for v in mech.end_effector], es, 1.0)[None, :]
        np.testing.assert_allclose(per_file, ref, rtol=0, atol=1e-8 * np.abs(ref).max())


def test_stewart_target_beyond_the_stroke_is_so_by_the_leg_lengths():
    mech = linkopt.load_mechanism(NEW["stewart"])
    J = cf.joints_of(NEW["stewart"])
    t = np.array([-20, -20, 170, -10, -10, -15.0])  # a corner check reports out of reach (leg 0: 49.2 mm)
    ref = cf.stewart_ik(J, _p0(mech), t[:3], t[3:])
    lo, hi = mech.motor_bounds()
    assert np.any(ref * 1e-3 < lo) or np.any(ref * 1e-3 > hi)
    res = linkopt.solve_backward_path(mech, t / mech.ee_scales())
    assert res.success
    np.testing.assert_allclose(motor_values(mech, res.x) * mech.motor_scales(), ref, atol=_motor_tol(mech).max())


def _new_check(name):
    mech = linkopt.load_mechanism(NEW[name])
    cfg = resolve_config(mech, None)
    th = design_thresholds(mech, cfg)
    return mech, th, evaluate_design(mech, cfg, thresholds=th)


def test_3rrr_initial_design_fails_beyond_its_type_two_singularity():
    mech, th, ev = _new_check("planar_3rrr")
    assert not ev.passes
    yaw = np.degrees(np.array([t[2] for t in ev.targets]))
    np.testing.assert_array_equal(~np.array([s.reached for s in ev.ik]), np.isclose(yaw, -30))  # the layer beyond the singularity
    verdict = " ".join(_verdict(mech, ev))
    assert "forward singularity" in verdict and "9 of 27 targets out of reach" in verdict


def test_delta_initial_design_fails_above_its_workspace():
    mech, th, ev = _new_check("delta")
    J = cf.joints_of(NEW["delta"])
    assert not ev.passes
    z_top = np.isclose([t[2] for t in ev.targets], mech.target_upper[2])
    np.testing.assert_array_equal(~np.array([s.reached for s in ev.ik]), z_top)
    for t in np.array(ev.targets)[z_top]:
        assert cf.delta_ik(J, _p0(mech), t * mech.ee_scales()) is None  # truly out of reach


def test_wrist_initial_design_fails_on_singularity_limited_corners():
    mech, th, ev = _new_check("spherical_wrist")
    J = cf.joints_of(NEW["spherical_wrist"])
    assert not ev.passes and not np.array([s.reached for s in ev.ik]).all()
    for t in np.array(ev.targets)[~np.array([s.reached for s in ev.ik])]:
        ref = cf.wrist_ik(J, *(t * mech.ee_scales()))
        assert ref is not None  # reachable...
        res = linkopt.solve_backward_path(mech, t)
        assert res.success
        np.testing.assert_allclose(motor_values(mech, res.x) * mech.motor_scales(), ref, atol=1e-6)
        assert linkopt.f_sing(mech, res.x) > th.alpha_minus  # ...but only beyond α−


# ---------------------------------------------------------------------------------------------
# Issue 13, item 6: the closed forms confirm the new examples' repairs (mechanisms/optimized/, made by
# `linkopt optimize mechanisms/NAME.yaml --config configs/NAME.yaml`; the 3-RRR's is confirmed by its
# type I/II conditions in tests/test_reach_ranking.py).
OPT = {n: ROOT / "mechanisms" / "optimized" / f"{n}.yaml" for n in ("delta", "spherical_wrist", "stewart")}


def _grid(mech, n):
    """The n^d targets of the box, file units (`target_grid`, the grid check samples)."""
    return target_grid(mech, n) * mech.ee_scales()


def test_optimized_delta_reaches_its_whole_box_by_the_three_sphere_closed_form():
    mech = linkopt.load_mechanism(OPT["delta"])
    J, p0 = cf.joints_of(OPT["delta"]), _p0(mech)
    lo, hi = (b * mech.motor_scales() for b in mech.motor_bounds())
    for p in _grid(mech, 9):  # 729 points, the top layer included (out of reach before)
        th = cf.delta_ik(J, p0, p)
        assert th is not None and np.all(lo < th) and np.all(th < hi), p
        np.testing.assert_allclose(cf.delta_fk(J, p0, th), p, atol=1e-6)  # mm: 3e-9 of the size
    _ik_fk_agree("delta", lambda J, m, b: cf.delta_ik(J, _p0(m), b), path=OPT["delta"])


def test_optimized_wrist_matches_the_per_leg_closed_form_over_its_box():
    mech = linkopt.load_mechanism(OPT["spherical_wrist"])
    J = cf.joints_of(OPT["spherical_wrist"])
    assert all(cf.wrist_ik(J, *b) is not None for b in _grid(mech, 9))
    _ik_fk_agree("spherical_wrist", lambda J, m, b: cf.wrist_ik(J, *b), path=OPT["spherical_wrist"])


def test_optimized_stewart_keeps_every_leg_within_its_stroke_by_the_leg_lengths():
    initial, mech = linkopt.load_mechanism(NEW["stewart"]), linkopt.load_mechanism(OPT["stewart"])
    (J0, p00), (J, p0) = ((cf.joints_of(f), _p0(m)) for f, m in ((NEW["stewart"], initial), (OPT["stewart"], mech)))
    hi = mech.motor_bounds()[1] * mech.motor_scales()
    grid = _grid(mech, 3)  # the 729 targets of check
    need0 = np.array([np.abs(cf.stewart_ik(J0, p00, b[:3], b[3:])).max() for b in grid])
    need = np.array([np.abs(cf.stewart_ik(J, p0, b[:3], b[3:])).max() for b in grid])
    assert (need0 > hi.max()).sum() == 10 and need0.max() == pytest.approx(49.19, abs=0.01)  # as described
    assert need.max() < hi.min()  # every target within the stroke after the repair
    for i in range(6):  # the legs stay straight: each prismatic axis within 0.3 deg of its U-S line
        B, P, a = J[f"base_{i}"][0], J[f"top_{i}"][0], J[f"leg_{i}"][1][0]
        assert np.degrees(np.arccos((P - B) @ a / np.linalg.norm(P - B))) < 0.3
    _ik_fk_agree("stewart", lambda J, m, b: cf.stewart_ik(J, _p0(m), b[:3], b[3:]), n=2, path=OPT["stewart"])
