"""The physical measures on a mechanism they were not built around (issue 22): the shipped Stewart platform
with solid legs around a central post. ``solve --json``'s clearance at random platform poses against an
independent closed form (tests/reference/parallel_closed_forms.py's platform pose, each leg the straight line
from its base joint to its ball joint, a plain segment distance written here; nothing of linkopt), and
``check``'s verdict naming the pair the closed form finds closest over the IK targets."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import parallel_closed_forms as pcf
from linkopt.cli import app

ROOT = Path(__file__).resolve().parents[1]
STEWART = ROOT / "mechanisms" / "stewart.yaml"
LEGS = range(6)
#: legs as capsules (a wider lower tube, a narrower upper rod) and a central post on the base
SOLID = ("geometry:\n" + "".join(f"  lower_{i}: {{radius: 8}}\n  upper_{i}: {{radius: 6}}\n" for i in LEGS)
         + "  ground: {capsules: [[[0, 0, -10], [0, 0, 130], 45]]}\nclearance: {min: 3}\n")
runner = CliRunner()


def _point_segment(p, a, b):
    ab = b - a
    u = 0.0 if ab @ ab == 0 else min(1.0, max(0.0, (p - a) @ ab / (ab @ ab)))
    return float(np.linalg.norm(a + u * ab - p))


def segment_distance(p0, p1, q0, q1):
    """min over s of the distance from p(s) to [q0, q1] (convex in s): golden-section search."""
    f = lambda s: _point_segment(p0 + s * (p1 - p0), q0, q1)  # noqa: E731
    lo, hi, g = 0.0, 1.0, (math.sqrt(5) - 1) / 2
    for _ in range(200):
        m1, m2 = hi - g * (hi - lo), lo + g * (hi - lo)
        lo, hi = (lo, m2) if f(m1) <= f(m2) else (m1, hi)
    return min(f(0.5 * (lo + hi)), f(0.0), f(1.0))


def closed_form_clearance(J, pose):
    """(clearance mm, {body, body}) at platform pose (x, y, z mm, roll, pitch, yaw deg): leg i runs from its
    base joint B_i to its ball joint P_i = p + R (P0_i − p0); its lower body carries [B_i, B_i + d_i n_i], its
    upper body [P_i − d_i n_i, P_i], d_i the rest distance from B_i to the prismatic joint's point."""
    p0 = np.array([0.0, 0.0, 150.0])
    R = pcf.rot_zyx(*np.radians(pose[3:]))
    caps = [("ground", np.array([0, 0, -10.0]), np.array([0, 0, 130.0]), 45.0)]
    for i in LEGS:
        B, P0, mid = J[f"base_{i}"][0], J[f"top_{i}"][0], J[f"leg_{i}"][0]
        P = np.asarray(pose[:3], float) + R @ (P0 - p0)
        n, d = (P - B) / np.linalg.norm(P - B), np.linalg.norm(mid - B)
        caps += [(f"lower_{i}", B, B + d * n, 8.0), (f"upper_{i}", P - d * n, P, 6.0)]
    best = (math.inf, None)
    for (a, p0_, p1_, ra), (b, q0, q1, rb) in itertools.combinations(caps, 2):
        if a.split("_")[-1] == b.split("_")[-1] and "ground" not in (a, b):  # one leg's two bodies share its joint
            continue
        c = segment_distance(p0_, p1_, q0, q1) - ra - rb
        best = min(best, (c, {a, b}), key=lambda t: t[0])
    return best


@pytest.fixture(scope="module")
def solid(tmp_path_factory):
    path = tmp_path_factory.mktemp("stewart") / "stewart_solid.yaml"
    path.write_text(STEWART.read_text() + SOLID)
    return path


def test_solve_json_clearance_matches_the_closed_form_at_random_poses(solid):
    J = pcf.joints_of(STEWART)
    rng = np.random.default_rng(22)
    worst, pairs = 0.0, set()
    for _ in range(12):
        pose = np.concatenate([rng.uniform(-20, 20, 2), rng.uniform(130, 170, 1), rng.uniform(-10, 10, 2),
                               rng.uniform(-15, 15, 1)])
        ee = ",".join(f"{k}={v:.6f}" for k, v in zip(("x", "y", "z", "roll", "pitch", "yaw"), pose))
        r = runner.invoke(app, ["solve", str(solid), "--ee", ee, "--json"])
        assert r.exit_code == 0, r.stdout
        got = json.loads(r.stdout)["clearance"]
        want, pair = closed_form_clearance(J, np.array([float(x.split("=")[1]) for x in ee.split(",")]))
        assert set(got["bodies"]) == pair
        worst = max(worst, abs(got["min"] - want) / abs(want))
        pairs.add(tuple(sorted(pair)))
    assert worst <= 1e-6, worst
    assert len(pairs) >= 2  # more than one pair was the closest


@pytest.mark.slow
def test_check_names_the_pair_the_closed_form_finds_closest(solid, tmp_path):
    cfg = tmp_path / "c.yaml"
    cfg.write_text("sampling: {per_dimension: 2}\n")
    solid.write_text(solid.read_text().replace("clearance: {min: 3}", "clearance: {min: 12}"))
    r = runner.invoke(app, ["check", str(solid), "-c", str(cfg), "--json"])
    rep = json.loads(r.stdout)
    assert r.exit_code == 1 and not rep["ok"]
    J = pcf.joints_of(STEWART)
    names = ("x", "y", "z", "roll", "pitch", "yaw")
    # the reached targets (some corners need a leg beyond its stroke: the shipped design's fault)
    ik = [(closed_form_clearance(J, np.array([s["target"][k] for k in names])), s) for s in rep["samples"]
          if s["reached"]]
    assert len(ik) >= 40
    tol = 1e-4  # mm: an IK sample meets its target to within its reach tolerance, not exactly
    for (c, pair), s in ik:  # each target's value is at most the closed form's there (the search may find worse)
        assert s["clearance"]["min"] <= c + tol
        if s["clearance"]["source"] == "ik":
            assert s["clearance"]["min"] == pytest.approx(c, abs=tol) and set(s["clearance"]["bodies"]) == pair
    worst = rep["clearance_check"]
    a, b = worst["bodies"]
    line = next(v for v in rep["verdict"] if "clearance.min is 12 mm" in v)
    assert line.startswith(f"{a} and {b} ")
    (c, pair), _ = min(ik, key=lambda t: t[0][0])
    assert worst["min"] <= c + tol  # the worst over the box is at most the closed form's worst target
    if worst["source"] == "ik" and worst["min"] == pytest.approx(c, abs=tol):
        assert {a, b} == pair
