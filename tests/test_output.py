"""What the command line says, piped or at a terminal (issue 14 item 6): --quiet/--verbose, an honest
ETA, lines while --plots writes and on Ctrl-C, JSON in the file's units, plain piped tables, a cp1252
stdout, plot --before of another mechanism, bench --examples without --table."""

import json
import os
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

import linkopt.optimize  # where the command looks optimize_design up (inside the command)
import linkopt.cli.optimize as opt_mod
from linkopt.analysis import TERMS
from linkopt.optimize import standing_words
from linkopt.cli import app
from linkopt.cli.render import safe_text

ROOT = Path(__file__).parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
NECK = ROOT / "mechanisms" / "neck_2dof.yaml"
runner = CliRunner()
BOX = set("│┃━─┏┓┗┛╭╮╰╯┡┩└┘")


def run(*args):
    return runner.invoke(app, [str(a) for a in args])


@pytest.fixture
def tiny(tmp_path):
    """five_bar.yaml in tmp_path and a configuration of one iteration of 2 particles on 2² targets."""
    shutil.copy(FIVE_BAR, tmp_path / "five_bar.yaml")
    (tmp_path / "tiny.yaml").write_text("sampling: {per_dimension: 2}\n"
                                        "optimizer: {particles: 2, iterations: 1, seed: 3, workers: 1}\n")
    return tmp_path / "five_bar.yaml", tmp_path / "tiny.yaml"


# --------------------------------------------------------------------------- piped tables, encodings

def test_piped_tables_are_plain_lines_without_boxes():
    r = run("solve", FIVE_BAR, "--motors", "motor_l=5")
    assert r.exit_code == 0, r.output
    assert not BOX & set(r.stdout), r.stdout
    assert "motor motor_l\t5\tdeg" in r.stdout
    assert "quaternion [w, x, y, z]" in r.stdout  # rich markup no longer eats the header's brackets
    assert all(len(line) < 140 or "\t" in line for line in r.stdout.splitlines())


def test_a_long_piped_line_is_not_wrapped():
    r = run("check", FIVE_BAR, "--samples", "2")
    assert r.exit_code == 1, r.output
    fail = [line for line in r.stdout.splitlines() if line.startswith("FAIL")]
    assert len(fail) == 1 and len(fail[0]) > 140 and fail[0].endswith(")"), r.stdout


def test_safe_text_spells_what_the_encoding_lacks():
    assert safe_text("σ_min, α− = 3 …", "cp1252") == "sigma_min, alpha- = 3 ..."
    assert safe_text("σ ✓", "ascii") == "sigma ?"
    assert safe_text("σ", "utf-8") == "σ"


@pytest.mark.parametrize("args, code, words", [
    (["solve", str(FIVE_BAR), "--motors", "motor_l=5"], 0, ["sigma_min FK", "solved"]),
    (["check", str(ROOT / "mechanisms" / "optimized" / "five_bar.yaml"), "--samples", "2"], 0, ["alpha- ="]),
])
def test_a_cp1252_stdout_gets_ascii_spellings(args, code, words):
    env = {**os.environ, "PYTHONIOENCODING": "cp1252", "PYTHONPATH": str(ROOT)}
    r = subprocess.run([sys.executable, "-m", "linkopt", *args], capture_output=True, env=env, timeout=120)
    stdout, stderr = r.stdout.decode("cp1252"), r.stderr.decode("cp1252")
    assert r.returncode == code, stderr
    assert "Traceback" not in stderr and "Error" not in stderr, stderr
    for w in words:
        assert w in stdout, stdout


# --------------------------------------------------------------------------- --quiet / --verbose

def test_solve_quiet_prints_only_the_result_line():
    r = run("solve", FIVE_BAR, "--motors", "motor_l=5", "--quiet")
    assert r.exit_code == 0, r.output
    assert r.stdout.strip() == "solved" and r.stderr == ""


