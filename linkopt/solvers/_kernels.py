r"""Compiled dense linear algebra of the hot path (numba; called from other kernels).

    σ_min(J) = σ_n(J) of an m × n matrix (0 if m < n), by (SV3)                          (SV1)
    x = (JᵀJ)⁻¹ Jᵀ G, or lstsq(J, G) where JᵀJ is singular                          (eq. 2)
    x = A⁻¹ b (LU, dgesv), with a flag instead of an exception where A is singular
    (λ_min, v) of a symmetric A: LAPACK dsyevx for the first eigenpair only             (SV2)
    (σ_min, u, v) of J from (SV2) on JᵀJ, u = J v / σ; the SVD where σ² < 10⁻¹⁰ tr(JᵀJ)   (SV3)
    JᵀJ = Σ_r J_rᵀ J_r over each row's nonzero entries                                       (SP1)
    L Lᵀ = JᵀJ once: ds/dv = −(L Lᵀ)⁻¹ Jᵀ G and σ_min by inverse iteration v ← (L Lᵀ)⁻¹ v / ‖·‖  (SP2)

(SP1) and (SP2) are the cheaper alternatives of issue 25, timed beside the kernels in use by
``linkopt bench --only linalg`` (`linkopt.bench.linalg_benchmark`); the hot path keeps (SV3) and
eq. 2's LU, whose results the tests pin bit for bit.

(SV3) costs half an SVD (18 µs against 35 µs at 27 × 24, 50 against 75 at 42 × 42, measured
in a compiled loop).

LAPACK is called here directly (scipy's cython_lapack by symbol name: dgesv, dgelsd, dgesdd, dsyevd,
dsyevx), with the same arguments and workspace queries as numba's ``np.linalg`` wrappers, so the
results are theirs bit for bit; numba's own wrappers cost seconds of compilation in every kernel
that reaches them (their checks format exception messages) and resolve LAPACK lazily through
Python. A failure is a flag (``ok``), never an exception.
"""

from __future__ import annotations

import math

import numpy as np

from ..jit import njit
# LAPACK from scipy, called by symbol name so that the kernels stay cacheable
from ._lapack import dgelsd as _dgelsd, dgesdd as _dgesdd, dgesv as _dgesv, dsyevd as _dsyevd, dsyevx as _dsyevx

# float64's machine epsilon as a constant: a kernel calling np.finfo (or np.all, np.max) links numba's
# numpy-reductions module, which a warm process then imports to load it (≈15 ms)
_EPS = float(np.finfo(np.float64).eps)

__all__ = ["all_finite_k", "sigma_min_k", "solve_k", "solve_matrix_k", "solve_spd_k", "lstsq_k", "svd_k", "eigh_k", "sensitivity_k",
           "min_eigenpair_k", "min_singular_triplet_k", "prime", "gram_sparse_k", "cholesky_k", "cholesky_solve_k",
           "sensitivity_sigma_k"]

@njit(inline=True)
def _fortran(A):
    """A Fortran-order copy of a 2-D A, as the C array of its transpose (f[j, i] = A[i, j])."""
    m, n = A.shape
    f = np.empty((n, m))
    for i in range(m):
        for j in range(n):
            f[j, i] = A[i, j]
    return f


@njit(inline=True)
def all_finite_k(A):
    """np.all(np.isfinite(A)) as a loop: numba's np.all lives in its numpy-reductions module, which a warm
    process would import (≈15 ms) to load a kernel linking it."""
    for x in A.ravel():
        if not math.isfinite(x):
            return False
    return True


@njit(inline=True)
def _gesv(A, B):
    """dgesv on A (n × n) and the columns of B (n × k): ``(X (k, n) rows the solutions, ok)``."""
    n, k = A.shape[0], B.shape[1]
    a, b = _fortran(A), _fortran(B)
    if n == 0:
        return b, True
    iv = np.array([n, k, n, n, 0], dtype=np.int32)  # n, nrhs, lda, ldb, info
    ipiv = np.empty(n, dtype=np.int32)
    _dgesv(iv[0:].ctypes, iv[1:].ctypes, a.ctypes, iv[2:].ctypes, ipiv.ctypes, b.ctypes, iv[3:].ctypes,
           iv[4:].ctypes)
    return b, iv[4] == 0


