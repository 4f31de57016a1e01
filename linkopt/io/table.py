"""CSV tables of named columns (trajectories, motor commands): reading with file:line errors, writing.

Format (read): UTF-8 (a byte-order mark, as spreadsheet programs write, is skipped), any line
ends (LF, CRLF, CR), comma-separated (the `csv` module's quoting), a header row naming the
columns, then one row per sample. Every name of ``names`` (the mechanism's variables) must be a
column; a time column (``t`` or ``time``) is optional and, when given, is ≥ 0 and increases from
row to row; other columns are refused. Values are numbers in the file's units (finite, written
with ASCII digits: ``1_0`` or digits of other scripts, which Python's ``float`` reads, are refused).
Blank lines and lines starting with ``#`` are skipped. Column order is free; the values come back
in the order of ``names``. A file is parsed as it is read, into arrays (`count_lines` gives an
upper bound on its rows first, for the caller's estimate).

Write: the header, then one row per sample, the time column first when there is one; numbers
as Python's shortest round-trip repr, so that reading back gives the same floats.
"""

from __future__ import annotations

import csv
import io
import math
import os
import re
from dataclasses import dataclass

import numpy as np

from ..atomic import write_atomic
from ..errors import MechanismError
from .messages import suggest

__all__ = ["Table", "TIME_COLUMNS", "read_table", "parse_table", "format_table", "write_table", "csv_text",
           "count_lines"]

#: the names a time column may have
TIME_COLUMNS = ("t", "time")


@dataclass(frozen=True)
class Table:
    """Rows of a CSV table: ``values`` ``(N, len(names))`` in the order of ``names`` (file units),
    ``time`` ``(N,)`` or None, ``time_name`` as the header spelt it, ``lines`` ``(N,)`` the file line of
    each row (1-based), ``file`` for messages."""

    names: tuple
    values: np.ndarray
    time: np.ndarray | None
    time_name: str | None
    lines: np.ndarray
    file: str


#: a number as a table may write it: ASCII digits, an optional sign, point and exponent (no "1_0", no
#: digits of other scripts, which Python's float() would take)
_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")


def _open(path):
    """The file as text: UTF-8 with or without a byte-order mark (as spreadsheets write it), any line
    ends (LF, CRLF, CR)."""
    return open(path, encoding="utf-8-sig", newline=None)


def count_lines(path: str | os.PathLike) -> int:
    """The physical lines of ``path`` (LF, CRLF or CR line ends), read in blocks: an upper bound on its
    rows, known before the file is parsed (`linkopt.analysis.estimate` of a trace)."""
    n, last, tail = 0, b"", False
    with open(path, "rb") as f:
        while block := f.read(1 << 20):
            n += block.count(b"\n") + block.count(b"\r") - block.count(b"\r\n")
            n -= last == b"\r" and block[:1] == b"\n"  # a CRLF split between two blocks
            last, tail = block[-1:], block[-1:] not in (b"\n", b"\r")
    return n + tail


def read_table(path: str | os.PathLike, names, what: str = "variables") -> Table:
    """Read a CSV table of the columns ``names`` (+ optional time); `MechanismError` (file:line) on bad
    input. The file is parsed as it is read (never held whole), into arrays."""
    file = str(path)
    try:
        with _open(path) as f:
            return _parse(f, names, file, what, count_lines(path))
    except FileNotFoundError:
        raise MechanismError("no such file", file=file) from None
    except (OSError, UnicodeDecodeError) as e:
        raise MechanismError(f"cannot read the file: {e}", file=file) from None


def _rows(lines, file: str):
    """(line number, cells) of the non-blank, non-comment rows."""
    reader = csv.reader(lines)
    try:
        for cells in reader:
            line = reader.line_num
            if not cells or all(not c.strip() for c in cells) or cells[0].lstrip().startswith("#"):
                continue
            yield line, [c.strip() for c in cells]
    except csv.Error as e:
        raise MechanismError(f"not a CSV row: {e}", file=file, line=reader.line_num) from None


def _header(cells: list, names: list, line: int, file: str, what: str) -> tuple[list, int | None]:
    """The column of each name and of the time (None if absent)."""
    expected = ", ".join(names) + f" and optionally {' or '.join(TIME_COLUMNS)}"
    seen: dict = {}
    for j, c in enumerate(cells):
        if c in seen:
            raise MechanismError(f"column {c!r} is named twice (columns {seen[c] + 1} and {j + 1})", file=file,
                                 line=line)
        if c not in names and c not in TIME_COLUMNS:
            hint = suggest(c, [*names, *TIME_COLUMNS])
            why = ("the first row must be a header naming the columns" if _NUMBER.fullmatch(c) else
                   f"unknown column {c!r}" + (f"; did you mean {hint!r}?" if hint else ""))
            raise MechanismError(f"{why} (expected the columns {expected})", file=file, line=line)
        seen[c] = j
    times = [t for t in TIME_COLUMNS if t in seen]
    if len(times) > 1:
        raise MechanismError("give one time column, t or time, not both", file=file, line=line)
    missing = [n for n in names if n not in seen]
    if missing:
        raise MechanismError(f"missing column{'s' if len(missing) > 1 else ''} {', '.join(missing)}: every one "
                             f"of the {what} ({', '.join(names)}) must be given", file=file, line=line)
    return [seen[n] for n in names], (seen[times[0]] if times else None)


