"""The formats a design is exported to (``linkopt export``): one `ExportFormat` per format, registered by its
module (`linkopt.io.mjcf`, `linkopt.io.urdf`) in `EXPORT_FORMATS`.

A format gives the file suffixes it is known by, its title and what its notes are (one line each: the
MJCF model's loop closures, the joints a URDF tree leaves out), and its document: ``document(mech)`` →
``(text, notes)``. Adding a format is one module here that calls `register_export_format` (and its flag
in ``linkopt.cli.export``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from ..model import Mechanism

__all__ = ["ExportFormat", "EXPORT_FORMATS", "register_export_format", "export_design", "suffix_problem"]


@dataclass(frozen=True)
class ExportFormat:
    """``name`` (``mjcf``); ``suffixes`` the file names it writes (the first is the example); ``title`` what the
    file is ("MJCF, MuJoCo"); ``notes`` the heading of its notes; ``document(mech)`` → ``(text, notes)``."""

    name: str
    suffixes: tuple[str, ...]
    title: str
    notes: str
    document: Callable[[Mechanism], tuple[str, list[str]]]


#: the registered formats, by name
EXPORT_FORMATS: dict[str, ExportFormat] = {}


def register_export_format(fmt: ExportFormat) -> ExportFormat:
    EXPORT_FORMATS[fmt.name] = fmt
    return fmt


def export_design(mech: Mechanism, name: str) -> tuple[str, list[str]]:
    """``mech`` in the format ``name``: ``(text, notes)``."""
    if name not in EXPORT_FORMATS:
        raise ValueError(f"unknown export format {name!r}; known: {', '.join(EXPORT_FORMATS)}")
    return EXPORT_FORMATS[name].document(mech)


def suffix_problem(path: Path, name: str) -> str | None:
    """Why ``path`` cannot be a file of format ``name`` (its suffix), or None."""
    fmt = EXPORT_FORMATS[name]
    if Path(path).suffix.lower() in fmt.suffixes:
        return None
    return f"cannot tell the format from {Path(path).name!r}; name it {' or '.join('OUT' + s for s in fmt.suffixes)}"