@njit(inline=True)
def sigma_min_k(J):
    """σ_min of an m × n matrix (0 if m < n), by (SV3) (Python: `linalg.sigma_min`, one kernel fewer)."""
    m, n = J.shape
    if m < n:
        return 0.0
    return min_singular_triplet_k(J)[0]


@njit
def solve_k(A, b):
    """``(A⁻¹ b, True)`` (b (n,)), or ``(zeros, False)`` where LU finds A singular or A, b are not finite."""
    if not (all_finite_k(A) and all_finite_k(b)):
        return np.zeros_like(b), False
    x, ok = _gesv(A, b.reshape((b.shape[0], 1)))
    if not ok:
        return np.zeros_like(b), False
    return x[0].copy(), True


@njit(inline=True)
def solve_matrix_k(A, B):
    """``(A⁻¹ B, True)`` (B (n, k), the result Fortran-ordered as ``np.linalg.solve``'s), or ``(zeros, False)``."""
    if not (all_finite_k(A) and all_finite_k(B)):
        return np.zeros((B.shape[1], B.shape[0])).T, False
    x, ok = _gesv(A, B)
    if not ok:
        return np.zeros((B.shape[1], B.shape[0])).T, False
    return x.T, True


@njit(inline=True)
def lstsq_k(A, B, rcond):
    """The minimum-norm least-squares solution of A X = B (m × n, B (m, k)), dgelsd as ``np.linalg.lstsq``;
    ``(X (n, k), ok)``."""
    m, n = A.shape
    k = B.shape[1]
    big = max(m, n)
    a = _fortran(A)
    b = np.zeros((k, big))
    for i in range(m):
        for j in range(k):
            b[j, i] = B[i, j]
    s = np.empty(min(m, n))
    fv = np.empty(2)
    fv[0] = rcond
    iv = np.array([m, n, k, m, big, 0, -1, 0, 0], dtype=np.int32)  # m, n, nrhs, lda, ldb, rank, lwork, iwork size, info
    _dgelsd(iv[0:].ctypes, iv[1:].ctypes, iv[2:].ctypes, a.ctypes, iv[3:].ctypes, b.ctypes, iv[4:].ctypes,
            s.ctypes, fv[0:].ctypes, iv[5:].ctypes, fv[1:].ctypes, iv[6:].ctypes, iv[7:].ctypes, iv[8:].ctypes)
    iv[6] = int(fv[1])
    work = np.empty(max(1, iv[6]))
    iwork = np.empty(max(1, iv[7]), dtype=np.int32)
    _dgelsd(iv[0:].ctypes, iv[1:].ctypes, iv[2:].ctypes, a.ctypes, iv[3:].ctypes, b.ctypes, iv[4:].ctypes,
            s.ctypes, fv[0:].ctypes, iv[5:].ctypes, work.ctypes, iv[6:].ctypes, iwork.ctypes, iv[8:].ctypes)
    x = np.empty((n, k))
    for i in range(n):
        for j in range(k):
            x[i, j] = b[j, i]
    return x, iv[8] == 0


@njit(inline=True)
def svd_k(A):
    """The thin SVD of A (m × n) by dgesdd, as ``np.linalg.svd(A, full_matrices=False)``: ``(U, S, Vt, ok)``."""
    m, n = A.shape
    r = min(m, n)
    a = _fortran(A)
    s = np.empty(r)
    u = np.empty((r, m))
    vt = np.empty((n, r))
    ch = np.empty(1, dtype=np.uint8)
    ch[0] = 83  # 'S'
    query = np.empty(1)
    iv = np.array([m, n, m, m, r, -1, 0], dtype=np.int32)  # m, n, lda, ldu, ldvt, lwork, info
    iwork = np.empty(8 * r, dtype=np.int32)
    _dgesdd(ch.ctypes, iv[0:].ctypes, iv[1:].ctypes, a.ctypes, iv[2:].ctypes, s.ctypes, u.ctypes, iv[3:].ctypes,
            vt.ctypes, iv[4:].ctypes, query.ctypes, iv[5:].ctypes, iwork.ctypes, iv[6:].ctypes)
    iv[5] = int(query[0])
    work = np.empty(max(1, iv[5]))
    _dgesdd(ch.ctypes, iv[0:].ctypes, iv[1:].ctypes, a.ctypes, iv[2:].ctypes, s.ctypes, u.ctypes, iv[3:].ctypes,
            vt.ctypes, iv[4:].ctypes, work.ctypes, iv[5:].ctypes, iwork.ctypes, iv[6:].ctypes)
    return u.T, s, vt.T, iv[6] == 0


