"""Map data (no drawing, no matplotlib): rasters of f_sing over end-effector or motor space, solved by
continuation row by row, the target box's contour, a figure's sections (paper Fig. 2(f)(g), 4, 6, 8).

`data` (RasterSpec, Raster, BoxTrace, the variables of a space), `raster` (specs, compute_rasters),
`rows` (continuation row by row, worker processes), `contour` (the target box's boundary traced by BK),
`sections` (sections of 3 or more variables, a figure's map specs). `linkopt.viz` draws them.
"""

from ..lazy import lazy_seam

#: the seam, loaded on first use (PEP 562): name -> its module
_SEAM = {
    "Raster": "data",
    "RasterSpec": "data",
    "BoxTrace": "data",
    "space_kind": "data",
    "space_names": "data",
    "space_scales": "data",
    "space_units": "data",
    "ee_map": "raster",
    "motor_map": "raster",
    "ee_spec": "raster",
    "motor_spec": "raster",
    "motor_span": "raster",
    "compute_rasters": "raster",
    "solve_cell": "rows",
    "trace_box": "contour",
    "boundary_states": "contour",
    "ee_sections": "sections",
    "motor_sections": "sections",
    "map_specs": "sections",
    "section_point": "sections",
    "grid_pairs": "sections",
    "is_grid": "sections",
    "map_count": "sections",
    "GRID_RESOLUTION": "sections",
    "GRID_VARIABLES": "sections",
}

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


__getattr__, __dir__ = lazy_seam(__name__, _SEAM)
