"""Pictures (matplotlib lives here only): maps of f_sing, mechanism drawings, figures, animations.

The map data come from `linkopt.maps` (no matplotlib there). Drawing only: `style`, `samples`,
`maps` (map panels), `draw` (mechanism drawings), `figures` (whole figures, render), `animation`
(GIFs), `export` (the map arrays as .npz or CSV), `line` (1-motor mechanisms: f_sing along the
motor), `grid` (4 to 6 variables: a section per pair of variables, as a corner plot).
`compose` computes rasters and evaluates designs to draw them (design_figure,
write_before_after, boundary_motion_gif).
"""

from .animation import motion_gif
from .compose import BEFORE_AFTER, boundary_motion_gif, design_figure, write_before_after
from .draw import draw_mechanism, is_planar, mechanism_figure, pose_label
from .export import DATA_FORMATS, map_data, maps_csv, maps_npz
from .figures import FORMATS, before_after_figure, overview_figure, render
from .grid import grid_figure, section_text
from .line import Curve, line_curve, line_figure
from .maps import beyond_limits, draw_map, maps_figure
from .samples import Samples, samples_from_evaluation, targets_only
from .style import f_sing_cmap, f_sing_norm

__all__ = [
    "design_figure",
    "write_before_after",
    "BEFORE_AFTER",
    "boundary_motion_gif",
    "render",
    "FORMATS",
    "DATA_FORMATS",
    "map_data",
    "maps_csv",
    "maps_npz",
    "motion_gif",
    "draw_mechanism",
    "mechanism_figure",
    "is_planar",
    "pose_label",
    "overview_figure",
    "before_after_figure",
    "grid_figure",
    "section_text",
    "Curve",
    "line_curve",
    "line_figure",
    "beyond_limits",
    "draw_map",
    "maps_figure",
    "Samples",
    "samples_from_evaluation",
    "targets_only",
    "f_sing_cmap",
    "f_sing_norm",
]
