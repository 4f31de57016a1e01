r"""f_design as a sum of registered terms (paper eq. 6, §V), and what a term is.

    f_design(p) = Σ_τ f_τ(p),   ∂f_design/∂p |frozen = Σ_τ ∂f_τ/∂p |frozen                     (O4)

over the terms τ active for a design, in registration order (`TERMS`): the paper's two are the
mean f_BK at the IK samples (``reachability``, eq. 4: `linkopt.analysis.terms.reach`) and the mean
culled f_sing at the adversarial samples (``singularity``, eq. 5: `linkopt.analysis.terms.singularity`).
A design passes when every term passes.

A term is one `Term` object in its own module, registered with `register_term`. It gives

* its samples and its value (`Term.evaluate`, a `TermResult`), possibly started from an earlier
  term's samples (``needs``: the adversarial samples start from the IK samples);
* its partial gradient with its samples frozen (`Term.partial_gradient`, contributions summed in
  sample order; `FrozenDesign` holds the shared machinery: designs p ± h eᵢ and ds/dp at frozen motors);
* whether it ranks failing designs before F in the optimizer's feasibility-first order (O3):
  ``violation`` names its `TermResult.violation`, compared lexicographically in term order;
* what a check says (`Term.detail`, `Term.dense_detail` and `Term.dense_passes`, `Term.verdict`, `Term.document`, `Term.sample_document`,
  `Term.warnings`, `Term.columns`), what a failing copy's reasons are (`Term.reasons`,
  `Term.reason_document`), the share of its allowance a passing design uses (`Term.usage`, the margin
  of the robust objective, `linkopt.optimize.robust` (RB2)), and the words of a design's summary
  (`Term.failure_words`, `Term.progress_words`);
* its run-configuration block (``settings``: ``terms: {NAME: {...}}``, `check_term_settings`) and
  whether it applies at all (`Term.applies`: a term absent from a design costs nothing).

The history, the checkpoint, the reports and the command line iterate over the terms; none names one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator, Mapping

import numpy as np

from ..errors import ParameterError
from ..kinematics import State, evaluate, layout
from ..model import Mechanism
from ..runconfig import RunConfig
from ..solvers import sensitivity_matrix
from .thresholds import Thresholds

__all__ = ["Term", "TermResult", "TERMS", "register_term", "unregister_term", "active_terms",
           "check_term_settings", "EvaluationContext", "FrozenDesign", "CheckContext", "Setting", "Column"]


@dataclass
class TermResult:
    """What one term found on one design: ``value`` its share of f_design, ``passes``, ``samples``
    (its own, in target order; may be empty), ``violation`` (≥ 0, 0 when it passes; for a term
    that ranks, see `Term.violation`) and ``facts``: plain data the summaries keep (JSON-able)."""

    name: str
    value: float
    passes: bool
    samples: list = field(default_factory=list)
    violation: float = 0.0
    facts: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Setting:
    """One key of a term's run-configuration block: its default and range (low, low included, high,
    high included; None: unbounded)."""

    default: float
    low: float | None = None
    low_in: bool = True
    high: float | None = None
    high_in: bool = True

    def check(self, key: str, x) -> float:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise ParameterError(key, f"expected a number, got {x!r}")
        lo_ok = self.low is None or (x >= self.low if self.low_in else x > self.low)
        hi_ok = self.high is None or (x <= self.high if self.high_in else x < self.high)
        if not (lo_ok and hi_ok):
            raise ParameterError(key, f"expected {self.text()}, got {x:g}")
        return float(x)

    def text(self) -> str:
        """``a number ≥ 0``, ``a number in (0, 1]``, ``a number``."""
        if self.low is None and self.high is None:
            return "a number"
        if self.high is None:
            return f"a number {'≥' if self.low_in else '>'} {self.low:g}"
        if self.low is None:
            return f"a number {'≤' if self.high_in else '<'} {self.high:g}"
        return (f"a number in {'[' if self.low_in else '('}{self.low:g}, {self.high:g}"
                f"{']' if self.high_in else ')'}")


@dataclass(frozen=True)
class Column:
    """A column of check's table (one cell per target): ``cells`` are ``(text, mood)``, mood None,
    ``"good"``, ``"bad"`` or ``"warn"`` (the command line colours them)."""

    header: str
    cells: tuple[tuple[str, str | None], ...]
    right: bool = True


@dataclass
class EvaluationContext:
    """What a term's `Term.evaluate` reads: the design, its run configuration and thresholds, the
    target grid (k per dimension), a previous evaluation's warm start (or None), the results of the
    terms evaluated before it (by name), ``tell(k)``: k of its `Term.steps` done, and ``starts``: the
    nominal design's samples a perturbed copy's start from (`linkopt.analysis.warm`, or None)."""

    mech: Mechanism
    config: RunConfig
    thresholds: Thresholds
    targets: np.ndarray
    per_dimension: int
    warm: Any
    results: dict[str, TermResult]
    tell: Callable[[int], None]
    starts: Any = None


@dataclass
class CheckContext:
    """What a check found, for the terms' verdicts and documents: the evaluation, the dense sweep (or
    None), each term's `Term.detail` (by name) and whether the check passes so far (terms and dense)."""

    mech: Mechanism
    ev: Any  # DesignEvaluation
    dense: Any = None  # analysis.DenseCheck
    details: dict[str, Any] = field(default_factory=dict)
    passes: bool = False
    #: each term's `Term.dense_detail` (by name; empty without a dense sweep)
    dense_details: dict[str, Any] = field(default_factory=dict)

    def result(self, name: str) -> TermResult:
        return self.ev.terms[name]


