r"""Compiled dense linear algebra of the hot path (numba; called from other kernels).

    σ_min(J) = σ_n(J) of an m × n matrix (0 if m < n), by (SV3)                          (SV1)
    x = (JᵀJ)⁻¹ Jᵀ G, or lstsq(J, G) where JᵀJ is singular                          (eq. 2)
    x = A⁻¹ b (LU, dgesv), with a flag instead of an exception where A is singular
    (λ_min, v) of a symmetric A: LAPACK dsyevx for the first eigenpair only             (SV2)
    (σ_min, u, v) of J from (SV2) on JᵀJ, u = J v / σ; the SVD where σ² < 10⁻¹⁰ tr(JᵀJ)   (SV3)

(SV3) costs half an SVD (18 µs against 35 µs at 27 × 24, 50 against 75 at 42 × 42, measured
in a compiled loop).
"""

from __future__ import annotations

import math

import llvmlite.binding as llvm
import numpy as np
from numba import types
from numba.extending import get_cython_function_address

from ..jit import njit

__all__ = ["sigma_min_k", "solve_k", "solve_spd_k", "sensitivity_k", "min_eigenpair_k",
           "min_singular_triplet_k", "prime"]

# dsyevx from scipy's LAPACK, called by symbol name so that the kernels stay cacheable
_P = types.CPointer
_I, _D = _P(types.int32), _P(types.float64)
llvm.add_symbol("linkopt_dsyevx", get_cython_function_address("scipy.linalg.cython_lapack", "dsyevx"))
_C = _P(types.uint8)
_dsyevx = types.ExternalFunction(
    "linkopt_dsyevx", types.void(_C, _C, _C, _I, _D, _I, _D, _D, _I, _I, _D, _I, _D, _D, _I, _D, _I, _I, _I, _I))


@njit
def sigma_min_k(J):
    """σ_min of an m × n matrix (0 if m < n), by (SV3)."""
    m, n = J.shape
    if m < n:
        return 0.0
    return min_singular_triplet_k(J)[0]


@njit
def solve_k(A, b):
    """``(A⁻¹ b, True)``, or ``(zeros, False)`` where LU finds A singular."""
    try:
        return np.linalg.solve(A, b), True
    except Exception:  # numba's LinAlgError: singular to machine precision
        return np.zeros_like(b), False


