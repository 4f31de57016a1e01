r"""Sections of a map (three or more variables) and the specs of a figure's maps.

With three or more variables in a space, a map is a *section*: two variables
plotted, the others fixed (SI). ``n`` sections of one variable put it at
``n`` values evenly over its range (end-effector variables: the target range;
motors: `linkopt.viz.raster.motor_span`). In motor space the sectioned motor
is, by default, the one that moved alone from rest (by 0.01 rad or 0.01 L)
moves mostly the end-effector variable sectioned in end-effector space
(homogenized, |Δb_k| / ‖Δb‖), so that the two spaces' sections match.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError
from ..kinematics import end_effector_values, rest_state, solve_forward_path
from ..model import Mechanism
from .data import Raster, RasterSpec, homogenized, mid, plotted, space_names
from .raster import compute_rasters, ee_bounds, ee_spec, motor_span, motor_spec
from .rows import MIN_STEP

__all__ = ["ee_sections", "motor_sections", "map_specs"]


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
    many sections of the last variable not fixed (3 or more variables). ``others``:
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
        if sections:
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
