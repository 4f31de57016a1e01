"""Targets, IK samples (eq. 4), adversarial samples (eq. 5) and the partial gradient (§V).

Every analytic derivative is checked against central finite differences in which the FK is
re-solved (warm-started at the state, on the same branch) at the perturbed motor values.
"""

import re
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent

import five_bar_closed_form as cf  # noqa: E402

from linkopt.analysis import Thresholds, design_thresholds, evaluate_design, f_sing, partial_gradient, snake_order, target_grid
from linkopt.analysis.samples import ik_sample
from linkopt.analysis.samples import AdversarialWeights, adversarial_value, ik_residual
from linkopt.analysis.local import measure_with_gradient
from linkopt.analysis.grid import motor_space_scale  # noqa: E402
from linkopt.io import DEFAULT_CONFIG, load_mechanism, parse_mechanism  # noqa: E402
from linkopt.kinematics import (  # noqa: E402  # noqa: E402
    end_effector_values,
    evaluate,
    layout,
    solve_forward,
    solve_forward_path,
)

ROOT = HERE.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
NECK = ROOT / "mechanisms" / "neck_2dof.yaml"
MM, DEG = 1e-3, np.pi / 180

GANTRY = """
linkopt: 1
name: gantry
units: {length: mm, angle: deg}
bodies: [ground, carriage, slide, head]
ground: ground
joints:
  mx: {type: prismatic, bodies: [ground, carriage], at: [0, 0, 0], axis: [1, 0, 0], motor: {range: [-50, 50]}}
  my: {type: prismatic, bodies: [carriage, slide], at: [0, 0, 0], axis: [0, 1, 0], motor: {range: [-50, 50]}}
  mz: {type: prismatic, bodies: [slide, head], at: [0, 0, 0], axis: [0, 0, 1], motor: {range: [-50, 50]}}
end_effector:
  x: {point: {body: head, at: [10, 20, 30]}, coordinate: x, range: [-20, 20]}
  y: {point: {body: head, at: [10, 20, 30]}, coordinate: y, range: [0, 40]}
  z: {point: {body: head, at: [10, 20, 30]}, coordinate: z, range: [10, 50]}
"""

# a turning arm with a slider on it: one angle motor, one displacement motor (ã = a / L for it)
RP_ARM = """
linkopt: 1
name: rp-arm
units: {length: mm, angle: deg}
bodies: [ground, arm, slider]
ground: ground
joints:
  shoulder: {type: revolute, bodies: [ground, arm], at: [0, 0, 0], axis: [0, 0, 1], motor: {range: [-120, 120]}}
  slide:    {type: prismatic, bodies: [arm, slider], at: [50, 0, 0], axis: [1, 0, 0], motor: {range: [-60, 60]}}
end_effector:
  x: {point: {body: slider, at: [80, 0, 0]}, coordinate: x, range: [40, 90]}
  y: {point: {body: slider, at: [80, 0, 0]}, coordinate: y, range: [-30, 30]}
"""


@pytest.fixture(scope="module")
def five_bar():
    return load_mechanism(FIVE_BAR)


@pytest.fixture(scope="module")
def neck():
    return load_mechanism(NECK)


@pytest.fixture(scope="module")
def rp_arm():
    return parse_mechanism(RP_ARM, "rp_arm.yaml")


@pytest.fixture(scope="module")
def five_bar_eval():
    """The five-bar with the box [−30, 30] × [50, 110] mm: its bottom edge lies below the forward
    singular curve and its top edge out of reach, so both parts of f_design are non-zero."""
    text = FIVE_BAR.read_text()
    text, n1 = re.subn(r"coordinate: x, range: \[[^\]]*\]", "coordinate: x, range: [-30, 30]", text)
    text, n2 = re.subn(r"coordinate: y, range: \[[^\]]*\]", "coordinate: y, range: [50, 110]", text)
    assert n1 == n2 == 1
    mech = parse_mechanism(text, "five_bar_box.yaml")
    return mech, evaluate_design(mech, DEFAULT_CONFIG.merged(mech.config))


def assembled(mech, motors_file_units):
    a = np.asarray(motors_file_units, dtype=float) / mech.motor_scales()
    res = solve_forward_path(mech, a)
    assert res.success
    return a, res.x


