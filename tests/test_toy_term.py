"""A term is one module (issue 21): the toy term of tests/toy_term.py registers itself and, touching no file of
the package, shows in check's JSON, table and verdict, in the optimizer's history, checkpoint and ranking,
and in the certificate; its configuration block is checked with file:line; its partial gradient agrees
with finite differences through FK; absent, it costs nothing and changes nothing."""

from __future__ import annotations

import csv
import importlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from linkopt.analysis import TERMS, design_thresholds, evaluate_design, partial_gradient
from linkopt.analysis.objective import FrozenDesign, unregister_term
from linkopt.cli import app
from linkopt.io import load_mechanism, resolve_config
from linkopt.kinematics import solve_forward
from linkopt.optimize import DesignProblem, optimize_design

ROOT = Path(__file__).resolve().parents[1]
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
runner = CliRunner()
#: f_design of the shipped five-bar's initial design (tests/test_objective_pinned.py, main at 2d621ff)
PINNED_F_DESIGN = 19.64667252174284


@pytest.fixture
def toy():
    """The toy term, registered for one test (it registers itself at import)."""
    module = importlib.reload(sys.modules["toy_term"]) if "toy_term" in sys.modules else importlib.import_module("toy_term")
    assert "toy" in TERMS and list(TERMS)[-1] == "toy"
    yield module
    unregister_term("toy")


def _config(tmp_path, block: str) -> Path:
    path = tmp_path / "toy.yaml"
    path.write_text("sampling: {per_dimension: 2}\n" + block)
    return path


def test_the_toy_term_shows_in_checks_json_table_and_verdict(toy, tmp_path):
    cfg = _config(tmp_path, "terms:\n  toy: {weight: 2.0, reach: 0.1}\n")
    r = runner.invoke(app, ["check", str(FIVE_BAR), "-c", str(cfg), "--json"])
    rep = json.loads(r.stdout)
    assert r.exit_code == 1 and not rep["ok"]
    assert rep["f_design"] == pytest.approx(rep["reachability"] + rep["singularity"] + rep["toy"], rel=1e-15)
    assert rep["toy"] > 0 and rep["toy_farthest"] > 100  # mm: the tip is ~110 mm from motor_l
    assert all("distance" in s["toy"] for s in rep["samples"])
    line = next(v for v in rep["verdict"] if "(the toy term)" in v)
    assert "IK samples put tip farther than 100 mm from motor_l" in line
    table = runner.invoke(app, ["check", str(FIVE_BAR), "-c", str(cfg)]).stdout
    assert "toy distance" in table and ", toy " in table  # its column, and its share in the f_design line
    # within reach, it passes and says nothing
    relaxed = _config(tmp_path, "terms:\n  toy: {reach: 1.0}\n")
    rep = json.loads(runner.invoke(app, ["check", str(FIVE_BAR), "-c", str(relaxed), "--json"]).stdout)
    assert not any("toy" in v for v in rep["verdict"]) and "toy" in rep


def test_the_toy_block_is_checked_with_file_and_line(toy, tmp_path):
    cfg = _config(tmp_path, "terms:\n  toy: {weight: -1}\n")
    r = runner.invoke(app, ["check", str(FIVE_BAR), "-c", str(cfg)])
    assert r.exit_code == 2 and f"{cfg}:3: terms.toy.weight: expected a number ≥ 0, got -1" in r.stderr
    cfg = _config(tmp_path, "terms:\n  toy: {wait: 1}\n")
    r = runner.invoke(app, ["check", str(FIVE_BAR), "-c", str(cfg)])
    assert r.exit_code == 2 and "terms.toy.wait" in r.stderr and "expected one of: weight, reach" in r.stderr


def test_an_unregistered_term_is_refused_naming_it(tmp_path):
    cfg = _config(tmp_path, "terms:\n  toy: {weight: 1}\n")
    r = runner.invoke(app, ["check", str(FIVE_BAR), "-c", str(cfg)])
    assert r.exit_code == 2 and f"{cfg}:3: terms.toy: unknown key 'toy'" in r.stderr, r.stderr


