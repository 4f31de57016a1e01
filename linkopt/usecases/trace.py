r"""``linkopt trace`` as a library call: a trajectory of end-effector values turned into motor commands (or
back), and why a row was refused, in one sentence.

`trace_rows` follows the rows (SI) from the rest pose with the design's α− (`linkopt.analysis.trace_path`:
each row continued from the previous row's state, refused where it leaves the reachable set, comes
within α− of a singularity, needs a motor beyond its range or lies beyond a passive joint's limit);
`refusal` says where (the row, its file and line, its time and values) and why. `variables` gives the
columns of a trajectory file: the end-effector variables ("bk") or the motors ("fk"), with their scales
and units. Reading and writing the CSV files is `linkopt.io`'s.
"""

from __future__ import annotations

from typing import Callable, Protocol

import numpy as np

from ..analysis import TraceResult, design_thresholds, trace_path
from ..model import Mechanism, number_text
from ..runconfig import RunConfig

__all__ = ["trace_rows", "refusal", "variables", "Rows"]


class Rows(Protocol):
    """A trajectory as read (`linkopt.io.Table`): ``values`` (N, k) in file units, ``file``, ``lines`` (the
    file line of each row), ``time`` (N,) or None and its column's ``time_name``."""

    values: np.ndarray
    file: str
    lines: list
    time: np.ndarray | None
    time_name: str | None


def variables(mech: Mechanism, kind: str) -> tuple[list[str], np.ndarray, list[str]]:
    """(names, file units per SI unit, unit names) of the end-effector variables ("bk") or the motors ("fk")."""
    lu, au = mech.units.length, mech.units.angle
    if kind == "bk":
        return ([v.name for v in mech.end_effector], mech.ee_scales(),
                [lu if v.is_length else au for v in mech.end_effector])
    return [m.name for m in mech.motors], mech.motor_scales(), [au if m.kind == "angle" else lu for m in mech.motors]


def trace_rows(mech: Mechanism, config: RunConfig, rows: np.ndarray, kind: str = "bk",
               progress: Callable[[int, int, str], None] | None = None) -> TraceResult:
    """Follow ``rows`` (N, k) in file units (end-effector values for ``kind="bk"``, motors for "fk") from the
    rest pose, judged by the design's α− under ``config``; ``progress(done, total, stage)`` after each row."""
    am = design_thresholds(mech, config).alpha_minus
    return trace_path(mech, np.asarray(rows, dtype=float) / variables(mech, kind)[1], am, kind, progress=progress)


def _values(names, values, units) -> str:
    return ", ".join(f"{n}={v:.6g}{'°' if u == 'deg' else ' ' + u}" for n, v, u in zip(names, values, units))


def refusal(mech: Mechanism, rows: Rows, res: TraceResult) -> str:
    """One line: the refused row, its line and time, its values, and why it was refused."""
    names, _, units = variables(mech, res.kind)
    i = res.done
    where = f"row {i + 1} ({rows.file}:{rows.lines[i]}"
    where += f", {rows.time_name}={rows.time[i]:g})" if rows.time is not None else ")"
    where += f" {_values(names, rows.values[i], units)}"
    before = "the rows before it went through" if i else "it is the first row"
    m = res.measure
    near = "a forward (FK)" if m.kind == "fk" else "a backward (BK)"
    prev = "the previous row" if i else "the rest pose"
    if res.failure == "unreachable":
        return (f"{where} cannot be reached from {prev}: the continuation stopped {100 * res.fraction:.3g}% of the "
                f"way ({res.message}; f_sing = {number_text(m.f_sing)} there); the path leaves the reachable set or "
                f"runs into {near[2:]} singularity; {before}")
    if res.failure == "singular":
        return (f"{where} is within α− of {near} singularity: f_sing = {number_text(m.f_sing)} > α− = "
                f"{number_text(res.alpha_minus)}; {before}")
    if res.failure == "fold":
        return (f"{where} lies beyond a forward singularity: the path from {prev} crosses a fold of the FK (the "
                f"motors' response to the end effector, det da/db, changes sign), so the motors would not take the "
                f"mechanism there; {before}")
    if res.failure == "joint_limit":
        joints = ", ".join(f"joints.{h.name}.{mech.joints[h.index].spec.limit_key}" for h in res.joints)
        return (f"{where} lies beyond a joint limit: the path from {prev} is {res.message} "
                f"({joints}; f_sing = {number_text(m.f_sing)} there); {before}")
    motor = mech.motors[res.motor]
    scale = mech.motor_scales()[res.motor]
    lo, hi = (x * scale for x in motor.range)
    return (f"{where} needs motor {motor.name} beyond its range [{lo:g}, {hi:g}] "
            f"(joints.{mech.joints[motor.joint].name}.motor.range); {before}")
