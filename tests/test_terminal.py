"""Every long command, run as a person runs it: in a real (pseudo-)terminal, 80 columns wide.

A pipe hides what a terminal shows: rich draws live displays only on a terminal, and once drew one
that wrote into itself forever (issue 20). Each command here must end, with its exit status, and
show what a person reads: the verdict, the progress while it works (a live line that fits the
width and says what it is), and on Ctrl-C typed into the terminal, exit 130 with the best design
written and no process left, also with the machine's cores busy.
"""

from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

import linkopt as lo

from terminal import run_in_terminal

ROOT = Path(__file__).resolve().parents[1]
MECHS = ROOT / "mechanisms"
LONG = "optimizer: {particles: 4, iterations: 400, patience: 400, seed: 1, workers: 2}\n"

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="pseudo-terminals are POSIX")


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("terminal")
    shutil.copy(MECHS / "five_bar.yaml", d / "five_bar.yaml")
    (d / "optimized").mkdir()
    shutil.copy(MECHS / "optimized" / "five_bar.yaml", d / "optimized" / "five_bar.yaml")
    rows = ["t,x,y"] + [f"{i / 10},{20 * math.cos(i * math.pi / 18)},{80 + 20 * math.sin(i * math.pi / 18)}"
                        for i in range(37)]
    (d / "circle.csv").write_text("\n".join(rows) + "\n")
    return d


def _fits(text: str, marker: str, width: int = 80) -> list[str]:
    """The screen lines holding ``marker``; each must fit ``width`` columns."""
    lines = [ln for ln in text.splitlines() if marker in ln]
    assert all(len(ln) <= width for ln in lines), [ln for ln in lines if len(ln) > width]
    return lines


def test_check_ends_with_its_verdict_and_shows_what_it_does(work):
    r = run_in_terminal(["check", "optimized/five_bar.yaml"], work, timeout=90)
    assert r.code == 0, r.text[-2000:]
    assert "PASS optimized/five_bar.yaml" in r.text
    assert _fits(r.text, "check five-bar: "), r.text[-2000:]  # the live line, while it checked


def test_check_dense_fails_with_the_reason_and_counts_the_cells(work):
    r = run_in_terminal(["check", "five_bar.yaml", "--dense", "40"], work, timeout=120)
    assert r.code == 1, r.text[-2000:]
    assert "FAIL five_bar.yaml: " in r.text and "dense check: 1600 cells" in r.text
    lines = _fits(r.text, "check five-bar: ")
    assert any("/1600" in ln for ln in lines), lines  # cells swept of all


def test_check_tolerance_counts_the_copies_and_says_when_they_are_too_few(work):
    r = run_in_terminal(["check", "optimized/five_bar.yaml", "--tolerance", "--trials", "12", "--workers", "1"],
                        work, timeout=180)
    assert r.code == 0, r.text[-2000:]
    lines = _fits(r.text, "certify five-bar: ")
    assert any("/12 copies" in ln for ln in lines), lines
    flat = " ".join(r.text.split())
    assert "12 of 12 copies pass; 12 copies cannot show ≥ 95 % at 95 % confidence; use --trials 73 or more" in flat


@pytest.mark.slow
def test_optimize_quick_shows_the_iterations_and_the_outcome(work, tmp_path):
    shutil.copy(work / "five_bar.yaml", tmp_path / "five_bar.yaml")
    r = run_in_terminal(["optimize", "five_bar.yaml", "-c", "five_bar_quick"], tmp_path, timeout=300)
    assert r.code == 0, r.text[-3000:]
    assert _fits(r.text, "optimize five-bar: iteration ")
    assert _fits(r.text, "  best passes, objective ")  # the live line's second line: the best so far
    assert any("certify five-bar: tolerance" in ln for ln in _fits(r.text, "certify five-bar: ")), r.text[-3000:]
    assert "wrote five_bar.optimized.yaml" in r.text
    assert "no: 6 of 9 targets out of reach" in " ".join(r.text.split())  # why the initial design fails
    assert lo.load_mechanism(tmp_path / "five_bar.optimized.yaml").name == "five-bar"