def test_the_toy_term_is_in_the_history_checkpoint_and_ranking(toy, tmp_path):
    mech = load_mechanism(FIVE_BAR)
    cfg = resolve_config(mech, _config(tmp_path, "terms:\n  toy: {reach: 0.1}\n"),
                         {"optimizer": {"particles": 2, "iterations": 1, "workers": 1}})
    problem = DesignProblem(mech, cfg, design_thresholds(mech, cfg))
    assert [t.name for t in problem.terms] == ["reachability", "singularity", "toy"]
    assert [t.violation for t in problem.ranking] == ["unreached", "toy_over"]  # reach first, then the toy
    run = tmp_path / "run"
    res = optimize_design(mech, cfg, workers=1, run_dir=run)
    rows = list(csv.DictReader((run / "history.csv").open()))
    assert {"best_toy", "best_toy_over"} <= set(rows[0]) and float(rows[0]["best_toy"]) == res.parts["toy"]
    assert list(rows[0])[:8] == ["iteration", "best_objective", "best_f_design", "best_reachability",
                                 "best_singularity", "best_toy", "best_passes", "best_unreached"]
    saved = json.loads((run / "checkpoint.json").read_text())
    assert saved["terms"] == ["reachability", "singularity", "toy"] and "toy_over" in saved["best"]
    assert len(saved["pso"]["best_violation"][0]) == 2  # (unreached, toy_over) per particle
    assert res.initial["toy_over"] > 0 and "stray too far (toy)" in " ".join(
        t for term in res.terms for t in term.failure_words(res.initial, 4))


def test_resuming_without_the_toy_term_is_refused(toy, tmp_path):
    mech = load_mechanism(FIVE_BAR)
    cfg = resolve_config(mech, _config(tmp_path, "terms:\n  toy: {reach: 0.1}\n"),
                         {"optimizer": {"particles": 2, "iterations": 2, "workers": 1}})
    run = tmp_path / "run"
    optimize_design(mech, cfg, workers=1, iterations=1, run_dir=run)
    from linkopt.optimize import CheckpointError

    unregister_term("toy")
    plain = resolve_config(mech, _config(tmp_path, ""), {"optimizer": {"particles": 2, "iterations": 2, "workers": 1}})
    with pytest.raises(CheckpointError, match="config: terms|objective's terms changed"):
        optimize_design(mech, plain, workers=1, run_dir=run, resume=True)
    importlib.reload(toy)  # registered again for the fixture's teardown


def test_the_toy_gradient_agrees_with_finite_differences_through_fk(toy, tmp_path):
    """∂f_toy/∂p with the IK motors frozen: central differences of f_toy over p ± h eᵢ, each state solved
    by FK at the frozen motors from the sample's state (an independent route: no ds/dp)."""
    mech = load_mechanism(FIVE_BAR)
    cfg = resolve_config(mech, _config(tmp_path, "terms:\n  toy: {weight: 3.0, reach: 1.0}\n"))
    ev = evaluate_design(mech, cfg)
    term, result = TERMS["toy"], ev.terms["toy"]
    got = sum(term.partial_gradient(FrozenDesign(mech, ev.thresholds), result))
    L, w = mech.reference_length, 3.0
    h = 1e-4
    want = []
    for i in range(len(mech.design)):
        values = []
        for sign in (1, -1):
            p = mech.parameter_values + sign * h * np.eye(len(mech.design))[i]
            other = mech.with_parameters(p)
            d = [toy.distance(other, solve_forward(other, s.a, start=s.state, tol=1e-14).x) for s, _ in result.samples]
            values.append(w * np.mean([(x / L) ** 2 for x in d]))
        want.append((values[0] - values[1]) / (2 * h))
    np.testing.assert_allclose(got, want, rtol=1e-5, atol=1e-9 * max(1.0, float(np.abs(want).max())))
    # the whole partial gradient is the sum of the terms'
    full = partial_gradient(mech, ev)
    others = sum(sum(TERMS[n].partial_gradient(FrozenDesign(mech, ev.thresholds), ev.terms[n]))
                 for n in ("reachability", "singularity"))
    np.testing.assert_allclose(full, others + got, rtol=1e-12, atol=1e-12)


def test_absent_the_toy_term_costs_nothing_and_changes_nothing(toy):
    mech = load_mechanism(FIVE_BAR)
    ev = evaluate_design(mech, resolve_config(mech, None))
    assert list(ev.terms) == ["reachability", "singularity"]  # not evaluated at all
    assert ev.f_design == PINNED_F_DESIGN


def test_the_certificates_worker_processes_judge_copies_by_the_toy_term_too(toy, tmp_path):
    """The copies are judged in spawned workers, which receive the objective's terms with the judge: a
    copy strays by the toy term there too (its reason is in the certificate)."""
    cfg = _config(tmp_path, "terms:\n  toy: {reach: 0.1}\nrobustness: {trials: 2, margin_steps: 0}\n")
    r = runner.invoke(app, ["check", str(FIVE_BAR), "-c", str(cfg), "--tolerance", "--workers", "2", "--json"])
    rob = json.loads(r.stdout)["robustness"]
    assert r.exit_code == 1 and rob["passed"] == 0
    assert any(x["reason"] == "toy_over" and x["copies"] == 2 for x in rob["reasons"]), rob["reasons"]
