r"""IK and adversarial samples (paper eq. 4 and 5) as arrays to mark on the maps.

A `linkopt.analysis.DesignEvaluation` holds k IK samples (the design's rest
branch solved at each target b of the grid) and k adversarial samples (the
configuration nearest a singularity near each). As arrays (SI, model order):
motors ``(k, n_m)``, end effectors ``(k, n_b)``, the adversarial samples'
f_sing ``(k,)`` and each sample's target ``(k, n_b)``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model import Mechanism

__all__ = ["Samples", "samples_from_evaluation", "samples_on", "targets_only"]


@dataclass
class Samples:
    """IK and adversarial samples to mark (SI, model order): motors and end effector."""

    ik_a: np.ndarray  # (k, n_m)
    ik_b: np.ndarray  # (k, n_b)
    adv_a: np.ndarray
    adv_b: np.ndarray
    adv_f_sing: np.ndarray  # (k,)
    targets: np.ndarray | None = None  # (k, n_b): each sample's target on the grid
    ee_names: tuple = ()
    reached: np.ndarray | None = None  # (k,) bool: the IK sample reached its target


def targets_only(targets, mech: Mechanism) -> Samples:
    """The target grid alone (k, n_b) SI, as `Samples` at the targets (no motors, no adversarial samples)."""
    T = np.asarray(targets, dtype=float).reshape(len(targets), -1)
    none = np.zeros((len(T), mech.n_motors))
    return Samples(ik_a=none, ik_b=T, adv_a=none, adv_b=T, adv_f_sing=np.zeros(len(T)), targets=T,
                   ee_names=tuple(v.name for v in mech.end_effector))


def samples_from_evaluation(ev, mech: Mechanism | None = None) -> Samples:
    """From a `linkopt.analysis.DesignEvaluation` (of ``mech``, whose variable names let single
    sections show only their layer of targets)."""
    k = len(ev.ik)
    st = lambda xs, n: np.array(xs, dtype=float).reshape(k, n)  # noqa: E731
    n_m = len(ev.ik[0].a) if k else 0
    n_b = len(ev.ik[0].b) if k else 0
    return Samples(
        ik_a=st([s.a for s in ev.ik], n_m), ik_b=st([s.b for s in ev.ik], n_b),
        adv_a=st([s.a for s in ev.adversarial], n_m), adv_b=st([s.b for s in ev.adversarial], n_b),
        adv_f_sing=np.array([s.measure.f_sing for s in ev.adversarial], dtype=float),
        targets=np.asarray(ev.targets, dtype=float).reshape(k, n_b),
        ee_names=tuple(v.name for v in mech.end_effector) if mech is not None else (),
        reached=np.array([s.reached for s in ev.ik], bool).reshape(k),
    )


def _target_layer_mask(samples: Samples, fixed_ee: dict) -> np.ndarray:
    """Samples whose target lies on the grid layer nearest to each fixed end-effector value
    (a single section shows the samples of its layer of the target grid, not all projected)."""
    ok = np.ones(len(samples.targets), bool)
    for name, v in fixed_ee.items():
        if name not in samples.ee_names:
            continue
        col = samples.targets[:, samples.ee_names.index(name)]
        layers = np.unique(col)
        ok &= np.isclose(col, layers[np.argmin(np.abs(layers - v))])
    return ok


def _section_mask(r, values: np.ndarray, sets: dict | None) -> np.ndarray:
    """Which samples to show on the section of raster r (3 or more variables): those
    nearest to it among the sections of the figure; with a single section, all
    (projected onto it)."""
    if not r.fixed or values.size == 0:
        return np.ones(len(values), bool)
    ok = np.ones(len(values), bool)
    names = list(r.all_names)
    for k, v in r.fixed.items():
        vals = np.asarray((sets or {}).get(k, [v]))
        if len(vals) < 2:
            continue
        i = names.index(k)
        nearest = vals[np.argmin(np.abs(values[:, i][:, None] - vals[None, :]), axis=1)]
        ok &= nearest == v
    return ok


def samples_on(r, samples: Samples, sections: dict | None):
    """The samples to mark on raster ``r``: ``(P, Q, shown P, shown Q)``, P the IK samples'
    and Q the adversarial samples' values in ``r``'s space ``(k, n)``, the masks ``(k,)``.
    ``sections``: {(space, fixed variable): the figure's section values}: samples are
    shown on the nearest section; on a single section, those of its layer of targets."""
    if r.space == "ee":
        P, Q = samples.ik_b, samples.adv_b
    else:
        P, Q = samples.ik_a, samples.adv_a
    sets = {k: v for (sp, k), v in (sections or {}).items() if sp == r.space}
    mp, mq = _section_mask(r, P, sets), _section_mask(r, Q, sets)
    if samples.targets is not None and samples.ee_names:
        # single sections: the samples of the target layer at the end-effector slice
        single = {k: float(v[0]) for (sp, k), v in (sections or {}).items() if sp == "ee" and len(v) == 1}
        if r.space == "ee":
            single = {k: v for k, v in r.fixed.items() if len(sets.get(k, [v])) < 2}
        if single:
            layer = _target_layer_mask(samples, single)
            mp, mq = mp & layer, mq & layer
    return P, Q, mp, mq
