"""The command line (typer, rich): the only layer that prints, exits or names a flag.

`app` holds the typer app; each command lives in its own module (`app.COMMANDS`), imported when the
app's commands are first read (in that order, the order of ``linkopt --help``); the console script
`main` imports only the command it runs.
"""

from .app import app, main

__all__ = [
    "app",
    "main",
]
