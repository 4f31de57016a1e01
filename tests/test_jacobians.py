"""Analytic derivatives of linkopt against central finite differences.

* ``constraints.evaluate`` -> J = dC/dδ (homogenized tangent, state.py T1/T2) on
  random, *unassembled* states for every joint type, motors (FK) and every kind
  of end-effector variable (BK), with the ground as body A or B;
* ``constraints.target_jacobian`` -> dC/d(targets);
* ``constraints.measure`` reads back joint angles built explicitly from the
  spec's definitions (revolute, universal, spherical incl. non-default and
  left-handed axes, prismatic/cylindrical displacement);
* ``kinematics.ds_da`` / ``ds_db`` against finite differences of the solvers,
  and the linearized constraint ``J ds + G = 0``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import linkopt
from linkopt.analysis import singularity_measure
from linkopt.kinematics import (
    State,
    difference,
    ds_da,
    ds_db,
    evaluate,
    layout,
    measure,
    retract,
    solve_backward,
    solve_backward_path,
    solve_forward,
    solve_forward_path,
    target_jacobian,
)
from linkopt.model.spatial import axis_angle_matrix, matrix_to_quat, quat_exp

ROOT = Path(__file__).resolve().parents[1]
MECH_DIR = ROOT / "mechanisms"

FD_SETTINGS = settings(
    deadline=None,
    max_examples=30,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
SOLVE_SETTINGS = settings(
    deadline=None,
    max_examples=12,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)

H = 1e-6  # finite-difference step (homogenized tangent units / SI target units)
RTOL = 1e-6


def _wrap(x):
    """Wrap to (−π, π]-ish: used on *differences* of rows, so a 2π jump of a
    wrapped angle row between C(+h) and C(−h) does not show up as a derivative.
    Non-angle rows change by ~h, far from ±π, so this is the identity on them."""
    return (np.asarray(x) + np.pi) % (2.0 * np.pi) - np.pi


# --------------------------------------------------------------------------- test mechanisms
def build_yaml(bodies, joints, ee, *, units="{length: mm, angle: deg}", motors_needed=None, extra=""):
    """Assemble mechanism YAML. ``joints`` / ``ee``: name -> flow-mapping text.

    Motor and end-effector counts are balanced with dummy entries (the file
    format requires as many end-effector variables as motors): extra grounded
    revolute motors on the first moving body, or extra point variables.
    """
    joints = dict(joints)
    ee = dict(ee)
    n_motor = sum("motor" in v for v in joints.values())
    moving = [b for b in bodies if b != "ground"]
    k = 0
    while n_motor < len(ee):
        joints[f"pad_motor_{k}"] = (
            f"{{type: revolute, bodies: [ground, {moving[0]}], at: [{3 + k}, {-7 + 2 * k}, {5 - k}], "
            f"axis: [{1 + k}, 2, -1], motor: {{}}}}"
        )
        n_motor += 1
        k += 1
    while len(ee) < n_motor:
        b = moving[k % len(moving)]
        ee[f"pad_point_{k}"] = (
            f"{{point: {{body: {b}, at: [{11 + k}, {-13 + k}, {17 - 2 * k}]}}, coordinate: {'xyz'[k % 3]}, "
            f"range: [-1000, 1000]}}"
        )
        k += 1
    lines = ["linkopt: 1", "name: test", f"units: {units}", f"bodies: [{', '.join(bodies)}]", "ground: ground",
             "joints:"]
    lines += [f"  {k}: {v}" for k, v in joints.items()]
    lines += ["end_effector:"]
    lines += [f"  {k}: {v}" for k, v in ee.items()]
    if extra:
        lines.append(extra)
    return "\n".join(lines) + "\n"


# Orthonormal (1,2,2)/3, (2,1,−2)/3, (2,−2,1)/3: a0 × a1 = −a2, a LEFT-handed set.
LEFT_AXES = "[[1, 2, 2], [2, 1, -2], [2, -2, 1]]"
RIGHT_AXES = "[[1, 2, 2], [2, 1, -2], [-2, 2, -1]]"
RIGHT_AXES_2 = "[[0, 0.6, 0.8], [1, 0, 0], [0, 0.8, -0.6]]"  # a0 × a1 = a2

ZOO_BODIES = ["ground", "b0", "b1", "b2", "b3", "b4", "b5", "b6", "b7"]
ZOO_JOINTS = {
    # chain ground-b0-...-b7 through every joint type, then joints back to ground
    "j_rev": "{type: revolute, bodies: [ground, b0], at: [10, 20, 30], axis: [1, 2, 3], motor: {}}",
    "j_pri": "{type: prismatic, bodies: [b0, b1], at: [-20, 15, 40], axis: [0.3, -1, 0.5], motor: {}}",
    "j_cyl": "{type: cylindrical, bodies: [b1, b2], at: [35, -10, 25], axis: [-0.2, 0.4, 1]}",
    "j_uni": "{type: universal, bodies: [b2, b3], at: [50, 5, -15], axes: [[1, 1, 0], [-1, 1, 1]]}",
    "j_sph": "{type: spherical, bodies: [b3, b4], at: [-45, 30, 10]}",
    "j_sphR": f"{{type: spherical, bodies: [b4, b5], at: [25, 60, -30], axes: {RIGHT_AXES}}}",
    "j_sphL": f"{{type: spherical, bodies: [b5, b6], at: [-10, -55, 20], axes: {LEFT_AXES}}}",
    "j_fix": "{type: fixed, bodies: [b6, b7], at: [60, -30, 45]}",
    # ground as body B
    "j_revG": "{type: revolute, bodies: [b7, ground], at: [-60, 40, -20], axis: [0, 1, 0], motor: {}}",
    "j_priG": "{type: prismatic, bodies: [b7, ground], at: [15, -70, 35], axis: [2, 0, -1], motor: {}}",
    "j_cylG": "{type: cylindrical, bodies: [b6, ground], at: [40, 40, 40], axis: [0, 0, 1]}",
    "j_fixG": "{type: fixed, bodies: [b5, ground], at: [-30, -30, 60]}",
    # ground as body A
    "j_uniG": "{type: universal, bodies: [ground, b5], at: [5, 80, -40], axes: [[0, 0, 1], [1, 0, 0]]}",
    "j_sphG": f"{{type: spherical, bodies: [ground, b7], at: [-25, 10, 70], axes: {RIGHT_AXES_2}}}",
    "j_sphGB": f"{{type: spherical, bodies: [b2, ground], at: [30, -20, -60], axes: {LEFT_AXES}}}",
}


def _pt(body, coord, at=None, joint=None):
    where = f"at: {at}" if at is not None else f"joint: {joint}"
    return f"{{point: {{body: {body}, {where}}}, coordinate: {coord}, range: [-500, 500]}}"


def _ang(joint, angle=None, rng="[-10, 10]"):
    a = "" if angle is None else f", angle: {angle}"
    return f"{{joint: {joint}{a}, range: {rng}}}"


# end-effector cases on the zoo: every kind of variable, ground as A or B
EE_CASES = {
    "points": {
        "p_at_x": _pt("b3", "x", at="[12, -34, 56]"),
        "p_at_z": _pt("b7", "z", at="[-70, 20, 5]"),
        "p_joint_y": _pt("b2", "y", joint="j_uni"),
        "p_joint_groundB": _pt("b7", "x", joint="j_revG"),
        "p_joint_groundA": _pt("b0", "z", joint="j_rev"),
    },
    "revolute_prismatic": {
        "rev_groundA": _ang("j_rev"),
        "rev_groundB": _ang("j_revG"),
        "pri": _ang("j_pri"),
        "pri_groundB": _ang("j_priG"),
    },
    "universal_cylindrical": {
        "uni0": _ang("j_uni", 0),
        "uni1": _ang("j_uni", 1),
        "cyl0_disp": _ang("j_cyl", 0),
        "cyl1_rot": _ang("j_cyl", 1),
    },
    "spherical_default_and_right": {
        "sph0": _ang("j_sph", 0),
        "sph1": _ang("j_sph", 1),
        "sph2": _ang("j_sph", 2),
        "sphR0": _ang("j_sphR", 0),
        "sphR1": _ang("j_sphR", 1),
        "sphR2": _ang("j_sphR", 2),
    },
    "spherical_left": {
        "sphL0": _ang("j_sphL", 0),
        "sphL1": _ang("j_sphL", 1),
        "sphL2": _ang("j_sphL", 2),
    },
    "ground_joints": {
        "uniG0": _ang("j_uniG", 0),
        "uniG1": _ang("j_uniG", 1),
        "cylG0": _ang("j_cylG", 0),
        "cylG1": _ang("j_cylG", 1),
        "sphG0": _ang("j_sphG", 0),
        "sphG1": _ang("j_sphG", 1),
        "sphG2": _ang("j_sphG", 2),
        "sphGB0": _ang("j_sphGB", 0),
        "sphGB2": _ang("j_sphGB", 2),
    },
}


def zoo(case: str = "points"):
    return linkopt.parse_mechanism(build_yaml(ZOO_BODIES, ZOO_JOINTS, EE_CASES[case]), check_rank=False)


# prismatic motor on a grounded slider plus a revolute motor, in metres/radians,
# with an explicit reference length (L != rest diameter)
SLIDER_TEXT = """
linkopt: 1
name: slider
units: {length: m, angle: rad}
bodies: [ground, carriage, arm]
ground: ground
joints:
  slide: {type: prismatic, bodies: [ground, carriage], at: [0.1, 0.2, 0.0], axis: [1, 1, 0], motor: {range: [-0.1, 0.1]}}
  pivot: {type: revolute, bodies: [carriage, arm], at: [0.3, 0.1, 0.05], axis: [0, 1, 1], motor: {}}
