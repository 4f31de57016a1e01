"""A model trust region for objectives whose trial points are solved by continuation.

See `_trust_region` and the IK sample of `linkopt.analysis.samples` (eq. 4').
"""

from __future__ import annotations

import math

import numpy as np


def _minimize_model(model, lo: np.ndarray, hi: np.ndarray, max_iter: int = 30):
    """Minimize a small smooth model over the box [lo, hi] ∋ 0: projected Newton with backtracking.

    Indefinite Hessians are made positive (eigenvalues by absolute value, floored).
    Returns ``(δ, m(0) − m(δ))``.
    """
    n = lo.size
    x = np.zeros(n)
    f0, g, H = model(x)
    f = f0
    for _ in range(max_iter):
        act = ((x <= lo) & (g > 0)) | ((x >= hi) & (g < 0))
        free = ~act
        if not free.any():
            break
        gf = g[free]
        if float(np.abs(gf).max()) == 0.0:
            break
        Hf = H[np.ix_(free, free)]
        ev, V = np.linalg.eigh(Hf)
        ev = np.maximum(np.abs(ev), 1e-12 * max(1.0, float(np.abs(ev).max())))
        p = np.zeros(n)
        p[free] = -(V @ ((V.T @ gf) / ev))
        slope = float(g @ p)
        if slope >= 0.0:
            p = np.where(free, -g, 0.0)
            slope = float(g @ p)
        t = 1.0
        accepted = False
        for _ in range(40):
            xn = np.clip(x + t * p, lo, hi)
            fn, gn, Hn = model(xn)
            if fn <= f + 1e-4 * float(g @ (xn - x)) and fn < math.inf:
                accepted = True
                break
            t *= 0.5
        if not accepted:
            break
        step = float(np.abs(xn - x).max())
        x, f, g, H = xn, fn, gn, Hn
        if step <= 1e-12 * max(1e-3, float(np.max(hi - lo))):
            break
    return x, f0 - f


def _trust_region(fk, a0: np.ndarray, point, model_at, *, lo: np.ndarray, hi: np.ndarray, max_step: float,
                  max_iter: int, done=None, barrier=None, rtol: float = 1e-9, xtol: float = 1e-10):
    """Minimize objective(ã) with s(a) by FK: the model trust region of the module docstring.

    ``point(a, s, J)`` → (cost, data) evaluates the objective at an assembled state (data[0]
    its `_Local`); ``model_at(data, ã, full)`` → (model, exact gradient at δ = 0, whether it is
    the full model); ``barrier(data)``: whether a rejected trial ran into a term the reduced
    model leaves out (the model is then rebuilt in full); ``done(cost)`` → message or None
    (e.g. target reached). Converged when a step that the radius did not limit
    decreased the objective by at most ``rtol`` (relative; the model predicted as little), or
    when no step of at least ``xtol`` can decrease it. Returns ``(a, s, data, cost, nit, message)``.
    """
    v = fk.v
    a = np.array(a0, dtype=float)
    cost, data = point(a, fk.s, fk.J)
    radius = max_step
    nit = 0
    message = "maximum number of iterations reached"
    lo_t, hi_t = lo * v, hi * v
    while nit < max_iter:
        if done is not None:
            msg = done(cost)
            if msg:
                message = msg
                break
        at = a * v
        model, g, full = model_at(data, at, False)
        blocked = ((at <= lo_t) & (g > 0)) | ((at >= hi_t) & (g < 0))
        if float(np.abs(np.where(blocked, 0.0, g)).max()) <= 1e-14 * max(1.0, abs(cost)):
            message = "stationary point"
            break
        nit += 1
        scale = max(abs(cost), 1e-300)
        improved = False
        while radius > xtol:
            bl = np.maximum(-radius, lo_t - at)
            bu = np.minimum(radius, hi_t - at)
            d, pred = _minimize_model(model, bl, bu)
            step = float(np.abs(d).max()) if d.size else 0.0
            if not pred > 1e-3 * rtol * scale or step <= xtol:
                break  # the model cannot decrease the objective any further
            a_try = np.clip((at + d) / v, lo, hi)
            out = fk.solve(a_try)
            if out is None:  # FK cannot follow: a wall (beyond a fold, which the full model sees)
                radius = 0.25 * step
                if not full:
                    model, g, full = model_at(data, at, True)
                continue
            s_t, J_t = out
            cost_t, data_t = point(a_try, s_t, J_t)
            rho = (cost - cost_t) / pred
            if not full and barrier is not None and cost_t >= cost and barrier(data_t):
                model, g, full = model_at(data, at, True)  # try again with the full model
                continue
            if cost_t < cost and rho > 1e-4:
                interior = step < 0.99 * radius
                if rho > 0.75 and not interior:
                    radius = min(max_step, 2.0 * radius)
                elif rho < 0.25:
                    radius = 0.5 * step
                rel = (cost - cost_t) / scale
                a, cost, data = a_try, cost_t, data_t
                loc = data_t[0]
                fk.accept(a, s_t, J_t, dsda=loc.dsda, sigma=loc.sf)
                improved = True
                break
            radius = 0.25 * step if rho < 0.0 else 0.5 * step
        if not improved:
            message = "converged (no step decreases the objective)"
            break
        if interior and rel <= rtol and pred <= 2.0 * rtol * scale:
            message = "converged (decrease below tolerance)"
            break
    return a, fk.s, data, cost, nit, message

