"""Fabrication tolerance (issue 12): the `tolerance:` block, the Monte Carlo certificate of
`check --tolerance` against a closed-form Monte Carlo on the five-bar, its determinism across
worker counts, the robust optimizer against the plain one, and bad values.

Closed-form reference: copy i of the five-bar is rebuilt here from the documented perturbation
model alone (at_j + D·u_ij, u from numpy's default_rng([seed, 0, i])), and a copy passes when
every target of the 3×3 grid is reachable on the rest branch of both legs
(tests/reference/five_bar_closed_form.py). α− is set out of reach (1e6) so that the verdict is
reachability alone, which the closed form gives exactly.
"""

from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import five_bar_closed_form as cf

from linkopt.analysis import certify, perturbed_copy, target_grid
from linkopt.analysis.robustness import wilson_interval
from linkopt.cli import app
from linkopt.errors import ParameterError
from linkopt.io import dump_mechanism, load_mechanism, parse_mechanism, resolve_config
from linkopt.model import Tolerance
from linkopt.optimize import optimize_design, optimized_header

ROOT = Path(__file__).resolve().parents[1]
#: the optimized five-bar and 2-DOF neck as shipped before the tolerance (fixed geometries: the
#: neck's copies fail at ±0.25 mm, the issue's "3 of 8"; the five-bar's only far beyond)
OPT_FIVE_BAR = ROOT / "tests" / "reference" / "before_tolerance_five_bar.yaml"
OPT_NECK = ROOT / "tests" / "reference" / "before_tolerance_neck_2dof.yaml"
runner = CliRunner()


def _without_tolerance(text: str) -> str:
    return re.sub(r"(?m)^(# fabrication tolerance.*\n)?tolerance: .*\n", "", text)


def five_bar(position: float, alpha_minus: float | None = None, extra: str = "") -> str:
    """The optimized five-bar with ``tolerance: {position}`` (and α− replaced)."""
    text = _without_tolerance(OPT_FIVE_BAR.read_text())
    if alpha_minus is not None:
        text, n = re.subn(r"alpha_minus: [0-9.e+]+", f"alpha_minus: {alpha_minus}", text)
        assert n == 1
    return text + f"tolerance: {{position: {position}}}\n" + extra


def closed_form_passes(mech, position: float, seed: int, index: int) -> tuple[bool, list[int]]:
    """Copy ``index`` by the documented model, judged by the closed form: (passes, unreached targets)."""
    at = np.array([j.at for j in mech.joints]) / 1e-3 + position * np.random.default_rng(
        [seed, 0, index]).uniform(-1, 1, (len(mech.joints), 3))
    names = [j.name for j in mech.joints]
    pts = [at[names.index(n), :2] for n in ("motor_l", "motor_r", "elbow_l", "elbow_r", "tip")]
    g = cf.geometry_from_points(*pts)
    unreached = [i for i, (x, y) in enumerate(target_grid(mech, 3) / 1e-3) if cf.backward(g, x, y) is None]
    return not unreached, unreached


def test_tolerance_block_is_read_in_si_and_written_back(tmp_path):
    text = five_bar(0.25).replace("tolerance: {position: 0.25}", "tolerance: {position: 0.25, axis: 0.5}")
    mech = parse_mechanism(text, "fb.yaml")
    assert mech.tolerance == Tolerance(pytest.approx(0.25e-3), pytest.approx(np.radians(0.5)))
    again = parse_mechanism(dump_mechanism(mech), "again.yaml")
    assert again.tolerance == Tolerance(pytest.approx(0.25e-3), pytest.approx(np.radians(0.5)))
    assert "tolerance: {position: 0.25, axis: 0.5}" in dump_mechanism(mech)
    assert parse_mechanism(_without_tolerance(text), "none.yaml").tolerance is None
    only_axis = parse_mechanism(_without_tolerance(text) + "tolerance: {axis: 1}\n", "axis.yaml")
    assert only_axis.tolerance.position == 0 and only_axis.tolerance.axis == pytest.approx(np.radians(1))


