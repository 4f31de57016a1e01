"""The paper's analysis: thresholds, f_sing, the target grid, IK and adversarial samples, f_design, the dense sweep;
why a target was not reached (reach: singularity-limited or out of reach, and the limit); the fabrication-tolerance
certificate (robustness);
the time and memory estimates that bound a request (budget).

Singularity kinds are the systems' names, "fk" (forward) and "bk" (backward) (`linkopt.model.kinds`).
"""

from . import (
    box,
    budget,
    clearance,
    design,
    efforts,
    grid,
    kernels,
    local,
    locate,
    physical,
    reach,
    robustness,
    samples,
    singularity,
    sweep,
    thresholds,
    trace,
    warmup,
    worst_pose,
)

# the seam: each module's __all__ (computed before the star imports, which may shadow a module's name)
__all__ = [*box.__all__, *budget.__all__, *clearance.__all__, *design.__all__, *efforts.__all__, *grid.__all__, *kernels.__all__, *local.__all__, *locate.__all__, *physical.__all__,
           *reach.__all__, *robustness.__all__, *samples.__all__, *singularity.__all__, *sweep.__all__,
           *thresholds.__all__, *trace.__all__, *warmup.__all__, *worst_pose.__all__]

from .box import *  # noqa: E402,F401,F403
from .budget import *  # noqa: E402,F401,F403
from .clearance import *  # noqa: E402,F401,F403
from .design import *  # noqa: E402,F401,F403
from .efforts import *  # noqa: E402,F401,F403
from .grid import *  # noqa: E402,F401,F403
from .kernels import *  # noqa: E402,F401,F403
from .local import *  # noqa: E402,F401,F403
from .locate import *  # noqa: E402,F401,F403
from .physical import *  # noqa: E402,F401,F403
from .reach import *  # noqa: E402,F401,F403
from .robustness import *  # noqa: E402,F401,F403
from .samples import *  # noqa: E402,F401,F403
from .singularity import *  # noqa: E402,F401,F403
from .sweep import *  # noqa: E402,F401,F403
from .thresholds import *  # noqa: E402,F401,F403
from .trace import *  # noqa: E402,F401,F403
from .warmup import *  # noqa: E402,F401,F403
from .worst_pose import *  # noqa: E402,F401,F403
