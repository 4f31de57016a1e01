"""The command line: ``linkopt solve | check | optimize | plot | bench | examples`` (one module per command).

The only layer that prints or exits. Exit status (spec): 0 done / passes,
1 the design fails or a solve could not be completed, 2 bad input or usage,
130 interrupted.

Start-up (issue 25): a command module imports typer, rich and the standard library at its top, and the
layers below (numpy, the kernels, yaml …) inside its command, when it runs. The command modules load
when the commands are first asked for (`_LazyCommands`); the console script (`main`) loads only the one
named on its command line, so ``linkopt solve`` does not import the optimizer's or the maps' modules.
"""

from __future__ import annotations

import atexit
import functools
import importlib
import os
import signal
import sys
import threading
from contextlib import contextmanager, suppress

import typer

from ..version import __version__
from ..errors import MechanismError, ParameterError, is_interrupt
from .compiled import ensure_compiled
from .render import err, print_error

__all__ = ["app", "main", "EXIT_FAIL", "EXIT_USAGE", "EXIT_INTERRUPT", "flag_error", "parsed", "assigned",
           "StopSignals", "ignore_stops"]

#: command name -> the module that defines it, in the order of ``linkopt --help``
COMMANDS = {"solve": "solve", "optimize": "optimize", "check": "check", "plot": "plot", "bench": "bench",
            "trace": "trace", "export": "export", "import": "import_", "info": "info", "new": "new",
            "examples": "examples", "docs": "docs"}


class _LazyCommands(typer.Typer):
    """A typer app whose command modules are imported when its commands are first read (building the click
    group, `typer.main.get_command`), each registering itself there, in the order of `COMMANDS`. `load`
    imports only some (the console script: the one it runs)."""

    def __init__(self, *args, **kwargs):
        self._loaded = False  # before typer's __init__ assigns registered_commands
        super().__init__(*args, **kwargs)

    @property
    def registered_commands(self):
        if not self._loaded:
            self.load(COMMANDS)
        return self._commands

    @registered_commands.setter
    def registered_commands(self, value) -> None:
        self._commands = value

    def load(self, names) -> None:
        """Import the modules of the commands ``names`` (and no others, from here on)."""
        self._loaded = True
        for name in names:
            importlib.import_module(f"{__package__}.{COMMANDS[name]}")
        order = {f"{__package__}.{module}": i for i, module in enumerate(COMMANDS.values())}
        self._commands.sort(key=lambda c: order.get(getattr(c.callback, "__module__", ""), len(order)))


app = _LazyCommands(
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
    from ..io import parse_assignments
    try:
        return parse_assignments(text, names, what)
    except ValueError as e:
        raise flag_error(str(e), flag) from None


def assigned(text: str, names: list, what: str, flag: str, scale, current) -> np.ndarray:
    """SI target values: ``current`` with the ``NAME=V`` (file units) of ``text`` replacing theirs."""
    import numpy as np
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


def _say_in_handler(text: str) -> None:
    """A line from a signal handler. The handler runs between any two bytecodes of the main thread, also
    in the middle of a module's import (rich loads its Unicode width tables lazily): printing through rich
    then finds that module half-initialised and raises, which ended a stopped run with 1 instead of 130.
    So rich if it can, else the bytes straight to stderr; never an exception."""
    try:
        err.print(text, highlight=False, markup=False)
    except Exception:
        with suppress(OSError, ValueError):
            os.write(2, ("\n" + text + "\n").encode("utf-8", "replace"))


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
                _say_in_handler(self.message)
            raise KeyboardInterrupt
        if self.again and self.count == (2 if self._raise else 1):
            _say_in_handler(self.again)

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


def _named_command(argv: list[str]) -> str | None:
    """The command ``linkopt ARGV`` runs, if one alone will do: none for the app's own help or options, an
    unknown name (click lists the commands) or shell completion (it needs them all)."""
    if os.environ.get("_LINKOPT_COMPLETE") or not argv or argv[0].startswith("-"):
        return None
    return argv[0] if argv[0] in COMMANDS else None


def main() -> None:  # console script
    _PROCESS["cli"] = True
    try:
        name = _named_command(sys.argv[1:])
        if name is not None:
            app.load([name])
        command = typer.main.get_command(app)
        _without_flag_metavars(command)
        command()
    except KeyboardInterrupt:  # a Ctrl-C outside any command (while starting or exiting): not a traceback
        ignore_stops()
        _leave(EXIT_INTERRUPT)
    except SystemExit as e:  # how click ends every command
        ignore_stops()
        _leave(e.code)
    finally:  # the interpreter's exit is not interrupted either: a Ctrl-C there died by the signal (-2)
        ignore_stops()


def _leave(code) -> None:
    """End the process with ``code`` once its output is flushed and its exit handlers have run, without the
    interpreter's teardown of every module, which costs numba's ≈0.15–0.2 s of CPU after each command (the
    operating system frees the memory). Where anything else may still need the interpreter (another
    thread that is not a daemon, an exit message, an output that cannot be flushed), the ordinary exit."""
    if code is None:
        code = 0
    others = [t for t in threading.enumerate() if t is not threading.current_thread() and not t.daemon]
    if not isinstance(code, int) or others:
        raise SystemExit(code)
    try:
        for stream in (sys.stdout, sys.stderr):
            if stream is not None:
                stream.flush()
    except (OSError, ValueError):  # a closed pipe: Python's own exit reports it
        raise SystemExit(code) from None
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):  # what the exit handlers printed
        with suppress(OSError, ValueError, AttributeError):
            stream.flush()
    os._exit(code)
