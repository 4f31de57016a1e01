"""A design as the optimizer keeps it, and in words: its flat record (checkpoint, history, ``optimize
--json``) and the sentences of a summary or a progress line, from the objective's terms (none named here).

A record holds ``objective``, ``f_design``, each term's share (by term name), ``passes``, each ranking
term's violation (by its `Term.violation` name: ``unreached``) and the terms' facts (``singular``,
``edge``, …); `design_record` builds one from a `ParticleResult`.
"""

from __future__ import annotations

from typing import Any, Mapping

from ..analysis import Term, Thresholds
from ..model import Mechanism

__all__ = ["design_record", "design_words", "standing_words", "parts_words", "design_warnings"]


def design_record(terms: tuple[Term, ...], r) -> dict:
    """A `ParticleResult` as a flat record (module docstring)."""
    names = [t.violation for t in terms if t.violation]
    return {"objective": r.objective, "f_design": r.f_design, **r.parts, "passes": r.passes,
            **dict(zip(names, r.violation)), **r.facts}


def design_words(terms: tuple[Term, ...], record: Mapping[str, Any], n_targets: int | None = None) -> str:
    """Whether a design passes and, if not, why: ``no: 3 of 9 targets out of reach; forward singularity in the box``."""
    if record.get("passes"):
        return "yes"
    why = [w for t in terms for w in t.failure_words(record, n_targets)]
    return "no" + (": " + "; ".join(why) if why else "")


def standing_words(terms: tuple[Term, ...], info: Mapping[str, Any]) -> str:
    """The best design so far as the optimizer ranks it: passing first, then the ranking terms' standing (fewer
    targets out of reach), then the lower objective (`linkopt.optimize.problem` (O3)), so that what it shows
    only falls: ``best fails: 2/9 targets unreached, objective 4.12``. ``info``: an iteration's callback dict."""
    if info.get("best_passes"):
        return f"best passes, objective {info['best_objective']:.4g}"
    standing = "".join(t.progress_words(info) for t in terms)
    return f"best fails: {standing}objective {info['best_objective']:.4g}"


def parts_words(terms: tuple[Term, ...], info: Mapping[str, Any]) -> str:
    """``f_design 4.12: reach 0.0038, singular 4.11`` of an iteration's best design."""
    return f"f_design {info['best_f_design']:.4g}: " + ", ".join(f"{t.label} {info[f'best_{t.name}']:.3g}"
                                                               for t in terms)


def design_warnings(terms: tuple[Term, ...], mech: Mechanism, record: Mapping[str, Any],
                    thresholds: Thresholds) -> list[str]:
    """What to watch in a design that passes (its terms' `Term.design_warnings`)."""
    return [w for t in terms for w in t.design_warnings(mech, record, thresholds)]
