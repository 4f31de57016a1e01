"""A joint type is one `JointSpec` entry (issue 21): a test-only type ``pin`` (a revolute joint that takes no
motor and no limit, drawn as a purple diamond) registered in one place is read by every place that needs it:
the loader, the constraint rows, the topology of the exports, the MJCF and URDF documents, the drawing,
``info``'s wording and the importer's type table; unregistered, it is refused everywhere, loudly."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from typer.testing import CliRunner  # noqa: E402

from linkopt.cli import app  # noqa: E402
from linkopt.errors import MechanismError  # noqa: E402
from linkopt.io import import_mechanism, load_mechanism, mjcf_document, parse_mechanism, urdf_document  # noqa: E402
from linkopt.io.closures_yaml import read_closures  # noqa: E402
from linkopt.io.imported import JOINT_TYPES as IMPORTED  # noqa: E402
from linkopt.kinematics import evaluate, layout, rest_state, solve_forward_path  # noqa: E402
from linkopt.model import JOINT_SPECS, JOINT_TYPES, joint_spec, spanning_tree  # noqa: E402
from linkopt.model.joints import SimJoint, register_joint_type  # noqa: E402
from linkopt.viz import mechanism_figure  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"


@pytest.fixture
def pin():
    spec = dataclasses.replace(JOINT_SPECS["revolute"], name="pin", motor=False, limit_key=None,
                               allows="1 rotation about its pin", marker=("D", "#9467bd", 9),
                               urdf=(SimJoint("continuous", "a"),), urdf_free=None,
                               imports=(("closure-yaml", "PIN"),))
    register_joint_type(spec)
    assert "pin" in JOINT_TYPES
    yield spec
    del JOINT_SPECS["pin"]
    register_joint_type(JOINT_SPECS["revolute"])  # the derived tables again, without the pin


def _pinned_five_bar() -> str:
    """The five-bar with its passive joints (elbows and tip) as pins (the motors stay revolute)."""
    text = FIVE_BAR.read_text()
    out, n = re.subn(r"((?:elbow_[lr]|tip):\s*\{type:) revolute", r"\1 pin", text)
    assert n == 3
    return out


def test_a_registered_joint_type_is_read_by_every_place_that_needs_it(pin, tmp_path):
    mech = parse_mechanism(_pinned_five_bar(), "pins.yaml")
    plain = load_mechanism(FIVE_BAR)
    assert [j.type for j in mech.joints].count("pin") == 3
    # the constraint rows are its type's (a revolute's): the same system, the same poses
    for kind in ("fk", "bk"):
        a, b = layout(mech, kind), layout(plain, kind)
        assert all(np.array_equal(x, y) for x, y in zip(a.packed[:4], b.packed[:4]))
    path = solve_forward_path(mech, np.radians([10.0, -5.0]))
    ref = solve_forward_path(plain, np.radians([10.0, -5.0]))
    assert path.success and np.array_equal(path.x.positions, ref.x.positions)
    assert np.array_equal(evaluate(layout(mech, "fk"), rest_state(mech), None)[1],
                          evaluate(layout(plain, "fk"), rest_state(plain), None)[1])
    # the exports: the spanning tree takes it as a revolute, MuJoCo gets a hinge, URDF a continuous joint
    assert spanning_tree(mech) == spanning_tree(plain)
    text, closures = mjcf_document(mech)
    assert re.search(r'<joint name="elbow_l" type="hinge"', text)
    body = lambda xml: re.sub(r"<!--.*?-->", "", xml, flags=re.S)  # noqa: E731  (the comment names the file)
    assert body(mjcf_document(plain)[0]) == body(text)
    assert closures == ["tip (pin): two connect on its axis (exact: a hinge)"]  # a cut pin closes like a hinge
    assert urdf_document(mech)[1][0].startswith("tip (pin) between rod_l and rod_r")
    assert re.search(r'<joint name="elbow_l" type="continuous"', urdf_document(mech)[0])
    # the drawing marks it with its type's marker, and names it in the legend
    fig = mechanism_figure(mech)
    legend = [t.get_text() for ax in fig.axes if ax.get_legend() for t in ax.get_legend().get_texts()]
    assert "pin" in legend
    colours = {tuple(np.round(matplotlib.colors.to_rgba(line.get_markerfacecolor()), 3))
               for ax in fig.axes for line in ax.lines if line.get_marker() == "D"}
    assert tuple(np.round(matplotlib.colors.to_rgba("#9467bd"), 3)) in colours
    # info says what it allows
    f = tmp_path / "pins.yaml"
    f.write_text(_pinned_five_bar())
    r = CliRunner().invoke(app, ["info", str(f)])
    assert r.exit_code == 0 and "1 rotation about its pin" in r.stdout


def test_the_importer_reads_its_table_from_the_joint_types(pin, tmp_path):
    """A closure file may name the pin (``PIN``: its spec's `imports`); the URDF tree, which models the
    motions of URDF's joints, refuses it with the joint's file and line."""
    assert IMPORTED["closure-yaml", "PIN"] == "pin" and IMPORTED["urdf", "continuous"] == "revolute"
    models = ROOT / "tests" / "models"
    (tmp_path / "five_bar.urdf").write_text((models / "five_bar.urdf").read_text())
    closures = (models / "five_bar.yaml").read_text().replace("joint_name: []", "joint_name: [elbow_l]")
    (tmp_path / "five_bar.yaml").write_text(closures.replace("joint_type: []", "joint_type: [PIN]"))
    assert read_closures(tmp_path / "five_bar.yaml").joint_types[0][1] == "PIN"
    with pytest.raises(MechanismError, match=r"five_bar.urdf:\d+: joint 'elbow_l': linkopt's URDF tree has no motion "
                                             r"for joint type 'pin'"):
        import_mechanism(tmp_path / "five_bar.urdf", ["tip_l:x,y"])
    del JOINT_SPECS["pin"]
    register_joint_type(JOINT_SPECS["revolute"])
    with pytest.raises(MechanismError, match="joint_type: expected one of CARDAN, .* for joint 'elbow_l', got 'PIN'"):
        read_closures(tmp_path / "five_bar.yaml")
    with pytest.raises(KeyError):
        IMPORTED["closure-yaml", "PIN"]
    register_joint_type(pin)  # for the fixture's teardown


def test_the_loader_reads_what_the_type_allows(pin, tmp_path):
    """No motor, no range on a pin (its spec says so), with the file's line."""
    text = _pinned_five_bar().replace("elbow_l: {type: pin,", "elbow_l: {type: pin, range: [-10, 10],")
    with pytest.raises(MechanismError, match="range"):
        parse_mechanism(text, "pins.yaml")


def test_an_unknown_joint_type_fails_loudly_everywhere(pin):
    mech = parse_mechanism(_pinned_five_bar(), "pins.yaml")
    del JOINT_SPECS["pin"]
    register_joint_type(JOINT_SPECS["revolute"])
    with pytest.raises(MechanismError, match="unknown joint type 'pin'"):
        parse_mechanism(_pinned_five_bar(), "pins.yaml")
    copy = mech.with_parameters(mech.parameter_values + 1.0)  # a new model: nothing derived yet
    for make in (lambda: layout(copy, "fk"), lambda: mjcf_document(copy), lambda: urdf_document(copy),
                 lambda: mechanism_figure(copy), lambda: joint_spec("pin")):
        with pytest.raises(ValueError, match="unknown joint type 'pin'; linkopt knows revolute, prismatic"):
            make()
    register_joint_type(pin)  # for the fixture's teardown
