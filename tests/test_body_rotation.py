"""Body orientation end-effector variables (issue 13, item 1): ``{body: B, rotation: roll|pitch|yaw}``.

* the BK rows' analytic Jacobian against central finite differences on random, unassembled states
  (as tests/test_jacobians.py does for the other variables);
* the values read back against an explicit Z-Y-X decomposition of R_B (R = Rz(yaw) Ry(pitch) Rx(roll));
* a BK solve to given roll/pitch/yaw lands on exactly that rotation;
* the loader's pointed errors and the writer's round trip.
"""

from __future__ import annotations

import numpy as np
import pytest

import linkopt
from linkopt.errors import MechanismError
from linkopt.io import dump_mechanism, parse_mechanism
from linkopt.kinematics import State, evaluate, layout, measure, motor_values
from linkopt.model.spatial import axis_angle_matrix, matrix_to_quat, quat_exp, quat_to_matrix
from test_jacobians import fd_state_jacobian

# a serial arm (check_rank=False: only the rows matter here): three motors, a ball, and the three
# rotations of the last body, plus a yaw of the first
ARM = """
linkopt: 1
name: arm
units: {length: mm, angle: deg}
bodies: [ground, b0, b1, b2]
ground: ground
joints:
  m0: {type: revolute, bodies: [ground, b0], at: [10, 20, 30], axis: [1, 2, 3], motor: {}}
  m1: {type: revolute, bodies: [b0, b1], at: [-20, 15, 40], axis: [0.3, -1, 0.5], motor: {}}
  m2: {type: prismatic, bodies: [b1, b2], at: [35, -10, 25], axis: [-0.2, 0.4, 1], motor: {}}
  m3: {type: revolute, bodies: [b2, ground], at: [5, 5, 5], axis: [0, 0, 1], motor: {}}
end_effector:
  roll: {body: b2, rotation: roll, range: [-20, 20]}
  pitch: {body: b2, rotation: pitch, range: [-30, 30]}
  yaw: {body: b2, rotation: yaw, range: [-40, 40]}
  yaw0: {body: b0, rotation: yaw, range: [-10, 10]}
"""

def _arm():
    return parse_mechanism(ARM, "arm.yaml", check_rank=False)


def _random_state(rng, mech):
    n = mech.n_bodies
    return State(rng.uniform(-1.5, 1.5, (n, 3)) * mech.reference_length, quat_exp(rng.uniform(-3, 3, (n, 3))))


def test_rotation_rows_jacobian_matches_finite_differences():
    mech = _arm()
    lay = layout(mech, "bk")
    rng = np.random.default_rng(13)
    checked = 0
    for _ in range(40):
        s = _random_state(rng, mech)
        tg = rng.uniform(-2, 2, len(lay.target_rows))
        _, J = evaluate(lay, s, tg)
        if np.max(np.abs(J)) > 50:  # near gimbal lock the FD itself is inaccurate
            continue
        J_fd = fd_state_jacobian(mech, lay, s, tg)
        np.testing.assert_allclose(J, J_fd, rtol=1e-6, atol=1e-6 * max(1.0, np.max(np.abs(J))))
        checked += 1
    assert checked >= 30


def _zyx(R):
    """Explicit Z-Y-X decomposition: (roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll), |pitch| < π/2."""
    pitch = np.arcsin(-R[2, 0])
    return np.arctan2(R[2, 1], R[2, 2]), pitch, np.arctan2(R[1, 0], R[0, 0])


def test_values_are_the_zyx_angles_of_the_body_rotation():
    mech = _arm()
    lay = layout(mech, "bk")
    rng = np.random.default_rng(7)
    for _ in range(200):
        s = _random_state(rng, mech)
        R2, R0 = quat_to_matrix(s.quaternions[2]), quat_to_matrix(s.quaternions[0])
        b = measure(lay, s)
        np.testing.assert_allclose(b[:3], _zyx(R2), atol=1e-12)
        np.testing.assert_allclose(b[3], _zyx(R0)[2], atol=1e-12)


def test_values_rebuild_the_rotation():
    rng = np.random.default_rng(3)
    ex, ey, ez = np.eye(3)
    mech = _arm()
    lay = layout(mech, "bk")
    for _ in range(50):
        roll, pitch, yaw = rng.uniform(-np.pi, np.pi), rng.uniform(-1.5, 1.5), rng.uniform(-np.pi, np.pi)
        R = axis_angle_matrix(ez, yaw) @ axis_angle_matrix(ey, pitch) @ axis_angle_matrix(ex, roll)
        q = np.tile(matrix_to_quat(R), (mech.n_bodies, 1))
        b = measure(lay, State(np.zeros((mech.n_bodies, 3)), q))
        np.testing.assert_allclose(b[:3], [roll, pitch, yaw], atol=1e-10)


