"""Native vector environments: every sub-environment is stepped in Rust in one call, with the
GIL released. Returned by ``gymnasium.make_vec(id, num_envs=N)`` (the default
``vectorization_mode="vector_entry_point"``)."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import seeding
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from .. import _core
from ._base import DEFAULTS, TERMINATION_REASONS, _as_actions, options_json, position_mask, spaces_of

#: Numeric info entries of every step (plus ``_key`` masks).
INFO_KEYS: tuple[str, ...] = tuple(_core.INFO_KEYS)


class BendVectorEnv(VectorEnv):
    """``num_envs`` bending environments stepped together in Rust.

    Same kwargs, spaces, rewards and termination as the single environment; sub-environment
    *i* behaves exactly (bit for bit) like a single environment seeded with ``seed + i``.
    Autoreset is ``NEXT_STEP`` (Gymnasium's default): the step after a sub-environment
    terminated or was truncated resets it, ignores its action and returns its first
    observation with reward 0 and both flags False. ``reset(options={"reset_mask": mask})``
    resets only the masked sub-environments. Truncation happens after ``max_episode_steps``
    (passed by ``make_vec`` from the registration; ``None`` = never).

    ``num_threads`` chooses who steps a large batch: ``None`` (default) rayon's global pool,
    one thread per core (or ``RAYON_NUM_THREADS``); ``1`` the calling thread only; ``n`` a
    pool of ``n`` threads of this env's own. The results are the same bits for every choice;
    batches too small to gain from splitting stay on the calling thread.

    ``infos`` is a dict of arrays (one entry per key of the single env's step info, except the
    string ``termination_reason``, which is the integer ``termination_code`` indexing
    :data:`TERMINATION_REASONS`) with the usual ``_key`` masks.
    """

    metadata = {
        "render_modes": ["rgb_array"],
        "render_fps": DEFAULTS["render_fps"],
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }
    _model = "2d"

    def __init__(
        self,
        num_envs: int,
        vertebrae: int,
        max_episode_steps: int | None,
        render_mode: str | None,
        width: int,
        height: int,
        kwargs: dict[str, Any],
        num_threads: int | None = None,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        limit = None if max_episode_steps is None or max_episode_steps < 0 else int(max_episode_steps)
        options = options_json(kwargs, vertebrae if self._model == "3d" else None)
        threads = None if num_threads is None else int(num_threads)
        self._batch = _core.BendTaskBatch(int(num_envs), limit, self._model, options, threads)
        kw = {**DEFAULTS, **kwargs}
        info = self._batch.info()
        self.num_envs = int(num_envs)
        self.max_episode_steps = limit
        self.dt: float = info["control_period"]
        self.metadata = {**type(self).metadata, "render_fps": int(kw["render_fps"])}
        self.render_mode = render_mode
        self._render_inset = bool(kw["render_inset"])
        self.width, self.height = int(width), int(height)
        self.single_observation_space, self.single_action_space = spaces_of(self._batch)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._reset_noise_scale = float(kw["reset_noise_scale"])
        self._initial_state = np.asarray(info["initial_state"], dtype=np.float64)
        #: Where each quantity sits in a sub-environment's state (the core's layout).
        self.state_layout: _core.StateLayout = info["state_layout"]
        self._position_mask = position_mask(self.state_layout)
        self._rngs = [seeding.np_random()[0] for _ in range(self.num_envs)]
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._all = np.ones(self.num_envs, dtype=bool)

    def _draw_resets(self, mask: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
        """Noise seeds (and perturbed start states) for the masked sub-envs, each from its own
        generator in the order the single environment draws them."""
        seeds = np.zeros(self.num_envs, dtype=np.uint64)
        states = None
        if self._reset_noise_scale > 0:
            states = np.tile(self._initial_state, (self.num_envs, 1))
        for i in np.flatnonzero(mask):
            rng = self._rngs[i]
            seeds[i] = int(rng.integers(2**63))
            if states is not None:
                s = self._reset_noise_scale
                states[i] = self._initial_state + self._position_mask * rng.uniform(
                    -s, s, size=self._initial_state.shape
                )
        return seeds, states

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed if isinstance(seed, int) else None)
        if seed is not None:
            seeds = [seed + i for i in range(self.num_envs)] if isinstance(seed, int) else list(seed)
            if len(seeds) != self.num_envs:
                raise ValueError(f"got {len(seeds)} seeds for {self.num_envs} environments")
        else:
            seeds = [None] * self.num_envs
        mask = self._all
        if options is not None and "reset_mask" in options:
            mask = options["reset_mask"]
            if not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (self.num_envs,)):
                raise ValueError(
                    f"options['reset_mask'] must be a bool array of shape ({self.num_envs},), got {mask!r}"
                )
            if not mask.any():
                raise ValueError("options['reset_mask'] selects no environment")
        for i in np.flatnonzero(mask):
            if seeds[i] is not None:
                self._rngs[i] = seeding.np_random(seeds[i])[0]
        noise_seeds, states = self._draw_resets(mask)
        obs = self._batch.reset(noise_seeds, mask, states)
        self._autoreset = self._autoreset & ~mask
        return obs, {}

    def step(self, actions):
        a = actions if type(actions) is np.ndarray and actions.dtype == np.float32 else _as_actions(actions)
        # Every check comes before the autoreset below: a refused step changes nothing.
        if a.shape != self.action_space.shape:
            raise ValueError(
                f"actions must have shape {self.action_space.shape} (num_envs, action dim), got "
                f"{'None' if actions is None else a.shape}; no environment was stepped or reset"
            )
        skip = None
        if self._autoreset.any():
            skip = self._autoreset
            live = a[~skip]
            if not np.isfinite(live).all():
                env, index = np.argwhere(~np.isfinite(a) & ~skip[:, None])[0]
                raise ValueError(
                    f"action[{env}, {index}] is not finite ({a[env, index]}); no environment was stepped or reset"
                )
            noise_seeds, states = self._draw_resets(skip)
            self._batch.reset(noise_seeds, skip, states)
        obs, rewards, terminated, truncated, comps = self._batch.step(a, skip)
        mask = self._all if skip is None else ~skip
        infos: dict[str, Any] = {}
        for k in INFO_KEYS:
            infos[k] = comps[k]
            infos["_" + k] = mask
        self._autoreset = terminated | truncated
        return obs, rewards, terminated, truncated, infos

    def render(self):
        if self.render_mode == "rgb_array":
            return tuple(
                self._batch.render(i, self.width, self.height, self._render_inset) for i in range(self.num_envs)
            )
        return None

    def close_extras(self, **kwargs):
        pass

    def __getstate__(self):
        return self.__dict__.copy()

    def __setstate__(self, state):
        self.__dict__.update(state)


class Bend2DVectorEnv(BendVectorEnv):
    """Native vector version of :class:`~ultraspine.envs.Bend2DEnv` (``ultraspine/Bend2D-v0``)."""

    _model = "2d"

    def __init__(
        self,
        num_envs: int = 1,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        num_threads: int | None = None,
        **kwargs,
    ):
        super().__init__(num_envs, 1, max_episode_steps, render_mode, width, height, kwargs, num_threads)


class Bend3DVectorEnv(BendVectorEnv):
    """Native vector version of :class:`~ultraspine.envs.Bend3DEnv` (``ultraspine/Bend3D-v0``)."""

    _model = "3d"

    def __init__(
        self,
        num_envs: int = 1,
        vertebrae: int = 3,
        max_episode_steps: int | None = None,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        num_threads: int | None = None,
        **kwargs,
    ):
        super().__init__(num_envs, vertebrae, max_episode_steps, render_mode, width, height, kwargs, num_threads)


__all__ = ["BendVectorEnv", "Bend2DVectorEnv", "Bend3DVectorEnv", "TERMINATION_REASONS", "INFO_KEYS"]
