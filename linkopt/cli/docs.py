"""``linkopt docs format``: the documents that ship with linkopt (the mechanism-file format), on the terminal."""

from __future__ import annotations

import sys

import typer

from ..errors import MechanismError
from .app import _guard, app
from .render import out

__all__ = ["docs"]


@app.command(epilog="Examples:\n\n- `linkopt docs format`\n- `linkopt docs format --path`\n"
                    "- `linkopt docs format > mechanism-format.md`")
@_guard(compiles=False)
def docs(
    name: str = typer.Argument("format", help="The document: format (the mechanism-file format, key by key)."),
    path: bool = typer.Option(False, "--path", help="Print where the document is instead of the document."),
):
    """Show a document that ships with linkopt: `format`, the mechanism-file format (every key, its units,
    limits and examples; docs/mechanism-format.md in the repository).

    On a terminal it is rendered (through a pager when it is longer than the screen); piped, the Markdown
    text is printed as it is.
    """
    from ..io import DOCUMENTS, document_path
    where = document_path(name)
    if where is None:
        known = ", ".join(DOCUMENTS)
        raise MechanismError(f"unknown document {name!r}; expected one of: {known}" if name not in DOCUMENTS
                             else f"the document {name!r} is missing from this install", file="command line")
    if path:
        out.print(str(where), highlight=False, markup=False, soft_wrap=True)
        return
    text = where.read_text(encoding="utf-8")
    if not out.is_terminal:
        sys.stdout.write(text)
        return
    from rich.markdown import Markdown

    with out.pager(styles=True):
        out.print(Markdown(text))
