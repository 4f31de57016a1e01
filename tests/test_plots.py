"""Maps (linkopt.raster) against the five-bar's closed form; figures (linkopt.plots); ``linkopt plot``.

The closed form (``tests/reference/five_bar_closed_form.py``, mm/deg) gives the
rest branch at any point: a cell of the end-effector map is feasible iff both
legs reach it, a cell of the motor map iff the rods meet. linkopt's rasters are
SI. Cells whose 3×3 neighbourhood is all feasible or all infeasible in the
closed form must agree exactly (cells at the boundary may go either way).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

import five_bar_closed_form as cf  # noqa: E402

import linkopt  # noqa: E402
from linkopt.cli import app  # noqa: E402
from linkopt.maps import compute_rasters, ee_spec, map_specs, motor_spec  # noqa: E402

FIVE_BAR = ROOT / "mechanisms" / "five_bar.yaml"
NECK = ROOT / "mechanisms" / "neck_2dof.yaml"
MM = 1e3  # mm per m
runner = CliRunner()

TURNTABLE = """\
linkopt: 1
name: five-bar-on-turntable
units: {length: mm, angle: deg}
bodies: [ground, table, crank_l, crank_r, rod_l, rod_r]
ground: ground
joints:
  yaw:     {type: revolute, bodies: [ground, table], at: [0, 0, 0], axis: [0, 0, 1], motor: {range: [-40, 40]}}
  motor_l: {type: revolute, bodies: [table, crank_l], at: [-40, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150]}}
  motor_r: {type: revolute, bodies: [table, crank_r], at: [40, 0, 0], axis: [0, 0, 1], motor: {range: [-150, 150]}}
  elbow_l: {type: revolute, bodies: [crank_l, rod_l], at: [-40, 60, 0], axis: [0, 0, 1]}
  elbow_r: {type: revolute, bodies: [crank_r, rod_r], at: [40, 60, 0], axis: [0, 0, 1]}
  tip:     {type: revolute, bodies: [rod_l, rod_r], at: [0, 100, 0], axis: [0, 0, 1]}
end_effector:
  x: {point: {body: rod_l, joint: tip}, coordinate: x, range: [-30, 30]}
  y: {point: {body: rod_l, joint: tip}, coordinate: y, range: [60, 110]}
  turn: {joint: yaw, range: [-20, 20]}
