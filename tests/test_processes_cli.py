"""The command line's side of lost and bad executors (issue 15 item 5): nothing made for a bad or
dead scheduler, an empty address refused, a scheduler lost mid-run keeps the best design (exit 1)."""

import socket
import time
from pathlib import Path

from typer.testing import CliRunner

import linkopt.optimize  # where the command looks optimize_design up (inside the command)
import linkopt as lo
from linkopt.cli import app
from linkopt.optimize import CHECKPOINT, read_checkpoint

FIVE_BAR = Path(__file__).parent.parent / "mechanisms" / "five_bar.yaml"
runner = CliRunner()


def _five_bar(tmp_path):
    src = tmp_path / "five_bar.yaml"
    src.write_text(FIVE_BAR.read_text())
    return src


def test_cli_empty_scheduler_is_refused_not_a_local_run(tmp_path):
    r = runner.invoke(app, ["optimize", str(_five_bar(tmp_path)), "--scheduler", ""])
    assert r.exit_code == 2 and "--scheduler: empty address" in r.stderr, r.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["five_bar.yaml"]


def test_cli_dead_scheduler_leaves_no_run_folder(tmp_path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    r = runner.invoke(app, ["optimize", str(_five_bar(tmp_path)), "--scheduler", f"tcp://127.0.0.1:{port}"])
    assert r.exit_code == 2 and "cannot reach" in r.stderr, r.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["five_bar.yaml"]


def test_cli_dask_message_keeps_its_brackets(tmp_path, monkeypatch):
    """rich markup must not eat bracketed text of a message ('linkopt[dask]', issue 14 item 3)."""
    import builtins

    real_import = builtins.__import__

    def no_distributed(name, *args, **kwargs):
        if name.split(".")[0] == "distributed":
            raise ImportError("No module named 'distributed'")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_distributed)
    r = runner.invoke(app, ["optimize", str(_five_bar(tmp_path)), "--executor", "dask"])
    assert r.exit_code == 2, r.output
    assert "linkopt[dask]" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["five_bar.yaml"]


def test_cli_scheduler_lost_mid_run_writes_the_best_design_and_exits_1(tmp_path, monkeypatch):
    import distributed  # the dev extra installs it

    import linkopt.cli.optimize as opt_mod

    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, protocol="tcp://",
                                       host="127.0.0.1", scheduler_port=0, dashboard_address=None)
    real = linkopt.optimize.optimize_design

    def stopped(*args, **kwargs):
        cb = kwargs.pop("callback")

        def after(info):
            cb(info)
            cluster.close()

        return real(*args, callback=after, **kwargs)

    monkeypatch.setattr("linkopt.optimize.optimize_design", stopped)
    (tmp_path / "small.yaml").write_text("sampling: {per_dimension: 2}\noptimizer: {particles: 3, iterations: 3, seed: 11}\n")
    t0 = time.monotonic()
    try:
        r = runner.invoke(app, ["optimize", str(_five_bar(tmp_path)), "-c", str(tmp_path / "small.yaml"),
                                "--scheduler", cluster.scheduler_address])
    finally:
        cluster.close()
    assert time.monotonic() - t0 < 20
    assert r.exit_code == 1, r.output
    assert "lost the Dask scheduler at iteration 2" in r.stderr and "resume with --resume" in r.stderr
    assert "Traceback" not in r.output
    assert lo.load_mechanism(tmp_path / "five_bar.optimized.yaml").name == "five-bar"
    assert read_checkpoint(tmp_path / "five_bar.optimized.run" / CHECKPOINT)["pso"]["iteration"] == 1
