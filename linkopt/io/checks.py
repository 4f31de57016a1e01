"""Checking values read from a file: where we are (`Context`) and one checker per kind of value.

Each checker returns the value (converted, e.g. to float or a unit vector) or
raises one `MechanismError` naming the file, YAML path, line and what was expected.

Magnitudes are bounded (`expect_magnitude`): a length (a coordinate, a length range, a
design move's reach) at most `MAX_LENGTH_M` (1e6 m), an angle at most `MAX_ANGLE_RAD`
(1e4 rad), in SI after the file's units; beyond those, the kinematics would only compute
rounding noise or overflow.
"""

from __future__ import annotations

import math
import re
from typing import Iterable

import numpy as np

from ..errors import MechanismError
from .messages import describe, join_path, unknown
from .yaml_source import YamlMap, YamlSeq

__all__ = [
    "Context",
    "expect_mapping",
    "expect_keys",
    "expect_number",
    "expect_positive",
    "expect_vector",
    "expect_range",
    "expect_name",
    "expect_axis",
    "expect_magnitude",
    "expect_bounded",
    "MAX_LENGTH_M",
    "MAX_ANGLE_RAD",
]

MAX_LENGTH_M = 1e6  # largest length (coordinate, range end, design reach), metres
MAX_ANGLE_RAD = 1e4  # largest angle (range end, design reach), radians
_AXIS_MIN = 1e-12  # shortest axis vector that is normalised

#: text that YAML 1.1 (PyYAML) reads as a string though it is a number: 1e308, 1.5E3, 2.0e5
_YAML11_TEXT_NUMBER = re.compile(r"([-+]?)([0-9]+)(?:\.([0-9]*))?[eE]([-+]?)([0-9]+)")


class Context:
    """Where we are: file, YAML path, and the nearest known line."""

    def __init__(self, file: str, path: str = "", line: int | None = None):
        self.file, self.path, self.line = file, path, line

    def error(self, message: str, sub: str | None = None, line: int | None = None) -> MechanismError:
        path = self.path if sub is None else self.join(sub)
        return MechanismError(message, file=self.file, path=path, line=line or self.line)

    def join(self, sub) -> str:
        return join_path(self.path, sub)

    def child(self, container, key) -> "Context":
        line = self.line
        if isinstance(container, YamlMap) and key in container.key_lines:
            line = container.key_lines[key]
        elif isinstance(container, YamlSeq) and isinstance(key, int) and key < len(container.item_lines):
            line = container.item_lines[key]
        return Context(self.file, self.join(str(key) if isinstance(container, dict) else key), line)


def expect_mapping(ctx: Context, v, what="a mapping") -> dict:
    if not isinstance(v, dict):
        raise ctx.error(f"expected {what}, got {describe(v)}")
    return v


def expect_keys(ctx: Context, m: dict, allowed: Iterable[str], required: Iterable[str] = ()):
    allowed = list(allowed)
    for k in m:
        if k not in allowed:
            raise ctx.child(m, k).error(unknown("key", k, allowed))
    for k in required:
        if k not in m:
            raise ctx.error(f"missing required key {k!r}")


def expect_number(ctx: Context, v, what="a number") -> float:
    try:
        ok = not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(float(v))
    except OverflowError:  # an integer too large for a float
        ok = False
    if not ok:
        raise ctx.error(f"expected {what}, got {describe(v)}{_yaml11_hint(v)}")
    return float(v)


def _yaml11_hint(v) -> str:
    """`` (YAML 1.1 reads 1e308 as text; write 1.0e+308)`` for a number YAML read as text."""
    m = _YAML11_TEXT_NUMBER.fullmatch(v) if isinstance(v, str) and len(v) <= 40 else None
    if m is None:
        return ""
    sign, whole, frac, esign, exp = m.groups()
    return f" (YAML 1.1 reads {v} as text; write {sign}{whole}.{frac or '0'}e{esign or '+'}{exp})"


def expect_bounded(ctx: Context, v, scale: float, unit: str, kind: str = "length", n: int = 3) -> np.ndarray:
    """A list of ``n`` numbers (a range [lo, hi] for ``n = 2``), each within the bound of ``kind``."""
    x = expect_range(ctx, v) if n == 2 else expect_vector(ctx, v, n)
    for i, xi in enumerate(x):
        expect_magnitude(ctx.child(v, i), xi, scale, unit, kind)
    return np.asarray(x, dtype=float)


def expect_magnitude(ctx: Context, x: float, scale: float, unit: str, kind: str = "length") -> float:
    """``x`` (file units, ``scale`` SI per unit) if its magnitude is within the bound of ``kind``
    ("length": `MAX_LENGTH_M`, "angle": `MAX_ANGLE_RAD`)."""
    bound, si = (MAX_LENGTH_M, "m") if kind == "length" else (MAX_ANGLE_RAD, "rad")
    if not abs(x) * scale <= bound:
        in_file = f" ({bound / scale:g} {unit})" if unit != si else ""
        raise ctx.error(f"{kind} {x:g} {unit} is too large: expected at most {bound:g} {si}{in_file} "
                        "in magnitude")
    return x


def expect_positive(ctx: Context, v, what="a positive number") -> float:
    x = expect_number(ctx, v, what)
    if x <= 0:
        raise ctx.error(f"expected {what}, got {describe(v)}")
    return x


def expect_vector(ctx: Context, v, n=3, what=None) -> np.ndarray:
    if what is None:
        what = "a list of 3 numbers [x, y, z]" if n == 3 else f"a list of {n} numbers"
    if not isinstance(v, list) or len(v) != n:
        raise ctx.error(f"expected {what}, got {describe(v)}")
    return np.array([expect_number(ctx.child(v, i), x) for i, x in enumerate(v)])


def expect_range(ctx: Context, v, what="[lo, hi]") -> tuple[float, float]:
    lo, hi = expect_vector(ctx, v, 2, f"a range {what}")
    if not lo < hi:
        raise ctx.error(f"expected lo < hi, got [{lo:g}, {hi:g}]")
    return lo, hi


def expect_name(ctx: Context, v, known: Iterable[str], what: str) -> str:
    known = list(known)
    if not isinstance(v, str) or v not in known:
        raise ctx.error(unknown(what, v, known))
    return v


def expect_axis(ctx: Context, v) -> np.ndarray:
    a = expect_vector(ctx, v, 3, "an axis [x, y, z]")
    with np.errstate(over="ignore"):
        n = float(np.linalg.norm(a))
    if not math.isfinite(n):  # components near the float limit: normalise without overflow
        a = a / float(np.max(np.abs(a)))
        n = float(np.linalg.norm(a))
    if n < _AXIS_MIN:
        if not np.any(a):
            raise ctx.error("expected a nonzero axis vector, got [0, 0, 0]")
        given = ", ".join(f"{x:g}" for x in v)
        raise ctx.error(f"expected a nonzero axis vector, got [{given}]: too short to normalise "
                        f"(shorter than {_AXIS_MIN:g}); give the direction with larger numbers, e.g. [0, 0, 1]")
    return a / n
