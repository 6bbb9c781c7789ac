"""Policies as Python objects with ``reset(seed)`` and ``act(obs)`` (product.md §5).

* :class:`ControllerPolicy`: the Rust controllers (``reference-mpc``, ``smoothing-mpc``,
  ``feedforward``, ``zero-change``) or a C-ABI policy plugin (``plugin:PATH.so``, see
  ``plugin/include/ultraspine_policy.h``) bound to an environment; they read the exact (float64)
  state and step index from the environment and return rest lengths in metres, so use them
  with ``action_mode="metres"``.
* :class:`SB3Policy`: a saved stable-baselines3 model (with its ``vecnormalize.pkl``), in the
  environment's action units (normalised by default).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import _core

#: The built-in controller names.
CONTROLLERS = ("reference-mpc", "smoothing-mpc", "feedforward", "zero-change")

#: The configurable controllers and their presets (defined once, in the controllers crate).
PRESETS: dict[str, tuple[str, ...]] = {c: tuple(p) for c, p in _core.controller_presets()}


def builtin_name(spec: str) -> str | None:
    """The built-in controller of a spec ``NAME[@PRESET|@FILE]`` (None if it is not one)."""
    name = spec.split("@", 1)[0]
    return name if name in CONTROLLERS else None


class ControllerPolicy:
    """A built-in Rust controller driving ``env`` (a Bend2D/Bend3D env, wrapped or not).

    ``name`` may carry its configuration (``smoothing-mpc@acc2017``, ``smoothing-mpc@my.toml``);
    ``preset`` names a preset instead, and ``config`` is a dict of overrides on top (keys as in
    a configuration file, e.g. ``{"horizon": 8, "solver": {"max_iter": 80}}``). A bad
    configuration raises ValueError naming the file, the key and the value. The resolved
    configuration is :attr:`config` (None for the baselines)."""

    def __init__(self, name: str, env, preset: str | None = None, config: dict | None = None):
        base = env.unwrapped
        info = base._task.info()
        vertebrae = info["n_bodies"]
        self._env = base
        self._controller = _core.Controller(name, info["task"], vertebrae, preset=preset, config=config)
        self.name = name if preset is None else f"{builtin_name(name) or name}@{preset}"
        #: The resolved configuration (every field), or None.
        self.config: dict | None = self._controller.config
        #: Diagnostics of the last action (status, iterations, solve and act times, fallback).
        self.diagnostics: dict = {}

    def reset(self, seed: int | None = None) -> None:
        self._controller.reset(0 if seed is None else int(seed))

    def act(self, obs=None) -> np.ndarray:
        """Rest lengths (m) for the environment's current state and step (``obs`` is unused:
        the controllers need the full-precision state)."""
        u, self.diagnostics = self._controller.act(self._env.state, self._env._task.step_index)
        return u.astype(np.float32)


class SB3Policy:
    """A saved SB3 model (``ppo_*.zip`` / ``sac_*.zip``, with the ``vecnormalize.pkl`` beside
    it if any) as ``act(obs)``, deterministic, in the environment's action units (normalised
    for the shipped models)."""

    def __init__(self, path: str | Path):
        import pickle

        from stable_baselines3 import PPO, SAC

        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"no stable-baselines3 model at {path}")
        # The algorithm the file name says (ppo_*/sac_* from `ultraspine train`) first, then the
        # other one.
        first, second = (SAC, PPO) if path.name.startswith("sac") else (PPO, SAC)
        try:
            self.model = first.load(path, device="cpu")
        except Exception as e:  # SB3 raises zipfile/KeyError/ValueError for foreign files
            try:
                self.model = second.load(path, device="cpu")
            except Exception:
                raise ValueError(f"{path} is not a stable-baselines3 PPO or SAC model: {e}") from e
        self._normalizer = None
        stats = path.parent / "vecnormalize.pkl"
        if stats.exists():
            with open(stats, "rb") as f:
                self._normalizer = pickle.load(f)
            self._normalizer.training = False
        self.name = f"sb3:{path}"
        #: Shapes the model was trained with.
        self.observation_shape = tuple(self.model.observation_space.shape)
        self.action_shape = tuple(self.model.action_space.shape)

    def reset(self, seed: int | None = None) -> None:
        pass

    def act(self, obs) -> np.ndarray:
        if self._normalizer is not None:
            obs = self._normalizer.normalize_obs(obs)
        return self.model.predict(obs, deterministic=True)[0]


__all__ = ["ControllerPolicy", "SB3Policy", "CONTROLLERS", "PRESETS", "builtin_name"]
