"""The mechanism loader: every rule of the format contract gives ONE clear error.

Each broken file starts from a valid example (``mechanisms/five_bar.yaml`` or
``mechanisms/neck_2dof.yaml``) with one thing changed. Every case checks the
exception type, the file, the YAML path, the line of the offending key or item
in the text given, and a key phrase of the message (what was expected / found).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from linkopt.errors import MechanismError
from linkopt.runconfig import Barrier
from linkopt.io import (
    DEFAULT_CONFIG,
    dump_mechanism,
    load_config,
    load_mechanism,
    parse_mechanism,
)

ROOT = Path(__file__).resolve().parents[1]
FIVE = (ROOT / "mechanisms" / "five_bar.yaml").read_text(encoding="utf-8")
NECK = (ROOT / "mechanisms" / "neck_2dof.yaml").read_text(encoding="utf-8")
BASES = {"five": FIVE, "neck": NECK}
FILE = "broken.yaml"
ELBOW_L = "elbow_l: {type: revolute, bodies: [crank_l, rod_l], at: [-40, 60, 0], axis: [0, 0, 1]}"
HINGE_L = "hinge_l: {type: universal, bodies: [rod_l, head], at: [-30, -20, 95], axes: [[1, 0, 0], [0, 1, 0]]}"
HINGE_L_BALL = "hinge_l: {type: spherical, bodies: [rod_l, head], at: [-30, -20, 95]}"


# --------------------------------------------------------------------------- helpers
def edit(text: str, old: str, new: str) -> str:
    """``text`` with the one occurrence of ``old`` replaced by ``new``."""
    assert text.count(old) == 1, f"{old!r} occurs {text.count(old)} times"
    return text.replace(old, new)


def line_of(text: str, needle: str) -> int:
    """The 1-based line of the one occurrence of ``needle`` in ``text``."""
    assert text.count(needle) == 1, f"{needle!r} occurs {text.count(needle)} times"
    return text[: text.index(needle)].count("\n") + 1


def parse_error(text: str, file: str = FILE) -> MechanismError:
    with pytest.raises(MechanismError) as info:
        parse_mechanism(text, file)
    return info.value


def check(err: MechanismError, path: str, line: int | None, *phrases: str, file: str = FILE) -> None:
    assert type(err) is MechanismError
    assert err.file == file
    assert err.path == path, str(err)
    assert err.line == line, str(err)
    for phrase in phrases:
        assert phrase in err.message, f"{phrase!r} not in {err.message!r}"
    # the one-line form the CLI prints: file:line: path: message
    where = file + (f":{line}" if line is not None else "")
    assert str(err) == f"{where}: {path + ': ' if path else ''}{err.message}"
    assert "\n" not in str(err)


# Each case: id, base file, old text, new text, expected path, a text whose
# line (in the broken file) is the expected line, key phrases of the message.
CASES = [
    # ---- not YAML, wrong top level, format version
    ("tab-indent", "five", "  elbow_l:", "\telbow_l:", "", "\telbow_l:", ["not valid YAML"]),
    ("unclosed-flow", "five", "at: [0, 100, 0], axis", "at: [0, 100, 0, axis", "",
     "tip:", ["not valid YAML"]),
    ("missing-name", "five", "name: five-bar\n", "", "", "linkopt: 1", ["missing required key 'name'"]),
    ("missing-ground", "five", "ground: ground\n", "", "", "linkopt: 1", ["missing required key 'ground'"]),
    ("missing-joints-version", "neck", "linkopt: 1\n", "", "", "name: neck-2dof",
     ["missing required key 'linkopt'"]),
    ("version-2", "five", "linkopt: 1", "linkopt: 2", "linkopt", "linkopt: 2",
     ["expected format version 1", "got 2"]),
    ("version-text", "five", "linkopt: 1", "linkopt: '1'", "linkopt", "linkopt: '1'",
     ["expected format version 1", "got '1'"]),
    ("version-true", "five", "linkopt: 1", "linkopt: true", "linkopt", "linkopt: true",
     ["expected format version 1", "got True"]),
    ("name-empty", "five", "name: five-bar", "name: ''", "name", "name: ''", ["expected a non-empty name"]),
    ("name-list", "five", "name: five-bar", "name: [a, b]", "name", "name: [a, b]",
     ["expected a non-empty name", "a list of 2"]),
    # ---- unknown keys, with suggestions
    ("unknown-top-key", "five", "design:\n", "desing:\n", "desing", "desing:",
     ["unknown key 'desing'", "did you mean 'design'?"]),
    ("unknown-joint-key", "five", "at: [0, 100, 0], axis:", "at: [0, 100, 0], axsi:", "joints.tip.axsi", "axsi:",
     ["unknown key 'axsi'", "did you mean 'axis'?"]),
    ("unknown-joint-key-no-hint", "five", "at: [0, 100, 0], axis: [0, 0, 1]}",
     "at: [0, 100, 0], axis: [0, 0, 1], colour: red}", "joints.tip.colour", "colour",
     ["unknown key 'colour'", "expected one of: type, bodies, at, axis, motor"]),
    ("unknown-joint-type", "five", "tip:     {type: revolute", "tip:     {type: revolut", "joints.tip.type",
     "revolut,", ["unknown joint type 'revolut'", "did you mean 'revolute'?"]),
    ("missing-joint-type", "five", "tip:     {type: revolute, ", "tip:     {", "joints.tip", "tip:",
     ["missing required key 'type'", "revolute"]),
    ("missing-joint-axis", "five", "at: [0, 100, 0], axis: [0, 0, 1]}", "at: [0, 100, 0]}", "joints.tip", "tip:",
     ["missing required key 'axis'"]),
    ("missing-universal-axes", "neck", "at: [0, 0, 100], axes: [[1, 0, 0], [0, 1, 0]]}", "at: [0, 0, 100]}",
     "joints.neck", "neck:", ["missing required key 'axes'"]),
    ("axis-on-spherical", "neck", "ball_l:  {type: spherical, bodies: [crank_l, rod_l], at: [-30, -20, 20]}",
     "ball_l:  {type: spherical, bodies: [crank_l, rod_l], at: [-30, -20, 20], axis: [1, 0, 0]}",
     "joints.ball_l.axis", "ball_l:", ["unknown key 'axis'", "did you mean 'axes'?"]),
    ("unknown-units-key", "five", "units: {length: mm, angle: deg}", "units: {length: mm, angel: deg}",
     "units.angel", "units:", ["unknown key 'angel'", "did you mean 'angle'?"]),
    # ---- duplicate names
    ("duplicate-joint", "five", "  elbow_r:", "  elbow_l:", "joints.elbow_l",
     "elbow_l: {type: revolute, bodies: [crank_r",
     ["duplicate key 'elbow_l'", "first given on line 17"]),
    ("duplicate-joint-key", "five", "at: [0, 100, 0], axis: [0, 0, 1]}",
     "at: [0, 100, 0], axis: [0, 0, 1], at: [0, 0, 0]}",
     "joints.tip.at", "tip:", ["duplicate key 'at'", "first given on line 19"]),
    ("duplicate-top-key", "five", "ground: ground\n", "ground: ground\nname: again\n", "name", "name: again",
     ["duplicate key 'name'", "first given on line 2"]),
    ("duplicate-ee", "neck", "  roll: ", "  pitch:", "end_effector.pitch", "pitch: {joint: neck, angle: 1",
     ["duplicate key 'pitch'"]),
    ("duplicate-body", "five", "bodies: [ground, crank_l, crank_r, rod_l, rod_r]",
     "bodies: [ground, crank_l, crank_r, rod_l, rod_l]", "bodies[4]", "bodies: [ground, crank_l, crank_r",
     ["duplicate body name 'rod_l'", "bodies[3]"]),
    ("duplicate-body-block", "five", "bodies: [ground, crank_l, crank_r, rod_l, rod_r]",
     "bodies:\n  - ground\n  - crank_l\n  - crank_r\n  - rod_l\n  - crank_l\n  - rod_r",
     "bodies[4]", "  - crank_l\n  - rod_r",
     ["duplicate body name 'crank_l'", "bodies[1]"]),
    # ---- bodies and ground
    ("bodies-not-list", "five", "bodies: [ground, crank_l, crank_r, rod_l, rod_r]", "bodies: ground", "bodies",
     "bodies: ground", ["expected a list of body names", "'ground'"]),
    ("body-not-name", "five", "bodies: [ground, crank_l, crank_r, rod_l, rod_r]",
     "bodies: [ground, crank_l, crank_r, rod_l, rod_r, 7]", "bodies[5]", "bodies: [ground, crank_l, crank_r",
     ["expected a body name", "7"]),
    ("unknown-body", "five", "bodies: [crank_l, rod_l]", "bodies: [crank_l, rodl]", "joints.elbow_l.bodies[1]",
     "elbow_l:", ["unknown body 'rodl'", "did you mean 'rod_l'?"]),
    ("unknown-body-a", "neck", "bodies: [crank_r, rod_r]", "bodies: [crank, rod_r]", "joints.ball_r.bodies[0]",
     "ball_r:", ["unknown body 'crank'"]),
    ("same-body-twice", "five", "bodies: [crank_l, rod_l]", "bodies: [crank_l, crank_l]",
     "joints.elbow_l.bodies[1]", "elbow_l:", ["two distinct bodies", "'crank_l'"]),
    ("three-bodies", "five", "bodies: [crank_l, rod_l]", "bodies: [crank_l, rod_l, rod_r]",
     "joints.elbow_l.bodies", "elbow_l:", ["expected two bodies [A, B]", "a list of 3"]),
    ("ground-not-in-bodies", "five", "ground: ground", "ground: base", "ground", "ground: base",
     ["unknown body 'base'", "ground, crank_l"]),
    ("body-not-connected", "five", "bodies: [ground, crank_l, crank_r, rod_l, rod_r]",
     "bodies: [ground, crank_l, crank_r, rod_l, rod_r, tool]", "bodies[5]", "bodies: [ground, crank_l, crank_r",
     ["body 'tool' is not connected to the ground 'ground'"]),
    # ---- axes and vectors
    ("zero-axis", "five", "at: [-40, 60, 0], axis: [0, 0, 1]", "at: [-40, 60, 0], axis: [0, 0, 0]",
     "joints.elbow_l.axis", "elbow_l:", ["nonzero axis", "[0, 0, 0]"]),
    ("universal-not-perpendicular", "neck", "at: [0, 0, 100], axes: [[1, 0, 0], [0, 1, 0]]",
     "at: [0, 0, 100], axes: [[1, 0, 0], [1, 1, 0]]", "joints.neck.axes", "neck:",
     ["must be perpendicular", "45 degrees"]),
    ("universal-one-axis", "neck", "at: [0, 0, 100], axes: [[1, 0, 0], [0, 1, 0]]",
     "at: [0, 0, 100], axes: [[1, 0, 0]]", "joints.neck.axes", "neck:", ["expected two axes [a0, a1]", "a list of 1"]),
    ("universal-zero-axis", "neck", "at: [0, 0, 100], axes: [[1, 0, 0], [0, 1, 0]]",
     "at: [0, 0, 100], axes: [[1, 0, 0], [0, 0, 0]]", "joints.neck.axes[1]", "neck:", ["nonzero axis"]),
    ("spherical-not-orthonormal", "neck", "ball_l:  {type: spherical, bodies: [crank_l, rod_l], at: [-30, -20, 20]}",
     "ball_l:  {type: spherical, bodies: [crank_l, rod_l], at: [-30, -20, 20],\n"
     "           axes: [[1, 0, 0], [0, 1, 0], [0, 1, 1]]}",
     "joints.ball_l.axes", "axes: [[1, 0, 0], [0, 1, 0], [0, 1, 1]]", ["orthonormal", "axes 1 and 2", "45 degrees"]),
    ("spherical-two-axes", "neck", "ball_l:  {type: spherical, bodies: [crank_l, rod_l], at: [-30, -20, 20]}",
     "ball_l:  {type: spherical, bodies: [crank_l, rod_l], at: [-30, -20, 20], axes: [[1, 0, 0], [0, 1, 0]]}",
     "joints.ball_l.axes", "ball_l:", ["expected three axes", "a list of 2"]),
    ("at-too-short", "five", "at: [-40, 60, 0]", "at: [-40, 60]", "joints.elbow_l.at", "elbow_l:",
     ["expected a list of 3 numbers [x, y, z]", "a list of 2"]),
    ("axis-too-long", "five", "at: [-40, 60, 0], axis: [0, 0, 1]", "at: [-40, 60, 0], axis: [0, 0, 1, 0]",
     "joints.elbow_l.axis", "elbow_l:", ["expected an axis [x, y, z]", "a list of 4"]),
    ("at-scalar", "five", "at: [-40, 60, 0]", "at: -40", "joints.elbow_l.at", "elbow_l:",
     ["expected a list of 3 numbers", "got -40"]),
    ("at-text", "five", "at: [-40, 60, 0]", "at: [-40, sixty, 0]", "joints.elbow_l.at[1]", "elbow_l:",
     ["expected a number", "'sixty'"]),
    ("at-bool", "five", "at: [-40, 60, 0]", "at: [-40, 60, true]", "joints.elbow_l.at[2]", "elbow_l:",
     ["expected a number", "True"]),
    ("at-nan", "five", "at: [-40, 60, 0]", "at: [-40, .nan, 0]", "joints.elbow_l.at[1]", "elbow_l:",
     ["expected a number", "nan"]),
    ("at-huge-int", "five", "at: [-40, 60, 0]", "at: [-40, 6" + "0" * 400 + ", 0]", "joints.elbow_l.at[1]",
     "elbow_l:", ["expected a number"]),
    ("axis-text-block", "five", ELBOW_L,
     "elbow_l:\n    type: revolute\n    bodies: [crank_l, rod_l]\n    at: [-40, 60, 0]\n"
     "    axis:\n      - 0\n      - 0\n      - one",
     "joints.elbow_l.axis[2]", "- one", ["expected a number", "'one'"]),
    ("bodies-block-unknown", "five", ELBOW_L,
     "elbow_l:\n    type: revolute\n    bodies:\n      - crank_l\n      - rod_k\n    at: [-40, 60, 0]\n"
     "    axis: [0, 0, 1]",
     "joints.elbow_l.bodies[1]", "- rod_k", ["unknown body 'rod_k'", "did you mean"]),
    ("range-text", "five", "coordinate: x, range: [-30, 30]", "coordinate: x, range: [low, 30]",
     "end_effector.x.range[0]", "x: {point", ["expected a number", "'low'"]),
    # ---- motors
    ("motor-on-universal", "neck", "axes: [[1, 0, 0], [0, 1, 0]]}\n  motor_l",
     "axes: [[1, 0, 0], [0, 1, 0]], motor: {}}\n  motor_l", "joints.neck.motor", "neck:",
     ["a motor can only be a revolute or prismatic joint, not universal"]),
    ("motor-on-spherical", "neck", "at: [-30, -20, 20]}", "at: [-30, -20, 20], motor: {}}", "joints.ball_l.motor",
     "ball_l:", ["not spherical"]),
    ("motor-on-cylindrical", "five", "motor_l: {type: revolute", "motor_l: {type: cylindrical",
     "joints.motor_l.motor", "motor: {range: [-150, 150]}}\n  motor_r", ["not cylindrical"]),
    ("motor-on-fixed", "five", "motor_l: {type: revolute", "motor_l: {type: fixed",
     "joints.motor_l.motor", "motor: {range: [-150, 150]}}\n  motor_r", ["not fixed"]),
    ("motor-not-mapping", "five", "{range: [-150, 150]}}\n  motor_r", "yes}\n  motor_r", "joints.motor_l.motor",
     "motor: yes", ["expected a mapping {} or {range: [lo, hi]}"]),
    ("motor-unknown-key", "five", "{range: [-150, 150]}}\n  motor_r", "{rang: [-150, 150]}}\n  motor_r",
     "joints.motor_l.motor.rang", "motor: {rang:", ["did you mean 'range'?"]),
    ("too-few-ee", "five", "  y: {point: {body: rod_l, joint: tip}, coordinate: y, range: [50, 110]}\n", "",
     "end_effector", "end_effector:", ["as many end-effector variables as motors", "1 variable,", "2 motors",
                                       "motor_l, motor_r"]),
    ("too-few-motors", "neck", ",\n            motor: {range: [-90, 90]}}\n  ball_l", "}\n  ball_l",
     "end_effector", "end_effector:", ["as many end-effector variables as motors", "2 variables", "1 motor ",
                                       "(motor_l)"]),
    # ---- ranges and bounds
    ("motor-range-reversed", "five", "axis: [0, 0, 1],\n            motor: {range: [-150, 150]}}\n  motor_r",
     "axis: [0, 0, 1],\n            motor: {range: [150, -150]}}\n  motor_r", "joints.motor_l.motor.range",
     "range: [150, -150]", ["expected lo < hi", "[150, -150]"]),
    ("motor-range-short", "neck", "axis: [1, 0, 0],\n            motor: {range: [-90, 90]}}\n  motor_r",
     "axis: [1, 0, 0],\n            motor: {range: [90]}}\n  motor_r", "joints.motor_l.motor.range",
     "range: [90]", ["expected a range [lo, hi]", "a list of 1"]),
    ("ee-range-empty", "five", "coordinate: x, range: [-30, 30]", "coordinate: x, range: [30, 30]",
     "end_effector.x.range", "x: {point", ["expected lo < hi", "[30, 30]"]),
    ("ee-angle-range-reversed", "neck", "range: [-20, 20]", "range: [20, -20]", "end_effector.roll.range",
     "roll:", ["expected lo < hi"]),
    ("bounds-reversed", "five", "bounds: [15, 80]", "bounds: [80, 15]", "design.half_base.bounds",
     "half_base:", ["expected lo < hi", "[80, 15]"]),
    ("bounds-miss-value", "five", "value: 40, bounds: [15, 80]", "value: 90, bounds: [15, 80]",
     "design.half_base.bounds", "half_base:", ["bounds [15, 80] must contain the value 90"]),
    ("bounds-missing", "five", "value: 100, bounds: [60, 160], ", "value: 100, ", "design.tip_y", "tip_y:",
     ["missing required key 'bounds'"]),
    ("value-text", "five", "value: 100, bounds", "value: high, bounds", "design.tip_y.value", "tip_y:",
     ["expected a number", "'high'"]),
    # ---- units
    ("unknown-length-unit", "five", "length: mm", "length: inch", "units.length", "units:",
     ["expected a length unit m, cm or mm", "got 'inch'"]),
    ("unknown-angle-unit", "five", "angle: deg", "angle: grad", "units.angle", "units:",
     ["expected an angle unit deg or rad", "got 'grad'"]),
    ("length-unit-list", "five", "length: mm", "length: [mm]", "units.length", "units:",
     ["expected a length unit", "got a list of 1"]),
    ("units-not-mapping", "five", "units: {length: mm, angle: deg}", "units: mm", "units", "units:",
     ["expected a mapping {length: mm, angle: deg}", "'mm'"]),
    # ---- design moves
    ("move-unknown-joint", "five", "{joint: tip, field: at.y}", "{joint: tipp, field: at.y}",
     "design.tip_y.moves[0].joint", "tip_y:", ["unknown joint 'tipp'", "did you mean 'tip'?"]),
    ("move-unknown-field", "five", "{joint: tip, field: at.y}", "{joint: tip, field: at.w}",
     "design.tip_y.moves[0].field", "tip_y:", ["unknown field 'at.w'", "at.x, at.y, at.z, axis.rx"]),
    ("move-missing-field", "five", "{joint: tip, field: at.y}", "{joint: tip}", "design.tip_y.moves[0]", "tip_y:",
     ["missing required key 'field'"]),
    ("move-joint-and-point", "five", "{joint: tip, field: at.y}", "{joint: tip, point: x, field: at.y}",
     "design.tip_y.moves[0]", "tip_y:", ["exactly one of 'joint' or 'point'"]),
    ("move-second-item", "five", "{joint: elbow_r, field: at.y}", "{joint: elbow_r, field: at.yy}",
     "design.elbow_y.moves[1].field", "moves: [{joint: elbow_l, field: at.y}", ["unknown field 'at.yy'"]),
    ("move-point-by-joint", "five", "{joint: tip, field: at.y}", "{point: x, field: at.y}",
     "design.tip_y.moves[0].point", "tip_y:", ["'x' is not a point given with 'at'", "moves with that joint"]),
    ("move-point-on-angle", "neck", "{joint: motor_l, field: at.y}", "{point: pitch, field: at.y}",
     "design.motor_y.moves[0].point", "moves: [{point: pitch", ["'pitch' is a joint angle, not a point"]),
    ("move-unknown-point", "five", "{joint: tip, field: at.y}", "{point: z, field: at.y}",
     "design.tip_y.moves[0].point", "tip_y:", ["unknown end-effector variable 'z'", "x, y"]),
    ("moves-empty", "five", "moves: [{joint: tip, field: at.y}]", "moves: []", "design.tip_y.moves", "tip_y:",
     ["expected a non-empty list of moves", "got an empty list"]),
    ("move-scale-text", "five", "{joint: tip, field: at.y}", "{joint: tip, field: at.y, scale: double}",
     "design.tip_y.moves[0].scale", "tip_y:", ["expected a number", "'double'"]),
    # ---- end-effector variables
    ("ee-joint-not-touching", "five", "x: {point: {body: rod_l, joint: tip}",
     "x: {point: {body: rod_l, joint: elbow_r}",
     "end_effector.x.point.joint", "x: {point", ["joint 'elbow_r' does not touch body 'rod_l'",
                                                "connects 'crank_r' and 'rod_r'"]),
    ("ee-unknown-coordinate", "five", "coordinate: x,", "coordinate: w,", "end_effector.x.coordinate", "x: {point",
     ["expected x, y or z", "'w'"]),
    ("ee-point-unknown-body", "five", "x: {point: {body: rod_l", "x: {point: {body: rodl",
     "end_effector.x.point.body", "x: {point", ["unknown body 'rodl'", "did you mean 'rod_l'?"]),
    ("ee-point-at-and-joint", "five", "x: {point: {body: rod_l, joint: tip}",
     "x: {point: {body: rod_l, joint: tip, at: [0, 100, 0]}",
     "end_effector.x.point", "x: {point", ["exactly one of 'at' or 'joint'"]),
    ("ee-point-on-ground", "five", "x: {point: {body: rod_l, joint: tip}", "x: {point: {body: ground, at: [0, 100, 0]}",
     "end_effector.x.point.body", "x: {point", ["on the ground never moves", "expected a moving body"]),
    ("ee-angle-out-of-range", "neck", "roll:  {joint: neck, angle: 1", "roll:  {joint: neck, angle: 2",
     "end_effector.roll.angle", "roll:", ["a universal joint has angles 0, 1; got 2"]),
    ("ee-angle-revolute", "neck", "pitch: {joint: neck, angle: 0", "pitch: {joint: motor_l, angle: 1",
     "end_effector.pitch.angle", "pitch:", ["a revolute joint has angle 0; got 1"]),
    ("ee-angle-text", "neck", "roll:  {joint: neck, angle: 1", "roll:  {joint: neck, angle: one",
     "end_effector.roll.angle", "roll:", ["got 'one'"]),
    ("ee-unknown-joint", "neck", "roll:  {joint: neck,", "roll:  {joint: nekc,", "end_effector.roll.joint",
     "roll:", ["unknown joint 'nekc'", "did you mean 'neck'?"]),
    ("ee-neither", "neck", "roll:  {joint: neck, angle: 1,", "roll:  {", "end_effector.roll", "roll:",
     ["expected 'point' (a point coordinate), 'joint' (a joint angle) or 'body' with 'rotation'"]),
    ("ee-unknown-key", "neck", "roll:  {joint: neck, angle: 1,", "roll:  {joint: neck, angel: 1,",
     "end_effector.roll.angel", "roll:", ["did you mean 'angle'?"]),
    ("ee-name-not-text", "neck", "  roll:  {joint", "  7:  {joint", "end_effector.7", "7:",
     ["expected a variable name (text), got 7"]),
    ("design-name-not-text", "five", "  tip_y:     {", "  2.5:     {", "design.2.5", "2.5:",
     ["expected a parameter name (text), got 2.5"]),
    ("joint-name-not-text", "five", "  tip:     {", "  true:     {", "joints.True", "true:",
     ["expected a joint name (text), got True"]),
    ("ee-missing-range", "five", "coordinate: x, range: [-30, 30]}", "coordinate: x}", "end_effector.x",
     "x: {point", ["missing required key 'range'"]),
    # ---- singularity thresholds
    ("sing-negative-length", "five", "design:\n", "singularity: {reference_length: -5}\ndesign:\n",
     "singularity.reference_length", "singularity:", ["expected a positive length", "-5"]),
    ("sing-alpha-text", "five", "design:\n", "singularity: {alpha_minus: high}\ndesign:\n",
     "singularity.alpha_minus", "singularity:", ["expected a positive number", "'high'"]),
    ("sing-alpha-zero", "five", "design:\n", "singularity: {alpha_minus: 0}\ndesign:\n",
     "singularity.alpha_minus", "singularity:", ["expected a positive number", "got 0"]),
    ("sing-unknown-key", "five", "design:\n", "singularity:\n  alpha: 3\ndesign:\n",
     "singularity.alpha", "  alpha: 3", ["unknown key 'alpha'", "did you mean 'alpha_minus'?"]),
    ("sing-not-mapping", "five", "design:\n", "singularity: 3\ndesign:\n", "singularity", "singularity:",
     ["expected {reference_length: L, alpha_minus: a}", "got 3"]),
    # ---- config block
    ("config-unknown-key", "five", "design:\n", "config:\n  optimizer: {particels: 10}\ndesign:\n",
     "config.optimizer.particels", "optimizer: {particels", ["unknown key 'particels'", "did you mean 'particles'?"]),
    ("config-unknown-section", "five", "design:\n", "config:\n  optimiser: {particles: 10}\ndesign:\n",
     "config.optimiser", "optimiser:", ["did you mean 'optimizer'?"]),
    ("config-int-text", "five", "design:\n", "config:\n  optimizer:\n    particles: many\ndesign:\n",
     "config.optimizer.particles", "particles: many", ["expected a whole number", "'many'"]),
    ("config-int-float", "five", "design:\n", "config:\n  optimizer:\n    iterations: 2.5\ndesign:\n",
     "config.optimizer.iterations", "iterations: 2.5", ["expected a whole number", "2.5"]),
    ("config-number-text", "five", "design:\n", "config:\n  sampling:\n    barrier: {epsilon: small}\ndesign:\n",
     "config.sampling.barrier.epsilon", "barrier:", ["expected a number", "'small'"]),
    ("config-list-length", "five", "design:\n", "config:\n  optimizer: {inertia: [0.9]}\ndesign:\n",
     "config.optimizer.inertia", "optimizer:", ["expected a list of 2 numbers", "a list of 1"]),
    ("config-section-scalar", "five", "design:\n", "config:\n  sampling: 3\ndesign:\n",
     "config.sampling", "sampling: 3", ["expected a configuration mapping", "got 3"]),
    ("config-not-mapping", "five", "design:\n", "config: [1, 2]\ndesign:\n", "config", "config:",
     ["expected a configuration mapping", "a list of 2"]),
]


@pytest.mark.parametrize("base,old,new,path,line_text,phrases",
                         [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_broken_file(base, old, new, path, line_text, phrases):
    text = edit(BASES[base], old, new)
    err = parse_error(text)
    check(err, path, line_of(text, line_text), *phrases)


# --------------------------------------------------------------------------- whole-document cases
@pytest.mark.parametrize("text,found", [
    ("- linkopt: 1\n- name: x\n", "a list of 2"),
    ("just some words\n", "'just some words'"),
    ("", "nothing"),
    ("# only a comment\n", "nothing"),
    ("42\n", "42"),
], ids=["list", "scalar", "empty", "comment", "number"])
def test_top_level_not_a_mapping(text, found):
    err = parse_error(text)
    check(err, "", 1, "expected a mapping at the top level", f"got {found}")


def test_not_yaml_at_all():
    err = parse_error("linkopt: 1\nname: x\nbodies: [a, b\nground: a\n")
    assert err.path == "" and err.line is not None and 3 <= err.line <= 4
    assert "not valid YAML" in err.message


def test_yaml_python_tag_is_refused():
    text = edit(FIVE, "name: five-bar", "name: !!python/object/apply:os.getcwd []")
    err = parse_error(text)
    check(err, "", line_of(text, "name: !!python"), "not valid YAML")


@pytest.mark.parametrize("value", ["!!binary 'not base64!'", "!!int 12x"])  # a date is its text (issue 23)
def test_yaml_scalar_that_cannot_be_converted(value):
    text = edit(FIVE, "name: five-bar", f"name: {value}")
    err = parse_error(text)
    assert err.path == "" and "not valid YAML" in err.message
    assert err.line in (None, line_of(text, "name: "))


def test_mapping_key_not_a_name():
    text = edit(FIVE, "  tip:     {", "  [a, b]: {")
    err = parse_error(text)
    check(err, "joints", line_of(text, "[a, b]:"), "mapping keys must be plain names")


def test_deeply_nested_yaml_is_an_error_not_a_crash():
    err = parse_error("linkopt: 1\nname: " + "[" * 5000 + "]" * 5000 + "\n")
    assert type(err) is MechanismError and err.file == FILE


def test_missing_required_key_in_neck_joint_lists_types():
    text = edit(NECK, "hinge_r: {type: universal, ", "hinge_r: {")
    err = parse_error(text)
    check(err, "joints.hinge_r", line_of(text, "hinge_r:"), "missing required key 'type'", "universal")


# --------------------------------------------------------------------------- determinedness at rest
def test_neck_with_spherical_hinge_spins():
    text = edit(NECK, HINGE_L, HINGE_L_BALL)
    err = parse_error(text)
    check(err, "joints.hinge_l", line_of(text, "hinge_l:"),
          "not determined at rest", "1 free motion ", "rod_l", "spin about its own axis",
          "ball_l", "hinge_l", "universal joint")


def test_neck_without_a_hinge_has_too_few_constraints():
    # rod_l then hangs from its ball joint (3 free rotations) and the head, held by
    # one rod only, can still turn (1 more)
    text = edit(NECK, "  " + HINGE_L + "\n", "")
    text = text.split("design:")[0]  # its design moves name hinge_l
    err = parse_error(text)
    check(err, "joints", line_of(text, "joints:"), "not determined at rest", "with the motors locked",
          "4 free motions", "too few constraints", "26 constraint rows for 30 unknowns", "rod_l", "head")


def test_end_effector_that_does_not_fix_the_mechanism():
    # x and x: the backward kinematics (end effector held, motors free) is not determined
    text = edit(FIVE, "coordinate: y, range: [50, 110]", "coordinate: x, range: [-30, 30]")
    err = parse_error(text)
    check(err, "end_effector", line_of(text, "end_effector:"),
          "not determined at rest with the end effector held", "1 free motion ")


def test_no_motors_and_no_end_effector():
    motor = ",\n            motor: {range: [-150, 150]}}\n"
    text = edit(FIVE, motor + "  motor_r", "}\n  motor_r")
    text = edit(text, motor + "  elbow_l", "}\n  elbow_l")
    text = text.split("end_effector:")[0] + "end_effector: {}\n"
    err = parse_error(text)
    assert type(err) is MechanismError and "not determined at rest" in err.message
    assert "2 free motions" in err.message


def test_rank_check_can_be_skipped():
    text = edit(NECK, HINGE_L, HINGE_L_BALL)
    mech = parse_mechanism(text, FILE, check_rank=False)
    assert mech.joints[mech.joint_index("hinge_l")].type == "spherical"


# --------------------------------------------------------------------------- files
def test_load_mechanism_missing_file(tmp_path):
    path = tmp_path / "nope.yaml"
    with pytest.raises(MechanismError) as info:
        load_mechanism(path)
    check(info.value, "", None, "no such file", file=str(path))


def test_load_mechanism_directory(tmp_path):
    with pytest.raises(MechanismError) as info:
        load_mechanism(tmp_path)
    check(info.value, "", None, "cannot read the file", file=str(tmp_path))


def test_load_mechanism_binary_file(tmp_path):
    path = tmp_path / "mech.yaml"
    path.write_bytes(b"\xff\xfe\x00\x81linkopt: 1\n")
    with pytest.raises(MechanismError) as info:
        load_mechanism(path)
    check(info.value, "", None, "cannot read the file", file=str(path))


def test_load_mechanism_names_the_file(tmp_path):
    path = tmp_path / "five.yaml"
    path.write_text(edit(FIVE, "length: mm", "length: inch"), encoding="utf-8")
    with pytest.raises(MechanismError) as info:
        load_mechanism(path)
    check(info.value, "units.length", 9, "got 'inch'", file=str(path))
    assert str(info.value).startswith(f"{path}:9: units.length: ")


def test_load_config_default_file():
    assert load_config(ROOT / "configs" / "default.yaml") == DEFAULT_CONFIG
    assert load_config(None) == DEFAULT_CONFIG


def test_load_config_overrides(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("optimizer:\n  particles: 8\nsampling:\n  barrier: {epsilon: 0.05}\n", encoding="utf-8")
    cfg = load_config(path)
    assert cfg.optimizer.particles == 8 and cfg.optimizer.iterations == 100
    assert cfg.sampling.barrier == Barrier(m=0.1, M=5.0, epsilon=0.05)


@pytest.mark.parametrize("text,path,line,phrases", [
    ("optimizer:\n  particles: 8\n  iteratons: 5\n", "optimizer.iteratons", 3,
     ["unknown key 'iteratons'", "did you mean 'iterations'?"]),
    ("sampling:\n  per_dimension: three\n", "sampling.per_dimension", 2, ["expected a whole number", "'three'"]),
    ("sampling:\n  alpha_factor: [2]\n", "sampling.alpha_factor", 2, ["expected a number", "a list of 1"]),
    ("optimizer:\n  inertia: [0.9, x]\n", "optimizer.inertia[1]", 2, ["expected a number", "'x'"]),
    ("- optimizer\n", "", 1, ["expected a configuration mapping", "a list of 1"]),
    ("optimizer: {particles: 3\n", "", 2, ["not valid YAML"]),
    ("optimizer:\n  seed: 1\n  seed: 2\n", "optimizer.seed", 3, ["duplicate key 'seed'", "first given on line 2"]),
], ids=["unknown-key", "int-text", "number-list", "list-item", "not-mapping", "not-yaml", "duplicate"])
def test_load_config_bad_file(tmp_path, text, path, line, phrases):
    file = tmp_path / "bad_config.yaml"
    file.write_text(text, encoding="utf-8")
    with pytest.raises(MechanismError) as info:
        load_config(file)
    check(info.value, path, line, *phrases, file=str(file))


def test_load_config_missing_file(tmp_path):
    path = tmp_path / "none.yaml"
    with pytest.raises(MechanismError) as info:
        load_config(path)
    check(info.value, "", None, "cannot read the configuration", "No such file", file=str(path))


def test_load_config_binary_file(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_bytes(b"\xff\xfe\x00\x81optimizer: {}\n")
    with pytest.raises(MechanismError) as info:
        load_config(path)
    check(info.value, "", None, "cannot read the configuration", file=str(path))


def test_empty_config_file_is_the_defaults(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("# nothing\n", encoding="utf-8")
    assert load_config(path) == DEFAULT_CONFIG


# --------------------------------------------------------------------------- robustness
ODD_VALUES = ("[]", "{}", "null", "0", "-1", "zz", "[1, 2]")
JOINT_TYPES = ("revolute", "prismatic", "cylindrical", "universal", "spherical", "fixed")


def _mutations(text: str):
    """Every line deleted, every scalar token replaced by odd values, every joint type swapped."""
    lines = text.splitlines(keepends=True)
    for i in range(len(lines)):
        yield "".join(lines[:i] + lines[i + 1:])
    tokens = re.finditer(r"(?<=[\[{:, ])(-?[\w.]+)(?=[\],}\n])", text)
    for n, m in enumerate(tokens):
        for k in range(3):  # three of the odd values per token, in turn
            yield text[: m.start()] + ODD_VALUES[(3 * n + k) % len(ODD_VALUES)] + text[m.end():]
    for m in re.finditer(r"type: (\w+)", text):
        for jtype in JOINT_TYPES:
            yield text[: m.start(1)] + jtype + text[m.end(1):]


@pytest.mark.slow
@pytest.mark.parametrize("base", ["five", "neck"])
def test_every_mutation_loads_or_gives_one_mechanism_error(base):
    n = 0
    for text in _mutations(BASES[base]):
        n += 1
        try:
            parse_mechanism(text, FILE)
        except MechanismError as err:
            assert err.file == FILE and err.message and "\n" not in str(err)
            assert isinstance(err.path, str)
            assert err.line is None or 1 <= err.line <= text.count("\n") + 1
    assert n > 300


# --------------------------------------------------------------------------- valid files and round trips
FIVE_SI = """\
linkopt: 1
name: five-bar-si
units: {length: m, angle: rad}
bodies: [ground, crank_l, crank_r, rod_l, rod_r]
ground: ground
joints:
  motor_l: {type: revolute, bodies: [ground, crank_l], at: [-0.04, 0, 0], axis: [0, 0, 1],
            motor: {range: [-2.5, 2.5]}}
  motor_r: {type: revolute, bodies: [ground, crank_r], at: [0.04, 0, 0], axis: [0, 0, 1], motor: {}}
  elbow_l: {type: revolute, bodies: [crank_l, rod_l], at: [-0.04, 0.06, 0], axis: [0, 0, 1]}
  elbow_r: {type: revolute, bodies: [crank_r, rod_r], at: [0.04, 0.06, 0], axis: [0, 0, 1]}
  tip:     {type: revolute, bodies: [rod_l, rod_r], at: [0, 0.1, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: rod_l, joint: tip}, coordinate: x, range: [-0.03, 0.03]}
  y: {point: {body: rod_r, at: [0, 0.1, 0]}, coordinate: y, range: [0.05, 0.11]}
