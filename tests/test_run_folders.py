"""Run folders that are safe and resumes that refuse to mix (issue 15 items 1-3, 5; issue 14 item 4):
the manifest and --force, locks, writability checks, the final write failing, the checkpoint's record
of its problem, corrupt checkpoints, --seed."""

from __future__ import annotations

import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import linkopt.optimize  # where the command looks optimize_design up (inside the command)
import linkopt as lo
from linkopt.cli import app
from linkopt.errors import ParameterError
from linkopt.io import load_mechanism, resolve_config
from linkopt.optimize import (
    CHECKPOINT,
    FORMAT,
    HISTORY,
    LOCK,
    MANIFEST,
    CheckpointError,
    RunFolderError,
    optimize_design,
    output_lock_path,
    prepare_run,
)

ROOT = Path(__file__).parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
SMALL = {"sampling": {"per_dimension": 2}, "optimizer": {"particles": 3, "iterations": 2, "seed": 11, "workers": 1}}
SMALL_YAML = "sampling: {per_dimension: 2}\noptimizer: {particles: 3, iterations: 1, seed: 11, workers: 1}\n"
runner = CliRunner()


@pytest.fixture(scope="module")
def mech():
    return load_mechanism(FIVE_BAR)


@pytest.fixture(scope="module")
def cfg(mech):
    return resolve_config(mech, None, SMALL)


@pytest.fixture(scope="module")
def one_iteration(mech, cfg, tmp_path_factory):
    """A run folder holding the checkpoint of a two-iteration run interrupted after its first iteration."""
    run = tmp_path_factory.mktemp("base") / "run"

    def ctrl_c(info):
        raise KeyboardInterrupt

    assert optimize_design(mech, cfg, run_dir=run, callback=ctrl_c).status == 2
    return run


@pytest.fixture
def saved(one_iteration, tmp_path):
    """A fresh copy of `one_iteration`'s run folder."""
    run = tmp_path / "run"
    shutil.copytree(one_iteration, run)
    return run


def summary(res):
    return (res.x.tolist(), res.objective, res.evaluations, [h["best_objective"] for h in res.history])


def workdir(tmp_path: Path) -> tuple[Path, Path]:
    src = tmp_path / "five_bar.yaml"
    src.write_text(FIVE_BAR.read_text())
    conf = tmp_path / "small.yaml"
    conf.write_text(SMALL_YAML)
    return src, conf


def completed(r, iterations: int = 1) -> None:
    """The run went through to its iteration limit, not refused: exit 1 (after SMALL's iterations the
    five-bar does not pass yet; seeds 3 and 11 alike), the last line saying so, the design written."""
    assert r.exit_code == 1, r.output
    assert "Traceback" not in r.output and "error:" not in r.stderr, r.output
    last = r.stdout.strip().splitlines()[-1]
    done = f"iteration limit reached; {iterations} iteration{'' if iterations == 1 else 's'},"
    assert last.startswith("wrote ") and done in r.stdout, r.stdout


def snapshot(folder: Path) -> dict:
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None) for p in sorted(folder.rglob("*"))}


# --------------------------------------------------------------------------- item 1: --force and the manifest
def test_force_on_the_working_folder_never_deletes_the_input_or_anything_else(tmp_path, monkeypatch):
    """`optimize F --run-dir .` then `optimize F --run-dir . --force` (issue 15 item 1: rmtree('.'))."""
    src, conf = workdir(tmp_path)
    (tmp_path / "notes.txt").write_text("mine")
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "data.csv").write_text("1,2\n")
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["optimize", "five_bar.yaml", "-c", "small.yaml", "--run-dir", "."])
    completed(r)
    manifest = json.loads((tmp_path / MANIFEST).read_text())
    assert manifest["created_folder"] is False and CHECKPOINT in manifest["files"] and "linkopt" in manifest
    before = snapshot(tmp_path)
    r = runner.invoke(app, ["optimize", "five_bar.yaml", "-c", "small.yaml", "--run-dir", ".", "--force"])
    assert r.exit_code == 2, r.output
    msg = " ".join(r.stderr.split())
    assert "files linkopt did not write" in msg and "five_bar.yaml" in msg and "sub/" in msg and "notes.txt" in msg
    assert "Traceback" not in r.output
    assert snapshot(tmp_path) == before  # nothing removed, not even linkopt's own files
    assert not (tmp_path / LOCK).exists()  # the refused run released its lock


