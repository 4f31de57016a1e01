"""Design optimization: determinism across workers, resume, interrupt, outputs, Dask."""

import json
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import linkopt.optimize  # where the command looks optimize_design up (inside the command)
import linkopt as lo
from linkopt.cli import app
from linkopt.io import load_mechanism, resolve_config
from linkopt.optimize import CHECKPOINT, HISTORY, DesignProblem, optimize_design

ROOT = Path(__file__).parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
# small and fast: 4 targets, 3 particles
SMALL = {"sampling": {"per_dimension": 2}, "optimizer": {"particles": 3, "iterations": 2, "seed": 11}}


@pytest.fixture(scope="module")
def mech():
    return load_mechanism(FIVE_BAR)


@pytest.fixture(scope="module")
def cfg(mech):
    return resolve_config(mech, None, SMALL)


def summary(res):
    return (res.x.tolist(), res.objective, res.f_design, res.evaluations,
            [(h["best_objective"], h["rejected_early"]) for h in res.history])


@pytest.fixture(scope="module")
def serial(mech, cfg):
    return optimize_design(mech, cfg, workers=1)


def test_objective_is_f_design_plus_regularizer(mech, cfg, serial):
    prob = DesignProblem(mech, cfg, serial.thresholds)
    p = mech.parameter_values + 0.1 * np.diff(mech.parameter_bounds, axis=1)[:, 0]
    r = prob.evaluate(p)
    d = (p - mech.parameter_values) / np.diff(mech.parameter_bounds, axis=1)[:, 0]
    assert r.objective == pytest.approx(r.f_design + 0.5 * cfg.optimizer.regularizer * float(d @ d))
    assert prob.evaluate(mech.parameter_values).objective == pytest.approx(serial.initial["f_design"])


def test_optimizer_improves_and_stays_in_bounds(mech, serial):
    assert serial.objective <= serial.initial["objective"]
    lo_, hi = mech.parameter_bounds.T
    assert np.all(serial.x >= lo_) and np.all(serial.x <= hi)
    assert serial.iterations == 2 and serial.evaluations == 6
    # the best design keeps the initial design's yardstick
    assert serial.mech.reference_length == mech.reference_length
    assert serial.mech.alpha_minus == pytest.approx(serial.thresholds.alpha_minus)


def test_same_seed_same_result_whatever_the_workers(mech, cfg, serial):
    parallel = optimize_design(mech, cfg, workers=2)
    assert summary(parallel) == summary(serial)


def test_interrupt_then_resume_equals_uninterrupted(mech, cfg, serial, tmp_path):
    calls = []

    def stop_after_first(info):
        calls.append(info["iteration"])
        if info["iteration"] == 1:
            raise KeyboardInterrupt

    run = tmp_path / "cut"
    cut = optimize_design(mech, cfg, workers=1, run_dir=run, callback=stop_after_first)
    assert cut.status == 2 and cut.message == "interrupted"
    assert cut.iterations == 1  # the checkpoint holds the last completed iteration
    saved = json.loads((run / CHECKPOINT).read_text())
    assert saved["pso"]["iteration"] == 1
    assert (run / HISTORY).read_text().count("\n") == 2  # header + one iteration
    resumed = optimize_design(mech, cfg, workers=2, run_dir=run, resume=True)
    assert resumed.status != 2
    assert summary(resumed) == summary(serial)  # the uninterrupted run


def test_dask_local_cluster_gives_the_local_result(mech, cfg, serial):
    res = optimize_design(mech, cfg, workers=2, executor="dask")
    assert summary(res) == summary(serial)


# --------------------------------------------------------------------------- the command
runner = CliRunner()


def small_config(tmp_path):
    p = tmp_path / "small.yaml"
    p.write_text("sampling: {per_dimension: 2}\noptimizer: {particles: 3, iterations: 1, seed: 11, workers: 1}\n")
    return p


def test_cli_writes_a_loadable_optimized_file_and_keeps_the_input(tmp_path):
    src = tmp_path / "five_bar.yaml"
    text = FIVE_BAR.read_text()
    src.write_text(text)
    r = runner.invoke(app, ["optimize", str(src), "--config", str(small_config(tmp_path)), "--json"])
    assert r.exit_code in (0, 1), r.output
    data = json.loads(r.stdout)
    out = tmp_path / "five_bar.optimized.yaml"
    assert data["output"] == str(out) and out.exists()
    assert src.read_text() == text  # the input is untouched
    body = out.read_text()
    assert body.startswith("# Optimized by linkopt") and "seed 11" in body
    opt = lo.load_mechanism(out)
    np.testing.assert_allclose(opt.parameter_values, [data["parameters"][d.name]["after"] for d in opt.design])
    assert opt.reference_length_given and opt.alpha_minus == pytest.approx(data["before"]["alpha_minus"])
    assert (tmp_path / "five_bar.optimized.run" / CHECKPOINT).exists()
    # a second run neither overwrites the output nor the run folder unasked
    r2 = runner.invoke(app, ["optimize", str(src), "--config", str(small_config(tmp_path))])
    assert r2.exit_code == 2 and "--force" in r2.stderr
    r3 = runner.invoke(app, ["optimize", str(src), "--config", str(small_config(tmp_path)), "--force", "--json"])
    assert r3.exit_code in (0, 1), r3.output


def test_cli_refuses_to_resume_nothing_and_reports_bad_input(tmp_path):
    src = tmp_path / "five_bar.yaml"
    src.write_text(FIVE_BAR.read_text())
    r = runner.invoke(app, ["optimize", str(src), "--resume"])
    assert r.exit_code == 2 and "nothing to resume" in r.stderr
    r = runner.invoke(app, ["optimize", str(src), "--executor", "cloud"])
    assert r.exit_code == 2 and "unknown executor" in r.stderr


