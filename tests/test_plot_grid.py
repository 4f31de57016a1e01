"""Issue 13 item 7: ``plot`` with 4 to 6 variables draws a grid of 2-D sections, one per pair.

Synthetic mechanisms: the five-bar (rods 56.6 mm from elbows at (±40, 60), cranks 60 mm from
motors at (±40, 0)) on a turntable on a lift (4 variables: x, y, z, turn), and that on a
slide (5: … and the carriage's s); the shipped Stewart platform (6). Resolutions are tiny.
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from linkopt.cli import app
from linkopt.io import load_mechanism, resolve_config
from linkopt.maps import compute_rasters, grid_pairs, is_grid, map_count, map_specs, section_point
from linkopt.viz import design_figure

ROOT = Path(__file__).resolve().parent.parent
STEWART = ROOT / "mechanisms" / "stewart.yaml"
runner = CliRunner()

_FIVE_BAR = """\
  motor_l: {type: revolute, bodies: [table, crank_l], at: [-40, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150]}}
  motor_r: {type: revolute, bodies: [table, crank_r], at: [40, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150]}}
  elbow_l: {type: revolute, bodies: [crank_l, rod_l], at: [-40, 60, 0], axis: [0, 0, 1]}
  elbow_r: {type: revolute, bodies: [crank_r, rod_r], at: [40, 60, 0], axis: [0, 0, 1]}
  tip:     {type: revolute, bodies: [rod_l, rod_r], at: [0, 100, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: rod_l, joint: tip}, coordinate: x, range: [-30, 30]}
  y: {point: {body: rod_l, joint: tip}, coordinate: y, range: [60, 110]}
  z: {point: {body: rod_l, joint: tip}, coordinate: z, range: [-10, 10]}
  turn: {joint: yaw, range: [-20, 20]}
"""

FOUR = """\
linkopt: 1
name: lifted-five-bar
units: {length: mm, angle: deg}
bodies: [ground, mast, table, crank_l, crank_r, rod_l, rod_r]
ground: ground
joints:
  lift:    {type: prismatic, bodies: [ground, mast], at: [0, 0, 0], axis: [0, 0, 1], motor: {range: [-20, 20]}}
  yaw:     {type: revolute, bodies: [mast, table], at: [0, 0, 0], axis: [0, 0, 1], motor: {range: [-40, 40]}}
""" + _FIVE_BAR

FIVE = """\
linkopt: 1
name: sliding-five-bar
units: {length: mm, angle: deg}
bodies: [ground, carriage, mast, table, crank_l, crank_r, rod_l, rod_r]
ground: ground
joints:
  slide:   {type: prismatic, bodies: [ground, carriage], at: [0, 0, 0], axis: [1, 0, 0], motor: {range: [-15, 15]}}
  lift:    {type: prismatic, bodies: [carriage, mast], at: [0, 0, 0], axis: [0, 0, 1], motor: {range: [-20, 20]}}
  yaw:     {type: revolute, bodies: [mast, table], at: [0, 0, 0], axis: [0, 0, 1], motor: {range: [-40, 40]}}
""" + _FIVE_BAR + """\
  s: {point: {body: carriage, at: [0, 0, 0]}, coordinate: x, range: [-10, 10]}
"""

REACH = 60.0 + np.hypot(40.0, 40.0)  # mm: crank + rod, the farthest the tip gets from a motor


@pytest.fixture(scope="module")
def mechs(tmp_path_factory):
    d = tmp_path_factory.mktemp("grid")
    (d / "four.yaml").write_text(FOUR)
    (d / "five.yaml").write_text(FIVE)
    return {4: load_mechanism(d / "four.yaml"), 5: load_mechanism(d / "five.yaml"),
            6: load_mechanism(STEWART), "dir": d}


@pytest.fixture(scope="module")
def four_grid(mechs):
    m = mechs[4]
    fig, rasters = design_figure(m, ("motor", "ee"), 8, config=resolve_config(m, None))
    return m, fig, rasters


def _panel_labels(fig):
    """(x label, y label) of every map panel (axes with an image) of a figure, subfigures included."""
    out = []
    for ax in _all_axes(fig):
        if ax.images:
            out.append((ax.get_xlabel(), ax.get_ylabel(), ax))
    return out


def _all_axes(fig):
    """Every axes of the figure, its subfigures' included, once."""
    axes = {id(ax): ax for ax in fig.axes}
    for sub in fig.subfigs:
        axes.update({id(ax): ax for ax in _all_axes(sub)})
    return list(axes.values())