def test_force_removes_only_the_files_the_manifest_lists(tmp_path):
    src, conf = workdir(tmp_path)
    args = ["optimize", str(src), "-c", str(conf)]
    completed(runner.invoke(app, args))
    rdir = tmp_path / "five_bar.optimized.run"
    assert {p.name for p in rdir.iterdir()} == {CHECKPOINT, HISTORY, MANIFEST}
    manifest = json.loads((rdir / MANIFEST).read_text())
    assert manifest["config"]["optimizer"]["particles"] == 3  # the resolved configuration
    assert manifest["commands"] == [f"linkopt optimize {src} --config {conf}"]
    (rdir / "my_notes.txt").write_text("keep me")
    r = runner.invoke(app, [*args, "--force"])
    assert r.exit_code == 2 and "my_notes.txt" in r.stderr
    assert (rdir / "my_notes.txt").read_text() == "keep me" and (rdir / CHECKPOINT).exists()
    (rdir / "my_notes.txt").unlink()
    r = runner.invoke(app, [*args, "--force"])  # only linkopt's files: started over
    completed(r)
    assert len(json.loads((rdir / MANIFEST).read_text())["commands"]) == 1  # the old run's files went


def test_force_on_a_run_folder_of_an_older_linkopt(tmp_path):
    """No manifest: replaced when it holds checkpoint.json and history.csv only, else refused."""
    src, conf = workdir(tmp_path)
    rdir = tmp_path / "old.run"
    rdir.mkdir()
    (rdir / CHECKPOINT).write_text('{"version": 1}')
    (rdir / HISTORY).write_text("iteration\n")
    (rdir / "results.txt").write_text("mine")
    args = ["optimize", str(src), "-c", str(conf), "--run-dir", str(rdir), "--force"]
    r = runner.invoke(app, args)
    assert r.exit_code == 2 and "results.txt" in r.stderr and "older linkopt" in " ".join(r.stderr.split())
    assert (rdir / "results.txt").exists() and (rdir / CHECKPOINT).read_text() == '{"version": 1}'
    (rdir / "results.txt").unlink()
    r = runner.invoke(app, args)
    completed(r)
    assert json.loads((rdir / CHECKPOINT).read_text())["version"] == FORMAT and (rdir / MANIFEST).exists()


# --------------------------------------------------------------------------- item 2 (and 3): locks
@pytest.fixture
def live_pid():
    p = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    yield p.pid
    p.kill()
    p.wait()


def _lock(path: Path, pid: int) -> None:
    import socket

    path.write_text(json.dumps({"pid": pid, "host": socket.gethostname(), "started": "then"}))


def test_a_second_run_on_a_live_run_folder_is_refused_and_force_deletes_nothing(saved, tmp_path, live_pid):
    _lock(saved / LOCK, live_pid)
    before = snapshot(saved)
    src, _ = workdir(tmp_path)
    for force in (False, True):
        with pytest.raises(RunFolderError) as e:
            prepare_run(src, tmp_path / "out.yaml", saved, force=force)
        assert e.value.reason == "locked" and f"PID {live_pid}" in str(e.value)
    assert snapshot(saved) == before
    r = runner.invoke(app, ["optimize", str(src), "-o", str(tmp_path / "out.yaml"), "--run-dir", str(saved), "--force"])
    assert r.exit_code == 2 and f"PID {live_pid}" in r.stderr and "Traceback" not in r.output
    assert snapshot(saved) == before


def test_two_runs_on_one_output_with_other_run_folders_are_refused(tmp_path, live_pid):
    src, _ = workdir(tmp_path)
    out = tmp_path / "out.yaml"
    _lock(output_lock_path(out), live_pid)
    with pytest.raises(RunFolderError) as e:
        prepare_run(src, out, tmp_path / "second.run")
    assert e.value.reason == "locked" and f"PID {live_pid}" in str(e.value) and str(out) in str(e.value)
    assert not (tmp_path / "second.run").exists()  # the folder it had created is gone again


