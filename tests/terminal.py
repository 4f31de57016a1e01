"""Run ``python -m linkopt ...`` in a pseudo-terminal, as a person at a terminal would (not a pipe).

`run_in_terminal` forks the command onto a new pty (80 × 24 unless told), reads everything it draws,
can type Ctrl-C into the terminal (the line discipline sends SIGINT to the foreground process group,
the workers included, exactly as a keyboard does) and kills the whole group if it does not end in time,
so a hang fails the test instead of the suite. `screen_text` strips the escape codes a live display
writes, keeping what a person reads.
"""

from __future__ import annotations

import fcntl
import os
import pty
import re
import select
import signal
import struct
import sys
import termios
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import linkopt

SRC = Path(linkopt.__file__).resolve().parents[1]  # the code under test
_ANSI = re.compile(r"\x1b\[[0-9;?]*[ -/]*[@-~]|\x1b\][^\x07]*\x07|\x1b[()][0-9A-Za-z]|\x1b[=>]")


def screen_text(raw: str) -> str:
    """``raw`` terminal output without escape codes, carriage returns as line breaks."""
    return _ANSI.sub("", raw).replace("\r\n", "\n").replace("\r", "\n")


@dataclass
class TerminalRun:
    code: int | None  # exit status (negative: killed by that signal); None: it hung and was killed
    raw: str
    seconds: float
    pid: int
    events: list[tuple[float, str]] = field(default_factory=list)

    @property
    def text(self) -> str:
        return screen_text(self.raw)


def _set_size(fd: int, rows: int, cols: int) -> None:
    fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))


def run_in_terminal(args: list[str], cwd: Path, timeout: float = 120.0, *, cols: int = 80, rows: int = 24,
                    env: dict | None = None,
                    interrupt: Callable[[str, float], bool] | None = None, interrupts: int = 1,
                    interrupt_gap: float = 1.0, on_pid: Callable[[int], None] | None = None) -> TerminalRun:
    """Run ``python -m linkopt *args`` in ``cwd`` on a fresh pty.

    ``interrupt(screen_so_far, seconds)``: once it returns True, Ctrl-C is typed ``interrupts`` times,
    ``interrupt_gap`` seconds apart. ``on_pid``: told the command's PID as soon as it starts."""
    environ = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "LINES", "NO_COLOR", "TERM")}
    environ.update({"PYTHONPATH": str(SRC), "TERM": "xterm-256color", **(env or {})})
    t0 = time.monotonic()
    pid, fd = pty.fork()
    if pid == 0:  # the child: a session leader whose controlling terminal is the pty
        try:
            os.chdir(cwd)
            _set_size(1, rows, cols)
            os.execve(sys.executable, [sys.executable, "-m", "linkopt", *map(str, args)], environ)
        except BaseException as e:  # noqa: BLE001 - the child must never return into the test runner
            os.write(2, f"cannot start the command: {e!r}\n".encode())
        finally:
            os._exit(127)
    if on_pid is not None:
        on_pid(pid)
    _set_size(fd, rows, cols)
    chunks: list[bytes] = []
    events: list[tuple[float, str]] = []
    sent, next_send, status = 0, None, None
    try:
        while True:
            now = time.monotonic() - t0
            if now > timeout:
                break
            ready, _, _ = select.select([fd], [], [], 0.05)
            if ready:
                try:
                    data = os.read(fd, 65536)
                except OSError:  # EIO: the child closed the terminal
                    data = b""
                if data:
                    chunks.append(data)
            done, st = os.waitpid(pid, os.WNOHANG)
            if done:
                status = st
                break
            if interrupt is not None and sent < interrupts:
                text = screen_text(b"".join(chunks).decode("utf-8", "replace"))
                if next_send is None and interrupt(text, now):
                    next_send = now
                if next_send is not None and now >= next_send:
                    os.write(fd, b"\x03")  # Ctrl-C, typed
                    events.append((now, "ctrl-c"))
                    sent += 1
                    next_send = now + interrupt_gap
        if status is not None:  # what it printed last
            end = time.monotonic() + 2
            while time.monotonic() < end:
                ready, _, _ = select.select([fd], [], [], 0.05)
                if not ready:
                    break
                try:
                    data = os.read(fd, 65536)
                except OSError:
                    break
                if not data:
                    break
                chunks.append(data)
    finally:
        if status is None:  # hung: kill its whole group
            try:
                os.killpg(pid, signal.SIGKILL)
            except OSError:
                pass
            os.waitpid(pid, 0)
        os.close(fd)
    code = None if status is None else os.waitstatus_to_exitcode(status)
    return TerminalRun(code, b"".join(chunks).decode("utf-8", "replace"), time.monotonic() - t0, pid, events)
