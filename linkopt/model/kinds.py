"""The one vocabulary for kinds.

A constraint *system* is FK (``"fk"``: motors are targets, eq. 1) or BK (``"bk"``: the end
effector is the target, motors passive). A singularity is named by the system whose Jacobian
loses rank: ``"fk"`` is a forward singularity (σ_min of ∂C_FK/∂s → 0), ``"bk"`` a backward one.
The words "forward"/"backward" are for people (reports, messages): `SINGULARITY_WORD`.
"""

from __future__ import annotations

from typing import Literal

__all__ = ["System", "SYSTEMS", "SINGULARITY_WORD"]

System = Literal["fk", "bk"]
SYSTEMS: tuple[System, System] = ("fk", "bk")
SINGULARITY_WORD = {"fk": "forward", "bk": "backward"}
