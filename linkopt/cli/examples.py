"""``linkopt examples``: list the shipped mechanisms, optimized designs and run configurations, or copy them."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.markup import escape
from rich.table import Table

from .app import _guard, app, flag_error
from .outputs import check_folder, check_output, write_output
from .render import err, out, print_json

__all__ = ["examples"]

_TITLES = {"mechanisms": "mechanisms", "optimized": "optimized designs (linkopt optimize's results; they pass)",
           "configs": "run configurations (-c NAME)"}


@app.command(epilog="Examples:\n\n- `linkopt examples`\n- `linkopt examples --copy .`")
@_guard(compiles=False)
def examples(
    copy: Optional[Path] = typer.Option(None, "--copy", metavar="DIR",
                                        help="Copy them into DIR: mechanisms as DIR/NAME.yaml, optimized designs as "
                                             "DIR/optimized/NAME.yaml, configurations as DIR/configs/NAME.yaml."),
    force: bool = typer.Option(False, "--force", help="With --copy: overwrite files already there."),
    as_json: bool = typer.Option(False, "--json", help="Print the list as JSON (kind, name, path, summary, copy_to)."),
):
    """List the examples installed with linkopt (mechanisms, their optimized designs, run configurations), or
    copy them with --copy DIR to start from.

    Every install has them (a wheel ships them as package data): `linkopt bench` uses them, and
    `-c NAME` / `--config NAME` (e.g. `-c five_bar_quick`) names a shipped configuration when no file
    NAME exists. --copy refuses (exit 2) to overwrite a file already in DIR unless --force; it
    writes nothing then.
    """
    from ..io import examples_dir, list_examples
    found = list_examples()
    if force and copy is None:
        raise flag_error("only applies with --copy DIR (copying the examples)", "--force")
    if copy is not None:
        _copy(found, copy, force, as_json)
        return
    if as_json:
        print_json([{"kind": e.kind, "name": e.name, "path": str(e.path), "summary": e.summary,
                     "copy_to": e.copy_to} for e in found])
        return
    for kind, title in _TITLES.items():
        t = Table(title=f"{title}: {escape(str(examples_dir(kind)))}", title_justify="left", header_style="bold")
        t.add_column("name", no_wrap=True)
        t.add_column("description")
        for e in found:
            if e.kind == kind:
                t.add_row(e.name, escape(e.summary))
        out.print(t)
    out.print("copy them to start from: linkopt examples --copy DIR", highlight=False)


def _copy(found, folder: Path, force: bool, as_json: bool) -> None:
    check_folder(folder, "--copy")  # a folder or one that can be made, writable, with space left
    pairs = [(e.path, folder / e.copy_to) for e in found]
    existing = [dst for _, dst in pairs if dst.exists()]
    for dst in existing:  # a device or FIFO among them is refused even with --force
        check_output(dst, "--copy", dst.name)
    if existing and not force:
        more = f" (and {len(existing) - 1} more)" if len(existing) > 1 else ""
        raise flag_error(f"{existing[0]} exists{more}; nothing was copied: add --force to overwrite, or name "
                         "another folder", "--copy")
    for src, dst in pairs:
        write_output(dst, src.read_bytes(), "--copy")
    if as_json:
        print_json([str(dst) for _, dst in pairs])
        return
    err.print(f"copied {len(pairs)} files into {folder}", highlight=False, markup=False)
    first = folder / "five_bar.yaml"
    if first.exists():
        err.print(f"try: linkopt check {first}  (fails: the initial design)  and  linkopt check "
                  f"{folder / 'optimized' / 'five_bar.yaml'}  (passes)", highlight=False, markup=False)