class FrozenDesign:
    """The partial gradient's machinery (§V) at design p: the designs p ± hᵢ eᵢ and, at a state s with
    frozen motors a, ∂C/∂p by central differences of the constraint functions and

        ds/dp = −(JᵀJ)⁻¹ Jᵀ ∂C_FK/∂p                                         (IFT, as eq. 2)

    ``h``: the step (default 1e-6 × each parameter's bounds width), per file unit."""

    def __init__(self, mech: Mechanism, thresholds: Thresholds, h: float | None = None):
        n_p = len(mech.design)
        self.mech, self.thresholds = mech, thresholds
        p0 = mech.parameter_values
        width = np.diff(mech.parameter_bounds, axis=1)[:, 0]
        self.hs = (1e-6 * width) if h is None else np.full(n_p, h)
        self.plus = [mech.with_parameters(p0 + self.hs[i] * np.eye(n_p)[i]) for i in range(n_p)]
        self.minus = [mech.with_parameters(p0 - self.hs[i] * np.eye(n_p)[i]) for i in range(n_p)]

    @property
    def n(self) -> int:
        return len(self.hs)

    def constraint_derivative(self, kind: str, s: State, targets) -> np.ndarray:
        """∂C/∂p of system ``kind`` at ``s`` and ``targets`` (SI), ``(m, n_params)``: central differences."""
        return np.stack([(evaluate(layout(self.plus[i], kind), s, targets, jac=False)[0]
                          - evaluate(layout(self.minus[i], kind), s, targets, jac=False)[0]) / (2 * self.hs[i])
                         for i in range(self.n)], axis=1)

    def state_sensitivity(self, s: State, a: np.ndarray) -> np.ndarray:
        """ds/dp at the state ``s`` with the motors ``a`` frozen, ``(6n, n_params)``."""
        _, Jf = evaluate(layout(self.mech, "fk"), s, a)
        return sensitivity_matrix(Jf, self.constraint_derivative("fk", s, a))


