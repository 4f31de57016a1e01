r"""The singularity measure (paper §III, eq. 3).

    f_sing(s) = 1 / σ_min(∂C_FK/∂s) + 1 / σ_min(∂C_BK/∂s)                 (3)

σ_min is the smallest of the n singular values of an m × n Jacobian (m ≥ n;
planar linkages modelled in 3-D are over-constrained, m > n, yet have full
column rank away from singularities). Both Jacobians are homogenized by the
reference length L (lengths in the state and in positional rows divided by L;
see constraints.py), so f_sing is unitless. A small σ_min(FK) is a *forward*
singularity (the locked motors no longer hold the mechanism); a small
σ_min(BK) a *backward* one (the end effector is locked yet the motors can move:
the boundary of the workspace, where the output cannot push in every direction).
When m < n the Jacobian is rank-deficient and σ_min = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..kinematics import State, evaluate, layout
from ..model import Mechanism, System
from ..solvers import reciprocal, sigma_min

__all__ = ["SingularityMeasure", "sigma_min", "sigma_min_fk", "sigma_min_bk", "singularity_measure", "f_sing"]


@dataclass(frozen=True)
class SingularityMeasure:
    """``f_sing`` (eq. 3) and the two smallest singular values it is made of."""

    f_sing: float
    sigma_min_fk: float
    sigma_min_bk: float

    @property
    def kind(self) -> System:
        """Which singularity is nearer, named by the system whose Jacobian loses rank:
        ``"fk"`` (forward) or ``"bk"`` (backward); see `linkopt.model.kinds`."""
        return "fk" if self.sigma_min_fk <= self.sigma_min_bk else "bk"


def sigma_min_fk(mech: Mechanism, state: State) -> float:
    """σ_min(∂C_FK/∂s) at ``state``."""
    return sigma_min(evaluate(layout(mech, "fk"), state, None)[1])


def sigma_min_bk(mech: Mechanism, state: State) -> float:
    """σ_min(∂C_BK/∂s) at ``state``."""
    return sigma_min(evaluate(layout(mech, "bk"), state, None)[1])


def singularity_measure(mech: Mechanism, state: State) -> SingularityMeasure:
    """f_sing and both σ_min at ``state`` (eq. 3)."""
    sf, sb = sigma_min_fk(mech, state), sigma_min_bk(mech, state)
    return SingularityMeasure(reciprocal(sf) + reciprocal(sb), sf, sb)


def f_sing(mech: Mechanism, state: State) -> float:
    """f_sing(s) of eq. 3."""
    return singularity_measure(mech, state).f_sing
