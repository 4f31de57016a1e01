"""Honest messages of the loader and of output names (issue 23, item 14): YAML merge keys with overrides
load, a 5000-digit integer and a date that does not exist are one line with file:line (a date is kept
as the text written), `export --mjcf .` says `.` is a folder, `new ..` writes no hidden `...yaml`."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from linkopt.cli import app
from linkopt.errors import MechanismError
from linkopt.io import load_mechanism, parse_mechanism
from linkopt.optimize.checkpoint import mechanism_record
from linkopt.io.yaml_source import read_yaml

ROOT = Path(__file__).parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
runner = CliRunner()


def one_line(r, *words) -> str:
    assert r.exit_code == 2, r.output
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and "Traceback" not in r.output, r.stderr
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


ELBOWS = """  elbow_l: {type: revolute, bodies: [crank_l, rod_l], at: [-40, 60, 0], axis: [0, 0, 1]}
  elbow_r: {type: revolute, bodies: [crank_r, rod_r], at: [40, 60, 0], axis: [0, 0, 1]}
"""


def test_a_merge_key_with_overrides_loads_as_the_mapping_it_spells():
    text = FIVE_BAR.read_text()
    assert ELBOWS in text
    merged = text.replace(ELBOWS, """  elbow_l: &el {type: revolute, bodies: [crank_l, rod_l], at: [-40, 60, 0], axis: [0, 0, 1]}
  elbow_r: {<<: *el, bodies: [crank_r, rod_r], at: [40, 60, 0]}
""")
    a, b = parse_mechanism(text, "plain.yaml"), parse_mechanism(merged, "merged.yaml")
    assert mechanism_record(a) == mechanism_record(b)


def test_merge_keys_follow_yaml_first_listed_wins_and_own_keys_override():
    doc = read_yaml("a: &a {x: 1, y: 2}\nc: &c {y: 9, z: 1}\nb: {<<: [*a, *c], w: 3, z: 4}\n", "m.yaml")
    assert doc["b"] == {"x": 1, "y": 2, "z": 4, "w": 3}
    assert doc["b"].key_lines["z"] == 3 and doc["b"].key_lines["w"] == 3


@pytest.mark.parametrize("text, line, words", [
    ("a: {x: 1, x: 2}\n", 1, "a.x: duplicate key 'x'"),
    ("a: &a {x: 1}\nb: {<<: *a,\n    y: 1,\n    y: 2}\n", 4, "b.y: duplicate key 'y' (first given on line 3)"),
])
def test_a_key_written_twice_is_still_a_duplicate(text, line, words):
    with pytest.raises(MechanismError) as e:
        read_yaml(text, "m.yaml")
    assert e.value.line == line and words in str(e.value)


def test_a_huge_integer_is_one_line_with_its_line(tmp_path):
    path = tmp_path / "m.yaml"
    path.write_text(FIVE_BAR.read_text().replace("at: [0, 100, 0]", "at: [0, " + "9" * 5000 + ", 0]"))
    r = runner.invoke(app, ["info", str(path)])
    line = one_line(r, f"{path}:19: joints.tip.at[1]: a whole number of 5000 digits is too large to use")
    assert "set_int_max_str_digits" not in line


@pytest.mark.parametrize("value", ["2021-02-30", "2021-02-28", "2001-12-14t21:59:43.10-05:00"])
def test_a_date_is_the_text_written(tmp_path, value):
    path = tmp_path / "m.yaml"
    path.write_text(FIVE_BAR.read_text().replace("name: five-bar", f"name: {value}"))
    assert load_mechanism(path).name == value
    path.write_text(FIVE_BAR.read_text().replace("range: [-30, 30]", f"range: [{value}, 30]"))
    r = runner.invoke(app, ["info", str(path)])
    one_line(r, f"{path}:21: end_effector.x.range[0]: expected a number, got '{value}'")


@pytest.mark.parametrize("args, words", [
    (["export", str(FIVE_BAR), "--mjcf", "."], "command line: --mjcf: . is a folder; name a file in it, e.g. OUT.xml"),
    (["export", str(FIVE_BAR), "--urdf", ".."], "command line: --urdf: .. is a folder; name a file in it"),
    (["new", ".."], "command line: NAME: expected a name, got '..': a name starting with '.' makes a hidden file"),
    (["new", "."], "a name starting with '.'"),
    (["new", ".hidden"], "(.hidden.yaml)"),
])
def test_a_folder_or_dot_name_is_refused_saying_so(tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    one_line(runner.invoke(app, args), words)
    assert list(tmp_path.iterdir()) == []