def test_solve_verbose_says_how_the_path_went():
    r = run("solve", NECK, "--motors", "motor_l=15", "-v")
    assert r.exit_code == 0, r.output
    assert "forward path from rest: 100% of the way" in r.stderr


@pytest.mark.parametrize("command", [["solve", str(FIVE_BAR), "--motors", "motor_l=5"], ["optimize", str(FIVE_BAR)]])
def test_quiet_and_verbose_together_are_refused(command):
    r = run(*command, "-q", "-v")
    assert r.exit_code == 2
    assert r.stderr.strip() == "error: command line: give at most one of --quiet and --verbose"


def test_optimize_quiet_prints_only_the_result_line(tiny):
    file, cfg = tiny
    r = run("optimize", file, "-c", cfg, "--quiet")
    assert r.exit_code == 1, r.output  # one iteration does not make it pass
    assert r.stderr == ""
    lines = r.stdout.splitlines()
    assert len(lines) == 1 and lines[0].startswith("iteration limit reached; 1 iteration,"), r.stdout
    assert lines[0].endswith("wrote " + str(file.with_name("five_bar.optimized.yaml")))


def test_optimize_verbose_json_has_iteration_lines_and_file_units(tiny):
    """--verbose: progress even with --json; before.reference_length in the file's units, as in check --json."""
    file, cfg = tiny
    r = run("optimize", file, "-c", cfg, "--json", "--verbose")
    assert r.exit_code == 1, r.output
    assert "iteration 1/1: best fails: " in r.stderr and "(f_design " in r.stderr
    assert "ETA ≤ 0 s (the iteration limit; patience may stop it earlier)" in r.stderr
    before = json.loads(r.stdout)["before"]
    chk = run("check", FIVE_BAR, "--samples", "2", "--json")
    assert chk.exit_code == 1, chk.output
    assert before["reference_length"] == pytest.approx(json.loads(chk.stdout)["reference_length"], rel=1e-12)
    assert before["reference_length"] > 50  # mm (the five-bar's file unit), not 0.1 m


def test_optimize_json_alone_prints_no_progress(tiny):
    file, cfg = tiny
    r = run("optimize", file, "-c", cfg, "--json")
    assert r.exit_code == 1, r.output
    assert "iteration" not in r.stderr


# --------------------------------------------------------------------------- ETA, Ctrl-C, --plots

def test_eta_is_an_upper_bound_then_by_patience():
    info = {"eta": 1620.0, "eta_patience": None, "stale": 0, "patience": 15}
    assert opt_mod._eta(info) == (1620.0, "≤", "≤ 27.0 min (the iteration limit; patience may stop it earlier)")
    info.update(eta_patience=150.0, stale=5)
    assert opt_mod._eta(info) == (150.0, "≈", "≈ 2.5 min if the best does not improve again "
                                              "(5/15 iterations without improvement)")


def test_the_best_design_is_shown_as_ranked_so_that_it_only_falls():
    """Failing: the unreached targets, then the objective; passing: the objective (not an f_design that may
    rise when a design reaching more targets takes the lead)."""
    fails = {"best_passes": False, "best_unreached": 3, "targets": 9, "best_objective": 17.12}
    terms = tuple(TERMS.values())
    assert standing_words(terms, fails) == "best fails: 3/9 targets unreached, objective 17.12"
    assert standing_words(terms, {**fails, "best_unreached": 0}) == "best fails: objective 17.12"
    assert standing_words(terms, {**fails, "best_passes": True, "best_objective": 0.0441}) == \
        "best passes, objective 0.0441"


