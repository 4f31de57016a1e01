"""Wording of loader messages: YAML paths, how a value is described, "did you mean" hints."""

from __future__ import annotations

import difflib
from typing import Iterable

__all__ = [
    "join_path",
    "describe",
    "suggest",
    "unknown",
    "count_noun",
]


def join_path(path: str, sub) -> str:
    """``path`` extended by a mapping key (``a.b``) or a list index (``a[1]``)."""
    if isinstance(sub, int) and not isinstance(sub, bool):
        return f"{path}[{sub}]"
    return f"{path}.{sub}" if path else str(sub)


def describe(v) -> str:
    if isinstance(v, dict):
        return "a mapping"
    if isinstance(v, list):
        return f"a list of {len(v)}" if v else "an empty list"
    if v is None:
        return "nothing"
    if isinstance(v, int) and not isinstance(v, bool) and abs(v) >= 10**30:
        return "a number too large to use"
    r = repr(v)
    return r if len(r) <= 60 else r[:57] + "..."


def suggest(word, options: Iterable) -> str | None:
    """The option ``word`` was probably meant to be, if any."""
    word, options = str(word), [str(o) for o in options]
    for o in options:  # swapped letters or another case: the likeliest slip
        if sorted(o.lower()) == sorted(word.lower()):
            return o
    hint = difflib.get_close_matches(word, options, n=1, cutoff=0.6)
    return hint[0] if hint else None


def unknown(what: str, v, options: Iterable) -> str:
    """``unknown key 'axsi'; did you mean 'axis'?`` (or the list of options)."""
    options = [str(o) for o in options]
    hint = suggest(v, options)
    msg = f"unknown {what} {v!r}"
    if hint:
        return msg + f"; did you mean {hint!r}?"
    return msg + (f"; expected one of: {', '.join(options)}" if options else "")


def count_noun(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"
