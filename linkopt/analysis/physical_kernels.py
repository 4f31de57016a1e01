"""The clearance and effort kernels as a part of their own (`linkopt.jit.compile_part`): compiled, or
found cached, the first time a process needs them, not by `warm_up`, so that a design without solid
parts or a load never waits for them (about a quarter of the kernels' compile)."""

from __future__ import annotations

import numpy as np

from ..jit import compile_part, compiled_parts
from ..kinematics import layout, pose_of, rest_state
from ..model import GROUND, Mechanism
from ._physical_measure_kernels import clearances_k, effort_jacobian_k, efforts_k

__all__ = ["PHYSICAL", "physical_kernels", "prepare_physical"]

#: the part's name (its stamp, `linkopt.jit.kernels_stamp`; the CLI's notice)
PHYSICAL = "physical"


def physical_kernels(mech: Mechanism) -> None:
    """The clearance and effort kernels compiled (or found cached) before their first call in this process;
    after that a set lookup. ``mech``: the design at hand (any: the kernels' argument types are the same
    for every design)."""
    if PHYSICAL not in compiled_parts:
        compile_part(PHYSICAL, lambda: _warm(mech))


def prepare_physical(mech: Mechanism) -> None:
    """Compile the part now if ``mech`` runs it (solid parts with a pair to check, or a load on a body):
    for a command to call before it shows progress, which would otherwise stand still during the compile."""
    cs = mech.capsule_set()
    if (cs is not None and len(cs.pairs) > 0) or (mech.load is not None and mech.load.body != GROUND):
        physical_kernels(mech)


def _warm(mech: Mechanism) -> None:
    """The kernels' first calls, on one capsule pair and a load on the first body (whatever ``mech``
    declares), a torque and a force."""
    s0 = rest_state(mech)
    pose = pose_of(s0)
    ends = np.zeros((2, 3))
    clearances_k((np.array([0, -1]), ends, ends + 1.0, np.ones(2)), np.array([[0, 1]]), pose, 1.0, True)
    lay = layout(mech, "fk")
    D = np.zeros((mech.n_state, mech.n_motors))
    for torque in (True, False):
        load = (0, torque, np.ones(3), np.zeros(3))
        tau = efforts_k(pose, D, load, 1.0)
        effort_jacobian_k(lay.packed, pose, lay.G, D, load, tau, lay.no_targets)
