"""``linkopt export``: MJCF that MuJoCo loads and that follows linkopt's FK; URDF of the tree; bad input.

The MuJoCo check drives the exported model as a user would: for a path of end-effector targets
through the target box, linkopt's BK gives motor values; the position actuators' ctrl ramps to
them and the simulation settles; the end-effector site (point variables) or the joint's qpos
(angle variables) and every body's pose must match linkopt's FK of the same motor values within
1e-4 of the mechanism's size (reference length; 1e-4 rad for angles).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

import linkopt
from linkopt.cli import app
from linkopt.cli import export as _export  # noqa: F401  (registers the command until cli/__init__ imports it)
from linkopt.io import mjcf_document, urdf_document
from linkopt.model import spanning_tree
from linkopt.kinematics import (
    end_effector_values,
    motor_values,
    rest_state,
    solve_backward_path,
    solve_forward_path,
)

ROOT = Path(__file__).resolve().parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
FIVE_BAR_OPT = ROOT / "mechanisms" / "optimized" / "five_bar.yaml"
NECK = ROOT / "mechanisms" / "neck_2dof.yaml"
TOL = 1e-4
runner = CliRunner()

# fractions of the target box along a path (away from the initial five-bar's singular curve)
PATH = [(0.5, 0.5), (0.3, 0.6), (0.7, 0.4), (0.5, 0.8), (0.6, 0.7)]


def _exported(tmp_path, file) -> Path:
    out = tmp_path / "model.xml"
    res = runner.invoke(app, ["export", str(file), "--mjcf", str(out)])
    assert res.exit_code == 0, res.output
    assert "wrote" in res.output
    return out


def _settle(m, d, start, target, ramp=300, settle=3000):
    """Ramp the position actuators' ctrl from ``start`` to ``target``, then step until at rest."""
    for k in range(ramp):
        d.ctrl[:] = start + (target - start) * (k + 1) / ramp
        mujoco.mj_step(m, d)
    for _ in range(settle):
        mujoco.mj_step(m, d)
        if np.max(np.abs(d.qvel)) < 1e-7:
            break


def _ee_mujoco(mech, m, d) -> np.ndarray:
    """End-effector values read off the MuJoCo model: site coordinates, or the joint's qpos."""
    values = []
    for v in mech.end_effector:
        if v.kind == "point":
            site = next(m.site(k).name for k in range(m.nsite)
                        if m.site(k).name.startswith("ee_") and v.name in m.site(k).name[3:].split("_"))
            values.append(d.site_xpos[m.site(site).id][v.coordinate])
        else:
            j = mech.joints[v.joint]
            name = j.name if j.type in ("revolute", "prismatic") else f"{j.name}_{v.angle}"
            values.append(d.qpos[m.joint(name).qposadr[0]])
    return np.array(values)


@pytest.mark.parametrize("file", [FIVE_BAR, FIVE_BAR_OPT, NECK], ids=["five_bar", "five_bar_optimized", "neck_2dof"])
def test_mjcf_follows_linkopt_fk(tmp_path, file):
    mech = linkopt.load_mechanism(file)
    m = mujoco.MjModel.from_xml_path(str(_exported(tmp_path, file)))
    d = mujoco.MjData(m)
    assert m.nu == mech.n_motors and [m.actuator(k).name for k in range(m.nu)] == [x.name for x in mech.motors]
    for k, motor in enumerate(mech.motors):  # the file's ranges, in radians
        assert np.allclose(m.actuator_ctrlrange[k], motor.range)
        assert np.allclose(m.jnt_range[m.joint(mech.joints[motor.joint].name).id], motor.range)
    L = mech.reference_length
    scale = np.array([1.0 / L if v.is_length else 1.0 for v in mech.end_effector])
    lo, hi = mech.target_lower, mech.target_upper
    s_bk = s_fk = rest_state(mech)
    a_prev = np.zeros(mech.n_motors)
    for frac in PATH:
        bk = solve_backward_path(mech, lo + (hi - lo) * np.array(frac), s_bk)
        assert bk.success, bk.message
        s_bk = bk.x
        a = motor_values(mech, s_bk)
        fk = solve_forward_path(mech, a, s_fk, start_motors=a_prev)
        assert fk.success, fk.message
        s_fk = fk.x
        _settle(m, d, a_prev, a)
        a_prev = a
        err = np.abs(_ee_mujoco(mech, m, d) - end_effector_values(mech, s_fk)) * scale
        assert err.max() < TOL, (frac, err)
        for i, body in enumerate(mech.bodies):  # every body's pose, too
            assert np.max(np.abs(d.xpos[m.body(body).id] - s_fk.positions[i])) < TOL * L
            q, q_ref = d.xquat[m.body(body).id], s_fk.quaternions[i]
            assert min(np.abs(q - q_ref).max(), np.abs(q + q_ref).max()) < TOL


