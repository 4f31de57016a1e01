"""The solid parts, clearance and load blocks (issue 22): what they mean, their errors (file, YAML path,
line, exit 2), the round trip through the writer, and the capsules moving with the design."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from linkopt.errors import MechanismError
from linkopt.io import dump_mechanism, parse_mechanism
from linkopt.model.geometry import capsule_set

ROOT = Path(__file__).resolve().parents[1]
FIVE = (ROOT / "mechanisms" / "five_bar.yaml").read_text(encoding="utf-8")
NECK = (ROOT / "mechanisms" / "neck_2dof.yaml").read_text(encoding="utf-8")
GEOMETRY = """geometry:
  crank_l: {radius: 4}
  crank_r: {radius: 4}
  rod_l:   {radius: 3, offset: [0, 0, 8]}
  rod_r:   {radius: 3, offset: [0, 0, 16]}
  ground:  {radius: 5, capsules: [[[-60, 40, 0], [-20, 40, 0], 5], [motor_r, [60, -20, 0], 3]]}
clearance: {min: 2, ignore: [[crank_l, rod_r]]}
load: {force: [0, -20, 0]}
"""
SOLID = FIVE.replace("motor: {range: [-150, 150]}}", "motor: {range: [-150, 150], effort: 1.5}}") + GEOMETRY


def error(text: str) -> MechanismError:
    with pytest.raises(MechanismError) as info:
        parse_mechanism(text, "solid.yaml")
    return info.value


def line_of(text: str, needle: str) -> int:
    assert text.count(needle) == 1, needle
    return text[: text.index(needle)].count("\n") + 1


def test_capsules_pairs_and_the_shared_joint_rule():
    mech = parse_mechanism(SOLID, "solid.yaml")
    cs = capsule_set(mech)
    names = [mech.body_name(int(b)) for b in cs.body]
    assert names == ["crank_l", "crank_r", "rod_l", "rod_r", "ground", "ground", "ground"]
    mm = 1000.0
    np.testing.assert_allclose(cs.p0[2] * mm, [-40, 60, 8])  # rod_l: elbow_l + offset ...
    np.testing.assert_allclose(cs.p1[2] * mm, [0, 100, 8])  # ... to tip + offset
    np.testing.assert_allclose(cs.radius * mm, [4, 4, 3, 3, 5, 5, 3])
    pairs = {(names[a], names[b], int(a), int(b)) for a, b in cs.pairs}
    by_caps = {(a, b) for _, _, a, b in pairs}
    # crank_l touches rod_l at elbow_l and the ground's base at motor_l: not checked against those ...
    assert (0, 2) not in by_caps and (0, 4) not in by_caps
    # ... but against the bar and the post of the frame it turns in (no shared joint at their ends)
    assert (0, 5) in by_caps and (0, 6) in by_caps
    # the post ends at motor_r: crank_r (on motor_r) is not checked against it, crank_l is
    assert (1, 6) not in by_caps
    assert (0, 3) not in by_caps  # ignored: crank_l and rod_r
    assert (2, 3) not in by_caps  # rods share the tip
    assert (0, 1) in by_caps  # the cranks share no joint


def test_round_trip_through_the_writer_keeps_every_part():
    mech = parse_mechanism(SOLID, "solid.yaml")
    again = parse_mechanism(dump_mechanism(mech), "again.yaml")
    a, b = capsule_set(mech), capsule_set(again)
    np.testing.assert_array_equal(a.p0, b.p0)
    np.testing.assert_array_equal(a.p1, b.p1)
    np.testing.assert_array_equal(a.radius, b.radius)
    np.testing.assert_array_equal(a.pairs, b.pairs)
    assert again.geometry.clearance_min == mech.geometry.clearance_min == pytest.approx(0.002)
    assert [m.effort for m in again.motors] == [1.5, 1.5]
    assert again.load.kind == "force" and again.load.variable == 0
    np.testing.assert_array_equal(again.load.vector, [0, -20, 0])


def test_design_parameters_move_capsule_ends_with_their_joints():
    mech = parse_mechanism(SOLID, "solid.yaml")
    p = mech.parameter_values.copy()
    p[0] += 10  # half_base: motor_l to x = -50, motor_r to x = 50
    moved = capsule_set(mech.with_parameters(p))
    mm = 1000.0
    np.testing.assert_allclose(moved.p0[0] * mm, [-50, 0, 0])  # crank_l's end at motor_l
    np.testing.assert_allclose(moved.p0[6] * mm, [50, 0, 0])  # the post's end named motor_r
    np.testing.assert_allclose(moved.p0[5] * mm, [-60, 40, 0])  # the bar's fixed ends stay
    np.testing.assert_allclose(moved.p1[5] * mm, [-20, 40, 0])
    # an end given by coordinates at a joint belongs to that joint (it moves with it)
    text = SOLID.replace("[motor_r, [60, -20, 0], 3]", "[[40, 0, 0], [60, -20, 0], 3]")
    moved = capsule_set(parse_mechanism(text, "solid.yaml").with_parameters(p))
    np.testing.assert_allclose(moved.p0[6] * mm, [50, 0, 0])


def test_a_body_with_one_joint_point_is_a_sphere():
    text = NECK + "geometry:\n  head: {radius: 10}\n  crank_l: {radius: 3}\n"
    mech = parse_mechanism(text, "neck.yaml")
    cs = capsule_set(mech)
    heads = [k for k, b in enumerate(cs.body) if mech.body_name(int(b)) == "head"]
    assert len(heads) == 3  # neck, hinge_l, hinge_r: three points, three segments
    pendulum = """linkopt: 1
