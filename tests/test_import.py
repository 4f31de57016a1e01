"""``linkopt import``: robot descriptions (URDF + loop closures, MJCF) as mechanism files.

References: the shipped mechanisms (every example exported to MJCF and imported back: bodies,
joints, motors and FK at random motor values to 1e-9 of the size); hand-written twins in
tests/models/ of the five-bar (URDF + closure YAML, MJCF), of the Clavel delta with parallelogram
forearms (URDF + closure YAML with CARDAN/UJOINT_XY/SPHERICAL joint types, MJCF with connects) and of
a leg with a knee four-bar (knee_leg_linkopt.yaml, and its URDF and MJCF whose 6d closure / weld
over-constrains the loop and is repaired), compared by FK with the linkopt file they mirror; MuJoCo
settling the imported five-bar's export, and the hand-written MJCF delta itself, on linkopt's poses
(the drive of tests/test_export.py); the URDF closure residual's Jacobian against central differences.
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest
from typer.testing import CliRunner

import linkopt
from linkopt.cli import app
from linkopt.io import dump_mechanism, import_mechanism, load_mechanism, mjcf_document, parse_mechanism
from linkopt.kinematics import mobility
from linkopt.io.imported import to_mechanism
from linkopt.io.loop_repair import repair_loops
from linkopt.io.mjcf_import import read_mjcf
from linkopt.kinematics import motor_values, rest_state, solve_backward_path, solve_forward_path

ROOT = Path(__file__).resolve().parent.parent
MODELS = Path(__file__).resolve().parent / "models"
SHIPPED = sorted((ROOT / "mechanisms").glob("*.yaml")) + sorted((ROOT / "mechanisms" / "optimized").glob("*.yaml"))
runner = CliRunner()


def _fk_error(ref, mech, n=5, seed=0, fraction=0.3) -> float:
    """Largest body-position difference (of the size) between two mechanisms' FK at random motor values."""
    rng = np.random.default_rng(seed)
    lo, hi = ref.motor_bounds()
    lo, hi = np.maximum(lo, -0.5), np.minimum(hi, 0.5)
    worst, solved = 0.0, 0
    for _ in range(n):
        a = rng.uniform(fraction * lo, fraction * hi)
        r0, r1 = solve_forward_path(ref, a), solve_forward_path(mech, a)
        assert r0.success == r1.success
        if r0.success:
            solved += 1
            for i, b in enumerate(ref.bodies):
                worst = max(worst, float(np.abs(r0.x.positions[i] - r1.x.positions[mech.bodies.index(b)]).max()))
    assert solved >= 3
    return worst / ref.reference_length


