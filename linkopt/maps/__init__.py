"""Map data (no drawing, no matplotlib): rasters of f_sing over end-effector or motor space, solved by
continuation row by row, the target box's contour, a figure's sections (paper Fig. 2(f)(g), 4, 6, 8).

`data` (RasterSpec, Raster, BoxTrace, the variables of a space), `raster` (specs, compute_rasters),
`rows` (continuation row by row, worker processes), `contour` (the target box's boundary traced by BK),
`sections` (sections of 3 or more variables, a figure's map specs). `linkopt.viz` draws them.
"""

from .contour import boundary_states, trace_box
from .data import BoxTrace, Raster, RasterSpec, space_kind, space_names, space_scales, space_units
from .raster import compute_rasters, ee_map, ee_spec, motor_map, motor_span, motor_spec
from .rows import solve_cell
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

__all__ = [
    "Raster",
    "RasterSpec",
    "BoxTrace",
    "space_kind",
    "space_names",
    "space_scales",
    "space_units",
    "ee_map",
    "motor_map",
    "ee_spec",
    "motor_spec",
    "motor_span",
    "compute_rasters",
    "solve_cell",
    "trace_box",
    "boundary_states",
    "ee_sections",
    "motor_sections",
    "map_specs",
    "section_point",
    "grid_pairs",
    "is_grid",
    "map_count",
    "GRID_RESOLUTION",
    "GRID_VARIABLES",
]