def fd_over_motors(mech, state, a, fn, h=4e-5):
    """Central differences of fn(state', a') over ã (Richardson-extrapolated from h and h/2, so
    that h can be large next to the FK tolerance), FK re-solved warm at ``state``."""
    v = motor_space_scale(mech)

    def central(i, hh):
        vals = []
        for sgn in (1, -1):
            ai = a.copy()
            ai[i] += sgn * hh / v[i]
            res = solve_forward(mech, ai, start=state)
            assert res.success
            vals.append(np.atleast_1d(fn(res.x, ai)))
        return (vals[0] - vals[1]) / (2 * hh)

    return np.stack([(4 * central(i, h / 2) - central(i, h)) / 3 for i in range(mech.n_motors)], axis=-1)


# --------------------------------------------------------------------------- targets
def test_target_counts_k_to_the_d(five_bar):
    assert target_grid(five_bar, 3).shape == (9, 2)
    assert target_grid(five_bar, 4).shape == (16, 2)
    gantry = parse_mechanism(GANTRY, "gantry.yaml")
    assert gantry.n_motors == 3
    assert target_grid(gantry, 3).shape == (27, 3)


@pytest.mark.parametrize("k", [3, 4])
def test_targets_cover_boundary_and_interior(five_bar, k):
    T = target_grid(five_bar, k)
    lo, hi = five_bar.target_lower, five_bar.target_upper
    assert len({tuple(np.round(t, 12)) for t in T}) == k**2  # all distinct
    for j in range(2):  # each variable takes k equally spaced values from lo to hi
        assert np.allclose(np.unique(np.round(T[:, j], 12)), np.linspace(lo[j], hi[j], k))
    corners = {(x, y) for x in (lo[0], hi[0]) for y in (lo[1], hi[1])}
    assert corners <= {tuple(t) for t in T}
    interior = (T > lo + 1e-12).all(axis=1) & (T < hi - 1e-12).all(axis=1)
    assert interior.sum() == (k - 2) ** 2


def test_targets_3d_boundary_and_interior():
    gantry = parse_mechanism(GANTRY, "gantry.yaml")
    T = target_grid(gantry, 3)
    lo, hi = gantry.target_lower, gantry.target_upper
    assert len({tuple(np.round(t, 12)) for t in T}) == 27
    centre = 0.5 * (lo + hi)
    assert any(np.allclose(t, centre) for t in T)  # the one interior point
    assert sum(bool(((t == lo) | (t == hi)).all()) for t in T) == 8  # the corners


@pytest.mark.parametrize("shape", [(3, 3), (4, 4), (3, 3, 3), (2, 5, 3)])
def test_snake_order_neighbours(shape):
    axes = [np.arange(n, dtype=float) for n in shape]
    P = snake_order(axes)
    assert len(P) == np.prod(shape)
    assert np.array_equal(P[0], np.zeros(len(shape)))
    steps = np.abs(np.diff(P, axis=0))
    # consecutive points differ by one grid step in exactly one variable
    assert np.all(steps.sum(axis=1) == 1) and np.all(steps.max(axis=1) == 1)


# --------------------------------------------------------------------------- gradients
@pytest.mark.parametrize("which, motors", [("five_bar", (20.0, -10.0)), ("five_bar", (35.0, 3.0)),
                                           ("neck", (15.0, -10.0)), ("rp_arm", (30.0, -40.0))])
def test_fsing_gradient_matches_finite_differences(request, which, motors):
    mech = request.getfixturevalue(which)
    a, s = assembled(mech, motors)
    meas, grad, dsdat, _ = measure_with_gradient(mech, s, a)
    assert meas.f_sing == pytest.approx(f_sing(mech, s), rel=1e-12)
    fd = fd_over_motors(mech, s, a, lambda st, _a: f_sing(mech, st))[0]
    assert grad == pytest.approx(fd, rel=1e-5, abs=1e-6 * np.max(np.abs(fd)))


@pytest.mark.parametrize("which, motors, target", [("five_bar", (20.0, -10.0), (-25.0, 75.0)),
                                                   ("five_bar", (35.0, 3.0), (-30.0, 50.0)),
                                                   ("neck", (15.0, -10.0), (-20.0, 10.0)),
                                                   ("rp_arm", (30.0, -40.0), (60.0, 20.0))])
