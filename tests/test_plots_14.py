"""Issue 14 item 7: plots that say what they show; deliverable 5's ``plot --data``.

Figure-level: the matplotlib Figure objects are inspected (artists, labels, legend
texts, colour-bar texts), not pixels.
"""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import linkopt
from linkopt import maps, viz
from linkopt.cli import app
from linkopt.io import resolve_config

ROOT = Path(__file__).resolve().parent.parent
FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
NECK = ROOT / "mechanisms" / "neck_3dof.yaml"
runner = CliRunner()

PENDULUM = """\
linkopt: 1
name: pendulum
units: {length: mm, angle: deg}
bodies: [ground, arm]
ground: ground
joints:
  shoulder: {type: revolute, bodies: [ground, arm], at: [0, 0, 0], axis: [0, 0, 1], motor: {range: [-120, 120]}}
end_effector:
  y: {point: {body: arm, at: [100, 0, 0]}, coordinate: y, range: [-80, 80]}
"""


@pytest.fixture(scope="module")
def five_bar():
    return linkopt.load_mechanism(FIVE_BAR)


@pytest.fixture(scope="module")
def fig_samples(five_bar):
    """The five-bar's maps (10 × 10) with its samples, under its resolved configuration."""
    cfg = resolve_config(five_bar, None)
    return viz.design_figure(five_bar, ("motor", "ee"), 10, config=cfg, samples=True)[0], cfg


def _legend(fig) -> list[str]:
    return [t.get_text() for leg in fig.legends for t in leg.get_texts()]


def _colourbar_ax(fig):
    return next(ax for ax in fig.axes if ax.get_ylabel().startswith("f_sing"))


def test_alpha_minus_is_on_the_colour_bar_and_a_contour_on_each_map(fig_samples, five_bar):
    fig, cfg = fig_samples
    am = linkopt.analysis.design_thresholds(five_bar, cfg).alpha_minus
    cb = _colourbar_ax(fig)
    assert "α−" in [t.get_text() for t in cb.texts]
    assert any(np.allclose(line.get_ydata(), am) for line in cb.get_lines())
    maps = [ax for ax in fig.axes if ax.get_images()]
    assert len(maps) == 2
    for ax in maps:  # a contour set at level α−
        levels = [lv for c in ax.collections if hasattr(c, "levels") for lv in c.levels]
        assert am in levels
    assert "f_sing = α− (pass/fail threshold)" in _legend(fig)


def test_the_colour_bar_has_one_label(fig_samples):
    cb = _colourbar_ax(fig_samples[0])
    assert cb.get_ylabel().count("f_sing") == 1 and "   " not in cb.get_ylabel()


def test_targets_are_drawn_reached_and_out_of_reach(fig_samples, five_bar):
    fig, cfg = fig_samples
    ev = linkopt.analysis.evaluate_design(five_bar, cfg)
    assert np.array([s.reached for s in ev.ik]).any() and not np.array([s.reached for s in ev.ik]).all()  # the initial five-bar misses some targets
    labels = _legend(fig)
    assert "target reached" in labels and "target out of reach" in labels
    ee = next(ax for ax in fig.axes if ax.get_images() and ax.get_xlabel().startswith("x"))
    pts = [c for c in ee.collections if c.get_offsets().shape[0] and "X" == getattr(c, "_marker_name", None)]
    xs = np.vstack([c.get_offsets() for c in ee.collections if c.get_offsets().shape[0]])
    missed = ev.targets[~np.array([s.reached for s in ev.ik])] * 1e3  # mm
    for t in missed:  # every missed target is marked where it is
        assert np.min(np.linalg.norm(xs - t, axis=1)) < 1e-9
    del pts


def test_without_samples_the_target_grid_is_drawn_in_ee_space(five_bar):
    cfg = resolve_config(five_bar, None)
    fig, _ = viz.design_figure(five_bar, ("ee",), 8, config=cfg)
    assert "targets of the check" in _legend(fig)
    ax = next(ax for ax in fig.axes if ax.get_images())
    pts = np.vstack([c.get_offsets() for c in ax.collections if c.get_offsets().shape[0]])
    grid = linkopt.analysis.target_grid(five_bar, int(cfg.sampling.per_dimension)) * 1e3
    assert all(np.min(np.linalg.norm(pts - g, axis=1)) < 1e-9 for g in grid)


