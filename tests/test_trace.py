"""``linkopt trace``: trajectories to motor commands and back (issue 14, deliver 4)."""

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import linkopt.cli.trace  # noqa: F401  (registers the command, whether or not cli/__init__ imports it yet)
from linkopt.analysis import design_thresholds, trace_path
from linkopt.cli import app
from linkopt.errors import MechanismError
from linkopt.io import format_table, load_mechanism, parse_table, resolve_config

ROOT = Path(__file__).parent.parent
FIVE_BAR = str(ROOT / "mechanisms" / "five_bar.yaml")
OPTIMIZED = str(ROOT / "mechanisms" / "optimized" / "five_bar.yaml")
runner = CliRunner()


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def circle(n=36, cx=0.0, cy=80.0, r=25.0):
    """A circle inside the five-bar's box (x ∈ [-30, 30], y ∈ [50, 110] mm), closed (first = last)."""
    th = np.linspace(0.0, 2.0 * np.pi, n)
    return np.c_[cx + r * np.cos(th), cy + r * np.sin(th)]


def write_csv(path, header, rows):
    path.write_text(",".join(header) + "\n" + "".join(",".join(f"{v:.12g}" for v in row) + "\n" for row in rows))
    return path


def read_csv(path):
    lines = Path(path).read_text().splitlines()
    return lines[0].split(","), np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])


@pytest.fixture
def circle_csv(tmp_path):
    pts = circle()
    t = 0.1 * np.arange(len(pts))
    return write_csv(tmp_path / "circle.csv", ["t", "x", "y"], np.c_[t, pts])


def test_circle_goes_through_the_optimized_design_and_back(tmp_path, circle_csv):
    motors = tmp_path / "motors.csv"
    r = run("trace", OPTIMIZED, "--ee", circle_csv, "-o", motors)
    assert r.exit_code == 0, r.output
    header, m = read_csv(motors)
    assert header == ["t", "motor_l", "motor_r"] and m.shape == (36, 3)
    assert np.allclose(m[:, 0], 0.1 * np.arange(36))
    assert np.all(np.abs(m[:, 1:]) <= 150)  # degrees, within the motors' ranges
    back = tmp_path / "ee.csv"
    r = run("trace", OPTIMIZED, "--motors", motors, "-o", back)
    assert r.exit_code == 0, r.output
    header, e = read_csv(back)
    assert header == ["t", "x", "y"]
    assert np.abs(e[:, 1:] - circle()).max() < 1e-6  # mm
    assert np.array_equal(e[:, 0], m[:, 0])


def test_circle_on_the_initial_design_is_refused_naming_row_time_and_values(tmp_path, circle_csv):
    out = tmp_path / "motors.csv"
    r = run("trace", FIVE_BAR, "--ee", circle_csv, "-o", out)
    assert r.exit_code == 1, r.output
    msg = r.stderr.strip()
    assert len(msg.splitlines()) == 1
    assert "row 23" in msg and "circle.csv:24" in msg and "t=2.2" in msg
    assert "x=-17.2766 mm" in msg and "y=61.9301 mm" in msg
    assert "forward (FK) singularity" in msg and "α− = 31.1001" in msg
    assert not out.exists()  # nothing written without --partial


def test_partial_writes_the_rows_before_the_refusal(tmp_path, circle_csv):
    out = tmp_path / "motors.csv"
    r = run("trace", FIVE_BAR, "--ee", circle_csv, "-o", out, "--partial")
    assert r.exit_code == 1
    header, m = read_csv(out)
    assert header == ["t", "motor_l", "motor_r"] and m.shape == (22, 3)


def test_a_line_far_beyond_the_reachable_set_is_refused(tmp_path):
    pts = np.c_[np.zeros(11), np.linspace(80.0, 400.0, 11)]  # the tip cannot reach y = 400 mm
    path = write_csv(tmp_path / "line.csv", ["x", "y"], pts)
    r = run("trace", OPTIMIZED, "--ee", path)
    assert r.exit_code == 1
    msg = r.stderr.strip()
    assert "cannot be reached from the previous row" in msg and "line.csv:" in msg and "x=0 mm" in msg
    assert "leaves the reachable set" in msg and r.stdout == ""


def test_a_motor_beyond_its_range_is_refused(tmp_path, circle_csv):
    text = Path(OPTIMIZED).read_text().replace("motor: {range: [-150, 150]}", "motor: {range: [-5, 5]}", 1)
    narrow = tmp_path / "narrow.yaml"
    narrow.write_text(text)
    r = run("trace", narrow, "--ee", circle_csv)
    assert r.exit_code == 1
    msg = r.stderr.strip()
    assert "row 1 (" in msg and "t=0)" in msg and "needs motor motor_l beyond its range [-5, 5]" in msg
    assert "joints.motor_l.motor.range" in msg and "it is the first row" in msg