name: pendulum
bodies: [ground, arm]
ground: ground
joints:
  pivot: {type: revolute, bodies: [ground, arm], at: [0, 0, 0], axis: [0, 0, 1], motor: {}}
end_effector:
  angle: {joint: pivot, range: [-30, 30]}
geometry:
  arm: {radius: 7}
"""
    cs = capsule_set(parse_mechanism(pendulum, "pendulum.yaml"))
    assert len(cs.body) == 1 and cs.radius[0] == pytest.approx(0.007)
    np.testing.assert_array_equal(cs.p0[0], cs.p1[0])  # one joint point: a sphere around it
    # an explicit capsule from a joint to itself: a sphere around it
    one = parse_mechanism(NECK + "geometry:\n  rod_l: {capsules: [[ball_l, ball_l, 4]]}\n", "neck.yaml")
    cs = capsule_set(one)
    np.testing.assert_array_equal(cs.p0[0], cs.p1[0])


@pytest.mark.parametrize("old, new, needle, path, phrase", [
    ("crank_l: {radius: 4}", "crank_l: {radius: -4}", "crank_l: {radius: -4}", "geometry.crank_l.radius",
     "non-negative radius"),
    ("crank_l: {radius: 4}", "crank_x: {radius: 4}", "crank_x: {radius: 4}", "geometry.crank_x",
     "unknown body 'crank_x'"),
    ("[motor_r, [60, -20, 0], 3]", "[motor_q, [60, -20, 0], 3]", "ground:  {radius: 5",
     "geometry.ground.capsules[1][0]", "unknown joint 'motor_q'"),
    ("[motor_r, [60, -20, 0], 3]", "[tip, [60, -20, 0], 3]", "ground:  {radius: 5",
     "geometry.ground.capsules[1][0]", "does not touch body 'ground'"),
    ("[motor_r, [60, -20, 0], 3]", "[motor_r, [60, -20, 0], -3]", "ground:  {radius: 5",
     "geometry.ground.capsules[1][2]", "non-negative radius"),
    ("ignore: [[crank_l, rod_r]]", "ignore: [[rod_r, rod_r]]", "clearance:", "clearance.ignore[0][1]",
     "names 'rod_r' twice"),
    ("ignore: [[crank_l, rod_r]]", "ignore: [[crank_l, rod_q]]", "clearance:", "clearance.ignore[0][1]",
     "unknown body 'rod_q'"),
    ("clearance: {min: 2,", "clearance: {min: -2,", "clearance:", "clearance.min", "non-negative clearance"),
    ("rod_l:   {radius: 3, offset: [0, 0, 8]}", "rod_l:   {offset: [0, 0, 8]}", "rod_l:   {offset",
     "geometry.rod_l", "expected radius"),
    ("load: {force: [0, -20, 0]}", "load: {force: [0, -20, 0], torque: [0, 0, 1]}", "load:", "load",
     "exactly one of force"),
    ("load: {force: [0, -20, 0]}", "load: {force: [0, -20]}", "load:", "load.force", "a force [x, y, z]"),
])
def test_bad_shapes_are_one_error_with_path_and_line(old, new, needle, path, phrase):
    text = SOLID.replace(old, new)
    assert text != SOLID
    err = error(text)
    assert err.path == path, str(err)
    assert err.line == line_of(text, needle), str(err)
    assert phrase in str(err), str(err)
    assert str(err).startswith("solid.yaml:")


def test_clearance_without_geometry_and_bad_efforts():
    err = error(FIVE + "clearance: {min: 2}\n")
    assert err.path == "clearance" and "add a geometry: block" in str(err)
    err = error(FIVE.replace("motor: {range: [-150, 150]}}", "motor: {range: [-150, 150], effort: 0}}", 1))
    assert err.path == "joints.motor_l.motor.effort" and "positive effort (N·m)" in str(err)
    err = error(NECK + "load: {force: [0, 0, -5]}\n")  # the neck's end effector is two joint angles
    assert err.path == "load" and "give point:" in str(err)
    neck = parse_mechanism(NECK + "load: {torque: [0.5, 0, 0]}\n", "neck.yaml")
    assert neck.load.kind == "torque" and neck.body_name(neck.load.body) == "head"


def test_the_command_line_exits_2_naming_file_and_line(tmp_path):
    bad = tmp_path / "solid.yaml"
    text = SOLID.replace("crank_l: {radius: 4}", "crank_l: {radius: -4}")
    bad.write_text(text)
    r = subprocess.run([sys.executable, "-m", "linkopt", "solve", str(bad), "--motors", "motor_l=0"],
                       capture_output=True, text=True)
    assert r.returncode == 2, r.stderr
    assert f"solid.yaml:{line_of(text, 'crank_l: {radius: -4}')}: geometry.crank_l.radius" in r.stderr
    assert "Traceback" not in r.stderr
    good = tmp_path / "good.yaml"
    good.write_text(SOLID)
    r = subprocess.run([sys.executable, "-m", "linkopt", "solve", str(good), "--motors", "motor_l=-10,motor_r=10",
                        "--json"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    assert data["clearance"]["bodies"] == ["crank_l", "ground"]  # the crank crosses the bar at y = 40
    assert data["clearance"]["min"] == pytest.approx(-9.0, abs=1e-9)  # 4 + 5 mm deep
    assert set(data["efforts"]) == {"motor_l", "motor_r"}
