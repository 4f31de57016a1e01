r"""IK samples (eq. 4) and adversarial samples (eq. 5) in the target range.

Paper §IV. Motor values are optimized in *homogenized* motor coordinates
ã = a · v (v = 1 for angles, 1/L for prismatic motors); the state follows
by forward kinematics s(a), continued from the last accepted state so that it
stays on the rest pose's assembly branch (never restarted from rest).

Gradients through FK use the implicit function theorem (eq. 2):
ds/da = −(J_FKᵀ J_FK)⁻¹ J_FKᵀ G_FK. For the singularity measure
f = 1/σ_F + 1/σ_B (eq. 3), the derivative of a simple singular value is

    ∂σ/∂ã_i = uᵀ (∂J/∂ã_i) v,   ∂J/∂ã_i = D J(s)[ds/dã_i]                  (G1)

(u, v its singular vectors); the directional derivative of the Jacobian along
ds/dã_i is a central difference of J along that tangent direction — no extra
FK solve.

Both problems are solved by one *model trust-region* method in ã, with the
motor ranges as bounds and the step capped at ``max_step`` (‖δ‖∞, radians or
L) so that one step cannot leap across a singularity. At the current sample
the local model keeps every term of the objective exact as a function of a
few linearized quantities:

    σ_F(δ) ≈ σ_F + ∂σ_F/∂ã · δ,   σ_B(δ) ≈ σ_B + ∂σ_B/∂ã · δ,
    F(δ) = 1/σ_F(δ) + 1/σ_B(δ)   (∞ where a linearized σ reaches 0),
    C_BK(δ) ≈ C_BK + J_BK ds/dã δ,   b(δ) ≈ b + ∂b/∂ã δ.

IK sample, eq. (4) — least squares plus the culled metric:

    m(δ) = ½‖C_BK(δ)‖² + f_c(F(δ)),    objective ½‖C_BK‖² = f_BK, + f_c(f)      (4)

Where f_c is inactive at the current point this is the Gauss–Newton model of
f_BK, and the f_c term tells the step where the barrier switches on (the plain
residual form [C_BK; √(2 f_c)] has a zero row there, so its steps run into the
barrier and are rejected again and again). The model is minimized in the box
by a few projected Newton steps (no FK solves), the trial motor values are
solved by FK, and the step is accepted on the gain ratio ρ = actual / predicted
decrease; the radius grows on ρ > 0.75 and shrinks on ρ < 0.25, a failed FK
(or a trial beyond a singularity) is a rejection with a much smaller radius —
a wall, never a constant objective. Stops when the target is reached
(½‖C_BK‖² ≤ ``tol``), at a stationary point (projected gradient ≈ 0), or when
neither the model nor the steps make progress any more.

Adversarial sample, eq. (5), from a_IK, same method:

    F(ã) = ψ(f) + w1 α_t ½ Σ_i ((ã_i − ã_IK,i)/ρ_i)² + w2 (α_t/M) Σ_i β(b_i(s))   (5)

with the model m(δ) = ψ(F(δ)) + R1(ã + δ) (exact) + R2(b(δ)).

Scaling (the paper's R1 = ½‖a − a_IK‖² and R2 are in absolute units, which mean
different things on different mechanisms; ψ ~ α_t is large): R1 is measured in
units of ρ_i, the spacing of the target grid mapped to motor i (the spread of
the IK samples in motor i over k − 1, at least 1° or 0.01 L), and both
regularizers are scaled by α_t, so that moving one grid spacing away from its IK
sample costs w1·α_t/2 and reaching the box's boundary costs w2·α_t.

FK of a trial: a predictor–corrector continuation from the last accepted state
that reuses its Jacobian, σ_min and ds/da (the same step rules as
`kinematics.solve_forward_path`: steps ≤ ½σ_min(J_FK), corrections small next
to the prediction), falling back to `solve_forward_path` itself whenever a
step is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .constraints import evaluate, layout, target_jacobian
from .kinematics import solve_forward_path
from .model import Mechanism
from .singularity import SingularityMeasure
from .solvers import levenberg_marquardt, sigma_min
from .state import State, difference, rest_state, retract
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
    #: the local quantities at the sample (Jacobians, σ's, ds/dã), reused by the adversarial sample
    local: "_Local | None" = field(default=None, repr=False, compare=False)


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


# --------------------------------------------------------------------------- FK of trial motor values
#: the step rules of kinematics._path (its defaults), for the reusing predictor-corrector
_BRANCH = 0.5  # steps in ã at most _BRANCH · σ_min(J_FK)
_KAPPA = 0.5  # correction ≤ κ · prediction
_MAX_STATE = 0.1  # ‖Δs‖∞ of a prediction
_FAST_MAX = 0.1  # largest single step in ã
_FAST_STEPS = 4  # more sub-steps than this: leave it to solve_forward_path
_CORRECTOR = 8


def _sensitivity(J: np.ndarray, G: np.ndarray) -> np.ndarray:
    """ds/dtargets = −(JᵀJ)⁻¹ Jᵀ G (eq. 2), SI."""
    try:
        return -np.linalg.solve(J.T @ J, J.T @ G)
    except np.linalg.LinAlgError:
        return -np.linalg.lstsq(J, G, rcond=None)[0]


class _FK:
    """FK at trial motor values, continued from the last accepted (a, s).

    `solve` returns ``(state, J_FK at it)`` or None (cannot be followed: a wall).
    """

    def __init__(self, mech: Mechanism, a: np.ndarray, s: State, J: np.ndarray | None = None):
        self.mech = mech
        self.lay = layout(mech, "fk")
        self.G = target_jacobian(self.lay)
        self.v = -self.G.sum(axis=0)
        self.solves = 0
        self.paths = 0
        self.accept(a, s, J)

    def accept(self, a: np.ndarray, s: State, J: np.ndarray | None = None, dsda: np.ndarray | None = None,
               sigma: float | None = None) -> None:
        self.a, self.s = np.array(a, dtype=float), s
        self.J = evaluate(self.lay, s, self.a)[1] if J is None else J
        self._dsda, self._sigma = dsda, sigma

    @property
    def dsda(self) -> np.ndarray:
        if self._dsda is None:
            self._dsda = _sensitivity(self.J, self.G)
        return self._dsda

    @property
    def sigma(self) -> float:
        if self._sigma is None:
            self._sigma = sigma_min(self.J)
        return self._sigma

    def solve(self, a: np.ndarray):
        self.solves += 1
        a = np.asarray(a, dtype=float)
        out = self._continue(a)
        if out is None:
            self.paths += 1
            # a coarse min_step: an infeasible trial is a wall to back away from, found fast
            res = solve_forward_path(self.mech, a, start=self.s, start_motors=self.a, min_step=1e-4,
                                     corrector_iterations=6)
            if not res.success:
                return None
            J = res.jac if res.jac is not None else evaluate(self.lay, res.x, a)[1]
            out = (res.x, J)
        return out

    def _continue(self, a: np.ndarray):
        """The continuation steps of `solve_forward_path`, reusing J, σ_min, ds/da; None if one is refused."""
        D = a - self.a
        total = float(np.max(np.abs(D * self.v))) if D.size else 0.0
        if total == 0.0:
            return self.s, self.J
        mech, lay = self.mech, self.lay
        s, sig, dsda = self.s, self.sigma, self.dsda
        t = 0.0
        for _ in range(_FAST_STEPS):
            h = min(1.0 - t, _BRANCH * sig / total, _FAST_MAX / total)
            if h * total < 1e-4:  # at a singular point: the path's own rules decide
                return None
            t1 = 1.0 if t + h >= 1.0 - 1e-12 else t + h
            pred = dsda @ ((t1 - t) * D)
            pn = float(np.max(np.abs(pred)))
            if pn > _MAX_STATE:
                return None
            s_pred = retract(mech, s, pred)
            target = a if t1 == 1.0 else self.a + t1 * D
            res = levenberg_marquardt(lambda x, jac: evaluate(lay, x, target, jac), lambda x, d: retract(mech, x, d),
                                      s_pred, tol=1e-12, max_iter=_CORRECTOR, max_step=_MAX_STATE)
            if not res.success:
                return None
            corr = float(np.max(np.abs(difference(mech, res.x, s_pred))))
            moved = float(np.max(np.abs(difference(mech, res.x, s))))
            if corr > max(_KAPPA * pn, 1e-9) or moved > 1.5 * _MAX_STATE:
                return None
            s, t = res.x, t1
            if t1 == 1.0:
                return s, res.jac
            sig = sigma_min(res.jac)
            dsda = _sensitivity(res.jac, self.G)
        return None


# --------------------------------------------------------------------------- f_sing and its gradient (G1)
def _svd_min(J: np.ndarray):
    """σ_min of an m × n matrix with its singular vectors (σ = 0, no vectors, if m < n)."""
    if J.shape[0] < J.shape[1]:
        return 0.0, None, None
    U, S, Vt = np.linalg.svd(J, full_matrices=False)
    return float(S[-1]), U[:, -1], Vt[-1]


def _dsigma(mech: Mechanism, lay, state: State, u, w, directions: np.ndarray) -> np.ndarray:
    """uᵀ (D J(s)[d]) w for each column d of ``directions`` (G1; central differences of J)."""
    grad = np.zeros(directions.shape[1])
    if u is None:
        return grad
    for i in range(directions.shape[1]):
        d = directions[:, i]
        nd = float(np.max(np.abs(d)))
        if nd == 0.0:
            continue
        h = 1e-6 / nd
        Jp = evaluate(lay, retract(mech, state, h * d), None)[1]
        Jm = evaluate(lay, retract(mech, state, -h * d), None)[1]
        grad[i] = float(u @ ((Jp - Jm) @ w)) / (2.0 * h)
    return grad


def _sigma_grad(mech: Mechanism, lay, state: State, J: np.ndarray, directions: np.ndarray, want_grad: bool):
    """σ_min of J and its derivative along each column of ``directions`` (G1)."""
    sigma, u, w = _svd_min(J)
    if not want_grad:
        return sigma, None
    return sigma, _dsigma(mech, lay, state, u, w, directions)


def _inv(x: float) -> float:
    return 1.0 / x if x > 0 else math.inf


class _Local:
    """What the models need at one assembled state: both Jacobians, σ's, ds/dã, and ∂σ/∂ã on demand."""

    def __init__(self, mech: Mechanism, s: State, a: np.ndarray, Jf: np.ndarray | None = None,
                 Jb: np.ndarray | None = None):
        lay_f, lay_b = layout(mech, "fk"), layout(mech, "bk")
        self.mech, self.s, self.a = mech, s, np.asarray(a, dtype=float)
        self.Jf = evaluate(lay_f, s, a)[1] if Jf is None else Jf
        self.Jb = evaluate(lay_b, s, None)[1] if Jb is None else Jb
        G = target_jacobian(lay_f)
        self.v = -G.sum(axis=0)
        self.dsda = _sensitivity(self.Jf, G)  # SI
        self.dsdat = self.dsda / self.v
        self.sf, self._uf, self._wf = _svd_min(self.Jf)
        self.sb, self._ub, self._wb = _svd_min(self.Jb)
        self.f = _inv(self.sf) + _inv(self.sb)
        self._g = None

    @property
    def measure(self) -> SingularityMeasure:
        return SingularityMeasure(self.f, self.sf, self.sb)

    def sigma_gradients(self) -> tuple[np.ndarray, np.ndarray]:
        """(∂σ_F/∂ã, ∂σ_B/∂ã), (G1)."""
        if self._g is None:
            mech = self.mech
            self._g = (_dsigma(mech, layout(mech, "fk"), self.s, self._uf, self._wf, self.dsdat),
                       _dsigma(mech, layout(mech, "bk"), self.s, self._ub, self._wb, self.dsdat))
        return self._g

    def f_gradient(self) -> np.ndarray:
        """∂f_sing/∂ã = −σ_F⁻² ∂σ_F/∂ã − σ_B⁻² ∂σ_B/∂ã."""
        gf, gb = self.sigma_gradients()
        return -(gf / self.sf**2 if self.sf > 0 else 0.0) - (gb / self.sb**2 if self.sb > 0 else 0.0)

    def ee_jacobian(self, lay_b) -> np.ndarray:
        """∂b/∂ã (SI per homogenized motor unit), from the BK rows that carry targets."""
        return (self.Jb[lay_b.target_rows] / (-lay_b.target_scale)[:, None]) @ self.dsdat