def test_ik_residual_jacobian_matches_finite_differences(request, which, motors, target):
    mech = request.getfixturevalue(which)
    a, s = assembled(mech, motors)
    bt = np.asarray(target) / mech.ee_scales()
    f0 = f_sing(mech, s)
    for th, active in ((Thresholds.from_alpha_minus(0.9 * f0, 1.4286), True),
                       (Thresholds.from_alpha_minus(2.0 * f0, 1.4286), False)):
        r, Jr = ik_residual(mech, s, a, bt, th)
        C, _ = evaluate(layout(mech, "bk"), s, bt, jac=False)
        fc = float(th.culled(f0))
        assert 0.5 * float(r @ r) == pytest.approx(0.5 * float(C @ C) + fc, rel=1e-12)
        assert (fc > 0) == active
        if not active:
            assert np.all(Jr[-1] == 0.0)
        fd = fd_over_motors(mech, s, a, lambda st, aa: ik_residual(mech, st, aa, bt, th)[0])
        # the C_BK rows, and the f_c row (much larger: f_c'/√(2 f_c) ∂f/∂ã), each to its own scale
        assert Jr[:-1] == pytest.approx(fd[:-1], rel=1e-5, abs=1e-6 * np.max(np.abs(fd[:-1])))
        assert Jr[-1] == pytest.approx(fd[-1], rel=1e-5, abs=1e-6 * max(1e-12, np.max(np.abs(fd[-1]))))


@pytest.mark.parametrize("which, motors", [("five_bar", (35.0, 3.0)), ("neck", (15.0, -10.0)),
                                           ("rp_arm", (30.0, -40.0))])
def test_adversarial_gradient_matches_finite_differences(request, which, motors):
    mech = request.getfixturevalue(which)
    a, s = assembled(mech, motors)
    v = motor_space_scale(mech)
    f0 = f_sing(mech, s)
    th = Thresholds.from_alpha_minus(0.85 * f0, 1.4286)  # f in ψ's cubic part
    b = end_effector_values(mech, s)
    width = mech.target_upper - mech.target_lower
    # a box whose lower bounds lie just below b, so that R2 (eq. 9-10) matters
    w = AdversarialWeights(w1=1.0, w2=1.0, rho=np.array([0.05, 0.08]), eps=0.03 * width,
                           lower=b - 0.01 * width, upper=b + 2 * width)
    a_ik = a - np.array([0.02, -0.03]) / v
    F, g, _, _ = adversarial_value(mech, s, a, a_ik, th, w)
    parts = [float(th.psi(f0)), 0.5 * float((((a - a_ik) * v) / w.rho) @ (((a - a_ik) * v) / w.rho)) * th.alpha_t]
    assert F > parts[0] + parts[1]  # R2 contributes
    fd = fd_over_motors(mech, s, a, lambda st, aa: adversarial_value(mech, st, aa, a_ik, th, w, want_grad=False)[0])[0]
    assert g == pytest.approx(fd, rel=1e-5, abs=1e-6 * np.max(np.abs(fd)))


def test_partial_gradient_matches_finite_differences_with_frozen_motors(five_bar_eval):
    five_bar, ev = five_bar_eval
    assert ev.parts["reachability"] > 0 and ev.parts["singularity"] > 0  # both parts of eq. 6 are exercised
    g = partial_gradient(five_bar, ev)
    p0 = five_bar.parameter_values
    th = ev.thresholds

    def f_design_frozen(p):
        m = five_bar.with_parameters(p)
        lay_b = layout(m, "bk")
        total = 0.0
        for smp in ev.ik:  # f_BK at the frozen IK motors, FK re-solved for the new design
            res = solve_forward(m, smp.a, start=smp.state)
            assert res.success
            C, _ = evaluate(lay_b, res.x, smp.target, jac=False)
            total += 0.5 * float(C @ C)
        for smp in ev.adversarial:  # culled f_sing at the frozen adversarial motors
            res = solve_forward(m, smp.a, start=smp.state)
            assert res.success
            total += float(th.culled(f_sing(m, res.x)))
        return total / len(ev.ik)

    assert f_design_frozen(p0) == pytest.approx(ev.f_design, rel=1e-9)
    h = 1e-4  # mm
    fd = np.array([(f_design_frozen(p0 + h * e) - f_design_frozen(p0 - h * e)) / (2 * h) for e in np.eye(len(p0))])
    assert np.all(np.abs(fd) > 0)
    assert g == pytest.approx(fd, rel=1e-4)