def test_perturbed_copy_is_a_new_mechanism_within_the_tolerance():
    mech = replace(parse_mechanism(five_bar(0.25), "fb.yaml"), tolerance=Tolerance(0.25e-3, np.radians(2.0)))
    copy = perturbed_copy(mech, 3, 0.25e-3, np.radians(2.0), 7)
    assert copy is not mech and copy.reference_length == mech.reference_length
    moved = np.array([c.at - j.at for c, j in zip(copy.joints, mech.joints)])
    assert np.all(np.abs(moved) <= 0.25e-3) and np.any(np.abs(moved) > 0.1e-3)
    tilt = [np.degrees(np.arccos(np.clip(c.axis @ j.axis, -1, 1))) for c, j in zip(copy.joints, mech.joints)]
    assert max(tilt) <= 2.0 + 1e-9 and min(tilt) > 0
    assert np.array_equal(perturbed_copy(mech, 3, 0.25e-3, np.radians(2.0), 7).joints[4].at, copy.joints[4].at)
    assert not np.array_equal(perturbed_copy(mech, 4, 0.25e-3, np.radians(2.0), 7).joints[4].at, copy.joints[4].at)


def test_wilson_interval():
    lo, hi = wilson_interval(3, 8)
    assert (lo, hi) == (pytest.approx(0.1368, abs=1e-4), pytest.approx(0.6943, abs=1e-4))
    assert wilson_interval(200, 200)[1] == 1.0 and wilson_interval(200, 200)[0] == pytest.approx(0.9812, abs=1e-4)


@pytest.mark.slow
def test_certificate_matches_a_closed_form_monte_carlo():
    """Same copies, same verdicts (and same unreached targets), same margin."""
    mech = parse_mechanism(five_bar(8, alpha_minus="1.0e+6"), "fb.yaml")
    cfg = resolve_config(mech, None, {"robustness": {"trials": 12, "margin_steps": 2, "seed": 0}})
    cert = certify(mech, cfg)
    reference = [closed_form_passes(mech, 8.0, 0, i) for i in range(12)]
    assert [v.passes for v in cert.verdicts] == [r[0] for r in reference]
    assert [[i for kind, i in v.reasons if kind == "unreached"] for v in cert.verdicts] == [r[1] for r in reference]
    assert 0 < cert.passed < 12 and not cert.ok  # the test exercises both verdicts
    # the margin: the bisection of the docstring on the closed form's verdicts (12 copies: all must pass)
    lo, hi = 0.0, 8.0
    for _ in range(2):
        d = (lo + hi) / 2
        lo, hi = (d, hi) if all(closed_form_passes(mech, d, 0, i)[0] for i in range(12)) else (lo, d)
    assert cert.margin == pytest.approx(lo * 1e-3)


@pytest.mark.slow
def test_check_tolerance_is_the_same_whatever_the_workers(tmp_path):
    f = tmp_path / "neck.yaml"
    f.write_text(_without_tolerance(OPT_NECK.read_text()) + "tolerance: {position: 0.25}\n"
                 + "config: {robustness: {margin_steps: 1}}\n")
    reps = []
    for w in (1, 2):
        r = runner.invoke(app, ["check", str(f), "--tolerance", "--trials", "6", "--workers", str(w), "--json"])
        assert r.exit_code == 1, r.output
        reps.append(json.loads(r.stdout)["robustness"])
    assert reps[0] == reps[1]
    rob = reps[0]
    assert rob["trials"] == 6 and rob["passed"] < 6 and rob["ok"] is False
    assert any(x["reason"] == "unreached" and x["target"]["pitch"] == 45 for x in rob["reasons"])
    assert rob["interval"][0] < rob["rate"] < rob["interval"][1] and rob["margin"] < 0.25


def test_check_tolerance_prints_the_certificate(tmp_path):
    f = tmp_path / "fb.yaml"
    f.write_text(five_bar(8, alpha_minus="1.0e+6", extra="config: {robustness: {margin_steps: 0}}\n"))
    r = runner.invoke(app, ["check", str(f), "--trials", "12", "--workers", "1"])
    assert r.exit_code == 1
    assert "8 of 12 copies pass at ±8 mm (66.7 %" in r.stdout
    assert "out of reach" in r.stdout and "worst: copy" in r.stdout
    ok = runner.invoke(app, ["check", str(f), "--tolerance-position", "0.25", "--trials", "4", "-w", "1"])
    assert ok.exit_code == 0 and "4 of 4 copies pass at ±0.25 mm" in ok.stdout


