r"""Estimates of the time and memory a request implies, and the limits kept by default.

A user's ``N per variable`` becomes ``N^d`` targets or cells: ``check --samples 10000`` on a
two-variable mechanism asks for 10⁸ IK and adversarial samples, ``--dense 100000`` for 10¹⁰
cells. `estimate` turns such a request into seconds and bytes from measured per-item costs,
so that a caller can refuse it (with the numbers) before any work starts.

The costs were measured on the development machine (2 cores, 2026; shipped mechanisms under
`evaluate_design`, `dense_check` and `linkopt.viz.compute_rasters` with one worker; memory
as the peak Python allocations, tracemalloc) and scale with the number of bodies, roughly as
measured between five_bar (4 bodies) and neck_3dof (7). They are estimates, good to a factor
of a few: they guard against requests orders of magnitude too large, not against minutes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ["COSTS", "MAX_SECONDS", "MAX_BYTES", "Cost", "Estimate", "estimate"]


@dataclass(frozen=True)
class Cost:
    """Per item (``what``, e.g. targets) and per body of the mechanism: seconds and peak bytes."""

    what: str
    seconds: float
    bytes: float


#: measured costs per item and body (see the module docstring)
COSTS = {
    # evaluate_design: one IK sample and one adversarial sample per target (≈0.06 s on five_bar)
    "targets": Cost("targets", seconds=0.015, bytes=8e3),
    # dense_check: BK continuation, both σ's, f_sing and the two-way FK per cell (≈3 ms on five_bar)
    "cells": Cost("cells", seconds=1.5e-3, bytes=2.5e3),
    # the maps of linkopt plot: one continuation step and f_sing per cell (≈2 ms on five_bar)
    "raster cells": Cost("raster cells", seconds=8e-4, bytes=60.0),
}

#: default limits: a request estimated beyond either is refused unless the caller overrides it
MAX_SECONDS = 3600.0
MAX_BYTES = 4e9


@dataclass(frozen=True)
class Estimate:
    """The work of ``n`` per variable over ``d`` variables (× ``multiplier``): ``count`` items,
    ``seconds`` (wall, over ``workers``), ``bytes``; ``largest``: the largest ``n`` within the limits."""

    kind: str
    n: int
    d: int
    count: float
    seconds: float
    bytes: float
    largest: int
    max_seconds: float
    max_bytes: float
    over: str = "variables"

    @property
    def within(self) -> bool:
        return self.seconds <= self.max_seconds and self.bytes <= self.max_bytes

    def describe(self) -> str:
        """``1e+10 cells for 2 variables, about 1.5e+07 s (174 days) and 1e+05 GB; at most 632 …``."""
        per = f" for {self.d} {self.over}" if self.d > 1 and self.over else ""
        return (f"{self.count:.3g} {self.kind}{per}, about {_seconds(self.seconds)} and {_bytes(self.bytes)}; "
                f"at most {self.largest} with these settings (to stay within {_seconds(self.max_seconds)} "
                f"and {_bytes(self.max_bytes)})")


def estimate(kind: str, n: int, d: int, bodies: int, *, multiplier: float = 1.0, workers: int = 1,
             max_seconds: float = MAX_SECONDS, max_bytes: float = MAX_BYTES, over: str = "variables") -> Estimate:
    """The time and memory of ``multiplier · n^d`` items of ``kind`` (a key of `COSTS`) on a
    mechanism of ``bodies`` bodies, the time shared by ``workers`` processes.

    E.g. ``estimate("cells", 100000, 2, 4)`` for ``check --dense 100000`` on five_bar;
    ``estimate("raster cells", sections, 1, bodies, multiplier=maps * resolution**2, workers=w)``
    for ``plot --sections``. ``over``: what the ``d`` are, in `Estimate.describe` ("": not said).
    """
    cost = COSTS[kind]
    per_item_s = cost.seconds * max(int(bodies), 1) * multiplier / max(int(workers), 1)
    per_item_b = cost.bytes * max(int(bodies), 1) * multiplier
    count = multiplier * float(n) ** d
    items = min(max_seconds / per_item_s, max_bytes / per_item_b)  # n^d within both limits
    largest = int(math.floor(items ** (1.0 / d) * (1 + 1e-12)))
    while largest > 0 and float(largest) ** d > items:  # floating-point edges
        largest -= 1
    return Estimate(kind, int(n), int(d), count, count / multiplier * per_item_s, count / multiplier * per_item_b,
                    largest, max_seconds, max_bytes, over)


def _seconds(s: float) -> str:
    if s < 120:
        return f"{s:.2g} s"
    if s < 3600:
        return f"{s / 60:.2g} min"
    if s < 2 * 86400:
        return f"{s / 3600:.2g} h"
    if s < 2 * 365 * 86400:
        return f"{s / 86400:.3g} days"
    return f"{s / (365 * 86400):.3g} years"


def _bytes(b: float) -> str:
    for unit, size in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if b >= size:
            return f"{b / size:.3g} {unit}"
    return f"{b:.3g} B"
