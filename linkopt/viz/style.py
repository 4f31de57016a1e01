r"""Colours, markers and number labels shared by the maps and the drawings.

f_sing (paper eq. 3) is shown on a log scale: 'magma' without its darkest
fifth (bright near singularities, dark far from them), so that **black** can
mean *infeasible*; one `LogNorm` per figure, from the smallest f_sing to two
decades above it.
"""

from __future__ import annotations

import numpy as np
from matplotlib import colormaps
from matplotlib.colors import ListedColormap, LogNorm

__all__ = [
    "MAGENTA",
    "BODY_COLOURS",
    "GROUND_COLOUR",
    "f_sing_cmap",
    "f_sing_norm",
    "fmt",
    "with_unit",
]

MAGENTA = "#ff00ff"

BODY_COLOURS = ["#4c72b0", "#dd8452", "#55a868", "#c44e52", "#8172b3", "#937860", "#da8bc3", "#8c8c8c",
                "#ccb974", "#64b5cd"]
GROUND_COLOUR = "#7f7f7f"


def f_sing_cmap():
    """'magma' without its darkest fifth (black is kept for infeasible cells)."""
    base = colormaps["magma"]
    cm = ListedColormap(base(np.linspace(0.2, 1.0, 256)), name="magma_f_sing")
    return cm.with_extremes(bad="black", over=base(1.0), under=base(0.2))


def f_sing_norm(rasters, vmin: float | None = None, vmax: float | None = None, decades: float = 2.0,
                include=()) -> LogNorm:
    """A log norm shared by ``rasters``: from the smallest f_sing (the most regular
    configuration) to ``decades`` decades above it (or to the largest, if smaller),
    widened so that each value of ``include`` (e.g. α−) lies inside, by a quarter."""
    vals = [r.f_sing[np.isfinite(r.f_sing)] for r in rasters]
    vals = np.concatenate(vals) if vals else np.zeros(0)
    lo = float(vals.min()) if vals.size else 1.0
    hi = float(vals.max()) if vals.size else 10.0
    vmin = lo if vmin is None else vmin
    vmax = min(hi, vmin * 10**decades) if vmax is None else vmax
    if not vmax > vmin:
        vmax = vmin * 10.0
    inc = [float(v) for v in include if v is not None and np.isfinite(v) and v > 0]
    if inc:
        vmin, vmax = min(vmin, min(inc) / 1.25), max(vmax, max(inc) * 1.25)
    return LogNorm(vmin=vmin, vmax=vmax, clip=False)


def fmt(v: float) -> str:
    return f"{v:.4g}"


def with_unit(v: float, unit: str) -> str:
    """A value with its unit: 20°, 35 mm."""
    return f"{fmt(v)}°" if unit == "deg" else f"{fmt(v)} {unit}"
