r"""The data of a map: `RasterSpec` (what to raster), `Raster` (the result), `BoxTrace`
(the target box's boundary), and the variables of a map's space.

A map's *space* is ``"ee"`` (end-effector variables b, solved by backward
kinematics, "bk") or ``"motor"`` (motors a, forward kinematics, "fk"). Values
are SI (m, rad) in model order; the file's units are ``SI × scale``.
Homogenized units (for distances between cells): 1 per rad, 1/L per m, with L
the reference length (`linkopt.kinematics.homogenization`).

Arrays: a raster over ``nx`` × ``ny`` cells stores ``(ny, nx)`` arrays (row =
y); motors ``(ny, nx, n_m)``, end effector ``(ny, nx, n_b)``; a box trace of K
points ``(K, n_b)`` and ``(K, n_m)``. The algorithm is described in
`linkopt.maps.raster`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import MechanismError, ParameterError
from ..kinematics import homogenization, layout
from ..model import Mechanism

__all__ = [
    "BoxTrace",
    "RasterSpec",
    "Raster",
    "grid_size",
    "space_names",
    "space_units",
    "space_scales",
    "space_kind",
    "homogenized",
    "plotted",
    "mid",
    "ee_middle",
]


@dataclass
class BoxTrace:
    """The boundary of the (feasible part of the) target box, by BK along rays.

    ``end_effector`` (K, n_b) and ``motors`` (K, n_m) SI, one row per boundary
    point, closed (the last row repeats the first); ``reached`` (K,) whether the
    box's own boundary point was reached (False: the point is where the ray left
    the workspace or at a joint limit). ``box`` (K, n_b): the box boundary points aimed at.
    ``at_limit`` (K,): the ray stopped at a passive joint's limit (None: not recorded).
    """

    end_effector: np.ndarray
    motors: np.ndarray
    reached: np.ndarray
    box: np.ndarray
    at_limit: np.ndarray | None = None


@dataclass
class RasterSpec:
    """What to raster: ``space`` ``"ee"`` or ``"motor"``, plotted variable indices
    ``(ix, iy)``, the full-vector values of the others (``base``, SI, model order),
    and the axes (SI)."""

    space: str
    ix: int
    iy: int
    base: np.ndarray
    x: np.ndarray
    y: np.ndarray
    ee_fixed: np.ndarray | None = None  # the end-effector section the box trace is taken at (SI)

    def point(self, r: int, c: int) -> np.ndarray:
        p = np.array(self.base, dtype=float)
        p[self.ix] = self.x[c]
        p[self.iy] = self.y[r]
        return p


@dataclass
class Raster:
    """A 2-D map of f_sing (see `linkopt.maps.raster`). Arrays are ``(ny, nx)``: row = y."""

    space: str  # "ee" | "motor"
    names: tuple[str, str]  # plotted variables
    units: tuple[str, str]  # their file units
    x: np.ndarray  # (nx,) SI
    y: np.ndarray  # (ny,) SI
    x_scale: float  # file units per SI unit
    y_scale: float
    index: tuple[int, int]  # the plotted variables' indices (motors or end-effector variables)
    fixed: dict  # name -> SI value of every other variable of this space (the section)
    f_sing: np.ndarray
    sigma_fk: np.ndarray
    sigma_bk: np.ndarray
    motors: np.ndarray  # (ny, nx, n_m)
    end_effector: np.ndarray  # (ny, nx, n_b)
    motors_in_range: np.ndarray  # (ny, nx) bool (True where no motor exceeds its range; False if infeasible)
    target_lower: np.ndarray  # (2,) the plotted pair's target range (EE maps), SI; NaN for motor maps
    target_upper: np.ndarray
    contour: np.ndarray | None  # (K, 2) the box trace in this raster's coordinates (SI), closed
    contour_reached: np.ndarray | None  # (K,) the box point itself was reached
    seed: tuple[int, int]  # (row, column) of the seed cell
    split_row: int
    seconds: float = 0.0
    attempts: int = 0  # cell solves attempted
    mechanism: str = ""
    all_names: tuple = ()  # every variable of this space (motors or end-effector variables), model order
    fixed_scales: dict = field(default_factory=dict)  # name -> file units per SI unit, for ``fixed``
    fixed_units: dict = field(default_factory=dict)  # name -> file unit
    #: (ny, nx) bool: True where no passive joint is beyond its limit (None: all within)
    joints_in_limits: np.ndarray | None = None
    #: (ny, nx) the solid parts' clearance (SI; NaN where infeasible; None: the file has no parts to check), and
    #: the file's clearance.min (SI)
    clearance: np.ndarray | None = None
    clearance_min: float = 0.0

    @property
    def feasible(self) -> np.ndarray:
        return ~np.isnan(self.f_sing)

    @property
    def colliding(self) -> np.ndarray:
        """(ny, nx) bool: feasible cells whose solid parts come closer than clearance.min."""
        if self.clearance is None:
            return np.zeros(self.f_sing.shape, dtype=bool)
        return self.feasible & (np.nan_to_num(self.clearance, nan=np.inf) < self.clearance_min)

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """Cell-edge extent in file units ``(x0, x1, y0, y1)`` (for ``imshow``)."""
        def edges(a, s):
            h = (a[-1] - a[0]) / (2 * (len(a) - 1)) if len(a) > 1 else 0.5
            return (a[0] - h) * s, (a[-1] + h) * s
        return (*edges(self.x, self.x_scale), *edges(self.y, self.y_scale))


# --------------------------------------------------------------------------- the variables of a space
def grid_size(resolution) -> tuple[int, int]:
    """``(nx, ny)`` from a resolution (one number, or one per axis); at least 2 each."""
    if np.ndim(resolution) == 0:
        nx = ny = int(resolution)
    else:
        nx, ny = (int(v) for v in resolution)
    if nx < 2 or ny < 2:
        raise ParameterError("resolution", f"a raster needs a resolution of at least 2 per axis, got {resolution!r}")
    return nx, ny


def space_names(mech: Mechanism, space: str) -> list[str]:
    return [v.name for v in mech.end_effector] if space == "ee" else [m.name for m in mech.motors]


def space_units(mech: Mechanism, space: str) -> list[str]:
    u = mech.units
    if space == "ee":
        return [u.length if v.is_length else u.angle for v in mech.end_effector]
    return [u.angle if m.kind == "angle" else u.length for m in mech.motors]


def space_scales(mech: Mechanism, space: str) -> np.ndarray:
    """File units per SI unit of each variable of ``space``."""
    return mech.ee_scales() if space == "ee" else mech.motor_scales()


def space_kind(space: str) -> str:
    """The kinematics that solves a cell of ``space``: "bk" for "ee", "fk" for "motor"."""
    return "bk" if space == "ee" else "fk"


def homogenized(mech: Mechanism, space: str) -> np.ndarray:
    """Homogenized units per SI unit: 1 for angles, 1/L for lengths."""
    return homogenization(layout(mech, space_kind(space)))


def plotted(mech: Mechanism, space: str, slice: dict | None):
    """(ix, iy, fixed values dict name->SI) for a section; unknown names -> MechanismError."""
    names = space_names(mech, space)
    what = "end-effector variable" if space == "ee" else "motor"
    if len(names) < 2:
        raise MechanismError(f"a map needs at least 2 {what}s; {mech.name} has {len(names)}", file=mech.source)
    slice = dict(slice or {})
    for k in slice:
        if k not in names:
            raise ParameterError("slice", f"unknown {what} {k!r} in the slice; expected one of: {', '.join(names)}")
    free = [n for n in names if n not in slice]
    if len(free) < 2:
        raise ParameterError("slice", f"the slice fixes {', '.join(slice)}, leaving fewer than 2 {what}s to plot "
                             f"({mech.name} has {', '.join(names)})")
    ix, iy = names.index(free[0]), names.index(free[1])
    return ix, iy, slice


def mid(rng) -> float:
    return 0.5 * (rng[0] + rng[1])


def ee_middle(mech: Mechanism, ee_fixed=None) -> np.ndarray:
    """The end-effector section ``ee_fixed`` (SI), by default the middle of every target range."""
    return np.array([mid(v.range) for v in mech.end_effector]) if ee_fixed is None else np.asarray(ee_fixed, float)
