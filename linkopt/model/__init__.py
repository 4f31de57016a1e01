"""Spatial algebra (rotations, quaternions) and the immutable mechanism model (parsed once, never changed; a new design is `Mechanism.with_parameters`)."""

from . import geometry, joints, kinds, mechanism, spatial

# the seam: each module's __all__ (computed before the star imports, which may shadow a module's name)
__all__ = [*geometry.__all__, *joints.__all__, *kinds.__all__, *mechanism.__all__, *spatial.__all__]

from .geometry import *  # noqa: E402,F401,F403
from .joints import *  # noqa: E402,F401,F403
from .kinds import *  # noqa: E402,F401,F403
from .mechanism import *  # noqa: E402,F401,F403
from .spatial import *  # noqa: E402,F401,F403
