"""The run's one worker pool (issue 25, `linkopt.optimize.pool`): started only when the work pays for its
start-up (W1), shared by the swarm and the certificate, its workers importing only what evaluation needs;
the result the same wherever the particles were evaluated."""

from __future__ import annotations

import concurrent.futures
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import linkopt.optimize.pool as pool_mod
from linkopt.io import load_mechanism, resolve_config
from linkopt.optimize import WorkerPool, optimize_design

ROOT = Path(__file__).resolve().parents[1]
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
OPTIMIZED = ROOT / "mechanisms" / "optimized" / "five_bar.yaml"
SMALL = {"sampling": {"per_dimension": 2}, "optimizer": {"particles": 4, "iterations": 2, "seed": 3},
         "robustness": {"trials": 6, "margin_steps": 0, "copies": 0}}


def test_the_pool_starts_only_when_the_work_pays_for_it(monkeypatch):
    """(W1): S + W/n < W with S = 2 s and n = 2 workers: W > 4 s."""
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    pool = WorkerPool(2, start_seconds=2.0)
    assert not pool.pays(3.9, 8) and pool.pays(4.1, 8)
    assert not pool.pays(1000.0, 1)  # one task: nothing side by side
    assert not WorkerPool(1, start_seconds=0.0).pays(1000.0, 8)
    assert WorkerPool(8, start_seconds=2.0).pays(2.7, 8) is False  # n is at most the cores (2): 2 + 1.35 > 2.7
    monkeypatch.setattr(os, "cpu_count", lambda: 1)
    assert not WorkerPool(2, start_seconds=0.0).pays(1000.0, 8)  # one core: a pool cannot pay


def test_the_start_up_comes_from_the_environment_or_the_measured_default(monkeypatch):
    monkeypatch.setenv("LINKOPT_WORKER_START", "0.75")
    assert WorkerPool(2).start_seconds == 0.75
    for bad in ("", "soon", "-1", "nan"):
        monkeypatch.setenv("LINKOPT_WORKER_START", bad)
        assert WorkerPool(2).start_seconds == pool_mod.START_SECONDS


def _count_pools(monkeypatch) -> list:
    """Every process pool started from here on (`linkopt.optimize.pool` makes them)."""
    made = []
    real = concurrent.futures.ProcessPoolExecutor

    class Counted(real):
        def __init__(self, *args, **kwargs):
            made.append(self)
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(pool_mod.concurrent.futures, "ProcessPoolExecutor", Counted)
    return made


@pytest.mark.slow
def test_one_pool_serves_the_swarm_and_the_certificate(monkeypatch):
    """A design with a tolerance, optimized with 2 workers: one pool, whose workers evaluate the particles and
    then judge the certificate's copies; the same result as one worker, in-process."""
    mech = load_mechanism(OPTIMIZED)
    cfg = resolve_config(mech, None, SMALL)
    made = _count_pools(monkeypatch)
    jobs = []
    real_map = WorkerPool.map

    def map_(self, sent, tasks, done=None):
        jobs.append((sent[0], len(tasks), sorted(p.pid for p in (self.executor._processes or {}).values())
                     if self.executor is not None else []))
        return real_map(self, sent, tasks, done)

    monkeypatch.setattr(WorkerPool, "map", map_)
    monkeypatch.setenv("LINKOPT_WORKER_START", "0")
    res = optimize_design(mech, cfg, workers=2)
    assert res.certificate is not None and res.certificate.trials == 6
    assert len(made) == 1, made
    problems = [key for key, _, _ in jobs]
    assert len(set(problems)) == 2, jobs  # the swarm's problem, then the certificate's judge: one pool
    assert problems[0] != problems[-1]
    late = [pids for _, _, pids in jobs[1:]]
    assert late and all(p == late[0] for p in late) and len(late[0]) == 2, jobs  # the same two workers throughout
    serial = optimize_design(mech, cfg, workers=1)
    assert np.array_equal(res.x, serial.x) and res.objective == serial.objective
    assert res.certificate.passed == serial.certificate.passed


