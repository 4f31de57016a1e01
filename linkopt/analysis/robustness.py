r"""Fabrication tolerance: a Monte Carlo certificate that a design still works once it is built.

Perturbation model. Copy i of a design with tolerance (t_pos, t_axis) moves every joint j
independently of every other joint and coordinate:

    at_j⁽ⁱ⁾   = at_j + D · u_ij,                       u_ij ~ U[−1, 1]³               (R1)
    axes_j⁽ⁱ⁾ = Rot(ω_ij) axes_j,   ω_ij = t_axis √r_ij (cos φ_ij e1_j + sin φ_ij e2_j)   (R2)

with D = t_pos (or a trial value of the margin), r_ij ~ U[0, 1], φ_ij ~ U[0, 2π), e1_j, e2_j
a basis orthogonal to the joint's first axis: a tilt of at most t_axis, uniform over the disc
of tilts. u, r, φ come from ``numpy.random.default_rng([seed, stream, i])``: copy i's numbers do
not depend on which process evaluates it, on the other copies, or on D (`copy_directions`).

Verdict. A copy passes when `evaluate_design` says so with the *nominal* design's thresholds
(α−) and reference length: every term of f_design passes (every target reached, no adversarial
sample beyond α−, …), exactly ``linkopt check``'s verdict. A failing copy's reasons are its terms'
(`Term.reasons`: the targets out of reach, the kinds of singularity flagged, "fk" forward, "bk"
backward), or an evaluation that failed. A copy's samples start from the nominal design's, projected
onto the copy (`CopyJudge.starts`, `linkopt.analysis.warm`, (WS1)), and cold where that fails;
`CopyJudge.of` first continues the nominal's adversarial samples that BFGS's iteration limit stopped. A copy
that has fewer free motions with its motors free than it has motors (`kinematics.is_locked`) is *locked*: a closed loop binds, and it is judged so
without sampling. This is what becomes of every copy of a rigid spherical loop (all revolute axes
through one centre, `concurrent_axes`): a joint off its place takes its axis off the centre, and
the rigid-body copy cannot move at all, so a position tolerance cannot be judged on it by such
copies (a built one moves by its joints' play, which the model does not have); the certificate
says so (`Certificate.rigid_loop`, `describe_certificate`) instead of calling its targets out of
reach, and computes no margin when every copy is locked.

Pass rate p̂ = k/n with its 95 % Wilson interval (z = 1.959964):

    centre = (p̂ + z²/2n) / (1 + z²/n),   half = z/(1 + z²/n) · √(p̂(1 − p̂)/n + z²/4n²)       (R3)

Tolerance margin: the largest D at which rate(D) ≥ ``required``, every level using the same
u_ij (R1; the tilts stay those of t_axis). From t = t_pos (1e-3 × the reference length when the
tolerance has no position part): [lo, hi] = [t, ∞) if rate(t) holds, else [0, t]; then
``margin_steps`` times D = 2 lo while hi = ∞, else (lo + hi)/2, and lo or hi ← D; the margin is lo
(0 when even t/2^steps fails). A level stops as soon as its verdict is settled, more than
n − ⌈required·n⌉ copies failed or ⌈required·n⌉ passed, judging the copies likeliest to fail
there first and each from its own samples at the nearest level where that is nearer than the
nominal (`linkopt.analysis.levels`: the verdict, hence the margin, is the same whatever the
order, the batch or the number of workers).
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import InitVar, dataclass, field, replace
from typing import Callable

import numpy as np

from ..errors import ParameterError
from ..kinematics import is_locked
from ..model import Mechanism, Tolerance, axes_meeting_point
from ..runconfig import RunConfig
from ..solvers import STATUS
from .design import design_thresholds, evaluate_design
from .objective import Term
from .thresholds import Thresholds
from .levels import KEEP_BYTES, LevelHistory, margin_search, mapped
from .warm import SampleStarts

__all__ = ["CopyVerdict", "CopyJudge", "Certificate", "copy_directions", "perturbed_copy", "wilson_interval",
           "certify", "describe_certificate", "CERTIFICATE_STREAM", "trials_to_show", "concurrent_axes", "rigid_loop",
           "locked_tolerance"]

#: the random stream of the certificate's copies (an optimizer's own copies use another)
CERTIFICATE_STREAM = 0
_Z95 = 1.959963984540054


def copy_directions(n_joints: int, seed: int, index: int, stream: int = CERTIFICATE_STREAM):
    """Copy ``index``'s random numbers (R1, R2): ``(u (n_joints, 3) in [−1, 1], r (n_joints,), φ (n_joints,))``."""
    rng = np.random.default_rng([int(seed), int(stream), int(index)])
    u = rng.uniform(-1.0, 1.0, (n_joints, 3))
    return u, rng.uniform(0.0, 1.0, n_joints), rng.uniform(0.0, 2.0 * np.pi, n_joints)


