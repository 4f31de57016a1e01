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

__all__ = ["COSTS", "MAX_SECONDS", "MAX_BYTES", "Cost", "Estimate", "estimate", "RunEstimate", "run_estimate",
           "WARM_BYTES"]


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
    # linkopt trace: one continuation from the row before, f_sing, the row's arrays and its output text
    # (0.055-0.19 ms a row and body compiled, five_bar to stewart, in small steps; 0.87 ms a row on five_bar
    # measured in issue 23's round, under load)
    "trace rows": Cost("trace rows", seconds=2.5e-4, bytes=80.0),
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
    unit: str = ""  # what ``n`` counts, in `describe`'s "at most N UNIT" ("": per variable, said by the caller)

    @property
    def within(self) -> bool:
        return self.seconds <= self.max_seconds and self.bytes <= self.max_bytes

    def describe(self) -> str:
        """``1e+10 cells for 2 variables, about 1.5e+07 s (174 days) and 1e+05 GB; at most 632 …``."""
        per = f" for {self.d} {self.over}" if self.d > 1 and self.over else ""
        return (f"{self.count:.3g} {self.kind}{per}, about {_seconds(self.seconds)} and {_bytes(self.bytes)}; "
                f"at most {self.largest}{' ' + self.unit if self.unit else ''} with these settings (to stay within "
                f"{_seconds(self.max_seconds)} "
                f"and {_bytes(self.max_bytes)})")


def estimate(kind: str, n: int, d: int, bodies: int, *, multiplier: float = 1.0, workers: int = 1,
             max_seconds: float = MAX_SECONDS, max_bytes: float = MAX_BYTES, over: str = "variables",
             unit: str = "", concurrent: float | None = None) -> Estimate:
    """The time and memory of ``multiplier · n^d`` items of ``kind`` (a key of `COSTS`) on a
    mechanism of ``bodies`` bodies, the time shared by ``workers`` processes.

    E.g. ``estimate("cells", 100000, 2, 4)`` for ``check --dense 100000`` on five_bar;
    ``estimate("raster cells", sections, 1, bodies, multiplier=maps * resolution**2, workers=w)``
    for ``plot --sections``; ``estimate("targets", trials, 1, bodies, multiplier=k**d * levels, unit="copies")``
    for ``check --tolerance`` (its ``largest``: the most copies). ``over``: what the ``d`` are, in
    `Estimate.describe` ("": not said); ``unit``: what ``n`` counts; ``concurrent``: the items held in
    memory at once, per ``multiplier · n^d`` (default: all of them; the copies of a certificate are judged
    a few at a time, ``concurrent=workers / trials``).
    """
    cost = COSTS[kind]
    per_item_s = cost.seconds * max(int(bodies), 1) * multiplier / max(int(workers), 1)
    per_item_b = cost.bytes * max(int(bodies), 1) * multiplier * (1.0 if concurrent is None else min(1.0, concurrent))
    count = multiplier * float(n) ** d
    items = min(max_seconds / per_item_s, max_bytes / per_item_b)  # n^d within both limits
    largest = int(math.floor(items ** (1.0 / d) * (1 + 1e-12)))
    while largest > 0 and float(largest) ** d > items:  # floating-point edges
        largest -= 1
    return Estimate(kind, int(n), int(d), count, count / multiplier * per_item_s, count / multiplier * per_item_b,
                    largest, max_seconds, max_bytes, over, unit)


#: bytes per motor value of a warm start kept per particle and target (a Python float in lists, its JSON
#: text in the checkpoint and its copy sent back by a worker)
WARM_BYTES = 100.0


