"""Generic numerical solvers (no mechanism knowledge, nothing imported from linkopt): σ_min,
Levenberg–Marquardt, projected BFGS, a model trust region."""

from . import bfgs, least_squares, linalg, trust_region

# the seam: each module's __all__ (computed before the star imports, which may shadow a module's name)
__all__ = [*bfgs.__all__, *least_squares.__all__, *linalg.__all__, *trust_region.__all__]

from .bfgs import *  # noqa: E402,F401,F403
from .least_squares import *  # noqa: E402,F401,F403
from .linalg import *  # noqa: E402,F401,F403
from .trust_region import *  # noqa: E402,F401,F403
