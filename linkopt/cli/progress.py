"""What a person sees while a long command works: a live line on a terminal, plain lines when piped.

One `Task` per long step (checking a file, the dense sweep, the certificate's copies, the maps, the
optimizer's iterations). Its mode is decided once, from where stderr goes and the command's verbosity:

- ``live``: stderr is a terminal and the command is at its normal verbosity: one line, redrawn four
  times a second on stderr (rich's `Live`, never redirecting ``sys.stdout``: linkopt's consoles write
  through it), that says what is done, how much of it, the time spent and the time left, fitted to the
  terminal's width (the bar, then the details, are dropped before the words that say what it is);
- ``lines``: piped, or ``--verbose``: a plain line on stderr once the step has run 2 s, then every 5 s
  (`Task.line` forces one: the optimizer's line per iteration);
- ``off``: ``--quiet``, or ``--json`` without ``--verbose``.

The library reports progress through plain callbacks ``progress(done, total, stage)``
(`Task.callback`); nothing below the CLI prints.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from typing import Iterator

from rich.text import Text

from .render import NORMAL, QUIET, VERBOSE, duration, err

__all__ = ["Task", "task", "progress_mode", "FIRST_LINE", "EVERY"]

#: piped: the first line after this many seconds, then one every `EVERY` seconds
FIRST_LINE, EVERY = 2.0, 5.0
_BAR = 16


def progress_mode(level: int, as_json: bool = False) -> str:
    """``"live"``, ``"lines"`` or ``"off"`` (module docstring)."""
    if level <= QUIET or (as_json and level < VERBOSE):
        return "off"
    if level >= VERBOSE or not err.is_terminal:
        return "lines"
    return "live"


def _eta_text(seconds: float | None, bound: str = "") -> str:
    return "" if seconds is None else f"ETA {bound + ' ' if bound else ''}{duration(max(0.0, seconds))}"


class _Line:
    """The live line: its text rebuilt at every refresh, fitted to the terminal's width."""

    def __init__(self, task: "Task"):
        self.task = task

    def __rich_console__(self, console, options):
        yield self.task.live_text(options.max_width)


class Task:
    """One long step (module docstring). ``title``: what is being done ("check five_bar"); ``total``:
    how many ``unit`` s it has (None: unknown)."""

    def __init__(self, title: str, total: int | None = None, unit: str = "", mode: str = "lines"):
        self.title, self.total, self.unit, self.mode = title, total, unit, mode
        self.done, self.stage, self.detail, self.eta, self.eta_bound = 0, "", "", None, ""
        self.t0 = self._last = time.monotonic()
        self._base = (self.t0, 0)  # where the current stage's rate is measured from
        self._lined = False
        self._live = None
        if mode == "live":
            from rich.live import Live  # ≈5 ms of start-up: only for a live line

            self._live = Live(_Line(self), console=err, refresh_per_second=4, transient=True,
                              redirect_stdout=False, redirect_stderr=False)
            self._live.start()

    # ------------------------------------------------------------------ reporting
    def update(self, done: int | None = None, total: int | None = None, stage: str | None = None,
               detail: str | None = None, eta: float | None = None, eta_bound: str = "") -> None:
        """Record progress (any of the fields); piped, a line if one is due. ``eta``: the caller's time left
        (else the rate's), ``eta_bound`` how to read it ("≤": at most, "≈": about)."""
        if (stage is not None and stage != self.stage) or (total is not None and total != self.total):
            self._base = (time.monotonic(), 0 if done is None else int(done))
        if done is not None:
            self.done = int(done)
        if total is not None:
            self.total = int(total)
        if stage is not None:
            self.stage = stage
        if detail is not None:
            self.detail = detail
        self.eta, self.eta_bound = eta, eta_bound if eta is not None else ""
        if self.mode == "lines":
            now = time.monotonic()
            if now - self._last >= (EVERY if self._lined else FIRST_LINE):
                self.line()

    def callback(self, done: int, total: int, stage: str = "") -> None:
        """The library's ``progress(done, total, stage)``."""
        self.update(done, total, stage)

    def line(self, text: str | None = None) -> None:
        """A plain line on stderr now (``lines`` mode; a live line prints it above itself)."""
        if self.mode == "off":
            return
        self._last, self._lined = time.monotonic(), True
        err.print(text if text is not None else self.plain_text(), highlight=False, markup=False, soft_wrap=True)

    def restart(self, title: str, total: int | None = None, unit: str = "", stage: str = "") -> None:
        """A new step in the same line (the certificate after the optimizer): its own clock and counts."""
        self.title, self.unit, self.detail = title, unit, ""
        self.t0 = time.monotonic()
        self._base = (self.t0, 0)
        self.update(0, total, stage)

    def close(self) -> None:
        if self._live is not None:
            live, self._live = self._live, None
            live.stop()

    # ------------------------------------------------------------------ wording
    def elapsed(self) -> float:
        return time.monotonic() - self.t0

    def time_left(self) -> float | None:
        """The caller's ETA, else the current stage's rate applied to what is left (after 1 s and a unit)."""
        if self.eta is not None:
            return self.eta
        t_base, done_base = self._base
        spent, done = time.monotonic() - t_base, self.done - done_base
        if not self.total or done <= 0 or spent < 1.0:
            return None
        return spent / done * (self.total - self.done)

    def _count(self) -> str:
        if self.total:
            return f"{self.done}/{self.total}{' ' + self.unit if self.unit else ''}"
        return f"{self.done} {self.unit}".strip() if self.done else ""

    def plain_text(self) -> str:
        """``title: stage 12/40 cells, 10 s, ETA 25 s; detail``."""
        head = f"{self.title}: " + " ".join(p for p in (self.stage, self._count()) if p)
        times = ", ".join(p for p in (duration(self.elapsed()), _eta_text(self.time_left(), self.eta_bound)) if p)
        return head + (f", {times}" if times else "") + (f"; {self.detail}" if self.detail else "")

    def live_text(self, width: int) -> Text:
        """The live line within ``width`` columns: what it is and how far first, then the time left and the
        bar as room allows; the details on the same line if they fit, else on a second line."""
        head = f"{self.title}: " + " ".join(p for p in (self.stage, self._count()) if p)
        eta = _eta_text(self.time_left(), self.eta_bound)
        clock = duration(self.elapsed())
        bar = ""
        if self.total:
            filled = int(round(_BAR * min(1.0, self.done / self.total)))
            bar = "━" * filled + "╺" + "─" * max(0, _BAR - filled - 1) if filled < _BAR else "━" * _BAR
        room = width - 1
        for parts in ((head, bar, clock, eta), (head, clock, eta), (head, eta), (head,)):
            first = "  ".join(p for p in parts if p)
            if len(first) <= room:
                break
        else:
            first = head[: max(1, room - 1)] + "…"
        detail = self.detail if len(self.detail) + 2 <= room else self.detail[: max(1, room - 3)] + "…"
        one_line = f"{first}  {detail}" if detail else first
        line = Text(one_line if len(one_line) <= room else f"{first}\n  {detail}")
        if bar and bar in first:
            i = first.index(bar)
            line.stylize("cyan", i, i + len(bar))
        line.stylize("bold", 0, len(self.title) + 1)
        return line


@contextmanager
def task(title: str, total: int | None = None, unit: str = "", *, level: int = NORMAL,
         as_json: bool = False) -> Iterator[Task]:
    """A `Task` for the duration of a block; its live line is gone once the block ends (also on Ctrl-C)."""
    t = Task(title, total, unit, progress_mode(level, as_json))
    try:
        yield t
    finally:
        t.close()