def test_a_stale_lock_is_taken_over_and_every_lock_is_released(tmp_path):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    src, _ = workdir(tmp_path)
    rdir = tmp_path / "r.run"
    rdir.mkdir()
    _lock(rdir / LOCK, dead.pid)
    with prepare_run(src, tmp_path / "o.yaml", rdir) as run:
        assert json.loads((rdir / LOCK).read_text())["pid"] == os.getpid()
        assert output_lock_path(run.output).exists()
    assert not (rdir / LOCK).exists() and not output_lock_path(run.output).exists()


def test_the_cli_releases_its_locks_on_errors(tmp_path, monkeypatch):
    import linkopt.cli.optimize as opt_mod

    def boom(*a, **k):
        raise RuntimeError("unexpected")

    monkeypatch.setattr("linkopt.optimize.optimize_design", boom)
    src, conf = workdir(tmp_path)
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf)])
    assert isinstance(r.exception, RuntimeError)
    assert not (tmp_path / "five_bar.optimized.run" / LOCK).exists()
    assert not output_lock_path(tmp_path / "five_bar.optimized.yaml").exists()


def test_a_real_second_run_is_refused_naming_the_first_and_ctrl_c_releases_the_lock(tmp_path):
    src, conf = workdir(tmp_path)
    rdir = tmp_path / "five_bar.optimized.run"
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    # a run that cannot stop by itself before the Ctrl-C (compiled, 200 small iterations take ~30 s;
    # by patience it would stop after ~2 s)
    long_conf = tmp_path / "long.yaml"
    long_conf.write_text(SMALL_YAML.replace("workers: 1}", "workers: 1, patience: 100000}"))
    first = subprocess.Popen([sys.executable, "-m", "linkopt", "optimize", str(src), "-c", str(long_conf),
                              "--iterations", "200"], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        deadline = time.time() + 60
        while not (rdir / CHECKPOINT).exists() and time.time() < deadline:
            time.sleep(0.1)
        assert (rdir / LOCK).exists()
        r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--force"])
        assert r.exit_code == 2 and f"PID {first.pid}" in r.stderr
        assert (rdir / CHECKPOINT).exists()  # the live run's folder is kept
        first.send_signal(signal.SIGINT)
        assert first.wait(60) == 130
    finally:
        first.kill()
        first.wait()
    assert not (rdir / LOCK).exists() and not output_lock_path(tmp_path / "five_bar.optimized.yaml").exists()
    assert lo.load_mechanism(tmp_path / "five_bar.optimized.yaml").name == "five-bar"


# --------------------------------------------------------------------------- item 3: checks before any work
def _no_work(monkeypatch):
    import linkopt.cli.optimize as opt_mod

    def never(*a, **k):
        raise AssertionError("the optimization ran")

    monkeypatch.setattr("linkopt.optimize.optimize_design", never)


def test_output_naming_a_folder_and_run_dir_naming_a_file(tmp_path, monkeypatch):
    _no_work(monkeypatch)
    src, conf = workdir(tmp_path)
    (tmp_path / "outdir").mkdir()
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "-o", str(tmp_path / "outdir")])
    assert r.exit_code == 2 and "is a folder" in r.stderr and "-o" in r.stderr and "Traceback" not in r.output
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--run-dir", str(conf)])
    assert r.exit_code == 2 and "is a file" in r.stderr and "--run-dir" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["five_bar.yaml", "outdir", "small.yaml"]


