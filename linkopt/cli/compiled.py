"""The first run's compile, said once: numba's kernels are compiled into the user's cache before
a command needs them (`linkopt.jit`), with one line on stderr."""

from __future__ import annotations

import time

from ..errors import MechanismError
from .progress import task
from .render import NORMAL, err

__all__ = ["ensure_compiled"]


def ensure_compiled(level: int = NORMAL) -> None:
    """Compile and cache every kernel unless this install's are cached already (a stamp says so)."""
    from ..jit import cache_dir, kernels_ready, mark_kernels_ready
    if kernels_ready():
        return
    from ..analysis import warm_up  # only to compile: a command with its kernels cached loads only what it runs
    from ..io import examples_dir, load_mechanism, resolve_config
    where = cache_dir()
    if where is None:  # numba then compiles what each command needs, every time: say so, do not compile all
        err.print("linkopt compiles its kernels as they are first used, in every command (about a minute each): no "
                  "cache folder can be written; set LINKOPT_CACHE_DIR to a writable folder", highlight=False,
                  markup=False, soft_wrap=True)
        return
    err.print(f"compiling linkopt's kernels, once for this install, numba and Python (1-2 minutes on 2 cores; "
              f"cached in {where}) …", highlight=False, markup=False, soft_wrap=True)
    t0 = time.perf_counter()
    try:
        mech = load_mechanism(examples_dir("mechanisms") / "five_bar.yaml")
    except (OSError, MechanismError):  # no shipped example here: the kernels compile as they are first used
        return
    with task("compile", unit="steps", level=level) as bar:
        warm_up(mech, resolve_config(mech, None), progress=bar.callback)
    mark_kernels_ready()
    err.print(f"compiled in {time.perf_counter() - t0:.0f} s", highlight=False, markup=False)