@pytest.mark.slow
def test_a_run_too_small_for_a_pool_runs_in_process_with_the_same_result(monkeypatch):
    """With the measured start-up (no override), a two-iteration run of a few particles does not pay for a
    pool: none is started, and the result is the one a pool gives."""
    mech = load_mechanism(FIVE_BAR)
    cfg = resolve_config(mech, None, {**SMALL, "robustness": {"trials": 6, "margin_steps": 0, "copies": 0}})
    made = _count_pools(monkeypatch)
    monkeypatch.setenv("LINKOPT_WORKER_START", "1000")
    alone = optimize_design(mech, cfg, workers=2)
    assert made == []
    monkeypatch.setenv("LINKOPT_WORKER_START", "0")
    pooled = optimize_design(mech, cfg, workers=2)
    assert len(made) == 1
    assert np.array_equal(alone.x, pooled.x) and alone.objective == pooled.objective
    assert [r["best_objective"] for r in alone.history] == [r["best_objective"] for r in pooled.history]


@pytest.mark.slow
def test_workers_of_the_console_script_import_only_what_evaluation_needs(tmp_path):
    """``linkopt optimize --workers 2`` (the console script): its two workers load the kernels, and nothing of
    the command line (typer, rich, linkopt.cli), the files (linkopt.io) or the plots (matplotlib)."""
    script = Path(sys.executable).with_name("linkopt")
    if not script.exists():
        pytest.skip("no console script beside this Python (an install without its scripts)")
    (tmp_path / "five_bar.yaml").write_text(FIVE_BAR.read_text())
    (tmp_path / "small.yaml").write_text("sampling: {per_dimension: 2}\noptimizer: {particles: 4, iterations: 1, "
                                         "seed: 3}\n")
    env = {**os.environ, "PYTHONPROFILEIMPORTTIME": "1", "LINKOPT_WORKER_START": "0"}
    r = subprocess.run([str(script), "optimize", "five_bar.yaml", "-c", "small.yaml", "--workers", "2", "-q"],
                       cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode in (0, 1), r.stderr[-3000:]
    names = [line.rsplit("|", 1)[1].strip() for line in r.stderr.splitlines() if line.startswith("import time:")]
    count = {n: names.count(n) for n in set(names)}
    assert count.get("linkopt.kinematics._kernels") == 3, count.get("linkopt.kinematics._kernels")  # parent + 2
    assert count.get("linkopt.optimize.pool") == 3
    for parent_only in ("typer", "rich", "rich.console", "linkopt.cli", "linkopt.cli.app", "linkopt.io", "click"):
        assert count.get(parent_only, 0) <= 1, (parent_only, count.get(parent_only))
    assert "matplotlib" not in count


@pytest.mark.slow
def test_a_callers_pool_serves_several_runs_and_stays_open(monkeypatch):
    """`optimize_design(pool=...)` (Table I's five examples): the caller's pool is started once, serves each run
    (the swarm and the certificate of a design with a tolerance) and is left open; each result is the one the
    run gives in its own pool or in-process."""
    made = _count_pools(monkeypatch)
    monkeypatch.setenv("LINKOPT_WORKER_START", "0")
    robust = load_mechanism(OPTIMIZED)
    plain = load_mechanism(FIVE_BAR)
    cfg_r, cfg_p = resolve_config(robust, None, SMALL), resolve_config(plain, None, SMALL)
    shared = WorkerPool(2, start_seconds=0.0)
    try:
        first = optimize_design(robust, cfg_r, workers=2, pool=shared)
        executor = shared.executor
        assert executor is not None and len(made) == 1  # left open after the run and its certificate
        second = optimize_design(plain, cfg_p, workers=2, pool=shared)
        assert shared.executor is executor and len(made) == 1  # the same processes for the next run
    finally:
        shared.close()
    assert shared.executor is None
    for res, mech, cfg in ((first, robust, cfg_r), (second, plain, cfg_p)):
        alone = optimize_design(mech, cfg, workers=1)
        assert np.array_equal(res.x, alone.x) and res.objective == alone.objective
        assert [r["best_objective"] for r in res.history] == [r["best_objective"] for r in alone.history]
    assert first.certificate is not None and first.certificate.passed == optimize_design(
        robust, cfg_r, workers=1).certificate.passed