def test_mjcf_closes_loops_with_the_cut_joints():
    mech = linkopt.load_mechanism(NECK)
    edges, cuts = spanning_tree(mech)
    assert sorted(mech.joints[i].name for i in cuts) == ["ball_l", "ball_r"]  # spherical cuts preferred
    assert len(edges) == mech.n_bodies and all(mech.joints[e.joint].name not in ("ball_l", "ball_r") for e in edges)
    text, closures = mjcf_document(mech)
    root = ET.fromstring(text)
    assert [c.get("name") for c in root.iter("connect")] == ["ball_l", "ball_r"]
    assert "ball_l (spherical): connect" in closures[0]
    five = ET.fromstring(mjcf_document(linkopt.load_mechanism(FIVE_BAR))[0])
    assert [c.get("name") for c in five.iter("connect")] == ["tip_0", "tip_1"]  # a revolute cut: 2 on its axis
    assert [s.get("name") for s in five.iter("site") if s.get("name", "").startswith("ee_")] == ["ee_x_y"]


def test_mjcf_rest_pose_is_qpos0(tmp_path):
    """Every shipped mechanism exports, loads and sits assembled at qpos = 0."""
    for file in sorted((ROOT / "mechanisms").glob("*.yaml")):
        mech = linkopt.load_mechanism(file)
        m = mujoco.MjModel.from_xml_string(mjcf_document(mech)[0])
        d = mujoco.MjData(m)
        mujoco.mj_forward(m, d)
        assert np.max(np.abs(d.efc_pos[d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY])) < 1e-12, file.name
        assert np.max(np.abs(d.xpos)) < 1e-15


def test_urdf_tree_and_cut_joints(tmp_path):
    out = tmp_path / "neck.urdf"
    res = runner.invoke(app, ["export", str(NECK), "--urdf", str(out)])
    assert res.exit_code == 0, res.output
    assert "ball_l (spherical) between crank_l and rod_l" in res.output
    root = ET.parse(out).getroot()
    mech = linkopt.load_mechanism(NECK)
    links = {link.get("name") for link in root.iter("link")}
    assert {mech.ground, *mech.bodies} <= links
    joints = {j.get("name"): j.get("type") for j in root.iter("joint")}
    assert joints["motor_l"] == "revolute" and joints["neck_0"] == joints["neck_1"] == "continuous"
    assert "ball_l" not in joints and "ball_r" not in joints
    assert len(links) == len(joints) + 1  # a tree
    _, cuts = urdf_document(mech)
    assert len(cuts) == 2


def test_export_refuses_bad_input(tmp_path):
    out = tmp_path / "fb.xml"
    out.write_text("keep")
    res = runner.invoke(app, ["export", str(FIVE_BAR), "--mjcf", str(out)])
    assert res.exit_code == 2 and "exists; use --force" in res.output and out.read_text() == "keep"
    assert len(res.output.strip().splitlines()) == 1
    res = runner.invoke(app, ["export", str(FIVE_BAR), "--mjcf", str(out), "--force"])
    assert res.exit_code == 0 and "<mujoco" in out.read_text()
    res = runner.invoke(app, ["export", str(FIVE_BAR), "--mjcf", str(tmp_path / "fb.txt")])
    assert res.exit_code == 2 and "--mjcf" in res.output and ".xml" in res.output
    res = runner.invoke(app, ["export", str(FIVE_BAR), "--urdf", str(tmp_path / "fb.sdf")])
    assert res.exit_code == 2 and "--urdf" in res.output and ".urdf" in res.output
    res = runner.invoke(app, ["export", str(FIVE_BAR)])
    assert res.exit_code == 2 and "--mjcf" in res.output
    res = runner.invoke(app, ["export", str(tmp_path / "missing.yaml"), "--mjcf", str(tmp_path / "m.xml")])
    assert res.exit_code == 2 and not (tmp_path / "m.xml").exists()