def measure_with_gradient(mech: Mechanism, state: State, a: np.ndarray, want_grad: bool = True, *,
                          Jf: np.ndarray | None = None, Jb: np.ndarray | None = None):
    """f_sing, its two σ_min and ∂f/∂ã; also ds/dã and the BK Jacobian (for reuse).

    ``Jf``/``Jb``: the FK/BK Jacobians at ``state`` if already known.
    Returns ``(SingularityMeasure, grad (n_m,) or None, ds_da_tilde (6n, n_m), J_BK)``.
    """
    loc = _Local(mech, state, a, Jf, Jb)
    return loc.measure, (loc.f_gradient() if want_grad else None), loc.dsdat, loc.Jb


def ee_residual(mech: Mechanism, state: State, target: np.ndarray) -> np.ndarray:
    """b(s) − b^t in SI (angles wrapped), read off the BK rows."""
    lay_b = layout(mech, "bk")
    C, _ = evaluate(lay_b, state, target, jac=False)
    return C[lay_b.target_rows] / (-lay_b.target_scale)


def ee_values(lay_b, s: State) -> np.ndarray:
    C, _ = evaluate(lay_b, s, None, jac=False)
    return C[lay_b.target_rows] / (-lay_b.target_scale)


# --------------------------------------------------------------------------- the local models
class _SingModel:
    """F(δ) = 1/(σ_F + g_F·δ) + 1/(σ_B + g_B·δ) with its gradient and Hessian (∞ past a zero)."""

    def __init__(self, loc: _Local):
        self.sf, self.sb = loc.sf, loc.sb
        self.gf, self.gb = loc.sigma_gradients()

    def __call__(self, d: np.ndarray):
        lf = self.sf + float(self.gf @ d)
        lb = self.sb + float(self.gb @ d)
        if lf <= 0.0 or lb <= 0.0:
            return math.inf, None, None, None
        F = 1.0 / lf + 1.0 / lb
        dF = -self.gf / (lf * lf) - self.gb / (lb * lb)
        return F, dF, lf, lb

    def hess(self, lf: float, lb: float) -> np.ndarray:
        return 2.0 * np.outer(self.gf, self.gf) / lf**3 + 2.0 * np.outer(self.gb, self.gb) / lb**3


