"""Errors for bad input: they name the file, the YAML path and the line.

The CLI turns a `MechanismError` into one message and exit status 2; nothing
else in linkopt raises on user input. Numerical failures are results, not
exceptions (see `linkopt.solvers.SolveResult`).
"""

from __future__ import annotations

__all__ = ["MechanismError", "ParameterError", "is_interrupt"]


class MechanismError(ValueError):
    """Bad input: ``file:line: path: message``."""

    def __init__(self, message: str, *, file: str | None = None, path: str = "", line: int | None = None):
        self.file = file
        self.path = path
        self.line = line
        self.message = message
        super().__init__(str(self))

    def __str__(self) -> str:
        where = self.file or "<input>"
        if self.line is not None:
            where += f":{self.line}"
        return f"{where}: {self.path + ': ' if self.path else ''}{self.message}"


class ParameterError(MechanismError):
    """A bad value of a named parameter of a library function (``resolution``, ``slice``, ...).

    The library names the parameter, never a flag: the CLI maps ``parameter`` to its option
    (`MechanismError` with ``path="--flag"``).
    """

    def __init__(self, parameter: str, message: str):
        self.parameter = parameter
        super().__init__(message, path=parameter)


def is_interrupt(exc: BaseException) -> bool:
    """A Ctrl-C, also where it landed inside a compiled call: CPython then reports
    ``SystemError: … returned a result with an exception set`` with the KeyboardInterrupt as its
    cause (the kernel cannot raise it itself), and callers must treat that as the Ctrl-C it is.
    (Here, not in `linkopt.jit`, so that the CLI can tell without importing the compiler.)"""
    while exc is not None:
        if isinstance(exc, KeyboardInterrupt):
            return True
        if not isinstance(exc, SystemError):
            return False
        exc = exc.__cause__ or exc.__context__
    return False