@njit(inline=True)
def eigh_k(A):
    """Eigenvalues (ascending) and eigenvectors (columns, Fortran-ordered) of a symmetric A (lower triangle) by
    dsyevd, as ``np.linalg.eigh``: ``(w, V, ok)``."""
    n = A.shape[0]
    a = _fortran(A)
    w = np.empty(n)
    if n == 0:
        return w, a.T, True
    ch = np.empty(2, dtype=np.uint8)
    ch[0], ch[1] = 86, 76  # 'V', 'L'
    query = np.empty(1)
    iv = np.array([n, n, -1, -1, 0, 0], dtype=np.int32)  # n, lda, lwork, liwork, info, iwork query
    _dsyevd(ch[0:].ctypes, ch[1:].ctypes, iv[0:].ctypes, a.ctypes, iv[1:].ctypes, w.ctypes, query.ctypes,
            iv[2:].ctypes, iv[5:].ctypes, iv[3:].ctypes, iv[4:].ctypes)
    iv[2], iv[3] = int(query[0]), iv[5]
    work = np.empty(max(1, iv[2]))
    iwork = np.empty(max(1, iv[3]), dtype=np.int32)
    _dsyevd(ch[0:].ctypes, ch[1:].ctypes, iv[0:].ctypes, a.ctypes, iv[1:].ctypes, w.ctypes, work.ctypes,
            iv[2:].ctypes, iwork.ctypes, iv[3:].ctypes, iv[4:].ctypes)
    return w, a.T, iv[4] == 0


@njit(inline=True)
def solve_spd_k(A, b):
    """``(A⁻¹ b, True)`` for a symmetric positive definite A by Cholesky (A = L Lᵀ, lower triangle
    read), or ``(zeros, False)`` where a pivot is not positive (A not numerically SPD)."""
    L, ok = cholesky_k(A)
    if not ok:
        return np.zeros_like(b), False
    return cholesky_solve_k(L, b), True


@njit
def sensitivity_k(J, G):
    """−(JᵀJ)⁻¹ Jᵀ G (eq. 2), ``(n, k)``; −lstsq(J, G) where JᵀJ is singular."""
    Jt = np.ascontiguousarray(J.T)
    x, ok = solve_matrix_k(Jt @ J, Jt @ G)
    if ok:
        return np.ascontiguousarray(-x)
    m, n = J.shape
    return np.ascontiguousarray(-lstsq_k(J, G, _EPS * max(m, n))[0])


@njit(inline=True)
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
    U, S, Vt, ok = svd_k(J)
    k = S.shape[0] - 1
    return S[k], np.ascontiguousarray(U[:, k]), np.ascontiguousarray(Vt[k])


@njit
def gram_sparse_k(J):
    """JᵀJ from J's nonzero entries only (SP1): per row, the products of its nonzeros, the upper triangle
    summed row by row and mirrored. The Jacobians of (B1) have at most 12 nonzeros per base row (two
    bodies), 8–13 % of a row; the dense product multiplies every zero too."""
    m, n = J.shape
    A = np.zeros((n, n))
    idx = np.empty(n, dtype=np.int64)
    for r in range(m):
        k = 0
        for c in range(n):
            if J[r, c] != 0.0:
                idx[k] = c
                k += 1
        for a in range(k):
            i = idx[a]
            x = J[r, i]
            for b in range(a, k):
                A[i, idx[b]] += x * J[r, idx[b]]
    for i in range(n):
        for j in range(i + 1, n):
            A[j, i] = A[i, j]
    return A