def _optimize_stopped_after_one_iteration(tmp_path, monkeypatch, stop):
    """`linkopt optimize` on the five-bar with ``stop()`` called after the first iteration."""
    import linkopt.cli.optimize as opt_mod  # where the command looks optimize_design up

    real = linkopt.optimize.optimize_design

    def stopped(*args, **kwargs):
        cb = kwargs.pop("callback")

        def after(info):
            cb(info)
            stop()

        return real(*args, callback=after, **kwargs)

    monkeypatch.setattr("linkopt.optimize.optimize_design", stopped)
    src = tmp_path / "five_bar.yaml"
    src.write_text(FIVE_BAR.read_text())
    return runner.invoke(app, ["optimize", str(src), "--config", str(small_config(tmp_path)), "--iterations", "3"])


def test_cli_interrupt_exits_130_after_writing_the_best_so_far(tmp_path, monkeypatch):
    def ctrl_c():
        raise KeyboardInterrupt

    r = _optimize_stopped_after_one_iteration(tmp_path, monkeypatch, ctrl_c)
    assert r.exit_code == 130
    assert lo.load_mechanism(tmp_path / "five_bar.optimized.yaml").name == "five-bar"


def test_cli_sigterm_stops_like_ctrl_c(tmp_path, monkeypatch):
    """A batch system's SIGTERM ends the run after writing the best design so far (exit 130)."""
    import os
    import signal

    before = signal.getsignal(signal.SIGTERM)
    r = _optimize_stopped_after_one_iteration(tmp_path, monkeypatch, lambda: os.kill(os.getpid(), signal.SIGTERM))
    assert r.exit_code == 130
    assert signal.getsignal(signal.SIGTERM) is before  # the handler is put back
    assert lo.load_mechanism(tmp_path / "five_bar.optimized.yaml").name == "five-bar"
    ck = json.loads((tmp_path / "five_bar.optimized.run" / CHECKPOINT).read_text())
    assert ck["pso"]["iteration"] == 1


def test_a_passing_design_beats_a_failing_one_whatever_the_regularizer(mech, cfg, serial):
    """Passing first: the driver tells the PSO which designs pass, and the best design is a
    passing one as soon as any particle passes, even with a larger F."""
    from linkopt.optimize import PSO, PSOConfig

    pso = PSO([0.0], [1.0], [0.5], PSOConfig(particles=2, iterations=1), 0)
    pso.ask()
    pso.tell([0.1, 0.3], None, [False, True])
    assert pso.best_index() == 1 and pso.global_best[1] == 0.3
    # early rejection never throws away a design that might pass where the particle's best did not:
    # against a failing best, only a design whose first target is out of reach is rejected ...
    from linkopt.analysis import target_grid
    from linkopt.analysis.samples import ik_sample
    from linkopt.analysis.samples import REACH_TOL

    prob = DesignProblem(mech, cfg, serial.thresholds)
    for p in (mech.parameter_values, serial.x):
        m = mech.with_parameters(p)
        first = ik_sample(m, target_grid(m, 2)[0], serial.thresholds)
        assert prob.evaluate(p, cutoff=-1.0, cutoff_passes=False).partial == (first.f_bk > REACH_TOL)
    p0 = mech.parameter_values
    # ... while against a best that passes, a worse lower bound is rejected at once
    assert prob.evaluate(p0, cutoff=-1.0, cutoff_passes=True).partial


def test_the_robust_copies_stop_once_the_design_is_surely_worse_than_the_particles_best():
    """(RB3): a particle whose best is feasible (stage 2) stops judging a design's copies once the copies judged
    bound F above that best; the design is then flagged partial, with F a lower bound of the full F and the
    nominal's warm start (what the full evaluation gives), so the swarm moves as with every copy judged."""
    from linkopt.optimize.robust import design_problem
    from linkopt.analysis import design_thresholds

    robust = load_mechanism(ROOT / "mechanisms" / "optimized" / "five_bar.yaml")
    cfg = resolve_config(robust, None, {"sampling": {"per_dimension": 2}, "robustness": {"copies": 3}})
    problem = design_problem(robust, cfg, design_thresholds(robust, cfg))
    p = robust.parameter_values
    full = problem.evaluate(p)
    assert full.passes and not full.partial and full.message.startswith("all 3 copies pass")
    pen = problem.penalty(p)
    # a best at the design's own regularizer: the nominal's h alone puts the design behind it, no copy judged
    cut = problem.evaluate(p, cutoff=pen, cutoff_passes=True)
    assert cut.partial and not cut.passes and cut.message.startswith("rejected after 0 of 3 copies")
    assert pen < cut.objective <= full.objective and cut.warm == full.warm and cut.violation == full.violation
    # a best between the bound after one copy and the full F: cut after the copy that settles it
    h = full.objective - pen  # the mean of the nominal's and the 3 copies' h
    cut = problem.evaluate(p, cutoff=pen + 0.6 * h, cutoff_passes=True)
    assert cut.partial and "of 3 copies" in cut.message and pen + 0.6 * h < cut.objective <= full.objective
    # a best the design may still beat (or a best that does not pass): every copy judged, the full F
    for kw in ({"cutoff": full.objective + 1e-6, "cutoff_passes": True}, {"cutoff": -0.5, "cutoff_passes": False}):
        r = problem.evaluate(p, **kw)
        assert not r.partial and r.objective == full.objective and r.passes
