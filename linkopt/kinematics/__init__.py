"""Maximal-coordinate kinematics: states, constraints, FK/BK solves, continuation (one
predictor–corrector step, `StepRules`) and sensitivities."""

from . import constraints, continuation, kernels, limited, limits, mobility, reference, sensitivity, solve, state

# the seam: each module's __all__ (computed before the star imports, which may shadow a module's name)
__all__ = [*constraints.__all__, *continuation.__all__, *kernels.__all__, *limited.__all__, *limits.__all__, *mobility.__all__, *reference.__all__, *sensitivity.__all__, *solve.__all__, *state.__all__]

from .constraints import *  # noqa: E402,F401,F403
from .continuation import *  # noqa: E402,F401,F403
from .kernels import *  # noqa: E402,F401,F403
from .limited import *  # noqa: E402,F401,F403
from .limits import *  # noqa: E402,F401,F403
from .mobility import *  # noqa: E402,F401,F403
from .reference import *  # noqa: E402,F401,F403
from .sensitivity import *  # noqa: E402,F401,F403
from .solve import *  # noqa: E402,F401,F403
from .state import *  # noqa: E402,F401,F403
