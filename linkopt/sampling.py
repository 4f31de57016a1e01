r"""IK samples (eq. 4) and adversarial samples (eq. 5) in the target range.

Paper §IV. Motor values are optimized in *homogenized* motor coordinates
ã = a · v (v = 1 for angles, 1/L for prismatic motors); the state follows
by forward kinematics s(a), continued from the last accepted state so that it
stays on the rest pose's assembly branch (never restarted from rest).

Gradients through FK use the implicit function theorem (eq. 2):
ds/da = −(J_FKᵀ J_FK)⁻¹ J_FKᵀ G_FK. For the singularity measure
f = 1/σ_F + 1/σ_B (eq. 3), the derivative of a simple singular value is

    ∂σ/∂ã_i = uᵀ (∂J/∂ã_i) v,   ∂J/∂ã_i = D J(s)[ds/dã_i]                  (G1)

(u, v its singular vectors); the directional derivative of each Jacobian along
ds/dã_i is a forward difference of J along that tangent direction, from the J
already known at s (step 1e-7: relative error ~1e-7, checked against finite
differences of f through FK in the tests) — no extra FK solve.

IK sample, eq. (4): a *model trust region* in ã, motor ranges as bounds, the
step capped at ``max_step`` (‖δ‖∞, radians or L) so that one step cannot leap
across a singularity. The objective is f_BK + f_c(f) = ½‖r‖² with
r = [C_BK(b^t, s(a)); √(2 f_c)] (`ik_residual`); the model at the current
sample keeps f_c exact as a function of linearized singular values,

    m(δ) = ½‖C_BK + J_BK ds/dã δ‖² + f_c(F(δ)),   F(δ) = 1/σ_F(δ) + 1/σ_B(δ),
    σ_F(δ)² = σ_F² + 2σ_F ∂σ_F/∂ã·δ,   σ_B(δ) = σ_B + ∂σ_B/∂ã·δ                 (4')

(F = ∞ where a modelled σ reaches 0; σ_F² is the linear one because a forward
singularity is a fold of the FK in motor space, σ_F ∝ √distance). Where f_c is
inactive this is Gauss–Newton (Levenberg–Marquardt) for f_BK; near the barrier
the model knows where f_c switches on, whereas the Gauss–Newton model of the
√(2 f_c) row is blind on the inactive side, so its steps run into the barrier
and are rejected again and again. The model is minimized in the box by a few
projected Newton steps (no FK solves), the trial motor values are solved by FK,
and the step is accepted on the gain ratio ρ = actual / predicted decrease; the
radius doubles on ρ > 0.75 at the boundary and halves on ρ < 0.25; a failed FK
is a rejection with a quarter of the step as radius — a wall, never a constant
objective. Stops when the target is reached (½‖C_BK‖² ≤ ``tol``), at a
stationary point, or when a step inside the radius decreased the objective by
at most 1e-9 relative (as predicted).

Adversarial sample, eq. (5), from a_IK: projected BFGS (`solvers.minimize_bfgs`)
with a step cap, the gradient by (G1) and eq. 2; an FK failure is f = ∞ (the line
search backs off):

    F(ã) = ψ(f) + w1 α_t ½ Σ_i ((ã_i − ã_IK,i)/ρ_i)² + w2 (α_t/M) Σ_i β(b_i(s))   (5)

Scaling (the paper's R1 = ½‖a − a_IK‖² and R2 are in absolute units, which mean
different things on different mechanisms; ψ ~ α_t is large): R1 is measured in
units of ρ_i, the spacing of the target grid mapped to motor i (the spread of
the IK samples in motor i over k − 1, at least 1° or 0.01 L), and both
regularizers are scaled by α_t, so that moving one grid spacing away from its IK
sample costs w1·α_t/2 and reaching the box's boundary costs w2·α_t.

Locating a singularity (`locate_singularity`, beyond the paper): an adversarial
sample settles where f_sing ≈ α_t (ψ's minimum), some way off the singular set.
To say where the singularity itself is, σ of the flagged Jacobian is driven to
zero by Newton steps on the other side's coordinates, where that Jacobian's
singular set is a regular hypersurface (σ ∝ distance): a forward singularity
(J_FK) is followed in end-effector space by BK, a backward one (J_BK) in motor
space by FK,

    Δṽ = −σ g / ‖g‖²,   g = ∂σ/∂ṽ = uᵀ DJ[ds/dṽ] w   (G1 with ds/dṽ of eq. 2)      (L1)

(ṽ homogenized, ‖Δṽ‖∞ ≤ 0.05, end-effector steps kept in the target box).

FK (and BK) of a trial: `Continuation`, a predictor–corrector continuation from
the last accepted state that reuses its Jacobian, σ_min and ds/dv (the step rules
of `kinematics.solve_forward_path`: steps ≤ ½σ_min, corrections small next to the
prediction), falling back to the path function itself from the last state reached
whenever a step is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .constraints import evaluate, layout, measure, target_jacobian
from .constraints import motor_values as motor_values_of
from .kinematics import solve_backward_path, solve_forward_path
from .model import Mechanism
from .singularity import SingularityMeasure
from .solvers import levenberg_marquardt, min_singular_triplet, minimize_bfgs, sigma_min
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
_BRANCH = 0.5  # steps (homogenized targets) at most _BRANCH · σ_min(J)
_KAPPA = 0.5  # correction ≤ κ · prediction
_MAX_STATE = 0.1  # ‖Δs‖∞ of a prediction
_FAST_MAX = 0.1  # largest single step (the path's first step is 0.05; the rules above keep the branch)
_FAST_STEPS = 32  # more sub-steps than this: leave it to the path function
ADV_FTOL = 1e-8  # adversarial BFGS stops when F decreases by less than this (relative), twice
_CORRECTOR = 8
WALL_FACTOR = 4.0  # FK paths of the samplers stop where f_sing would exceed WALL_FACTOR·α+
_WALL_CORRECTOR = 3  # corrector iterations per step of the fallback path
_WALL_STEP = 1e-4  # min_step of the fallback path (coarse: an infeasible trial is a wall, found fast)


def _sensitivity(J: np.ndarray, G: np.ndarray) -> np.ndarray:
    """ds/dtargets = −(JᵀJ)⁻¹ Jᵀ G (eq. 2), SI."""
    try:
        return -np.linalg.solve(J.T @ J, J.T @ G)
    except np.linalg.LinAlgError:
        return -np.linalg.lstsq(J, G, rcond=None)[0]


class Continuation:
    """FK (``kind="fk"``, values = motors) or BK (``"bk"``, values = end effector) at trial
    values, continued from the last accepted (values, state).

    `solve` returns ``(state, J at it)`` or None (the path cannot be followed: a wall). Its
    steps are those of `kinematics.solve_forward_path` / `solve_backward_path` (steps at
    most ½σ_min(J) and ``_FAST_MAX`` in homogenized units, corrections small next to the
    prediction), reusing the accepted state's Jacobian, σ_min and ds/dv; where a step is
    refused the path function takes over from the last state reached. A trial further along
    a ray on which a path from the same accepted state already stopped is a wall at once
    (line searches shrink the step along one ray: the path would stop at the same place).
    """

    def __init__(self, mech: Mechanism, kind: str, values: np.ndarray, s: State, J: np.ndarray | None = None, *,
                 min_step: float = _WALL_STEP, corrector_iterations: int = 6, sigma_floor: float = 0.0):
        self.mech, self.kind = mech, kind
        self.lay = layout(mech, kind)
        self.G = target_jacobian(self.lay)
        self.v = -self.G.sum(axis=0)  # homogenized units per SI unit
        self._path = solve_forward_path if kind == "fk" else solve_backward_path
        self.min_step, self.corrector_iterations = min_step, corrector_iterations
        self.sigma_floor = sigma_floor
        self.solves = 0
        self.paths = 0
        self.accept(values, s, J)

    def accept(self, values: np.ndarray, s: State, J: np.ndarray | None = None, dsdv: np.ndarray | None = None,
               sigma: float | None = None) -> None:
        self.x, self.s = np.array(values, dtype=float), s
        self.J = evaluate(self.lay, s, self.x)[1] if J is None else J
        self._dsdv, self._sigma = dsdv, sigma
        self._walls: list[tuple[np.ndarray, float]] = []  # (direction, distance) where paths from here stopped

    @property
    def dsdv(self) -> np.ndarray:
        if self._dsdv is None:
            self._dsdv = _sensitivity(self.J, self.G)
        return self._dsdv

    @property
    def floor(self) -> float:
        """σ_min below which a path is a wall: ``sigma_floor``, or half the accepted state's σ_min
        if that is lower already (a path may always leave a near-singular start)."""
        return min(self.sigma_floor, 0.5 * self.sigma) if self.sigma_floor > 0.0 else 0.0

    @property
    def sigma(self) -> float:
        if self._sigma is None:
            self._sigma = sigma_min(self.J)
        return self._sigma

    def solve(self, x: np.ndarray):
        self.solves += 1
        x = np.asarray(x, dtype=float)
        D = (x - self.x) * self.v
        total = float(np.abs(D).max()) if D.size else 0.0
        if total == 0.0:
            return self.s, self.J
        u = D / total
        for wu, wd in self._walls:  # beyond where a path along this ray already stopped: a wall
            if total >= wd and float(np.abs(u - wu).max()) <= 1e-9:
                return None
        t, s_mid, out = self._continue(x, total)
        if out is None:
            self.paths += 1
            x_mid = self.x + t * (x - self.x)
            res = self._path(self.mech, x, s_mid, x_mid, min_step=self.min_step,
                             corrector_iterations=self.corrector_iterations, min_sigma=self.floor)
            if not res.success:
                self._walls.append((u, (t + (1.0 - t) * res.fraction) * total))
                return None
            J = res.jac if res.jac is not None else evaluate(self.lay, res.x, x)[1]
            out = (res.x, J)
        return out

    def _continue(self, x: np.ndarray, total: float):
        """The continuation steps from the accepted state, reusing its J, σ_min and ds/dv.
        Returns ``(t, state at t, None)`` where a step is refused (the path takes over from
        there), or ``(1, state, (state, J))``."""
        D = x - self.x
        mech, lay = self.mech, self.lay
        s, sig, dsdv = self.s, self.sigma, self.dsdv
        t = 0.0
        for _ in range(_FAST_STEPS):
            if _BRANCH * sig < self.min_step:  # at a singular point: the path's own rules decide
                break
            h = min(1.0 - t, _BRANCH * sig / total, _FAST_MAX / total)
            t1 = 1.0 if t + h >= 1.0 - 1e-12 else t + h
            pred = dsdv @ ((t1 - t) * D)
            pn = float(np.abs(pred).max())
            if pn > _MAX_STATE:
                break
            s_pred = retract(mech, s, pred)
            target = x if t1 == 1.0 else self.x + t1 * D
            # intermediate states only carry the next prediction: a looser tolerance there
            res = levenberg_marquardt(lambda y, jac: evaluate(lay, y, target, jac), lambda y, d: retract(mech, y, d),
                                      s_pred, tol=1e-12 if t1 == 1.0 else 1e-9, max_iter=_CORRECTOR,
                                      max_step=_MAX_STATE)
            if not res.success:
                break
            corr = float(np.abs(difference(mech, res.x, s_pred)).max())
            moved = float(np.abs(difference(mech, res.x, s)).max())
            if corr > max(_KAPPA * pn, 1e-9) or moved > 1.5 * _MAX_STATE:
                break
            s, t = res.x, t1
            if t1 == 1.0:
                return t, s, (s, res.jac)
            sig = sigma_min(res.jac)
            dsdv = _sensitivity(res.jac, self.G)
        return t, s, None


class _FK(Continuation):
    """FK at trial motor values ``a``, continued from the last accepted (a, s) (see `Continuation`)."""

    def __init__(self, mech: Mechanism, a: np.ndarray, s: State, J: np.ndarray | None = None,
                 th: Thresholds | None = None):
        # f_sing ≥ 1/σ_min(J_FK): past WALL_FACTOR·α+ no sample of eq. 4-5 can gain, so paths
        # that come that close to a forward singularity are walls (found in a few steps, not dozens)
        floor = 0.0 if th is None else 1.0 / (WALL_FACTOR * th.alpha_plus)
        super().__init__(mech, "fk", a, s, J, sigma_floor=floor, corrector_iterations=_WALL_CORRECTOR)

    @property
    def a(self) -> np.ndarray:
        return self.x

    def accept(self, a, s, J=None, dsda=None, sigma=None) -> None:
        super().accept(a, s, J, dsda, sigma)


# --------------------------------------------------------------------------- f_sing and its gradient (G1)
def _svd_min(J: np.ndarray):
    """σ_min of an m × n matrix with its singular vectors (σ = 0, no vectors, if m < n)."""
    if J.shape[0] < J.shape[1]:
        return 0.0, None, None
    return min_singular_triplet(J)


def _inv(x: float) -> float:
    return 1.0 / x if x > 0 else math.inf


#: tangent step of the forward differences of J in (G1): truncation ~ h, rounding ~ 1e-16/h
_FD_STEP = 1e-7


def _sigma_derivatives(mech: Mechanism, s: State, D: np.ndarray, pairs) -> list[np.ndarray]:
    """(G1) along each column D_i (6n,) of D: ∂σ/∂t_i = uᵀ (J(retract(s, h D_i)) − J) w / h, a
    forward difference with h = _FD_STEP/‖D_i‖∞, for each ``(layout, J, u, w)`` in ``pairs``
    (J at s, u and w σ_min's singular vectors, None: a zero derivative); one retraction per column."""
    out = [np.zeros(D.shape[1]) for _ in pairs]
    for i in range(D.shape[1]):
        d = D[:, i]
        nd = float(np.abs(d).max())
        if nd == 0.0:
            continue
        h = _FD_STEP / nd
        sp = retract(mech, s, h * d)
        for g, (lay, J, u, w) in zip(out, pairs):
            if u is not None:
                g[i] = float(u @ ((evaluate(lay, sp, None)[1] - J) @ w)) / h
    return out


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
        self.sf, self.sb = sigma_min(self.Jf), sigma_min(self.Jb)  # the singular vectors: on demand
        self.f = _inv(self.sf) + _inv(self.sb)
        self._g = None

    @property
    def measure(self) -> SingularityMeasure:
        return SingularityMeasure(self.f, self.sf, self.sb)

    def sigma_gradients(self) -> tuple[np.ndarray, np.ndarray]:
        """(∂σ_F/∂ã, ∂σ_B/∂ã), (G1): forward differences of both Jacobians along each ds/dã_i."""
        if self._g is None:
            mech = self.mech
            _, uf, wf = _svd_min(self.Jf)
            _, ub, wb = _svd_min(self.Jb)
            gf, gb = _sigma_derivatives(mech, self.s, self.dsdat, [(layout(mech, "fk"), self.Jf, uf, wf),
                                                                    (layout(mech, "bk"), self.Jb, ub, wb)])
            self._g = (gf, gb)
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


# --------------------------------------------------------------------------- the local models
class _SingModel:
    """F(δ) = 1/σ_F(δ) + 1/σ_B(δ), with σ_F(δ)² = σ_F² + 2σ_F g_F·δ and σ_B(δ) = σ_B + g_B·δ;
    its gradient and Hessian (F = ∞ where a modelled σ reaches 0).

    σ_F² is the linear one because a forward singularity is a fold of the FK in motor space,
    where σ_F ∝ √(distance); a backward one is regular for the FK, σ_B ∝ distance. Both agree
    with σ's gradient at δ = 0.
    """

    def __init__(self, loc: _Local):
        self.sf, self.sb = loc.sf, loc.sb
        self.gf, self.gb = loc.sigma_gradients()
        self.cf = 2.0 * self.sf * self.gf  # ∂(σ_F²)/∂δ

    def __call__(self, d: np.ndarray):
        qf = self.sf * self.sf + float(self.cf @ d)
        lb = self.sb + float(self.gb @ d)
        if qf <= 0.0 or lb <= 0.0:
            return math.inf, None, None, None
        rf = 1.0 / math.sqrt(qf)
        F = rf + 1.0 / lb
        dF = -0.5 * rf / qf * self.cf - self.gb / (lb * lb)
        return F, dF, qf, lb

    def hess(self, qf: float, lb: float) -> np.ndarray:
        return 0.75 * np.outer(self.cf, self.cf) / qf**2.5 + 2.0 * np.outer(self.gb, self.gb) / lb**3


class _IKModel:
    """m(δ) = ½‖C + J_r δ‖² + f_c(F(δ))  (see module docstring); without ``sing``, Gauss–Newton
    for f_BK alone (where f_sing is far below α−)."""

    def __init__(self, C: np.ndarray, Jr: np.ndarray, sing: _SingModel | None, th: Thresholds):
        self.C, self.Jr, self.sing, self.th = C, Jr, sing, th
        self.JtJ = Jr.T @ Jr

    def __call__(self, d: np.ndarray):
        r = self.C + self.Jr @ d
        if self.sing is None:
            return 0.5 * float(r @ r), self.Jr.T @ r, self.JtJ
        F, dF, lf, lb = self.sing(d)
        if not math.isfinite(F):
            return math.inf, None, None
        fc, fc1, fc2 = self.th.culled3(F)
        val = 0.5 * float(r @ r) + fc
        g = self.Jr.T @ r
        H = self.JtJ
        if fc1 != 0.0 or fc2 != 0.0:
            g = g + fc1 * dF
            H = H + max(fc2, 0.0) * np.outer(dF, dF) + fc1 * self.sing.hess(lf, lb)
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
        if float(np.abs(gf).max()) == 0.0:
            break
        Hf = H[np.ix_(free, free)]
        ev, V = np.linalg.eigh(Hf)
        ev = np.maximum(np.abs(ev), 1e-12 * max(1.0, float(np.abs(ev).max())))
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
        step = float(np.abs(xn - x).max())
        x, f, g, H = xn, fn, gn, Hn
        if step <= 1e-12 * max(1e-3, float(np.max(hi - lo))):
            break
    return x, f0 - f


def _trust_region(fk: _FK, a0: np.ndarray, point, model_at, *, lo: np.ndarray, hi: np.ndarray, max_step: float,
                  max_iter: int, done=None, barrier=None, rtol: float = 1e-9, xtol: float = 1e-10):
    """Minimize objective(ã) with s(a) by FK: the model trust region of the module docstring.

    ``point(a, s, J)`` → (cost, data) evaluates the objective at an assembled state (data[0]
    its `_Local`); ``model_at(data, ã, full)`` → (model, exact gradient at δ = 0, whether it is
    the full model); ``barrier(data)``: whether a rejected trial ran into a term the reduced
    model leaves out (the model is then rebuilt in full); ``done(cost)`` → message or None
    (e.g. target reached). Converged when a step that the radius did not limit
    decreased the objective by at most ``rtol`` (relative; the model predicted as little), or
    when no step of at least ``xtol`` can decrease it. Returns ``(a, s, data, cost, nit, message)``.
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
        model, g, full = model_at(data, at, False)
        blocked = ((at <= lo_t) & (g > 0)) | ((at >= hi_t) & (g < 0))
        if float(np.abs(np.where(blocked, 0.0, g)).max()) <= 1e-14 * max(1.0, abs(cost)):
            message = "stationary point"
            break
        nit += 1
        scale = max(abs(cost), 1e-300)
        improved = False
        while radius > xtol:
            bl = np.maximum(-radius, lo_t - at)
            bu = np.minimum(radius, hi_t - at)
            d, pred = _minimize_model(model, bl, bu)
            step = float(np.abs(d).max()) if d.size else 0.0
            if not pred > 1e-3 * rtol * scale or step <= xtol:
                break  # the model cannot decrease the objective any further
            a_try = np.clip((at + d) / v, lo, hi)
            out = fk.solve(a_try)
            if out is None:  # FK cannot follow: a wall (beyond a fold, which the full model sees)
                radius = 0.25 * step
                if not full:
                    model, g, full = model_at(data, at, True)
                continue
            s_t, J_t = out
            cost_t, data_t = point(a_try, s_t, J_t)
            rho = (cost - cost_t) / pred
            if not full and barrier is not None and cost_t >= cost and barrier(data_t):
                model, g, full = model_at(data, at, True)  # try again with the full model
                continue
            if cost_t < cost and rho > 1e-4:
                interior = step < 0.99 * radius
                if rho > 0.75 and not interior:
                    radius = min(max_step, 2.0 * radius)
                elif rho < 0.25:
                    radius = 0.5 * step
                rel = (cost - cost_t) / scale
                a, cost, data = a_try, cost_t, data_t
                loc = data_t[0]
                fk.accept(a, s_t, J_t, dsda=loc.dsda, sigma=loc.sf)
                improved = True
                break
            radius = 0.25 * step if rho < 0.0 else 0.5 * step
        if not improved:
            message = "converged (no step decreases the objective)"
            break
        if interior and rel <= rtol and pred <= 2.0 * rtol * scale:
            message = "converged (decrease below tolerance)"
            break
    return a, fk.s, data, cost, nit, message


# --------------------------------------------------------------------------- IK samples (eq. 4)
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
    loc = _Local(mech, state, a, None, Jb)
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
) -> IKSample:
    """Solve eq. (4) for one target ``b^t`` (SI), from ``start`` (default: rest).

    ``start_a`` without ``start_state``: the start is the FK of ``start_a`` continued from
    rest (rest itself if that path cannot be followed).
    """
    if start_state is None:
        s0, a0 = rest_state(mech), np.zeros(mech.n_motors)
        if start_a is not None and np.any(np.asarray(start_a, dtype=float) != 0.0):
            path = solve_forward_path(mech, np.asarray(start_a, dtype=float))
            if path.success:
                s0, a0 = path.x, np.asarray(start_a, dtype=float)
    else:
        s0 = start_state
        a0 = motor_values_of(mech, s0) if start_a is None else np.asarray(start_a, dtype=float)
    lo, hi = motor_bounds(mech)
    fk = _FK(mech, a0, s0, th=th)
    lay_b = layout(mech, "bk")
    target = np.asarray(target, dtype=float)

    def point(a, s, Jf):
        C, Jb = evaluate(lay_b, s, target)
        loc = _Local(mech, s, a, Jf, Jb)
        fc = float(th.culled3(loc.f)[0])
        return 0.5 * float(C @ C) + fc, (loc, C, fc)

    def model_at(data, at, full):
        loc, C, fc = data
        full = full or loc.f >= _FAR * th.alpha_minus
        m = _IKModel(C, loc.Jb @ loc.dsdat, _SingModel(loc) if full else None, th)
        return m, m(np.zeros(len(at)))[1], full

    def done(cost):
        return "target reached" if cost <= tol else None

    a, s, (loc, C, fc), cost, nit, message = _trust_region(
        fk, a0, point, model_at, lo=lo, hi=hi, max_step=max_step, max_iter=max_iter, done=done,
        barrier=lambda data: data[2] > 0.0)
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


def adversarial_value(mech: Mechanism, state: State, a: np.ndarray, a_ik: np.ndarray, th: Thresholds,
                      weights: AdversarialWeights, *, J: np.ndarray | None = None, local: "_Local | None" = None,
                      want_grad: bool = True):
    """F of eq. (5) at an assembled state with motors ``a`` (SI) and its gradient in ã.

    ``a_ik``: the IK sample's motors (SI). Returns ``(F, ∂F/∂ã or None, local, b)``; F = ∞ where
    f_sing is (a σ_min is 0).
    """
    lay_b = layout(mech, "bk")
    loc = _Local(mech, state, a, J) if local is None else local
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
    max_step: float = 0.1,
) -> AdversarialSample:
    """Solve eq. (5) from an IK sample: look for a singularity nearby in the box (projected BFGS)."""
    lo, hi = motor_bounds(mech)
    loc0 = ik.local
    fk = _FK(mech, ik.a, ik.state, None if loc0 is None else loc0.Jf, th=th)
    lay_b = layout(mech, "bk")
    v = fk.v
    a_ik = ik.a * v
    cache: dict[bytes, tuple] = {}

    def parts(x, s, J, loc=None):
        a = x / v
        F, g, loc, b = adversarial_value(mech, s, a, ik.a, th, weights, J=J, local=loc)
        if not math.isfinite(F):
            return None
        cache[x.tobytes()] = (a, s, J, loc, b, F)
        return F, g

    def fun(x):
        if np.array_equal(x, fk.a * v):
            out = parts(x, fk.s, fk.J, loc0 if np.array_equal(fk.a, ik.a) else None)
        else:
            sol = fk.solve(x / v)
            out = None if sol is None else parts(x, *sol)
        return (np.inf, None) if out is None else out

    last = {}

    def accept(x):
        a, s, J, loc, b, F = last["x"] = cache[x.tobytes()]
        fk.accept(a, s, J, dsda=loc.dsda, sigma=loc.sf)
        cache.clear()

    res = minimize_bfgs(fun, a_ik, lower=lo * v, upper=hi * v, max_step=max_step, max_iter=max_iter,
                        ftol=ADV_FTOL, gtol=1e-5 * max(1.0, th.alpha_t), on_accept=accept)
    if "x" in last:
        a, s, J, loc, b, F = last["x"]
    else:  # no step was taken: the IK sample itself
        a, s = fk.a, fk.s
        loc = loc0 if loc0 is not None else _Local(mech, s, a, fk.J)
        b = measure(lay_b, s)
        F = res.cost
    return AdversarialSample(a=a, state=s, b=b, measure=loc.measure, f_sing_culled=float(th.culled3(loc.f)[0]),
                             objective=float(F), nit=res.nit, nfev=fk.solves, message=res.message)


__all__ += ["Continuation", "ik_residual", "adversarial_value", "AdversarialWeights", "ee_residual", "motor_bounds", "adversarial_objective",
            "adversarial_gradient"]


# --------------------------------------------------------------------------- locating a singularity (L1)
@dataclass
class SingularPoint:
    """Where a singularity was located from a sample (`locate_singularity`)."""

    kind: str  # "forward" (σ_min of J_FK → 0) or "backward" (J_BK)
    a: np.ndarray  # motors (SI)
    b: np.ndarray  # end effector (SI)
    state: State
    sigma: float  # σ_min of the flagged Jacobian there
    sigma_start: float
    success: bool  # σ fell below ``rtol`` × its start value
    nit: int
    message: str


def locate_singularity(mech: Mechanism, state: State, kind: str, *, lower: np.ndarray | None = None,
                       upper: np.ndarray | None = None, rtol: float = 1e-6, max_iter: int = 40,
                       max_step: float = 0.05) -> SingularPoint:
    """Newton steps (L1) from an assembled ``state`` to the nearest point where the
    ``kind`` ("forward"/"backward") Jacobian is singular. ``lower``/``upper``: a box
    (SI) for the walked coordinates (the target box for a forward singularity)."""
    if kind not in ("forward", "backward"):
        raise ValueError(f"kind must be 'forward' or 'backward', not {kind!r}")
    sing_lay = layout(mech, "fk" if kind == "forward" else "bk")
    walk = "bk" if kind == "forward" else "fk"
    # the walked coordinates' box: the target box (or none) for end-effector values, motor ranges for motors
    lo_b, hi_b = motor_bounds(mech) if kind == "backward" else (lower, upper)
    cont = Continuation(mech, walk, measure(layout(mech, walk), state), state)
    v = cont.v

    def sigma_and_grad(s, dsdv):
        _, J = evaluate(sing_lay, s, None)
        sig, u, w = _svd_min(J)
        if u is None:
            return 0.0, np.zeros(dsdv.shape[1])
        (g,) = _sigma_derivatives(mech, s, dsdv / v, [(sing_lay, J, u, w)])  # per homogenized unit
        return sig, g

    sig, g = sigma_and_grad(cont.s, cont.dsdv)
    sig0, nit, message = sig, 0, "iteration limit reached"
    while nit < max_iter:
        if sig <= rtol * sig0:
            message = "σ_min fell below its tolerance"
            break
        gg = float(g @ g)
        if gg == 0.0:
            message = "σ_min is stationary"
            break
        step = -sig * g / gg  # homogenized
        big = float(np.abs(step).max())
        if big > max_step:
            step *= max_step / big
        accepted = False
        for _ in range(12):
            x = cont.x + step / v
            if lo_b is not None:
                x = np.clip(x, lo_b, hi_b)
            if np.array_equal(x, cont.x):
                break
            sol = cont.solve(x)
            if sol is not None:
                s_new, J_new = sol
                dsdv = _sensitivity(J_new, cont.G)
                sig_new, g_new = sigma_and_grad(s_new, dsdv)
                if sig_new < sig:
                    cont.accept(x, s_new, J_new, dsdv=dsdv)
                    sig, g, accepted = sig_new, g_new, True
                    break
            step *= 0.5
        nit += 1
        if not accepted:
            message = "no step decreases σ_min (the box's edge, or a minimum of σ_min above 0)"
            break
    s = cont.s
    return SingularPoint(kind, motor_values_of(mech, s), measure(layout(mech, "bk"), s), s, float(sig),
                         float(sig0), bool(sig <= rtol * sig0), nit, message)


__all__ += ["SingularPoint", "locate_singularity"]
