"""`linkopt bench --table` (Table I): the table's rows from real (shortened) optimizations."""

from pathlib import Path

import pytest

from typer.testing import CliRunner

from linkopt.bench import PAPER_TABLE_I, table_one
from linkopt.cli import app
from linkopt.io import load_mechanism, resolve_config

ROOT = Path(__file__).parent.parent
runner = CliRunner()


@pytest.mark.slow
def test_table_one_uses_the_shipped_run_configuration_and_reports_each_example(tmp_path):
    mechs, configs = tmp_path / "mechanisms", tmp_path / "configs"
    mechs.mkdir()
    configs.mkdir()
    (mechs / "five_bar.yaml").write_text((ROOT / "mechanisms" / "five_bar.yaml").read_text())
    (mechs / "neck_2dof.yaml").write_text((ROOT / "mechanisms" / "neck_2dof.yaml").read_text())
    (configs / "five_bar.yaml").write_text(
        "sampling: {per_dimension: 2}\noptimizer: {particles: 2, iterations: 1, seed: 3}\n")
    results = {}
    rows = table_one(mechs, load_mechanism, resolve_config, configs_dir=configs, workers=1, dense=4,
                     only={"five_bar"}, on_result=lambda f, res: results.setdefault(f, res),
                     run_root=tmp_path / "runs")
    assert [r["file"] for r in rows] == ["five_bar.yaml"]  # --examples: only the one asked for
    r = rows[0]
    assert r["config"].endswith("five_bar.yaml") and r["particles"] == 2
    assert (r["s"], r["p"], r["targets"]) == (35, 3, 4)
    assert r["iterations"] == 1 and r["evaluations"] == 2
    assert r["f_design_before"] > 0 and r["f_design_after"] <= r["f_design_before"]
    assert r["dense_n"] == 4 and isinstance(r["dense_passes"], bool)
    assert r["paper"] == PAPER_TABLE_I["five_bar.yaml"]
    assert results["five_bar.yaml"].iterations == 1
    assert (tmp_path / "runs" / "five_bar" / "history.csv").exists()


def test_bench_table_rejects_unknown_examples_and_existing_outputs(tmp_path):
    r = runner.invoke(app, ["bench", "--table", "--examples", "six_bar"])
    assert r.exit_code == 2 and "unknown example 'six_bar'" in r.stderr
    (tmp_path / "five_bar.yaml").write_text("taken")
    r = runner.invoke(app, ["bench", "--table", "--examples", "five_bar", "--write", str(tmp_path)])
    assert r.exit_code == 2 and "exists" in r.stderr and (tmp_path / "five_bar.yaml").read_text() == "taken"


def test_bench_table_says_why_a_run_ended_without_a_passing_design(capsys):
    """A row whose run did not pass is followed by its run's message (a run that lost its workers shows 0
    iterations in the table and, below it, why); a passing row adds nothing."""
    from linkopt.cli.bench import _render_optimization

    paper = PAPER_TABLE_I["five_bar.yaml"]
    base = {"paper": paper, "s": 35, "p": 3, "targets": 9, "evaluations": 0, "seconds": 1.0, "f_design_before": 19.6}
    rows = [dict(base, file="five_bar.yaml", iterations=0, f_design_after=19.6, passes_after=False,
                 status="lost a worker process at iteration 1 (BrokenProcessPool)"),
            dict(base, file="neck_2dof.yaml", iterations=3, f_design_after=0.0, passes_after=True,
                 status="every target reached [ok]")]
    _render_optimization(rows)
    text = capsys.readouterr().out
    assert "five_bar.yaml: lost a worker process at iteration 1 (BrokenProcessPool)" in text
    assert "every target reached [ok]" not in text
