"""Checking values read from a file: where we are (`Context`) and one checker per kind of value.

Each checker returns the value (converted, e.g. to float or a unit vector) or
raises one `MechanismError` naming the file, YAML path, line and what was expected.
"""

from __future__ import annotations

import math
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
]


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
        raise ctx.error(f"expected {what}, got {describe(v)}")
    return float(v)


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
    n = float(np.linalg.norm(a))
    if n < 1e-12:
        raise ctx.error("expected a nonzero axis vector, got [0, 0, 0]")
    return a / n