# --------------------------------------------------------------------------- IK behaviour
def test_ik_reaches_a_reachable_target_on_the_rest_branch(five_bar):
    g = cf.load_geometry(FIVE_BAR)
    th = design_thresholds(five_bar, DEFAULT_CONFIG)
    target = np.array([-30.0, 80.0])
    smp = ik_sample(five_bar, target * MM, th)
    assert smp.message == "target reached" and smp.f_bk < 1e-20 and smp.f_sing_culled == 0
    ref = cf.backward(g, *target)
    assert np.degrees(smp.a) == pytest.approx([float(ref["motor_l"]), float(ref["motor_r"])], abs=1e-7)


def test_ik_blocked_by_a_forward_singularity_stops_before_it(five_bar):
    g = cf.load_geometry(FIVE_BAR)
    th = design_thresholds(five_bar, DEFAULT_CONFIG)
    smp = ik_sample(five_bar, np.array([0.0, 50.0]) * MM, th)  # below the singular curve (y ≈ 57.7 at x = 0)
    assert smp.f_bk > 1e-6  # not reached
    # stopped where the culled metric switches on: just beyond α−, far below α+
    assert th.alpha_minus < smp.measure.f_sing < th.alpha_minus + 0.05 * (th.alpha_plus - th.alpha_minus)
    assert smp.measure.kind == "fk"
    # on the rest side of the closed-form singular curve (the FK never crossed it)
    fk = cf.forward(g, *np.degrees(smp.a))
    sign = np.sign(cf.forward_singularity_measure(g, fk["tip"], fk["elbow_l"], fk["elbow_r"]))
    rest = np.sign(cf.forward_singularity_measure(g, g.T0, g.E_l0, g.E_r0))
    assert sign == rest
    assert np.allclose(fk["tip"], smp.b / MM, atol=1e-6)
    assert smp.b[1] / MM > 57.7  # the tip stays above the curve
    # and that is a minimum of eq. 4: the gradient vanishes (relative to its parts)
    r, Jr = ik_residual(five_bar, smp.state, smp.a, smp.target, th)
    parts = np.abs(Jr[:-1].T @ r[:-1]) + np.abs(Jr[-1] * r[-1])
    assert np.all(np.abs(Jr.T @ r) <= 1e-4 * parts)


def test_ik_beyond_the_workspace_stops_at_a_backward_singularity(five_bar):
    g = cf.load_geometry(FIVE_BAR)
    th = design_thresholds(five_bar, DEFAULT_CONFIG)
    target = np.array([0.0, 125.0])
    assert cf.backward(g, *target) is None
    smp = ik_sample(five_bar, target * MM, th)
    assert smp.f_bk > 1e-4
    assert smp.measure.kind == "bk"
    assert th.alpha_minus < smp.measure.f_sing < th.alpha_plus


def test_ik_honours_motor_ranges(five_bar):
    text = FIVE_BAR.read_text().replace("motor: {range: [-150, 150]}}\n  motor_r", "motor: {range: [-5, 5]}}\n  motor_r", 1)
    mech = parse_mechanism(text, "tight.yaml")
    th = design_thresholds(mech, DEFAULT_CONFIG)
    smp = ik_sample(mech, np.array([-30.0, 80.0]) * MM, th)  # needs motor_l ≈ 20°
    assert np.degrees(smp.a[0]) == pytest.approx(5.0, abs=1e-9)
    assert smp.f_bk > 1e-6


def test_every_sample_is_an_assembled_state_on_the_rest_branch(five_bar_eval):
    """FK is always continued from the last accepted state (never restarted from rest, never a
    failed point taken for a minimum): each sample's state solves FK for its motors and is the
    rest branch's pose for them (closed form)."""
    five_bar, ev = five_bar_eval
    g = cf.load_geometry(FIVE_BAR)
    lay_f = layout(five_bar, "fk")
    for smp in list(ev.ik) + list(ev.adversarial):
        C, _ = evaluate(lay_f, smp.state, smp.a, jac=False)
        assert np.max(np.abs(C)) < 1e-10
        tip = cf.forward(g, *np.degrees(smp.a))["tip"]
        assert smp.b / MM == pytest.approx(tip, abs=1e-7)
        assert np.all(np.abs(np.degrees(smp.a)) <= 150.0)