class _IKModel:
    """m(δ) = ½‖C + J_r δ‖² + f_c(F(δ))  (see module docstring)."""

    def __init__(self, C: np.ndarray, Jr: np.ndarray, sing: _SingModel, th: Thresholds):
        self.C, self.Jr, self.sing, self.th = C, Jr, sing, th
        self.JtJ = Jr.T @ Jr

    def __call__(self, d: np.ndarray):
        F, dF, lf, lb = self.sing(d)
        if not math.isfinite(F):
            return math.inf, None, None
        r = self.C + self.Jr @ d
        fc, fc1, fc2 = self.th.culled3(F)
        val = 0.5 * float(r @ r) + fc
        g = self.Jr.T @ r
        H = self.JtJ
        if fc1 != 0.0 or fc2 != 0.0:
            g = g + fc1 * dF
            H = H + max(fc2, 0.0) * np.outer(dF, dF) + fc1 * self.sing.hess(lf, lb)
        return val, g, H


class _AdvModel:
    """m(δ) = ψ(F(δ)) + R1(ã + δ) + R2(b + ∂b/∂ã δ)  (see module docstring)."""

    def __init__(self, at: np.ndarray, b: np.ndarray, Db: np.ndarray, sing: _SingModel, th: Thresholds,
                 weights: "AdversarialWeights", a_ik: np.ndarray):
        self.at, self.b, self.Db, self.sing, self.th, self.w = at, b, Db, sing, th, weights
        self.a_ik = a_ik
        al = th.alpha_t
        self.c1 = weights.w1 * al
        self.c2 = weights.w2 * al / weights.M
        self.k = np.log(weights.m / weights.M) / np.asarray(weights.eps, dtype=float)

    def __call__(self, d: np.ndarray):
        F, dF, lf, lb = self.sing(d)
        if not math.isfinite(F):
            return math.inf, None, None
        w = self.w
        p, p1, p2 = self.th.psi3(F)
        e = (self.at + d - self.a_ik) / w.rho
        x = self.b + self.Db @ d
        k = self.k
        em = w.M * np.exp(k * (x - w.lower))
        ep = w.M * np.exp(k * (w.upper - x))
        val = p + self.c1 * 0.5 * float(e @ e) + self.c2 * float(np.sum(em + ep))
        g = p1 * dF + self.c1 * e / w.rho + self.c2 * (self.Db.T @ (k * (em - ep)))
        H = (p2 * np.outer(dF, dF) + p1 * self.sing.hess(lf, lb) + np.diag(self.c1 / w.rho**2)
             + self.c2 * (self.Db.T * (k * k * (em + ep))) @ self.Db)
        return val, g, H


