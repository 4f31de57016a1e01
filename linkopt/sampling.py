r"""IK samples (eq. 4) and adversarial samples (eq. 5) in the target range.

Paper §IV. Motor values are optimized in *homogenized* motor coordinates
ã = a · v (v = 1 for angles, 1/L for prismatic motors); the state follows
by forward kinematics s(a), continued from the last accepted state so that it
stays on the rest pose's assembly branch.

Gradients through FK use the implicit function theorem (eq. 2):
ds/da = −(J_FKᵀ J_FK)⁻¹ J_FKᵀ G_FK. For the singularity measure
f = 1/σ_F + 1/σ_B (eq. 3), the derivative of a simple singular value is

    ∂σ/∂a_i = uᵀ (∂J/∂a_i) v,   ∂J/∂a_i = D J(s)[ds/da_i]                  (G1)

(u, v its singular vectors), and the directional derivative of the Jacobian
along ds/da_i is taken by a central difference of J along that tangent
direction — no extra FK solve.

IK sample, eq. (4), as least squares in ã (a Levenberg–Marquardt step with a
step cap, motor ranges as bounds):

    r(ã) = [ C_BK(b^t, s(a)) ; √(2 f_c(f(s(a)))) ],  ½‖r‖² = f_BK + f_c        (4)
    ∂r/∂ã = [ J_BK ds/dã ; f_c'(f) / √(2 f_c) · ∂f/∂ã ]

Adversarial sample, eq. (5), by projected BFGS with a step cap, from a_IK:

    F(ã) = ψ(f) + w1 α_t ½ Σ_i ((ã_i − ã_IK,i)/ρ_i)² + w2 (α_t/M) Σ_i β(b_i(s))   (5)

Scaling (the paper's R1 = ½‖a − a_IK‖² and R2 are in absolute units, which mean
different things on different mechanisms; ψ ~ α_t is large): R1 is measured in
units of ρ_i, the spacing of the target grid mapped to motor i (the spread of
the IK samples in motor i over k − 1, at least 1° or 0.01 L), and both
regularizers are scaled by α_t, so that moving one grid spacing away from its IK
sample costs w1·α_t/2 and reaching the box's boundary costs w2·α_t.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .constraints import evaluate, layout, target_jacobian
from .kinematics import solve_forward_path
from .model import Mechanism
from .singularity import SingularityMeasure
from .solvers import minimize_bfgs
from .state import State, rest_state, retract
from .thresholds import Thresholds, barrier, barrier_grad

__all__ = [
    "IKSample",
    "AdversarialSample",
    "target_grid",
    "snake_order",
    "motor_space_scale",
    "measure_with_gradient",
    "ik_sample",
    "adversarial_sample",
]


def target_grid(mech: Mechanism, k: int) -> np.ndarray:
    """The k^d targets over the target box, boundary and interior, ``(k^d, d)`` SI.

    Ordered in a snake (boustrophedon) order so that consecutive targets are
    neighbours.
    """
    axes = [np.linspace(v.range[0], v.range[1], k) for v in mech.end_effector]
    return snake_order(axes)


def snake_order(axes: list[np.ndarray]) -> np.ndarray:
    """All points of the grid ``axes[0] × axes[1] × …`` in snake order (last axis fastest)."""
    pts = [[]]
    for ax in axes:
        new = []
        for i, p in enumerate(pts):
            seq = ax if i % 2 == 0 else ax[::-1]
            new.extend(p + [x] for x in seq)
        pts = new
    return np.array(pts, dtype=float).reshape(-1, len(axes))


def motor_space_scale(mech: Mechanism) -> np.ndarray:
    """v: homogenized motor units per SI unit (1 for angles, 1/L for displacements)."""
    return -target_jacobian(layout(mech, "fk")).sum(axis=0)


def motor_bounds(mech: Mechanism) -> tuple[np.ndarray, np.ndarray]:
    lo = np.array([m.range[0] if m.range else -np.inf for m in mech.motors])
    hi = np.array([m.range[1] if m.range else np.inf for m in mech.motors])
    return lo, hi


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


class _FK:
    """FK at trial motor values, continued from the last accepted (a, s)."""

    def __init__(self, mech: Mechanism, a: np.ndarray, s: State):
        self.mech = mech
        self.a, self.s = np.array(a, dtype=float), s
        self._last: tuple[np.ndarray, State] | None = None
        self.solves = 0

    def solve(self, a: np.ndarray) -> State | None:
        self.solves += 1
        res = solve_forward_path(self.mech, a, start=self.s, start_motors=self.a)
        if not res.success:
            return None
        self._last = (np.array(a, dtype=float), res.x)
        return res.x

    def accept(self, a: np.ndarray, s: State) -> None:
        self.a, self.s = np.array(a, dtype=float), s


def _sigma_grad(mech: Mechanism, lay, state: State, J: np.ndarray, directions: np.ndarray, want_grad: bool):
    """σ_min of J and its derivative along each column of ``directions`` (G1)."""
    mech_n = J.shape[1]
    if J.shape[0] < mech_n:
        return 0.0, np.zeros(directions.shape[1])
    U, S, Vt = np.linalg.svd(J, full_matrices=False)
    sigma = float(S[-1])
    if not want_grad:
        return sigma, None
    u, v = U[:, -1], Vt[-1]
    grad = np.zeros(directions.shape[1])
    for i in range(directions.shape[1]):
        d = directions[:, i]
        nd = float(np.max(np.abs(d)))
        if nd == 0.0:
            continue
        h = 1e-6 / nd
        Jp = evaluate(lay, retract(mech, state, h * d), None)[1]
        Jm = evaluate(lay, retract(mech, state, -h * d), None)[1]
        grad[i] = float(u @ ((Jp - Jm) @ v)) / (2.0 * h)
    return sigma, grad


def measure_with_gradient(mech: Mechanism, state: State, a: np.ndarray, want_grad: bool = True):
    """f_sing, its two σ_min and ∂f/∂ã; also ds/dã and the BK Jacobian (for reuse).

    Returns ``(SingularityMeasure, grad (n_m,) or None, ds_da_tilde (6n, n_m), J_BK)``.
    """
    lay_f, lay_b = layout(mech, "fk"), layout(mech, "bk")
    _, Jf = evaluate(lay_f, state, a)
    _, Jb = evaluate(lay_b, state, None)
    G = target_jacobian(lay_f)  # ∂C/∂a (SI); in ã: G / v
    v = -G.sum(axis=0)
    try:
        dsda = -np.linalg.solve(Jf.T @ Jf, Jf.T @ G)
    except np.linalg.LinAlgError:
        dsda = -np.linalg.lstsq(Jf, G, rcond=None)[0]
    dsdat = dsda / v
    sf, gf = _sigma_grad(mech, lay_f, state, Jf, dsdat, want_grad)
    sb, gb = _sigma_grad(mech, lay_b, state, Jb, dsdat, want_grad)
    inv = lambda x: 1.0 / x if x > 0 else np.inf  # noqa: E731
    meas = SingularityMeasure(inv(sf) + inv(sb), sf, sb)
    grad = None
    if want_grad:
        grad = -(gf / sf**2 if sf > 0 else 0.0) - (gb / sb**2 if sb > 0 else 0.0)
    return meas, grad, dsdat, Jb


def ee_residual(mech: Mechanism, state: State, target: np.ndarray) -> np.ndarray:
    """b(s) − b^t in SI (angles wrapped), read off the BK rows."""
    lay_b = layout(mech, "bk")
    C, _ = evaluate(lay_b, state, target, jac=False)
    return C[lay_b.target_rows] / (-lay_b.target_scale)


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
) -> IKSample:
    """Solve eq. (4) for one target ``b^t`` (SI), from ``start`` (default: rest)."""
    s0 = rest_state(mech) if start_state is None else start_state
    a0 = np.zeros(mech.n_motors) if start_a is None else np.asarray(start_a, dtype=float)
    v = motor_space_scale(mech)
    lo, hi = motor_bounds(mech)
    fk = _FK(mech, a0, s0)
    lay_b = layout(mech, "bk")
    target = np.asarray(target, dtype=float)

    def model(a, s):
        C, _ = evaluate(lay_b, s, target, jac=False)
        meas, grad, dsdat, Jb = measure_with_gradient(mech, s, a, want_grad=False)
        f = meas.f_sing
        fc = float(th.culled(f))
        if fc > 0 and np.isfinite(fc):  # f_c is active: its gradient is needed (G1)
            meas, grad, dsdat, Jb = measure_with_gradient(mech, s, a, want_grad=True)
        r = np.append(C, np.sqrt(2.0 * fc) if np.isfinite(fc) else 1e150)
        Jr = np.vstack([Jb @ dsdat, np.zeros((1, len(a)))])
        if fc > 0 and np.isfinite(fc) and grad is not None:
            Jr[-1] = float(th.dculled(f)) / np.sqrt(2.0 * fc) * grad
        return r, Jr, meas, fc

    a, s = a0.copy(), s0
    r, Jr, meas, fc = model(a, s)
    cost = 0.5 * float(r @ r)
    lam = 1e-6 * max(1.0, float(np.max(np.sum(Jr * Jr, axis=0))))
    nu = 2.0
    nit = 0
    message = "maximum number of iterations reached"
    while nit < max_iter:
        g = Jr.T @ r
        if cost <= tol:
            message = "target reached"
            break
        # bound-constrained: fix motors at a bound whose gradient pushes outward
        at = (((a <= lo) & (g > 0)) | ((a >= hi) & (g < 0)))
        gg = np.where(at, 0.0, g)
        if float(np.max(np.abs(gg))) <= 1e-13 * max(1.0, cost):
            message = "stationary point (target out of reach or blocked by a singularity or a motor range)"
            break
        A = Jr.T @ Jr
        nit += 1
        improved = False
        while lam < 1e12:
            delta = np.linalg.solve(A + lam * np.eye(len(a)), -gg) / v
            delta[at] = 0.0
            big = float(np.max(np.abs(delta * v)))
            if big > max_step:
                delta *= max_step / big
            a_try = np.clip(a + delta, lo, hi)
            s_try = fk.solve(a_try)
            if s_try is not None:
                r_t, Jr_t, meas_t, fc_t = model(a_try, s_try)
                cost_t = 0.5 * float(r_t @ r_t)
                d_t = (a_try - a) * v
                pred = -float(gg @ d_t) - 0.5 * float(d_t @ A @ d_t)
                if cost_t < cost and pred > 0:
                    rho = (cost - cost_t) / pred
                    lam *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
                    nu = 2.0
                    rel = (cost - cost_t) / max(cost, 1e-300)
                    a, s, r, Jr, meas, fc, cost = a_try, s_try, r_t, Jr_t, meas_t, fc_t, cost_t
                    fk.accept(a, s)
                    improved = True
                    break
            lam *= nu
            nu *= 2.0
        if not improved:
            message = "no step decreases the objective (local minimum)"
            break
        if rel < 1e-10 or float(np.max(np.abs(d_t))) < 1e-10:
            message = "converged (step and decrease below tolerance)"
            break
    C, _ = evaluate(lay_b, s, target, jac=False)
    return IKSample(
        target=target, a=a, state=s, b=target + ee_residual(mech, s, target), f_bk=0.5 * float(C @ C),
        residual=ee_residual(mech, s, target), measure=meas, f_sing_culled=float(fc), success=True,
        nit=nit, nfev=fk.solves, message=message,
    )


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


def adversarial_sample(
    mech: Mechanism, ik: IKSample, th: Thresholds, weights: AdversarialWeights, *, max_iter: int = 30,
    max_step: float = 0.1,
) -> AdversarialSample:
    """Solve eq. (5) from an IK sample: look for a singularity nearby in the box."""
    v = motor_space_scale(mech)
    lo, hi = motor_bounds(mech)
    fk = _FK(mech, ik.a, ik.state)
    lay_b = layout(mech, "bk")
    a_ik = ik.a * v
    at = th.alpha_t
    cache: dict[bytes, tuple] = {}

    def parts(at_, s):
        a = at_ / v
        meas, grad, dsdat, Jb = measure_with_gradient(mech, s, a, want_grad=True)
        b = ee_values(lay_b, s)
        db = (Jb[lay_b.target_rows] / (-lay_b.target_scale)[:, None]) @ dsdat
        d = (at_ - a_ik) / weights.rho
        F = float(th.psi(meas.f_sing)) + weights.w1 * at * 0.5 * float(d @ d) + \
            weights.w2 * at / weights.M * barrier(b, weights.lower, weights.upper, weights.eps, weights.m, weights.M)
        g = float(th.dpsi(meas.f_sing)) * grad + weights.w1 * at * d / weights.rho + \
            weights.w2 * at / weights.M * (barrier_grad(b, weights.lower, weights.upper, weights.eps, weights.m,
                                                        weights.M) @ db)
        return F, g, meas, b

    def fun(x):
        s = fk.solve(x / v) if not np.allclose(x, fk.a * v, rtol=0, atol=0) else fk.s
        if s is None:
            return np.inf, None
        F, g, meas, b = parts(x, s)
        if not np.isfinite(F):
            return np.inf, None
        cache[x.tobytes()] = (s, meas, b, F)
        return F, g

    def accept(x):
        s = cache[x.tobytes()][0]
        fk.accept(x / v, s)
        cache.clear()

    res = minimize_bfgs(fun, a_ik, lower=lo * v, upper=hi * v, max_step=max_step, max_iter=max_iter,
                        ftol=1e-8, gtol=1e-7 * max(1.0, at), on_accept=accept)
    s = fk.s
    a = fk.a
    meas, _, _, _ = measure_with_gradient(mech, s, a, want_grad=False)
    b = ee_values(lay_b, s)
    F = res.cost
    return AdversarialSample(a=a, state=s, b=b, measure=meas, f_sing_culled=float(th.culled(meas.f_sing)),
                             objective=float(F), nit=res.nit, nfev=fk.solves, message=res.message)


def ee_values(lay_b, s: State) -> np.ndarray:
    C, _ = evaluate(lay_b, s, None, jac=False)
    return C[lay_b.target_rows] / (-lay_b.target_scale)


__all__ += ["AdversarialWeights", "ee_residual", "motor_bounds", "ee_values"]