def test_ctrl_c_says_it_is_stopping_and_the_callback_has_patience_fields(tiny, monkeypatch):
    file, cfg = tiny
    real, seen = linkopt.optimize.optimize_design, []

    def interrupted(*args, **kwargs):
        cb = kwargs.pop("callback")

        def after(info):
            seen.append(info)
            cb(info)
            signal.raise_signal(signal.SIGINT)  # Ctrl-C once the first iteration is done

        return real(*args, callback=after, **kwargs)

    monkeypatch.setattr("linkopt.optimize.optimize_design", interrupted)
    cfg.write_text(cfg.read_text().replace("iterations: 1,", "iterations: 3,"))  # the Ctrl-C lands in the swarm
    r = run("optimize", file, "-c", cfg)
    assert r.exit_code == 130, r.output
    assert "stopping: writing the best design so far …" in r.stderr
    assert file.with_name("five_bar.optimized.yaml").exists()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # put back
    info = seen[0]
    assert info["passes"] is False and info["stale"] in (0, 1) and info["patience"] == 5
    assert info["eta_patience"] is None


def test_plots_say_they_are_being_written(tiny, monkeypatch):
    import linkopt.viz

    file, cfg = tiny
    monkeypatch.setattr(linkopt.viz, "write_before_after", lambda *args: [])
    r = run("optimize", file, "-c", cfg, "--plots")
    assert r.exit_code == 1, r.output
    run_dir = file.with_name("five_bar.optimized.run")
    assert f"writing before/after maps into {run_dir} …" in r.stderr


# --------------------------------------------------------------------------- refused combinations

def test_plot_before_of_another_mechanism_is_refused(tmp_path):
    r = run("plot", FIVE_BAR, "--before", NECK, "-o", tmp_path / "x.png")
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "--before" in lines[0] and "is not the same mechanism" in lines[0], r.stderr
    assert "bodies are crank_l, crank_r, rod_l, rod_r, head" in lines[0]
    assert not (tmp_path / "x.png").exists()


def test_plot_before_with_the_same_names_is_accepted(tmp_path):
    r = run("plot", ROOT / "mechanisms" / "optimized" / "five_bar.yaml", "--before", FIVE_BAR, "--space", "none",
            "--draw", "-o", tmp_path / "x.png")
    assert r.exit_code == 0, r.output
    assert (tmp_path / "x.png").exists()


@pytest.mark.parametrize("flag, value", [("--examples", "five_bar"), ("--write", "somewhere")])
def test_bench_table_flags_without_table_are_refused(flag, value, tmp_path):
    r = run("bench", flag, tmp_path / value if flag == "--write" else value)
    assert r.exit_code == 2, r.output
    assert r.stderr.strip() == (f"error: command line: {flag} needs --table (it applies to the paper's Table I); "
                                "add --table")


def test_check_quiet_prints_only_the_verdict_and_verbose_names_each_file():
    r = run("check", FIVE_BAR, ROOT / "mechanisms" / "optimized" / "five_bar.yaml", "--samples", "2", "--quiet")
    assert r.exit_code == 1, r.output
    lines = [ln for ln in r.stdout.splitlines() if ln.strip()]
    assert len(lines) == 2 and lines[0].startswith("FAIL") and lines[1].startswith("PASS"), r.stdout
    r = run("check", FIVE_BAR, "--samples", "2", "--verbose", "--json")
    assert r.exit_code == 1
    assert f"checking {FIVE_BAR}" in r.stderr and json.loads(r.stdout)["ok"] is False
    r = run("check", FIVE_BAR, "-q", "-v")
    assert r.exit_code == 2 and "at most one of --quiet and --verbose" in r.stderr


def test_bracketed_expected_forms_survive_in_error_messages(tmp_path):
    """rich markup used to eat '[x, y, z]' and '[lo, hi]' from the commonest loader messages (issue 14 item 3)."""
    text = FIVE_BAR.read_text()
    bad = tmp_path / "axis.yaml"
    bad.write_text(text.replace("axis: [0, 0, 1]}", "axis: z}", 1))
    r = run("check", bad)
    assert r.exit_code == 2 and "expected an axis [x, y, z], got 'z'" in r.stderr, r.stderr
