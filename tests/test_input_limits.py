"""Issue 15, items 4, 5 and 7: the input's every edge gives one line and exit 2, never a traceback.

Each case starts from a shipped mechanism file with one thing changed: alias bombs, a file too
large, control characters, configuration values out of range, huge coordinates and ranges,
YAML 1.1 numbers read as text, an axis too short to normalise, a Jacobian that is not finite.
"""

from __future__ import annotations

import re
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from linkopt.cli import app
from linkopt.errors import MechanismError
from linkopt.io import determined as determined_module
from linkopt.io import load_config, load_mechanism, parse_mechanism, resolve_config
from linkopt.io.checks import Context
from linkopt.io.yaml_source import read_yaml
from linkopt.io.messages import describe, short_repr, unknown

ROOT = Path(__file__).resolve().parents[1]
FIVE = (ROOT / "mechanisms" / "five_bar.yaml").read_text(encoding="utf-8")
FILE = "edge.yaml"
runner = CliRunner()


def edit(text: str, old: str, new: str) -> str:
    assert text.count(old) == 1, f"{old!r} occurs {text.count(old)} times"
    return text.replace(old, new)


def error_of(text: str) -> MechanismError:
    with pytest.raises(MechanismError) as info:
        parse_mechanism(text, FILE)
    assert "\n" not in str(info.value)
    return info.value


