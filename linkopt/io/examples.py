"""The examples shipped with linkopt: mechanisms, their optimized designs and run configurations.

A repository keeps them at its top level (``mechanisms/``, ``mechanisms/optimized/``,
``configs/``); a wheel installs the same files as package data under ``linkopt/examples/``
(pyproject.toml maps ``linkopt.examples.mechanisms`` → ``mechanisms`` and
``linkopt.examples.configs`` → ``configs``). `examples_dir` finds them through
`importlib.resources` in an installed package, else beside the package (a checkout, an
editable install), so ``bench``, Table I and ``--config NAME`` work in any install.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import yaml

__all__ = ["EXAMPLE_KINDS", "Example", "examples_dir", "shipped_example", "shipped_config", "list_examples",
           "DOCUMENTS", "document_path"]

#: kind → its folder in a checkout (the same under ``linkopt/examples/`` in a wheel) and where
#: ``linkopt examples --copy DIR`` puts it, relative to DIR
EXAMPLE_KINDS = {
    "mechanisms": ("mechanisms", ""),
    "optimized": ("mechanisms/optimized", "optimized"),
    "configs": ("configs", "configs"),
}

#: the documents shipped with linkopt (``linkopt docs NAME``): name → file under ``docs/``
DOCUMENTS = {"format": "mechanism-format.md"}


@dataclass(frozen=True)
class Example:
    """One shipped file: its kind, name (the file's stem), path, first sentence, and where a copy goes."""

    kind: str
    name: str
    path: Path
    summary: str
    copy_to: str  # relative to the folder of ``linkopt examples --copy``


def _shipped(folder: str) -> Path:
    package = Path(str(resources.files("linkopt")))
    installed = package / "examples" / folder
    return installed if installed.is_dir() else package.parent / folder


def examples_dir(kind: str = "mechanisms") -> Path:
    """The folder of the shipped ``kind`` (`EXAMPLE_KINDS`): the installed package data, else the
    repository's folder beside the package."""
    return _shipped(EXAMPLE_KINDS[kind][0])


def document_path(name: str) -> Path | None:
    """The shipped document ``name`` (`DOCUMENTS`: ``format`` is the mechanism-file format), None if unknown
    or missing."""
    if name not in DOCUMENTS:
        return None
    path = _shipped("docs") / DOCUMENTS[name]
    return path if path.is_file() else None


def _file_name(name: str) -> str:
    return name if name.endswith(".yaml") else f"{name}.yaml"


def shipped_example(name: str, kind: str = "mechanisms") -> Path | None:
    """The shipped ``kind`` file ``NAME`` or ``NAME.yaml``, or None when there is none."""
    if not name or os.sep in name or "/" in name:
        return None
    path = examples_dir(kind) / _file_name(name)
    try:
        return path if path.is_file() else None
    except OSError:  # a name too long to look up is no shipped example
        return None


def shipped_config(name: str | os.PathLike) -> Path | None:
    """A configuration given as a bare name (``five_bar_quick``, ``five_bar_quick.yaml``) that is not an
    existing file: the shipped configuration of that name, or None."""
    text = os.fspath(name)
    try:
        if Path(text).exists():
            return None
    except OSError:  # a name too long to look up: reading it will say so
        return None
    return shipped_example(text, "configs")


def _first_sentence(text: str) -> str:
    """Up to the first full stop outside parentheses that ends the text or precedes a space."""
    text = " ".join(text.split())
    depth = 0
    for i, c in enumerate(text):
        depth += (c == "(") - (c == ")")
        if c == "." and depth <= 0 and (i + 1 == len(text) or text[i + 1] == " "):
            return text[: i + 1]
    return text


def _summary(path: Path, kind: str) -> str:
    """A mechanism's first sentence of ``description``; a configuration's of its opening comment."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):  # pragma: no cover - shipped files are readable
        return ""
    if kind == "configs":
        lines = []
        for line in text.splitlines():
            if not line.startswith("#"):
                break
            lines.append(line.lstrip("#").strip())
        return _first_sentence(" ".join(lines))
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError:  # pragma: no cover - shipped files are valid
        return ""
    description = doc.get("description") if isinstance(doc, dict) else None
    return _first_sentence(str(description)) if description else ""


def list_examples() -> list[Example]:
    """Every shipped file, kind by kind (mechanisms, optimized designs, configurations), sorted by name."""
    found = []
    for kind, (_, dest) in EXAMPLE_KINDS.items():
        folder = examples_dir(kind)
        for path in sorted(folder.glob("*.yaml")) if folder.is_dir() else []:
            if path.name.endswith(".optimized.yaml"):  # what optimize wrote beside an example: the user's
                continue
            found.append(Example(kind, path.stem, path, _summary(path, kind),
                                 f"{dest}/{path.name}" if dest else path.name))
    return found
