r"""``linkopt check`` as a library call: is every target reachable, away from singularities?

`check_design` evaluates a design (every term of f_design, `linkopt.analysis.evaluate_design`),
optionally sweeps an N^d grid of the target box by continuation (`linkopt.analysis.dense_check`),
computes what each term adds for a check (`Term.detail`: the reach diagnosis of unreached
targets, the singular points nearest the flagged samples), and, when asked, certifies the design
at its fabrication tolerance (`linkopt.analysis.certify`, the copies judged in worker processes).
The `CheckReport` holds all of it, with the verdict: the design passes when every term passes, the
dense sweep (if any) passes and the certificate (if any) holds; ``verdict`` says why not, in
sentences (the terms', the dense sweep's, the certificate's), ``warnings`` what to watch.

The report's JSON document (file units) is `linkopt.io.check_document`'s.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field, replace
from typing import Callable

from ..analysis import (
    Certificate,
    CheckContext,
    CopyJudge,
    DenseResult,
    DesignEvaluation,
    certify,
    dense_check,
    describe_certificate,
    design_thresholds,
    evaluate_design,
)
from ..model import Mechanism, Tolerance, point_text
from ..optimize import Evaluator, WorkerPool
from ..runconfig import RunConfig

__all__ = ["CheckReport", "check_design", "dense_verdict"]

#: ``progress(done, total, stage)``
Progress = Callable[[int, int, str], None]


@dataclass
class CheckReport:
    """What `check_design` found (module docstring). ``context``: the evaluation, the dense sweep and the
    terms' details, as the terms read them for their sentences and documents."""

    mech: Mechanism
    config: RunConfig
    context: CheckContext
    certificate: Certificate | None = None
    verdict: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    @property
    def ev(self) -> DesignEvaluation:
        return self.context.ev

    @property
    def dense(self) -> DenseResult | None:
        return self.context.dense

    @property
    def ok(self) -> bool:
        """Every term passes, the dense sweep too, and the certificate holds (where there are ones)."""
        return self.context.passes and (self.certificate is None or self.certificate.ok)


def check_design(mech: Mechanism, config: RunConfig, *, dense: int | DenseResult | None = None,
                 tolerance: Tolerance | bool | None = None, workers: int | None = None,
                 progress: Progress | None = None, on_certify: Callable[[int], None] | None = None,
                 evaluation: DesignEvaluation | None = None) -> CheckReport:
    """Check ``mech`` under ``config`` (module docstring).

    ``dense``: also sweep a ``dense``^d grid of the target box (or the `DenseResult` of one already made).
    ``evaluation``: the design's evaluation if already made (under ``config``). ``tolerance``: certify the design at its
    file's tolerance (True) or at this one (a `Tolerance`, SI), with ``robustness.trials`` copies in
    ``workers`` processes (None or 0: one per core; the result does not depend on it).
    ``progress(done, total, stage)``: the samples, the sweep, "locating singular points" (the terms'
    details), then the copies judged; ``on_certify(trials)`` is told before the certificate starts.
    `ParameterError` (``position``, ``trials``) for a tolerance the certificate cannot use, or no
    tolerance to certify."""
    if isinstance(tolerance, Tolerance):
        mech = replace(mech, tolerance=tolerance)
    th = design_thresholds(mech, config) if evaluation is None else evaluation.thresholds
    ev = evaluate_design(mech, config, thresholds=th, progress=progress) if evaluation is None else evaluation
    dn = dense if isinstance(dense, DenseResult) or not dense else dense_check(mech, th.alpha_minus, dense,
                                                                               progress=progress)
    if progress is not None:
        progress(0, 0, "locating singular points")
    details = {term.name: term.detail(mech, ev) for term in ev.objective}
    dense_details = {} if dn is None else {term.name: term.dense_detail(mech, ev, dn) for term in ev.objective}
    ctx = CheckContext(mech, ev, dn, details, False, dense_details)
    ctx.passes = bool(ev.passes and (dn is None or (dn.passes and all(t.dense_passes(ctx) for t in ev.objective))))
    rep = CheckReport(mech, config, ctx)
    rep.verdict = [line for term in ev.objective for line in term.verdict(ctx)]
    if dn is not None and not dn.passes:
        rep.verdict.append(dense_verdict(mech, dn))
    rep.warnings = [w for term in ev.objective for w in term.warnings(ctx)]
    if tolerance:
        if on_certify is not None:
            on_certify(int(config.robustness.trials))
        rep.certificate = _certified(mech, config, th, workers, progress, ev)
        if not rep.certificate.ok:
            rep.verdict.append(f"at its tolerance, {describe_certificate(rep.certificate, mech)}")
    return rep


def dense_verdict(mech: Mechanism, dense: DenseResult) -> str:
    """The sentence of a dense sweep that fails."""
    parts = []
    if dense.unreachable:
        parts.append(f"{dense.unreachable} cells unreachable")
    if dense.over_alpha:
        parts.append(f"{dense.over_alpha} cells with f_sing > α− (max {dense.max_f_sing:.4g})")
    if dense.two_way_failures:
        parts.append(f"{dense.two_way_failures} cells where FK of the BK motors does not return the same pose")
    return (f"dense check ({dense.n}^{len(mech.end_effector)} cells): " + ", ".join(parts)
            + f"; e.g. at {point_text(mech, dense.worst_point)}")


def _certified(mech: Mechanism, config: RunConfig, th, workers: int | None, progress, ev) -> Certificate:
    """The certificate, its copies judged in ``workers`` processes (Ctrl-C: the workers are killed at once)."""
    judge = CopyJudge.of(mech, config, th, ev)
    n_workers = workers or os.cpu_count() or 1
    rc = config.robustness
    # the copies' pool, started only if it pays for them (its first copy, judged here, is timed)
    pool = WorkerPool(min(n_workers, int(rc.trials)))
    copies = Evaluator(judge, 1, pool=pool, expected=int(rc.trials) * (1 + int(rc.margin_steps)))
    interrupted = True
    try:
        cert = certify(mech, config, thresholds=th, judge=judge, mapper=copies.map, batch=2 * n_workers,
                       progress=progress)
        interrupted = False
    except BaseException as e:
        interrupted = not isinstance(e, ValueError)  # a ParameterError: the workers may end normally
        raise
    finally:
        copies.close(cancel=interrupted)
        pool.close(cancel=interrupted)
    return cert
