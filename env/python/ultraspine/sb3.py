"""stable-baselines3 adapter of the native vector environments.

SB3 has its own ``VecEnv`` API (it rejects ``gymnasium.vector.VectorEnv``): same-step
autoreset, ``dones = terminated | truncated``, ``info["terminal_observation"]`` and
``info["TimeLimit.truncated"]`` on the done step, a list of info dicts. :class:`SB3VecEnv`
provides exactly that on top of :class:`~ultraspine.envs.BendVectorEnv`, keeping the whole
batch in one Rust call per step.

>>> import gymnasium as gym, ultraspine
>>> from ultraspine.sb3 import SB3VecEnv
>>> venv = SB3VecEnv(gym.make_vec("ultraspine/Bend2D-v0", num_envs=8))
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from .envs.vector import INFO_KEYS, TERMINATION_REASONS, BendVectorEnv


class SB3VecEnv(VecEnv):
    """An SB3 ``VecEnv`` over a native :class:`~ultraspine.envs.BendVectorEnv`."""

    def __init__(self, venv: BendVectorEnv):
        if not isinstance(venv, BendVectorEnv):
            raise TypeError(f"expected a BendVectorEnv (gymnasium.make_vec of an ultraspine id), got {type(venv)}")
        self.venv = venv
        super().__init__(venv.num_envs, venv.single_observation_space, venv.single_action_space)
        self.render_mode = venv.render_mode
        self._actions: np.ndarray | None = None

    def reset(self):
        seed = None if all(s is None for s in self._seeds) else list(self._seeds)
        obs, _ = self.venv.reset(seed=seed)
        self._reset_seeds()
        self._reset_options()
        self.reset_infos = [{} for _ in range(self.num_envs)]
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions, dtype=np.float32).reshape(self.num_envs, -1)

    def step_wait(self):
        assert self._actions is not None, "step_async first"
        obs, rewards, terminated, truncated, comps = self.venv.step(self._actions)
        dones = terminated | truncated
        infos: list[dict[str, Any]] = []
        codes = comps["termination_code"]
        for i in range(self.num_envs):
            info = {k: comps[k][i].item() for k in INFO_KEYS if k != "termination_code"}
            info["termination_reason"] = TERMINATION_REASONS[int(codes[i])]
            infos.append(info)
        if dones.any():
            idx = np.flatnonzero(dones)
            for i in idx:
                infos[i]["terminal_observation"] = obs[i].copy()
                infos[i]["TimeLimit.truncated"] = bool(truncated[i] and not terminated[i])
            reset_obs, _ = self.venv.reset(options={"reset_mask": dones})
            obs = np.where(dones[:, None], reset_obs, obs)
        return obs, rewards.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_images(self):
        frames = self.venv.render()
        return list(frames) if frames is not None else [None] * self.num_envs

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        return [getattr(self.venv, attr_name) for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        return [getattr(self.venv, method_name)(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]


__all__ = ["SB3VecEnv"]