def _texts(fig):
    return [t.get_text() for t in fig.texts] + [t for sub in fig.subfigs for t in _texts(sub)]


def test_pairs_and_counts(mechs):
    assert grid_pairs(4) == [(0, 1), (0, 2), (1, 2), (0, 3), (1, 3), (2, 3)]
    for d in (4, 5, 6):
        assert len(grid_pairs(d)) == d * (d - 1) // 2
        assert is_grid(mechs[d]) and not is_grid(mechs[d], sections=3)
        assert map_count(mechs[d], 2) == d * (d - 1)
        assert map_count(mechs[d], 1, sections=3) == 3


@pytest.mark.parametrize("d", [4, 5, 6])
def test_specs_one_per_pair_through_the_point(mechs, d):
    m = mechs[d]
    specs = map_specs(m, ("motor", "ee"), 4)
    assert len(specs) == d * (d - 1)
    for space, part in (("motor", specs[:len(specs) // 2]), ("ee", specs[len(specs) // 2:])):
        assert [(s.ix, s.iy) for s in part] == grid_pairs(d)
        assert all(s.space == space for s in part)
        p = section_point(m, space)
        for s in part:
            keep = [i for i in range(d) if i not in (s.ix, s.iy)]
            np.testing.assert_allclose(s.base[keep], p[keep])


def test_section_point_is_rest_clipped(mechs):
    np.testing.assert_allclose(section_point(mechs[6], "ee"), [0, 0, 0.150, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(section_point(mechs[6], "motor"), np.zeros(6), atol=1e-12)
    # the five-bar's tip rests at y = 100 mm, inside [60, 110]; z = 0 inside [-10, 10]
    np.testing.assert_allclose(section_point(mechs[4], "ee"), [0, 0.100, 0, 0], atol=1e-12)
    # a slice value replaces the rest value; the rest is clipped into the target range
    np.testing.assert_allclose(section_point(mechs[4], "ee", {"x": 0.01})[0], 0.01)
    narrow = load_mechanism(_write(mechs["dir"], "narrow.yaml", FOUR.replace("range: [60, 110]", "range: [60, 90]")))
    assert section_point(narrow, "ee")[1] == pytest.approx(0.090)


def _write(d, name, text):
    (d / name).write_text(text)
    return d / name


@pytest.mark.parametrize("d", [4, 5])
def test_figure_panels_and_labels(mechs, d, four_grid):
    m = mechs[d]
    fig, rasters = four_grid[1:] if d == 4 else design_figure(m, ("motor", "ee"), 6)
    panels = _panel_labels(fig)
    assert len(panels) == len(rasters) == d * (d - 1)
    ee = [v.name for v in m.end_effector]
    unit = {v.name: "mm" if v.is_length else "deg" for v in m.end_effector}
    # per space, the bottom row names the x variables 0 … d−2 and the left column the y variables 1 … d−1
    # (with units), each once; the other panels carry no labels
    for names, units in ((ee, [unit[n] for n in ee]), ([x.name for x in m.motors],
                                                       ["deg" if x.kind == "angle" else "mm" for x in m.motors])):
        labels = [f"{n} ({u})" for n, u in zip(names, units)]
        assert sorted(x for x, _, _ in panels if x in labels) == sorted(labels[:-1])
        assert sorted(y for _, y, _ in panels if y in labels) == sorted(labels[1:])
    assert sum(1 for x, _, _ in panels if x) == sum(1 for _, y, _ in panels if y) == 2 * (d - 1)
    assert any(t.startswith("sections through") and "y = 100 mm" in t for t in _texts(fig))
    bar = [ax for ax in _all_axes(fig) if "log scale" in ax.get_ylabel()]
    assert len(bar) == 1  # one shared colour bar


def test_stewart_figure_has_fifteen_panels_per_space(mechs):
    fig, rasters = design_figure(mechs[6], ("motor", "ee"), 4)
    assert len(_panel_labels(fig)) == len(rasters) == 30
    assert {r.names for r in rasters if r.space == "ee"} == {
        (a, b) for i, b in enumerate(["x", "y", "z", "roll", "pitch", "yaw"]) for a in ["x", "y", "z", "roll", "pitch", "yaw"][:i]}


def test_infeasible_cells_where_the_five_bar_cannot_reach(four_grid):
    _, _, rasters = four_grid
    r = next(r for r in rasters if r.space == "ee" and r.names == ("x", "y"))
    assert r.fixed == pytest.approx({"z": 0.0, "turn": 0.0})
    X, Y = np.meshgrid(r.x * 1e3, r.y * 1e3)
    far = np.maximum(np.hypot(X + 40, Y), np.hypot(X - 40, Y)) > REACH + 1.0
    assert far.any() and np.isnan(r.f_sing[far]).all()
    assert r.feasible.sum() > r.f_sing.size // 3
    # (z, turn) with the tip held at rest's (0, 100) in the world: the turned table sees the tip at
    # R(−turn)(0, 100), out of motor_l's reach beyond ≈ ±20.6° (whatever z, which the lift gives)
    r2 = next(r for r in rasters if r.space == "ee" and r.names == ("z", "turn"))
    t = r2.y[:, None] * np.ones((1, len(r2.x)))
    reach = np.maximum(np.hypot(100 * np.sin(np.abs(t)) + 40, 100 * np.cos(t)),
                       np.hypot(100 * np.sin(np.abs(t)) - 40, 100 * np.cos(t)))
    assert (reach > REACH + 1).any() and (reach < REACH - 1).any()
    assert np.isnan(r2.f_sing[reach > REACH + 1]).all() and r2.feasible[reach < REACH - 1].all()


def test_slice_moves_the_sections(mechs):
    m = mechs[4]
    specs = map_specs(m, ("ee",), 4, slice={"y": 0.115, "turn": np.radians(10)})
    for s in specs:
        if 1 not in (s.ix, s.iy):
            assert s.base[1] == pytest.approx(0.115)
        if 3 not in (s.ix, s.iy):
            assert s.base[3] == pytest.approx(np.radians(10))
    r = compute_rasters(m, [s for s in specs if (s.ix, s.iy) == (0, 2)])[0]
    # at y = 115 mm the tip reaches x only within the two circles of radius REACH about the motors
    X = r.x * 1e3
    far = np.hypot(np.abs(X) + 40, 115.0) > REACH + 1.0
    assert far.any() and np.isnan(r.f_sing[:, far]).all()
    assert r.fixed["y"] == pytest.approx(0.115)


def test_cli_grid_reports_the_section_point_and_exports(mechs, tmp_path):
    f = mechs["dir"] / "four.yaml"
    png, npz = tmp_path / "g.png", tmp_path / "g.npz"
    res = runner.invoke(app, ["plot", str(f), "--resolution", "5", "--slice", "turn=5", "-o", str(png),
                              "--data", str(npz), "-w", "1"])
    assert res.exit_code == 0, res.output
    assert "end-effector space, 6 sections through x = 0 mm, y = 100 mm, z = 0 mm, turn = 5 deg:" in res.output
    assert "motor space, 6 sections through lift = 0 mm, yaw = 0 deg, motor_l = 0 deg, motor_r = 0 deg:" in res.output
    assert "  (x, y): " in res.output and "  (z, turn): " in res.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    z = np.load(io.BytesIO(npz.read_bytes()))
    assert len(z["names"]) == 12 and list(z["spaces"]) == ["motor"] * 6 + ["ee"] * 6
    assert list(zip(z["x_names"][6:], z["y_names"][6:])) == [("x", "y"), ("x", "z"), ("y", "z"), ("x", "turn"),
                                                          ("y", "turn"), ("z", "turn")]
    assert z["map6_f_sing"].shape == (5, 5)


def test_cli_bad_slice_and_budget(mechs, tmp_path):
    f = mechs["dir"] / "four.yaml"
    res = runner.invoke(app, ["plot", str(f), "--slice", "w=1", "-o", str(tmp_path / "x.png")])
    assert res.exit_code == 2 and "w" in res.output and "Traceback" not in res.output
    res = runner.invoke(app, ["plot", str(STEWART), "--resolution", "3000", "-o", str(tmp_path / "y.png")])
    assert res.exit_code == 2 and "--resolution" in res.output and "30 maps" in res.output


@pytest.mark.slow
def test_cli_stewart_writes_a_png(tmp_path):
    png = tmp_path / "s.png"
    res = runner.invoke(app, ["plot", str(STEWART), "--resolution", "4", "-o", str(png), "-w", "1"])
    assert res.exit_code == 0, res.output
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert res.output.count("sections through") == 2 and "x = 0 mm, y = 0 mm, z = 150 mm, roll = 0 deg" in res.output
    assert res.output.count("cells feasible") == 30