@njit(inline=True)
def cholesky_k(A):
    """``(L, ok)``: A = L Lᵀ (lower triangle of A read); ok False where a pivot is not positive."""
    n = A.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        d = A[j, j]
        for k in range(j):
            d -= L[j, k] * L[j, k]
        if not d > 0.0:
            return L, False
        L[j, j] = math.sqrt(d)
        for i in range(j + 1, n):
            t = A[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / L[j, j]
    return L, True


@njit(inline=True)
def cholesky_solve_k(L, b):
    """(L Lᵀ)⁻¹ b for a vector b, by the two triangular solves."""
    n = L.shape[0]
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
    return x


@njit
def sensitivity_sigma_k(J, G, v0, max_iter, rtol):
    """Eq. 2 and σ_min by (SP2): JᵀJ by (SP1), L Lᵀ = JᵀJ, ds/dv = −(L Lᵀ)⁻¹ Jᵀ G; then inverse iteration
    v ← (JᵀJ − μI)⁻¹ v / ‖·‖ from ``v0`` (the previous pose's singular vector), σ_k = ‖J v_k‖, shifted by
    μ = c ρ, ρ = ‖J v0‖²/‖v0‖² ≥ σ_min² (c = 0.99, 0.9, 0.7 or 0.5, the first that factors, else 0: the
    factor above): a Cholesky factor of JᵀJ − μI exists only if every eigenvalue exceeds μ, so the
    iteration converges to the smallest one,
    by q = (σ_min² − μ)/(σ_2² − μ) an iteration in v. σ_k² falls geometrically: stopped once the rest of
    the series, Δ_k q/(1 − q) with Δ_k = σ_{k−1}² − σ_k², q = Δ_k/Δ_{k−1}, is at most rtol·σ_k² (or Δ_k ≤ 0).
    Returns ``(ds/dv, σ, u, v, iterations, converged)``; not converged the caller falls back to (SV3)."""
    m, n = J.shape
    k = G.shape[1]
    A = gram_sparse_k(J)
    L, ok = cholesky_k(A)
    dsdv = np.zeros((n, k))
    if not ok:
        return dsdv, 0.0, np.zeros(m), v0.copy(), 0, False
    JtG = np.ascontiguousarray(J.T) @ G
    for c in range(k):
        x = cholesky_solve_k(L, np.ascontiguousarray(JtG[:, c]))
        for i in range(n):
            dsdv[i, c] = -x[i]
    v = v0 / math.sqrt(np.dot(v0, v0))
    Jv = J @ v
    lam = np.dot(Jv, Jv)
    for c in (0.99, 0.9, 0.7, 0.5):
        S = A.copy()
        for i in range(n):
            S[i, i] -= c * lam
        Ls, oks = cholesky_k(S)
        if oks:
            L = Ls
            break
    step = -1.0
    for it in range(1, max_iter + 1):
        w = cholesky_solve_k(L, v)
        v = w / math.sqrt(np.dot(w, w))
        Jv = J @ v
        new = np.dot(Jv, Jv)
        d = lam - new
        lam = new
        if d <= 0.0 or (step > 0.0 and d < step and d * (d / step) / (1.0 - d / step) <= rtol * lam):
            sig = math.sqrt(lam)
            return dsdv, sig, Jv / sig, v, it, True
        step = d
    return dsdv, 0.0, np.zeros(m), v, max_iter, False


@njit
def _prime_k():
    """Call every BLAS routine numba's own wrappers use here (``@``, ``np.dot``), once (see `prime`);
    LAPACK is called by symbol, resolved at import."""
    A = np.eye(3) + 0.1
    b = np.ones(3)
    return np.dot(A @ b, b) + (A @ A)[0, 0] + (A.T @ A)[0, 0]


def prime() -> None:
    """Resolve numba's BLAS entry points now. numba looks each one up in scipy the first time
    it is called, through the Python import machinery; a Ctrl-C that arrives during that lookup
    (inside a compiled call) cannot be raised there and comes out as "SystemError: returned a
    result with an exception set" instead of KeyboardInterrupt (`linkopt.jit.is_interrupt` reads that as
    the Ctrl-C it is). Not done at import: a cold import would compile; `linkopt.analysis.warm_up` calls it."""
    _prime_k()
