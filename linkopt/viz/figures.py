r"""Whole figures of one or two designs: drawings and f_sing maps in rows, and their output.

Pure drawing: the rasters (`linkopt.maps.raster`), samples and states are given.
`overview_figure`: one design's drawings (rest, then other poses) in the
first row, its maps in the second. `before_after_figure`: the original design
in the top row and the optimized one in the bottom row, each a drawing and its
maps, with the same axes limits and colour scale (f_sing, eq. 3, log scale) in
each column. `render`: a figure as PNG, SVG or PDF bytes, without dates or
software versions (the same figure gives the same bytes).
"""

from __future__ import annotations

import io
from dataclasses import dataclass

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure

from ..kinematics import State, rest_state
from ..model import Mechanism
from .draw import add_mech_axes, draw_mechanism, is_planar, limits_of, state_title
from .maps import colourbar, draw_map, figure_legend, panel_title, section_sets
from .samples import Samples
from .style import f_sing_norm

__all__ = ["FORMATS", "DesignRow", "overview_figure", "before_after_figure", "render"]

FORMATS = ("png", "svg", "pdf")


@dataclass
class DesignRow:
    """One design of a figure: its maps, the samples to mark, poses to draw besides rest
    (``states`` with ``labels``), poses to mark on the maps (``marks``: (label, motors SI,
    end effector SI)), the design's ``label`` (e.g. "original"), its pass/fail threshold
    ``alpha_minus`` (a contour and a colour-bar line) and, without samples, the target grid
    ``targets`` (`linkopt.viz.samples.targets_only`)."""

    mech: Mechanism
    rasters: list
    samples: Samples | None = None
    states: list | None = None
    labels: list | None = None
    marks: list | None = None
    label: str | None = None
    alpha_minus: float | None = None
    targets: Samples | None = None


@dataclass
class _MechCell:
    """A panel drawing ``mech`` at ``state`` (``ghost`` behind it), titled by ``label``."""

    mech: Mechanism
    state: State
    ghost: State | None
    label: str | None


@dataclass
class _MapCell:
    """A panel of raster ``raster`` with its design's samples and marks; ``label``: the design's."""

    raster: object
    samples: Samples | None
    marks: list | None
    label: str | None
    alpha_minus: float | None = None
    targets: Samples | None = None


def overview_figure(mech: Mechanism, rasters, samples: Samples | None = None, states=None, labels=None,
                    marks=None, title: str | None = None, norm: LogNorm | None = None,
                    alpha_minus: float | None = None, targets: Samples | None = None) -> Figure:
    """Drawings (rest, then ``states``) in the first row, maps in the second."""
    return _design_rows(None, [DesignRow(mech, rasters, samples, states, labels, marks, alpha_minus=alpha_minus,
                                         targets=targets)], title, norm)


def before_after_figure(before: Mechanism, after: Mechanism, rasters_before, rasters_after,
                        samples_before: Samples | None = None, samples_after: Samples | None = None,
                        draw: bool = True, title: str | None = None, labels=("original", "optimized"),
                        alpha_minus=(None, None), targets=(None, None)) -> Figure:
    """Original (top row) and optimized (bottom row) design: drawing and maps, the same
    axes limits and colour scale in each column; ``alpha_minus``, ``targets``: per design."""
    rows = [DesignRow(before, rasters_before, samples_before, label=labels[0], alpha_minus=alpha_minus[0],
                      targets=targets[0]),
            DesignRow(after, rasters_after, samples_after, label=labels[1], alpha_minus=alpha_minus[1],
                      targets=targets[1])]
    return _design_rows(draw, rows, title or f"{after.name}: {labels[0]} and {labels[1]} design", None,
                        one_row_each=True)


def _one_row_each(rows: list[DesignRow], draw) -> list[list]:
    """Per design one row: [its rest pose (with ``draw``)] + its maps."""
    layout = []
    for row in rows:
        cells = [_MechCell(row.mech, rest_state(row.mech), None, f"{row.label}: rest pose")] if draw else []
        cells += [_MapCell(r, row.samples, row.marks, row.label, row.alpha_minus, row.targets) for r in row.rasters]
        layout.append(cells)
    return layout


def _drawings_then_maps(row: DesignRow) -> list[list]:
    """One design: its drawings (rest, then its states) in a row, its maps in the next."""
    states = list(row.states or [])
    labels = list(row.labels or [None] * len(states))
    drawings = [_MechCell(row.mech, rest_state(row.mech), None, "rest pose")]
    drawings += [_MechCell(row.mech, s, rest_state(row.mech), lab) for s, lab in zip(states, labels)]
    maps = [_MapCell(r, row.samples, row.marks, None, row.alpha_minus, row.targets) for r in row.rasters]
    return [c for c in (drawings, maps) if c]


def _design_rows(draw, rows: list[DesignRow], title, norm, one_row_each: bool = False) -> Figure:
    """Rows of panels: per design, [drawings…] + [maps…]. With ``one_row_each`` every design
    is one row; otherwise a single design's drawings and maps form two rows."""
    all_r = [r for row in rows for r in row.rasters]
    alphas = [row.alpha_minus for row in rows if row.alpha_minus is not None]
    norm = norm or (f_sing_norm(all_r, include=alphas) if all_r else None)
    tol = section_sets(all_r) if all_r else {}
    # shared drawing limits
    pairs = []
    for row in rows:
        pairs += [(row.mech, rest_state(row.mech))] + [(row.mech, s) for s in (row.states or [])]
    lim = limits_of(pairs)
    layout = _one_row_each(rows, draw) if one_row_each else _drawings_then_maps(rows[0])
    nc = max(len(c) for c in layout)
    nr = len(layout)
    fig = Figure(figsize=(4.9 * nc + 1.2, 4.9 * nr + 0.8), layout="constrained")
    FigureCanvasAgg(fig)
    map_axes, im, handles = [], None, []
    first_mech = True
    for ri, cells in enumerate(layout):
        for ci, cell in enumerate(cells):
            k = ri * nc + ci + 1
            if isinstance(cell, _MechCell):
                planar = is_planar(cell.mech)
                ax = add_mech_axes(fig, nr, nc, k, planar)
                draw_mechanism(ax, cell.mech, cell.state, planar=planar, ghost=cell.ghost, limits=lim,
                               legend=first_mech, title=state_title(cell.mech, cell.state, cell.label))
                first_mech = False
            else:
                ax = fig.add_subplot(nr, nc, k)
                im, hs = draw_map(ax, cell.raster, norm, cell.samples, cell.marks, tol,
                                  alpha_minus=cell.alpha_minus, targets=cell.targets)
                handles += hs
                if cell.label:
                    ax.set_title(f"{cell.label}: {panel_title(cell.raster)}", fontsize=10)
                map_axes.append(ax)
    if im is not None:
        colourbar(fig, im, map_axes, alphas)
    figure_legend(fig, handles)
    if title is None:
        title = f"{rows[0].mech.name}"
    fig.suptitle(title, fontsize=12)
    return fig


def render(fig: Figure, fmt: str, dpi: int = 110) -> bytes:
    """The figure as bytes in ``fmt`` (png, svg or pdf)."""
    fmt = fmt.lower().lstrip(".")
    if fmt not in FORMATS:
        raise ValueError(f"unknown figure format {fmt!r}; expected one of {', '.join(FORMATS)}")
    buf = io.BytesIO()
    meta = {"Software": None} if fmt == "png" else ({"Date": None} if fmt == "svg" else {"CreationDate": None})
    fig.savefig(buf, format=fmt, dpi=dpi, metadata=meta)
    return buf.getvalue()