def test_legend_names_the_pair_lines_and_distinct_box_styles(fig_samples):
    fig = fig_samples[0]
    leg = {t.get_text(): h for lg in fig.legends for t, h in zip(lg.get_texts(), lg.legend_handles)}
    assert "IK sample → its adversarial sample" in leg
    a, b = leg["feasible part of the target box"], leg["its image in motor space (BK)"]
    assert a.get_linestyle() != b.get_linestyle()


def test_drawings_name_bodies_and_joints_and_labels_can_be_turned_off(five_bar):
    from matplotlib.figure import Figure

    fig = viz.mechanism_figure(five_bar)
    texts = {t.get_text() for t in fig.axes[0].texts}
    assert {"crank_l", "crank_r", "rod_l", "rod_r"} <= texts  # bodies
    assert {"motor_l", "motor_r", "elbow_l", "elbow_r"} <= texts  # joints
    ax = Figure().add_subplot()
    viz.draw_mechanism(ax, five_bar, labels=False)
    assert not ax.texts
    neck = linkopt.load_mechanism(NECK)  # 3-D: the same
    texts = {t.get_text().strip() for t in viz.mechanism_figure(neck).axes[0].texts}
    assert "head" in texts and any("motor_yaw" in t for t in texts)


def test_pose_panel_is_titled_by_its_motors(tmp_path):
    from linkopt.viz.draw import state_title

    mech = linkopt.load_mechanism(FIVE_BAR)
    st = linkopt.kinematics.solve_forward_path(mech, np.radians([10.0, -5.0])).x
    assert viz.pose_label(mech, st) == "pose at motor_l = 10°, motor_r = −5°"
    assert state_title(mech, st, None) == "pose at motor_l = 10°, motor_r = −5°"
    fig, _ = viz.design_figure(mech, (), poses=[(None, st)])
    assert "pose at motor_l = 10°, motor_r = −5°" in [ax.get_title() for ax in fig.axes]
    assert not any("--motors" in ax.get_title() for ax in fig.axes)


def test_one_motor_mechanism_gets_curves(tmp_path):
    f = tmp_path / "pendulum.yaml"
    f.write_text(PENDULUM)
    mech = linkopt.load_mechanism(f)
    c = viz.line_curve(mech, "ee", 40)
    assert not c.reachable.all() and c.reachable.any()  # |y| > 100 mm is out of reach
    assert np.all(np.abs(c.x[c.reachable]) <= 0.1 + 1e-12)
    m = viz.line_curve(mech, "motor", 40)
    assert m.reachable.all() and np.nanargmin(m.f_sing) in (19, 20)  # most regular at 0°
    cfg = resolve_config(mech, None)
    fig, rasters = viz.design_figure(mech, ("motor", "ee"), 20, config=cfg)
    assert rasters == [] and len(fig.axes) == 2
    am = linkopt.analysis.design_thresholds(mech, cfg).alpha_minus
    for ax in fig.axes:
        assert any(np.allclose(line.get_ydata(), am) for line in ax.get_lines())
    assert {"unreachable", "α− (pass/fail threshold)"} <= set(_legend(fig))
    r = runner.invoke(app, ["plot", str(f), "-o", str(tmp_path / "p.png")])
    assert r.exit_code == 0, r.output
    assert "at least 2" not in r.output and (tmp_path / "p.png").stat().st_size > 1000


@pytest.fixture(scope="module")
def data_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("data")
    for ext in ("npz", "csv"):
        r = runner.invoke(app, ["plot", str(FIVE_BAR), "--resolution", "6", "--workers", "1", "-o",
                                str(d / f"m_{ext}.png"), "--data", str(d / f"m.{ext}")])
        assert r.exit_code == 0, r.output
        assert f"m.{ext}" in r.output
    mech = linkopt.load_mechanism(FIVE_BAR)
    rasters = maps.compute_rasters(mech, maps.map_specs(mech, ("motor", "ee"), 6), workers=1)
    return d, rasters


def test_plot_data_npz_loads_back_and_matches_the_rasters(data_files):
    d, rasters = data_files
    z = np.load(d / "m.npz")
    assert list(z["spaces"]) == ["motor", "ee"] and list(z["x_names"]) == ["motor_l", "x"]
    for k, r in enumerate(rasters):
        assert np.allclose(z[f"map{k}_x"], r.x * r.x_scale) and np.allclose(z[f"map{k}_y"], r.y * r.y_scale)
        assert np.array_equal(z[f"map{k}_f_sing"], r.f_sing, equal_nan=True)
        assert np.array_equal(z[f"map{k}_sigma_min_fk"], r.sigma_fk, equal_nan=True)
        assert np.array_equal(z[f"map{k}_sigma_min_bk"], r.sigma_bk, equal_nan=True)
        assert np.array_equal(z[f"map{k}_reachable"], r.feasible)