def _minimize_model(model, lo: np.ndarray, hi: np.ndarray, max_iter: int = 30):
    """Minimize a small smooth model over the box [lo, hi] ∋ 0: projected Newton with backtracking.

    Indefinite Hessians are made positive (eigenvalues by absolute value, floored).
    Returns ``(δ, m(0) − m(δ))``.
    """
    n = lo.size
    x = np.zeros(n)
    f0, g, H = model(x)
    f = f0
    for _ in range(max_iter):
        act = ((x <= lo) & (g > 0)) | ((x >= hi) & (g < 0))
        free = ~act
        if not free.any():
            break
        gf = g[free]
        if float(np.max(np.abs(gf))) == 0.0:
            break
        Hf = H[np.ix_(free, free)]
        ev, V = np.linalg.eigh(Hf)
        ev = np.maximum(np.abs(ev), 1e-12 * max(1.0, float(np.max(np.abs(ev)))))
        p = np.zeros(n)
        p[free] = -(V @ ((V.T @ gf) / ev))
        slope = float(g @ p)
        if slope >= 0.0:
            p = np.where(free, -g, 0.0)
            slope = float(g @ p)
        t = 1.0
        accepted = False
        for _ in range(40):
            xn = np.clip(x + t * p, lo, hi)
            fn, gn, Hn = model(xn)
            if fn <= f + 1e-4 * float(g @ (xn - x)) and fn < math.inf:
                accepted = True
                break
            t *= 0.5
        if not accepted:
            break
        step = float(np.max(np.abs(xn - x)))
        x, f, g, H = xn, fn, gn, Hn
        if step <= 1e-12 * max(1e-3, float(np.max(hi - lo))):
            break
    return x, f0 - f


