"""The bending environments and their native vector versions."""

from .bend2d import Bend2DEnv
from .bend3d import Bend3DEnv
from .vector import Bend2DVectorEnv, Bend3DVectorEnv, BendVectorEnv

__all__ = ["Bend2DEnv", "Bend3DEnv", "BendVectorEnv", "Bend2DVectorEnv", "Bend3DVectorEnv"]