def test_plot_data_csv_loads_back_and_matches_the_rasters(data_files):
    d, rasters = data_files
    rows = list(csv.DictReader(io.StringIO((d / "m.csv").read_text())))
    assert list(rows[0]) == ["map", "x_name", "x", "y_name", "y", "f_sing", "sigma_min_fk", "sigma_min_bk",
                             "reachable"]
    assert len(rows) == sum(r.f_sing.size for r in rasters)
    k = 0
    for r in rasters:
        for i in range(len(r.y)):
            for j in range(len(r.x)):
                row = rows[k]
                k += 1
                assert row["x_name"] == r.names[0] and float(row["x"]) == pytest.approx(r.x[j] * r.x_scale)
                assert float(row["y"]) == pytest.approx(r.y[i] * r.y_scale)
                assert row["reachable"] == str(int(r.feasible[i, j]))
                if r.feasible[i, j]:
                    assert float(row["f_sing"]) == r.f_sing[i, j]
                    assert float(row["sigma_min_bk"]) == r.sigma_bk[i, j]
                else:
                    assert row["f_sing"] == "" and row["sigma_min_fk"] == ""


@pytest.mark.parametrize("args, words", [
    (["--data", "x.txt"], "name it .npz or .csv"),
    (["--data", "out.png"], "name it .npz or .csv"),
    (["--space", "none", "--draw", "--data", "x.npz"], "--space none"),
    (["--data", "."], "is a folder"),
])
def test_plot_data_bad_input_exits_2(tmp_path, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    r = runner.invoke(app, ["plot", str(FIVE_BAR), "--resolution", "6", "-o", "out.png", *args])
    assert r.exit_code == 2, r.output
    assert words in r.output and len(r.output.strip().splitlines()) == 1
    assert not (tmp_path / "out.png").exists()


def test_plot_data_refuses_to_overwrite(tmp_path):
    (tmp_path / "m.npz").write_bytes(b"old")
    r = runner.invoke(app, ["plot", str(FIVE_BAR), "--resolution", "6", "-o", str(tmp_path / "m.png"),
                            "--data", str(tmp_path / "m.npz")])
    assert r.exit_code == 2 and "--force" in r.output
    assert (tmp_path / "m.npz").read_bytes() == b"old"


def test_one_alpha_minus_label_when_the_designs_share_it():
    """An optimized file holds its initial design's α− (rounded in the YAML): one "α−", not "α−1"/"α−2"."""
    from matplotlib.figure import Figure

    from linkopt.viz.maps import colourbar

    fig = Figure()
    ax = fig.add_subplot()
    im = ax.imshow(np.array([[10.0, 100.0]]), norm=viz.f_sing_norm([], vmin=10.0, vmax=100.0))
    colourbar(fig, im, [ax], alpha_minus=(31.10014271511008, 31.1001427151))
    assert [t.get_text() for t in _colourbar_ax(fig).texts] == ["α−"]
    fig2 = Figure()
    ax2 = fig2.add_subplot()
    im2 = ax2.imshow(np.array([[10.0, 100.0]]), norm=viz.f_sing_norm([], vmin=10.0, vmax=100.0))
    colourbar(fig2, im2, [ax2], alpha_minus=(31.1, 42.6))
    assert [t.get_text() for t in _colourbar_ax(fig2).texts] == ["α−1", "α−2"]


def test_a_one_column_figure_keeps_its_legend_inside_the_figure(five_bar):
    """One space: a 6.1 in wide figure; the legend takes two entries per row, not four (which
    ran past both edges and pushed the y labels off the left edge)."""
    cfg = resolve_config(five_bar, None)
    fig, _ = viz.design_figure(five_bar, ("ee",), 8, config=cfg)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    (leg,) = fig.legends
    box, frame = leg.get_window_extent(renderer), fig.bbox
    assert frame.x0 <= box.x0 and box.x1 <= frame.x1
    for ax in fig.axes:
        assert ax.get_tightbbox(renderer).x0 >= frame.x0 - 1  # the y label inside (1 px)