design:
  half_base: {value: 0.04, bounds: [0.015, 0.08],
              moves: [{joint: motor_l, field: at.x, scale: -1}, {joint: motor_r, field: at.x}]}
  tilt:      {value: 0, bounds: [-0.1, 0.1], moves: [{joint: elbow_l, field: axis.rx, scale: 0.5}]}
  y_pt:      {value: 0.1, bounds: [0.06, 0.16], moves: [{point: y, field: at.y}]}
singularity: {reference_length: 0.2, alpha_minus: 12.5}
config: {optimizer: {particles: 8, inertia: [0.8, 0.3]}, sampling: {barrier: {epsilon: 0.05}}}
"""


def test_example_files_load():
    five = load_mechanism(ROOT / "mechanisms" / "five_bar.yaml")
    assert five.name == "five-bar" and five.ground == "ground"
    assert five.bodies == ("crank_l", "crank_r", "rod_l", "rod_r")
    assert [m.name for m in five.motors] == ["motor_l", "motor_r"]
    assert [v.name for v in five.end_effector] == ["x", "y"]
    assert [p.name for p in five.design] == ["half_base", "elbow_y", "tip_y"]
    np.testing.assert_allclose(five.joints[0].at, [-0.04, 0, 0])
    np.testing.assert_allclose(five.motors[0].range, np.radians([-150, 150]))
    np.testing.assert_allclose(five.end_effector[1].range, [0.05, 0.11])
    neck = load_mechanism(ROOT / "mechanisms" / "neck_2dof.yaml")
    assert neck.name == "neck-2dof" and len(neck.joints) == 7
    assert [m.name for m in neck.motors] == ["motor_l", "motor_r"]
    assert neck.joints[0].type == "universal"
    np.testing.assert_allclose(neck.joints[0].axes, np.eye(3)[:2])
    np.testing.assert_allclose(neck.joints[3].axes, np.eye(3))
    np.testing.assert_allclose(neck.end_effector[1].range, np.radians([-20, 20]))
    si = parse_mechanism(FIVE_SI, "si.yaml")
    assert si.units.length == "m" and si.units.angle == "rad"
    assert si.config["optimizer"]["particles"] == 8
    np.testing.assert_allclose(si.joints[2].at, five.joints[2].at)


def test_units_are_converted_to_si():
    cm = parse_mechanism(edit(FIVE, "length: mm", "length: cm"), FILE)
    mm = parse_mechanism(FIVE, FILE)
    for a, b in zip(cm.joints, mm.joints):
        np.testing.assert_allclose(a.at, 10 * b.at)
    rad = parse_mechanism(edit(NECK, "angle: deg", "angle: rad").replace("range: [-90, 90]", "range: [-1.5, 1.5]"),
                          FILE)
    np.testing.assert_allclose(rad.motors[0].range, [-1.5, 1.5])


def _same(a, b):
    assert a.name == b.name and a.ground == b.ground and a.bodies == b.bodies
    assert a.units == b.units and a.description == b.description
    assert len(a.joints) == len(b.joints)
    for ja, jb in zip(a.joints, b.joints):
        assert (ja.name, ja.type, ja.body_a, ja.body_b) == (jb.name, jb.type, jb.body_a, jb.body_b)
        np.testing.assert_allclose(ja.at, jb.at, rtol=1e-11, atol=1e-15)
        np.testing.assert_allclose(ja.axes, jb.axes, rtol=1e-11, atol=1e-15)
    assert [(m.name, m.joint, m.kind) for m in a.motors] == [(m.name, m.joint, m.kind) for m in b.motors]
    for ma, mb in zip(a.motors, b.motors):
        assert (ma.range is None) == (mb.range is None)
        if ma.range is not None:
            np.testing.assert_allclose(ma.range, mb.range, rtol=1e-11)
    assert len(a.end_effector) == len(b.end_effector)
    for va, vb in zip(a.end_effector, b.end_effector):
        assert (va.name, va.kind, va.body, va.joint, va.coordinate, va.angle, va.is_length) == \
               (vb.name, vb.kind, vb.body, vb.joint, vb.coordinate, vb.angle, vb.is_length)
        np.testing.assert_allclose(va.range, vb.range, rtol=1e-11)
        assert (va.at is None) == (vb.at is None)
        if va.at is not None:
            np.testing.assert_allclose(va.at, vb.at, rtol=1e-11, atol=1e-15)
    assert a.design == b.design
    assert a.reference_length_given == b.reference_length_given
    assert a.reference_length == pytest.approx(b.reference_length, rel=1e-11)
    assert a.alpha_minus == b.alpha_minus
    assert dict(a.config) == dict(b.config)


@pytest.mark.parametrize("name", ["five", "neck", "five_si"])
def test_dump_parse_round_trip(name):
    text = {"five": FIVE, "neck": NECK, "five_si": FIVE_SI}[name]
    mech = parse_mechanism(text, "a.yaml")
    dumped = dump_mechanism(mech, header="written by a test\n\nsecond line")
    assert dumped.startswith("# written by a test\n#\n# second line\n")
    again = parse_mechanism(dumped, "b.yaml")
    _same(mech, again)
    # and a second round is textually stable
    assert dump_mechanism(again) == dump_mechanism(mech)


def test_si_variant_is_the_same_geometry_as_the_mm_file():
    si = parse_mechanism(FIVE_SI, "si.yaml")
    mm = parse_mechanism(FIVE, "mm.yaml")
    for a, b in zip(si.joints, mm.joints):
        np.testing.assert_allclose(a.at, b.at, atol=1e-15)
    np.testing.assert_allclose(si.end_effector[1].range, mm.end_effector[1].range)


def test_round_trip_of_rotated_design():
    # a design moved away from the file's values (axes rotated, points moved) still round-trips
    # (an elbow axis tilted out of the plane locks the planar loop, which the loader would refuse:
    # the round trip is what is checked here, not the rank)
    mech = parse_mechanism(FIVE_SI, "a.yaml").with_parameters(np.array([0.05, 0.07, 0.12]))
    _same(mech, parse_mechanism(dump_mechanism(mech), "b.yaml", check_rank=False))
    with pytest.raises(MechanismError, match="locked at rest"):
        parse_mechanism(dump_mechanism(mech), "b.yaml")