def test_library_trace_without_time_and_stdout_output(tmp_path):
    mech = load_mechanism(OPTIMIZED)
    am = design_thresholds(mech, resolve_config(mech)).alpha_minus
    res = trace_path(mech, circle(12) / 1000.0, am)
    assert res.ok and res.done == 12 and np.all(res.f_sing <= am)
    path = write_csv(tmp_path / "c.csv", ["y", "x"], circle(12)[:, ::-1])  # column order is free
    r = run("trace", OPTIMIZED, "--ee", path)
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    assert lines[0] == "motor_l,motor_r" and len(lines) == 13
    assert np.allclose([[float(x) for x in ln.split(",")] for ln in lines[1:]],
                       np.degrees(res.outputs), atol=1e-9)


def test_plot_draws_the_path(tmp_path, circle_csv, monkeypatch):
    """The figure written holds the CSV's path (every row, in the file's units) and a cross at the refused
    row, on each end-effector map; the PNG is that figure."""
    import matplotlib.image

    import linkopt.viz as viz

    drawn, real_render = [], viz.render
    monkeypatch.setattr(viz, "render", lambda fig, fmt: drawn.append(fig) or real_render(fig, fmt))
    png = tmp_path / "path.png"
    r = run("trace", FIVE_BAR, "--ee", circle_csv, "--plot", png, "--resolution", "8")
    assert r.exit_code == 1  # refused, but the plot shows where
    row = int(r.stderr.split("refused: row ")[1].split()[0]) - 1  # as the message names it (1-based)
    pts = circle()
    (fig,) = drawn
    axes = [ax for ax in fig.axes if any(ln.get_label() == "path" for ln in ax.get_lines())]
    assert axes
    for ax in axes:
        lines = {ln.get_label(): ln for ln in ax.get_lines()}
        np.testing.assert_allclose(np.c_[lines["path"].get_xdata(), lines["path"].get_ydata()], pts, atol=1e-9)
        np.testing.assert_allclose([lines["refused here"].get_xdata()[0], lines["refused here"].get_ydata()[0]],
                                   pts[row], atol=1e-9)
    image = matplotlib.image.imread(png)
    width, height = fig.get_size_inches() * fig.dpi
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and image.shape[0] > 100 and image.shape[1] > 100
    assert abs(image.shape[1] / image.shape[0] - width / height) < 0.02  # the figure's aspect


@pytest.mark.parametrize("text, where, words", [
    ("", ":1:", "empty file"),
    ("x,y\n", ":1:", "no rows after the header"),
    ("x,y\n1,80\n2,abc\n", ":3:", "column y: 'abc' is not a finite number"),
    ("x,y\n1,80\n2\n", ":3:", "1 cell, expected 2"),
    ("x,y\n1,80,3\n", ":2:", "3 cells, expected 2"),
    ("x\n1\n", ":1:", "missing column y"),
    ("t,x,yy\n0,1,80\n", ":1:", "unknown column 'yy'; did you mean 'y'?"),
    ("1,80\n", ":1:", "the first row must be a header"),
    ("x,y,x\n1,2,3\n", ":1:", "column 'x' is named twice"),
    ("x,y\n1,nan\n", ":2:", "'nan' is not a finite number"),
])
def test_bad_csv_exit_2_with_file_line(tmp_path, text, where, words):
    path = tmp_path / "bad.csv"
    path.write_text(text)
    r = run("trace", OPTIMIZED, "--ee", path)
    assert r.exit_code == 2, r.output
    msg = r.stderr.strip()
    assert len(msg.splitlines()) == 1 and f"bad.csv{where}" in msg and words in msg, msg


def test_bad_usage_exit_2(tmp_path, circle_csv):
    r = run("trace", OPTIMIZED)
    assert r.exit_code == 2 and "give exactly one of --ee" in r.stderr
    r = run("trace", OPTIMIZED, "--ee", tmp_path / "missing.csv")
    assert r.exit_code == 2 and "missing.csv: no such file" in r.stderr
    taken = tmp_path / "taken.csv"
    taken.write_text("x")
    r = run("trace", OPTIMIZED, "--ee", circle_csv, "-o", taken)
    assert r.exit_code == 2 and "exists; use --force" in r.stderr and taken.read_text() == "x"
    r = run("trace", OPTIMIZED, "--ee", circle_csv, "-o", tmp_path)
    assert r.exit_code == 2 and "is a folder" in r.stderr


def test_table_round_trip_and_comments():
    text = format_table(["a", "b"], [[1.0, 0.1 + 0.2], [3.0, -1e-300]], time=[0.0, 0.5])
    t = parse_table("# a comment\n\n" + text, ["b", "a"])
    assert t.time_name == "t" and list(t.time) == [0.0, 0.5] and tuple(t.lines) == (4, 5)
    assert t.values.tolist() == [[0.1 + 0.2, 1.0], [-1e-300, 3.0]]
    with pytest.raises(MechanismError, match=r"give one time column"):
        parse_table("t,time,a\n0,0,1\n", ["a"])
