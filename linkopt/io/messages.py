"""Wording of loader messages: YAML paths, how a value is described, "did you mean" hints.

Every rendering of a value read from a file is bounded (`short_repr`): a value may be a
huge list or an alias-shared structure, and an error path must never render it whole.
"""

from __future__ import annotations

import difflib
from typing import Iterable

__all__ = [
    "join_path",
    "describe",
    "suggest",
    "unknown",
    "count_noun",
    "short_repr",
]

_LIMIT = 60  # characters of a value shown in a message
_WORD_LIMIT = 200  # longer words get no "did you mean" hint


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
    return short_repr(v)


def short_repr(v, limit: int = _LIMIT) -> str:
    """``repr(v)``, cut to ``limit`` characters (``...`` at the end), never rendering more
    than about ``limit`` characters of ``v`` however large or deeply shared it is."""
    out: list[str] = []
    _bounded(v, out, limit + 1)
    r = "".join(out)
    return r if len(r) <= limit else r[: limit - 3] + "..."


def _bounded(v, out: list[str], budget: int) -> int:
    """Append pieces of ``repr(v)`` to ``out`` until ``budget`` characters; the budget left."""
    if budget <= 0:
        return 0
    if isinstance(v, (list, tuple, dict)):
        opening, closing = ("{", "}") if isinstance(v, dict) else ("[", "]") if isinstance(v, list) else ("(", ")")
        out.append(opening)
        budget -= 1
        items = v.items() if isinstance(v, dict) else v
        for i, item in enumerate(items):
            if budget <= 0:
                return 0
            if i:
                out.append(", ")
                budget -= 2
            if isinstance(v, dict):
                budget = _bounded(item[0], out, budget)
                out.append(": ")
                budget = _bounded(item[1], out, budget - 2)
            else:
                budget = _bounded(item, out, budget)
        if isinstance(v, tuple) and len(v) == 1:
            out.append(",")
            budget -= 1
        out.append(closing)
        return budget - 1
    if isinstance(v, str) and len(v) > budget:
        v = v[:budget]  # the repr of a prefix: enough to show, never the whole text
    r = repr(v)[: budget + 1]
    out.append(r)
    return budget - len(r)


def suggest(word, options: Iterable) -> str | None:
    """The option ``word`` was probably meant to be, if any."""
    if not isinstance(word, (str, int, float)) or len(str(word)) > _WORD_LIMIT:
        return None  # a structure or a long text: nothing it was meant to be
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
    msg = f"unknown {what} {short_repr(v, 80)}"
    if hint:
        return msg + f"; did you mean {hint!r}?"
    return msg + (f"; expected one of: {', '.join(options)}" if options else "")


def count_noun(n: int, noun: str) -> str:
    return f"{n} {noun}{'' if n == 1 else 's'}"
