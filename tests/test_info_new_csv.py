"""Issue 14, deliver 5: `linkopt info` (a quick look, no sampling), `linkopt new` (a commented
template from a shipped example) and `linkopt check --dense N --csv OUT.csv` (the dense cells)."""

import csv
import io
import json
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import linkopt.cli.info  # noqa: F401  (registers the commands, until cli/__init__ imports them)
import linkopt.cli.new  # noqa: F401
from linkopt.analysis import dense_check, design_thresholds
from linkopt.cli import app
from linkopt.io import load_mechanism, parse_mechanism, resolve_config
from linkopt.io.report import dense_rows
from linkopt.kinematics import free_motions
from linkopt.io.table import csv_text

ROOT = Path(__file__).parent.parent
MECHS = ROOT / "mechanisms"
FIVE_BAR = str(MECHS / "five_bar.yaml")
runner = CliRunner()


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def one_error_line(r, *phrases):
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:"), r.stderr
    for p in phrases:
        assert p in lines[0], lines[0]
    assert "Traceback" not in r.output


# --------------------------------------------------------------------------- linkopt info

def test_info_json_lists_the_declarations_in_file_units():
    r = run("info", FIVE_BAR, "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.stdout)
    assert d["name"] == "five-bar" and d["description"] == "Symmetric planar five-bar."
    assert d["units"] == {"length": "mm", "angle": "deg"}
    assert d["ground"] == "ground" and d["bodies"] == ["crank_l", "crank_r", "rod_l", "rod_r"]
    assert [j["name"] for j in d["joints"]] == ["motor_l", "motor_r", "elbow_l", "elbow_r", "tip"]
    assert d["joints"][0] == {"name": "motor_l", "type": "revolute", "bodies": ["ground", "crank_l"], "motor": "motor_l"}
    assert d["joints"][4]["motor"] is None and d["joints"][4]["bodies"] == ["rod_l", "rod_r"]
    assert [(m["name"], m["joint"], m["kind"]) for m in d["motors"]] == [("motor_l", "motor_l", "angle"),
                                                                        ("motor_r", "motor_r", "angle")]
    assert d["motors"][0]["range"] == pytest.approx([-150, 150])
    assert [(v["name"], v["unit"]) for v in d["end_effector"]] == [("x", "mm"), ("y", "mm")]
    assert d["end_effector"][1]["range"] == pytest.approx([50, 110])
    assert [(p["name"], p["value"], p["bounds"]) for p in d["design"]] == [
        ("half_base", 40, [15, 80]), ("elbow_y", 60, [20, 100]), ("tip_y", 100, [60, 160])]
    assert d["dof"] == {"motors_free": 2, "motors_locked": 0}
    mech = load_mechanism(FIVE_BAR)
    th = design_thresholds(mech, resolve_config(mech))
    assert d["alpha_minus"] == pytest.approx(th.alpha_minus) and d["alpha_plus"] == pytest.approx(th.alpha_plus)
    assert d["alpha_minus"] == pytest.approx(2 * d["rest"]["f_sing"])  # alpha_factor 2 × f_sing at rest
    assert d["alpha_minus_given"] is False
    assert d["reference_length"] == pytest.approx(np.hypot(40, 100), rel=1e-9)  # motor_l to tip, in mm (not metres)


def test_info_counts_three_free_motions_of_the_three_motor_neck():
    d = json.loads(run("info", MECHS / "neck_3dof.yaml", "--json").stdout)
    assert d["dof"] == {"motors_free": 3, "motors_locked": 0}
    assert {j["type"] for j in d["joints"]} >= {"spherical", "revolute", "universal"}


def test_info_text_is_quick_and_says_it_all():
    t0 = time.perf_counter()
    r = run("info", FIVE_BAR)
    assert time.perf_counter() - t0 < 3.0  # no sampling (≈0.1 s; generous for a loaded CI machine)
    assert r.exit_code == 0, r.output
    for phrase in ("five-bar", "Symmetric planar five-bar.", "motor_l", "[-150, 150] deg", "[50, 110] mm (targets)",
                   "half_base", "[15, 80]", "2 with the motors free, 0 with them locked", "α− 31.1",
                   "reference length 107.703 mm"):
        assert phrase in r.stdout, phrase


def test_info_of_a_missing_or_bad_file_is_one_line(tmp_path):
    one_error_line(run("info", tmp_path / "nope.yaml"), "nope.yaml", "no such file")
    bad = tmp_path / "bad.yaml"
    bad.write_text((MECHS / "five_bar.yaml").read_text().replace("axis: [0, 0, 1],\n            motor", "axis: z,\n            motor", 1))
    one_error_line(run("info", bad), "bad.yaml:", "[x, y, z]")


def test_free_motions_is_columns_minus_rank():
    J = np.array([[1.0, 0, 0], [0, 1, 0], [1, 1, 0]])
    assert free_motions(J) == 1  # rank 2 of 3 columns
    assert free_motions(np.eye(3)) == 0
    assert free_motions(np.zeros((0, 4))) == 4


# --------------------------------------------------------------------------- linkopt new

def test_new_writes_a_commented_template_that_loads(tmp_path):
    r = run("new", "my_arm", "-o", tmp_path / "designs")
    assert r.exit_code == 0, r.output
    path = tmp_path / "designs" / "my_arm.yaml"
    text = path.read_text()
    head = text.split("linkopt: 1")[0]
    for word in ("bodies:", "joints:", "motors:", "end_effector:", "design:", "docs/mechanism-format.md", "five_bar"):
        assert word in head, word
    assert all(line.startswith("#") for line in head.strip().splitlines())
    mech = load_mechanism(path)
    assert mech.name == "my_arm" and "five_bar example" in mech.description
    assert mech.source == str(path)
    assert run("check", path, "--samples", "2", "--json").exit_code in (0, 1)  # loads and runs


@pytest.mark.parametrize("example", sorted(p.stem for p in MECHS.glob("*.yaml")))
def test_every_example_makes_a_template_with_its_comments_kept(example, tmp_path):
    r = run("new", "x-1", "--from", example, "-o", tmp_path)
    assert r.exit_code == 0, r.output
    text = (tmp_path / "x-1.yaml").read_text()
    original = (MECHS / f"{example}.yaml").read_text()
    for line in original.splitlines():  # every comment of the example survives
        if "#" in line:
            assert line in text
    body = original.split("units:", 1)[1]
    assert text.endswith(body)  # the rest of the example is copied as it was
    assert parse_mechanism(text, "x-1.yaml").name == "x-1"


def test_new_quotes_a_name_yaml_would_misread(tmp_path):
    assert run("new", "arm: v2 #3", "-o", tmp_path).exit_code == 0
    assert load_mechanism(tmp_path / "arm: v2 #3.yaml").name == "arm: v2 #3"


def test_new_refuses_to_overwrite_without_force(tmp_path):
    target = tmp_path / "arm.yaml"
    target.write_text("mine\n")
    one_error_line(run("new", "arm", "-o", tmp_path), "arm.yaml exists", "--force")
    assert target.read_text() == "mine\n"
    r = run("new", "arm.yaml", "-o", tmp_path, "--force", "--from", "neck_2dof")  # NAME.yaml: the same file
    assert r.exit_code == 0, r.output
    assert load_mechanism(target).name == "arm"


def test_new_bad_uses_are_one_line(tmp_path):
    one_error_line(run("new", "arm", "--from", "six_bar", "-o", tmp_path), "--from", "unknown example 'six_bar'",
                   "five_bar", "neck_3dof", "finger")
    one_error_line(run("new", "sub/arm", "-o", tmp_path), "without folders", "-o DIR")
    (tmp_path / "file").write_text("")
    one_error_line(run("new", "arm", "-o", tmp_path / "file"), "-o", "is a file")
    assert not list(tmp_path.glob("*.yaml"))


# --------------------------------------------------------------------------- check --dense --csv

def _read_csv(path):
    rows = list(csv.reader(io.StringIO(Path(path).read_text())))
    return rows[0], rows[1:]


def test_check_csv_has_one_row_per_dense_cell_consistent_with_the_summary(tmp_path):
    out = tmp_path / "cells.csv"
    r = run("check", FIVE_BAR, "--samples", "2", "--dense", "5", "--json", "--csv", out)
    assert r.exit_code == 1, r.output  # the initial five-bar fails
    dense = json.loads(r.stdout)["dense"]
    header, rows = _read_csv(out)
    assert header == ["x", "y", "reached", "motor_l", "motor_r", "f_sing", "sigma_min_fk", "sigma_min_bk",
                      "two_way_error", "two_way_ok"]
    assert len(rows) == dense["cells"] == 25
    xy = np.array([[float(r[0]), float(r[1])] for r in rows])
    assert xy[0].tolist() == [-30, 50] and xy[-1].tolist() == [30, 110]  # grid order, x slowest
    assert np.all(np.diff(xy[:, 0]) >= 0)
    reached = np.array([r[2] == "1" for r in rows])
    assert (~reached).sum() == dense["unreachable"] > 0
    assert all(r[3] == r[4] == r[5] == "" and r[9] == "0" for r, ok in zip(rows, reached) if not ok)
    f = np.array([float(r[5]) for r, ok in zip(rows, reached) if ok])
    assert (f > json.loads(r.stdout)["alpha_minus"]).sum() == dense["over_alpha_minus"]
    assert f.max() == pytest.approx(dense["max_f_sing"], rel=1e-12)
    assert min(float(r[6]) for r, ok in zip(rows, reached) if ok) == pytest.approx(dense["min_sigma_fk"], rel=1e-12)
    two_way_bad = sum(1 for r, ok in zip(rows, reached) if ok and r[9] == "0")
    assert two_way_bad == dense["two_way_failures"]


def test_dense_rows_are_the_sweeps_cells_in_file_units():
    mech = load_mechanism(FIVE_BAR)
    th = design_thresholds(mech, resolve_config(mech))
    dn = dense_check(mech, th.alpha_minus, 4)
    assert dn.two_way_tol == pytest.approx(1e-6 * mech.reference_length)
    assert int((dn.sweep.reached & ~dn.two_way_ok).sum()) == dn.two_way_failures
    header, rows = dense_rows(mech, dn)
    k = next(i for i in range(dn.cells) if dn.sweep.reached[i])
    b = dn.sweep.points[k] * 1000  # mm
    row = next(r for r in rows if r[:2] == pytest.approx(list(b)))
    assert row[3:5] == pytest.approx(list(np.degrees(dn.sweep.motors[k])))
    assert row[5] == dn.sweep.f_sing[k]
    text = csv_text(header, rows)
    assert text.count("\n") == dn.cells + 1 and text.startswith("x,y,reached,")


def test_check_csv_leaves_the_results_as_they_were(tmp_path):
    args = ("check", FIVE_BAR, "--samples", "2", "--dense", "4", "--json")
    a = json.loads(run(*args).stdout)
    b = json.loads(run(*args, "--csv", tmp_path / "c.csv").stdout)
    for d in (a, b):
        d.pop("seconds")
        d["dense"].pop("seconds")
        d["reach"].pop("seconds")
    assert a == b


def test_check_csv_bad_uses_are_one_line(tmp_path):
    one_error_line(run("check", FIVE_BAR, "--csv", tmp_path / "c.csv"), "--csv", "--dense N")
    one_error_line(run("check", FIVE_BAR, FIVE_BAR, "--dense", "3", "--csv", tmp_path / "c.csv"), "--csv", "one mechanism file")
    one_error_line(run("check", FIVE_BAR, "--dense", "3", "--csv", tmp_path), "--csv", "is a folder")
    assert not list(tmp_path.iterdir())
    old = tmp_path / "old.csv"
    old.write_text("keep\n")
    one_error_line(run("check", FIVE_BAR, "--dense", "3", "--csv", old), "--csv", "old.csv exists", "no --force")
    assert old.read_text() == "keep\n"