# a Z-Y-X gimbal: its motors are exactly yaw, pitch and roll of the head
GIMBAL = """
linkopt: 1
name: gimbal
units: {length: mm, angle: deg}
bodies: [ground, l0, l1, head]
ground: ground
joints:
  yaw_m: {type: revolute, bodies: [ground, l0], at: [0, 0, 0], axis: [0, 0, 1], motor: {range: [-90, 90]}}
  pitch_m: {type: revolute, bodies: [l0, l1], at: [0, 0, 0], axis: [0, 1, 0], motor: {range: [-90, 90]}}
  roll_m: {type: revolute, bodies: [l1, head], at: [50, 0, 0], axis: [1, 0, 0], motor: {range: [-90, 90]}}
end_effector:
  roll: {body: head, rotation: roll, range: [-20, 20]}
  pitch: {body: head, rotation: pitch, range: [-20, 20]}
  yaw: {body: head, rotation: yaw, range: [-30, 30]}
"""


def test_backward_solve_reaches_the_rotation_and_the_gimbal_reads_it():
    mech = parse_mechanism(GIMBAL, "gimbal.yaml")
    target = np.radians([12.0, -15.0, 25.0])
    res = linkopt.solve_backward_path(mech, target)
    assert res.success, res.message
    # the gimbal's motors are (yaw, pitch, roll) = the end-effector values
    np.testing.assert_allclose(motor_values(mech, res.x), target[::-1], atol=1e-9)
    R = quat_to_matrix(res.x.quaternions[mech.bodies.index("head")])
    np.testing.assert_allclose(_zyx(R), target, atol=1e-9)


def test_round_trip_keeps_rotation_variables():
    mech = parse_mechanism(GIMBAL, "gimbal.yaml")
    text = dump_mechanism(mech)
    assert "rotation: pitch" in text
    again = parse_mechanism(text, "again.yaml")
    assert [(v.kind, v.body, v.angle, v.range) for v in again.end_effector] == \
        [(v.kind, v.body, v.angle, pytest.approx(v.range)) for v in mech.end_effector]


def _error(text, old, new):
    assert text.count(old) == 1
    broken = text.replace(old, new)
    with pytest.raises(MechanismError) as info:
        parse_mechanism(broken, "broken.yaml")
    err = info.value
    line = broken[: broken.index(new)].count("\n") + 1 if new else None
    return err, line


ERRORS = [
    ("unknown-rotation", "rotation: roll,", "rotation: twist,", "end_effector.roll.rotation",
     "expected roll, pitch or yaw"),
    ("twice", "pitch: {body: head, rotation: pitch", "pitch: {body: head, rotation: roll",
     "end_effector.pitch.rotation", "already has its roll as variable 'roll'"),
    ("gimbal-lock", "pitch, range: [-20, 20]", "pitch, range: [-20, 90]", "end_effector.pitch.range",
     "gimbal lock"),
    ("with-coordinate", "rotation: yaw, range", "rotation: yaw, coordinate: x, range", "end_effector.yaw.coordinate",
     "does not go with 'body'/'rotation'"),
    ("ground", "roll: {body: head,", "roll: {body: ground,", "end_effector.roll.body", "the ground never turns"),
    ("unknown-body", "roll: {body: head,", "roll: {body: hed,", "end_effector.roll.body", "hed"),
    ("missing-rotation", "roll: {body: head, rotation: roll,", "roll: {body: head,", "end_effector.roll",
     "missing required key 'rotation'"),
    ("roll-beyond-180", "roll, range: [-20, 20]", "roll, range: [-20, 200]", "end_effector.roll.range",
     "inside [-180, 180]"),
]


@pytest.mark.parametrize("case", ERRORS, ids=[c[0] for c in ERRORS])
def test_pointed_errors(case):
    _, old, new, path, phrase = case
    err, line = _error(GIMBAL, old, new)
    assert err.file == "broken.yaml" and err.path == path, str(err)
    assert err.line == line, str(err)
    assert phrase in err.message, err.message


def test_planar_mechanism_gives_only_yaw():
    from pathlib import Path

    five = (Path(__file__).parents[1] / "mechanisms" / "five_bar.yaml").read_text()
    old = "  y: {point: {body: rod_l, joint: tip}, coordinate: y, range: [50, 110]}"
    err, line = _error(five, old, "  y: {body: rod_l, rotation: roll, range: [-5, 5]}")
    assert err.path == "end_effector.y.rotation" and err.line == line
    assert "expected rotation: yaw" in err.message
    mech = parse_mechanism(five.replace(old, "  y: {body: rod_l, rotation: yaw, range: [-5, 5]}"), "yaw.yaml")
    assert mech.end_effector[1].kind == "rotation"