def test_robust_optimization_passes_more_copies_than_the_plain_one(tmp_path):
    """From the optimized five-bar at ±8 mm (7 of 12 copies fail): the plain optimizer keeps
    the design where it is (it passes; the regularizer pulls to it), the robust one moves inward."""
    extra = ("config: {optimizer: {particles: 4, iterations: 1, patience: 1}, "
             "robustness: {trials: 12, margin_steps: 0, copies: 2, inflate: 1.0}}\n")
    robust = parse_mechanism(five_bar(8, alpha_minus=None, extra=extra), str(tmp_path / "r.yaml"))
    plain = replace(robust, tolerance=None)
    cfg = resolve_config(robust)
    res_plain = optimize_design(plain, cfg, workers=1, seed=0)
    res_robust = optimize_design(robust, cfg, workers=1, seed=0)
    assert res_plain.certificate is None and res_robust.certificate is not None
    plain_cert = certify(replace(res_plain.mech, tolerance=robust.tolerance), cfg)
    assert res_robust.certificate.passed > plain_cert.passed
    assert res_robust.success == res_robust.certificate.ok
    # the optimized file keeps the tolerance and records its certificate in the header
    text = dump_mechanism(res_robust.mech, optimized_header(Path("r.yaml"), res_robust))
    assert f"tolerance certificate (linkopt check --tolerance): {res_robust.certificate.passed} of 12 copies" in text
    assert parse_mechanism(text, "again.yaml").tolerance == robust.tolerance


@pytest.mark.parametrize("block, path, expected", [
    ("tolerance: {position: -0.1}\n", "tolerance.position", "expected a non-negative length (mm)"),
    ("tolerance: {axis: -1}\n", "tolerance.axis", "expected a non-negative angle (deg)"),
    ("tolerance: {position: 0.2, angle: 1}\n", "tolerance.angle", "unknown key"),
    ("tolerance: 0.25\n", "tolerance", "expected a mapping {position: 0.25, axis: 0.5}"),
    ("config: {robustness: {trials: 0}}\n", "config.robustness.trials", "expected a whole number from 1 to"),
    ("config: {robustness: {required: 0}}\n", "config.robustness.required", "expected a number in (0, 1]"),
    ("config: {robustness: {required: 1.5}}\n", "config.robustness.required", "expected a number in (0, 1]"),
])
def test_bad_values_name_file_path_and_line(tmp_path, block, path, expected):
    f = tmp_path / "bad.yaml"
    text = _without_tolerance(OPT_FIVE_BAR.read_text())
    f.write_text(text + block)
    line = text.count("\n") + 1
    r = runner.invoke(app, ["check", str(f), "--tolerance"])
    assert r.exit_code == 2
    assert f"{f}:{line}: {path}: {expected}" in r.stderr


def test_bad_flags_and_a_file_without_tolerance(tmp_path):
    f = tmp_path / "fb.yaml"
    f.write_text(_without_tolerance(OPT_FIVE_BAR.read_text()))
    r = runner.invoke(app, ["check", str(f), "--tolerance"])
    assert r.exit_code == 2 and f"{f}: no tolerance: block to certify" in r.stderr and "--tolerance-position" in r.stderr
    r = runner.invoke(app, ["check", str(f), "--tolerance-position", "-1"])
    assert r.exit_code == 2 and "--tolerance-position: expected a non-negative length" in r.stderr
    r = runner.invoke(app, ["check", str(f), "--tolerance", "--trials", "0"])
    assert r.exit_code == 2 and "--trials" in r.stderr
    mech = load_mechanism(f)
    with pytest.raises(ParameterError, match="expected a whole number ≥ 1"):
        certify(mech, resolve_config(mech), position=0.25e-3, trials=0)
    with pytest.raises(ParameterError, match="no tolerance: block"):
        certify(mech, resolve_config(mech))
