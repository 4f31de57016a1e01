"""Common checks over every shipped mechanism (like scikit-learn's estimator checks)."""

from pathlib import Path

import numpy as np
import pytest

import linkopt as lo
from linkopt.io import dump_mechanism, parse_mechanism
from linkopt.kinematics import end_effector_values, evaluate, layout, motor_values

MECHANISMS = sorted((Path(__file__).parent.parent / "mechanisms").rglob("*.yaml"))


def test_there_are_examples():
    assert len(MECHANISMS) >= 2


@pytest.fixture(params=MECHANISMS, ids=lambda p: str(p.relative_to(p.parents[1])))
def mech(request):
    return lo.load_mechanism(request.param)


def test_rest_pose_is_assembled(mech):
    s0 = lo.rest_state(mech)
    targets = {"fk": np.zeros(mech.n_motors), "bk": end_effector_values(mech, s0)}
    for kind in ("fk", "bk"):
        C, J = evaluate(layout(mech, kind), s0, targets[kind])
        assert np.max(np.abs(C)) < 1e-12
        assert J.shape == (layout(mech, kind).m, mech.n_state)
    np.testing.assert_allclose(motor_values(mech, s0), 0.0, atol=1e-12)


def test_yaml_round_trip(mech):
    again = parse_mechanism(dump_mechanism(mech), "round-trip")
    assert again.name == mech.name and again.units == mech.units
    assert [j.name for j in again.joints] == [j.name for j in mech.joints]
    for a, b in zip(again.joints, mech.joints):
        assert a.type == b.type and (a.body_a, a.body_b) == (b.body_a, b.body_b)
        np.testing.assert_allclose(a.at, b.at, atol=1e-12)
        np.testing.assert_allclose(a.axes, b.axes, atol=1e-12)
    assert [m.name for m in again.motors] == [m.name for m in mech.motors]
    for a, b in zip(again.motors, mech.motors):
        assert (a.range is None) == (b.range is None)
        if a.range is not None:
            np.testing.assert_allclose(a.range, b.range, rtol=1e-12)
    np.testing.assert_allclose(again.target_lower, mech.target_lower, rtol=1e-12)
    np.testing.assert_allclose(again.target_upper, mech.target_upper, rtol=1e-12)
    np.testing.assert_allclose(again.parameter_values, mech.parameter_values)
    np.testing.assert_allclose(again.reference_length, mech.reference_length, rtol=1e-12)


def test_solve_near_rest_and_finite_metric(mech):
    s0 = lo.rest_state(mech)
    fs = lo.f_sing(mech, s0)
    assert np.isfinite(fs) and fs > 0
    step = np.array([np.radians(2.0) if m.kind == "angle" else 0.02 * mech.reference_length for m in mech.motors])
    res = lo.solve_forward_path(mech, step)
    assert res.success, res.message
    np.testing.assert_allclose(motor_values(mech, res.x), step, atol=1e-10)
    b = end_effector_values(mech, res.x)
    back = lo.solve_backward_path(mech, b)
    assert back.success, back.message
    np.testing.assert_allclose(motor_values(mech, back.x), step, atol=1e-8)
    assert np.isfinite(lo.f_sing(mech, res.x))


def test_design_parameters_move_the_model(mech):
    assert mech.design, "every shipped example says which joints may move"
    p0 = mech.parameter_values
    lo_, hi = mech.parameter_bounds.T
    p = p0 + 0.1 * (hi - p0)
    other = mech.with_parameters(p)
    assert other is not mech
    moved = any(not np.allclose(a.at, b.at) or not np.allclose(a.axes, b.axes) for a, b in zip(other.joints, mech.joints))
    assert moved
    # the original is unchanged and the new rest pose is assembled by construction
    np.testing.assert_allclose(mech.parameter_values, p0)
    C, _ = evaluate(layout(other, "fk"), lo.rest_state(other), None)
    assert np.max(np.abs(C)) < 1e-12
    assert other.reference_length == mech.reference_length


def test_check_runs(mech):
    """`linkopt check`'s evaluation on a coarse grid (2 targets per variable): finite parts,
    one IK and one adversarial sample per target, each with a state on the mechanism."""
    from linkopt.analysis import evaluate_design, singularity_measure
    from linkopt.io import resolve_config

    cfg = resolve_config(mech, None, {"sampling": {"per_dimension": 2}})
    ev = evaluate_design(mech, cfg)
    assert len(ev.targets) == len(ev.ik) == len(ev.adversarial) == 2 ** len(mech.end_effector)
    assert np.isfinite(ev.f_design) and all(v >= 0 for v in ev.parts.values())
    assert ev.f_design == pytest.approx(sum(ev.parts.values()))
    # the parts are what eq. 6 says, recomputed from the samples' states: the mean f_BK = ½‖C_BK(b^t, s)‖² of
    # the IK samples, and the mean culled f_sing (f_sing of the state, through the thresholds) of the adversarial
    f_bk = [0.5 * float(np.sum(evaluate(layout(mech, "bk"), s.state, s.target, jac=False)[0] ** 2)) for s in ev.ik]
    assert ev.parts["reachability"] == pytest.approx(np.mean(f_bk), rel=1e-9, abs=1e-15)
    culled = [float(ev.thresholds.culled(singularity_measure(mech, s.state).f_sing)) for s in ev.adversarial]
    assert ev.parts["singularity"] == pytest.approx(np.mean(culled), rel=1e-9, abs=1e-12)
    assert np.array_equal([s.reached for s in ev.ik], np.array(f_bk) <= 1e-10)
    for s in ev.ik + ev.adversarial:
        C, _ = evaluate(layout(mech, "fk"), s.state, s.a, jac=False)
        assert np.max(np.abs(C)) < 1e-9  # assembled, at its motor values
        assert np.isfinite(s.measure.f_sing)
