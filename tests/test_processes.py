"""Processes: no orphans after kill -9, Ctrl-C twice and SIGTERM end promptly with the best design
written, workers ignore stops from their very start; the Dask executor's checks (extra missing,
bad or dead scheduler address) and a scheduler lost mid-run (status 3, the best design kept).

The signal tests run ``python -m linkopt optimize`` in its own process group (as a terminal's
foreground job) and look at its children in /proc."""

import _thread
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from contextlib import suppress
from pathlib import Path

import pytest
from typer.testing import CliRunner

import linkopt as lo
from linkopt.analysis import design_thresholds
from linkopt.cli import app
from linkopt.errors import ParameterError
from linkopt.io import load_mechanism, resolve_config
from linkopt.optimize import (
    CHECKPOINT,
    DesignProblem,
    check_executor,
    executors,
    optimize_design,
    read_checkpoint,
)
from linkopt.optimize.executors import Evaluator

ROOT = Path(__file__).parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
SRC = Path(lo.__file__).resolve().parents[1]  # the code under test, for the subprocesses
# ≈0.6 s for the initial design, then ≈1.7 s per iteration on 2 workers: long enough to stop it
# long enough to be interrupted: compiled, 40 iterations took ~8 s, so a Ctrl-C could find it certifying
LONG = "optimizer: {particles: 4, iterations: 400, patience: 400, seed: 1, workers: 2}\n"
runner = CliRunner()


# --------------------------------------------------------------------------- /proc
def _stat(pid: int) -> tuple[str, int] | None:
    """(state, parent PID) of a live process, None once it is gone (a zombie is gone)."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2:].split()
    return None if fields[0] in "ZX" else (fields[0], int(fields[1]))


def _children(pid: int) -> list[int]:
    kids = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            st = _stat(int(d.name))
            if st is not None and st[1] == pid:
                kids.append(int(d.name))
    return kids


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def _wait_for(cond, timeout: float, what: str):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        got = cond()
        if got:
            return got
        time.sleep(0.05)
    raise AssertionError(f"timed out after {timeout} s waiting for {what}")


class Optimize:
    """``linkopt optimize`` of a five-bar copy in ``tmp``, in its own process group."""

    def __init__(self, tmp: Path):
        self.tmp = tmp
        (tmp / "five_bar.yaml").write_text(FIVE_BAR.read_text())
        (tmp / "long.yaml").write_text(LONG)
        env = {**os.environ, "PYTHONPATH": str(SRC)}
        self.proc = subprocess.Popen([sys.executable, "-m", "linkopt", "optimize", "five_bar.yaml", "-c", "long.yaml",
                                      "--workers", "2"], cwd=tmp, env=env, start_new_session=True,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.seen: set[int] = set()  # every child seen: the workers and multiprocessing's resource tracker

    def workers(self) -> list[int]:
        kids = _children(self.proc.pid)
        self.seen.update(kids)
        return [k for k in kids if "spawn_main" in _cmdline(k)]

    def wait_workers(self) -> None:
        _wait_for(lambda: len(self.workers()) >= 2, 30, "two worker processes")

    def wait_iteration(self) -> None:
        _wait_for(lambda: (self.workers() or True) and (self.tmp / "five_bar.optimized.run" / CHECKPOINT).exists(),
                  60, "the first iteration's checkpoint")

    def signal_group(self, sig) -> None:
        with suppress(ProcessLookupError):
            os.killpg(self.proc.pid, sig)

    def finish(self, timeout: float) -> tuple[int, str]:
        _, stderr = self.proc.communicate(timeout=timeout)
        return self.proc.returncode, stderr

    def assert_no_orphans(self) -> None:
        assert self.seen, "no child process was seen"
        # they exit within a second of their parent; a loaded machine may schedule them late
        _wait_for(lambda: all(_stat(p) is None for p in self.seen), 10, f"the children {sorted(self.seen)} to exit")

    def cleanup(self) -> None:
        for pid in [self.proc.pid, *self.seen]:
            if _stat(pid) is not None:
                with suppress(OSError):
                    os.kill(pid, signal.SIGKILL)
        with suppress(Exception):
            self.proc.communicate(timeout=5)


@pytest.fixture
def optimize_run(tmp_path):
    runs = []

    def start():
        runs.append(Optimize(tmp_path))
        return runs[-1]

    yield start
    for r in runs:
        r.cleanup()


def _clean(stderr: str) -> None:
    for bad in ("Traceback", "Exception ignored", "InvalidStateError", "UnpicklingError", "Error:"):
        assert bad not in stderr, stderr


def test_kill_9_of_optimize_leaves_no_orphans(optimize_run):
    run = optimize_run()
    run.wait_workers()
    run.proc.kill()
    run.proc.wait(timeout=5)
    run.assert_no_orphans()  # the workers see their parent gone, then the resource tracker ends


def test_ctrl_c_twice_exits_130_with_the_best_design_and_no_orphans(optimize_run, tmp_path):
    run = optimize_run()
    run.wait_iteration()
    t0 = time.monotonic()
    run.signal_group(signal.SIGINT)  # Ctrl-C reaches the whole foreground group
    time.sleep(1)
    run.signal_group(signal.SIGINT)
    code, stderr = run.finish(timeout=30)
    assert code == 130, stderr
    assert time.monotonic() - t0 < 15  # issue 20: within 15 s, also on a busy machine
    _clean(stderr)
    run.assert_no_orphans()
    assert lo.load_mechanism(tmp_path / "five_bar.optimized.yaml").name == "five-bar"
    assert read_checkpoint(tmp_path / "five_bar.optimized.run" / CHECKPOINT)["pso"]["iteration"] >= 1


def test_sigterm_to_the_group_stops_cleanly(optimize_run, tmp_path):
    """No ``InvalidStateError: CANCELLED`` from the pool (workers killed by SIGTERM, futures cancelled)."""
    run = optimize_run()
    run.wait_workers()
    time.sleep(0.3)  # the first iteration is being evaluated
    run.signal_group(signal.SIGTERM)  # a batch system's stop
    code, stderr = run.finish(timeout=10)
    assert code == 130, stderr
    _clean(stderr)
    run.assert_no_orphans()
    assert (tmp_path / "five_bar.optimized.yaml").exists()


def test_ctrl_c_while_the_workers_start_prints_nothing_from_them(optimize_run):
    run = optimize_run()
    run.wait_workers()
    time.sleep(0.3)  # they are unpickling the problem (importing numpy) now
    run.signal_group(signal.SIGINT)
    code, stderr = run.finish(timeout=15)
    assert code == 130, stderr
    _clean(stderr)
    run.assert_no_orphans()


def test_closing_an_interrupted_batch_kills_the_workers_at_once(monkeypatch):
    """In process: Ctrl-C while a batch is evaluated, the group's SIGTERM reaching the workers, then
    the close of an interrupted run: it kills the workers at once (no waiting for their evaluations,
    none left running) and nothing fails in the pool's thread (``InvalidStateError``)."""
    errors = []
    monkeypatch.setattr(threading, "excepthook", lambda args: errors.append(args.exc_value))
    mech = load_mechanism(FIVE_BAR)
    cfg = resolve_config(mech, None, {})
    ev = Evaluator(DesignProblem(mech, cfg, design_thresholds(mech, cfg)), 2)
    timer = threading.Timer(1.5, _thread.interrupt_main)  # the workers are busy by then
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        ev.map([(mech.parameter_values, None, True, float("inf"), False)] * 64)  # compiled: ~0.1 s each
    pool = ev.pool  # started by the map
    workers = list(pool._processes.values())
    for p in workers:
        os.kill(p.pid, signal.SIGTERM)
    t0 = time.monotonic()
    ev.close(cancel=True)
    assert time.monotonic() - t0 < 3
    pool._executor_manager_thread.join(5) if pool._executor_manager_thread else None
    assert not errors, errors
    assert all(not p.is_alive() for p in workers), [(p.pid, p.is_alive(), p.exitcode, _stat(p.pid)) for p in workers]


