"""What the steps of `parse_mechanism` share: units, body and joint names, what is parsed so far."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..model import EndEffectorVar, Joint, Motor, Units
from .checks import Context

__all__ = ["Scope"]


@dataclass
class Scope:
    """What the steps of `parse_mechanism` share; filled in file order."""

    root: Context
    doc: dict
    units: Units
    blist: list  # the file's bodies, ground included
    ground: str
    bindex: dict[str, int]  # body name -> model index (GROUND for the ground)
    jdoc: dict = field(default_factory=dict)
    joints: list[Joint] = field(default_factory=list)
    jindex: dict[str, int] = field(default_factory=dict)
    motors: list[Motor] = field(default_factory=list)
    ee: list[EndEffectorVar] = field(default_factory=list)

    @property
    def ls(self) -> float:
        return self.units.length_scale

    @property
    def an(self) -> float:
        return self.units.angle_scale

    @property
    def moving(self) -> list[str]:
        return [b for b in self.blist if b != self.ground]