@pytest.mark.parametrize("file", SHIPPED, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_export_then_import_gives_back_the_mechanism(tmp_path, file):
    mech = load_mechanism(file)
    xml = tmp_path / "model.xml"
    xml.write_text(mjcf_document(mech)[0])
    model = read_mjcf(xml)
    assert repair_loops(model) == []
    back = to_mechanism(model)
    assert set(back.bodies) == set(mech.bodies) and back.ground == "ground"
    assert [m.name for m in back.motors] == [m.name for m in mech.motors]
    assert np.allclose([m.range or (np.nan,) * 2 for m in back.motors], [m.range or (np.nan,) * 2 for m in mech.motors],
                       atol=1e-12, equal_nan=True)
    joints = {j.name: j for j in back.joints}
    assert set(joints) == {j.name for j in mech.joints}
    L = mech.reference_length
    for j in mech.joints:
        k = joints[j.name]
        assert k.type == j.type, j.name
        assert {back.body_name(k.body_a), back.body_name(k.body_b)} == {mech.body_name(j.body_a), mech.body_name(j.body_b)}
        assert np.abs(k.at - j.at).max() < 1e-12 * L
        if j.type != "spherical" and len(j.axes):  # the same axes up to sign and order (a reversed tree edge)
            assert np.abs(np.abs(k.axes @ j.axes.T).max(axis=0) - 1).max() < 1e-9
    for j in mech.joints:  # passive joints' limits: the same ranges
        assert [(x.kind, x.angle) for x in joints[j.name].limits] == [(x.kind, x.angle) for x in j.limits]
        assert np.allclose([(x.lower, x.upper) for x in joints[j.name].limits] or 0,
                           [(x.lower, x.upper) for x in j.limits] or 0)
    assert _fk_error(mech, back) < 1e-9


def _five_bar_urdf(tmp_path) -> Path:
    for f in ("five_bar.urdf", "five_bar.yaml"):
        shutil.copy(MODELS / f, tmp_path / f)
    return tmp_path / "five_bar.urdf"


def test_urdf_five_bar_matches_the_shipped_one(tmp_path):
    res = import_mechanism(_five_bar_urdf(tmp_path), ["tip_l:x,y"], box="x=-30..30,y=50..110")
    ref = load_mechanism(ROOT / "mechanisms" / "five_bar.yaml")
    mech = res.mechanism
    assert res.changes == [] and mobility(mech).dof == 2
    assert [m.name for m in mech.motors] == ["motor_l", "motor_r"]
    assert np.allclose([m.range for m in mech.motors], [(-np.radians(150), np.radians(150))] * 2)
    assert any("unused_marker" in n for n in res.model.notes) and any("author" in n for n in res.model.notes)
    assert _fk_error(ref, mech, n=8) < 1e-9
    for target in ([10.0, 90.0], [-20.0, 70.0]):  # BK to the same end effector, the same motors
        b = np.array(target) * 1e-3
        r0, r1 = solve_backward_path(ref, b), solve_backward_path(mech, b)
        assert r0.success and r1.success
        assert np.abs(motor_values(ref, r0.x) - motor_values(mech, r1.x)).max() < 1e-9
    again = parse_mechanism(dump_mechanism(mech))  # the written file survives a dump round trip
    assert dump_mechanism(again) == dump_mechanism(mech)


@pytest.mark.parametrize("model", ["knee_leg.urdf", "knee_leg.xml"])
def test_an_over_constraining_weld_is_relaxed_to_a_revolute(tmp_path, model):
    for f in ("knee_leg.urdf", "knee_leg.yaml", "knee_leg.xml"):
        shutil.copy(MODELS / f, tmp_path / f)
    res = import_mechanism(tmp_path / model, ["foot:x,yaw"], box="x=-10..10,yaw=-10..10")
    assert len(res.changes) == 1 and "over-constrains its loop (DOF 1 for 2 motors)" in res.changes[0]
    assert "made a revolute joint about [0, 0, 1] (DOF 2)" in res.changes[0]
    assert mobility(res.mechanism).dof == 2 and mobility(res.mechanism).uncontrolled == 0
    assert _fk_error(load_mechanism(MODELS / "knee_leg_linkopt.yaml"), res.mechanism, n=8) < 1e-9
    assert "over-constrains" in res.text  # said beside the joint in the file, too


def test_a_weld_on_two_coaxial_revolutes_is_tightened(tmp_path):
    """The Onshape way: each closure frame on a small body turning on its own revolute joint, the two welded
    (6d): the welded pair spins on the two coaxial joints, a motion no motor drives; one is made fixed."""
    text = (MODELS / "five_bar.urdf").read_text()
    for side in "lr":
        text = text.replace(f'<joint name="tip_{side}_frame" type="fixed">',
                            f'<joint name="tip_{side}_frame" type="continuous"><axis xyz="0 0 1"/>')
    urdf = tmp_path / "fb.urdf"
    urdf.write_text(text)
    (tmp_path / "fb.yaml").write_text("closed_loop: [[tip_l, tip_r]]\ntype: ['6d']\nname_mot: [motor_l, motor_r]\n")
    res = import_mechanism(urdf, ["tip_r:x,y"], box="x=-30..30,y=50..110")
    assert len(res.changes) == 1 and "tip_l_frame (revolute) turned with no motor to control it" in res.changes[0]
    assert mobility(res.mechanism).dof == 2
    assert _fk_error(load_mechanism(ROOT / "mechanisms" / "five_bar.yaml"), res.mechanism) < 1e-9


def test_loops_open_at_zero_joint_values_are_assembled_and_the_gap_reported(tmp_path):
    urdf = _five_bar_urdf(tmp_path)
    urdf.write_text(urdf.read_text().replace('<origin xyz="-0.04 0 0" rpy="0 0 0"/>',
                                             '<origin xyz="-0.04 0 0" rpy="0 0 0.3"/>'))
    res = import_mechanism(urdf, ["tip_l:x,y"], box="x=-30..30,y=50..110")
    note = next(n for n in res.model.notes if "do not close its loops" in n)
    assert "tip_l-tip_r 32.19 mm apart" in note  # (-40, 0) + Rz(0.3) (40, 100) mm against (0, 100) mm
    assert mobility(res.mechanism).dof == 2


def test_mjcf_not_assembled_at_qpos0_is_assembled_like_its_urdf_twin(tmp_path):
    """One engine for both readers: the five-bar with its right rod's tip 5 mm longer, as MJCF (the site
    connect 5 mm apart at qpos0) and as URDF (the closure frames apart at zero), assembled to one mechanism."""
    xml = tmp_path / "fb.xml"
    xml.write_text((MODELS / "five_bar.xml").read_text().replace('<site name="tip_r" pos="0.04 0.04 0"/>',
                                                                 '<site name="tip_r" pos="0.04 0.045 0"/>'))
    urdf = _five_bar_urdf(tmp_path)
    urdf.write_text(urdf.read_text().replace('<origin xyz="0.04 0.04 0"/>\n    <parent link="rod_r"/>',
                                             '<origin xyz="0.04 0.045 0"/>\n    <parent link="rod_r"/>'))
    a = import_mechanism(xml, ["tip:x,y"], box="x=-10..10,y=90..110")
    b = import_mechanism(urdf, ["tip_l:x,y"], box="x=-10..10,y=90..110")
    note = next(n for n in a.model.notes if "qpos0 does not close its loops" in n)
    assert "connect 'tip' 5 mm apart" in note and "the motors kept at qpos0" in note
    assert "5 mm apart" in next(n for n in b.model.notes if "do not close its loops" in n)
    assert mobility(a.mechanism).dof == 2 and a.changes == []
    L = b.mechanism.reference_length
    for j in b.mechanism.joints:  # the same rest pose: every joint where its twin is
        twin = next(k for k in a.mechanism.joints if {a.mechanism.body_name(k.body_a), a.mechanism.body_name(k.body_b)}
                    == {b.mechanism.body_name(j.body_a), b.mechanism.body_name(j.body_b)})
        assert np.abs(twin.at - j.at).max() < 1e-9 * L
    assert _fk_error(b.mechanism, a.mechanism, n=6) < 1e-9
    m = mujoco.MjModel.from_xml_string(mjcf_document(a.mechanism)[0])  # the export closes at qpos = 0
    d = mujoco.MjData(m)
    mujoco.mj_fwdPosition(m, d)
    assert np.abs(d.efc_pos[d.efc_type == mujoco.mjtConstraint.mjCNSTR_EQUALITY]).max() < 1e-9 * L


def test_mjcf_five_bar_and_mujoco_settles_on_linkopts_poses(tmp_path):
    out = tmp_path / "fb.yaml"
    res = runner.invoke(app, ["import", str(MODELS / "five_bar.xml"), "--ee", "tip:x,y", "-o", str(out),
                              "--box", "x=-30..30,y=50..110"])
    assert res.exit_code == 0, res.output
    mech = load_mechanism(out)
    assert _fk_error(load_mechanism(ROOT / "mechanisms" / "five_bar.yaml"), mech, n=8) < 1e-9
    from test_export import _settle  # the drive the export tests use

    m = mujoco.MjModel.from_xml_string(mjcf_document(mech)[0])
    d = mujoco.MjData(m)
    lo, hi = mech.target_lower, mech.target_upper
    for frac in ((0.5, 0.6), (0.3, 0.7)):
        bk = solve_backward_path(mech, lo + (hi - lo) * np.array(frac), rest_state(mech))
        assert bk.success
        mujoco.mj_resetData(m, d)
        _settle(m, d, np.zeros(2), motor_values(mech, bk.x))
        for i, body in enumerate(mech.bodies):
            assert np.abs(d.xpos[m.body(body).id] - bk.x.positions[i]).max() < 1e-6 * mech.reference_length


def test_cli_ee_frame_alone_chooses_the_variables_and_proposes_a_box(tmp_path):
    urdf = _five_bar_urdf(tmp_path)
    out = tmp_path / "fb.linkopt.yaml"
    res = runner.invoke(app, ["import", str(urdf), "--ee", "tip_l", "-o", str(out)])
    assert res.exit_code == 0, res.output
    assert "y, x, chosen for 2 motors" in res.output and "proposed by IK samples from rest" in res.output
    assert "Reach from rest: y: below" in res.output and "(singularity barrier)" in res.output
    assert "degrees of freedom at rest: 2 with the motors free (2 motors), 0 with them locked" in res.output
    mech = load_mechanism(out)
    assert [v.name for v in mech.end_effector] == ["y", "x"]
    for v in mech.end_effector:  # around rest (x = 0, y = 100 mm), not empty
        rest = 0.1 if v.name == "y" else 0.0
        assert v.range[0] < rest < v.range[1] and v.range[1] - v.range[0] > 0.005
    x = next(v for v in mech.end_effector if v.name == "x")
    assert abs(x.range[0] + x.range[1]) < 1e-6  # the five-bar is symmetric in x: so is its box
    info = runner.invoke(app, ["info", str(out)])
    assert "2 with the motors free, 0 with them locked" in info.output
    again = runner.invoke(app, ["import", str(urdf), "--ee", "tip_l", "-o", str(out)])
    assert again.exit_code == 2 and "exists; use --force" in again.output
    same = runner.invoke(app, ["import", str(urdf), "--ee", "tip_l", "-o", str(tmp_path / "five_bar.yaml"),
                               "--force"])
    assert same.exit_code == 2 and (tmp_path / "five_bar.yaml").read_text().startswith("# The loop closure")


@pytest.mark.parametrize("case,expect", [
    ("missing", "no such file"),
    ("malformed", "not well-formed XML"),
    ("unknown_frame", "closed_loop: unknown frame 'tip_x'"),
    ("floating", "joint 'motor_l' is floating"),
    ("unknown_ee", "--ee: unknown frame 'nowhere'"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, case, expect):
    urdf = _five_bar_urdf(tmp_path)
    ee = "tip_l"
    if case == "missing":
        urdf = tmp_path / "none.urdf"
    elif case == "malformed":
        urdf.write_text(urdf.read_text().replace("</robot>", ""))
    elif case == "unknown_frame":
        (tmp_path / "five_bar.yaml").write_text("closed_loop: [[tip_l, tip_x]]\ntype: [3d]\nname_mot: [motor_l]\n")
    elif case == "floating":
        urdf.write_text(urdf.read_text().replace('<joint name="motor_l" type="revolute">',
                                                 '<joint name="motor_l" type="floating">'))
    else:
        ee = "nowhere"
    res = runner.invoke(app, ["import", str(urdf), "--ee", ee, "-o", str(tmp_path / "out.yaml")])
    assert res.exit_code == 2 and expect in res.output, res.output
    assert len(res.output.strip().splitlines()) == 1
    if case in ("malformed", "floating", "unknown_frame"):
        assert ":" in res.output.split(" ")[1]  # file:line
    assert not (tmp_path / "out.yaml").exists()


def test_mjcf_without_mujoco_says_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)
    res = runner.invoke(app, ["import", str(MODELS / "five_bar.xml"), "--ee", "tip", "-o", str(tmp_path / "o.yaml")])
    assert res.exit_code == 2 and 'pip install "linkopt[mujoco]"' in res.output


def test_writer_writes_tiny_numbers_the_loader_reads():
    mech = load_mechanism(ROOT / "mechanisms" / "five_bar.yaml")
    j = mech.joints[2]
    from dataclasses import replace

    tiny = replace(mech, joints=(*mech.joints[:2], replace(j, at=np.array([-0.04, 0.06, 1e-17])), *mech.joints[3:]))
    assert "1.0e-14" in dump_mechanism(tiny)
    assert parse_mechanism(dump_mechanism(tiny)).joints[2].at[2] == pytest.approx(1e-17)
    assert linkopt.load_mechanism  # the public loader reads it as well


def _delta_files(tmp_path) -> Path:
    for f in ("delta.urdf", "delta.yaml", "delta.xml"):
        shutil.copy(MODELS / f, tmp_path / f)
    return tmp_path


@pytest.mark.parametrize("model", ["delta.urdf", "delta.xml"])
def test_hand_written_delta_with_parallelogram_forearms_matches_the_shipped_one(tmp_path, model):
    """The Clavel delta written by hand as URDF + closure YAML (CARDAN and UJOINT_XY universal joints, one as two
    revolute joints on a cross link, the platform on a SPHERICAL joint, five 3d balls) and as MJCF (two hinges per
    elbow, connect balls): no repair needed, DOF 3, the shipped delta's FK, and MuJoCo's own model settles where
    linkopt puts it."""
    res = import_mechanism(_delta_files(tmp_path) / model, ["tool:x,y,z"], box="x=-20..20,y=-20..20,z=-150..-115")
    mech, ref = res.mechanism, load_mechanism(ROOT / "mechanisms" / "delta.yaml")
    assert res.changes == [] and mobility(mech).dof == 3 and mobility(mech).uncontrolled == 0
    assert [m.name for m in mech.motors] == ["motor_a", "motor_b", "motor_c"]
    assert np.allclose([m.range for m in mech.motors], [(-np.pi / 2, np.pi / 2)] * 3)
    assert not any("do not close" in n or "qpos0 does not" in n for n in res.model.notes)  # 1e-11 m is rounding
    types = {j.name: j.type for j in mech.joints}
    assert types["elbow_a1"] == types["elbow_b2"] == "universal" and types["ball_a1"] == "spherical"
    assert _fk_error(ref, mech, n=6) < 1e-9
    if model != "delta.xml":
        return
    m = mujoco.MjModel.from_xml_path(str(tmp_path / model))  # the user's own model, not linkopt's export
    d = mujoco.MjData(m)
    mujoco.mj_kinematics(m, d)
    rest = {b: d.xpos[m.body(b).id].copy() for b in mech.bodies}
    for target in ([10.0, -5.0, -140.0], [-15.0, 12.0, -125.0]):
        bk = solve_backward_path(mech, np.array(target) * 1e-3, rest_state(mech))
        assert bk.success
        mujoco.mj_resetData(m, d)
        from test_export import _settle

        _settle(m, d, np.zeros(3), motor_values(mech, bk.x))
        R = bk.x.rotations()
        for i, body in enumerate(mech.bodies):
            want = bk.x.positions[i] + R[i] @ rest[body]
            assert np.abs(d.xpos[m.body(body).id] - want).max() < 1e-6 * mech.reference_length, body


def test_urdf_closure_residual_jacobian_matches_central_differences():
    """∂r/∂q of urdf_tree.Tree.residual (revolute, universal, spherical, prismatic joints; 3d and 6d pairs)."""
    from linkopt.io.closures_yaml import ClosureSpec, read_closures
    from linkopt.io.urdf_import import _Builder
    from linkopt.io.urdf_parse import UrdfFile
    from linkopt.io.xml_source import parse_xml, read_xml

    b = _Builder(UrdfFile(read_xml(MODELS / "delta.urdf")), read_closures(MODELS / "delta.yaml"))
    text = (MODELS / "five_bar.urdf").read_text().replace('<joint name="elbow_r" type="revolute">',
                                                          '<joint name="elbow_r" type="prismatic">')
    k = _Builder(UrdfFile(parse_xml(text)), ClosureSpec("none"))
    rng = np.random.default_rng(3)
    for builder, pairs in ((b, [(a.name, c.name, kind) for a, c, kind in b.spec.loops] + [("rod_b1", "platform", "6d")]),
                           (k, [("tip_l", "tip_r", "6d")])):
        res = builder.kin.residual(pairs, 0.2)
        for _ in range(3):
            q = rng.uniform(-1.5, 1.5, builder.kin.n)
            r, J = res(q, True)
            num = np.array([(res(q + h) - res(q - h)) / 2e-6 for h in np.eye(builder.kin.n) * 1e-6]).T
            assert np.abs(J - num).max() < 1e-7 * max(1.0, np.abs(J).max())


def test_proposed_box_of_a_rest_pose_near_a_singularity_leans_away_and_says_so(tmp_path):
    """The five-bar's shipped pose moved to 1 mm below its stretched limit (the tip at 0.6 L from the base):
    the box is not empty, reaches far above rest and little below, and the sentence says the rest pose is near a
    singularity."""
    from linkopt.analysis import propose_box
    from linkopt.io import box_sentence, resolve_config

    urdf = _five_bar_urdf(tmp_path)
    urdf.write_text(urdf.read_text().replace('<origin xyz="0.04 0.04 0"/>', '<origin xyz="0.1 0.1 0"/>'))
    res = import_mechanism(urdf, ["tip_l:x,y"], box="x=-1..1,y=180..190")
    mech = res.mechanism
    p = propose_box(mech, resolve_config(mech), seconds=20)
    y = [v.name for v in mech.end_effector].index("y")
    assert p.upper[y] > p.rest[y] > p.lower[y] and p.below[y] > 8 * p.above[y]
    assert (y, "above") in p.near_singular and p.stops[y][1] == "singularity"
    assert "near a singularity (y above" in box_sentence(mech, p)


def test_legacy_closure_file_and_a_branch_off_the_linkage(tmp_path):
    """The convention's first files: ``name_mot: motor`` (the joints whose name contains it) and ``type: ['3D']``;
    a motor that drives a loose rod no loop closes (a CAD export's actuator left unattached) is left out with it,
    so that DOF equals the motors that move the linkage."""
    urdf = _five_bar_urdf(tmp_path)
    urdf.write_text(urdf.read_text().replace("</robot>", '''  <link name="loose_rod"/>
  <joint name="motor_loose" type="revolute"><origin xyz="0 0.03 0"/><parent link="crank_l"/><child link="loose_rod"/>
    <axis xyz="0 0 1"/></joint>
</robot>'''))
    (tmp_path / "five_bar.yaml").write_text("closed_loop: [['tip_l', 'tip_r']]\ntype: ['3D']\nname_mot: motor\n")
    res = import_mechanism(urdf, ["tip_l"], box="x=-30..30,y=50..110")
    notes = " ".join(res.model.notes)
    assert "name_mot 'motor' names no joint: taken as the joints whose name contains it" in notes
    assert "left out: loose_rod" in notes and "motor_loose is no longer a motor" in notes
    mech = res.mechanism
    assert [m.name for m in mech.motors] == ["motor_l", "motor_r"] and mobility(mech).dof == 2
    assert _fk_error(load_mechanism(ROOT / "mechanisms" / "five_bar.yaml"), mech) < 1e-9


def test_a_weld_whose_frames_cannot_align_is_kept_where_the_loop_closes_then_relaxed(tmp_path):
    """tip_r's frame tilted 0.3 rad out of the five-bar's plane: no pose makes the 6d pair's orientations equal.
    The assembly closes the loop at the frames' origins, says so, and the repair relaxes the weld as any weld."""
    urdf = _five_bar_urdf(tmp_path)
    urdf.write_text(urdf.read_text().replace('<origin xyz="0.04 0.04 0"/>\n    <parent link="rod_r"/>',
                                             '<origin xyz="0.04 0.04 0" rpy="0.3 0 0"/>\n    <parent link="rod_r"/>'))
    (tmp_path / "five_bar.yaml").write_text("closed_loop: [['tip_l', 'tip_r']]\ntype: ['6d']\n"
                                            "name_mot: ['motor_l', 'motor_r']\n")
    res = import_mechanism(urdf, ["tip_l:x,y"], box="x=-30..30,y=50..110")
    note = next(n for n in res.model.notes if "tip_l-tip_r (6d)" in n)
    assert "the loops are closed at the frames' origins" in note and "deg from the orientations the frames give" in note
    assert len(res.changes) == 1 and "made a revolute joint about [0, 0, 1]" in res.changes[0]
    assert mobility(res.mechanism).dof == 2
    assert _fk_error(load_mechanism(ROOT / "mechanisms" / "five_bar.yaml"), res.mechanism) < 1e-9


def test_mjcf_weld_whose_relpose_cannot_hold_is_relaxed_like_a_urdf_6d_pair(tmp_path):
    """knee_leg.xml's weld given a relpose tilted out of the leg's plane: qpos0 does not close it, no pose makes
    its orientation hold, so the same engine closes the anchors, welds the bodies as they are, and the repair
    relaxes the weld to the loop's revolute joint."""
    xml = tmp_path / "leg.xml"
    xml.write_text((MODELS / "knee_leg.xml").read_text().replace(
        'anchor="0.005 0.1 0"/>', 'anchor="0.005 0.1 0" relpose="0.02 -0.1 0 0.98 0.2 0 0"/>'))
    res = import_mechanism(xml, ["foot:x,yaw"], box="x=-10..10,yaw=-10..10")
    note = next(n for n in res.model.notes if "qpos0 does not close its loops" in n)
    assert "weld 'rod_top'" in note and "could not hold their orientations too" in note
    assert len(res.changes) == 1 and "made a revolute joint about [0, 0, 1]" in res.changes[0]
    assert mobility(res.mechanism).dof == 2 and mobility(res.mechanism).uncontrolled == 0