def test_a_read_only_output_folder_is_refused_before_any_work(tmp_path, monkeypatch):
    _no_work(monkeypatch)
    src, conf = workdir(tmp_path)
    ro = tmp_path / "ro"
    ro.mkdir()
    real_open = os.open

    def read_only(path, flags, mode=0o777, **kw):
        if Path(path).parent == ro:
            raise PermissionError(errno.EACCES, "Permission denied", str(path))
        return real_open(path, flags, mode, **kw)

    monkeypatch.setattr("linkopt.optimize.folder.os.open", read_only)
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "-o", str(ro / "out.yaml"),
                            "--run-dir", str(tmp_path / "run")])
    assert r.exit_code == 2 and f"{ro}: is not writable (Permission denied)" in r.stderr
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--run-dir", str(ro)])
    assert r.exit_code == 2 and "is not writable" in r.stderr
    assert not (tmp_path / "run").exists()


def _full_disk(monkeypatch, full: set[Path]):
    import linkopt.optimize.run as run_mod

    real = run_mod.write_optimized

    def write(path, *a, **k):
        if Path(path).parent in full:
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return real(path, *a, **k)

    monkeypatch.setattr(run_mod, "write_optimized", write)


def test_a_full_disk_at_the_end_writes_the_design_into_the_run_folder(tmp_path, monkeypatch):
    src, conf = workdir(tmp_path)
    out = tmp_path / "o" / "out.yaml"
    out.parent.mkdir()
    _full_disk(monkeypatch, {out.parent})
    rdir = tmp_path / "run"
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "-o", str(out), "--run-dir", str(rdir)])
    assert r.exit_code == 1 and "Traceback" not in r.output
    line = [x for x in r.stderr.splitlines() if "error:" in x]
    assert len(line) == 1 and "No space left on device" in line[0] and "instead" in line[0]
    assert lo.load_mechanism(rdir / "out.yaml").name == "five-bar" and (rdir / CHECKPOINT).exists()
    assert "out.yaml" in json.loads((rdir / MANIFEST).read_text())["files"]  # --force may remove it later


def test_a_full_disk_everywhere_keeps_the_checkpoint_and_says_so(tmp_path, monkeypatch):
    src, conf = workdir(tmp_path)
    rdir = tmp_path / "run"
    _full_disk(monkeypatch, {tmp_path, rdir})
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--run-dir", str(rdir)])
    assert r.exit_code == 1 and "Traceback" not in r.output and "--resume" in r.stderr
    assert (rdir / CHECKPOINT).exists() and not (tmp_path / "five_bar.optimized.yaml").exists()


def test_a_checkpoint_that_cannot_be_written_mid_run_is_one_line(tmp_path, monkeypatch):
    import linkopt.optimize.run as run_mod

    real = run_mod.write_atomic

    def full(path, data):
        if Path(path).name == CHECKPOINT:
            raise OSError(errno.ENOSPC, "No space left on device")  # as a failing write() says it: no file name
        return real(path, data)

    monkeypatch.setattr(run_mod, "write_atomic", full)
    src, conf = workdir(tmp_path)
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf)])
    assert r.exit_code == 1 and "Traceback" not in r.output
    line = " ".join(r.stderr.split())
    assert f"{tmp_path / 'five_bar.optimized.run' / CHECKPOINT}: cannot write the run's files (No space left" in line
    assert "no checkpoint was written" in line


# --------------------------------------------------------------------------- item 4: resume refuses to mix
def _changed(tmp_path: Path, old: str, new: str):
    text = FIVE_BAR.read_text()
    assert old in text
    p = tmp_path / "changed.yaml"
    p.write_text(text.replace(old, new, 1))
    return load_mechanism(p)


@pytest.mark.parametrize("old, new, what", [
    ("coordinate: x, range: [-30, 30]", "coordinate: x, range: [-30, 31]", "end_effector x: range differs"),
    ("half_base: {value: 40, bounds: [15, 80]", "half_base: {value: 40, bounds: [15, 81]", "design half_base: bounds"),
    ("at: [-40, 0, 0]", "at: [-40, 1, 0]", "joints motor_l: at differs"),  # not a design field
    ("  tip_y:     {value: 100, bounds: [60, 160], moves: [{joint: tip, field: at.y}]}", "", "design tip_y removed"),
])
def test_resume_refuses_a_changed_mechanism(saved, cfg, tmp_path, old, new, what):
    other = _changed(tmp_path, old, new)
    with pytest.raises(CheckpointError) as e:
        optimize_design(other, cfg, run_dir=saved, resume=True)
    assert e.value.reason == "checkpoint_changed" and "the mechanism changed since the checkpoint" in e.value.message
    assert what in e.value.message, e.value.message


