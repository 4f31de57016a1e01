"""The command line: ``linkopt solve | check | optimize | plot | bench | examples`` (one module per command).

The only layer that prints or exits. Exit status (spec): 0 done / passes,
1 the design fails or a solve could not be completed, 2 bad input or usage,
130 interrupted.
"""

from __future__ import annotations

import functools
import signal
import sys
import threading
from contextlib import contextmanager, suppress

import numpy as np
import typer

from ..version import __version__
from ..errors import MechanismError, ParameterError
from ..jit import is_interrupt
from ..io import parse_assignments
from .compiled import ensure_compiled
from .render import err, print_error

__all__ = ["app", "main", "EXIT_FAIL", "EXIT_USAGE", "EXIT_INTERRUPT", "flag_error", "parsed", "assigned",
           "StopSignals", "ignore_stops"]

app = typer.Typer(
    add_completion=True,  # --install-completion / --show-completion (bash, zsh, fish, PowerShell)
    no_args_is_help=True,
    # docstrings as Markdown: rich reflows each paragraph to the terminal's width (a hard-wrapped line
    # would otherwise break into orphan words on an 80-column terminal), lists and `code` kept
    rich_markup_mode="markdown",
    context_settings={"help_option_names": ["-h", "--help"]},  # inherited by every command
    help="Singularity-aware design optimization of multi-motor linkages (Maloisel et al., RA-L 2021).",
)


def _print_version(value: bool) -> None:
    if value:
        typer.echo(f"linkopt {__version__}")
        raise typer.Exit()


@app.callback()
def _options(
    version: bool = typer.Option(False, "--version", callback=_print_version, is_eager=True,
                                 help="Print linkopt's version and exit."),
) -> None:
    """Singularity-aware design optimization of multi-motor linkages (Maloisel et al., RA-L 2021)."""

EXIT_FAIL, EXIT_USAGE, EXIT_INTERRUPT = 1, 2, 130


def flag_error(message: str, flag: str) -> MechanismError:
    """Bad input given with ``flag``: ``command line: FLAG: message``."""
    return MechanismError(message, file="command line", path=flag)


def _guard(fn=None, *, flags: dict[str, str] | None = None, compiles: bool = True):
    """Bad input → one message and exit 2; Ctrl-C → exit 130; never a traceback for those.

    ``flags``: library parameter → this command's flag, for a `ParameterError` (default ``--NAME``;
    ``""``: no flag). ``compiles``: the command runs the compiled kernels (compiled first, once,
    with a message: `ensure_compiled`)."""

    def decorate(fn):
        @functools.wraps(fn)
        def wrapper(*args, **kwargs):
            try:
                if compiles:
                    ensure_compiled()
                return fn(*args, **kwargs)
            except ParameterError as e:
                flag = (flags or {}).get(e.parameter, "--" + e.parameter.replace("_", "-"))
                print_error(flag_error(e.message, flag))
                raise typer.Exit(EXIT_USAGE)
            except MechanismError as e:
                print_error(e)
                raise typer.Exit(EXIT_USAGE)
            except (KeyboardInterrupt, SystemError) as e:  # SystemError: a Ctrl-C inside a compiled call
                if not is_interrupt(e):
                    raise
                ignore_stops()  # a second Ctrl-C must not escape as a traceback or a death by signal
                err.print("[yellow]interrupted[/]")
                raise typer.Exit(EXIT_INTERRUPT)

        return wrapper

    return decorate if fn is None else decorate(fn)


def parsed(text: str, names: list, what: str, flag: str) -> dict:
    """``NAME=V,...`` given with ``flag`` (`linkopt.io.parse_assignments`; its errors name the flag)."""
    try:
        return parse_assignments(text, names, what)
    except ValueError as e:
        raise flag_error(str(e), flag) from None


def assigned(text: str, names: list, what: str, flag: str, scale, current) -> np.ndarray:
    """SI target values: ``current`` with the ``NAME=V`` (file units) of ``text`` replacing theirs."""
    given = parsed(text, names, what, flag)
    target = np.array(current, dtype=float)
    for i, n in enumerate(names):
        if n in given:
            target[i] = given[n] / scale[i]
    return target


_STOPS = (signal.SIGINT, signal.SIGTERM)


_PROCESS = {"cli": False}  # True once `main` runs: this process is linkopt's command line, and ends with it


def ignore_stops() -> None:
    """From here to the exit, Ctrl-C and SIGTERM change nothing (the command is ending anyway). Only in
    linkopt's own process (`main`): a program that runs a command in-process keeps its handlers."""
    if _PROCESS["cli"] and threading.current_thread() is threading.main_thread():
        for s in _STOPS:
            with suppress(ValueError, OSError):
                signal.signal(s, signal.SIG_IGN)


class StopSignals:
    """Ctrl-C and SIGTERM for a command that must keep what it has (optimize): the first stops the work
    (KeyboardInterrupt, with ``message`` on stderr); later ones only say that it is stopping, so that the
    best design is still written and the exit status is 130 however many arrive and however slowly a
    busy machine handles the first. Within `held` (writing the design), a stop is noted, not raised:
    `stopped` says so afterwards. Main thread only; elsewhere nothing is installed."""

    def __init__(self, message: str | None, again: str | None):
        self.message, self.again = message, again
        self.count = 0
        self._raise = True

    def _handle(self, signum, frame):
        self.count += 1
        if self.count == 1 and self._raise:
            if self.message:
                err.print(self.message, highlight=False, markup=False)
            raise KeyboardInterrupt
        if self.again and self.count == (2 if self._raise else 1):
            err.print(self.again, highlight=False, markup=False)

    @property
    def stopped(self) -> bool:
        return self.count > 0

    @contextmanager
    def installed(self):
        if threading.current_thread() is not threading.main_thread():
            yield self
            return
        old = {s: signal.signal(s, self._handle) for s in _STOPS}
        try:
            yield self
        finally:
            if self.count and _PROCESS["cli"]:  # stopped: from here to the exit, more stops change nothing
                ignore_stops()
            else:
                for s, h in old.items():
                    signal.signal(s, signal.SIG_DFL if h is None else h)

    @contextmanager
    def held(self):
        """Stops noted, not raised, within the block."""
        raising, self._raise = self._raise, False
        try:
            yield
        finally:
            self._raise = raising and not self.count


def _without_flag_metavars(group) -> None:
    """No ``<bool>`` beside a flag in the help (typer ≥ 0.20 shows one; a flag takes no value)."""
    for cmd in [group, *getattr(group, "commands", {}).values()]:
        params = list(cmd.params)
        help_option = cmd.get_help_option(typer.Context(cmd))
        for p in params + ([help_option] if help_option is not None else []):
            if getattr(p, "is_flag", False) and p.metavar is None:
                p.metavar = ""


def main() -> None:  # console script
    _PROCESS["cli"] = True
    try:
        command = typer.main.get_command(app)
        _without_flag_metavars(command)
        command()
    except KeyboardInterrupt:  # a Ctrl-C outside any command (while starting or exiting): not a traceback
        ignore_stops()
        sys.exit(EXIT_INTERRUPT)
    finally:  # the interpreter's exit is not interrupted either: a Ctrl-C there died by the signal (-2)
        ignore_stops()