"""


def _uniform(mask: np.ndarray) -> np.ndarray:
    """Cells whose 3×3 neighbourhood (clipped at the border) has one value of ``mask``."""
    m = mask.astype(int)
    P = np.pad(m, 1, mode="edge")
    stack = np.stack([P[i:i + m.shape[0], j:j + m.shape[1]] for i in range(3) for j in range(3)])
    return stack.min(axis=0) == stack.max(axis=0)


@pytest.fixture(scope="module")
def five_bar():
    return linkopt.load_mechanism(FIVE_BAR)


@pytest.fixture(scope="module")
def geometry():
    return cf.load_geometry(str(FIVE_BAR))


@pytest.fixture(scope="module")
def maps(five_bar):
    """(motor map, end-effector map) of the five-bar, 25 × 25 (the box trace coarse)."""
    return compute_rasters(five_bar, [motor_spec(five_bar, 25), ee_spec(five_bar, 25)], workers=1, trace_points=40)


# --------------------------------------------------------------------------- raster data vs the closed form
def test_ee_map_feasible_cells_are_the_closed_form_reachable_set(maps, geometry):
    _, r = maps
    assert r.space == "ee" and r.names == ("x", "y") and r.f_sing.shape == (25, 25)
    # the grid: the target box enlarged by 25 % on each side
    assert r.x[0] * MM == pytest.approx(-45.0) and r.x[-1] * MM == pytest.approx(45.0)
    assert r.y[0] * MM == pytest.approx(35.0) and r.y[-1] * MM == pytest.approx(125.0)
    X, Y = np.meshgrid(r.x * MM, r.y * MM)
    bk = cf.backward(geometry, X, Y)
    reach = np.isfinite(bk["motor_l"]) & np.isfinite(bk["motor_r"])
    assert 0.3 < reach.mean() < 0.9  # the box is partly out of reach
    inner = _uniform(reach)
    assert np.array_equal(r.feasible[inner], reach[inner])
    assert np.isnan(r.f_sing[~r.feasible]).all() and np.isnan(r.motors[~r.feasible]).all()
    # on the rest branch: the motors are the closed form's
    ok = r.feasible & reach
    deg = np.degrees(r.motors)
    assert np.max(np.abs(deg[..., 0] - bk["motor_l"])[ok]) < 1e-6
    assert np.max(np.abs(deg[..., 1] - bk["motor_r"])[ok]) < 1e-6
    # and the end effector is where it was asked to be
    assert np.max(np.abs(r.end_effector[..., 0] * MM - X)[ok]) < 1e-6


def test_ee_map_is_bright_near_the_forward_singular_curve_and_the_workspace_boundary(maps, geometry):
    _, r = maps
    X, Y = np.meshgrid(r.x * MM, r.y * MM)
    P = np.stack([X, Y], -1)
    h = (r.x[1] - r.x[0]) * MM
    curve = cf.forward_singular_points(geometry, (X.min(), X.max()), (Y.min(), Y.max()))
    assert len(curve) > 10  # the curve crosses the map (and the box)
    d = np.min(np.linalg.norm(P[:, :, None, :] - curve[None, None], axis=-1), axis=-1)
    bk = cf.backward(geometry, X, Y)
    bl, br = cf.backward_singularity_measure(geometry, P, bk["elbow_l"], bk["elbow_r"])
    leg = np.minimum(np.abs(bl), np.abs(br))
    far = r.feasible & (d > 3 * h) & (leg > 0.5)  # away from both kinds of singularity
    near_fwd = r.feasible & (d < 0.5 * h)  # within half a cell of the forward-singular curve
    near_edge = r.feasible & (leg < 0.3)  # a leg nearly stretched or folded: the workspace boundary
    assert far.sum() > 50 and near_fwd.sum() > 5 and near_edge.sum() >= 3
    assert np.min(r.f_sing[near_fwd]) > 2 * np.max(r.f_sing[far])
    assert np.max(r.sigma_fk[near_fwd]) < 0.5 * np.min(r.sigma_fk[far])  # it is the forward singularity
    assert np.median(r.f_sing[near_edge]) > 2 * np.median(r.f_sing[far])
    assert np.max(r.sigma_bk[near_edge]) < np.min(r.sigma_bk[far])  # and that a backward one
    # |sin| of the rods' angle (closed form) and σ_min(FK) go together
    fm = np.abs(cf.forward_singularity_measure(geometry, P, bk["elbow_l"], bk["elbow_r"]))
    assert np.corrcoef(fm[r.feasible], r.sigma_fk[r.feasible])[0, 1] > 0.9


def test_motor_map_feasible_cells_are_where_the_closed_form_assembles(maps, geometry):
    r, _ = maps
    assert r.space == "motor" and r.names == ("motor_l", "motor_r")
    assert np.degrees(r.x[[0, -1]]) == pytest.approx([-150, 150]) and np.degrees(r.y[[0, -1]]) == pytest.approx([-150, 150])
    TL, TR = np.meshgrid(np.degrees(r.x), np.degrees(r.y))
    fk = cf.forward(geometry, TL, TR)
    ok = np.isfinite(fk["tip"][..., 0])
    assert 0.3 < ok.mean() < 0.9
    inner = _uniform(ok)
    assert np.array_equal(r.feasible[inner], ok[inner])
    both = r.feasible & ok
    assert np.max(np.abs(r.end_effector * MM - fk["tip"])[both]) < 1e-6  # the rest FK branch


def test_box_trace_bounds_the_feasible_part_of_the_box(maps, geometry):
    rm, re = maps
    c = re.contour * MM
    assert np.allclose(c[0], c[-1])  # closed
    lo, hi = re.target_lower * MM, re.target_upper * MM
    assert np.all(c >= lo - 1e-6) and np.all(c <= hi + 1e-6)
    # points short of the box's boundary are where the workspace ends (a leg stretched or folded)
    short = ~re.contour_reached
    assert short.any() and re.contour_reached.any()  # the top corners are out of reach
    bk = cf.backward(geometry, c[short, 0], c[short, 1])
    bl, br = cf.backward_singularity_measure(geometry, c[short], bk["elbow_l"], bk["elbow_r"])
    assert np.max(np.minimum(np.abs(bl), np.abs(br))) < 0.05
    # the motor-space contour is its BK image
    assert np.allclose(np.degrees(rm.contour[re.contour_reached, 0]), cf.backward(
        geometry, c[re.contour_reached, 0], c[re.contour_reached, 1])["motor_l"], atol=1e-6)


def test_workers_give_identical_arrays(five_bar):
    specs = [motor_spec(five_bar, 12), ee_spec(five_bar, 12)]
    one = compute_rasters(five_bar, specs, workers=1, trace_points=16)
    two = compute_rasters(five_bar, specs, workers=2, trace_points=16)
    for a, b in zip(one, two):
        for name in ("f_sing", "sigma_fk", "sigma_bk", "motors", "end_effector", "contour"):
            assert np.array_equal(getattr(a, name), getattr(b, name), equal_nan=True), name
        assert a.feasible.any()


def test_sections_of_a_three_variable_mechanism(tmp_path):
    f = tmp_path / "turntable.yaml"
    f.write_text(TURNTABLE)
    mech = linkopt.load_mechanism(f)
    specs = map_specs(mech, ("motor", "ee"), 8, sections=2)
    assert len(specs) == 4
    rs = compute_rasters(mech, specs, trace_points=16)
    ee = [r for r in rs if r.space == "ee"]
    assert [r.names for r in ee] == [("x", "y")] * 2
    assert [np.degrees(r.fixed["turn"]) for r in ee] == pytest.approx([-20, 20])
    mot = [r for r in rs if r.space == "motor"]  # sections along the motor that turns the table
    assert [r.names for r in mot] == [("motor_l", "motor_r")] * 2 and set(mot[0].fixed) == {"yaw"}
    assert all(r.feasible.any() for r in rs)
    one = map_specs(mech, ("ee",), 8, slice={"turn": np.radians(5.0)})
    assert one[0].base[2] == pytest.approx(np.radians(5.0))
    with pytest.raises(linkopt.MechanismError):
        map_specs(mech, ("ee",), 8, slice={"nope": 1.0})
    with pytest.raises(linkopt.MechanismError):
        map_specs(mech, ("ee",), 8, slice={"turn": 0.0, "x": 0.0})  # one variable left


# --------------------------------------------------------------------------- figures
def _png_pixels(data: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(data)).convert("RGB"), dtype=float)


def test_figures_render_in_each_format_and_are_not_blank(maps, five_bar):
    from linkopt import viz as plots

    smp = plots.Samples(ik_a=np.zeros((1, 2)), ik_b=np.array([[0.0, 0.1]]), adv_a=np.array([[0.1, -0.1]]),
                        adv_b=np.array([[0.01, 0.09]]), adv_f_sing=np.array([40.0]))
    fig = plots.maps_figure(five_bar, list(maps), smp)
    png = plots.render(fig, "png")
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    px = _png_pixels(png)
    assert px.std() > 20 and len(np.unique(px.reshape(-1, 3), axis=0)) > 100
    # black (infeasible), magenta (contour) and white (IK samples) are all there
    rgb = px.reshape(-1, 3)
    assert (np.all(rgb < 10, axis=1)).sum() > 1000
    assert (np.all(np.abs(rgb - [255, 0, 255]) < 30, axis=1)).sum() > 100
    svg = plots.render(fig, "svg")
    assert b"<svg" in svg and svg.count(b"<path") > 20 and b"<image" in svg
    pdf = plots.render(fig, "pdf")
    assert pdf.startswith(b"%PDF") and len(pdf) > 5000
    with pytest.raises(ValueError):
        plots.render(fig, "gif")


def test_mechanism_drawings_2d_for_planar_3d_otherwise(five_bar):
    from linkopt import viz as plots
    from linkopt.kinematics import solve_forward_path

    assert plots.is_planar(five_bar)
    st = solve_forward_path(five_bar, np.radians([20.0, -10.0])).x
    fig = plots.mechanism_figure(five_bar, [st], ["a pose"])
    assert all(not hasattr(ax, "get_zlim") for ax in fig.axes)
    px = _png_pixels(plots.render(fig, "png"))
    assert px.std() > 10
    neck = linkopt.load_mechanism(NECK)
    assert not plots.is_planar(neck)
    fig = plots.mechanism_figure(neck)
    assert hasattr(fig.axes[0], "get_zlim")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert {"universal", "revolute", "spherical", "motor"} <= set(labels)
    assert _png_pixels(plots.render(fig, "png")).std() > 10


def test_motion_gif(five_bar):
    from linkopt import viz as plots
    from linkopt.kinematics import solve_forward_path

    states = [solve_forward_path(five_bar, np.radians([t, -t])).x for t in (0.0, 10.0, 20.0)]
    data = plots.motion_gif(five_bar, states, fps=5)
    assert data[:6] == b"GIF89a"
    from PIL import Image

    assert Image.open(io.BytesIO(data)).n_frames == 3


def test_before_after_shares_axes_and_colour_scale(five_bar):
    from linkopt import viz as plots

    after = five_bar.with_parameters([40.0, 50.0, 125.0])
    fig, rasters = plots.design_figure(after, ("ee",), 8, before=five_bar, draw=True)
    assert len(rasters) == 2
    maps_ = [ax for ax in fig.axes if ax.get_images()]
    assert len(maps_) == 2
    assert maps_[0].get_xlim() == maps_[1].get_xlim() and maps_[0].get_ylim() == maps_[1].get_ylim()
    n0, n1 = (ax.get_images()[0].norm for ax in maps_)
    assert (n0.vmin, n0.vmax) == (n1.vmin, n1.vmax)
    drawings = [ax for ax in fig.axes if ax.get_title().endswith("°") or "rest pose" in ax.get_title()]
    assert len(drawings) == 2 and drawings[0].get_xlim() == drawings[1].get_xlim()


# --------------------------------------------------------------------------- the command line
def run(*args):
    return runner.invoke(app, [str(a) for a in args])


def test_cli_writes_each_format_and_refuses_to_overwrite(tmp_path):
    png = tmp_path / "maps.png"
    r = run("plot", FIVE_BAR, "--space", "ee", "--resolution", "8", "--workers", "1", "-o", png)
    assert r.exit_code == 0, r.output
    assert "wrote" in r.output and _png_pixels(png.read_bytes()).std() > 10
    before = png.read_bytes()
    r = run("plot", FIVE_BAR, "--space", "ee", "--resolution", "8", "-o", png)
    assert r.exit_code == 2 and "--force" in r.output
    assert png.read_bytes() == before
    for fmt in ("svg", "pdf"):
        out = tmp_path / f"drawing.{fmt}"
        r = run("plot", NECK, "--space", "none", "--draw", "--motors", "motor_l=10", "-o", out)
        assert r.exit_code == 0, r.output
        data = out.read_bytes()
        assert (b"<path" in data) if fmt == "svg" else data.startswith(b"%PDF")
    r = run("plot", NECK, "--space", "none", "--draw", "-o", tmp_path / "drawing.svg", "--force")
    assert r.exit_code == 0, r.output
    assert not list(tmp_path.glob(".*.tmp"))  # written atomically, nothing left behind


def test_cli_marks_the_samples_of_both_designs(tmp_path):
    """--samples evaluates each design under its own resolved configuration (the CLI passes it)."""
    png = tmp_path / "samples.png"
    r = run("plot", FIVE_BAR, "--space", "ee", "--resolution", "8", "--workers", "1", "--samples",
            "--before", FIVE_BAR, "-o", png)
    assert r.exit_code == 0, r.output
    assert _png_pixels(png.read_bytes()).std() > 10


@pytest.mark.parametrize("args, words", [
    (["--slice", "yaw=3"], "unknown variable 'yaw'"),
    (["--slice", "x=3"], "fewer than 2"),
    (["--slice", "x"], "NAME=VALUE"),
    (["--sections", "3"], "at least 3"),
    (["--space", "joint"], "--space"),
    (["--space", "none"], "--draw"),
    (["--motors", "motor_q=1", "--draw"], "motor_q"),
])
def test_cli_bad_input_exits_2(tmp_path, args, words):
    r = run("plot", FIVE_BAR, "--resolution", "6", "-o", tmp_path / "x.png", *args)
    assert r.exit_code == 2, r.output
    assert words in r.output
    assert not (tmp_path / "x.png").exists()


def test_cli_bad_output_name_and_missing_file_exit_2(tmp_path):
    assert run("plot", FIVE_BAR, "-o", tmp_path / "x.jpg").exit_code == 2
    assert run("plot", tmp_path / "missing.yaml", "-o", tmp_path / "x.png").exit_code == 2


def test_a_single_section_shows_only_its_layer_of_targets():
    """With one section (--slice yaw=0) a map shows the samples whose target lies on the grid
    layer nearest the slice, not every sample projected onto it."""
    from linkopt.viz.samples import Samples, _target_layer_mask

    g = np.array([[p, r, y] for p in (-1, 0, 1) for r in (-1, 0, 1) for y in (-0.5, 0.0, 0.5)], float)
    smp = Samples(g, g, g, g, np.zeros(len(g)), targets=g, ee_names=("pitch", "roll", "yaw"))
    on = _target_layer_mask(smp, {"yaw": 0.1})
    assert on.sum() == 9 and np.all(g[on, 2] == 0.0)
    assert _target_layer_mask(smp, {"yaw": 0.4, "roll": -2.0}).sum() == 3
    assert _target_layer_mask(smp, {"motor_yaw": 0.0}).all()  # not an end-effector variable: all shown