def test_source_description_and_name_are_not_the_mechanism(saved, mech, cfg):
    from dataclasses import replace

    renamed = replace(mech, source="elsewhere.yaml", description="other words", name="renamed")
    res = optimize_design(renamed, cfg, run_dir=saved, resume=True)
    assert res.iterations == 2


@pytest.mark.parametrize("change, what", [
    ({"sampling": {"per_dimension": 3}}, "config: sampling.per_dimension 2 → 3"),
    ({"optimizer": {"regularizer": 2.0}}, "config: optimizer.regularizer 1.0 → 2.0"),
    ({"optimizer": {"particles": 4}}, "config: optimizer.particles 3 → 4"),
])
def test_resume_refuses_a_changed_config(saved, mech, change, what):
    other = resolve_config(mech, None, {k: {**SMALL.get(k, {}), **v} for k, v in {**SMALL, **change}.items()})
    with pytest.raises(CheckpointError) as e:
        optimize_design(mech, other, run_dir=saved, resume=True)
    assert what in e.value.message


def test_resume_refuses_another_seed_and_the_header_keeps_the_checkpoints(tmp_path):
    src, conf = workdir(tmp_path)
    args = ["optimize", str(src), "-c", str(conf), "--seed", "3"]
    completed(runner.invoke(app, args))
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--resume", "--seed", "99"])
    assert r.exit_code == 2
    assert "cannot resume: --seed 99 differs from the checkpoint's seed 3; start over with --force" in r.stderr
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--resume", "--iterations", "2"])
    completed(r, iterations=2)
    assert "(seed 3)" in (tmp_path / "five_bar.optimized.yaml").read_text()  # not the config's 11
    commands = json.loads((tmp_path / "five_bar.optimized.run" / MANIFEST).read_text())["commands"]
    assert len(commands) == 3 and commands[0].endswith("--seed 3") and commands[2].endswith("--iterations 2 --resume")


def test_resume_with_other_workers_or_config_workers_is_the_uninterrupted_run(saved, mech, cfg):
    """--workers (and optimizer.workers) cannot change the result: resuming with them is allowed."""
    uninterrupted = optimize_design(mech, cfg, workers=1)
    other = resolve_config(mech, None, {**SMALL, "optimizer": {**SMALL["optimizer"], "workers": 2}})
    resumed = optimize_design(mech, other, workers=2, run_dir=saved, resume=True)
    assert summary(resumed) == summary(uninterrupted)


def test_resume_with_a_larger_iteration_limit_extends_the_run(saved, mech, cfg):
    three = optimize_design(mech, cfg, iterations=3, workers=1)
    resumed = optimize_design(mech, cfg, iterations=3, run_dir=saved, resume=True)
    assert summary(resumed) == summary(three) and resumed.message == "iteration limit reached"
    with pytest.raises(CheckpointError) as e:  # below what is done
        optimize_design(mech, cfg, iterations=2, run_dir=saved, resume=True)
    assert "iterations 2 is below the 3 iterations the checkpoint has done" in e.value.message


def test_a_resumed_converged_run_says_patience_stopped_it(saved, mech, cfg):
    ck = json.loads((saved / CHECKPOINT).read_text())
    ck["done"] = True
    (saved / CHECKPOINT).write_text(json.dumps(ck))
    res = optimize_design(mech, cfg, iterations=50, run_dir=saved, resume=True)
    assert res.status == 0 and "has not improved for" in res.message and res.iterations == 1


def test_a_checkpoint_of_an_older_linkopt_is_refused(saved, mech, cfg):
    ck = json.loads((saved / CHECKPOINT).read_text())
    for key in ("mechanism", "config", "particles", "iterations"):
        del ck[key]
    ck["version"] = 1
    (saved / CHECKPOINT).write_text(json.dumps(ck))
    with pytest.raises(CheckpointError) as e:
        optimize_design(mech, cfg, run_dir=saved, resume=True)
    assert e.value.reason == "checkpoint_old" and "older linkopt" in e.value.message


