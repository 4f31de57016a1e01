r"""A test-only objective term, to show that a term is one module (tests/test_toy_term.py): it registers itself
at import, touches no file of the package, and appears in check's JSON, table and verdict, in the
optimizer's history, checkpoint and ranking, and in the certificate's reasons.

How far an end of the linkage strays: at each IK sample s_t (it needs the reachability term's samples),
the distance between the first and the last joint's anchors on the last joint's body B,

    d_t = ‖(x_B + R_B r_last) − (x_A0 + R_A0 r_first)‖,     f_toy = w · 1/#t Σ_t (d_t / L)²

(r the joints' rest locations, which the design moves; L the reference length; w ``terms.toy.weight``).
It passes when every d_t ≤ ``terms.toy.reach`` (m); its violation, the samples beyond that, ranks
failing designs after the targets out of reach. Partial gradient with the motors frozen: central
differences of d_t over the designs p ± h eᵢ at the states s ⊕ ±h ds/dpᵢ (`FrozenDesign`).
It applies only when the run configuration has a ``terms: {toy: {...}}`` block.
"""

from __future__ import annotations

import math

import numpy as np

from linkopt.analysis import Term, register_term
from linkopt.analysis.objective import Column, Setting, TermResult
from linkopt.kinematics import retract
from linkopt.model import GROUND, number_text, point_text


def _anchor(mech, state, body: int, r) -> np.ndarray:
    if body == GROUND:
        return np.asarray(r, dtype=float)
    return state.positions[body] + state.rotations()[body] @ np.asarray(r, dtype=float)


def distance(mech, state) -> float:
    """d of the module docstring at ``state`` (m)."""
    first, last = mech.joints[0], mech.joints[-1]
    return float(np.linalg.norm(_anchor(mech, state, last.body_b, last.at) - _anchor(mech, state, first.body_a, first.at)))


class ToyTerm(Term):
    name = "toy"
    label = "toy"
    stage = "toy samples"
    needs = ("reachability",)
    violation = "toy_over"
    settings = {"weight": Setting(1.0, 0.0), "reach": Setting(math.inf, 0.0, low_in=False)}

    def applies(self, mech, config) -> bool:
        return self.name in config.terms

    def evaluate(self, ctx) -> TermResult:
        ik = ctx.results["reachability"].samples
        reach, w, L = self.setting(ctx.config, "reach"), self.setting(ctx.config, "weight"), ctx.mech.reference_length
        d = []
        for i, s in enumerate(ik):
            d.append(distance(ctx.mech, s.state))
            ctx.tell(i + 1)
        over = sum(x > reach for x in d)
        value = w * float(np.mean([(x / L) ** 2 for x in d]))
        return TermResult(self.name, value, over == 0, list(zip(ik, d)), over,
                          facts={"toy_farthest": max(d), "toy_weight": w, "toy_reach": reach})

    def partial_gradient(self, frozen, result):
        w, L, T = result.facts["toy_weight"], frozen.mech.reference_length, len(result.samples)
        for s, _ in result.samples:
            dsdp = frozen.state_sensitivity(s.state, s.a)
            g = np.zeros(frozen.n)
            for i in range(frozen.n):
                d = dsdp[:, i] * frozen.hs[i]
                up = distance(frozen.plus[i], retract(frozen.mech, s.state, d))
                down = distance(frozen.minus[i], retract(frozen.mech, s.state, -d))
                g[i] = w * ((up / L) ** 2 - (down / L) ** 2) / (2 * frozen.hs[i]) / T
            yield g

    def worst_violation(self, n_targets: int) -> float:
        return n_targets

    def failure_words(self, record, n_targets):
        n = int(record.get("toy_over") or 0)
        return [f"{n} sample{'s' if n != 1 else ''} stray too far (toy)"] if n else []

    def progress_words(self, info) -> str:
        n = int(info.get("best_toy_over") or 0)
        return f"{n} stray (toy), " if n else ""

    # -- check
    def verdict(self, ctx):
        r = ctx.result(self.name)
        if r.passes:
            return []
        mech, unit = ctx.mech, ctx.mech.units.length
        scale = mech.units.length_scale
        k = int(np.argmax([d for _, d in r.samples]))
        return [f"{r.violation} of {len(r.samples)} IK samples put {mech.joints[-1].name} farther than "
                f"{r.facts['toy_reach'] / scale:.4g} {unit} from {mech.joints[0].name} (the toy term), the farthest "
                f"{r.samples[k][1] / scale:.4g} {unit} at {point_text(mech, ctx.ev.targets[k])}"]

    def document(self, ctx):
        return {"toy_farthest": ctx.result(self.name).facts["toy_farthest"] / ctx.mech.units.length_scale}

    def sample_document(self, ctx, i):
        return {"toy": {"distance": ctx.result(self.name).samples[i][1] / ctx.mech.units.length_scale}}

    def columns(self, mech, samples):
        return [Column("toy distance", tuple((number_text(s["toy"]["distance"], 4), None) for s in samples))]

    # -- certificate
    def reasons(self, result):
        return [("toy_over", i) for i, (_, d) in enumerate(result.samples) if d > result.facts["toy_reach"]]

    def reason_document(self, mech, targets, reason):
        if reason[0] != "toy_over":
            return None
        return {"reason": "toy_over", "text": f"target {point_text(mech, targets[int(reason[1])])} strays (toy)"}


register_term(ToyTerm())
