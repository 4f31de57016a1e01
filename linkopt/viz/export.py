r"""The map arrays as files (``linkopt plot --data``): an ``.npz`` of arrays or a long-format CSV.

Per map k (in the order of the figure's rasters) the ``.npz`` holds
``map{k}_x`` (nx,) and ``map{k}_y`` (ny,) — the axes' values in the file's units —,
``map{k}_f_sing``, ``map{k}_sigma_min_fk``, ``map{k}_sigma_min_bk`` (ny, nx; NaN
where unreachable) and ``map{k}_reachable`` (ny, nx) bool, with ``names`` (the maps'
names, as the CSV's ``map`` column), ``x_names``, ``y_names``, ``x_units``, ``y_units``
and ``spaces`` (string arrays, one entry per map). The CSV has one row per cell:
``map, x_name, x, y_name, y, f_sing, sigma_min_fk, sigma_min_bk, reachable`` (x, y in
the file's units; empty f_sing/σ where unreachable; reachable 0/1), rows by map, then
row y, then column x. Both round-trip to the rasters' arrays (``repr`` precision).
"""

from __future__ import annotations

import csv
import io

import numpy as np

from .style import fmt

__all__ = ["DATA_FORMATS", "map_name", "maps_npz", "maps_csv", "map_data"]

DATA_FORMATS = ("npz", "csv")

_CSV_HEADER = ["map", "x_name", "x", "y_name", "y", "f_sing", "sigma_min_fk", "sigma_min_bk", "reachable"]


def map_name(r, k: int) -> str:
    """``"{k}:{space}"`` and its section's fixed values (file units): ``"1:ee yaw=0"``."""
    fixed = "".join(f" {n}={fmt(v * r.fixed_scales.get(n, 1.0))}" for n, v in r.fixed.items())
    return f"{k}:{r.space}{fixed}"


def maps_npz(rasters) -> bytes:
    """The maps' arrays as the bytes of an ``.npz`` (see the module docstring)."""
    arrays: dict = {"names": np.array([map_name(r, k) for k, r in enumerate(rasters)]),
                    "x_names": np.array([r.names[0] for r in rasters]),
                    "y_names": np.array([r.names[1] for r in rasters]),
                    "x_units": np.array([r.units[0] for r in rasters]),
                    "y_units": np.array([r.units[1] for r in rasters]),
                    "spaces": np.array([r.space for r in rasters])}
    for k, r in enumerate(rasters):
        arrays.update({f"map{k}_x": r.x * r.x_scale, f"map{k}_y": r.y * r.y_scale, f"map{k}_f_sing": r.f_sing,
                       f"map{k}_sigma_min_fk": r.sigma_fk, f"map{k}_sigma_min_bk": r.sigma_bk,
                       f"map{k}_reachable": r.feasible})
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return buf.getvalue()


def _num(v: float) -> str:
    return "" if np.isnan(v) else repr(float(v))


def maps_csv(rasters) -> str:
    """The maps' cells as a long-format CSV (see the module docstring)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(_CSV_HEADER)
    for k, r in enumerate(rasters):
        name, X, Y, feas = map_name(r, k), r.x * r.x_scale, r.y * r.y_scale, r.feasible
        for i, y in enumerate(Y):
            for j, x in enumerate(X):
                w.writerow([name, r.names[0], repr(float(x)), r.names[1], repr(float(y)), _num(r.f_sing[i, j]),
                            _num(r.sigma_fk[i, j]), _num(r.sigma_bk[i, j]), int(feas[i, j])])
    return buf.getvalue()


#: map data format -> its writer (a new format: one function and its entry here)
_WRITERS = {"npz": maps_npz, "csv": maps_csv}


def map_data(rasters, fmt_: str) -> bytes | str:
    """The maps' arrays in ``fmt_`` (one of `DATA_FORMATS`)."""
    if fmt_ not in _WRITERS:
        raise ValueError(f"unknown map data format {fmt_!r}; expected {' or '.join(_WRITERS)}")
    return _WRITERS[fmt_](rasters)