def test_a_format_3_checkpoint_is_refused_naming_the_terms(saved, mech, cfg):
    """Format 3 (before issue 21) named f_design's two parts by hand and ranked by one number: refused, saying so."""
    ck = json.loads((saved / CHECKPOINT).read_text())
    ck["version"] = 3
    (saved / CHECKPOINT).write_text(json.dumps(ck))
    with pytest.raises(CheckpointError) as e:
        optimize_design(mech, cfg, run_dir=saved, resume=True)
    assert e.value.reason == "checkpoint_old" and "registered terms" in e.value.message and FORMAT == 4


# --------------------------------------------------------------------------- item 5: corrupt checkpoints
def _mutate(path: Path, how: str) -> None:
    text = path.read_text()
    ck = json.loads(text)
    if how == "truncated":
        path.write_text(text[: len(text) // 2])
        return
    if how == "empty":
        path.write_text("")
        return
    if how == "not json":
        path.write_bytes(b"\x00\xffgarbage")
        return
    if how == "a list":
        ck = [ck]
    elif how == "no pso":
        del ck["pso"]
    elif how == "no u":
        del ck["pso"]["u"]
    elif how == "seed text":
        ck["seed"] = "three"
    elif how == "pso a list":
        ck["pso"] = []
    elif how == "nan position":
        ck["pso"]["u"][0][0] = float("nan")
    elif how == "short position":
        ck["pso"]["u"][1] = ck["pso"]["u"][1][:-1]
    elif how == "one particle less":
        ck["pso"]["v"] = ck["pso"]["v"][:-1]
    elif how == "bad rng":
        ck["pso"]["rng"] = {"bit_generator": "nope"}
    elif how == "history rows":
        ck["history"] = ck["history"] * 2
    elif how == "best x":
        ck["best"]["x"] = [None]
    path.write_text(json.dumps(ck))


CORRUPT = ["truncated", "empty", "not json", "a list", "no pso", "no u", "seed text", "pso a list", "nan position",
           "short position", "one particle less", "bad rng", "history rows", "best x"]


@pytest.mark.parametrize("how", CORRUPT)
def test_a_corrupt_checkpoint_is_refused_saying_what_is_wrong(saved, mech, cfg, how):
    _mutate(saved / CHECKPOINT, how)
    with pytest.raises(CheckpointError) as e:
        optimize_design(mech, cfg, run_dir=saved, resume=True)
    assert e.value.reason == "checkpoint_corrupt", e.value.message
    assert e.value.file == str(saved / CHECKPOINT) and e.value.message.startswith("cannot resume: ")


@pytest.mark.parametrize("how", ["truncated", "nan position"])
def test_the_cli_says_a_corrupt_checkpoint_in_one_line(tmp_path, how):
    src, conf = workdir(tmp_path)
    completed(runner.invoke(app, ["optimize", str(src), "-c", str(conf)]))
    ck = tmp_path / "five_bar.optimized.run" / CHECKPOINT
    _mutate(ck, how)
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--resume"])
    assert r.exit_code == 2 and "Traceback" not in r.output
    lines = [x for x in r.stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and lines[0].startswith(f"error: {ck}: cannot resume: ")
    assert lines[0].endswith("; start over with --force")


# --------------------------------------------------------------------------- item 6: --seed
def test_a_negative_seed_is_one_line(tmp_path, mech, cfg):
    src, conf = workdir(tmp_path)
    r = runner.invoke(app, ["optimize", str(src), "-c", str(conf), "--seed", "-1"])
    assert r.exit_code == 2 and "--seed: expected a non-negative integer" in r.stderr and "Traceback" not in r.output
    assert not (tmp_path / "five_bar.optimized.run").exists()
    with pytest.raises(ParameterError) as e:
        optimize_design(mech, cfg, seed=-1)
    assert e.value.parameter == "seed"
    assert np.isfinite(optimize_design(mech, cfg, seed=2**70, iterations=1).objective)  # numpy takes big ones
