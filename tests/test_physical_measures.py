"""Clearance and motor efforts at a pose (issue 22), each against an independent reference:

* the clearance of the five-bar's capsules from the closed-form joint positions
  (tests/reference/five_bar_closed_form.py) and a plain segment distance written here (a golden-section
  search of the point–segment distance along one segment), at random poses;
* the soft minimum's gradient with respect to the state by central differences, at random states;
* the efforts of a force at the five-bar's tip from its closed-form Jacobian (virtual work), of a force
  on the Stewart platform from its closed-form leg Jacobian (prismatic motors, newtons), and of a
  torque on the neck's head from finite differences of its FK (no ds/da); the effort ratio's smooth
  maximum's gradient by central differences through FK;
* which singularity makes the efforts unbounded: a forward one (the rods of the five-bar collinear),
  not a backward one (a leg stretched out), by the closed form and by linkopt.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

import five_bar_closed_form as cf
import parallel_closed_forms as pcf
from linkopt.analysis import clearance, motor_efforts
from linkopt.analysis.efforts import efforts_at
from linkopt.io import parse_mechanism, pose_report
from linkopt.kinematics import end_effector_values, rest_state, retract, solve_backward_path, solve_forward_path
from linkopt.model.geometry import capsule_set

ROOT = Path(__file__).resolve().parents[1]
FIVE = (ROOT / "mechanisms" / "five_bar.yaml").read_text(encoding="utf-8")
SOLID = FIVE.replace("motor: {range: [-150, 150]}}", "motor: {range: [-150, 150], effort: 1.5}}") + """geometry:
  crank_l: {radius: 4}
  crank_r: {radius: 4}
  rod_l:   {radius: 3, offset: [0, 0, 8]}
  rod_r:   {radius: 3, offset: [0, 0, 16]}
  ground:  {radius: 5, capsules: [[[-60, 40, 0], [-20, 40, 0], 5], [motor_r, [60, -20, 0], 3]]}