def test_a_ctrl_c_during_close_waits_until_the_executor_is_closed():
    """Ctrl-C twice with ``--executor dask`` hung for good: the second one interrupted the client's
    close, and the half-closed client's ``__del__`` waited on its stopped loop at exit."""

    class Client:
        closed = False

        def close(self, timeout=None):
            os.kill(os.getpid(), signal.SIGINT)  # the second Ctrl-C, in the middle of the close
            time.sleep(0.2)
            self.closed = True

    ev = Evaluator.__new__(Evaluator)
    ev.local, ev.client, ev._quiet = None, Client(), []
    client = ev.client
    with pytest.raises(KeyboardInterrupt):  # held back, then raised once the close is done
        ev.close(cancel=True)
    assert client.closed and ev.client is None


# --------------------------------------------------------------------------- Dask: checks before any work
def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("address, words", [
    ("", "empty address"),
    ("   ", "empty address"),
    ("tcp://127.0.0.1:notaport", "PORT a number"),
    ("tcp://127.0.0.1", "PORT a number"),
    ("tcp://127.0.0.1:99999", "PORT a number"),
    ("udp://127.0.0.1:8786", "unknown scheme 'udp'"),
])
def test_a_bad_scheduler_address_is_refused(address, words):
    with pytest.raises(ParameterError, match=words) as e:
        check_executor("local", address)
    assert e.value.parameter == "scheduler"


def test_a_dead_scheduler_is_found_at_once():
    address = f"tcp://127.0.0.1:{_free_port()}"
    t0 = time.monotonic()
    with pytest.raises(ParameterError, match=f"cannot reach {address}: .*is the scheduler running") as e:
        check_executor("dask", address)
    assert e.value.parameter == "scheduler" and time.monotonic() - t0 < 5


