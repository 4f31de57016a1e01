"""LAPACK for the compiled kernels: scipy's own, called from machine code by symbol name.

Each routine's address is read from the ``__pyx_capi__`` capsules of scipy's ``cython_lapack``
(what numba's ``get_cython_function_address`` reads) and registered with LLVM under a name of our
own (``linkopt_dsyevx``, …), so that a kernel calls it as an external function and stays cacheable:
the cached machine code refers to the name, which every process binds again at import.
"""

from __future__ import annotations

import ctypes
import importlib.machinery
import importlib.util
import sys
from pathlib import Path

import llvmlite.binding as llvm
from numba import types

__all__ = ["dsyevx", "dgesv", "dgelsd", "dgesdd", "dsyevd"]

_P = types.CPointer
_I, _D, _C = _P(types.int32), _P(types.float64), _P(types.uint8)


def _scipy_linalg_extension(stem: str):
    """scipy's ``scipy.linalg.<stem>`` extension module (``cython_lapack``, ``cython_blas``), loaded by
    itself: importing it by name runs the ``scipy.linalg`` package first (0.12–0.4 s at every start of
    a process, which nothing else of a ``solve`` or ``check`` needs). Kept in ``sys.modules`` under its
    name, so that scipy and numba (whose matrix products find BLAS there) reuse it."""
    name = f"scipy.linalg.{stem}"
    if name in sys.modules:
        return sys.modules[name]
    spec = importlib.util.find_spec("scipy")  # a top-level name: found, not imported
    folder = Path(spec.submodule_search_locations[0]) / "linalg" if spec and spec.submodule_search_locations else None
    for suffix in importlib.machinery.EXTENSION_SUFFIXES if folder else ():
        path = folder / f"{stem}{suffix}"
        if path.is_file():
            spec = importlib.util.spec_from_file_location(name, path)
            module = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(module)
            sys.modules[name] = module
            return module
    return importlib.import_module(name)  # another layout: the usual way


_capsule_name = ctypes.pythonapi.PyCapsule_GetName
_capsule_name.restype, _capsule_name.argtypes = ctypes.c_char_p, [ctypes.py_object]
_capsule_pointer = ctypes.pythonapi.PyCapsule_GetPointer
_capsule_pointer.restype, _capsule_pointer.argtypes = ctypes.c_void_p, [ctypes.py_object, ctypes.c_char_p]


def _lapack(name: str, *args):
    capsule = _scipy_linalg_extension("cython_lapack").__pyx_capi__[name]  # as numba's get_cython_function_address
    llvm.add_symbol(f"linkopt_{name}", _capsule_pointer(capsule, _capsule_name(capsule)))
    return types.ExternalFunction(f"linkopt_{name}", types.void(*args))


_scipy_linalg_extension("cython_blas")  # before a kernel's matrix product asks numba for it
dsyevx = _lapack("dsyevx", _C, _C, _C, _I, _D, _I, _D, _D, _I, _I, _D, _I, _D, _D, _I, _D, _I, _I, _I, _I)
dgesv = _lapack("dgesv", _I, _I, _D, _I, _I, _D, _I, _I)  # n nrhs a lda ipiv b ldb info
dgelsd = _lapack("dgelsd", _I, _I, _I, _D, _I, _D, _I, _D, _D, _I, _D, _I, _I, _I)  # m n nrhs a lda b ldb s rcond rank work lwork iwork info
dgesdd = _lapack("dgesdd", _C, _I, _I, _D, _I, _D, _D, _I, _D, _I, _D, _I, _I, _I)  # jobz m n a lda s u ldu vt ldvt work lwork iwork info
dsyevd = _lapack("dsyevd", _C, _C, _I, _D, _I, _D, _D, _I, _I, _I, _I)  # jobz uplo n a lda w work lwork iwork liwork info
