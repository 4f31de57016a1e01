"""An export format is one module (issue 21): a test-only format registered in `linkopt.io.EXPORT_FORMATS` is
exported, its suffix checked and its notes given by the library's export calls, as MJCF and URDF are."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from linkopt.io import EXPORT_FORMATS, ExportFormat, export_design, load_mechanism, register_export_format, suffix_problem

ROOT = Path(__file__).resolve().parents[1]


def _joints_json(mech):
    """A toy format: the joints as JSON, and one note per joint on a loop."""
    text = json.dumps([{"name": j.name, "type": j.type, "at": [float(x) for x in j.at]} for j in mech.joints])
    return text + "\n", [f"{j.name} is {j.spec.allows}" for j in mech.joints]


@pytest.fixture
def joints_format():
    fmt = register_export_format(ExportFormat("joints", (".json",), "the joints as JSON", "joints", _joints_json))
    yield fmt
    del EXPORT_FORMATS["joints"]


def test_a_registered_format_is_exported_by_the_library(joints_format):
    mech = load_mechanism(ROOT / "mechanisms" / "five_bar.yaml")
    text, notes = export_design(mech, "joints")
    assert [j["name"] for j in json.loads(text)] == [j.name for j in mech.joints]
    assert notes[0] == "motor_l is 1 rotation about its axis"
    assert suffix_problem(Path("out.json"), "joints") is None
    assert suffix_problem(Path("out.xml"), "joints") == "cannot tell the format from 'out.xml'; name it OUT.json"


def test_the_shipped_formats_are_registered_the_same_way():
    assert {"mjcf", "urdf"} <= set(EXPORT_FORMATS)
    assert EXPORT_FORMATS["mjcf"].suffixes == (".xml", ".mjcf") and EXPORT_FORMATS["urdf"].suffixes == (".urdf", ".xml")
    with pytest.raises(ValueError, match="unknown export format 'obj'; known: mjcf, urdf"):
        export_design(load_mechanism(ROOT / "mechanisms" / "five_bar.yaml"), "obj")
