"""The compiler of linkopt's hot path (numba) and where its machine code is kept.

Every kernel is ``njit(cache=True)``: compiled on its first call and written to a cache folder,
so later processes (a second run, the optimizer's spawned workers) load machine code instead of
compiling. The folder is, in order: ``NUMBA_CACHE_DIR`` if the user set it, ``LINKOPT_CACHE_DIR``,
or ``<user cache>/linkopt/numba`` (``XDG_CACHE_HOME`` or ``~/.cache`` on POSIX, ``LOCALAPPDATA``
on Windows), which works in a non-editable install whose site-packages is read-only. numba keys
each entry on the kernel's source file and its timestamp, so an upgrade recompiles by itself.

`kernels_ready` tells whether this install's kernels are already in the cache (a stamp written
after `warm_up`), so that the CLI can say once that it is compiling. The kernels only some designs
need (clearance and efforts: solid parts, a load) are a *part* of their own, compiled the first time
a process needs them (`compile_part`) with a stamp of their own, and said by the notice the CLI
registers (`on_compile`): a command on a design without them does not pay for their compile.

A warm process loads each kernel's machine code without what only compiling needs: numba's registries of
lowering implementations (`_KernelCache`), the kernel's LLVM bitcode (parsed when a later compile links it,
`_LazyLinkLibrary`) and the list of its symbols (made when a lookup misses, `_defer_symbols`). A helper
marked ``@njit(inline=True)`` is compiled into its compiled callers, not into a library of its own.
"""

from __future__ import annotations

import hashlib
import os
import sys
import time
from pathlib import Path
from typing import Callable

from .errors import is_interrupt  # here too: where linkopt's callers of compiled code look it up

__all__ = ["njit", "cache_dir", "kernels_ready", "mark_kernels_ready", "kernels_stamp", "KERNEL_MODULES",
           "is_interrupt", "compile_part", "compiled_parts", "on_compile"]


def _default_cache_dir() -> Path:
    if os.environ.get("LINKOPT_CACHE_DIR"):
        return Path(os.environ["LINKOPT_CACHE_DIR"])
    if sys.platform == "win32" and os.environ.get("LOCALAPPDATA"):
        base = Path(os.environ["LOCALAPPDATA"])
    else:
        base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "linkopt" / "numba"


