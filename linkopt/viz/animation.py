r"""GIF animations of the mechanism through a sequence of solved `State`\ s.

Pure drawing: one frame per state (drawn as in `linkopt.viz.draw`, the rest
pose ghosted behind, the same axis limits in every frame), written by
matplotlib's Pillow writer (`matplotlib.animation`, imported when needed).
"""

from __future__ import annotations

import os
import tempfile

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from ..kinematics import rest_state
from ..model import Mechanism
from .draw import add_mech_axes, draw_mechanism, is_planar, limits_of

__all__ = ["motion_gif"]


def motion_gif(mech: Mechanism, states, fps: int = 12, title: str | None = None) -> bytes:
    """A GIF of the mechanism through ``states`` (e.g. along the target box's boundary)."""
    from matplotlib.animation import FuncAnimation, PillowWriter

    states = list(states)
    planar = is_planar(mech)
    lim = limits_of([(mech, s) for s in states])
    fig = Figure(figsize=(5, 5), layout="constrained")
    FigureCanvasAgg(fig)
    ax = add_mech_axes(fig, 1, 1, 1, planar)
    rest = rest_state(mech)

    def frame(k):
        ax.clear()
        draw_mechanism(ax, mech, states[k], planar=planar, ghost=rest, limits=lim, legend=False,
                       title=title or mech.name)
        return []

    anim = FuncAnimation(fig, frame, frames=len(states), blit=False)
    fd, tmp = tempfile.mkstemp(suffix=".gif")
    os.close(fd)
    try:
        anim.save(tmp, writer=PillowWriter(fps=fps))
        with open(tmp, "rb") as f:
            return f.read()
    finally:
        os.unlink(tmp)