def _trust_region(fk: _FK, a0: np.ndarray, point, model_at, *, lo: np.ndarray, hi: np.ndarray, max_step: float,
                  max_iter: int, done=None, ftol: float = 1e-12, xtol: float = 1e-10):
    """Minimize objective(ã) with s(a) by FK: the model trust region of the module docstring.

    ``point(a, s, J)`` → (cost, data) evaluates the objective at an assembled state;
    ``model_at(data, ã)`` → (model, exact gradient at δ = 0); ``done(cost)`` → message
    or None (e.g. target reached). Returns ``(a, s, data, cost, nit, message)``.
    """
    v = fk.v
    a = np.array(a0, dtype=float)
    cost, data = point(a, fk.s, fk.J)
    radius = max_step
    nit = 0
    message = "maximum number of iterations reached"
    lo_t, hi_t = lo * v, hi * v
    while nit < max_iter:
        if done is not None:
            msg = done(cost)
            if msg:
                message = msg
                break
        at = a * v
        model, g = model_at(data, at)
        blocked = ((at <= lo_t) & (g > 0)) | ((at >= hi_t) & (g < 0))
        if float(np.max(np.abs(np.where(blocked, 0.0, g)))) <= 1e-14 * max(1.0, abs(cost)):
            message = "stationary point"
            break
        nit += 1
        improved = False
        while radius > xtol:
            bl = np.maximum(-radius, lo_t - at)
            bu = np.minimum(radius, hi_t - at)
            d, pred = _minimize_model(model, bl, bu)
            step = float(np.max(np.abs(d))) if d.size else 0.0
            if not (pred > ftol * max(abs(cost), 1e-300)) or step <= xtol:
                break  # the model cannot decrease the objective any further
            a_try = np.clip((at + d) / v, lo, hi)
            out = fk.solve(a_try)
            if out is None:  # FK cannot follow: a wall
                radius = 0.25 * step
                continue
            s_t, J_t = out
            cost_t, data_t = point(a_try, s_t, J_t)
            rho = (cost - cost_t) / pred
            if cost_t < cost and rho > 1e-4:
                if rho > 0.75 and step > 0.5 * radius:
                    radius = min(max_step, 2.0 * radius)
                elif rho < 0.25:
                    radius = 0.5 * step
                rel = (cost - cost_t) / max(abs(cost), 1e-300)
                a, cost, data = a_try, cost_t, data_t
                loc = data_t[0]
                fk.accept(a, s_t, J_t, dsda=loc.dsda, sigma=loc.sf)
                improved = True
                break
            radius = 0.25 * step if rho < 0.0 else 0.5 * step
        if not improved:
            message = "converged (no step decreases the objective)"
            break
        if rel <= ftol and step <= 1e3 * xtol:
            message = "converged (step and decrease below tolerance)"
            break
    return a, fk.s, data, cost, nit, message


