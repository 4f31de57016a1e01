"""The size of an optimization before it starts: the time and memory `linkopt.optimize.optimize_design` would
take (`estimate_run`, from `linkopt.analysis.run_estimate`), and the setting to name when that is beyond the
limits (`over_limit_key`)."""

from __future__ import annotations

import os

from ..analysis import RunEstimate, run_estimate
from ..model import Mechanism
from ..runconfig import RunConfig

__all__ = ["estimate_run", "over_limit_key"]


def estimate_run(mech: Mechanism, config: RunConfig, *, workers: int | None = None,
                 iterations: int | None = None) -> RunEstimate:
    """The time and memory `optimize_design` with these arguments would take (`linkopt.analysis.run_estimate`):
    the iteration's designs (the particles, each with ``robustness.copies`` perturbed copies for a file
    with a tolerance), the iteration limit, the certificate's copies and the workers."""
    o, rc = config.optimizer, config.robustness
    robust = mech.tolerance is not None
    return run_estimate(int(config.sampling.per_dimension), len(mech.end_effector), mech.n_bodies,
                        len(mech.motors), particles=int(o.particles),
                        iterations=int(iterations or o.iterations), copies=int(rc.copies) if robust else 0,
                        trials=int(rc.trials) if robust else 0, margin_steps=int(rc.margin_steps),
                        workers=int(o.workers if workers is None else workers) or (os.cpu_count() or 1))


#: the settings that make an optimization large, most often the culprit first
_SIZE_KEYS = ("sampling.per_dimension", "optimizer.particles", "robustness.copies", "robustness.trials")


def over_limit_key(mech: Mechanism, config: RunConfig, defaults: RunConfig, **kw) -> str:
    """The setting to name when `estimate_run` is beyond its limits: the first of `_SIZE_KEYS` that,
    put back to its value in ``defaults``, brings the estimate within them (else the first that
    differs from ``defaults``; else ``sampling.per_dimension``). ``kw``: `estimate_run`'s."""
    def get(cfg: RunConfig, key: str):
        block, name = key.split(".")
        return getattr(getattr(cfg, block), name)

    changed = [k for k in _SIZE_KEYS if get(config, k) != get(defaults, k)]
    for key in changed:
        block, name = key.split(".")
        if estimate_run(mech, config.merged({block: {name: get(defaults, key)}}), **kw).within:
            return key
    return changed[0] if changed else _SIZE_KEYS[0]
