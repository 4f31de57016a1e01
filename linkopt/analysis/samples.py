r"""IK samples (eq. 4) and adversarial samples (eq. 5) in the target range (paper §IV).

    a_IK^t = argmin_{a ∈ [a_min, a_max]}  f_BK(b^t, s(a)) + f_c(f_sing(s(a))),
    f_BK = ½‖C_BK(b^t, s)‖²                                                          (4)

    m(δ) = ½‖C_BK + J_BK ds/dã δ‖² + f_c(F(δ)),   F(δ) = 1/σ_F(δ) + 1/σ_B(δ),
    σ_F(δ)² = σ_F² + 2σ_F ∂σ_F/∂ã·δ,   σ_B(δ) = σ_B + ∂σ_B/∂ã·δ                     (4')

    F(ã) = ψ(f) + w1 α_t ½ Σ_i ((ã_i − ã_IK,i)/ρ_i)² + w2 (α_t/M) Σ_i β(b_i(s))     (5)

Symbols: b^t ``(d,)`` a target of the grid (SI); a ``(n_m,)`` motors, ã = a · v homogenized
(v = 1 for angles, 1/L for prismatic motors); s(a) the FK state (6n,), continued from the last
accepted state (`FKContinuation`) so that it stays on the rest pose's assembly branch (never
restarted from rest); f = f_sing (eq. 3), σ_F, σ_B its two σ_min; f_c, ψ the culled and
attractive metrics (eq. 7-8), β the box barriers (eq. 9-10). ds/dã by the implicit function
theorem (eq. 2), ∂σ/∂ã by (G1) (`LocalQuantities` of `local`), no extra FK solve.

IK sample, eq. (4): the model trust region of `linkopt.solvers.trust_region` (TR1-TR2) in ã,
motor ranges as bounds, the step capped at ``max_step`` (‖δ‖∞, radians or L) so that one step
cannot leap across a singularity, on the model (4'), which keeps f_c exact as a function of
linearized singular values (F = ∞ where a modelled σ reaches 0; σ_F² is the linear one because
a forward singularity is a fold of the FK in motor space, σ_F ∝ √distance). As least squares
the objective is ½‖r‖², r = [C_BK(b^t, s(a)); √(2 f_c)] (`ik_residual`). Where f_c is inactive
(4') is Gauss–Newton (Levenberg–Marquardt) for f_BK; near the barrier the model knows where f_c
switches on, whereas the Gauss–Newton model of the √(2 f_c) row is blind on the inactive side,
so its steps run into the barrier and are rejected again and again. A failed FK is a wall, and so
is a pose beyond a joint limit (`FKContinuation`).
Stops when the target is reached (½‖C_BK‖² ≤ ``tol``), at a stationary point, or when a step
inside the radius decreased the objective by at most 1e-9 relative (as predicted).
With ``barrier=False`` the same trust region minimizes f_BK alone, with no wall short of a fold
of the FK: the reach diagnosis of `reach` (D1), which tells a singularity-limited target from one
out of reach.

Adversarial sample, eq. (5), from a_IK: projected BFGS (`solvers.minimize_bfgs`) with a step
cap, the gradient by (G1) and eq. 2; an FK failure is F = ∞ (the line search backs off).
Scaling (the paper's R1 = ½‖a − a_IK‖² and R2 are in absolute units, which mean different
things on different mechanisms; ψ ~ α_t is large): R1 is measured in units of ρ_i, the spacing
of the target grid mapped to motor i (the spread of the IK samples in motor i over k − 1, at
least 1° or 0.01 L), and both regularizers are scaled by α_t, so that moving one grid spacing
away from its IK sample costs w1·α_t/2 and reaching the box's boundary costs w2·α_t.
Where a flagged sample's singularity itself lies: `locate` (L1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..kinematics import (
    Continuation,
    State,
    evaluate,
    layout,
    measure,
    rest_state,
    LIMIT_NEAR,
    joint_limit_margins,
    solve_forward_path,
    within_joint_limits,
)
from ..kinematics import motor_values as motor_values_of
from ..model import Mechanism
from ..solvers import minimize_bfgs, trust_region
from ._kernels import ik_model_k, minimize_ik_model_k
from .local import LocalQuantities, adversarial_data, ee_residual
from .singularity import SingularityMeasure
from .thresholds import Thresholds, barrier, barrier_grad

__all__ = ["FKContinuation", "IKSample", "AdversarialSample", "AdversarialWeights", "ik_sample", "ik_residual",
           "adversarial_sample", "adversarial_value", "adversarial_objective", "adversarial_gradient", "WALL_FACTOR",
           "ADV_FTOL", "REACH_TOL"]

#: an IK sample reaches its target when f_BK = ½‖C_BK‖² ≤ REACH_TOL (‖C‖ ≈ 1.4e-5 L)
REACH_TOL = 1e-10


@dataclass
class IKSample:
    """One IK sample (eq. 4): motors ``a`` (SI), its state, and what it achieves."""

    target: np.ndarray
    a: np.ndarray
    state: State
    b: np.ndarray
    f_bk: float  # ½‖C_BK(b^t, s)‖² (homogenized)
    residual: np.ndarray  # b(s) − b^t (SI, angles wrapped)
    measure: SingularityMeasure
    f_sing_culled: float
    success: bool  # the FK of the start could be followed
    nit: int = 0
    nfev: int = 0
    message: str = ""
    #: the local quantities at the sample (Jacobians, σ's, ds/dã), reused by the adversarial sample
    local: LocalQuantities | None = field(default=None, repr=False, compare=False)

    @property
    def reached(self) -> bool:
        """f_BK ≤ `REACH_TOL`: the sample meets its target."""
        return bool(self.f_bk <= REACH_TOL)


@dataclass
class AdversarialSample:
    """One adversarial sample (eq. 5)."""

    a: np.ndarray
    state: State
    b: np.ndarray
    measure: SingularityMeasure
    f_sing_culled: float
    objective: float
    nit: int = 0
    nfev: int = 0
    message: str = ""
    #: BFGS's inverse Hessian (in ã) where it stopped: a nearby design's warm start (`linkopt.analysis.warm`)
    hess_inv: np.ndarray | None = field(default=None, repr=False, compare=False)


ADV_FTOL = 1e-8  # adversarial BFGS stops when F decreases by less than this (relative), twice
WALL_FACTOR = 4.0  # FK paths of the samplers stop where f_sing would exceed WALL_FACTOR·α+
_WALL_CORRECTOR = 3  # corrector iterations per step of the fallback path


class FKContinuation(Continuation):
    """FK at trial motor values ``a``, continued from the last accepted (a, s) (see `Continuation`),
    with the samplers' walls: a path on which σ_min(J_FK) falls below 1/(WALL_FACTOR·α+), and a
    pose beyond a joint limit (`linkopt.kinematics.joint_limit_margins`)."""

    def __init__(self, mech: Mechanism, a: np.ndarray, s: State, J: np.ndarray | None = None,
                 th: Thresholds | None = None):
        # f_sing ≥ 1/σ_min(J_FK): past WALL_FACTOR·α+ no sample of eq. 4-5 can gain, so paths
        # that come that close to a forward singularity are walls (found in a few steps, not dozens)
        floor = 0.0 if th is None else 1.0 / (WALL_FACTOR * th.alpha_plus)
        super().__init__(mech, "fk", a, s, J, sigma_floor=floor, corrector_iterations=_WALL_CORRECTOR, limits=True)

    @property
    def a(self) -> np.ndarray:
        """The accepted motor values (SI)."""
        return self.x


# --------------------------------------------------------------------------- the local models
class _SingModel:
    """The data of F(δ) = 1/σ_F(δ) + 1/σ_B(δ), with σ_F(δ)² = σ_F² + 2σ_F g_F·δ and σ_B(δ) =
    σ_B + g_B·δ (F = ∞ where a modelled σ reaches 0; evaluated in `_kernels.ik_model_k`).

    σ_F² is the linear one because a forward singularity is a fold of the FK in motor space,
    where σ_F ∝ √(distance); a backward one is regular for the FK, σ_B ∝ distance. Both agree
    with σ's gradient at δ = 0.
    """

    def __init__(self, loc: LocalQuantities):
        self.sf, self.sb = loc.sf, loc.sb
        self.gf, self.gb = loc.sigma_gradients()
        self.cf = 2.0 * self.sf * self.gf  # ∂(σ_F²)/∂δ


class _IKModel:
    """m(δ) = ½‖C + J_r δ‖² + f_c(F(δ))  (see module docstring); without ``sing``, Gauss–Newton
    for f_BK alone (where f_sing is far below α−). Evaluated and minimized by compiled kernels
    (`_kernels.ik_model_k`, `_kernels.minimize_ik_model_k`) on ``model``: (C, J_r, full, σ_F, σ_B, c_F, g_B, α−, α+)."""

    def __init__(self, C: np.ndarray, Jr: np.ndarray, sing: _SingModel | None, th: Thresholds):
        self.C, self.Jr, self.sing, self.th = C, np.ascontiguousarray(Jr), sing, th
        z = np.zeros(Jr.shape[1])
        self.model = (C, self.Jr, sing is not None, float(sing.sf) if sing else 1.0, float(sing.sb) if sing else 1.0,
                      sing.cf if sing else z, sing.gb if sing else z, float(th.alpha_minus), float(th.alpha_plus))

    def __call__(self, d: np.ndarray):
        JtJ = self.Jr.T @ self.Jr
        val, g, H, ok = ik_model_k(np.ascontiguousarray(d, dtype=float), self.model, JtJ)
        return (val, g, H) if ok else (math.inf, None, None)

    def minimize(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, float]:
        """(TR1) on this model over [lo, hi]: projected Newton with backtracking (compiled)."""
        d, pred = minimize_ik_model_k(self.model, np.ascontiguousarray(lo, dtype=float),
                                      np.ascontiguousarray(hi, dtype=float), 30)
        return d, float(pred)


# --------------------------------------------------------------------------- IK samples (eq. 4)
@dataclass
class _IKPoint:
    """The IK objective's data at a solved point: its local quantities, C_BK and f_c
    (`solvers.PointData`: ds/da and σ_F for the continuation to reuse)."""

    local: LocalQuantities
    C: np.ndarray
    fc: float

    @property
    def dsdv(self) -> np.ndarray:
        return self.local.dsda

    @property
    def sigma(self) -> float:
        return self.local.sf


#: below _FAR · α− the IK model leaves f_c out (plain Gauss–Newton, no ∂σ/∂ã needed) until a
#: trial step runs into the barrier
_FAR = 0.7


def ik_residual(mech: Mechanism, state: State, a: np.ndarray, target: np.ndarray, th: Thresholds):
    """Eq. (4) as least squares at an assembled state: ``(r, ∂r/∂ã)`` with
    r = [C_BK(b^t, s); √(2 f_c(f_sing(s)))], so that ½‖r‖² = f_BK + f_c (module docstring).

    The IK solver does not use the √ row (its model keeps f_c exact); this is the form to check
    gradients against.
    """
    lay_b = layout(mech, "bk")
    C, Jb = evaluate(lay_b, state, np.asarray(target, dtype=float))
    loc = LocalQuantities(mech, state, a, None, Jb)
    fc, fc1, _ = th.culled3(loc.f)
    Jr = np.vstack([Jb @ loc.dsdat, np.zeros((1, len(loc.a)))])
    if fc > 0.0 and math.isfinite(fc):
        Jr[-1] = fc1 / math.sqrt(2.0 * fc) * loc.f_gradient()
    return np.append(C, math.sqrt(2.0 * fc) if math.isfinite(fc) else math.inf), Jr


def ik_sample(
    mech: Mechanism,
    target: np.ndarray,
    th: Thresholds,
    *,
    start_a: np.ndarray | None = None,
    start_state: State | None = None,
    max_iter: int = 60,
    max_step: float = 0.1,
    tol: float = 1e-14,
    barrier: bool = True,
    around_limits: bool = True,
) -> IKSample:
    """Solve eq. (4) for one target ``b^t`` (SI), from ``start`` (default: rest).

    ``start_a`` without ``start_state``: the start is the FK of ``start_a`` continued from
    rest (rest itself if that path cannot be followed). ``barrier=False``: f_BK alone (no f_c,
    no wall short of a fold of the FK), the reach diagnosis of `linkopt.analysis.reach`.
    ``around_limits``: a sample that stops at a joint limit short of its target is tried again
    from the BK continuation to the target (`_around_limits`).
    """
    if start_state is None:
        s0, a0 = rest_state(mech), np.zeros(mech.n_motors)
        if start_a is not None and np.any(np.asarray(start_a, dtype=float) != 0.0):
            path = solve_forward_path(mech, np.asarray(start_a, dtype=float))
            if path.success and within_joint_limits(mech, path.x):
                s0, a0 = path.x, np.asarray(start_a, dtype=float)
    else:
        s0 = start_state
        a0 = motor_values_of(mech, s0) if start_a is None else np.asarray(start_a, dtype=float)
    lo, hi = mech.motor_bounds()
    fk = FKContinuation(mech, a0, s0, th=th if barrier else None)
    lay_b = layout(mech, "bk")
    target = np.asarray(target, dtype=float)

    def point(a, s, Jf):
        C, Jb = evaluate(lay_b, s, target)
        loc = LocalQuantities(mech, s, a, Jf, Jb)
        fc = float(th.culled3(loc.f)[0]) if barrier else 0.0
        return 0.5 * float(C @ C) + fc, _IKPoint(loc, C, fc)

    def model_at(data: _IKPoint, at, full):
        loc = data.local
        full = barrier and (full or loc.f >= _FAR * th.alpha_minus)
        m = _IKModel(data.C, loc.Jb @ loc.dsdat, _SingModel(loc) if full else None, th)
        return m, m(np.zeros(len(at)))[1], full

    def done(cost):
        return "target reached" if cost <= tol else None

    out = trust_region(fk, a0, point, model_at, lo=lo, hi=hi, max_step=max_step, max_iter=max_iter, done=done,
                       barrier=lambda data: data.fc > 0.0)
    p, s = out.data, out.state
    res = ee_residual(mech, s, target)
    sample = IKSample(
        target=target, a=out.x, state=s, b=target + res, f_bk=0.5 * float(p.C @ p.C), residual=res,
        measure=p.local.measure, f_sing_culled=float(p.fc), success=True, nit=out.nit, nfev=fk.solves,
        message=out.message, local=p.local,
    )
    if around_limits and mech.joint_limits and sample.f_bk > tol:
        return _around_limits(mech, sample, th, max_iter=max_iter, max_step=max_step, tol=tol, barrier=barrier)
    return sample


def _around_limits(mech: Mechanism, sample: IKSample, th: Thresholds, **kw) -> IKSample:
    """An IK sample stopped at a joint limit (its trust region sees the limit only as a wall, so it
    cannot slide along it): the BK continuation to the target with the limits, from the sample's
    pose and else from rest; the IK sample from the pose so reached (in the motor ranges), if better."""
    if not np.any(joint_limit_margins(mech, sample.state) <= LIMIT_NEAR):
        return sample
    lo, hi = mech.motor_bounds()
    lay_b = layout(mech, "bk")
    for s0 in (sample.state, rest_state(mech)):
        sol = Continuation(mech, "bk", measure(lay_b, s0), s0, limits=True).solve(sample.target)
        if sol is None:
            continue
        a = motor_values_of(mech, sol[0])
        if np.any(a < lo) or np.any(a > hi):
            continue
        alt = ik_sample(mech, sample.target, th, start_a=a, start_state=sol[0], around_limits=False, **kw)
        return alt if alt.f_bk + alt.f_sing_culled < sample.f_bk + sample.f_sing_culled else sample
    return sample


# --------------------------------------------------------------------------- adversarial samples (eq. 5)
@dataclass
class AdversarialWeights:
    """The regularizer scales of eq. (5) (see module docstring)."""

    w1: float
    w2: float
    rho: np.ndarray  # per motor, homogenized units
    eps: np.ndarray  # per end-effector variable, SI
    m: float = 0.1
    M: float = 5.0
    lower: np.ndarray = field(default_factory=lambda: np.zeros(0))
    upper: np.ndarray = field(default_factory=lambda: np.zeros(0))


def adversarial_objective(th: Thresholds, weights: AdversarialWeights, a_tilde: np.ndarray, a_ik_tilde: np.ndarray,
                          f: float, b: np.ndarray) -> float:
    """F of eq. (5) (scaled as in the module docstring) at ã with f_sing = f and end effector b (SI)."""
    d = (np.asarray(a_tilde) - a_ik_tilde) / weights.rho
    at = th.alpha_t
    return float(th.psi3(f)[0]) + weights.w1 * at * 0.5 * float(d @ d) + \
        weights.w2 * at / weights.M * barrier(b, weights.lower, weights.upper, weights.eps, weights.m, weights.M)


def adversarial_gradient(th: Thresholds, weights: AdversarialWeights, a_tilde: np.ndarray, a_ik_tilde: np.ndarray,
                         f: float, df: np.ndarray, b: np.ndarray, db: np.ndarray) -> np.ndarray:
    """∂F/∂ã of eq. (5) given ∂f/∂ã and ∂b/∂ã."""
    at = th.alpha_t
    d = (np.asarray(a_tilde) - a_ik_tilde) / weights.rho
    return float(th.psi3(f)[1]) * df + weights.w1 * at * d / weights.rho + \
        weights.w2 * at / weights.M * (barrier_grad(b, weights.lower, weights.upper, weights.eps, weights.m,
                                                    weights.M) @ db)


def adversarial_value(mech: Mechanism, state: State, a: np.ndarray, a_ik: np.ndarray, th: Thresholds,
                      weights: AdversarialWeights, *, J: np.ndarray | None = None, local: LocalQuantities | None = None,
                      want_grad: bool = True):
    """F of eq. (5) at an assembled state with motors ``a`` (SI) and its gradient in ã.

    ``a_ik``: the IK sample's motors (SI). Returns ``(F, ∂F/∂ã or None, local, b)``; F = ∞ where
    f_sing is (a σ_min is 0).
    """
    lay_b = layout(mech, "bk")
    loc = LocalQuantities(mech, state, a, J) if local is None else local
    v = loc.v
    b = measure(lay_b, state)
    x, x_ik = np.asarray(a, dtype=float) * v, np.asarray(a_ik, dtype=float) * v
    F = adversarial_objective(th, weights, x, x_ik, loc.f, b)
    g = None
    if want_grad and math.isfinite(F):
        g = adversarial_gradient(th, weights, x, x_ik, loc.f, loc.f_gradient(), b, loc.ee_jacobian(lay_b))
    return F, g, loc, b


def adversarial_sample(
    mech: Mechanism, ik: IKSample, th: Thresholds, weights: AdversarialWeights, *, max_iter: int = 25,
    max_step: float = 0.1, start: tuple | None = None,
) -> AdversarialSample:
    """Solve eq. (5) from an IK sample: look for a singularity nearby in the box (projected BFGS); ``start``:
    (motors SI, their state, BFGS's first H or None) to start from instead (a warm start), R1 still about ``ik``."""
    lo, hi = mech.motor_bounds()
    loc0 = ik.local if start is None else None
    a0, s0, H0 = (ik.a, ik.state, None) if start is None else (np.asarray(start[0], dtype=float), *start[1:])
    fk = FKContinuation(mech, a0, s0, None if loc0 is None else loc0.Jf, th=th)
    lay_b = layout(mech, "bk")
    v = fk.v
    a_ik = ik.a * v
    cache: dict[bytes, tuple] = {}
    objective = adversarial_data(mech, th, weights, a_ik)

    def parts(x, s, J, loc=None):
        a = x / v
        if loc is None:  # a new point: the local quantities, F and ∂F/∂ã in one compiled call
            loc = LocalQuantities(mech, s, a, J, objective=objective)
            F, g, b = loc.objective
        else:
            F, g, loc, b = adversarial_value(mech, s, a, ik.a, th, weights, J=J, local=loc)
        if not math.isfinite(F):
            return None
        cache[x.tobytes()] = (a, s, J, loc, b, F)
        return F, g

    def fun(x):
        if (x == fk.a * v).all():
            out = parts(x, fk.s, fk.J, loc0 if np.array_equal(fk.a, ik.a) else None)
        else:
            sol = fk.solve(x / v)
            out = None if sol is None else parts(x, *sol)
        return (np.inf, None) if out is None else out

    last = {}

    def accept(x):
        a, s, J, loc, b, F = last["x"] = cache[x.tobytes()]
        fk.accept(a, s, J, dsdv=loc.dsda, sigma=loc.sf)
        cache.clear()

    res = minimize_bfgs(fun, a0 * v, lower=lo * v, upper=hi * v, max_step=max_step, max_iter=max_iter,
                        ftol=ADV_FTOL, gtol=1e-5 * max(1.0, th.alpha_t), on_accept=accept, hess_inv=H0)
    if "x" in last:
        a, s, J, loc, b, F = last["x"]
    else:  # no step was taken: the start itself
        a, s = fk.a, fk.s
        loc = loc0 if loc0 is not None else LocalQuantities(mech, s, a, fk.J)
        b = measure(lay_b, s)
        F = res.cost
    return AdversarialSample(a=a, state=s, b=b, measure=loc.measure, f_sing_culled=float(th.culled3(loc.f)[0]),
                             objective=float(F), nit=res.nit, nfev=fk.solves, message=res.message, hess_inv=res.hess_inv)