def _configure() -> Path | None:
    """Point numba's cache at our folder (before numba reads it), unless the user chose one."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return Path(os.environ["NUMBA_CACHE_DIR"])
    path = _default_cache_dir()
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:  # unwritable: numba's own fallback (beside the sources, or its user-wide folder)
        return None
    os.environ["NUMBA_CACHE_DIR"] = str(path)
    return path


_CACHE = _configure()

import llvmlite.binding  # noqa: E402
import numba  # noqa: E402  (after the cache folder is set)
import numba.core.caching  # noqa: E402
import numba.core.codegen  # noqa: E402
from numba.core.runtime import rtsys  # noqa: E402

if _CACHE is not None:
    numba.config.CACHE_DIR = str(_CACHE)  # numba may have been imported before us


class _KernelCache(numba.core.caching.FunctionCache):
    """numba's on-disk cache of one kernel, loading without refreshing the whole target first.

    numba's ``load_overload`` refreshes the CPU target before loading: it imports and installs every
    registry of lowering implementations (numpy's random generators, typed containers, …; ≈0.1–0.3 s,
    the largest part of a warm process's kernel loads) that only *compiling* uses, and the compiler
    refreshes them itself before it compiles (``CompilerBase``). Loading machine code needs numba's
    runtime (NRT, the arrays' memory), initialized here."""

    def load_overload(self, sig, target_context):
        rtsys.initialize(target_context)
        with self._guard_against_spurious_io_errors():
            if not _LOAD_LAZY:
                return self._load_overload(sig, target_context)
            return self._load_lazily(sig, target_context)

    def _load_lazily(self, sig, target_context):
        """numba's ``_load_overload``, the library unserialized by `_unserialize_lazily`: the entry point's
        symbol is listed at once, the rest when a lookup misses it (`_defer_symbols`)."""
        if not self._enabled:
            return None
        codegen = target_context.codegen()
        data = self._cache_file.load(self._index_key(sig, codegen))
        if data is None:
            return None
        if type(codegen)._library_class is not numba.core.codegen.JITCodeLibrary:
            return self._impl.rebuild(target_context, data)
        _defer_symbols(codegen._engine)
        codegen._engine._defined_symbols.add(data[1].llvm_cpython_wrapper_name)  # data[1]: its fndesc
        codegen.unserialize_library = lambda state: _unserialize_lazily(codegen, state)  # for this load only
        try:
            return self._impl.rebuild(target_context, data)
        finally:
            del codegen.unserialize_library


class _LazyLinkLibrary(numba.core.codegen.JITCodeLibrary):
    """A kernel's library loaded from the cache whose LLVM module for linking is parsed when asked for.

    numba caches a library as its machine code and its optimized bitcode, and at every load parses the
    bitcode and lists every symbol it defines (≈0.1 and ≈0.08 s of a warm neck `check`). Only a compile
    later in the same process uses either: linking the library into a new kernel (`_shared_module`), or
    resolving a symbol (`_defer_symbols`)."""

    _bitcode: bytes | None = None

    @property
    def _shared_module(self):
        if self._bitcode is not None:
            self.__dict__["_shared"], self._bitcode = llvmlite.binding.parse_bitcode(self._bitcode), None
        return self.__dict__.get("_shared")

    @_shared_module.setter
    def _shared_module(self, module):
        self.__dict__["_shared"] = module


#: libraries loaded lazily whose symbols the execution engine does not list yet
_unlisted: list[_LazyLinkLibrary] = []


def _unserialize_lazily(codegen, state):
    """numba's ``JITCodeLibrary._unserialize`` of a library cached as object code, the bitcode kept unparsed
    and its symbols unlisted (`_unlisted`)."""
    name, kind, data = state
    if kind != "object":
        return numba.core.codegen.JITCodeLibrary._unserialize(codegen, state)
    library = _LazyLinkLibrary(codegen, name)
    library.enable_object_caching()
    library._set_compiled_object(data[0])
    library._bitcode = data[1]
    library._finalize_final_module()
    _unlisted.append(library)
    return library


def _defer_symbols(engine) -> None:
    """Make ``engine.is_symbol_defined`` list the lazily loaded libraries' symbols before it answers no."""
    if getattr(engine, "_lists_deferred", False):
        return
    listed = engine.is_symbol_defined

    def is_symbol_defined(name):
        if listed(name):
            return True
        while _unlisted:
            engine._load_defined_symbols(_unlisted.pop()._shared_module)
        return listed(name)

    engine.is_symbol_defined = is_symbol_defined
    engine._lists_deferred = True


# numba's private methods of its cache: where a numba release lacks them, its own loading is used
_LOAD_FAST = all(hasattr(numba.core.caching.FunctionCache, m)
                 for m in ("_guard_against_spurious_io_errors", "_load_overload"))
_LOAD_LAZY = _LOAD_FAST and all(
    hasattr(cls, m) for cls, m in [
        (numba.core.caching.FunctionCache, "_index_key"), (numba.core.codegen.JITCodeLibrary, "_unserialize"),
        (numba.core.codegen.JITCodeLibrary, "_set_compiled_object"),
        (numba.core.codegen.JITCodeLibrary, "_finalize_final_module"),
        (numba.core.codegen.JitEngine, "_load_defined_symbols"), (numba.core.codegen.JitEngine, "is_symbol_defined")])


def njit(fn=None, *, inline: bool = False):
    """``numba.njit(cache=True)``: a compiled kernel whose machine code is cached on disk (``@njit``).

    ``@njit(inline=True)``: a helper whose body numba compiles into each compiled caller (its
    ``inline='always'``) instead of into a library of its own. numba finalizes every library it compiles
    (optimizes it and emits its machine code) and links a callee's optimized module into each caller,
    which optimizes and emits it again: a helper with one caller, or a few lines, costs a whole library's
    compile for nothing. Called from Python, it compiles as any kernel."""
    if fn is None:
        return lambda f: njit(f, inline=inline)
    # with our cache, numba's is not built first (its FunctionCache: ≈0.3 ms a kernel, 50 kernels a process)
    kernel = numba.njit(cache=not _LOAD_FAST, inline="always" if inline else "never")(fn)
    if _LOAD_FAST:
        kernel._cache = _KernelCache(fn)
    return kernel


#: the modules that hold kernels (their sources key the readiness stamp)
KERNEL_MODULES = ("linkopt.solvers._kernels", "linkopt.kinematics._kernels", "linkopt.analysis._kernels",
                  "linkopt.analysis._sweep_kernels", "linkopt.analysis._physical_measure_kernels")


def cache_dir() -> Path | None:
    """The folder numba caches linkopt's kernels in (None: numba's own fallback)."""
    return _CACHE


def kernels_stamp(root: Path | None = None, part: str = "") -> Path | None:
    """The file that says the kernels of the package at ``root`` (default: this one's folder's parent) are
    in the cache: named by what numba keys its cache entries on (its version and Python's, each kernel
    module's folder, modification time and size) and the modules' sources, so that a new install path,
    an upgrade or a touched source is a new stamp; ``part``: the stamp of that part (`compile_part`),
    else the main one (`linkopt.analysis.warm_up`). None without a cache folder."""
    if _CACHE is None:
        return None
    h = hashlib.sha256(f"{numba.__version__} {sys.version} {sys.platform}".encode())
    root = Path(__file__).resolve().parent.parent if root is None else Path(root)
    for mod in KERNEL_MODULES:
        path = root / (mod.replace(".", "/") + ".py")
        st = path.stat()
        h.update(f"{path.parent} {st.st_mtime} {st.st_size}".encode())
        h.update(path.read_bytes())
    return _CACHE / f"linkopt-kernels-{h.hexdigest()[:16]}{'-' + part if part else ''}.ready"


def kernels_ready(part: str = "") -> bool:
    """True when this install's kernels (``part``'s, else the main ones) were compiled and cached before
    (see `mark_kernels_ready`); False also when there is no cache folder (every process compiles then)."""
    stamp = kernels_stamp(part=part)
    return stamp is not None and stamp.exists()


def mark_kernels_ready(part: str = "") -> None:
    """Record that the kernels (``part``'s, else the main ones) are compiled and cached (after a warm-up)."""
    stamp = kernels_stamp(part=part)
    if stamp is not None:
        try:
            stamp.write_text("compiled\n")
        except OSError:
            pass


#: the parts this process has compiled or found cached (`compile_part`'s fast path: a set lookup)
compiled_parts: set[str] = set()
_notice: Callable[[str, float | None], None] | None = None


def on_compile(notice: Callable[[str, float | None], None] | None) -> None:
    """Register who is told that a part compiles: ``notice(part, None)`` before, ``notice(part, seconds)``
    after (the CLI, which prints; library code compiles silently, as numba does)."""
    global _notice
    _notice = notice


def compile_part(part: str, warm: Callable[[], None]) -> None:
    """Compile the kernels of ``part`` by calling ``warm()`` (their first calls) unless this install's are
    cached (their stamp), telling the registered notice; then record it for this process."""
    if part in compiled_parts:
        return
    if not kernels_ready(part):
        notice = _notice
        if notice is not None:
            notice(part, None)
        t0 = time.perf_counter()
        warm()
        mark_kernels_ready(part)
        if notice is not None:
            notice(part, time.perf_counter() - t0)
    compiled_parts.add(part)
