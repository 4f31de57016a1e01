"""linkopt: singularity-aware design optimization of multi-motor linkages.

Implements Maloisel, Knoop, Thomaszewski, Bächer and Coros, *Singularity-Aware
Design Optimization for Multi-Degree-of-Freedom Spatial Linkages*, IEEE RA-L 2021.

Layers, low to high: spatial → model/state → constraints → solvers →
kinematics → singularity → (sampling → design → optimizer) → io / plots → cli.
"""

from .errors import MechanismError
from .io import dump_mechanism, load_mechanism, parse_mechanism
from .kinematics import (
    PathResult,
    ds_da,
    ds_db,
    solve_backward,
    solve_backward_path,
    solve_forward,
    solve_forward_path,
)
from .model import Mechanism
from .singularity import f_sing, sigma_min_bk, sigma_min_fk, singularity_measure
from .state import State, rest_state

__version__ = "0.1.0"

__all__ = [
    "Mechanism",
    "MechanismError",
    "State",
    "PathResult",
    "load_mechanism",
    "parse_mechanism",
    "dump_mechanism",
    "rest_state",
    "solve_forward",
    "solve_backward",
    "solve_forward_path",
    "solve_backward_path",
    "ds_da",
    "ds_db",
    "f_sing",
    "sigma_min_fk",
    "sigma_min_bk",
    "singularity_measure",
]