def laughs(levels: int = 9) -> str:
    """Anchors a0..a8: a8 expands to 9**9 strings (a 'billion laughs')."""
    lines = ['lol0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for i in range(1, levels):
        lines.append(f"lol{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def cli_check(tmp_path, text: str, name: str = "edge.yaml"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    r = runner.invoke(app, ["check", str(path), "--samples", "2"])
    assert "Traceback" not in r.output
    return r, path


# --------------------------------------------------------------------------- item 4: unbounded work
@pytest.mark.parametrize("where", ["type", "ground"])
def test_billion_laughs_is_refused_fast(where):
    if where == "type":
        text = edit(FIVE, "motor_l: {type: revolute", "motor_l: {type: *a8")
    else:
        text = edit(FIVE, "ground: ground\n", "ground: *a8\n")
    t0 = time.perf_counter()
    err = error_of(laughs() + text)
    assert time.perf_counter() - t0 < 1.0
    assert err.file == FILE and err.line is not None
    assert re.search(r"YAML aliases expand to more than [\d,]+ nodes \(a 'billion laughs' file\?\)", err.message)


def test_billion_laughs_in_a_configuration_file(tmp_path):
    path = tmp_path / "laughs_config.yaml"
    path.write_text(laughs() + "optimizer: {particles: *a8}\n", encoding="utf-8")
    with pytest.raises(MechanismError, match="YAML aliases expand"):
        load_config(path)


def test_few_aliases_are_fine():
    text = edit(FIVE, "motor_r: {type: revolute, bodies: [ground, crank_r], at: [40, 0, 0], axis: [0, 0, 1],",
                "motor_r: {type: revolute, bodies: [ground, crank_r], at: [40, 0, 0], axis: *z,")
    text = edit(text, "motor_l: {type: revolute, bodies: [ground, crank_l], at: [-40, 0, 0], axis: [0, 0, 1],",
                "motor_l: {type: revolute, bodies: [ground, crank_l], at: [-40, 0, 0], axis: &z [0, 0, 1],")
    mech = parse_mechanism(text, FILE)
    assert np.allclose(mech.joints[1].axes, [[0, 0, 1]])


def test_a_recursive_alias_is_one_line():
    err = error_of(edit(FIVE, "ground: ground\n", "ground: &g [*g]\n"))
    assert "recursive" in err.message


def test_a_huge_file_is_refused_by_its_size_before_it_is_read(tmp_path):
    path = tmp_path / "huge.yaml"
    with open(path, "w", encoding="utf-8") as f:  # 40 MB: a list of 10 million items
        f.write("bodies: [")
        f.write("1, " * 4_000_000)
        f.write("1]\n")
    t0 = time.perf_counter()
    with pytest.raises(MechanismError, match=r"larger than 1,000,000 bytes") as info:
        load_mechanism(path)
    assert time.perf_counter() - t0 < 1.0
    assert info.value.file == str(path)
    with pytest.raises(MechanismError, match=r"the configuration is larger than"):
        load_config(path)
    r = runner.invoke(app, ["check", str(path)])
    assert r.exit_code == 2 and "larger than 1,000,000 bytes" in r.output and "Traceback" not in r.output


def test_a_huge_text_is_refused_by_parse_mechanism():
    with pytest.raises(MechanismError, match="longer than 1,000,000 characters"):
        parse_mechanism(FIVE + "#" * 1_000_000, FILE)


def test_error_paths_never_render_a_huge_value():
    shared = [1] * 9
    for _ in range(9):
        shared = [shared] * 9  # 9**10 items if rendered whole
    t0 = time.perf_counter()
    assert len(short_repr(shared)) <= 60 and short_repr(shared).endswith("...")
    assert len(unknown("body", shared, ["ground", "crank"])) < 200
    assert describe(shared) == "a list of 9"
    assert describe("x" * 10_000_000).endswith("...") and len(describe("x" * 10_000_000)) == 60
    assert time.perf_counter() - t0 < 0.5
    # what was short stays exactly repr
    for v in ["abc", 1.5, [1, 2, [3, "x"]], {"a": [1, 2]}, (1,), True, 1e-300]:
        assert short_repr(v) == repr(v)


def test_a_long_unknown_name_is_bounded():
    err = error_of(edit(FIVE, "ground: ground\n", f"ground: {'g' * 500_000}\n"))
    assert len(str(err)) < 300 and "unknown body" in err.message


# --------------------------------------------------------------------------- item 5: one line, exit 2
@pytest.mark.parametrize("char", ["\x01", "\x07", "\x00", "\x1b", "\x7f"])
def test_control_characters_are_one_line_with_their_line(char):
    err = error_of(edit(FIVE, "ground: ground\n", f"ground: gro{char}und\n"))
    assert err.line == 11
    assert f"non-printable character #x{ord(char):04x} in column 12" in err.message


def test_control_character_through_the_cli(tmp_path):
    r, path = cli_check(tmp_path, FIVE + "\x01")
    assert r.exit_code == 2, r.output
    assert f"{path}:29: not valid YAML: non-printable character #x0001" in r.output


def test_control_character_in_a_configuration_file(tmp_path):
    path = tmp_path / "ctl.yaml"
    path.write_text("optimizer:\n  particles: 3\x02\n", encoding="utf-8")
    with pytest.raises(MechanismError, match="non-printable character #x0002") as info:
        load_config(path)
    assert info.value.line == 2


CONFIG_CASES = [
    ("sampling: {alpha_factor: 0}", "config.sampling.alpha_factor", "expected a number in (0, 1e+06], got 0"),
    ("sampling: {alpha_factor: -2}", "config.sampling.alpha_factor", "expected a number in (0, 1e+06], got -2"),
    ("sampling: {alpha_plus_ratio: 0}", "config.sampling.alpha_plus_ratio", "expected a number in (1, 1e+06], got 0"),
    ("sampling: {alpha_plus_ratio: 1}", "config.sampling.alpha_plus_ratio", "expected a number in (1, 1e+06], got 1"),
    ("sampling: {per_dimension: 0}", "config.sampling.per_dimension", "expected a whole number from 2 to 1000, got 0"),
    ("sampling: {per_dimension: 1}", "config.sampling.per_dimension", "expected a whole number from 2 to 1000, got 1"),
    ("sampling: {r1_weight: -1}", "config.sampling.r1_weight", "expected a number in [0, 1e+06], got -1"),
    ("sampling: {barrier: {epsilon: 0}}", "config.sampling.barrier.epsilon", "expected a number in (0, 1], got 0"),
    ("sampling: {barrier: {m: 0}}", "config.sampling.barrier.m", "expected a number in (0, 1e+06], got 0"),
    ("sampling: {barrier: {m: 6}}", "config.sampling.barrier.m", "expected m < M"),
    ("optimizer: {particles: 0}", "config.optimizer.particles", "expected a whole number from 2 to 100000, got 0"),
    ("optimizer: {particles: 1}", "config.optimizer.particles", "expected a whole number from 2 to 100000, got 1"),
    ("optimizer: {iterations: 0}", "config.optimizer.iterations", "expected a whole number from 1 to 1000000, got 0"),
    ("optimizer: {gradient_probability: 5}", "config.optimizer.gradient_probability",
     "expected a number in [0, 1], got 5"),
    ("optimizer: {learning_rate: -1.0e+300}", "config.optimizer.learning_rate", "expected a number in (0, 10], got -1e+300"),
    ("optimizer: {learning_rate: 0}", "config.optimizer.learning_rate", "expected a number in (0, 10], got 0"),
    ("optimizer: {inertia: [0.9, -0.4]}", "config.optimizer.inertia[1]", "expected a number in [0, 1], got -0.4"),
    ("optimizer: {c1: 100}", "config.optimizer.c1", "expected a number in [0, 10], got 100"),
    ("optimizer: {regularizer: -1}", "config.optimizer.regularizer", "expected a number in [0, 1e+06], got -1"),
    ("optimizer: {tolerance: 1}", "config.optimizer.tolerance", "expected a number in [0, 1), got 1"),
    ("optimizer: {gradient_step: 0}", "config.optimizer.gradient_step", "expected a number in (0, 1], got 0"),
    ("optimizer: {init_spread: 1.5}", "config.optimizer.init_spread", "expected a number in [0, 1], got 1.5"),
    ("optimizer: {workers: 100000}", "config.optimizer.workers", "expected a whole number from 0 to 4096"),
    ("optimizer: {seed: -1}", "config.optimizer.seed", "expected a whole number ≥ 0, got -1"),
]


@pytest.mark.parametrize("block, path, message", CONFIG_CASES, ids=[c[0] for c in CONFIG_CASES])
def test_config_values_out_of_range(block, path, message):
    err = error_of(edit(FIVE, "design:\n", f"config: {{{block}}}\ndesign:\n"))
    assert err.path == path and err.line == 23
    assert err.message.startswith(message)


def test_config_values_out_of_range_in_a_configuration_file(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("optimizer:\n  seed: 1\n  particles: 1\n", encoding="utf-8")
    with pytest.raises(MechanismError) as info:
        load_config(path)
    assert str(info.value) == f"{path}:3: optimizer.particles: expected a whole number from 2 to 100000, got 1"


def test_config_edges_that_are_valid():
    text = edit(FIVE, "design:\n", "config: {sampling: {per_dimension: 2, barrier: {epsilon: 1, M: 0.2}}, "
                "optimizer: {particles: 2, iterations: 1, gradient_probability: 0, inertia: [1, 0], tolerance: 0}}\n"
                "design:\n")
    cfg = parse_mechanism(text, FILE).config
    assert cfg["sampling"]["per_dimension"] == 2 and cfg["optimizer"]["particles"] == 2


@pytest.mark.parametrize("value", ["0", "-1", "1"])
def test_config_range_through_the_cli_is_exit_2(tmp_path, value):
    r, path = cli_check(tmp_path, edit(FIVE, "design:\n", f"config: {{optimizer: {{particles: {value}}}}}\ndesign:\n"))
    assert r.exit_code == 2, r.output
    assert "config.optimizer.particles: expected a whole number from 2 to 100000" in r.output


def test_huge_coordinates_are_refused():
    err = error_of(edit(FIVE, "at: [-40, 0, 0]", "at: [-1.0e+160, 0, 0]"))
    assert (err.path, err.line) == ("joints.motor_l.at[0]", 13)
    assert err.message == "length -1e+160 mm is too large: expected at most 1e+06 m (1e+09 mm) in magnitude"


def test_huge_coordinates_through_the_cli(tmp_path):
    r, _ = cli_check(tmp_path, edit(FIVE, "at: [-40, 0, 0]", "at: [-1.0e+160, 0, 0]"))
    assert r.exit_code == 2 and "is too large" in r.output and "LinAlgError" not in r.output


def test_the_bound_itself_is_a_valid_coordinate():
    parse_mechanism(edit(FIVE, "at: [-40, 0, 0]", "at: [-1.0e+9, 0, 0]"), FILE, check_rank=False)
    err = error_of(edit(FIVE, "at: [-40, 0, 0]", "at: [-1.1e+9, 0, 0]"))
    assert err.path == "joints.motor_l.at[0]"


def test_huge_design_reach_is_refused():
    err = error_of(edit(FIVE, "moves: [{joint: tip, field: at.y}]", "moves: [{joint: tip, field: at.y, scale: 1.0e+12}]"))
    assert err.path == "design.tip_y.moves[0]"
    assert "changes at.y by up to 6e+13 mm over the bounds" in err.message and "at most 1e+06 m" in err.message


@pytest.mark.parametrize("patch", [lambda J: np.full_like(J, np.nan), lambda J: J * np.inf])
def test_rank_check_never_raises_a_numerical_error(monkeypatch, patch):
    real = determined_module.evaluate

    def fake(*args):
        r, J = real(*args)
        return r, patch(J)

    monkeypatch.setattr(determined_module, "evaluate", fake)
    err = error_of(FIVE)
    assert err.path == "joints"
    assert "cannot check that the mechanism is determined at rest" in err.message


def test_rank_check_svd_failure_is_a_message(monkeypatch):
    def no_svd(*args, **kwargs):
        raise np.linalg.LinAlgError("SVD did not converge")

    monkeypatch.setattr(determined_module.np.linalg, "svd", no_svd)
    err = error_of(FIVE)
    assert "SVD did not converge" in err.message


# --------------------------------------------------------------------------- item 7: silent oddities
@pytest.mark.parametrize("value", ["[-1.0e+308, 1.0e+308]", "[-30, 1.0e+300]"])
def test_absurd_end_effector_length_range(value):
    err = error_of(edit(FIVE, "range: [-30, 30]", f"range: {value}"))
    assert err.path.startswith("end_effector.x.range[")
    assert "is too large: expected at most 1e+06 m (1e+09 mm) in magnitude" in err.message


def test_absurd_motor_angle_range():
    text = edit(FIVE, "motor_l: {type: revolute, bodies: [ground, crank_l], at: [-40, 0, 0], axis: [0, 0, 1],\n"
                "            motor: {range: [-150, 150]}}",
                "motor_l: {type: revolute, bodies: [ground, crank_l], at: [-40, 0, 0], axis: [0, 0, 1],\n"
                "            motor: {range: [-1.0e+7, 150]}}")
    err = error_of(text)
    assert err.path == "joints.motor_l.motor.range[0]"
    assert err.message == "angle -1e+07 deg is too large: expected at most 10000 rad (572958 deg) in magnitude"


def test_absurd_joint_angle_range_of_an_end_effector():
    neck = (ROOT / "mechanisms" / "neck_2dof.yaml").read_text(encoding="utf-8")
    m = re.search(r"range: \[(-?[\d.]+), (-?[\d.]+)\]", neck[neck.index("end_effector:"):])
    assert m is not None
    err = error_of(neck.replace(m.group(0), "range: [-1.0e+300, 10]", 1))
    assert err.path.startswith("end_effector.") and "is too large" in err.message


@pytest.mark.parametrize("text, fix", [("1e308", "1.0e+308"), ("-2E5", "-2.0e+5"), ("1.5e3", "1.5e+3"),
                                       ("3.e2", "3.0e+2")])
def test_yaml11_number_hint(text, fix):
    err = error_of(edit(FIVE, "range: [-30, 30]", f"range: [-30, {text}]"))
    assert err.path == "end_effector.x.range[1]"
    assert err.message == f"expected a number, got {text!r} (YAML 1.1 reads {text} as text; write {fix})"


def test_no_hint_for_plain_text():
    err = error_of(edit(FIVE, "range: [-30, 30]", "range: [-30, thirty]"))
    assert err.message == "expected a number, got 'thirty'"


def test_hinted_number_written_as_advised_loads():
    mech = parse_mechanism(edit(FIVE, "range: [-30, 30]", "range: [-30, 3.0e+1]"), FILE)
    assert mech.end_effector[0].range[1] == pytest.approx(0.03)


def test_tiny_axis_is_shown_as_given():
    err = error_of(edit(FIVE, "tip:     {type: revolute, bodies: [rod_l, rod_r], at: [0, 100, 0], axis: [0, 0, 1]}",
                        "tip:     {type: revolute, bodies: [rod_l, rod_r], at: [0, 100, 0], axis: [0, 0, 1.0e-300]}"))
    assert err.path == "joints.tip.axis"
    assert err.message.startswith("expected a nonzero axis vector, got [0, 0, 1e-300]: too short to normalise")


def test_zero_axis_message_unchanged():
    err = error_of(edit(FIVE, "tip:     {type: revolute, bodies: [rod_l, rod_r], at: [0, 100, 0], axis: [0, 0, 1]}",
                        "tip:     {type: revolute, bodies: [rod_l, rod_r], at: [0, 100, 0], axis: [0, 0, 0]}"))
    assert err.message == "expected a nonzero axis vector, got [0, 0, 0]"


def test_huge_axis_is_normalised_without_overflow():
    mech = parse_mechanism(edit(
        FIVE, "tip:     {type: revolute, bodies: [rod_l, rod_r], at: [0, 100, 0], axis: [0, 0, 1]}",
        "tip:     {type: revolute, bodies: [rod_l, rod_r], at: [0, 100, 0], axis: [0, 0, 1.0e+300]}"), FILE)
    assert np.allclose(mech.joints[4].axes, [[0, 0, 1]])


def test_context_error_names_the_file_path_and_line():
    """What a Context's error carries: file, YAML path (a child's joined), line (a child's own key line)."""
    e = Context(FILE, "a", 1).error("x")
    assert (e.file, e.path, e.line, e.message, str(e)) == (FILE, "a", 1, "x", f"{FILE}:1: a: x")
    doc = read_yaml("joints:\n  tip:\n    at: [0, 1]\n", FILE)
    c = Context(FILE, "", 1).child(doc, "joints").child(doc["joints"], "tip").child(doc["joints"]["tip"], "at")
    e = c.child(doc["joints"]["tip"]["at"], 1).error("expected 3 numbers", line=None)
    assert (e.path, e.line) == ("joints.tip.at[1]", 3)
    assert str(Context(FILE, "a").error("y", sub="b", line=7)) == f"{FILE}:7: a.b: y"


def test_barrier_m_and_m_from_two_files_must_agree(tmp_path):
    config = tmp_path / "low_M.yaml"
    config.write_text("sampling: {barrier: {M: 0.5}}\n", encoding="utf-8")  # fine with the default m = 0.1
    mech = parse_mechanism(edit(FIVE, "design:\n", "config: {sampling: {barrier: {m: 1}}}\ndesign:\n"), FILE)
    with pytest.raises(MechanismError) as info:
        resolve_config(mech, config)
    assert info.value.path == "sampling.barrier" and info.value.file == str(config)
    assert "expected m < M" in info.value.message and "m = 1, M = 0.5" in info.value.message
    assert resolve_config(mech, None).sampling.barrier.M == 5.0


def test_an_odd_field_value_is_shown_short():
    big = "[" + ", ".join(["'" + "x" * 50 + "'"] * 1000) + "]"
    err = error_of(edit(FIVE, "{joint: tip, field: at.y}", "{joint: tip, field: " + big + "}"))
    assert err.path == "design.tip_y.moves[0].field" and len(err.message) < 200


def test_a_long_duplicate_key_is_shown_short():
    key = "k" * 1000  # YAML's longest plain key
    err = error_of(edit(FIVE, "design:\n", f"{key}: 1\n{key}: 2\ndesign:\n"))
    assert "duplicate key" in err.message and len(err.message) < 200
