r"""Sections of a map (three or more variables) and the specs of a figure's maps.

With four to six variables in a space (and no ``sections``), a figure's maps of that
space are a *grid of sections*: one 2-D section per pair of variables (d(d−1)/2 of
them, `grid_pairs`), every other variable fixed at the *section point*
(`section_point`): the ``slice`` value where given, else the variable's value at
the rest pose clipped into its target range (end effector) or its motor range
(motors). The rest pose is the one configuration every design is sure to reach
(the continuation of each map starts from it), so each section goes through a
feasible pose; clipped, it also goes through the target box.

With three or more variables in a space, a map is a *section*: two variables
plotted, the others fixed (SI). ``n`` sections of one variable put it at
``n`` values evenly over its range (end-effector variables: the target range;
motors: `linkopt.maps.raster.motor_span`). In motor space the sectioned motor
is, by default, the one that moved alone from rest (by 0.01 rad or 0.01 L)
moves mostly the end-effector variable sectioned in end-effector space
(homogenized, |Δb_k| / ‖Δb‖), so that the two spaces' sections match.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..kinematics import end_effector_values, motor_values, rest_state, solve_forward_path
from ..model import Mechanism
from .data import Raster, RasterSpec, homogenized, mid, plotted, space_names
from .raster import compute_rasters, ee_bounds, ee_spec, motor_span, motor_spec
from .rows import MIN_STEP

__all__ = ["ee_sections", "motor_sections", "map_specs", "GRID_VARIABLES", "GRID_RESOLUTION", "is_grid",
           "grid_pairs", "section_point", "map_count"]

#: numbers of variables in a space whose maps are a grid of sections (one per pair)
GRID_VARIABLES = range(4, 7)
#: the default cells per axis of each section of a grid (15 sections per space with 6 variables)
GRID_RESOLUTION = 30


def is_grid(mech: Mechanism, sections: int | None = None) -> bool:
    """Whether the maps of ``mech`` are grids of sections: 4 to 6 variables per space, no ``sections``."""
    return not sections and len(mech.end_effector) in GRID_VARIABLES


def grid_pairs(d: int) -> list[tuple[int, int]]:
    """The plotted pairs ``(ix, iy)`` of a grid over ``d`` variables, ``ix < iy``, by row ``iy``
    then column ``ix`` (the lower triangle of a d × d matrix)."""
    return [(ix, iy) for iy in range(1, d) for ix in range(iy)]


def map_count(mech: Mechanism, spaces: int, sections: int | None = None) -> int:
    """The maps a figure of ``spaces`` spaces of one design holds."""
    if is_grid(mech, sections):
        return spaces * len(grid_pairs(len(mech.end_effector)))
    return spaces * (sections or 1)


def section_point(mech: Mechanism, space: str, slice: dict | None = None, margin: float = 0.25) -> np.ndarray:
    """The point (SI, model order) a grid's sections of ``space`` go through: each ``slice``
    value where given, else the rest pose's value clipped into its target range (end
    effector) or its motor range (motors; where a motor has none, the span of
    `linkopt.maps.raster.motor_span`)."""
    names, sl, s0 = space_names(mech, space), dict(slice or {}), rest_state(mech)
    if space == "ee":
        rest, lo, hi = end_effector_values(mech, s0), mech.target_lower, mech.target_upper
    else:
        rest, (lo, hi) = motor_values(mech, s0), mech.motor_bounds()
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            span = motor_span(mech, margin)
            lo, hi = np.where(np.isfinite(lo), lo, span[:, 0]), np.where(np.isfinite(hi), hi, span[:, 1])
    p = np.clip(np.asarray(rest, float), lo, hi)
    return np.array([sl.get(k, p[i]) for i, k in enumerate(names)], dtype=float)


def _motor_for(mech: Mechanism, free: list[str], ee_variable: str | None) -> str:
    """The free motor that, moved alone from rest, moves mostly end-effector variable
    ``ee_variable`` (homogenized), so that motor sections match end-effector ones; else
    the last free motor."""
    names, m_names = space_names(mech, "ee"), space_names(mech, "motor")
    if ee_variable not in names:
        return free[-1]
    k = names.index(ee_variable)
    s0 = rest_state(mech)
    b0 = end_effector_values(mech, s0)
    h = homogenized(mech, "ee")
    best, score = free[-1], -1.0
    for name in reversed(free):
        i = m_names.index(name)
        a = np.zeros(mech.n_motors)
        a[i] = 0.01 if mech.motors[i].kind == "angle" else 0.01 * mech.reference_length
        res = solve_forward_path(mech, a, min_step=MIN_STEP)
        if not res.success:
            continue
        db = (end_effector_values(mech, res.x) - b0) * h
        n = float(np.linalg.norm(db))
        sc = abs(db[k]) / n if n > 0 else 0.0
        if sc > score + 1e-12:
            best, score = name, sc
    return best


def _section_values(mech: Mechanism, space: str, n: int, variable: str | None, slice: dict | None,
                    ee_variable: str | None = None):
    names = space_names(mech, space)
    sl = dict(slice or {})
    if variable is None:
        free = [x for x in names if x not in sl]
        if len(free) < 3:
            raise ParameterError("sections", f"sections need at least 3 "
                                 f"{'end-effector variables' if space == 'ee' else 'motors'} "
                                 f"not fixed by the slice; {mech.name} has {', '.join(names)}")
        variable = free[-1] if space == "ee" else _motor_for(mech, free, ee_variable)
    if variable not in names:
        raise ParameterError("variable", f"unknown variable {variable!r}; expected one of: {', '.join(names)}")
    i = names.index(variable)
    if space == "ee":
        rng = mech.end_effector[i].range
    else:
        rng = tuple(motor_span(mech)[i])
    vals = np.linspace(rng[0], rng[1], n) if n > 1 else np.array([mid(rng)])
    return variable, vals, sl


def ee_sections(mech: Mechanism, resolution, n: int, variable: str | None = None, margin: float = 0.25,
                slice: dict | None = None, workers: int = 1) -> list[Raster]:
    """``n`` end-effector maps at values of ``variable`` (default: the last one not in
    ``slice``) evenly over its target range."""
    var, vals, sl = _section_values(mech, "ee", n, variable, slice)
    specs = [ee_spec(mech, resolution, margin, {**sl, var: float(v)}) for v in vals]
    return compute_rasters(mech, specs, workers)


def motor_sections(mech: Mechanism, resolution, n: int, variable: str | None = None, margin: float = 0.25,
                   slice: dict | None = None, workers: int = 1) -> list[Raster]:
    """``n`` motor maps at values of motor ``variable`` evenly over its span."""
    var, vals, sl = _section_values(mech, "motor", n, variable, slice)
    specs = [motor_spec(mech, resolution, margin, {**sl, var: float(v)}) for v in vals]
    return compute_rasters(mech, specs, workers)


def map_specs(mech: Mechanism, spaces=("motor", "ee"), resolution=60, margin: float = 0.25,
              slice: dict | None = None, sections: int | None = None, others=()) -> list[RasterSpec]:
    """Specs for the maps of ``spaces`` ("motor", "ee"), in that order.

    ``slice``: {name: SI value} of end-effector variables and/or motors held fixed (each
    applies to its own space; an unknown name is a `MechanismError`). ``sections``: that
    many sections of the last variable not fixed (3 or more variables). Without ``sections``,
    4 to 6 variables give a grid: a section per pair through `section_point` (the slice's
    values and the rest pose's), in the order of `grid_pairs`. ``others``:
    further designs (e.g. the original of an optimized one) whose ranges the axes must
    cover too, so that their maps can be compared on the same axes.
    """
    sl = dict(slice or {})
    ee_names, m_names = space_names(mech, "ee"), space_names(mech, "motor")
    for k in sl:
        if k not in ee_names and k not in m_names:
            raise ParameterError("slice", f"unknown variable {k!r} in the slice; expected end-effector variables "
                                 f"({', '.join(ee_names)}) or motors ({', '.join(m_names)})")
    specs: list[RasterSpec] = []
    spans = None
    for space in spaces:
        names = ee_names if space == "ee" else m_names
        own = {k: v for k, v in sl.items() if k in names}
        if is_grid(mech, sections):
            p = section_point(mech, space, own, margin)
            slices = [{k: float(p[i]) for i, k in enumerate(names) if i not in pair}
                      for pair in grid_pairs(len(names))]
        elif sections:
            ee_free = [k for k in ee_names if k not in sl]
            var, vals, own = _section_values(mech, space, sections, None, own, ee_free[-1] if ee_free else None)
            slices = [{**own, var: float(v)} for v in vals]
        else:
            slices = [own]
        for one in slices:
            ix, iy, _ = plotted(mech, space, one)
            if space == "ee":
                bounds = _union([ee_bounds(m, ix, iy, margin) for m in (mech, *others)])
                specs.append(ee_spec(mech, resolution, margin, one, bounds=bounds))
            else:
                if spans is None:
                    spans = [motor_span(m, margin) for m in (mech, *others)]
                bounds = _union([[tuple(sp[ix]), tuple(sp[iy])] for sp in spans])
                specs.append(motor_spec(mech, resolution, margin, one, bounds=bounds))
    return specs


def _union(bounds_list):
    return [(min(b[k][0] for b in bounds_list), max(b[k][1] for b in bounds_list)) for k in range(2)]
