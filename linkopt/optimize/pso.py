r"""Particle swarm optimization mixed with gradient steps (paper §V; Kennedy & Eberhart 1995).

Generic: knows nothing of linkages. Minimizes F(x) over a box [lower, upper]
(d-dimensional), in *scaled* coordinates u = (x − lower)/(upper − lower) ∈ [0, 1]^d.

Per iteration k, each particle i either (probability ``gradient_probability``,
when its last evaluation came with a gradient) takes a gradient step

    u_i ← clip(u_i − η_g ∇_u F(u_i)),   ‖η_g ∇_u F‖ capped at ``gradient_step``     (PS1)

or a PSO step with inertia w_k decreasing linearly from w_0 to w_1 over
``inertia_iterations``:

    v_i ← w_k v_i + c1 r1 (p_i − u_i) + c2 r2 (g − u_i),   u_i ← clip(u_i + λ v_i)   (PS2)

(r1, r2 ~ U(0,1)^d, p_i the particle's best, g the swarm's best, λ the learning
rate; a coordinate clipped at a bound has its velocity zeroed). Particle 0
starts at x0, the others uniformly within ±``init_spread`` (scaled) around it.

Constraints, feasibility first (Deb 2000): `tell` may flag each value as
*feasible* and give each point a constraint *violation* v ≥ 0 (0 for feasible points), a number
or a vector (v_1, …, v_k) compared lexicographically (the first differing component decides). A
feasible point beats an infeasible one whatever their values; two feasible points compare by
value; two infeasible points compare by violation first, then by value: the comparison key is

    (infeasible, v, F)   compared lexicographically, smaller is better.                   (PS3)

Without flags every point is feasible and this is plain minimization; without violations every
infeasible point has v = 0 and compares by value.

Ask/tell interface: `ask()` gives the positions to evaluate and, for each,
whether a gradient is wanted (decided now, for the next step, from the same
random stream), `tell(values, gradients)` updates the bests. All randomness
comes from one `numpy.random.Generator`, drawn in the same order whatever
evaluates the particles, so a seed reproduces a run; `state_dict()` /
`from_state_dict()` capture everything for checkpoints.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["PSOConfig", "PSO", "minimize", "better", "best_of"]


def _columns(violation, n: int) -> np.ndarray:
    """Violations as an ``(n, k)`` array (a number or an ``(n,)`` array: k = 1)."""
    v = np.asarray(violation, dtype=float)
    if v.ndim == 0:
        v = np.full(n, float(v))
    return v.reshape(n, -1) if v.ndim == 1 else v


def _lex_less(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Row-wise a < b lexicographically, for ``(n, k)`` arrays (inf == inf)."""
    differ = a != b
    first = np.argmax(differ, axis=1)
    rows = np.arange(a.shape[0])
    return differ.any(axis=1) & (a[rows, first] < b[rows, first])


def better(f, feasible, f_ref, feasible_ref, violation=0, violation_ref=0):
    """Deb's rule (PS3), elementwise: is (f, feasible, violation) better than the reference? A
    feasible point beats an infeasible one; two feasible ones compare by value, two infeasible
    ones by violation (lexicographically, for vectors), then by value."""
    f, feasible = np.asarray(f), np.asarray(feasible, dtype=bool)
    feasible_ref = np.asarray(feasible_ref, dtype=bool)
    n = max(f.size, feasible.size, feasible_ref.size, np.asarray(f_ref).size)
    fb, rb = np.broadcast_to(feasible, (n,)), np.broadcast_to(feasible_ref, (n,))
    v = np.where(fb[:, None], 0.0, _columns(np.broadcast_to(violation, np.shape(violation) or (n,)), n))
    v_ref = np.where(rb[:, None], 0.0, _columns(np.broadcast_to(violation_ref, np.shape(violation_ref) or (n,)), n))
    less, same = _lex_less(v, v_ref), ~(v != v_ref).any(axis=1)
    out = (fb & ~rb) | ((fb == rb) & less) | ((fb == rb) & same & (np.broadcast_to(f, (n,)) < np.asarray(f_ref)))
    return out if np.ndim(f) or np.ndim(f_ref) or np.ndim(feasible) else bool(out[0])


def best_of(f, feasible, violation=None) -> int:
    """Index of the best point by Deb's rule (PS3): feasible first, then the least violation
    (lexicographically), then the lowest value."""
    feasible = np.asarray(feasible, dtype=bool)
    n = feasible.size
    v = np.zeros((n, 1)) if violation is None else np.where(feasible[:, None], 0.0, _columns(violation, n))
    return int(np.lexsort((np.asarray(f), *v.T[::-1], ~feasible))[0])


