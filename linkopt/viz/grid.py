r"""Grids of sections (4 to 6 variables per space): one f_sing map per pair of variables.

Pure drawing: the rasters come from `linkopt.maps.sections.map_specs` (a section per
pair, in the order of `linkopt.maps.sections.grid_pairs`, every other variable at the
section point). Each space of a design is a *block*: the lower triangle of a d × d
matrix, as in a corner plot — the panel in row ``iy`` and column ``ix`` plots variable
``ix`` (x axis) against ``iy`` (y axis), so that a column shares its x variable and a
row its y variable (axis labels with units on the outer panels only). The empty upper
triangle lists the section point. A panel is drawn as the maps of `linkopt.viz.maps`
(`draw_map`: black infeasible cells, hatched motors beyond their range, the target box's
section and its feasible part in magenta, the α− contour in cyan, the targets of the
check). One colour bar and one legend serve the whole figure. Samples are marked in
end-effector space only: each panel shows the samples whose targets lie on the target
grid's layer nearest the section point (a section of motor space through the rest
pose's motors holds no such layer).
"""

from __future__ import annotations

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from ..kinematics import rest_state
from .draw import add_mech_axes, draw_mechanism, is_planar, limits_of, state_title
from .figures import DesignRow
from .maps import colourbar, draw_map, figure_legend, section_sets
from .style import f_sing_norm, with_unit

__all__ = ["grid_figure", "grid_side", "section_text", "PANEL_INCHES"]

#: the side of a grid's panel (inches)
PANEL_INCHES = 2.35


def grid_side(n_maps: int) -> int:
    """d − 1, the rows (and columns) of a grid of ``n_maps`` = d(d−1)/2 sections."""
    d = 2
    while d * (d - 1) // 2 < n_maps:
        d += 1
    return d - 1


def section_text(rasters) -> str:
    """The section point of a grid's rasters, one variable a line, in the file's units."""
    values, units = {}, {}
    for r in rasters:
        for k, v in r.fixed.items():
            values.setdefault(k, v * r.fixed_scales.get(k, 1.0))
            units.setdefault(k, r.fixed_units.get(k, "SI"))
    names = [k for k in rasters[0].all_names if k in values] if rasters else []
    return "sections through\n" + "\n".join(f"{k} = {with_unit(values[k], units[k])}" for k in names)


def _block(sub, rasters, row: DesignRow, norm: LogNorm, tol: dict, handles: list) -> tuple:
    """One space of one design on subfigure ``sub``: ``(image, axes)``."""
    n = grid_side(len(rasters))
    names = rasters[0].all_names
    axes, im, first = [], None, {}
    shown = row.samples if rasters[0].space == "ee" else None
    gs = sub.add_gridspec(n, n)
    for r in rasters:
        ix, iy = r.index
        ax = sub.add_subplot(gs[iy - 1, ix], sharex=first.get(("x", ix)), sharey=first.get(("y", iy)))
        first.setdefault(("x", ix), ax)
        first.setdefault(("y", iy), ax)
        im, hs = draw_map(ax, r, norm, shown, row.marks, tol, alpha_minus=row.alpha_minus,
                          targets=None if shown is not None else row.targets)
        handles += hs
        ax.set_title("")
        ax.set_aspect("auto")
        ax.set_box_aspect(1)
        ax.tick_params(labelsize=7, length=2.5, pad=1.5)
        if iy == len(names) - 1:
            ax.set_xlabel(f"{r.names[0]} ({r.units[0]})", fontsize=9, labelpad=1)
        else:
            ax.set_xlabel("")
            ax.tick_params(labelbottom=False)
        if ix == 0:
            ax.set_ylabel(f"{r.names[1]} ({r.units[1]})", fontsize=9, labelpad=1)
        else:
            ax.set_ylabel("")
            ax.tick_params(labelleft=False)
        axes.append(ax)
    space = "end-effector space" if rasters[0].space == "ee" else "motor space"
    sub.suptitle(f"{row.label}: {space}" if row.label else space, fontsize=11.5)
    sub.text(0.97, 0.93, section_text(rasters), ha="right", va="top", fontsize=9.5, family="monospace",
             linespacing=1.35)
    return im, axes


def _drawings(sub, rows: list[DesignRow]) -> None:
    """The mechanism at rest (each design) and at each row's poses, side by side."""
    cells = []
    for row in rows:
        label = f"{row.label}: rest pose" if row.label else "rest pose"
        cells.append((row.mech, rest_state(row.mech), None, label))
        cells += [(row.mech, s, rest_state(row.mech), lab)
                  for s, lab in zip(row.states or [], row.labels or [None] * len(row.states or []))]
    lim = limits_of([(m, s) for m, s, _, _ in cells])
    for k, (mech, state, ghost, label) in enumerate(cells):
        planar = is_planar(mech)
        ax = add_mech_axes(sub, 1, len(cells), k + 1, planar)
        draw_mechanism(ax, mech, state, planar=planar, ghost=ghost, limits=lim, legend=k == 0,
                       title=state_title(mech, state, label))


def grid_figure(rows: list[DesignRow], title: str | None = None, norm: LogNorm | None = None,
                draw: bool = False) -> Figure:
    """Grids of sections: per design (``rows``: original first, as a before/after figure) a
    row of blocks, one per space (motor space first); with ``draw``, the drawings on top.
    The same colour scale for every panel."""
    all_r = [r for row in rows for r in row.rasters]
    alphas = [row.alpha_minus for row in rows if row.alpha_minus is not None]
    norm = norm or f_sing_norm(all_r, include=alphas)
    tol = section_sets(all_r)
    blocks = [[[r for r in row.rasters if r.space == s] for s in ("motor", "ee")] for row in rows]
    blocks = [[b for b in bs if b] for bs in blocks]
    nc = max(len(bs) for bs in blocks)
    side = max(grid_side(len(b)) for bs in blocks for b in bs)
    w, h = PANEL_INCHES * side + 0.9, PANEL_INCHES * side + 0.7
    heights = ([0.8 * h] if draw else []) + [h] * len(rows)
    fig = Figure(figsize=(w * nc + 1.6, sum(heights) + 1.2), layout="constrained")
    FigureCanvasAgg(fig)
    main, bar = fig.subfigures(1, 2, width_ratios=[w * nc, 1.6])
    subs = main.subfigures(len(heights), 1, height_ratios=heights, squeeze=False)[:, 0]
    if draw:
        _drawings(subs[0], rows)
    handles, axes, im = [], [], None
    for row, bs, sub in zip(rows, blocks, subs[int(draw):]):
        for b, part in zip(bs, sub.subfigures(1, nc, squeeze=False)[0]):
            im, ax = _block(part, b, row, norm, tol, handles)
            axes += ax
    cax = bar.add_subplot(bar.add_gridspec(3, 3, height_ratios=[1, 5, 1], width_ratios=[1.3, 1, 2.4])[1, 1])
    colourbar(bar, im, axes, alphas, cax=cax)
    figure_legend(fig, handles)
    fig.suptitle(title or f"{rows[0].mech.name}: proximity to singularities, a section per pair of variables",
                 fontsize=13)
    return fig
