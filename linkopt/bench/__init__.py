"""`linkopt bench`: kinematics (with their anchors), sampling and map benchmarks, and the paper's Table I."""

from . import anchors, kinematics, paper

# the seam: each module's __all__ (computed before the star imports, which may shadow a module's name)
__all__ = [*anchors.__all__, *kinematics.__all__, *paper.__all__]

from .anchors import *  # noqa: E402,F401,F403
from .kinematics import *  # noqa: E402,F401,F403
from .paper import *  # noqa: E402,F401,F403
