"""Generic numerical solvers (no mechanism knowledge; from linkopt only the compiler, `linkopt.jit`): σ_min,
Levenberg–Marquardt, projected BFGS, a model trust region, and their compiled kernels."""

from . import bfgs, _kernels, results, linalg, trust_region

# the seam: each module's __all__ (computed before the star imports, which may shadow a module's name)
__all__ = [*bfgs.__all__, *_kernels.__all__, *results.__all__, *linalg.__all__, *trust_region.__all__]

from .bfgs import *  # noqa: E402,F401,F403
from ._kernels import *  # noqa: E402,F401,F403
from .results import *  # noqa: E402,F401,F403
from .linalg import *  # noqa: E402,F401,F403
from .trust_region import *  # noqa: E402,F401,F403
