"""The command line (typer, rich): the only layer that prints, exits or names a flag."""

from .app import app, main

__all__ = [
    "app",
    "main",
]
