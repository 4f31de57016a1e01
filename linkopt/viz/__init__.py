"""Maps and drawings (matplotlib): rasters of f_sing, figures, animations.

Map data: `data` (Raster, RasterSpec, BoxTrace), `raster` (specs, compute_rasters),
`rows` (continuation row by row, worker processes), `trace` (the target box's
boundary), `sections` (sections, a figure's map specs). Drawing only: `style`,
`samples`, `maps` (map panels), `draw` (mechanism drawings), `figures` (whole
figures, render), `animation` (GIFs), `export` (the map arrays as .npz or CSV),
`line` (1-motor mechanisms: f_sing along the motor), `grid` (4 to 6 variables: a
section per pair of variables, as a corner plot).
`compose` computes rasters and evaluates
designs to draw them (design_figure, write_before_after, boundary_motion_gif).
"""

from .animation import motion_gif
from .compose import BEFORE_AFTER, boundary_motion_gif, design_figure, write_before_after
from .data import BoxTrace, Raster, RasterSpec
from .draw import draw_mechanism, is_planar, mechanism_figure, pose_label
from .export import DATA_FORMATS, map_data, maps_csv, maps_npz
from .figures import FORMATS, before_after_figure, overview_figure, render
from .line import Curve, line_curve, line_figure
from .maps import beyond_limits, draw_map, maps_figure
from .raster import compute_rasters, ee_map, ee_spec, motor_map, motor_span, motor_spec
from .samples import Samples, samples_from_evaluation, targets_only
from .grid import grid_figure, section_text
from .sections import (
    GRID_RESOLUTION,
    GRID_VARIABLES,
    ee_sections,
    grid_pairs,
    is_grid,
    map_count,
    map_specs,
    motor_sections,
    section_point,
)
from .style import f_sing_cmap, f_sing_norm
from .trace import boundary_states, trace_box

__all__ = [
    "Raster",
    "RasterSpec",
    "BoxTrace",
    "ee_map",
    "motor_map",
    "ee_sections",
    "motor_sections",
    "ee_spec",
    "motor_spec",
    "compute_rasters",
    "trace_box",
    "motor_span",
    "map_specs",
    "boundary_states",
    "Samples",
    "samples_from_evaluation",
    "f_sing_cmap",
    "f_sing_norm",
    "beyond_limits",
    "draw_map",
    "maps_figure",
    "draw_mechanism",
    "mechanism_figure",
    "overview_figure",
    "before_after_figure",
    "render",
    "FORMATS",
    "motion_gif",
    "design_figure",
    "write_before_after",
    "BEFORE_AFTER",
    "is_planar",
    "boundary_motion_gif",
    "pose_label",
    "targets_only",
    "DATA_FORMATS",
    "map_data",
    "maps_csv",
    "maps_npz",
    "Curve",
    "line_curve",
    "line_figure",
    "GRID_RESOLUTION",
    "GRID_VARIABLES",
    "grid_pairs",
    "is_grid",
    "map_count",
    "section_point",
    "grid_figure",
    "section_text",
]