@dataclass(frozen=True)
class RunEstimate:
    """The work of an optimization (`run_estimate`): one iteration's and the certificate's seconds (each
    runs without a checkpoint in between), the whole run's to its iteration limit (an upper bound:
    patience often stops earlier; a run checkpoints every iteration and resumes), the peak bytes, and
    the largest ``per_dimension`` and ``particles`` that would fit with the other settings."""

    targets: float
    evaluations: int  # designs judged per iteration: particles × (1 + copies)
    iteration_seconds: float
    certificate_seconds: float
    run_seconds: float
    bytes: float
    largest_per_dimension: int
    largest_particles: int
    max_seconds: float
    max_bytes: float

    @property
    def within(self) -> bool:
        return (max(self.iteration_seconds, self.certificate_seconds) <= self.max_seconds
                and self.bytes <= self.max_bytes)

    def describe(self) -> str:
        """``100 designs an iteration on 1e+06 targets: about 34.7 days an iteration …; at most …``."""
        over = []
        if self.iteration_seconds > self.max_seconds:
            over.append(f"about {_seconds(self.iteration_seconds)} an iteration")
        if self.certificate_seconds > self.max_seconds:
            over.append(f"about {_seconds(self.certificate_seconds)} for the certificate")
        if self.bytes > self.max_bytes or not over:
            over.append(f"about {_bytes(self.bytes)} of memory")
        fit = [f"at most {self.largest_per_dimension} per variable" if self.largest_per_dimension else "",
               f"at most {self.largest_particles} particles" if self.largest_particles else ""]
        fit = " or ".join(f for f in fit if f) + " with the other settings" if any(fit) else \
            "fewer targets and particles, both"
        return (f"{self.evaluations} designs an iteration on {self.targets:.3g} targets: {' and '.join(over)} "
                f"(the whole run, to its iteration limit, at most {_seconds(self.run_seconds)}); {fit} (to stay "
                f"within {_seconds(self.max_seconds)} an iteration and {_bytes(self.max_bytes)})")


def run_estimate(per_dimension: int, d: int, bodies: int, motors: int, *, particles: int, iterations: int,
                 copies: int = 0, trials: int = 0, margin_steps: int = 0, workers: int = 1,
                 max_seconds: float = MAX_SECONDS, max_bytes: float = MAX_BYTES) -> RunEstimate:
    """The time and memory of optimizing a mechanism of ``bodies`` bodies and ``motors`` motors over
    ``per_dimension``^``d`` targets: ``particles`` × (1 + ``copies``) designs judged an iteration, for
    ``iterations`` iterations, then (``trials`` > 0) a certificate of ``trials`` × (1 + ``margin_steps``)
    copies, over ``workers`` processes (`COSTS` "targets" per design and target). Memory: each busy
    worker's evaluation (`COSTS`) and the warm starts (`WARM_BYTES` per particle, target and motor)."""
    cost = COSTS["targets"]
    targets = float(per_dimension) ** d
    designs = int(particles) * (1 + int(copies))
    busy = max(1, min(int(workers), designs))
    per_target = cost.seconds * max(int(bodies), 1)

    def seconds(n_designs: float, k_targets: float) -> float:
        return n_designs * k_targets * per_target / max(1, min(int(workers), max(1, int(n_designs))))

    def memory(n_particles: float, k_targets: float) -> float:
        return (busy * k_targets * cost.bytes * max(int(bodies), 1)
                + n_particles * k_targets * max(int(motors), 1) * WARM_BYTES)

    certificate = int(trials) * (1 + int(margin_steps))
    it_s, cert_s = seconds(designs, targets), seconds(certificate, targets) if certificate else 0.0
    largest_k = int(per_dimension)
    while largest_k > 1 and not _fits(seconds, memory, designs, certificate, particles, float(largest_k) ** d,
                                      max_seconds, max_bytes):
        largest_k = max(1, int(largest_k * 0.9)) if largest_k > 20 else largest_k - 1
    while _fits(seconds, memory, designs, certificate, particles, float(largest_k + 1) ** d, max_seconds, max_bytes) \
            and largest_k < 10 ** 6:
        largest_k += 1
    largest_p = _largest_particles(seconds, memory, copies, targets, max_seconds, max_bytes)
    return RunEstimate(targets, designs, it_s, cert_s, it_s * int(iterations) + cert_s, memory(particles, targets),
                       largest_k if largest_k >= 2 else 0, largest_p, max_seconds, max_bytes)


def _fits(seconds, memory, designs, certificate, particles, targets, max_seconds, max_bytes) -> bool:
    return (seconds(designs, targets) <= max_seconds and (not certificate or seconds(certificate, targets) <= max_seconds)
            and memory(particles, targets) <= max_bytes)


def _largest_particles(seconds, memory, copies: int, targets: float, max_seconds: float, max_bytes: float) -> int:
    """The most particles whose iteration and warm starts fit (bisection; 0 if not even 2 do)."""
    lo, hi = 1, 10 ** 9
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if seconds(mid * (1 + int(copies)), targets) <= max_seconds and memory(mid, targets) <= max_bytes:
            lo = mid
        else:
            hi = mid - 1
    return lo if lo >= 2 else 0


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
