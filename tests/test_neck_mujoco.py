"""linkopt FK of ``mechanisms/neck_2dof.yaml`` against an independent MuJoCo model.

Reference: ``tests/reference/mujoco_neck.py`` (``neck_fk_mujoco``), which builds
an MJCF from the YAML (kinematic tree + ``connect`` equalities at the ball
joints) and solves the loop closure by continuation + Gauss-Newton; results in
mm / deg, quaternions [w, x, y, z], same pose convention as linkopt.

Motor pairs lie within ±35°, away from the forward singularity that both models
run into when both motors turn far negative (ml + mr ≲ -60°).
"""

from __future__ import annotations

from pathlib import Path

import mujoco  # noqa: F401  (declared dev dependency: a missing install must fail loudly)
import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

import mujoco_neck  # noqa: E402

import linkopt  # noqa: E402
from linkopt.kinematics import end_effector_values, motor_values  # noqa: E402

YAML = ROOT / "mechanisms" / "neck_2dof.yaml"
MM = 1e-3
POS_REL = 1e-6  # positions and angles, relative to the mechanism size
QUAT_TOL = 1e-8


def _motor_pairs():
    fixed = [(35.0, 35.0), (35.0, -35.0), (-35.0, 35.0), (-20.0, -20.0), (0.0, 30.0)]
    rng = np.random.default_rng(2024)
    rnd = []
    while len(rnd) < 10:
        ml, mr = rng.uniform(-35.0, 35.0, 2)
        if ml + mr >= -40.0:  # stay clear of the forward singularity at ml + mr ≈ -60°
            rnd.append((float(ml), float(mr)))
    return fixed + rnd


@pytest.fixture(scope="module")
def mech():
    return linkopt.load_mechanism(YAML)


@pytest.fixture(scope="module")
def mj_model():
    return mujoco_neck.build_model(YAML)


def _quat_err(q1, q2):
    q1, q2 = np.asarray(q1, float), np.asarray(q2, float)
    return float(min(np.max(np.abs(q1 - q2)), np.max(np.abs(q1 + q2))))


def test_neck_fk_matches_mujoco(mech, mj_model):
    assert mech.bodies == ("crank_l", "crank_r", "rod_l", "rod_r", "head")
    assert [m.name for m in mech.motors] == ["motor_l", "motor_r"]
    assert [v.name for v in mech.end_effector] == ["pitch", "roll"]
    L_mm = mech.reference_length / MM
    worst = dict(angle=0.0, pos=0.0, quat=0.0)
    failures = []
    pairs = _motor_pairs()
    for ml, mr in pairs:
        ref = mujoco_neck.neck_fk_mujoco(YAML, {"motor_l": ml, "motor_r": mr}, _model=mj_model)
        assert ref["residual"] < 1e-9  # MuJoCo's loop closure (mm)
        a = np.radians([ml, mr])
        res = linkopt.solve_forward_path(mech, a)
        if not res.success:
            failures.append(f"({ml:.3f}, {mr:.3f}) deg: linkopt failed: {res.message}")
            continue
        np.testing.assert_allclose(motor_values(mech, res.x), a, atol=1e-12)
        e_ang = float(np.max(np.abs(end_effector_values(mech, res.x) - np.radians([ref["pitch"], ref["roll"]]))))
        e_pos = max(float(np.max(np.abs(res.x.positions[i] / MM - np.asarray(ref["bodies"][b]["position"]))))
                    for i, b in enumerate(mech.bodies)) / L_mm
        e_q = max(_quat_err(res.x.quaternions[i], ref["bodies"][b]["quaternion"]) for i, b in enumerate(mech.bodies))
        worst = {k: max(worst[k], v) for k, v in dict(angle=e_ang, pos=e_pos, quat=e_q).items()}
        if e_ang > POS_REL or e_pos > POS_REL or e_q > QUAT_TOL:
            failures.append(f"({ml:.3f}, {mr:.3f}) deg: pitch/roll {e_ang:.2e} rad, pos {e_pos:.2e} (rel), "
                            f"quat {e_q:.2e}")
    print(f"neck vs MuJoCo, {len(pairs)} motor pairs, worst: {worst}")
    assert not failures, "\n".join(failures)


def test_neck_bk_inverts_mujoco_fk(mech, mj_model):
    """BK at MuJoCo's pitch/roll gives back the motor angles that produced them."""
    for ml, mr in [(20.0, -10.0), (-15.0, 25.0), (30.0, 30.0)]:
        ref = mujoco_neck.neck_fk_mujoco(YAML, {"motor_l": ml, "motor_r": mr}, _model=mj_model)
        b = np.radians([ref["pitch"], ref["roll"]])
        res = linkopt.solve_backward_path(mech, b)
        assert res.success, res.message
        np.testing.assert_allclose(motor_values(mech, res.x), np.radians([ml, mr]), atol=1e-8)
        np.testing.assert_allclose(end_effector_values(mech, res.x), b, atol=1e-12)
        head = mech.bodies.index("head")
        assert _quat_err(res.x.quaternions[head], ref["bodies"]["head"]["quaternion"]) < QUAT_TOL
