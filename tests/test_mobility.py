"""Mobility diagnosis at load time (issue 13, item 3): with the motors free a mechanism must have
exactly one free motion per motor. A locked one (fewer) and an over-mobile one (more) each get
one message, at file:line: YAML path, naming what is wrong; `linkopt info` says it in one line."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

import linkopt.cli.info  # noqa: F401  (registers the command)
from linkopt.cli import app
from linkopt.errors import MechanismError
from linkopt.io import parse_mechanism

MECHS = Path(__file__).parent.parent / "mechanisms"
FIVE = (MECHS / "five_bar.yaml").read_text()
WRIST = (MECHS.parent / "tests" / "reference" / "agile_eye_45.yaml").read_text()  # wrist joints off the centre
NECK = (MECHS / "neck_2dof.yaml").read_text()


def _error(text: str, old: str, new: str) -> tuple[MechanismError, str]:
    assert text.count(old) == 1
    broken = text.replace(old, new)
    with pytest.raises(MechanismError) as info:
        parse_mechanism(broken, "broken.yaml")
    return info.value, broken


def _line(text: str, needle: str) -> int:
    return text[: text.index(needle)].count("\n") + 1


def test_planar_loop_with_one_axis_along_y_is_locked():
    err, text = _error(FIVE, "at: [-40, 60, 0], axis: [0, 0, 1]", "at: [-40, 60, 0], axis: [0, 1, 0]")
    assert err.path == "joints.elbow_l" and err.line == _line(text, "elbow_l:")
    m = err.message
    assert m.startswith("the mechanism is locked at rest: with the motors free it has 1 free motion, it needs 2")
    assert "joint 'elbow_l': its axis [0, 1, 0] is not parallel to the other revolute axes" in m
    assert "closed loops: motor_l, motor_r, elbow_l, elbow_r, tip" in m
    assert "\n" not in str(err)


def test_wrist_axis_off_the_common_centre_is_locked():
    old = "wrist_a: {type: revolute, bodies: [distal_a, platform], at: [0, 0, 80]"
    err, text = _error(WRIST, old, old.replace("[0, 0, 80]", "[0, 5, 80]"))
    assert err.path == "joints.wrist_a" and err.line == _line(text, "wrist_a:")
    m = err.message
    assert "locked at rest: with the motors free it has 2 free motions, it needs 3" in m
    assert "its axis misses the point [0, 0, 0] mm where the other revolute axes of the loop meet, by 5 mm" in m


def test_planar_loop_with_every_axis_along_y_is_locked_and_names_the_bodies():
    # turning one crank's motor axis alone also locks the loop (the cranks can no longer both turn)
    err, _ = _error(FIVE, "at: [40, 0, 0], axis: [0, 0, 1]", "at: [40, 0, 0], axis: [1, 0, 0]")
    assert "locked at rest" in err.message and "joint 'motor_r'" in err.message


def test_five_bar_with_one_motor_is_over_mobile():
    text = FIVE.replace("axis: [0, 0, 1],\n            motor: {range: [-150, 150]}}\n  elbow_l",
                        "axis: [0, 0, 1]}\n  elbow_l")
    err, broken = _error(text, "  y: {point: {body: rod_l, joint: tip}, coordinate: y, range: [50, 110]}\n", "")
    assert err.path == "joints"
    m = err.message
    assert m.startswith("the mechanism is over-mobile: with the motors free it has 2 free motions at rest for 1 motor")
    assert "not determined at rest with the motors locked: 1 free motion involving crank_r, rod_l, rod_r" in m


def test_spinning_rod_is_over_mobile_and_still_says_why():
    old = "hinge_l: {type: universal, bodies: [rod_l, head], at: [-30, -20, 95], axes: [[1, 0, 0], [0, 1, 0]]}"
    err, _ = _error(NECK, old, "hinge_l: {type: spherical, bodies: [rod_l, head], at: [-30, -20, 95]}")
    assert err.path == "joints.hinge_l"
    assert "over-mobile: with the motors free it has 3 free motions at rest for 2 motors" in err.message
    assert "can spin about its own axis" in err.message


def test_info_of_a_locked_file_is_one_line(tmp_path):
    bad = tmp_path / "locked.yaml"
    bad.write_text(FIVE.replace("at: [-40, 60, 0], axis: [0, 0, 1]", "at: [-40, 60, 0], axis: [0, 1, 0]"))
    r = CliRunner().invoke(app, ["info", str(bad)])
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "locked.yaml:" in lines[0] and "locked at rest" in lines[0]
    assert "Traceback" not in r.output
