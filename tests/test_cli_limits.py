"""The command line's limits and edges (issue 15, items 4, 5, 7): bounded work, checked outputs,
ranges in solve, one line and the right exit code, never a traceback."""

import errno
import json
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

import linkopt.cli.check as cli_check
import linkopt.cli.outputs as cli_outputs
from linkopt.analysis import estimate
from linkopt.analysis.budget import MAX_BYTES, MAX_SECONDS
from linkopt.cli import app
from linkopt.errors import ParameterError

ROOT = Path(__file__).parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
NECK3 = ROOT / "mechanisms" / "neck_3dof.yaml"
runner = CliRunner()


def run(*args):
    t0 = time.perf_counter()
    r = runner.invoke(app, [str(a) for a in args])
    r.seconds = time.perf_counter() - t0
    return r


def one_line_error(r, *words):
    """Exit 2, one line on stderr holding ``words``, no traceback."""
    assert r.exit_code == 2, r.output
    assert r.exception is None or isinstance(r.exception, SystemExit), repr(r.exception)
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1, r.stderr
    assert "Traceback" not in r.output
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


# --------------------------------------------------------------------------- the estimate (library)
def test_estimate_counts_items_and_finds_the_largest_request_within_the_limits():
    e = estimate("cells", 100000, 2, 4)
    assert e.count == 1e10 and not e.within
    assert e.seconds > 1e6 and e.bytes > 1e13
    ok, over = estimate("cells", e.largest, 2, 4), estimate("cells", e.largest + 1, 2, 4)
    assert ok.within and not over.within
    assert estimate("cells", 30, 2, 4).within and estimate("targets", 3, 3, 7).within  # the shipped checks
    text = e.describe()
    assert "1e+10 cells for 2 variables" in text and "GB" in text and f"at most {e.largest}" in text
    # more bodies, more work; more workers, less time (not less memory)
    assert estimate("targets", 50, 2, 8).seconds == pytest.approx(2 * estimate("targets", 50, 2, 4).seconds)
    r1, r2 = (estimate("raster cells", 100, 2, 4, multiplier=2, workers=w) for w in (1, 2))
    assert r2.seconds == pytest.approx(r1.seconds / 2) and r2.bytes == r1.bytes
    assert MAX_SECONDS == 3600 and MAX_BYTES == 4e9
    tight = estimate("cells", 10, 2, 4, max_seconds=0.1)  # 100 cells, 0.6 s
    assert not tight.within and tight.largest < 10


# --------------------------------------------------------------------------- check
@pytest.mark.parametrize("args, flag, words", [
    (["--dense", "100000"], "--dense", "1e+10 cells for 2 variables"),
    (["--samples", "10000"], "--samples", "1e+08 targets for 2 variables"),
])
def test_check_refuses_a_request_beyond_the_limits_before_any_work(args, flag, words):
    r = run("check", FIVE_BAR, *args)
    line = one_line_error(r, flag, words, "at most", "--no-limit")
    assert r.seconds < 10  # refused at once, not after 5 GB
    assert "GB" in line and r.stdout == ""
    r = run("check", FIVE_BAR, "--json", *args)
    one_line_error(r, flag)
    assert r.stdout == ""


def test_check_limits_the_configured_targets_too(tmp_path):
    cfg = tmp_path / "big.yaml"
    # within the configuration's own range (2-1000), beyond the work bound for the five-bar (~244)
    cfg.write_text("sampling:\n  per_dimension: 900\n")
    r = run("check", FIVE_BAR, "-c", cfg)
    one_line_error(r, "big.yaml", "sampling.per_dimension", "900 per variable", "--no-limit")


def test_check_no_limit_goes_past_the_limit_and_ctrl_c_exits_130(monkeypatch):
    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr("linkopt.usecases.check_design", interrupted)
    r = run("check", FIVE_BAR, "--samples", "10000", "--no-limit")
    assert r.exit_code == 130, r.output
    assert "interrupted" in r.stderr and "Traceback" not in r.output


def test_check_guard_a_parameter_error_is_one_line_exit_2(monkeypatch):
    def bad(*a, **k):
        raise ParameterError("samples", "a bad value")

    monkeypatch.setattr("linkopt.usecases.check_design", bad)
    r = run("check", FIVE_BAR, "--samples", "2")
    one_line_error(r, "--samples", "a bad value")


def test_check_a_missing_file_with_json_prints_nothing_on_stdout(tmp_path):
    r = run("check", tmp_path / "nope.yaml", "--json")
    one_line_error(r, "nope.yaml")
    assert r.stdout == ""


def test_check_exit_codes_are_kept():
    """1 still means "the design fails" (five_bar's initial design does), 0 passes."""
    r = run("check", FIVE_BAR, "--samples", "2", "--json")
    assert r.exit_code == 1 and json.loads(r.stdout)["ok"] is False