def _five_bar(tmp_path) -> Path:
    src = tmp_path / "five_bar.yaml"
    src.write_text(FIVE_BAR.read_text())
    return src


@pytest.mark.parametrize("address, words", [
    ("tcp://127.0.0.1:notaport", "PORT a number"),
    ("udp://127.0.0.1:8786", "unknown scheme"),
    ("dead", "cannot reach"),
])
def test_cli_bad_or_dead_scheduler_is_one_line_exit_2(tmp_path, address, words):
    if address == "dead":
        address = f"tcp://127.0.0.1:{_free_port()}"
    t0 = time.monotonic()
    r = runner.invoke(app, ["optimize", str(_five_bar(tmp_path)), "--scheduler", address])
    assert r.exit_code == 2, r.output
    assert time.monotonic() - t0 < 5
    assert "--scheduler" in r.stderr and words in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


def test_cli_dask_without_the_extra_is_one_line_and_leaves_no_run_folder(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)  # `import distributed` fails
    with pytest.raises(ParameterError, match="needs the dask extra"):
        check_executor("dask")
    r = runner.invoke(app, ["optimize", str(_five_bar(tmp_path)), "--executor", "dask"])
    assert r.exit_code == 2, r.output
    assert "--executor" in r.stderr and "needs the dask extra: pip install" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["five_bar.yaml"]  # no run folder, no output


# --------------------------------------------------------------------------- Dask: a scheduler lost mid-run
SMALL = {"sampling": {"per_dimension": 2}, "optimizer": {"particles": 3, "iterations": 4, "seed": 11}}


def test_a_scheduler_lost_mid_run_keeps_the_best_design_and_the_checkpoint(tmp_path):
    import distributed  # the dev extra installs it: a missing one is a failure, not a skip
    mech = load_mechanism(FIVE_BAR)
    cfg = resolve_config(mech, None, SMALL)
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp://", host="127.0.0.1",
                                       scheduler_port=0, dashboard_address=None)

    def kill_the_scheduler(info):
        if info["iteration"] == 1:
            cluster.close()

    t0 = time.monotonic()
    try:
        res = optimize_design(mech, cfg, scheduler=cluster.scheduler_address, run_dir=tmp_path,
                              callback=kill_the_scheduler)
    finally:
        cluster.close()
    assert time.monotonic() - t0 < 20
    assert res.status == 3 and res.message.startswith("lost the Dask scheduler at iteration 2"), res.message
    assert res.iterations == 1 and len(res.history) == 1
    assert read_checkpoint(tmp_path / CHECKPOINT)["pso"]["iteration"] == 1  # resume continues from here
    assert res.x.shape == mech.parameter_values.shape


def test_a_worker_killed_before_the_next_submit_is_an_executor_lost(tmp_path, monkeypatch):
    """The pool may notice a killed worker before the next batch is submitted (submit itself raises
    BrokenProcessPool): the same outcome, status 3, never a traceback."""
    mech = load_mechanism(FIVE_BAR)
    cfg = resolve_config(mech, None, SMALL)
    real_map = executors.Evaluator.map

    def map_after_kill(self, tasks):
        if self.pool is not None and getattr(self, "_done", 0) == 1:
            procs = list(self.pool._processes.values())
            for p in procs:
                os.kill(p.pid, signal.SIGKILL)
            for p in procs:
                p.join(10)
            deadline = time.monotonic() + 10
            while not self.pool._broken and time.monotonic() < deadline:  # until the pool knows
                time.sleep(0.01)
            assert self.pool._broken
        self._done = getattr(self, "_done", 0) + 1
        return real_map(self, tasks)

    monkeypatch.setattr(executors.Evaluator, "map", map_after_kill)
    res = optimize_design(mech, cfg, workers=2, run_dir=tmp_path)
    assert res.status == 3 and res.message.startswith("lost a worker process at iteration 2"), res.message


def test_a_worker_killed_from_outside_is_an_executor_lost(tmp_path, monkeypatch):
    """A local worker killed (the OOM killer) ends the run like a lost scheduler: status 3."""
    mech = load_mechanism(FIVE_BAR)
    cfg = resolve_config(mech, None, SMALL)
    real_map = executors.Evaluator.map

    def map_then_kill(self, tasks):
        if self.pool is not None and getattr(self, "_done", 0) == 1:
            for p in list(self.pool._processes.values()):
                os.kill(p.pid, signal.SIGKILL)
        self._done = getattr(self, "_done", 0) + 1
        return real_map(self, tasks)

    monkeypatch.setattr(executors.Evaluator, "map", map_then_kill)
    res = optimize_design(mech, cfg, workers=2, run_dir=tmp_path)
    assert res.status == 3 and res.message.startswith("lost a worker process at iteration 2"), res.message
    assert res.iterations == 1