SLIDERS = """linkopt: 1
name: sliders
units: {length: mm, angle: deg}
bodies: [ground, carriage]
ground: ground
joints:
  drive: {type: prismatic, bodies: [ground, carriage], at: [0, 0, 0], axis: [1, 0, 0], motor: {range: [-20, 20]}}
  guide: {type: cylindrical, bodies: [carriage, ground], at: [0, 10, 0], axis: [1, 0, 0]}
end_effector:
  x: {point: {body: carriage, at: [5, 10, 0]}, coordinate: x, range: [-10, 10]}
"""


def test_mjcf_weld_closure_of_a_cylindrical_cut_to_the_ground():
    """A cut that is neither spherical nor revolute: its joints on a closure body, welded (here to the world)."""
    mech = linkopt.parse_mechanism(SLIDERS, check_rank=False)
    text, closures = mjcf_document(mech)
    assert closures == ["guide (cylindrical): its MuJoCo joints on body guide_closure, welded to body B (exact)"]
    m = mujoco.MjModel.from_xml_string(text)
    d = mujoco.MjData(m)
    assert np.allclose(m.actuator_ctrlrange[0], [-0.02, 0.02])
    _settle(m, d, np.zeros(1), np.array([0.01]))
    assert abs(d.site_xpos[m.site("ee_x").id][0] - 0.015) < TOL * mech.reference_length


# the new examples' repaired designs (issue 13) in MuJoCo: driven to box corners the initial designs
# could not serve (the delta's top layer, the 3-RRR's yaw = -30 layer, the wrist's singularity-limited
# targets, the Stewart platform's corner needing 49 mm of stroke before), every body settles where
# linkopt's BK solve puts it. The wrist's links and platform have all their joints at its centre
# (their spheres sit off it: centred there, MuJoCo's solver diverged within a few steps).
NEW_OPTIMIZED = {"delta": [(1, 1, 1), (0, 0.5, 1)], "planar_3rrr": [(1, 1, 0), (0, 0.5, 0)],
                 "spherical_wrist": [(0, 0, 1), (1, 0.5, 0)], "stewart": [(0, 0, 1, 0, 0, 0), (1, 1, 0, 1, 1, 1)]}


@pytest.mark.parametrize("name", sorted(NEW_OPTIMIZED))
def test_mjcf_of_the_repaired_parallel_mechanisms_settles_on_linkopts_poses(tmp_path, name):
    file = ROOT / "mechanisms" / "optimized" / f"{name}.yaml"
    mech = linkopt.load_mechanism(file)
    m = mujoco.MjModel.from_xml_path(str(_exported(tmp_path, file)))
    d = mujoco.MjData(m)
    lo, hi, L = mech.target_lower, mech.target_upper, mech.reference_length
    for frac in NEW_OPTIMIZED[name]:
        bk = solve_backward_path(mech, lo + (hi - lo) * np.array(frac), rest_state(mech))
        assert bk.success, bk.message
        mujoco.mj_resetData(m, d)
        _settle(m, d, np.zeros(mech.n_motors), motor_values(mech, bk.x))
        assert not any(w.number for w in d.warning)  # a stable simulation, not a reset
        for i, body in enumerate(mech.bodies):
            assert np.max(np.abs(d.xpos[m.body(body).id] - bk.x.positions[i])) < 1e-6 * L, (frac, body)
            q, q_ref = d.xquat[m.body(body).id], bk.x.quaternions[i]
            assert min(np.abs(q - q_ref).max(), np.abs(q + q_ref).max()) < 1e-6, (frac, body)