# --------------------------------------------------------------------------- plot
@pytest.mark.parametrize("args, flag, words", [
    (["--sections", "1000"], "--sections", "1000 sections of 2 maps"),
    (["--resolution", "1000"], "--resolution", "1000 cells per axis"),
    (["--resolution", "100000"], "--resolution", "at most"),
])
def test_plot_refuses_maps_beyond_the_limits_before_any_work(tmp_path, args, flag, words):
    r = run("plot", NECK3, "-o", tmp_path / "x.png", "--workers", "1", *args)
    one_line_error(r, flag, words, "raster cells", "--no-limit")
    assert r.seconds < 10 and not (tmp_path / "x.png").exists()


def test_plot_no_limit_goes_past_the_limit(tmp_path, monkeypatch):
    import linkopt.viz as viz

    def interrupted(*a, **k):
        raise KeyboardInterrupt

    monkeypatch.setattr(viz, "design_figure", interrupted)
    r = run("plot", NECK3, "-o", tmp_path / "x.png", "--sections", "1000", "--no-limit")
    assert r.exit_code == 130, r.output


def test_plot_output_naming_a_folder_is_refused_before_reading_the_input(tmp_path):
    r = run("plot", tmp_path / "missing.yaml", "-o", tmp_path)
    one_line_error(r, "-o", "is a folder")
    (tmp_path / "maps.png").mkdir()
    one_line_error(run("plot", FIVE_BAR, "-o", tmp_path / "maps.png", "--force"), "-o", "is a folder")
    (tmp_path / "file").write_text("")
    one_line_error(run("plot", FIVE_BAR, "-o", tmp_path / "file" / "x.png"), "-o", "is a file, not a folder")


def _no_work(monkeypatch):
    import linkopt.viz as viz

    def never(*a, **k):
        raise AssertionError("the maps were computed before the output was checked")

    monkeypatch.setattr(viz, "design_figure", never)
    monkeypatch.setattr(viz, "boundary_motion_gif", never)


@pytest.mark.parametrize("out", ["x.png", "x.gif"])
def test_plot_read_only_folder_is_refused_before_any_work(tmp_path, monkeypatch, out):
    def read_only(folder):
        raise OSError(errno.EROFS, "Read-only file system")

    monkeypatch.setattr(cli_outputs, "_probe", read_only)
    _no_work(monkeypatch)
    r = run("plot", FIVE_BAR, "-o", tmp_path / "sub" / out)
    one_line_error(r, "-o", "cannot write into", "Read-only file system")


def test_plot_full_disk_is_refused_before_any_work(tmp_path, monkeypatch):
    class Usage:
        free = 0

    monkeypatch.setattr(cli_outputs.shutil, "disk_usage", lambda p: Usage())
    _no_work(monkeypatch)
    one_line_error(run("plot", FIVE_BAR, "-o", tmp_path / "x.png"), "-o", "disk is full")


def test_plot_a_failing_final_write_is_one_line_and_leaves_the_old_file(tmp_path, monkeypatch):
    png = tmp_path / "d.svg"
    png.write_text("old")

    def full(path, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(cli_outputs, "write_atomic", full)
    r = run("plot", FIVE_BAR, "--space", "none", "--draw", "-o", png, "--force")
    one_line_error(r, "-o", f"cannot write {png}", "No space left on device")
    assert png.read_text() == "old"


# --------------------------------------------------------------------------- solve
def test_solve_refuses_a_motor_beyond_its_range_unless_allowed():
    r = run("solve", FIVE_BAR, "--motors", "motor_l=200")
    one_line_error(r, "--motors", "motor_l=200", "[-150, 150] deg", "joints.motor_l.motor.range",
                   "--allow-out-of-range")
    assert r.stdout == ""
    r = run("solve", FIVE_BAR, "--motors", "motor_l=150,motor_r=-150", "--json")  # the range's ends are in it
    assert r.exit_code in (0, 1) and "beyond" not in r.stderr
    r = run("solve", FIVE_BAR, "--motors", "motor_l=200", "--allow-out-of-range", "--json")
    assert r.exit_code in (0, 1), r.output
    assert json.loads(r.stdout)["kind"] == "forward"


def test_solve_warns_for_an_end_effector_outside_the_box_and_solves():
    r = run("solve", FIVE_BAR, "--ee", "x=0,y=150", "--json")
    assert r.exit_code == 1  # unreachable, as before
    assert "warning" in r.stderr and "y=150" in r.stderr and "[50, 110] mm" in r.stderr
    assert json.loads(r.stdout)["kind"] == "backward"
    r = run("solve", FIVE_BAR, "--ee", "x=0,y=90", "--json")
    assert r.exit_code == 0 and "warning" not in r.stderr


# --------------------------------------------------------------------------- bench
def test_bench_write_naming_a_file_is_refused_before_any_work(tmp_path):
    f = tmp_path / "table"
    f.write_text("")
    r = run("bench", "--table", "--examples", "five_bar", "--write", f)
    one_line_error(r, "--write", "is a file, not a folder")
    assert r.seconds < 10
