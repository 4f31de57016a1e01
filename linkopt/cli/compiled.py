"""The first run's compile, said once: numba's kernels are compiled into the user's cache before
a command needs them (`linkopt.jit`), with one line on stderr."""

from __future__ import annotations

import time

from ..analysis import warm_up
from ..errors import MechanismError
from ..io import examples_dir, load_mechanism, resolve_config
from ..jit import cache_dir, kernels_ready, mark_kernels_ready
from .render import err

__all__ = ["ensure_compiled"]


def ensure_compiled() -> None:
    """Compile and cache every kernel unless this install's are cached already (a stamp says so)."""
    if kernels_ready():
        return
    where = cache_dir()
    err.print(f"[dim]compiling linkopt's kernels, once for this install (about a minute; cached in {where})[/]")
    t0 = time.perf_counter()
    try:
        mech = load_mechanism(examples_dir("mechanisms") / "five_bar.yaml")
    except (OSError, MechanismError):  # no shipped example here: the kernels compile as they are first used
        return
    warm_up(mech, resolve_config(mech, None))
    mark_kernels_ready()
    err.print(f"[dim]compiled in {time.perf_counter() - t0:.0f} s[/]")
