"""The command line (typer, rich): the only layer that prints, exits or names a flag.

`app` holds the typer app; each command lives in its own module, imported here so it registers
(in this order, the order of ``linkopt --help``).
"""

# isort: off
from . import solve, optimize, check, plot, bench, trace, export, import_, info, new, examples, docs  # noqa: F401
# isort: on
from .app import app, main

__all__ = [
    "app",
    "main",
]