def _number(cell: str, column: str, line: int, file: str) -> float:
    try:
        v = float(cell)
    except ValueError:
        v = None
    if v is not None and math.isfinite(v) and not _NUMBER.fullmatch(cell):  # "1_0", "١٠": float() takes them
        script = "" if cell.isascii() else " (it has digits or signs that are not ASCII)"
        raise MechanismError(f"column {column}: {cell!r} is not a number as a table writes one{script}; write it "
                             "with the digits 0-9, an optional sign, '.' and exponent, e.g. 10 or 1.5e3",
                             file=file, line=line)
    if v is None or not math.isfinite(v):
        raise MechanismError(f"column {column}: {cell!r} is not a finite number", file=file, line=line)
    return v


def parse_table(text: str, names, file: str = "<string>", what: str = "variables") -> Table:
    """Parse CSV text (see the module docstring); ``what`` names the variables in messages."""
    text = text.removeprefix("\ufeff")
    return _parse(io.StringIO(text, newline=None), names, file, what, text.count("\n") + text.count("\r") + 1)


def _parse(lines, names, file: str, what: str, capacity: int) -> Table:
    """The table of the text lines ``lines`` (an open file, read as it goes), in arrays of at most
    ``capacity`` rows (the file's line count)."""
    names = [str(n) for n in names]
    rows = _rows(lines, file)
    first = next(rows, None)
    if first is None:
        raise MechanismError(f"empty file; expected a header row naming the columns ({', '.join(names)}, "
                             f"optionally {' or '.join(TIME_COLUMNS)}) and one row per sample", file=file, line=1)
    hline, header = first
    cols, tcol = _header(header, names, hline, file, what)
    capacity = max(1, capacity)
    values, times, at = np.empty((capacity, len(names))), np.empty(capacity), np.empty(capacity, dtype=np.int64)
    n = 0
    for line, cells in rows:
        if len(cells) != len(header):
            raise MechanismError(f"{len(cells)} cell{'s' if len(cells) != 1 else ''}, expected {len(header)} "
                                 f"(the header's {', '.join(header)})", file=file, line=line)
        if n == capacity:  # the file grew while it was read: make room
            capacity *= 2
            values, times, at = (np.resize(a, (capacity, *a.shape[1:])) for a in (values, times, at))
        values[n] = [_number(cells[j], header[j], line, file) for j in cols]
        if tcol is not None:
            times[n] = _time(cells[tcol], header[tcol], line, file, times[n - 1] if n else None)
        at[n] = line
        n += 1
    if not n:
        raise MechanismError("no rows after the header; give one row of values per sample", file=file, line=hline)
    # views, not copies: the arrays hold at most the file's lines (rows, blank and comment lines, the header)
    return Table(tuple(names), values[:n], times[:n] if tcol is not None else None,
                 header[tcol] if tcol is not None else None, at[:n], file)


def _time(cell: str, column: str, line: int, file: str, before: float | None) -> float:
    """A row's time: a number ≥ 0, larger than the row before's."""
    t = _number(cell, column, line, file)
    if t < 0:
        raise MechanismError(f"column {column}: {cell!r} is negative; a trajectory's time starts at 0 or later",
                             file=file, line=line)
    if before is not None and not t > before:
        raise MechanismError(f"column {column}: {cell!r} does not come after the row before's {before:g}; a "
                             "trajectory's time increases from row to row", file=file, line=line)
    return t


def csv_text(header: list[str], rows: list[list]) -> str:
    """A header row and rows as CSV text (``,``-separated, ``\\n`` line ends; floats as ``repr``)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows([[repr(x) if isinstance(x, float) else x for x in r] for r in rows])
    return buf.getvalue()


def format_table(names, values, time=None, time_name: str = "t") -> str:
    """CSV text: the header (time first when given), then one row per sample (shortest repr)."""
    values = np.asarray(values, dtype=float).reshape(len(values), len(names))
    header = ([time_name] if time is not None else []) + [str(n) for n in names]
    rows = [([float(time[i])] if time is not None else []) + [float(x) for x in row] for i, row in enumerate(values)]
    return csv_text(header, rows)


def write_table(path: str | os.PathLike, names, values, time=None, time_name: str = "t") -> None:
    """`format_table` written atomically to ``path``."""
    write_atomic(path, format_table(names, values, time, time_name))