def _session(sid: int) -> list[int]:
    """The live processes of session ``sid`` (the command and every process it started)."""
    found = []
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            text = (d / "stat").read_text()
        except OSError:
            continue
        fields = text[text.rindex(")") + 2:].split()
        if fields[0] not in "ZX" and int(fields[3]) == sid:
            found.append(int(d.name))
    return found


@pytest.fixture
def busy_cores():
    """One spinning process per core, for the length of a test."""
    hogs = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(os.cpu_count() or 2)]
    yield
    for h in hogs:
        h.kill()
        h.wait()


@pytest.mark.slow
@pytest.mark.parametrize("presses, gap", [(1, 1.0), (2, 1.0), (120, 0.05)], ids=["once", "twice", "held down"])
def test_ctrl_c_in_the_terminal_writes_the_best_design_and_leaves_nothing_behind(tmp_path, busy_cores, presses,
                                                                                  gap):
    """Once, twice 1 s apart, and held down (a Ctrl-C every 50 ms until it has ended, so that one lands in
    every stage of stopping and exiting: writing the design, releasing the locks, the interpreter's exit)."""
    shutil.copy(MECHS / "five_bar.yaml", tmp_path / "five_bar.yaml")
    (tmp_path / "long.yaml").write_text(LONG)
    checkpoint = tmp_path / "five_bar.optimized.run" / "checkpoint.json"
    r = run_in_terminal(["optimize", "five_bar.yaml", "-c", "long.yaml", "--workers", "2"], tmp_path, timeout=240,
                        interrupt=lambda text, t: checkpoint.exists(), interrupts=presses, interrupt_gap=gap)
    assert r.code == 130, r.text[-3000:]
    pressed = r.events[0][0]
    assert r.seconds - pressed < 15, (r.seconds, pressed)
    assert "stopping: writing the best design so far" in r.text
    assert "Traceback" not in r.text and "Aborted" not in r.text
    assert lo.load_mechanism(tmp_path / "five_bar.optimized.yaml").name == "five-bar"
    end = time.monotonic() + 5
    while _session(r.pid) and time.monotonic() < end:
        time.sleep(0.1)
    assert _session(r.pid) == []  # the workers and multiprocessing's helpers are gone too


def test_trace_maps_the_circle_and_says_so(work, tmp_path):
    r = run_in_terminal(["trace", str(work / "optimized" / "five_bar.yaml"), "--ee", str(work / "circle.csv"), "-o",
                         "motors.csv"], tmp_path, timeout=90)
    assert r.code == 0, r.text[-2000:]
    assert "traced 37 rows to motors.csv" in r.text
    assert (tmp_path / "motors.csv").read_text().startswith("t,motor_l,motor_r")


def test_plot_draws_the_maps_and_says_where(work, tmp_path):
    r = run_in_terminal(["plot", str(work / "optimized" / "five_bar.yaml"), "--resolution", "16", "--workers", "1",
                         "-o", "p.png"], tmp_path, timeout=120)
    assert r.code == 0, r.text[-2000:]
    assert "wrote p.png" in r.text and (tmp_path / "p.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert _fits(r.text, "plot five-bar: ")


def test_solve_and_info_print_their_tables(work):
    r = run_in_terminal(["solve", "five_bar.yaml", "--motors", "motor_l=10,motor_r=-5"], work, timeout=60)
    assert r.code == 0, r.text[-2000:]
    assert "solved" in r.text and "f_sing" in r.text
    r = run_in_terminal(["info", "five_bar.yaml"], work, timeout=60)
    assert r.code == 0, r.text[-2000:]
    assert "degrees of freedom at rest: 2 with the motors free, 0 with them locked" in r.text


def test_help_fits_80_columns_without_flag_metavars(work):
    r = run_in_terminal(["check", "--help"], work, timeout=60)
    assert r.code == 0, r.text
    assert all(len(ln) <= 80 for ln in r.text.splitlines())
    assert "<bool>" not in r.text and "Examples:" in r.text
    flat = " ".join(r.text.split())
    # paragraphs reflowed to the width: no hard-wrapped line left as an orphan word
    assert "variables) is bounded: a request estimated" in flat
