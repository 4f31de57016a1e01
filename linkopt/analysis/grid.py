"""The target grid of the end-effector box and motor-space scales.

Paper §IV: the k^d targets b^t (eq. 4) over the box; ã = a · v homogenizes motors
(v = 1 for angles, 1/L for displacements).
"""

from __future__ import annotations

import numpy as np

from ..kinematics import homogenization, layout
from ..model import Mechanism

__all__ = ["target_grid", "snake_order", "motor_space_scale"]


def target_grid(mech: Mechanism, k: int) -> np.ndarray:
    """The k^d targets over the target box, boundary and interior, ``(k^d, d)`` SI.

    Ordered in a snake (boustrophedon) order so that consecutive targets are
    neighbours.
    """
    axes = [np.linspace(v.range[0], v.range[1], k) for v in mech.end_effector]
    return snake_order(axes)


def snake_order(axes: list[np.ndarray]) -> np.ndarray:
    """All points of the grid ``axes[0] × axes[1] × …`` in snake order (last axis fastest)."""
    pts = [[]]
    for ax in axes:
        new = []
        for i, p in enumerate(pts):
            seq = ax if i % 2 == 0 else ax[::-1]
            new.extend(p + [x] for x in seq)
        pts = new
    return np.array(pts, dtype=float).reshape(-1, len(axes))


def motor_space_scale(mech: Mechanism) -> np.ndarray:
    """v: homogenized motor units per SI unit (1 for angles, 1/L for displacements)."""
    return homogenization(layout(mech, "fk"))



