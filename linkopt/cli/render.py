"""Shared output of the command line: the rich consoles, number formatting, JSON on stdout."""

from __future__ import annotations

import json
import sys
from contextlib import nullcontext

import numpy as np
from rich.console import Console
from rich.markup import escape

__all__ = ["out", "err", "fmt", "finite", "print_json", "print_error", "duration", "busy", "NO_LIMIT"]

#: how to run a request refused for its estimated time or memory (`linkopt.analysis.estimate`)
NO_LIMIT = "add --no-limit if you mean it"

out = Console()
if not out.is_terminal:  # CI logs: wide enough for the sample tables
    out = Console(width=140)
err = Console(stderr=True)
if not err.is_terminal:
    err = Console(stderr=True, width=140)


def fmt(x: float, digits: int = 6) -> str:
    if x is None:
        return "-"
    if not np.isfinite(x):
        return "inf"
    return f"{x:.{digits}g}"


def finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o))


def print_json(data) -> None:
    sys.stdout.write(json.dumps(data, indent=2, allow_nan=False, default=_json_default) + "\n")


def print_error(e: Exception) -> None:
    """One line ``error: ...`` on stderr."""
    err.print(f"[bold red]error:[/] {escape(str(e))}", highlight=False, markup=True, soft_wrap=True)


def duration(seconds: float) -> str:
    seconds = float(seconds)
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 3600:
        return f"{seconds / 60:.1f} min"
    return f"{int(seconds // 3600)} h {int(seconds % 3600 // 60):02d} min"


def busy(text: str, show: bool = True):
    """A spinner with ``text`` on a terminal's stderr (when ``show``), else nothing."""
    return err.status(text) if err.is_terminal and show else nullcontext()