@njit
def solve_spd_k(A, b):
    """``(A⁻¹ b, True)`` for a symmetric positive definite A by Cholesky (A = L Lᵀ, lower triangle
    read), or ``(zeros, False)`` where a pivot is not positive (A not numerically SPD)."""
    n = A.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        if not d > 0.0:
            return np.zeros_like(b), False
        L[j, j] = math.sqrt(d)
        for i in range(j + 1, n):
            t = A[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / L[j, j]
    y = np.empty(n)
    for i in range(n):
        t = b[i]
        for k in range(i):
            t -= L[i, k] * y[k]
        y[i] = t / L[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        t = y[i]
        for k in range(i + 1, n):
            t -= L[k, i] * x[k]
        x[i] = t / L[i, i]
    return x, True


@njit
def sensitivity_k(J, G):
    """−(JᵀJ)⁻¹ Jᵀ G (eq. 2), ``(n, k)``; −lstsq(J, G) where JᵀJ is singular."""
    Jt = np.ascontiguousarray(J.T)
    x, ok = solve_k(Jt @ J, Jt @ G)
    if ok:
        return -x
    m, n = J.shape
    return -np.linalg.lstsq(J, G, rcond=np.finfo(np.float64).eps * max(m, n))[0]


@njit
def min_eigenpair_k(A):
    """(SV2): the smallest eigenvalue of a symmetric n × n A and its unit eigenvector (dsyevx,
    range 'I', il = iu = 1, lower triangle, abstol 0: what scipy's ``eigh(subset_by_index=[0, 0],
    driver="evx")`` calls). ``(nan, nan…)`` if LAPACK reports a failure."""
    n = A.shape[0]
    a = np.empty((n, n))  # Fortran order: a[j, i] = A[i, j] (A symmetric: the same lower triangle)
    for i in range(n):
        for j in range(n):
            a[j, i] = A[i, j]
    iv = np.empty(8, dtype=np.int32)  # n, lda, il, iu, m, ldz, lwork, info
    iv[0], iv[1], iv[2], iv[3], iv[4], iv[5], iv[6], iv[7] = n, max(n, 1), 1, 1, 0, max(n, 1), -1, 0
    ch = np.empty(3, dtype=np.uint8)
    ch[0], ch[1], ch[2] = 86, 73, 76  # 'V', 'I', 'L'
    fv = np.zeros(3)  # vl, vu (unused), abstol
    w = np.empty(n)
    z = np.empty(max(n, 1))
    query = np.empty(1)
    iwork = np.empty(5 * n, dtype=np.int32)
    ifail = np.empty(max(n, 1), dtype=np.int32)
    _dsyevx(ch[0:].ctypes, ch[1:].ctypes, ch[2:].ctypes, iv[0:].ctypes, a.ctypes, iv[1:].ctypes, fv[0:].ctypes,
            fv[1:].ctypes, iv[2:].ctypes, iv[3:].ctypes, fv[2:].ctypes, iv[4:].ctypes, w.ctypes, z.ctypes,
            iv[5:].ctypes, query.ctypes, iv[6:].ctypes, iwork.ctypes, ifail.ctypes, iv[7:].ctypes)
    iv[6] = max(int(query[0]), 8 * n)
    work = np.empty(iv[6])
    _dsyevx(ch[0:].ctypes, ch[1:].ctypes, ch[2:].ctypes, iv[0:].ctypes, a.ctypes, iv[1:].ctypes, fv[0:].ctypes,
            fv[1:].ctypes, iv[2:].ctypes, iv[3:].ctypes, fv[2:].ctypes, iv[4:].ctypes, w.ctypes, z.ctypes,
            iv[5:].ctypes, work.ctypes, iv[6:].ctypes, iwork.ctypes, ifail.ctypes, iv[7:].ctypes)
    if iv[7] != 0 or iv[4] != 1:
        return np.nan, np.full(n, np.nan)
    return w[0], z[:n].copy()


@njit
def min_singular_triplet_k(J):
    """(SV3): ``(σ_min, u (m,), v (n,))`` of an m × n J (m ≥ n), J v = σ u.

    v is the smallest eigenvector of JᵀJ and σ = ‖J v‖, not √λ: the eigenvalue of the squared
    matrix carries a relative error ε κ² (κ = ‖J‖/σ), ‖J v‖ one of ε + θ² (θ the angle error of
    v), measured 1e-12 of the SVD's σ at σ/‖J‖ = 1e-4 where √λ is off by 1e-8. Below
    σ² = 10⁻¹⁰ tr(JᵀJ) the SVD (dgesdd with vectors) decides.
    """
    Jt = np.ascontiguousarray(J.T)
    A = Jt @ J
    lam, v = min_eigenpair_k(A)
    tr = 0.0
    for i in range(A.shape[0]):
        tr += A[i, i]
    if lam > 1e-10 * tr:
        Jv = J @ v
        sig = math.sqrt(np.dot(Jv, Jv))
        return sig, Jv / sig, v
    U, S, Vt = np.linalg.svd(J, full_matrices=False)
    k = S.shape[0] - 1
    return S[k], np.ascontiguousarray(U[:, k]), np.ascontiguousarray(Vt[k])


@njit
def _prime_k():
    """Call every BLAS and LAPACK routine numba's own wrappers use here, once (see `prime`)."""
    A = np.eye(3) + 0.1
    b = np.ones(3)
    x = np.linalg.solve(A, b) + np.linalg.lstsq(A, b)[0]
    U, S, Vt = np.linalg.svd(A, full_matrices=False)
    w, V = np.linalg.eigh(A)
    return np.dot(A @ x, b) + (A @ A)[0, 0] + S[0] + w[0] + U[0, 0] + Vt[0, 0] + V[0, 0]


def prime() -> None:
    """Resolve numba's BLAS/LAPACK entry points now. numba looks each one up in scipy the first time
    it is called, through the Python import machinery; a Ctrl-C that arrives during that lookup
    (inside a compiled call) cannot be raised there and comes out as "SystemError: returned a
    result with an exception set" instead of KeyboardInterrupt (`linkopt.jit.is_interrupt` reads that as
    the Ctrl-C it is). Not done at import: a cold import would compile; `linkopt.analysis.warm_up` calls it."""
    _prime_k()