def _orthogonal_basis(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.eye(3)[int(np.argmin(np.abs(a)))]
    e1 = np.cross(a, helper)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(a, e1)


def perturbed_copy(mech: Mechanism, index: int, position: float, axis: float, seed: int,
                   stream: int = CERTIFICATE_STREAM) -> Mechanism:
    """Copy ``index`` of ``mech``, its joints off by up to ``position`` (m) and tilted by up to ``axis`` (rad)."""
    u, r, phi = copy_directions(len(mech.joints), seed, index, stream)
    tilts = np.zeros((len(mech.joints), 3))
    if axis > 0:
        for j, joint in enumerate(mech.joints):
            if len(joint.axes):
                e1, e2 = _orthogonal_basis(joint.axes[0])
                tilts[j] = axis * math.sqrt(r[j]) * (math.cos(phi[j]) * e1 + math.sin(phi[j]) * e2)
    return mech.perturbed(position * u, tilts)


def wilson_interval(passed: int, n: int, z: float = _Z95) -> tuple[float, float]:
    """The Wilson score interval (R3) of ``passed`` successes in ``n`` trials."""
    if n <= 0:
        return 0.0, 1.0
    p = passed / n
    d = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / d
    half = z / d * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


@dataclass(frozen=True)
class CopyVerdict:
    """One copy's verdict: ``found`` its terms' reasons (`Term.reasons`, in term order: ``("unreached",
    target index)`` in `target_grid` order, ``("singular", kind)``, …), ``error`` a failed evaluation."""

    index: int
    position: float
    passes: bool
    f_design: float
    found: tuple[tuple[str, object], ...] = ()
    error: str = ""
    locked: bool = False  # fewer free motions than motors (a loop binds): not sampled
    #: the largest share of its allowance a term uses (`DesignEvaluation.headroom`; inf: not evaluated)
    usage: float = math.inf
    #: the copy's own samples, the warm starts of its next level (kept only when asked: `linkopt.analysis.levels`)
    starts: SampleStarts | None = field(default=None, compare=False, repr=False)

    @property
    def reasons(self) -> list[tuple[str, object]]:
        """``("locked", None)`` (a copy that cannot move), the terms' reasons, then ``("failed", message)``."""
        out: list[tuple[str, object]] = [("locked", None)] if self.locked else []
        return out + list(self.found) + ([("failed", self.error)] if self.error else [])


@dataclass
class CopyJudge:
    """Judges perturbed copies of one nominal design (picklable: sent once to each worker)."""

    mech: Mechanism
    config: RunConfig
    thresholds: Thresholds
    axis: float
    seed: int
    stream: int = CERTIFICATE_STREAM
    #: the objective (None: the registered terms that apply; given, it travels to the workers)
    terms: tuple[Term, ...] | None = None
    #: the nominal design's samples, each copy's warm starts (`linkopt.analysis.warm`; None: cold starts)
    starts: SampleStarts | None = None
    #: the nominal design's `DesignEvaluation`, read once into ``starts`` (not kept: the judge travels to workers)
    nominal: InitVar[object] = None

    def __post_init__(self, nominal):
        if nominal is not None and self.starts is None:
            self.starts = SampleStarts.of(nominal)

    @classmethod
    def of(cls, mech: Mechanism, config: RunConfig, thresholds: Thresholds, evaluation=None) -> "CopyJudge":
        """The certificate's judge of ``mech`` (its tolerance's axis part, the run's seed), its copies warm-started
        from ``evaluation``'s samples (None: ``mech`` evaluated here; cold starts if that evaluation fails)."""
        if evaluation is None:
            try:
                evaluation = evaluate_design(mech, config, thresholds=thresholds)
            except (ValueError, FloatingPointError, np.linalg.LinAlgError):  # a degenerate design: cold copies
                pass
        return cls(mech, config, thresholds, (mech.tolerance or Tolerance()).axis, int(config.robustness.seed),
                   terms=None if evaluation is None else evaluation.objective,
                   starts=None if evaluation is None else _converged_starts(mech, config, thresholds, evaluation))

    def evaluate(self, index: int, position: float, starts: SampleStarts | None = None,
                 keep: bool = False) -> CopyVerdict:
        """Copy ``index`` at position tolerance ``position`` (m), judged like ``check``; its samples start from
        ``starts`` (the copy's own at another level) or else the nominal's; ``keep``: the verdict keeps its samples."""
        copy = perturbed_copy(self.mech, index, position, self.axis, self.seed, self.stream)
        if is_locked(copy):  # its loop binds: it cannot move at all
            return CopyVerdict(index, position, False, math.inf, locked=True)
        try:
            ev = evaluate_design(copy, self.config, thresholds=self.thresholds, terms=self.terms,
                                 starts=starts if starts is not None else self.starts)
        except (ValueError, FloatingPointError, np.linalg.LinAlgError) as e:  # a degenerate copy
            return CopyVerdict(index, position, False, math.inf, error=f"evaluation failed: {e}")
        found = tuple(r for term in ev.objective for r in term.reasons(ev.terms[term.name]))
        f = float(ev.f_design) if math.isfinite(ev.f_design) else math.inf
        return CopyVerdict(index, position, bool(ev.passes), f, found, usage=float(ev.headroom),
                           starts=SampleStarts.of(ev) if keep and self.starts is not None else None)


def _converged_starts(mech: Mechanism, config: RunConfig, thresholds: Thresholds, ev) -> SampleStarts | None:
    """``ev``'s samples as the copies' warm starts; where an adversarial sample stopped at BFGS's iteration limit,
    the nominal design evaluated once more from its own samples first (each such sample continued: the copies
    then start from the optimum, not from where the limit stopped it)."""
    starts = SampleStarts.of(ev)
    if starts is None or all(s.message != STATUS[1] for s in ev.adversarial):
        return starts
    try:
        return SampleStarts.of(evaluate_design(mech, config, thresholds=thresholds, terms=ev.objective, starts=starts))
    except (ValueError, FloatingPointError, np.linalg.LinAlgError):
        return starts


@dataclass
class Certificate:
    """The Monte Carlo certificate of one design at tolerance (``position`` m, ``axis`` rad)."""

    position: float
    axis: float
    required: float
    seed: int
    verdicts: list[CopyVerdict]
    margin: float | None = None  # m; None: not computed
    levels: list[tuple[float, bool]] = field(default_factory=list)  # (D, rate(D) ≥ required) tried
    rigid_loop: str = ""  # the nominal design's loops: "spherical", "planar" or "" (`rigid_loop`)

    @property
    def locked(self) -> int:
        """The copies that are locked (their loop binds: `CopyVerdict.locked`)."""
        return sum(v.locked for v in self.verdicts)

    @property
    def trials(self) -> int:
        return len(self.verdicts)

    @property
    def passed(self) -> int:
        return sum(v.passes for v in self.verdicts)

    @property
    def rate(self) -> float:
        return self.passed / self.trials if self.trials else 0.0

    @property
    def interval(self) -> tuple[float, float]:
        return wilson_interval(self.passed, self.trials)

    @property
    def ok(self) -> bool:
        return self.rate >= self.required

    @property
    def reasons(self) -> Counter:
        """How many failing copies have each reason (`CopyVerdict.reasons`)."""
        return Counter(r for v in self.verdicts for r in dict.fromkeys(v.reasons))

    @property
    def margin_is_lower_bound(self) -> bool:
        """Every margin level tried held: the margin is at least ``margin`` (never bracketed)."""
        return bool(self.levels) and all(h for _, h in self.levels)

    def worst(self, k: int = 3) -> list[CopyVerdict]:
        """The ``k`` failing copies with the largest f_design (then the lowest index)."""
        failing = [v for v in self.verdicts if not v.passes]
        return sorted(failing, key=lambda v: (-v.f_design, v.index))[:k]


#: ``mapper(tasks, done=None)``: the verdicts of ``judge.evaluate(*task)`` for each task, in order;
#: ``done(k)``, if given, is told each time a task is finished (k: how many so far)
Mapper = Callable[..., list[CopyVerdict]]
#: ``progress(done, total, stage)``: copies judged of the current stage ("copies", "margin level i/n")
Progress = Callable[[int, int, str], None]


def trials_to_show(required: float, z: float = _Z95, limit: int = 10 ** 7) -> int:
    """The fewest copies whose every one passing puts the Wilson interval's lower end (R3) at
    ``required`` or above: fewer cannot show the rate at 95 % confidence (20 copies: 87 %)."""
    if required <= 0:
        return 1
    n = max(1, math.ceil(z * z * required / max(1e-12, 1 - required)) - 2)
    while n < limit and wilson_interval(n, n, z)[0] < required:
        n += 1
    return n


def _serial(judge: CopyJudge) -> Mapper:
    def mapper(tasks, done=None):
        out = []
        for t in tasks:
            out.append(judge.evaluate(*t))
            if done is not None:
                done(len(out))
        return out

    return mapper


def certify(mech: Mechanism, config: RunConfig, *, position: float | None = None, trials: int | None = None,
            seed: int | None = None, thresholds: Thresholds | None = None, mapper: Mapper | None = None,
            judge: CopyJudge | None = None, batch: int = 8, margin: bool = True,
            progress: Progress | None = None, starts: SampleStarts | None = None) -> Certificate:
    """The certificate of ``mech`` at its tolerance (``position`` m overrides its position part); the
    run configuration's ``robustness`` block gives trials, required, seed and margin_steps.

    ``mapper(tasks, done=None)``: evaluates ``judge.evaluate(*task)`` for each task, in order (default:
    here, serially; pass a process pool's, built on ``judge``; see `Mapper`). ``progress(done, total,
    stage)``: the copies judged, at the tolerance ("tolerance"), then at each margin level. ``starts``: the
    nominal's samples, each copy's warm starts (the default judge's; `linkopt.analysis.warm`). ``ParameterError``
    for a negative position, trials < 1, or a design without a tolerance and no ``position``."""
    rc = config.robustness
    tol = mech.tolerance or Tolerance()
    if position is None and mech.tolerance is None:
        raise ParameterError("position", "the design has no tolerance: block; give a position tolerance")
    t = tol.position if position is None else float(position)
    if not (t >= 0 and math.isfinite(t)):
        raise ParameterError("position", f"expected a non-negative length, got {t:g}")
    n = int(rc.trials if trials is None else trials)
    if n < 1:
        raise ParameterError("trials", f"expected a whole number ≥ 1, got {n}")
    seed = int(rc.seed if seed is None else seed)
    th = thresholds if thresholds is not None else design_thresholds(mech, config)
    judge = judge if judge is not None else CopyJudge(mech, config, th, tol.axis, seed, starts=starts)
    mapper = mapper or _serial(judge)
    required = float(rc.required)
    steps = int(rc.margin_steps) if margin else 0
    nominal = judge.starts
    history = LevelHistory(keep=steps > 0 and nominal is not None and n * nominal.nbytes <= KEEP_BYTES)
    verdicts = mapped(mapper, [history.task(i, t) for i in range(n)], progress, 0, n, "tolerance")
    history.record(verdicts)
    cert = Certificate(t, tol.axis, required, seed, [replace(v, starts=None) for v in verdicts],
                       rigid_loop=rigid_loop(mech))
    if steps > 0 and not (cert.locked == n and t > 0):  # all locked: a smaller D binds them too
        cert.margin, cert.levels = margin_search(mapper, history, n, required, t or 1e-3 * mech.reference_length,
                                                 cert.ok if t > 0 else None, steps, max(1, batch), progress)
    return cert


def describe_certificate(cert: Certificate, mech: Mechanism) -> str:
    """One sentence in ``mech``'s file units: ``198 of 200 copies pass at ±0.25 mm (99.0 %, 95 % interval
    96.4–99.7 %; required 95 %); margin ±0.61 mm`` (``margin ≥ ±D`` when `margin_is_lower_bound`)."""
    u = mech.units
    tol = f"±{cert.position / u.length_scale:.4g} {u.length}"
    if cert.axis:
        tol += f", axes {cert.axis / u.angle_scale:.4g} {u.angle}"
    lo, hi = cert.interval
    text = (f"{cert.passed} of {cert.trials} copies pass at {tol} ({100 * cert.rate:.1f} %, 95 % interval "
            f"{100 * lo:.1f}–{100 * hi:.1f} %; required {100 * cert.required:.4g} %)")
    if cert.margin is not None:
        text += f"; margin {'≥ ' if cert.margin_is_lower_bound else ''}±{cert.margin / u.length_scale:.3g} {u.length}"
    if cert.locked:
        text += f"; {_locked_words(cert.locked, cert.trials, cert.rigid_loop)}"
        if cert.locked == cert.trials and cert.margin is None:
            text += "; no margin (a smaller error locks a copy too)"
    return text


def _locked_words(locked: int, trials: int | None, loop: str) -> str:
    """Why copies are locked, and what that means for the certificate (``trials`` None: one probe copy)."""
    if trials is None:
        head = "a copy built to this tolerance is locked"
    elif locked == trials:
        head = "every copy is locked"
    else:
        head = f"{locked} of {trials} copies {'is' if locked == 1 else 'are'} locked"
    if loop == "spherical":
        return (f"{head}, cannot move with its motors free: its joint axes miss the common centre (a rigid spherical "
                "loop moves only while every axis passes through one point, and a joint off its place takes its axis "
                "off it), so a position tolerance cannot be judged on a rigid spherical loop by rigid copies (a built "
                "one moves by its joints' play)")
    if loop == "planar":
        return (f"{head}, cannot move with its motors free: its joint axes are no longer parallel (a rigid planar loop "
                "binds when they tilt), so an axis tolerance cannot be judged on a rigid planar loop by rigid copies "
                "(a built one moves by its joints' play)")
    return f"{head}, cannot move with its motors free: a closed loop binds (linkopt info on such a copy says which)"


def concurrent_axes(mech: Mechanism, tol: float = 1e-6) -> np.ndarray | None:
    """The point (m) every revolute axis of ``mech`` passes through (least squares of the axis lines,
    within ``tol`` × the reference length, `linkopt.model.axes_meeting_point`), or None (fewer than three,
    parallel, or no common point)."""
    rev = [j for j in mech.joints if j.spec.is_hinge]
    if len(rev) < 3:
        return None
    return axes_meeting_point(np.array([j.axis for j in rev]), np.array([j.at for j in rev]),
                              tol * mech.reference_length)


def rigid_loop(mech: Mechanism) -> str:
    """"spherical" (every revolute axis through one point), "planar" (every revolute axis parallel, three
    or more), or ""."""
    if concurrent_axes(mech) is not None:
        return "spherical"
    d = np.array([j.axis for j in mech.joints if j.spec.is_hinge])
    if len(d) >= 3 and np.abs(np.cross(d, d[0])).max() < 1e-9:
        return "planar"
    return ""


def locked_tolerance(mech: Mechanism, config: RunConfig) -> str | None:
    """Why ``mech``'s tolerance cannot be judged by perturbed copies (its first copy, at the tolerance, is
    locked: `describe_certificate`'s words), or None; for a front end to refuse an optimization that
    could never pass."""
    tol = mech.tolerance
    if tol is None or (tol.position <= 0 and tol.axis <= 0):
        return None
    copy = perturbed_copy(mech, 0, tol.position, tol.axis, int(config.robustness.seed))
    if not is_locked(copy):
        return None
    return _locked_words(1, None, rigid_loop(mech))
