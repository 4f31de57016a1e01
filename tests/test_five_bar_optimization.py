"""End to end, as a user runs it: the five-bar fails check, optimize repairs it,
and the result passes check and a dense 60 × 60 check (issue 4's "done when")."""

import json
import shutil
from pathlib import Path

import pytest

from typer.testing import CliRunner

from linkopt.cli import app

ROOT = Path(__file__).parent.parent
runner = CliRunner()


@pytest.mark.slow
def test_optimize_turns_a_failing_five_bar_into_a_passing_one(tmp_path):
    src = tmp_path / "five_bar.yaml"
    shutil.copy(ROOT / "mechanisms" / "five_bar.yaml", src)

    before = runner.invoke(app, ["check", str(src), "--json"])
    assert before.exit_code == 1, before.output
    rep = json.loads(before.stdout)
    assert rep["ok"] is False and rep["reachability"] > 0 and rep["singularity"] > 0
    assert any("forward" in v for v in rep["verdict"]) and any("out of reach" in v for v in rep["verdict"])

    opt = runner.invoke(app, ["optimize", str(src), "--config", str(ROOT / "configs" / "five_bar_quick.yaml"),
                              "--json"])
    assert opt.exit_code == 0, opt.output
    res = json.loads(opt.stdout)
    assert res["ok"] is True and res["after"]["f_design"] <= 1e-9
    out = Path(res["output"])
    assert out == tmp_path / "five_bar.optimized.yaml"

    after = runner.invoke(app, ["check", str(out), "--dense", "60", "--json"])
    assert after.exit_code == 0, after.output
    rep = json.loads(after.stdout)
    assert rep["ok"] is True and rep["f_design"] <= 1e-9
    assert rep["dense"]["cells"] == 3600 and rep["dense"]["ok"] is True
    assert rep["dense"]["max_f_sing"] < rep["alpha_minus"]
    # judged by the initial design's yardstick, written into the optimized file
    assert abs(rep["alpha_minus"] - res["before"]["alpha_minus"]) <= 1e-9 * res["before"]["alpha_minus"]