end_effector:
  tip_x: {point: {body: arm, at: [0.5, 0.0, 0.1]}, coordinate: x, range: [0, 1]}
  tip_z: {point: {body: arm, at: [0.5, 0.0, 0.1]}, coordinate: z, range: [-1, 1]}
singularity: {reference_length: 0.37}
"""


def load(name):
    return linkopt.load_mechanism(MECH_DIR / f"{name}.yaml")


MECHS = {
    "five_bar": lambda: load("five_bar"),
    "neck_2dof": lambda: load("neck_2dof"),
    "slider": lambda: linkopt.parse_mechanism(SLIDER_TEXT),
    **{f"zoo_{c}": (lambda c=c: zoo(c)) for c in EE_CASES},
}
_MECH_CACHE: dict = {}


def get_mech(name):
    if name not in _MECH_CACHE:
        _MECH_CACHE[name] = MECHS[name]()
    return _MECH_CACHE[name]


# --------------------------------------------------------------------------- strategies / helpers
def draw_state(data, mech) -> State:
    """A random, unassembled state: positions ~ the mechanism size, random unit quaternions."""
    n = mech.n_bodies
    L = mech.reference_length
    pos = np.array(data.draw(st.lists(st.floats(-1.5, 1.5), min_size=3 * n, max_size=3 * n))).reshape(n, 3) * L
    # rotation vectors with components in [−3, 3] reach every rotation; no rejection needed
    rv = np.array(data.draw(st.lists(st.floats(-3.0, 3.0), min_size=3 * n, max_size=3 * n))).reshape(n, 3)
    return State(pos, quat_exp(rv))


def draw_targets(data, lay):
    k = len(lay.target_rows)
    return np.array(data.draw(st.lists(st.floats(-2.0, 2.0), min_size=k, max_size=k)))


def fd_state_jacobian(mech, lay, s, targets, h=H):
    J = np.empty((lay.m, lay.n))
    for k in range(lay.n):
        e = np.zeros(lay.n)
        e[k] = h
        Cp, _ = evaluate(lay, retract(mech, s, e), targets, jac=False)
        Cm, _ = evaluate(lay, retract(mech, s, -e), targets, jac=False)
        J[:, k] = _wrap(Cp - Cm) / (2 * h)
    return J


def assert_jacobian_close(J, J_fd, what, rtol=RTOL):
    scale = max(1.0, float(np.max(np.abs(J))))
    err = np.abs(J - J_fd)
    bad = np.argwhere(err > rtol * (np.abs(J_fd) + scale))
    assert bad.size == 0, (
        f"{what}: analytic Jacobian differs from central FD at (row, col) {bad[:8].tolist()}; "
        f"max |err| = {err.max():.3e} (scale {scale:.3g})\n"
        f"analytic = {J[tuple(bad[0])]!r}, fd = {J_fd[tuple(bad[0])]!r}"
    )


# --------------------------------------------------------------------------- 1-2: dC/dδ
STATE_JAC_CASES = [
    ("zoo_points", "fk"),  # FK of the zoo: every joint type + revolute/prismatic motors (ground as A and B)
    *[(f"zoo_{c}", "bk") for c in EE_CASES],
    ("five_bar", "fk"),
    ("five_bar", "bk"),
    ("neck_2dof", "fk"),
    ("neck_2dof", "bk"),
    ("slider", "fk"),
    ("slider", "bk"),
]


@pytest.mark.parametrize("name,kind", STATE_JAC_CASES, ids=[f"{n}-{k}" for n, k in STATE_JAC_CASES])
@FD_SETTINGS
@given(data=st.data())
def test_state_jacobian_matches_fd(name, kind, data):
    mech = get_mech(name)
    lay = layout(mech, kind)
    s = draw_state(data, mech)
    tg = draw_targets(data, lay)
    C, J = evaluate(lay, s, tg)
    assert C.shape == (lay.m,) and J.shape == (lay.m, 6 * mech.n_bodies)
    assert np.all(np.isfinite(J))
    # near-degenerate atan2 arguments (gimbal lock, x² + y² → 0) make the FD
    # itself inaccurate; such rare random draws are skipped
    assume(np.max(np.abs(J)) < 50.0)
    J_fd = fd_state_jacobian(mech, lay, s, tg)
    assert_jacobian_close(J, J_fd, f"{name} {kind}")


def test_zoo_row_counts():
    """Row bookkeeping of the FK zoo: joint rows per type + one row per motor."""
    mech = zoo("points")
    rows = {"revolute": 5, "prismatic": 5, "cylindrical": 4, "universal": 4, "spherical": 3, "fixed": 6}
    expect = sum(rows[j.type] for j in mech.joints) + mech.n_motors
    assert layout(mech, "fk").m == expect
    assert layout(mech, "bk").m == expect  # as many end-effector rows as motor rows
    assert {j.type for j in mech.joints} == set(rows)


def test_zoo_left_handed_axes_kept():
    """The loader keeps a left-handed spherical axes set left-handed (as written)."""
    mech = zoo("spherical_left")
    j = mech.joints[mech.joint_index("j_sphL")]
    ax = j.axes
    np.testing.assert_allclose(ax @ ax.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(ax) < 0
    np.testing.assert_allclose(ax[0], np.array([1, 2, 2]) / 3, atol=1e-12)


def test_rest_state_is_assembled_with_zero_targets():
    """At rest every constraint row is zero for targets read off the rest pose (= 0)."""
    for name in ("five_bar", "neck_2dof", "slider", "zoo_points", "zoo_ground_joints", "zoo_spherical_left"):
        mech = get_mech(name)
        for kind in ("fk", "bk"):
            lay = layout(mech, kind)
            s0 = linkopt.rest_state(mech)
            tg = measure(lay, s0)
            C, _ = evaluate(lay, s0, tg)
            np.testing.assert_allclose(C, 0.0, atol=1e-12, err_msg=f"{name} {kind}")
            if kind == "fk":
                np.testing.assert_allclose(tg, 0.0, atol=1e-12)  # motors are 0 at rest


# --------------------------------------------------------------------------- 3: dC/d(targets)
@pytest.mark.parametrize("name,kind", STATE_JAC_CASES, ids=[f"{n}-{k}" for n, k in STATE_JAC_CASES])
@FD_SETTINGS
@given(data=st.data())
def test_target_jacobian_matches_fd(name, kind, data):
    mech = get_mech(name)
    lay = layout(mech, kind)
    s = draw_state(data, mech)
    tg = draw_targets(data, lay)
    G = target_jacobian(lay)
    assert G.shape == (lay.m, len(lay.target_rows))
    G_fd = np.empty_like(G)
    for k in range(G.shape[1]):
        e = np.zeros(G.shape[1])
        e[k] = H
        Cp, _ = evaluate(lay, s, tg + e, jac=False)
        Cm, _ = evaluate(lay, s, tg - e, jac=False)
        G_fd[:, k] = _wrap(Cp - Cm) / (2 * H)
    assert_jacobian_close(G, G_fd, f"{name} {kind} targets")
    # one −1 (angle) or −1/L (length) entry per target, nothing else
    assert np.count_nonzero(G) == G.shape[1]


# --------------------------------------------------------------------------- 4: angle reading
def _two_body_mech(jtype, keys, A, B, vars_):
    """Bodies ground, p, q; the joint under test J between A and B; EE = its variables."""
    joints = {"J": f"{{type: {jtype}, bodies: [{A}, {B}], at: [30, -20, 40]{keys}}}"}
    # connect every body to the ground so that the file is valid
    loose = A if "ground" not in (A, B) else ({"p", "q"} - {A, B}).pop()
    joints["anchor"] = f"{{type: spherical, bodies: [ground, {loose}], at: [0, 0, 0]}}"
    ee = {f"v{k}": _ang("J", a) for k, a in enumerate(vars_)}
    return linkopt.parse_mechanism(build_yaml(["ground", "p", "q"], joints, ee), check_rank=False)


def _pose_pair(mech, A, B, R_A, x_A, R_rel, disp_axis=None, disp=0.0):
    """A state where body B sits relative to A as R_B = R_A R_rel, with the
    joint anchor of B displaced by ``disp`` along R_A·axis (prismatic/cylindrical)."""
    r = mech.joints[0].at
    R_B = R_A @ R_rel
    p_A = x_A + R_A @ r
    p_B = p_A + (0.0 if disp_axis is None else disp * (R_A @ disp_axis))
    x_B = p_B - R_B @ r
    n = mech.n_bodies
    pos = np.zeros((n, 3))
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    idx = {"p": 0, "q": 1}
    for body, R, x in ((A, R_A, x_A), (B, R_B, x_B)):
        if body == "ground":
            np.testing.assert_allclose(R, np.eye(3), atol=1e-12)
            np.testing.assert_allclose(x, 0.0, atol=1e-12)
            continue
        pos[idx[body]] = x
        quat[idx[body]] = matrix_to_quat(R)
    return State(pos, quat)


def _random_rotation(rng):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    return linkopt.model.spatial.quat_to_matrix(q)


BODY_PAIRS = [("p", "q"), ("ground", "q"), ("p", "ground")]


def _frames_for(pair, R_rel, rng):
    """R_A, x_A for a pair; when B is the ground, R_A = R_relᵀ and x_A so that x_B = 0."""
    A, B = pair
    if A == "ground":
        return np.eye(3), np.zeros(3)
    if B == "ground":
        return R_rel.T, None  # x_A fixed later
    return _random_rotation(rng), rng.normal(size=3) * 0.05


def _state_for(mech, pair, R_rel, rng, disp_axis=None, disp=0.0):
    A, B = pair
    R_A, x_A = _frames_for(pair, R_rel, rng)
    if B == "ground":
        # B = ground at the identity: p_B = r, so p_A = r − disp R_A axis, x_A = p_A − R_A r
        r = mech.joints[0].at
        p_A = r - (0.0 if disp_axis is None else disp * (R_A @ disp_axis))
        x_A = p_A - R_A @ r
    return _pose_pair(mech, A, B, R_A, x_A, R_rel, disp_axis, disp)


def assert_angles(got, want, what):
    got, want = np.asarray(got), np.asarray(want)
    err = np.abs(_wrap(got - want))
    assert np.all(err < 1e-9), f"{what}: measured {got.tolist()}, built with {want.tolist()}"


@pytest.mark.parametrize("pair", BODY_PAIRS, ids=lambda p: "-".join(p))
@settings(deadline=None, max_examples=30)
@given(theta=st.floats(-3.0, 3.0), seed=st.integers(0, 2**31 - 1))
def test_measure_revolute_angle(pair, theta, seed):
    rng = np.random.default_rng(seed)
    mech = _two_body_mech("revolute", ", axis: [1, -2, 0.5]", *pair, [0])
    a = mech.joints[0].axis
    s = _state_for(mech, pair, axis_angle_matrix(a, theta), rng)
    assert_angles(measure(layout(mech, "bk"), s), [theta], f"revolute {pair}")


@pytest.mark.parametrize("pair", BODY_PAIRS, ids=lambda p: "-".join(p))
@settings(deadline=None, max_examples=30)
@given(t0=st.floats(-1.2, 1.2), t1=st.floats(-1.2, 1.2), seed=st.integers(0, 2**31 - 1))
def test_measure_universal_angles(pair, t0, t1, seed):
    rng = np.random.default_rng(seed)
    mech = _two_body_mech("universal", ", axes: [[1, 1, 0], [-1, 1, 1]]", *pair, [0, 1])
    a0, a1 = mech.joints[0].axes
    R = axis_angle_matrix(a0, t0) @ axis_angle_matrix(a1, t1)
    s = _state_for(mech, pair, R, rng)
    assert_angles(measure(layout(mech, "bk"), s), [t0, t1], f"universal {pair}")


SPH_AXES = {"default": "", "right": f", axes: {RIGHT_AXES}", "left": f", axes: {LEFT_AXES}"}


@pytest.mark.parametrize("axes", list(SPH_AXES))
@pytest.mark.parametrize("pair", BODY_PAIRS, ids=lambda p: "-".join(p))
@settings(deadline=None, max_examples=30)
@given(t0=st.floats(-3.0, 3.0), t1=st.floats(-1.2, 1.2), t2=st.floats(-3.0, 3.0), seed=st.integers(0, 2**31 - 1))
def test_measure_spherical_angles(axes, pair, t0, t1, t2, seed):
    rng = np.random.default_rng(seed)
    mech = _two_body_mech("spherical", SPH_AXES[axes], *pair, [0, 1, 2])
    a0, a1, a2 = mech.joints[0].axes
    if axes == "left":
        assert np.linalg.det(mech.joints[0].axes) < 0
    R = axis_angle_matrix(a0, t0) @ axis_angle_matrix(a1, t1) @ axis_angle_matrix(a2, t2)
    s = _state_for(mech, pair, R, rng)
    assert_angles(measure(layout(mech, "bk"), s), [t0, t1, t2], f"spherical ({axes} axes) {pair}")


@pytest.mark.parametrize("pair", BODY_PAIRS, ids=lambda p: "-".join(p))
@settings(deadline=None, max_examples=30)
@given(d=st.floats(-80.0, 80.0), phi=st.floats(-3.0, 3.0), seed=st.integers(0, 2**31 - 1))
def test_measure_cylindrical_and_prismatic(pair, d, phi, seed):
    rng = np.random.default_rng(seed)
    d_m = d * 1e-3  # file is in mm; measure returns SI
    # cylindrical: angle 0 = displacement, angle 1 = rotation
    mech = _two_body_mech("cylindrical", ", axis: [0.3, -1, 0.5]", *pair, [0, 1])
    a = mech.joints[0].axis
    s = _state_for(mech, pair, axis_angle_matrix(a, phi), rng, disp_axis=a, disp=d_m)
    got = measure(layout(mech, "bk"), s)
    assert abs(got[0] - d_m) < 1e-12, f"cylindrical displacement {pair}: got {got[0]}, want {d_m}"
    assert_angles(got[1:], [phi], f"cylindrical rotation {pair}")
    # prismatic: the displacement (no rotation allowed)
    mech = _two_body_mech("prismatic", ", axis: [0.3, -1, 0.5]", *pair, [0])
    s = _state_for(mech, pair, np.eye(3), rng, disp_axis=a, disp=d_m)
    got = measure(layout(mech, "bk"), s)
    assert abs(got[0] - d_m) < 1e-12, f"prismatic displacement {pair}: got {got[0]}, want {d_m}"
    # the built relative pose satisfies the prismatic joint's own 5 rows (the first rows)
    C, _ = evaluate(layout(mech, "bk"), s, got)
    np.testing.assert_allclose(C[:5], 0.0, atol=1e-12)


def test_motor_values_read_fk_angles():
    """motor_values on the five-bar: crank rotations built explicitly are read back."""
    mech = get_mech("five_bar")
    s = linkopt.rest_state(mech)
    th = np.array([0.4, -0.7])
    q = s.quaternions.copy()
    pos = s.positions.copy()
    for i, name in enumerate(("crank_l", "crank_r")):
        b = mech.bodies.index(name)
        j = mech.joints[mech.motors[i].joint]
        R = axis_angle_matrix(j.axis, th[i])
        q[b] = matrix_to_quat(R)
        pos[b] = j.at - R @ j.at  # rotate about the motor pivot
    got = linkopt.kinematics.motor_values(mech, State(pos, q))
    np.testing.assert_allclose(got, th, atol=1e-12)


# --------------------------------------------------------------------------- 5: sensitivities
def _fd_sensitivity(mech, solve, s, v, h):
    cols = []
    for i in range(len(v)):
        e = np.zeros(len(v))
        e[i] = h[i]
        rp = solve(mech, v + e, start=s, tol=1e-14)
        rm = solve(mech, v - e, start=s, tol=1e-14)
        assert rp.success and rm.success, (rp.message, rm.message)
        cols.append(difference(mech, rp.x, rm.x) / (2 * h[i]))
    return np.array(cols).T


def _check_sensitivity(mech, kind, s, v):
    lay = layout(mech, kind)
    S = ds_da(mech, s) if kind == "fk" else ds_db(mech, s)
    assert S.shape == (mech.n_state, len(v))
    _, J = evaluate(lay, s, v)
    G = target_jacobian(lay)
    # the linearized constraints hold along the sensitivity: J ds + G dv = 0
    lin = J @ S + G
    assert np.max(np.abs(lin)) < 1e-9 * max(1.0, np.max(np.abs(G))), f"|J ds + G| = {np.max(np.abs(lin)):.3e}"
    solve = solve_forward if kind == "fk" else solve_backward
    # step 1e-6 in homogenized units: 1e-6 rad for angles, 1e-6 L for lengths
    # (the truncation error grows fast near singularities, so keep h small;
    # the solves converge to ~1e-16, far below the step)
    h = 1e-6 / np.abs(lay.target_scale)
    S_fd = _fd_sensitivity(mech, solve, s, v, h)
    scale = max(1.0, float(np.max(np.abs(S))))
    err = float(np.max(np.abs(S - S_fd)))
    assert err < 1e-5 * scale, f"{kind}: max |ds_analytic − ds_fd| = {err:.3e} (scale {scale:.3g})"


def _assembled(mech, kind, v):
    path = solve_forward_path if kind == "fk" else solve_backward_path
    res = path(mech, v)
    assume(res.success)
    s = res.x
    lay = layout(mech, kind)
    C, _ = evaluate(lay, s, v)
    assert np.max(np.abs(C)) < 1e-10
    sm = singularity_measure(mech, s)
    assume(min(sm.sigma_min_fk, sm.sigma_min_bk) > 0.02)  # stay off singularities
    return s


@pytest.mark.parametrize("name", ["five_bar", "neck_2dof"])
@SOLVE_SETTINGS
@given(u=st.lists(st.floats(-1.0, 1.0), min_size=2, max_size=2))
def test_ds_da_matches_fd(name, u):
    mech = get_mech(name)
    amp = {"five_bar": np.radians(40.0), "neck_2dof": np.radians(35.0)}[name]
    a = np.array(u) * amp
    s = _assembled(mech, "fk", a)
    _check_sensitivity(mech, "fk", s, a)


@pytest.mark.parametrize("name", ["five_bar", "neck_2dof"])
@SOLVE_SETTINGS
@given(u=st.lists(st.floats(0.0, 1.0), min_size=2, max_size=2))
def test_ds_db_matches_fd(name, u):
    mech = get_mech(name)
    lo, hi = mech.target_lower, mech.target_upper
    b = lo + np.array(u) * (hi - lo)
    s = _assembled(mech, "bk", b)
    _check_sensitivity(mech, "bk", s, b)


def test_ds_da_ds_db_consistent_five_bar():
    """At one assembled state, ds/db · db/da = ds/da with db/da read off ds/da:
    both describe the same 2-dof solution manifold."""
    mech = get_mech("five_bar")
    res = solve_forward_path(mech, np.radians([15.0, -10.0]))
    assert res.success
    s = res.x
    Sa, Sb = ds_da(mech, s), ds_db(mech, s)
    _, Jb = evaluate(layout(mech, "bk"), s, None)
    # db/da: the change of the end-effector rows along Sa, db = −G_b⁺ J_b Sa restricted to target rows
    rows = layout(mech, "bk").target_rows
    scale = -layout(mech, "bk").target_scale
    db_da = (Jb @ Sa)[rows] / scale
    np.testing.assert_allclose(Sb @ db_da, Sa, atol=1e-8 * max(1.0, np.abs(Sa).max()))


@pytest.mark.parametrize("shape,scale", [((27, 24), 1.0), ((63, 54), 1.0), ((63, 54), 1e-3), ((30, 30), 1e-9)])
def test_min_singular_triplet_matches_the_svd(shape, scale):
    """σ_min and its vectors from JᵀJ's smallest eigenpair (or the SVD where σ_min is tiny)."""
    from linkopt.solvers import min_singular_triplet

    rng = np.random.default_rng(7)
    U, _ = np.linalg.qr(rng.standard_normal((shape[0], shape[1])))
    V, _ = np.linalg.qr(rng.standard_normal((shape[1], shape[1])))
    S = np.linspace(3.0, 0.5, shape[1])
    S[-1] = scale * 0.5
    J = (U * S) @ V.T
    sig, u, v = min_singular_triplet(J)
    assert sig == pytest.approx(S[-1], rel=1e-7)
    np.testing.assert_allclose(J @ v, sig * u, atol=1e-12 * S[0])
    assert abs(abs(v @ V[:, -1]) - 1.0) < 1e-8 and abs(np.linalg.norm(u) - 1.0) < 1e-8
    assert min_singular_triplet(J[:10]) == (0.0, None, None)
