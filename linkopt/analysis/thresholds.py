r"""Thresholds and warped singularity metrics (paper Appendix A, eq. 7-8).

    α− = alpha_factor · f_sing(s_0)   (unless the file gives singularity.alpha_minus)
    α+ = alpha_plus_ratio · α−,        α_t = (α− + α+) / 2

Culled metric (eq. 7), a C² step φ from 0 (x ≤ α−) to 1 (x ≥ α+):

    f_c(x) = x · φ(x),   φ(x) = 6X⁵ − 15X⁴ + 10X³,   X = (x − α−)/(α+ − α−)     (7)

Attractive metric (eq. 8), C², with a local minimum at α_t:

    ψ(x) = a x³ + b x² + c x + d  (x < α+),   ψ(x) = x  (x ≥ α+)                 (8)
    a = −1/(3D²), b = α+/D², c = 1 − α+²/D², d = α+³/(3D²),  D = α+ − α_t,
    so that ψ'(x) = 1 − (x − α+)²/D² for x < α+.

Smooth barriers of the target box (Appendix B, eq. 9-10):

    β−(x) = M exp(log(m/M) (x − x_min)/ε),  β+(x) = M exp(log(m/M) (x_max − x)/ε)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ._kernels import culled3_k

__all__ = ["Thresholds", "barrier", "barrier_grad"]


@dataclass(frozen=True)
class Thresholds:
    """α−, α+ and α_t, with the warped metrics of eq. 7-8 as methods (x = f_sing)."""

    alpha_minus: float
    alpha_plus: float

    @classmethod
    def from_alpha_minus(cls, alpha_minus: float, plus_ratio: float) -> "Thresholds":
        return cls(float(alpha_minus), float(alpha_minus) * float(plus_ratio))

    @property
    def alpha_t(self) -> float:
        return 0.5 * (self.alpha_minus + self.alpha_plus)

    # -- eq. 7 ---------------------------------------------------------------
    def phi(self, x):
        X = np.clip((np.asarray(x, dtype=float) - self.alpha_minus) / (self.alpha_plus - self.alpha_minus), 0.0, 1.0)
        return X**3 * (10.0 + X * (-15.0 + 6.0 * X))

    def dphi(self, x):
        w = self.alpha_plus - self.alpha_minus
        X = np.clip((np.asarray(x, dtype=float) - self.alpha_minus) / w, 0.0, 1.0)
        return 30.0 * X**2 * (1.0 - X) ** 2 / w

    def culled(self, x):
        """f_c(x) = x φ(x) (∞ stays ∞)."""
        x = np.asarray(x, dtype=float)
        return np.where(np.isfinite(x), x * self.phi(np.where(np.isfinite(x), x, 0.0)), np.inf)

    def dculled(self, x):
        """f_c'(x) = φ(x) + x φ'(x)."""
        return self.phi(x) + np.asarray(x, dtype=float) * self.dphi(x)

    def d2phi(self, x):
        w = self.alpha_plus - self.alpha_minus
        X = np.clip((np.asarray(x, dtype=float) - self.alpha_minus) / w, 0.0, 1.0)
        return 60.0 * X * (1.0 - X) * (1.0 - 2.0 * X) / (w * w)

    def d2culled(self, x):
        """f_c''(x) = 2 φ'(x) + x φ''(x)."""
        return 2.0 * self.dphi(x) + np.asarray(x, dtype=float) * self.d2phi(x)

    def culled3(self, x: float) -> tuple[float, float, float]:
        """(f_c, f_c', f_c'') at a scalar x, without numpy overhead (∞ gives (∞, 0, 0))."""
        f, f1, f2 = culled3_k(float(x), self.alpha_minus, self.alpha_plus)  # the one formula, compiled
        return float(f), float(f1), float(f2)

    # -- eq. 8 ---------------------------------------------------------------
    def psi(self, x):
        x = np.asarray(x, dtype=float)
        ap, D2 = self.alpha_plus, (self.alpha_plus - self.alpha_t) ** 2
        a, b, c, d = -1.0 / (3.0 * D2), ap / D2, 1.0 - ap * ap / D2, ap**3 / (3.0 * D2)
        cubic = ((a * x + b) * x + c) * x + d
        return np.where(x < ap, cubic, x)

    def dpsi(self, x):
        x = np.asarray(x, dtype=float)
        ap, D2 = self.alpha_plus, (self.alpha_plus - self.alpha_t) ** 2
        return np.where(x < ap, 1.0 - (x - ap) ** 2 / D2, 1.0)

    def d2psi(self, x):
        x = np.asarray(x, dtype=float)
        ap, D2 = self.alpha_plus, (self.alpha_plus - self.alpha_t) ** 2
        return np.where(x < ap, -2.0 * (x - ap) / D2, 0.0)

    def psi3(self, x: float) -> tuple[float, float, float]:
        """(ψ, ψ', ψ'') at a scalar x, without numpy overhead."""
        ap = self.alpha_plus
        if x >= ap:
            return x, 1.0, 0.0
        D2 = (ap - self.alpha_t) ** 2
        e = x - ap
        # ψ = α+ + e − e³/(3D²) is the cubic of eq. 8 written about α+ (same a, b, c, d)
        return ap + e - e * e * e / (3.0 * D2), 1.0 - e * e / D2, -2.0 * e / D2


def barrier(x, lo, hi, eps, m=0.1, M=5.0):
    """R2 terms (eq. 9-10): β−(x, lo) + β+(x, hi), elementwise, summed."""
    k = np.log(m / M) / np.asarray(eps, dtype=float)
    x = np.asarray(x, dtype=float)
    return float(np.sum(M * np.exp(k * (x - lo)) + M * np.exp(k * (hi - x))))


def barrier_grad(x, lo, hi, eps, m=0.1, M=5.0):
    """∂R2/∂x of `barrier`, elementwise."""
    k = np.log(m / M) / np.asarray(eps, dtype=float)
    x = np.asarray(x, dtype=float)
    return M * k * np.exp(k * (x - lo)) - M * k * np.exp(k * (hi - x))
