"""ULTRA Spine tensegrity robot: Gymnasium environments simulated in Rust.

``import ultraspine`` registers

* ``ultraspine/Bend2D-v0`` (:class:`ultraspine.envs.Bend2DEnv`, native vector env
  :class:`ultraspine.envs.Bend2DVectorEnv`), and
* ``ultraspine/Bend3D-v0`` (:class:`ultraspine.envs.Bend3DEnv` /
  :class:`ultraspine.envs.Bend3DVectorEnv`),

both with ``max_episode_steps`` = the task's length (600 control steps of 1 ms). The Rust
simulator is :class:`ultraspine.Simulator`; the stable-baselines3 adapter of the vector envs is
:class:`ultraspine.sb3.SB3VecEnv`.

Every error of the package's own making derives from :class:`ultraspine.UltraSpineError` and
from the built-in exception it has always been (``SimulationError`` a ``RuntimeError``,
``InfeasiblePoseError``, ``PluginError`` and ``ultraspine.bench.BenchError`` a ``ValueError``,
...; the table is in env/README.md), so ``except ValueError`` still catches them.
"""

from __future__ import annotations

import copyreg

import gymnasium as gym

from . import _core
from ._core import (
    EPISODE_STEPS,
    InfeasiblePoseError,
    PluginError,
    SimulationError,
    Simulator,
    StateLayout,
    UltraSpineError,
)

__all__ = [
    "Simulator",
    "StateLayout",
    "UltraSpineError",
    "SimulationError",
    "InfeasiblePoseError",
    "PluginError",
    "EPISODE_STEPS",
]
__version__ = "0.1.0"


def _restore(cls_name: str, text: str):
    return getattr(_core, cls_name).from_json(text)


def _reduce(obj):
    return _restore, (type(obj).__name__, obj.to_json())


# Pickling and deep copies of the Rust objects go through their JSON snapshots (the whole
# state: spine, clock, noise stream, step index, previous action).
for _cls in (_core.Simulator, _core.BendTask, _core.BendTaskBatch):
    copyreg.pickle(_cls, _reduce)


def _register() -> None:
    for name in ("Bend2D", "Bend3D"):
        env_id = f"ultraspine/{name}-v0"
        if env_id in gym.registry:
            continue
        gym.register(
            id=env_id,
            entry_point=f"ultraspine.envs.{name.lower()}:{name}Env",
            vector_entry_point=f"ultraspine.envs.vector:{name}VectorEnv",
            max_episode_steps=EPISODE_STEPS,
        )


_register()
