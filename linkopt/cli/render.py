"""Shared output of the command line: the rich consoles, number formatting, JSON on stdout.

Piped output (stdout not a terminal) is plain: tables as tab-separated lines (`plain_table`), long lines
not wrapped. A stream whose encoding cannot hold a character (α, σ on a cp1252 console) gets an ASCII
spelling of it ("alpha", "sigma"), or "?" for any other: never an encoding error.
"""

from __future__ import annotations

import json
import math
import sys
from contextlib import nullcontext

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from ..errors import MechanismError

__all__ = ["out", "err", "fmt", "finite", "print_json", "print_error", "duration", "busy", "NO_LIMIT", "plain_table",
           "verbosity", "QUIET", "NORMAL", "VERBOSE", "safe_text", "quiet_option", "verbose_option"]

#: how to run a request refused for its estimated time or memory (`linkopt.analysis.estimate`)
NO_LIMIT = "add --no-limit if you mean it"

#: ASCII spellings of the characters linkopt prints, for a stream whose encoding lacks them
_ASCII = str.maketrans({"α": "alpha", "σ": "sigma", "μ": "mu", "µ": "u", "−": "-", "…": "...", "×": "x",
                        "→": "->", "≤": "<=", "≥": ">=", "≈": "~", "²": "^2", "°": " deg", "–": "-", "—": "-"})


def safe_text(text: str, encoding: str | None) -> str:
    """``text`` as ``encoding`` can hold it: ASCII spellings (`_ASCII`), then "?" for the rest."""
    encoding = encoding or "utf-8"
    try:
        text.encode(encoding)
        return text
    except (UnicodeEncodeError, LookupError):
        pass
    try:
        return text.translate(_ASCII).encode(encoding, "replace").decode(encoding)
    except LookupError:  # an unknown codec: ASCII is safe
        return text.translate(_ASCII).encode("ascii", "replace").decode("ascii")


class _SafeStream:
    """The current ``sys.stdout``/``sys.stderr`` (looked up at each write: test runners swap them), written
    through `safe_text`.

    A rich `Live` display (a progress bar) may replace ``sys.stdout``/``sys.stderr`` by a file proxy that
    writes into a console: when that console writes here, the proxy is skipped for the file it wraps,
    else the two would write into each other forever (a terminal hung at its first progress bar)."""

    def __init__(self, name: str):
        self._name = name

    @property
    def _stream(self):
        stream = getattr(sys, self._name)
        while hasattr(stream, "rich_proxied_file"):  # rich.file_proxy.FileProxy
            stream = stream.rich_proxied_file
        return stream

    @property
    def encoding(self) -> str:
        return getattr(self._stream, "encoding", None) or "utf-8"

    def write(self, text: str) -> int:
        return self._stream.write(safe_text(text, self.encoding))

    def flush(self) -> None:
        self._stream.flush()

    def isatty(self) -> bool:
        isatty = getattr(self._stream, "isatty", None)
        return bool(isatty and isatty())

    def fileno(self) -> int:
        return self._stream.fileno()


class _Console(Console):
    """Not on a terminal (a pipe, a CI log), tables are printed as `plain_table` (never drawn in boxes nor
    wrapped mid-phrase)."""

    def print(self, *objects, **kwargs) -> None:
        if not self.is_terminal and any(isinstance(o, Table) for o in objects):
            for o in objects:
                if isinstance(o, Table):
                    self.file.write(plain_table(o) + "\n")  # as is: rich would expand the tabs
                    self.file.flush()
                else:
                    super().print(o, **kwargs)
            return
        super().print(*objects, **kwargs)


def _console(name: str) -> Console:
    """A console on the current stream; not a terminal: long lines are not wrapped."""
    stream = _SafeStream(name)
    console = _Console(file=stream)
    return console if console.is_terminal else _Console(file=stream, width=140, soft_wrap=True)


out = _console("stdout")
err = _console("stderr")

#: how much a command says (`verbosity`): only the result line and errors; the default; progress lines always
QUIET, NORMAL, VERBOSE = -1, 0, 1


def quiet_option():
    return typer.Option(False, "--quiet", "-q", help="Print only the result line and errors (warnings stay).")


def verbose_option(what: str = "progress lines"):
    return typer.Option(False, "--verbose", "-v", help=f"Also print {what} on stderr, even when piped.")


def verbosity(quiet: bool, verbose: bool) -> int:
    """`QUIET`, `NORMAL` or `VERBOSE` from a command's ``--quiet``/``--verbose`` (both: bad input)."""
    if quiet and verbose:
        raise MechanismError("give at most one of --quiet and --verbose", file="command line")
    return QUIET if quiet else VERBOSE if verbose else NORMAL


def plain_table(table: Table) -> str:
    """``table`` as plain lines: the title, then one tab-separated line for the header and each row (no
    markup, no box)."""
    plain = lambda cell: Text.from_markup(cell).plain if isinstance(cell, str) else str(cell)  # noqa: E731
    lines = [plain(table.title)] if table.title else []
    if table.show_header:
        lines.append("\t".join(plain(c.header) for c in table.columns))
    for row in zip(*(list(c.cells) for c in table.columns)):
        lines.append("\t".join(plain(cell) for cell in row))
    return "\n".join(lines)


def fmt(x: float, digits: int = 6) -> str:
    if x is None:
        return "-"
    if not math.isfinite(x):
        return "inf"
    return f"{x:.{digits}g}"


def finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _json_default(o):
    np = sys.modules.get("numpy")  # a numpy value can only be here if numpy is loaded: the CLI does not load it for this
    if np is not None and isinstance(o, (np.floating, np.integer)):
        return o.item()
    if np is not None and isinstance(o, np.ndarray):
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
