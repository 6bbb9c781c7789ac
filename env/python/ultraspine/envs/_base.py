"""What the 2D and 3D bending environments share: kwargs → Rust task, spaces, seeding."""

from __future__ import annotations

import copy
import json
import math
import time
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .. import _core

#: The default kwargs of both environments (the 3D env adds ``vertebrae``), from the Rust
#: options struct, the one place they are written (``env/src/options.rs``).
DEFAULTS: dict[str, Any] = {k: v for k, v in json.loads(_core.ENV_DEFAULTS).items() if k != "vertebrae"}

_NON_INTERACTIVE = {"agg", "pdf", "ps", "svg", "pgf", "cairo", "template"}

#: ``info["termination_reason"]`` values, indexed by the vector env's ``termination_code``.
TERMINATION_REASONS: tuple[str, ...] = tuple(_core.TERMINATION_REASONS)


def _as_actions(action: Any) -> np.ndarray:
    """``action`` as float32 (a ValueError for None or anything numpy cannot make numbers of)."""
    if action is None:
        return np.empty((), np.float32)
    try:
        return np.asarray(action, dtype=np.float32)
    except (TypeError, ValueError) as e:
        raise ValueError(f"action must be an array of numbers, got {type(action).__name__}: {e}") from None


def _plain(value: Any) -> Any:
    """numpy scalars as the Python values they hold (json cannot write them); anything else
    json cannot write is a TypeError naming its type."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"a keyword argument of type {type(value).__name__} is not a number, bool, string or list")


def options_json(kw: dict[str, Any], vertebrae: int | None = None) -> str:
    """The environments' kwargs (and the 3D tasks' ``vertebrae``) as the JSON object that
    ``_core.BendTask`` / ``BendTaskBatch`` take; Rust checks every type and range, so
    ``noise="false"`` or ``vertebrae=2.5`` is a TypeError naming the argument, not a
    coercion."""
    options = dict(kw)
    if vertebrae is not None:
        options["vertebrae"] = vertebrae
    for key, value in options.items():
        # JSON has no NaN or infinity: refuse them here, by name, before they become text.
        if isinstance(value, float) and not math.isfinite(value):
            raise ValueError(f"{key}: must be finite, got {value}")
    return json.dumps(options, default=_plain)


def task_options(task: str) -> dict[str, Any]:
    """The ``timing`` and ``variant`` kwargs of a core task name (``bend3d-paper`` →
    timing ``paper``, variant ``physical``)."""
    suffix = task[len("bend2d") :]
    return {
        "timing": "default" if suffix == "" else "paper",
        "variant": "legacy" if suffix == "-legacy" else "physical",
    }


def spaces_of(core) -> tuple[spaces.Box, spaces.Box]:
    """(observation_space, action_space) of one environment of a Rust task or batch."""
    lo, hi = core.observation_bounds()
    obs = spaces.Box(lo, hi, dtype=np.float32)
    alo, ahi = core.action_bounds()
    act = spaces.Box(alo, ahi, dtype=np.float32)
    return obs, act


def position_mask(layout: _core.StateLayout) -> np.ndarray:
    """1 on the position/angle entries of a state vector, 0 on the velocities."""
    mask = np.zeros(layout.state_len)
    for b in range(layout.vertebrae):
        mask[layout.coordinates(b)] = 1.0
    return mask


class BendEnv(gym.Env[np.ndarray, np.ndarray]):
    """Base of :class:`Bend2DEnv` and :class:`Bend3DEnv` (see their docstrings)."""

    # One frame per control step, played back at ``render_fps`` (default 30: slow motion).
    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": DEFAULTS["render_fps"]}
    _model = "2d"

    def __init__(
        self,
        vertebrae: int,
        render_mode: str | None,
        width: int,
        height: int,
        kwargs: dict[str, Any],
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        # Rust checks every kwarg (unknown ones, types, ranges) before anything is built.
        self._task = _core.BendTask(self._model, options_json(kwargs, vertebrae if self._model == "3d" else None))
        kw = {**DEFAULTS, **kwargs}
        info = self._task.info()
        self.dt: float = info["control_period"]
        #: Control steps of one episode of this task (the registered ``max_episode_steps``
        #: for the default timing; 399 / 79 with ``timing="paper"``).
        self.episode_steps: int = info["episode_steps"]
        self.metadata = {**type(self).metadata, "render_fps": int(kw["render_fps"])}
        self.render_mode = render_mode
        self._render_inset = bool(kw["render_inset"])
        self.width, self.height = int(width), int(height)
        self.observation_space, self.action_space = spaces_of(self._task)
        self._reset_noise_scale = float(kw["reset_noise_scale"])
        self._initial_state = np.asarray(info["initial_state"], dtype=np.float64)
        #: Where each quantity sits in the state (the core's layout).
        self.state_layout: _core.StateLayout = info["state_layout"]
        self._position_mask = position_mask(self.state_layout)
        self._config = kw
        self._last_info: dict[str, Any] = {}
        self._window = None
        self._last_draw = -np.inf

    # --- Gymnasium API -------------------------------------------------------------------
    def step(self, action):
        a = action if type(action) is np.ndarray and action.dtype == np.float32 else _as_actions(action)
        if a.shape != self.action_space.shape:
            raise ValueError(
                f"action must have shape {self.action_space.shape}, got "
                f"{'None' if action is None else a.shape}; the environment is unchanged"
            )
        obs, reward, terminated, info = self._task.step(a)
        self._last_info = info
        if self.render_mode == "human":
            self._show()
        return obs, reward, terminated, False, info

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        initial_state = None if options is None else options.get("initial_state")
        if initial_state is not None:
            initial_state = np.asarray(initial_state, dtype=np.float64)
            if initial_state.shape != self._initial_state.shape:
                raise ValueError(
                    f"options['initial_state'] must have shape {self._initial_state.shape}, got {initial_state.shape}"
                )
        # A refused reset changes nothing: the generator is put back if the Rust side refuses
        # the state (non-finite, at the Euler singularity), so the next seedless reset is the
        # one it would have been.
        before = (copy.deepcopy(self._np_random), self._np_random_seed)
        super().reset(seed=seed)
        try:
            obs = self.reset_model(initial_state)
        except Exception:
            self._np_random, self._np_random_seed = before
            raise
        if self.render_mode == "human":
            self._show(force=True)
        return obs, self._get_reset_info()

    def render(self):
        if self.render_mode == "rgb_array":
            return self._task.render(self.width, self.height, self._render_inset)
        if self.render_mode == "human":
            self._show(force=True)
        return None

    def close(self):
        if self._window is not None:
            import matplotlib.pyplot as plt

            plt.close(self._window[0])
            self._window = None

    def _show(self, force: bool = False) -> None:
        """``human`` mode: the rgb_array frame in a matplotlib window, at most 30 frames per
        wall-clock second; nothing when matplotlib has no interactive backend (headless)."""
        now = time.perf_counter()
        if not force and now - self._last_draw < 1 / 30:
            return
        self._last_draw = now
        try:
            import matplotlib
        except ImportError:
            return
        if matplotlib.get_backend().lower() in _NON_INTERACTIVE:
            return
        import matplotlib.pyplot as plt

        frame = self._task.render(self.width, self.height, self._render_inset)
        if self._window is None:
            fig, ax = plt.subplots()
            ax.set_axis_off()
            self._window = (fig, ax.imshow(frame))
        else:
            self._window[1].set_data(frame)
        plt.pause(0.001)

    # --- v5-style helpers ----------------------------------------------------------------
    def reset_model(self, initial_state=None) -> np.ndarray:
        """Start state (the task's, or ``options["initial_state"]``), perturbed uniformly by
        ``reset_noise_scale`` on positions and angles; the Rust noise is reseeded. Every
        random draw comes from ``self.np_random``."""
        noise_seed = int(self.np_random.integers(2**63))
        x0 = self._initial_state if initial_state is None else np.asarray(initial_state, dtype=np.float64)
        if self._reset_noise_scale > 0:
            x0 = x0 + self._position_mask * self.np_random.uniform(
                -self._reset_noise_scale, self._reset_noise_scale, size=x0.shape
            )
            return self._task.reset(x0, noise_seed)
        return self._task.reset(None if initial_state is None else x0, noise_seed)

    def _get_obs(self) -> np.ndarray:
        return self._task.observation()

    def _get_rew(self) -> tuple[float, dict[str, float]]:
        """The last step's reward and its components (computed in Rust during ``step``)."""
        keys = ("reward_position", "reward_angle", "reward_action_rate", "reward_termination")
        info = {k: self._last_info.get(k, 0.0) for k in keys}
        return sum(info.values()), info

    def _get_reset_info(self) -> dict[str, Any]:
        pos, ang, top_pos, top_ang = self._task.errors()
        return {
            "position_error": pos,
            "angle_error": ang,
            "top_position_error": top_pos,
            "top_angle_error": top_ang,
            "step": 0,
        }

    # --- simulator access (for MPC policies and analysis) ---------------------------------
    @property
    def state(self) -> np.ndarray:
        """The spine's state (core layout, SI units)."""
        return self._task.state()

    def tensions(self) -> np.ndarray:
        """Cable tensions under the last rest lengths, N."""
        return self._task.tensions()

    def rest_lengths(self) -> np.ndarray:
        """Rest lengths applied last, m."""
        return self._task.rest_lengths()

    def node_positions(self) -> np.ndarray:
        """World node positions, (bodies, nodes, 3), fixed vertebra first."""
        return self._task.node_positions()

    def reference_states(self) -> np.ndarray:
        """The reference trajectory, (samples, n_states)."""
        return self._task.reference_states()

    def reference_inputs(self) -> np.ndarray:
        """The inverse-statics rest lengths along the reference, (samples, n_cables), m."""
        return self._task.reference_inputs()

    def rest_lengths_to_action(self, u, step: int | None = None) -> np.ndarray:
        """Rest lengths (m) expressed in this env's action units (identity in metres mode;
        residual mode: the offset from the reference input of control step ``step``, default
        the current one, in units of ``residual_scale``)."""
        u = np.asarray(u, dtype=np.float64)
        if self._config["action_mode"] == "metres":
            return u.astype(np.float32)
        if self._config["action_mode"] == "residual":
            k = self._task.step_index if step is None else int(step)
            ref = self.reference_inputs()[min(k, self.episode_steps - 1)]
            return ((u - ref) / self._config["residual_scale"]).astype(np.float32)
        info = self._task.info()
        lo, hi = info["rest_length_low"], info["rest_length_high"]
        return ((2 * u - lo - hi) / (hi - lo)).astype(np.float32)