@dataclass
class PSOConfig:
    particles: int = 20
    iterations: int = 100
    inertia: tuple[float, float] = (0.9, 0.4)
    inertia_iterations: int = 100
    c1: float = 2.0
    c2: float = 2.0
    learning_rate: float = 1.0
    gradient_probability: float = 0.5
    gradient_step: float = 0.05  # cap on ‖Δu‖ of a gradient step (scaled units)
    gradient_rate: float = 1.0  # η_g
    init_spread: float = 0.1
    max_velocity: float = 0.5  # cap on |v| per coordinate (scaled units)


class PSO:
    """Ask/tell PSO with optional gradient steps (see module docstring)."""

    def __init__(self, lower, upper, x0, config: PSOConfig, rng: np.random.Generator | int | None = None):
        self.lower = np.asarray(lower, dtype=float)
        self.upper = np.asarray(upper, dtype=float)
        self.width = self.upper - self.lower
        if np.any(self.width <= 0):
            raise ValueError("every bound needs lower < upper")
        self.cfg = config
        self.rng = rng if isinstance(rng, np.random.Generator) else np.random.default_rng(rng)
        P, d = config.particles, self.lower.size
        u0 = np.clip((np.asarray(x0, dtype=float) - self.lower) / self.width, 0.0, 1.0)
        U = u0 + self.rng.uniform(-config.init_spread, config.init_spread, size=(P, d))
        U[0] = u0
        self.u = np.clip(U, 0.0, 1.0)
        self.v = np.zeros((P, d))
        self.best_u = self.u.copy()
        self.best_f = np.full(P, np.inf)
        self.best_feasible = np.zeros(P, dtype=bool)
        self.best_violation = np.full((P, 1), np.inf)  # the bests' constraint violations (PS3), (P, k); none: inf
        self.grad = np.full((P, d), np.nan)  # ∇_u F at the last evaluation (NaN: none)
        self.iteration = 0  # completed iterations
        self.evaluations = 0
        self.want_grad = self.rng.uniform(size=P) < config.gradient_probability
        self._pending = True  # the current positions await evaluation

    # -- scaled <-> original ----------------------------------------------------
    def to_x(self, u: np.ndarray) -> np.ndarray:
        return self.lower + u * self.width

    def best_index(self) -> int:
        """The swarm's best particle: feasible first, then the least violation, then the lowest value."""
        return best_of(self.best_f, self.best_feasible, self.best_violation)

    @property
    def global_best(self) -> tuple[np.ndarray, float]:
        i = self.best_index()
        return self.to_x(self.best_u[i]), float(self.best_f[i])

    def inertia(self) -> float:
        w0, w1 = self.cfg.inertia
        k = min(self.iteration, max(1, self.cfg.inertia_iterations))
        return w0 + (w1 - w0) * k / max(1, self.cfg.inertia_iterations)

    # -- ask / tell -----------------------------------------------------------
    def ask(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions (P, d) in original units to evaluate, and whether a gradient is wanted."""
        if not self._pending:
            self._move()
            self._pending = True
        return self.to_x(self.u), self.want_grad.copy()

    def tell(self, values, gradients=None, feasible=None, violation=None) -> None:
        """Objective values (P,) at the asked positions, gradients ∇_x F (P, d) or NaN rows,
        whether each point is feasible (P,) bool (default: all are) and the infeasible points'
        constraint violations ≥ 0, (P,) or (P, k) (default 0), ranked as in (PS3)."""
        f = np.asarray(values, dtype=float)
        f = np.where(np.isfinite(f), f, np.inf)
        feas = np.ones(f.shape, dtype=bool) if feasible is None else np.asarray(feasible, dtype=bool)
        viol = _columns(np.zeros(f.shape) if violation is None else violation, f.size)
        if viol.shape[1] != self.best_violation.shape[1]:  # the first violations told set k
            self.best_violation = np.full(viol.shape, np.inf)
        viol = np.where(feas[:, None], 0.0, viol)
        up = better(f, feas, self.best_f, self.best_feasible, viol, self.best_violation)
        self.best_f[up] = f[up]
        self.best_feasible[up] = feas[up]
        self.best_violation[up] = viol[up]
        self.best_u[up] = self.u[up]
        g = np.full_like(self.u, np.nan) if gradients is None else np.asarray(gradients, dtype=float) * self.width
        self.grad = g
        self.evaluations += len(f)
        self.iteration += 1
        self._pending = False

    def _move(self) -> None:
        cfg = self.cfg
        P, d = self.u.shape
        gi = self.best_index()
        r1 = self.rng.uniform(size=(P, d))
        r2 = self.rng.uniform(size=(P, d))
        w = self.inertia()
        v_new = w * self.v + cfg.c1 * r1 * (self.best_u - self.u) + cfg.c2 * r2 * (self.best_u[gi] - self.u)
        v_new = np.clip(v_new, -cfg.max_velocity, cfg.max_velocity)
        use_grad = self.grad_step_mask()
        step = np.where(use_grad[:, None], 0.0, cfg.learning_rate * v_new)
        if use_grad.any():
            g = np.nan_to_num(self.grad[use_grad])
            dg = -cfg.gradient_rate * g
            n = np.linalg.norm(dg, axis=1, keepdims=True)
            dg = np.where(n > cfg.gradient_step, dg * cfg.gradient_step / np.where(n > 0, n, 1.0), dg)
            step[use_grad] = dg
        self.v = np.where(use_grad[:, None], self.v, v_new)
        u_new = self.u + step
        clipped = (u_new < 0.0) | (u_new > 1.0)
        self.u = np.clip(u_new, 0.0, 1.0)
        self.v[clipped] = 0.0
        # decide now (same random stream, fixed order) which particles step by gradient next,
        # so that their coming evaluation computes the gradient
        self.want_grad = self.rng.uniform(size=P) < cfg.gradient_probability

    def grad_step_mask(self) -> np.ndarray:
        """Particles whose next move is a gradient step: chosen, and a gradient is known."""
        return self.want_grad & np.all(np.isfinite(self.grad), axis=1)

    # -- checkpoints ------------------------------------------------------------
    def state_dict(self) -> dict:
        return {
            "lower": self.lower.tolist(), "upper": self.upper.tolist(), "config": asdict(self.cfg),
            "rng": self.rng.bit_generator.state, "u": self.u.tolist(), "v": self.v.tolist(),
            "best_u": self.best_u.tolist(), "best_f": [None if not np.isfinite(x) else float(x) for x in self.best_f],
            "best_feasible": self.best_feasible.tolist(),
            "best_violation": [[None if not np.isfinite(x) else float(x) for x in row] for row in self.best_violation],
            "grad": [[None if not np.isfinite(x) else float(x) for x in row] for row in self.grad],
            "iteration": self.iteration, "evaluations": self.evaluations,
            "want_grad": self.want_grad.tolist(), "pending": self._pending,
        }

    @classmethod
    def from_state_dict(cls, d: dict) -> "PSO":
        cfg = PSOConfig(**{**d["config"], "inertia": tuple(d["config"]["inertia"])})
        self = cls.__new__(cls)
        self.lower, self.upper = np.array(d["lower"]), np.array(d["upper"])
        self.width = self.upper - self.lower
        self.cfg = cfg
        self.rng = np.random.default_rng()
        self.rng.bit_generator.state = d["rng"]
        self.u, self.v = np.array(d["u"], dtype=float), np.array(d["v"], dtype=float)
        self.best_u = np.array(d["best_u"], dtype=float)
        self.best_f = np.array([np.inf if x is None else x for x in d["best_f"]], dtype=float)
        self.best_feasible = np.array(d.get("best_feasible", [True] * len(self.best_f)), dtype=bool)
        self.best_violation = np.array([[np.inf if x is None else x for x in row] for row in d["best_violation"]],
                                       dtype=float).reshape(len(self.best_f), -1)
        self.grad = np.array([[np.nan if x is None else x for x in row] for row in d["grad"]], dtype=float)
        self.iteration, self.evaluations = int(d["iteration"]), int(d["evaluations"])
        self.want_grad = np.array(d["want_grad"], dtype=bool)
        self._pending = bool(d["pending"])
        return self


def minimize(fun, lower, upper, x0, config: PSOConfig, seed=None, grad=None, callback=None):
    """Serial driver: minimize ``fun(x)`` (and optional ``grad(x)``) for ``config.iterations``.

    Returns ``(x_best, f_best, pso)``. ``callback(pso)`` after each iteration; returning
    True stops.
    """
    pso = PSO(lower, upper, x0, config, seed)
    for _ in range(config.iterations):
        X, want = pso.ask()
        F = np.array([fun(x) for x in X])
        G = None
        if grad is not None:
            G = np.array([grad(x) if w else np.full(len(x), np.nan) for x, w in zip(X, want)])
        pso.tell(F, G)
        if callback is not None and callback(pso):
            break
    x, f = pso.global_best
    return x, f, pso
