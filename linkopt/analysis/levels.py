r"""The certificate's levels (`linkopt.analysis.robustness`): rate(D) ≥ required, decided from as few copies as can decide it.

A level D judges copies i = 0 … n−1 of the design at position tolerance D (R1, R2) until the count
settles its verdict: with P passed and Q failed so far and need = ⌈required·n⌉,

    holds  once P ≥ need,      fails  once Q > n − need.                                         (LV1)

Exact stop. The next batch is at most min(batch, need − P, n − need + 1 − Q) copies, the fewest that
can settle (LV1) first, so no copy past the deciding one is judged: the copies a level judges, and so
everything that follows from them, are the same whatever the batch or the number of workers.

Order. rate(D) counts every copy whatever the order in which they are judged, so the order changes
only how many copies are judged before (LV1) settles, never the verdict. A level judges first the
copies most likely to fail there, by what is known of each at the level D' nearest D already judged
(the larger D' on a tie): a copy that failed there first, then the largest usage there (its
`DesignEvaluation.headroom`, < 1 when it passes), then the lower index. At the tolerance every copy
is judged (the certificate reports each), in index order.

Warm starts across levels. Copy i at D and at D' differ by (D − D')·u_i (R1; the tilts are the
same at every level), so its samples at D start from its own at D' (`linkopt.analysis.warm`) where
|D − D'| < D, the nominal design's distance, and from the nominal's otherwise; D' is the last level
that judged copy i (each copy keeps only those starts; in the bisection it is one of the nearest). The copies' starts
are kept only while they fit in `KEEP_BYTES` (the nominal's size × copies); past that, every copy
starts from the nominal's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from typing import Callable

__all__ = ["needed", "LevelHistory", "level_holds", "margin_search", "KEEP_BYTES"]

#: the most memory (bytes) the copies' own warm starts may take (the Stewart platform's 200 copies of
#: its 729 samples: 270 MB)
KEEP_BYTES = 512 * 2 ** 20

#: ``progress(done, total, stage)``
Progress = Callable[[int, int, str], None]


def needed(required: float, n: int) -> int:
    """need = ⌈required·n⌉ of (LV1) (at most n)."""
    return min(n, math.ceil(required * n - 1e-9))


@dataclass
class LevelHistory:
    """What each copy did at the levels judged so far: its verdicts (their starts only if ``keep``)."""

    keep: bool = False
    seen: dict[int, list] = field(default_factory=dict)  # copy index → its verdicts, in the order judged

    def record(self, verdicts) -> None:
        for v in verdicts:
            past = self.seen.setdefault(v.index, [])
            if past and past[-1].starts is not None:  # one level of starts per copy: the last one's
                past[-1] = replace(past[-1], starts=None)
            past.append(v if self.keep else replace(v, starts=None))

    def nearest(self, index: int, position: float):
        """The copy's verdict at the judged level nearest ``position`` (the larger on a tie), or None."""
        past = self.seen.get(index)
        if not past:
            return None
        return min(reversed(past), key=lambda v: (abs(v.position - position), -v.position))

    def order(self, n: int, position: float) -> list[int]:
        """The copies, those most likely to fail at ``position`` first (module docstring)."""
        def key(i):
            v = self.nearest(i, position)
            return (0, 0.0, i) if v is None else (int(v.passes), -_finite(v.usage), i)
        return sorted(range(n), key=key)

    def task(self, index: int, position: float) -> tuple:
        """The judge's task of copy ``index`` at ``position``: with its own starts where they are nearer than the nominal's."""
        v = next((v for v in reversed(self.seen.get(index, ())) if v.starts is not None), None)
        starts = None if v is None or abs(v.position - position) >= position else v.starts
        return index, position, starts, self.keep


def _finite(x: float) -> float:
    return 1e300 if not math.isfinite(x) else float(x)


def mapped(mapper, tasks: list[tuple], progress: Progress | None, offset: int, total: int, stage: str):
    """``mapper(tasks)``, telling ``progress`` the copies judged (from ``offset`` of ``total``)."""
    if progress is None:
        return mapper(tasks)
    return mapper(tasks, done=lambda k: progress(offset + k, total, stage))


def level_holds(mapper, history: LevelHistory, n: int, required: float, position: float, batch: int,
                progress: Progress | None = None, stage: str = "") -> bool:
    """rate(position) ≥ required by (LV1), the copies in `LevelHistory.order`, stopping exactly where the count settles it."""
    need, passed, failed, k = needed(required, n), 0, 0, 0
    order = history.order(n, position)
    while passed < need and failed <= n - need:
        size = min(batch, need - passed, n - need + 1 - failed)
        verdicts = mapped(mapper, [history.task(i, position) for i in order[k:k + size]], progress, k, n, stage)
        history.record(verdicts)
        k += size
        passed += sum(v.passes for v in verdicts)
        failed += sum(not v.passes for v in verdicts)
    return passed >= need


def margin_search(mapper, history: LevelHistory, n: int, required: float, t: float, holds_at_t: bool | None,
                  steps: int, batch: int, progress: Progress | None = None) -> tuple[float, list[tuple[float, bool]]]:
    """The bisection of `linkopt.analysis.robustness`: (margin, the levels tried)."""
    if holds_at_t is None:
        holds_at_t = level_holds(mapper, history, n, required, t, batch, progress, "margin level 0")
    levels = [(t, bool(holds_at_t))]
    lo, hi = (t, math.inf) if holds_at_t else (0.0, t)
    for step in range(steps):
        d = 2 * lo if math.isinf(hi) else 0.5 * (lo + hi)
        holds = level_holds(mapper, history, n, required, d, batch, progress, f"margin level {step + 1}/{steps}")
        levels.append((d, holds))
        lo, hi = (d, hi) if holds else (lo, d)
    return lo, levels
