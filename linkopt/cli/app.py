"""The command line: ``linkopt solve | check | optimize | plot | bench | examples`` (one module per command).

The only layer that prints or exits. Exit status (spec): 0 done / passes,
1 the design fails or a solve could not be completed, 2 bad input or usage,
130 interrupted.
"""

from __future__ import annotations

import functools

import numpy as np
import typer

from .. import __version__
from ..errors import MechanismError, ParameterError
from ..jit import is_interrupt
from ..io import parse_assignments
from .compiled import ensure_compiled
from .render import err, print_error

__all__ = ["app", "main", "EXIT_FAIL", "EXIT_USAGE", "EXIT_INTERRUPT", "flag_error", "parsed", "assigned"]

app = typer.Typer(
    add_completion=True,  # --install-completion / --show-completion (bash, zsh, fish, PowerShell)
    no_args_is_help=True,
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


def main() -> None:  # console script
    app()