clearance: {min: 2, ignore: [[crank_l, rod_r]]}
load: {force: [3, -20, 0]}
"""


# --------------------------------------------------------------------------- a plain segment distance
def point_segment(p, a, b):
    ab = b - a
    u = 0.0 if ab @ ab == 0 else min(1.0, max(0.0, (p - a) @ ab / (ab @ ab)))
    return float(np.linalg.norm(a + u * ab - p))


def segment_distance(p0, p1, q0, q1):
    """min over s of the distance from p(s) to [q0, q1]: convex in s, golden-section search."""
    f = lambda s: point_segment(p0 + s * (p1 - p0), q0, q1)  # noqa: E731
    lo, hi = 0.0, 1.0
    g = (math.sqrt(5) - 1) / 2
    for _ in range(200):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        if f(m1) <= f(m2):
            hi = m2
        else:
            lo = m1
    return min(f(0.5 * (lo + hi)), f(0.0), f(1.0))


def reference_clearance(g, theta_l, theta_r):
    """The five-bar's clearance (mm) and pair from the closed form: the capsules of SOLID and the pairs its
    rule checks (written out here: bodies that share no joint at both capsules' ends, minus the ignored)."""
    f = cf.forward(g, theta_l, theta_r)
    z = lambda p, h=0.0: np.array([p[0], p[1], h])  # noqa: E731
    El, Er, T = f["elbow_l"], f["elbow_r"], f["tip"]
    caps = {"crank_l": (z(g.M_l), z(El), 4), "crank_r": (z(g.M_r), z(Er), 4),
            "rod_l": (z(El, 8), z(T, 8), 3), "rod_r": (z(Er, 16), z(T, 16), 3),
            "base": (z(g.M_l), z(g.M_r), 5), "bar": (np.array([-60, 40, 0.]), np.array([-20, 40, 0.]), 5),
            "post": (z(g.M_r), np.array([60, -20, 0.]), 3)}
    checked = [("crank_l", "crank_r"), ("crank_l", "bar"), ("crank_l", "post"), ("crank_r", "rod_l"),
               ("crank_r", "bar"), ("rod_l", "base"), ("rod_l", "bar"), ("rod_l", "post"), ("rod_r", "base"),
               ("rod_r", "bar"), ("rod_r", "post")]
    vals = {(a, b): segment_distance(caps[a][0], caps[a][1], caps[b][0], caps[b][1]) - caps[a][2] - caps[b][2]
            for a, b in checked}
    pair = min(vals, key=vals.get)
    body = lambda n: "ground" if n in ("base", "bar", "post") else n  # noqa: E731
    return vals[pair], {body(pair[0]), body(pair[1])}


@pytest.fixture(scope="module")
def solid():
    return parse_mechanism(SOLID, "solid.yaml"), cf.load_geometry({"joints": parse_yaml_joints()})


def parse_yaml_joints():
    return yaml.safe_load(FIVE)["joints"]


def random_motor_poses(mech, n, seed):
    """FK poses of the rest branch at random motor angles (deg) that linkopt and the closed form both
    assemble."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < n:
        th = rng.uniform(-60, 60, 2)
        res = solve_forward_path(mech, np.radians(th))
        if res.success:
            out.append((th, res.x))
    return out


def test_clearance_matches_closed_form_positions_and_a_plain_distance(solid):
    mech, g = solid
    worst = 0.0
    for th, s in random_motor_poses(mech, 12, seed=1):
        ref, pair = reference_clearance(g, *th)
        rep = pose_report(mech, s)["clearance"]
        assert set(rep["bodies"]) == pair
        worst = max(worst, abs(rep["min"] - ref) / max(1.0, abs(ref)))
    assert worst <= 1e-6, worst


def test_soft_clearance_gradient_by_central_differences(solid):
    mech, _ = solid
    rng = np.random.default_rng(2)
    h = 1e-6
    for _ in range(4):  # any state: the measure is defined off the constraint manifold too
        s = retract(mech, rest_state(mech), rng.normal(size=mech.n_state) * 0.3)
        c = clearance(mech, s, gradient=True)
        fd = np.array([(clearance(mech, retract(mech, s, h * e)).soft - clearance(mech, retract(mech, s, -h * e)).soft)
                       / (2 * h) for e in np.eye(mech.n_state)])
        assert np.abs(fd - c.gradient).max() <= 1e-7 * max(1.0, np.abs(fd).max()), np.abs(fd - c.gradient).max()
        assert c.soft <= c.value <= c.soft + 0.01 * mech.reference_length * math.log(len(capsule_set(mech).pairs))


def test_efforts_match_the_closed_form_five_bar_jacobian(solid):
    mech, g = solid
    worst = 0.0
    for th, s in random_motor_poses(mech, 12, seed=3):
        ref = cf.static_torques(g, *th, [3.0, -20.0]) / 1000.0  # N·mm -> N·m
        got = np.array(list(pose_report(mech, s)["efforts"].values()))
        worst = max(worst, float(np.abs(got - ref).max() / np.abs(ref).max()))
    assert worst <= 1e-6, worst


def test_efforts_are_unbounded_at_a_forward_singularity_and_bounded_at_a_backward_one(solid):
    mech, g = solid
    F = np.array([3.0, -20.0])
    # forward: the rods become collinear as the cranks spread (θ_l = t, θ_r = −t), found by bisection
    lo, hi = 0.0, 90.0
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if cf.forward(g, mid, -mid) is not None else (lo, mid)
    ref = [np.abs(cf.static_torques(g, lo - e, -(lo - e), F)).max() for e in (1.0, 1e-2, 1e-4)]
    assert ref[0] < ref[1] < ref[2] and ref[2] > 30 * ref[0]  # ~ 1/√ε: without bound
    for e, r in zip((1.0, 1e-2), ref):
        s = solve_forward_path(mech, np.radians([lo - e, -(lo - e)])).x
        np.testing.assert_allclose(np.abs(motor_efforts(mech, s)).max() * 1000, r, rtol=1e-6)
    # backward: the left leg stretched out (crank and rod collinear, tip on its outer circle)
    u = np.array([0.6, 1.0]) / np.linalg.norm([0.6, 1.0])
    R = g.l1_l + g.l2_l
    torques = []
    for e in (1.0, 1e-2, 1e-4):
        P = g.M_l + (R - e) * u
        bk = cf.backward(g, *P)
        torques.append(np.abs(cf.static_torques(g, bk["motor_l"], bk["motor_r"], F)))
    assert np.all(np.isfinite(torques)) and max(t.max() for t in torques) < 10 * torques[0].max()
    assert torques[-1][0] < 0.05 * torques[0][0]  # the stretched leg's motor carries (almost) nothing
    P = g.M_l + (R - 1e-2) * u
    s = solve_backward_path(mech, P / 1000.0).x
    bk = cf.backward(g, *P)
    ref = cf.static_torques(g, bk["motor_l"], bk["motor_r"], F) / 1000.0
    np.testing.assert_allclose(motor_efforts(mech, s), ref, rtol=1e-6, atol=1e-9)


def test_effort_ratio_gradient_by_central_differences_through_fk(solid):
    mech, _ = solid
    h = 1e-6
    for th, s in random_motor_poses(mech, 3, seed=4):
        a = np.radians(th)
        e = efforts_at(mech, s, gradient=True)
        fd = np.array([(efforts_at(mech, solve_forward_path(mech, a + h * d).x).soft
                        - efforts_at(mech, solve_forward_path(mech, a - h * d).x).soft) / (2 * h) for d in np.eye(2)])
        np.testing.assert_allclose(e.gradient, fd, rtol=1e-5, atol=1e-7 * np.abs(fd).max())


def test_stewart_leg_forces_match_its_closed_form_statics():
    path = ROOT / "mechanisms" / "stewart.yaml"
    text = path.read_text().replace("leg_0: {type: prismatic, bodies: [lower_0, upper_0], at: [69.50949475, "
                                    "-34.154155691, 75], axis: [-0.337828748, -0.103186323, 0.935534243], motor: "
                                    "{range: [-45, 45]}}", "leg_0: {type: prismatic, bodies: [lower_0, upper_0], at: "
                                    "[69.50949475, -34.154155691, 75], axis: [-0.337828748, -0.103186323, "
                                    "0.935534243], motor: {range: [-45, 45], effort: 40}}")
    mech = parse_mechanism(text + "load: {force: [5, -3, -60]}\n", "stewart.yaml")
    assert mech.motors[0].effort == 40 and mech.load.kind == "force"
    J = pcf.joints_of(path)
    p0 = np.array([0, 0, 150.0])
    for b in ([5, -5, 160, 3, -4, 6], [-10, 8, 140, -6, 2, -9]):
        s = solve_backward_path(mech, np.concatenate([np.array(b[:3]) / 1000, np.radians(b[3:])])).x
        rpy = np.array(b[3:], float)
        K = pcf.stewart_jacobian(J, p0, np.array(b[:3], float), rpy)  # ∂s/∂(p, rpy)
        roll, pitch, yaw = np.radians(rpy)
        E = np.column_stack([pcf.rot_zyx(0, 0, yaw) @ pcf.rot_zyx(0, pitch, 0) @ [1, 0, 0],
                             pcf.rot_zyx(0, 0, yaw) @ [0, 1, 0], [0, 0, 1]])
        Kw = K @ np.linalg.inv(np.block([[np.eye(3), np.zeros((3, 3))], [np.zeros((3, 3)), E]]))  # ∂s/∂(p, ω)
        ref = -np.linalg.solve(Kw.T, np.concatenate([[5, -3, -60.0], np.zeros(3)]))  # τ·δs + F·δp = 0, N
        got = motor_efforts(mech, s)
        np.testing.assert_allclose(got, ref, rtol=1e-6, atol=1e-9 * np.abs(ref).max())
        assert end_effector_values(mech, s)[2] == pytest.approx(b[2] / 1000)


def test_a_torque_on_the_neck_matches_virtual_work_by_finite_differences():
    text = (ROOT / "mechanisms" / "neck_2dof.yaml").read_text() + "load: {torque: [0.4, -0.2, 0.1]}\n"
    mech = parse_mechanism(text, "neck.yaml")
    head = mech.bodies.index("head")
    T = np.array([0.4, -0.2, 0.1])
    h = 1e-6
    for a in (np.radians([10.0, -5.0]), np.radians([-20.0, 15.0])):
        s = solve_forward_path(mech, a).x
        w = []
        for d in np.eye(2):
            Rp = solve_forward_path(mech, a + h * d).x.rotations()[head]
            Rm = solve_forward_path(mech, a - h * d).x.rotations()[head]
            W = (Rp @ Rm.T - Rm @ Rp.T) / 2  # ≈ [ω 2h]×
            w.append(np.array([W[2, 1], W[0, 2], W[1, 0]]) / (2 * h))
        ref = -np.array(w) @ T
        np.testing.assert_allclose(motor_efforts(mech, s), ref, rtol=1e-6)
