"""The command line as a user runs it: exit codes, JSON, messages."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from linkopt.cli import app

ROOT = Path(__file__).parent.parent
FIVE_BAR = str(ROOT / "mechanisms" / "five_bar.yaml")
NECK = str(ROOT / "mechanisms" / "neck_2dof.yaml")
runner = CliRunner()


def run(*args):
    return runner.invoke(app, list(args))


def test_solve_forward_json_matches_spec_keys():
    r = run("solve", FIVE_BAR, "--motors", "motor_l=10,motor_r=-5", "--json")
    assert r.exit_code == 0, r.output
    data = json.loads(r.stdout)
    for key in ("ok", "motors", "end_effector", "f_sing", "sigma_min_fk", "sigma_min_bk", "bodies"):
        assert key in data
    assert data["ok"] is True
    assert data["motors"] == pytest.approx({"motor_l": 10.0, "motor_r": -5.0})
    assert set(data["end_effector"]) == {"x", "y"}
    assert set(data["bodies"]) == {"crank_l", "crank_r", "rod_l", "rod_r"}
    q = np.array(data["bodies"]["crank_l"]["quaternion"])
    assert abs(np.linalg.norm(q) - 1) < 1e-12


def test_solve_backward_round_trips_forward():
    fk = json.loads(run("solve", FIVE_BAR, "--motors", "motor_l=20,motor_r=-10", "--json").stdout)
    ee = fk["end_effector"]
    r = run("solve", FIVE_BAR, "--ee", f"x={ee['x']!r},y={ee['y']!r}", "--json")
    assert r.exit_code == 0, r.output
    bk = json.loads(r.stdout)
    assert bk["motors"]["motor_l"] == pytest.approx(20.0, abs=1e-7)
    assert bk["motors"]["motor_r"] == pytest.approx(-10.0, abs=1e-7)


def test_solve_unreachable_exits_1_and_says_how_far():
    r = run("solve", FIVE_BAR, "--ee", "x=0,y=150", "--json")
    assert r.exit_code == 1
    data = json.loads(r.stdout)
    assert data["ok"] is False
    assert 0.0 < data["fraction"] < 1.0
    assert "message" in data


def test_solve_table_output_for_people():
    r = run("solve", NECK, "--motors", "motor_l=15,motor_r=-10")
    assert r.exit_code == 0, r.output
    assert "pitch" in r.stdout and "roll" in r.stdout and "head" in r.stdout


@pytest.mark.parametrize(
    "args, phrase",
    [
        (["--motors", "motor_x=3"], "unknown motor 'motor_x'"),
        (["--motors", "motor_l=abc"], "expected a number"),
        (["--motors", "motor_l"], "NAME=VALUE"),
        (["--ee", "z=1"], "unknown end-effector variable 'z'"),
        ([], "exactly one of"),
    ],
)
def test_solve_bad_usage_exits_2(args, phrase):
    r = run("solve", FIVE_BAR, *args)
    assert r.exit_code == 2
    assert phrase in r.stderr
    assert "Traceback" not in r.output


def test_missing_file_exits_2_with_message(tmp_path):
    r = run("solve", str(tmp_path / "nope.yaml"), "--motors", "motor_l=1")
    assert r.exit_code == 2
    assert "nope.yaml" in r.stderr and "no such file" in r.stderr


def test_broken_file_exits_2_naming_path_and_line(tmp_path):
    text = Path(FIVE_BAR).read_text().replace("axis: [0, 0, 1],\n            motor: {range", "axis: [0, 0, 0],\n            motor: {range", 1)
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    r = run("solve", str(bad), "--motors", "motor_l=1")
    assert r.exit_code == 2
    assert "joints.motor_l.axis" in r.stderr and "bad.yaml:" in r.stderr


def test_python_dash_m_entry_point():
    r = subprocess.run([sys.executable, "-m", "linkopt", "solve", FIVE_BAR, "--motors", "motor_l=5", "--json"],
                       capture_output=True, text=True, cwd=ROOT)
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["ok"] is True
