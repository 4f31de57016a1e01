"""``linkopt new``: a commented mechanism file to start from, made from a shipped example."""

from __future__ import annotations

import json
import re
from pathlib import Path

import typer

from .app import _guard, app, flag_error
from .outputs import check_output, write_output
from .render import out

__all__ = ["new", "template_text"]

_HEADER = """\
# {file}: a linkopt mechanism, made from the shipped example {example} (`linkopt new {name} --from {example}`).
# Edit it into your own design, block by block (lengths and angles in the units below):
#   bodies:       the moving bodies and the ground (the one named by `ground:`)
#   joints:       each joint's type, the two bodies it joins, where it is (`at`) and its axis
#   motors:       a joint with `motor: {{range: [lo, hi]}}` is driven (a revolute's angle, a prismatic's displacement)
#   end_effector: the variables you want to control, each with the range of targets it must reach
#   design:       the parameters the optimizer may change, their bounds and which coordinates they move
# The format, key by key: `linkopt docs format` (docs/mechanism-format.md). Look at it with `linkopt info {file}`, check it with
# `linkopt check {file}`, improve it with `linkopt optimize {file}`.
"""

_NAME_LINE = re.compile(r"^name:.*$", re.M)
#: the description: its key line and the indented (or blank) lines of its block after it
_DESCRIPTION = re.compile(r"^description:.*\n(?:(?:[ \t]+.*)?\n)*", re.M)
_PLAIN = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.-]*")


def _example_mechanisms() -> dict[str, Path]:
    """The shipped example mechanisms (package data in any install), name (file stem) → path."""
    from ..io import list_examples
    return {e.name: e.path for e in list_examples() if e.kind == "mechanisms"}


def template_text(example_text: str, name: str, example: str, file: str) -> str:
    """The example's text with a header comment, its ``name:`` set to ``name`` and its description
    replaced; everything else (comments included) as it was."""
    value = name if _PLAIN.fullmatch(name) else json.dumps(name)
    text = _NAME_LINE.sub(lambda _: f"name: {value}", example_text, count=1)
    description = (f"description: >\n  {name}: made from the {example} example; say here what it is and what "
                   "it must do.\n")
    if _DESCRIPTION.search(text):
        text = _DESCRIPTION.sub(lambda _: description, text, count=1)
    else:
        text = _NAME_LINE.sub(lambda m: m.group(0) + "\n" + description.rstrip("\n"), text, count=1)
    return _HEADER.format(file=file, name=name, example=example) + text


@app.command(epilog="Example:\n\n- `linkopt new my_linkage --from five_bar` (writes my_linkage.yaml)")
@_guard(compiles=False)
def new(
    name: str = typer.Argument(..., help="The new mechanism's name; the file is NAME.yaml."),
    example: str = typer.Option("five_bar", "--from", help="The shipped example to start from (see the error for the list)."),
    folder: Path = typer.Option(Path("."), "--output", "-o", help="The folder to write NAME.yaml into (made if missing)."),
    force: bool = typer.Option(False, "--force", help="Overwrite an existing NAME.yaml."),
):
    """Start a mechanism file: write NAME.yaml, a commented copy of a shipped example (default five_bar)
    with its name set to NAME, a header saying what to edit (bodies, joints, motors, end effector, design)
    and pointing at the format (`linkopt docs format`). The example's comments are kept. Exit 0; 2 on an unknown
    example, a NAME with a folder in it, or an existing file without --force.
    """
    from ..io import parse_mechanism
    stem = re.sub(r"\.ya?ml$", "", name)
    if not stem or "/" in stem or "\\" in stem or any(c < " " for c in stem):
        raise flag_error(f"expected a name without folders or control characters, got {name!r}; name the folder "
                         "with -o DIR", "NAME")
    if stem.startswith("."):  # ".." or "." would write a hidden "...yaml"
        raise flag_error(f"expected a name, got {name!r}: a name starting with '.' makes a hidden file "
                         f"({stem}.yaml); to write into a folder, name it with -o DIR", "NAME")
    examples = _example_mechanisms()
    if example not in examples:
        raise flag_error(f"unknown example {example!r}; expected one of: {', '.join(examples) or 'none found'}",
                         "--from")
    path = Path(folder) / f"{stem}.yaml"
    check_output(path, "-o", example=f"{stem}.yaml")
    if path.exists() and not force:
        raise flag_error(f"{path} exists; add --force to overwrite it, or choose another NAME or -o DIR", "NAME")
    text = template_text(examples[example].read_text(encoding="utf-8"), stem, example, path.name)
    parse_mechanism(text, str(path))  # the template must load: a MechanismError here would be linkopt's bug
    write_output(path, text.encode("utf-8"), "-o")
    out.print(f"wrote {path} (from {example}); edit it, then `linkopt check {path}`", soft_wrap=True, highlight=False,
              markup=False)