class Term:
    """An objective term (module docstring); subclass it in one module and `register_term` an instance.

    ``name``: the key of its share in every document (``reachability``); ``label``: its word in
    progress lines (``reach``); ``stage``: the progress stage while it samples; ``needs``: the terms
    whose results it reads (evaluated before it); ``violation``: the name under which its
    `TermResult.violation` ranks failing designs before F (O3) and is kept in the history (None:
    it ranks by F only); ``settings``: its run-configuration block {key: `Setting`}. Instances must
    pickle (they travel to worker processes with the problem)."""

    name: str = ""
    label: str = ""
    stage: str = ""
    needs: tuple[str, ...] = ()
    violation: str | None = None
    settings: Mapping[str, Setting] = {}

    # -- evaluation ------------------------------------------------------------------------------
    def applies(self, mech: Mechanism, config: RunConfig) -> bool:
        """Whether the term is part of f_design for this design (not: skipped, at no cost)."""
        return True

    def steps(self, n_targets: int) -> int:
        """How many progress steps its evaluation tells (`EvaluationContext.tell`)."""
        return n_targets

    def evaluate(self, ctx: EvaluationContext) -> TermResult:
        raise NotImplementedError

    def partial_gradient(self, frozen: FrozenDesign, result: TermResult) -> Iterator[np.ndarray]:
        """Contributions ``(n_params,)`` to ∂f_design/∂p with its samples frozen, summed in this order."""
        return iter(())

    def setting(self, config: RunConfig, key: str) -> float:
        """The value of its setting ``key`` (the block's, else the default)."""
        return float(config.term_settings(self.name).get(key, self.settings[key].default))

    # -- optimization ----------------------------------------------------------------------------
    def worst_violation(self, n_targets: int) -> float:
        """Its violation for a design that could not be evaluated."""
        return math.inf

    def early_bound(self, ctx: EvaluationContext):
        """A cheap bound of the design from a first sample, or None: ``(value ≥ lower bound, violation ≥
        lower bound, the design fails for sure)`` (`linkopt.optimize.problem`'s early rejection)."""
        return None

    def usage(self, result: TermResult) -> float | None:
        """The share of its allowance a design uses (< 1 when it passes; None: no margin to gain)."""
        return None

    # -- words and documents ---------------------------------------------------------------------
    def failure_words(self, record: Mapping[str, Any], n_targets: int | None) -> list[str]:
        """Why a design fails, for a summary (``record``: a flat record of the design, `linkopt.optimize`)."""
        return []

    def progress_words(self, info: Mapping[str, Any]) -> str:
        """A failing best design's standing before its objective in a progress line ("" if nothing)."""
        return ""

    def detail(self, mech: Mechanism, ev) -> Any:
        """What a check computes beyond the evaluation (a diagnosis, located points), or None."""
        return None

    def dense_detail(self, mech: Mechanism, ev, dense) -> Any:
        """What a check's dense sweep (``dense``, `linkopt.analysis.DenseResult`) says by this term beyond its
        own cells' reach and f_sing (e.g. the term's measure at every reached cell), or None."""
        return None

    def dense_passes(self, ctx: CheckContext) -> bool:
        """Whether the dense sweep's cells pass by this term (`dense_detail` in ``ctx.dense_details``)."""
        return True

    def verdict(self, ctx: CheckContext) -> list[str]:
        """Why the design fails by this term, in sentences (empty if it passes), its dense cells included."""
        return []

    def document(self, ctx: CheckContext) -> dict:
        """Its top-level fields of ``check --json`` (file units)."""
        return {}

    def sample_document(self, ctx: CheckContext, i: int) -> dict:
        """Its fields of target ``i``'s entry in ``check --json``'s ``samples``."""
        return {}

    def warnings(self, ctx: CheckContext) -> list[str]:
        """Warnings about a design that passes."""
        return []

    def design_warnings(self, mech: Mechanism, record: Mapping[str, Any], thresholds: Thresholds) -> list[str]:
        """Warnings about an optimized design that passes, from its flat record."""
        return []

    def columns(self, mech: Mechanism, samples: list[dict]) -> list[Column]:
        """Its columns of check's table, from the ``samples`` of its document."""
        return []

    def reasons(self, result: TermResult) -> list[tuple[str, Any]]:
        """A failing copy's reasons by this term, ``(kind, detail)`` (the certificate counts them)."""
        return []

    def reason_document(self, mech: Mechanism, targets: np.ndarray, reason: tuple[str, Any]) -> dict | None:
        """The JSON of one of its reasons ({reason, ..., text}), None if the reason is not its own."""
        return None


#: the registered terms, in evaluation order
TERMS: dict[str, Term] = {}


def register_term(term: Term) -> Term:
    """Add ``term`` (after the terms it ``needs``); registering a name again replaces that term in place."""
    if not term.name or not term.name.isidentifier():
        raise ValueError(f"a term needs a name that is an identifier, got {term.name!r}")
    missing = [n for n in term.needs if n not in TERMS]
    if missing:
        raise ValueError(f"term {term.name!r} needs {', '.join(missing)}, which must be registered first")
    TERMS[term.name] = term
    return term


def unregister_term(name: str) -> None:
    """Remove a term (no term may need it)."""
    users = [t.name for t in TERMS.values() if name in t.needs]
    if users:
        raise ValueError(f"term {name!r} is needed by {', '.join(users)}")
    TERMS.pop(name, None)


def active_terms(mech: Mechanism, config: RunConfig) -> tuple[Term, ...]:
    """The terms of f_design for this design, in order (those that apply, and what they need)."""
    out = tuple(t for t in TERMS.values() if t.applies(mech, config))
    names = {t.name for t in out}
    for t in out:
        lost = [n for n in t.needs if n not in names]
        if lost:
            raise ParameterError("terms", f"the term {t.name} needs {', '.join(lost)}, which does not apply here")
    return out


def check_term_settings(name: str, block: Mapping[str, Any]) -> dict:
    """``terms.NAME``'s block checked against the term's `Setting` s (`ParameterError` naming the key)."""
    if name not in TERMS:
        raise ParameterError("terms", f"unknown objective term {name!r}; registered: {', '.join(TERMS)}")
    known = TERMS[name].settings
    out = {}
    for key, value in block.items():
        if key not in known:
            raise ParameterError(key, f"unknown setting of the term {name}; expected one of: {', '.join(known)}")
        out[key] = known[key].check(key, value)
    return out