# --------------------------------------------------------------------------- IK samples (eq. 4)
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
    lo, hi = motor_bounds(mech)
    fk = _FK(mech, a0, s0)
    lay_b = layout(mech, "bk")
    target = np.asarray(target, dtype=float)

    def point(a, s, Jf):
        C, Jb = evaluate(lay_b, s, target)
        loc = _Local(mech, s, a, Jf, Jb)
        fc = float(th.culled3(loc.f)[0])
        return 0.5 * float(C @ C) + fc, (loc, C, fc)

    def model_at(data, at):
        loc, C, fc = data
        m = _IKModel(C, loc.Jb @ loc.dsdat, _SingModel(loc), th)
        return m, m(np.zeros(len(at)))[1]

    def done(cost):
        return "target reached" if cost <= tol else None

    a, s, (loc, C, fc), cost, nit, message = _trust_region(
        fk, a0, point, model_at, lo=lo, hi=hi, max_step=max_step, max_iter=max_iter, done=done)
    res = ee_residual(mech, s, target)
    return IKSample(
        target=target, a=a, state=s, b=target + res, f_bk=0.5 * float(C @ C), residual=res,
        measure=loc.measure, f_sing_culled=float(fc), success=True, nit=nit, nfev=fk.solves, message=message,
        local=loc,
    )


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


def adversarial_sample(
    mech: Mechanism, ik: IKSample, th: Thresholds, weights: AdversarialWeights, *, max_iter: int = 30,
    max_step: float = 0.1,
) -> AdversarialSample:
    """Solve eq. (5) from an IK sample: look for a singularity nearby in the box."""
    lo, hi = motor_bounds(mech)
    loc0 = ik.local
    fk = _FK(mech, ik.a, ik.state, None if loc0 is None else loc0.Jf)
    lay_b = layout(mech, "bk")
    v = fk.v
    a_ik = ik.a * v

    def point(a, s, Jf, loc=None):
        if loc is None:
            loc = _Local(mech, s, a, Jf)
        b = ee_values(lay_b, s)
        return adversarial_objective(th, weights, a * v, a_ik, loc.f, b), (loc, b)

    def model_at(data, at):
        loc, b = data
        m = _AdvModel(at, b, loc.ee_jacobian(lay_b), _SingModel(loc), th, weights, a_ik)
        return m, m(np.zeros(len(at)))[1]

    first = point(ik.a, ik.state, fk.J, loc0)
    cache = {"first": first}

    def point_cached(a, s, J):
        if "first" in cache:
            return cache.pop("first")
        return point(a, s, J)

    a, s, (loc, b), F, nit, message = _trust_region(
        fk, ik.a, point_cached, model_at, lo=lo, hi=hi, max_step=max_step, max_iter=max_iter)
    return AdversarialSample(a=a, state=s, b=b, measure=loc.measure, f_sing_culled=float(th.culled3(loc.f)[0]),
                             objective=float(F), nit=nit, nfev=fk.solves, message=message)


__all__ += ["AdversarialWeights", "ee_residual", "motor_bounds", "ee_values", "adversarial_objective",
            "adversarial_gradient"]
