"""The first run's compile, said once: numba's kernels are compiled into the user's cache before
a command needs them (`linkopt.jit`), with one line on stderr; the kernels only some designs run
(clearance and efforts) when a command first needs them, said the same way."""

from __future__ import annotations

import time

from ..errors import MechanismError
from .progress import task
from .render import NORMAL, err

__all__ = ["ensure_compiled"]

#: what each part of the kernels (`linkopt.jit.compile_part`) is called in the notice
_PARTS = {"physical": "clearance and effort kernels"}


def _say(text: str) -> None:
    err.print(text, highlight=False, markup=False, soft_wrap=True)


def _part_notice(part: str, seconds: float | None) -> None:
    """`linkopt.jit.on_compile`'s notice: a line before a part compiles, one after."""
    if seconds is None:
        _say(f"compiling linkopt's {_PARTS.get(part, part + ' kernels')}, once for this install …")
    else:
        _say(f"compiled in {seconds:.0f} s")


def ensure_compiled(level: int = NORMAL) -> None:
    """Compile and cache every kernel every command runs unless this install's are cached already (a
    stamp says so); the parts some designs need compile when first needed, with their own notice."""
    from ..jit import cache_dir, kernels_ready, mark_kernels_ready, on_compile
    on_compile(_part_notice)
    if kernels_ready():
        return
    from ..analysis import warm_up  # only to compile: a command with its kernels cached loads only what it runs
    from ..io import examples_dir, load_mechanism, resolve_config
    where = cache_dir()
    if where is None:  # numba then compiles what each command needs, every time: say so, do not compile all
        on_compile(None)
        _say("linkopt compiles its kernels as they are first used, in every command (about a minute each): no "
             "cache folder can be written; set LINKOPT_CACHE_DIR to a writable folder")
        return
    _say(f"compiling linkopt's kernels, once for this install, numba and Python (about a minute on 2 cores; "
         f"cached in {where}) …")
    t0 = time.perf_counter()
    try:
        mech = load_mechanism(examples_dir("mechanisms") / "five_bar.yaml")
    except (OSError, MechanismError):  # no shipped example here: the kernels compile as they are first used
        return
    with task("compile", unit="steps", level=level) as bar:
        warm_up(mech, resolve_config(mech, None), progress=bar.callback)
    mark_kernels_ready()
    _say(f"compiled in {time.perf_counter() - t0:.0f} s")
