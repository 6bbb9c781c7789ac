"""Policies as Python objects with ``reset(seed)`` and ``act(obs)`` (product.md §5).

* :class:`ControllerPolicy`: the Rust controllers (``reference-mpc``, ``smoothing-mpc``,
  ``feedforward``, ``zero-change``) or a C-ABI policy plugin (``plugin:PATH.so``, see
  ``plugin/include/ultraspine_policy.h``) bound to an environment; they read the exact (float64)
  state and step index from the environment and return rest lengths in metres, so use them
  with ``action_mode="metres"``.
* :class:`SB3Policy`: a saved stable-baselines3 model (with its ``vecnormalize.pkl``), in the
  environment's action units (normalised by default), evaluated in Rust
  (:mod:`ultraspine.learned`) or, for networks that path does not cover, by torch.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from . import _core
from ._core import UltraSpineError

#: The built-in controller names.
CONTROLLERS: tuple[str, ...] = tuple(_core.POLICY_NAMES)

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


class MissingNormalizerError(UltraSpineError, FileNotFoundError):
    """A model trained with observation normalisation whose statistics cannot be found:
    evaluating it without them would score a different (and much worse) policy."""


def _zoo_normalize(config: Path) -> bool | None:
    """Whether an RL Baselines3 Zoo ``config.yml`` says the run normalised (its
    ``normalize`` hyperparameter: ``true``, or a dict of VecNormalize kwargs); None if it does
    not say. Zoo writes the hyperparameters as a YAML list of ``[key, value]`` pairs, with
    Python tags a safe YAML loader refuses, so the pair is read from the text."""
    import re

    lines = config.read_text(errors="replace").splitlines()
    for i, line in enumerate(lines[:-1]):
        if re.fullmatch(r"(-\s+)+['\"]?normalize['\"]?", line.strip()):
            value = lines[i + 1].strip().removeprefix("-").strip().strip("'\"")
            if value.lower() in ("false", "none", "null", ""):
                return False
            # A dict of VecNormalize kwargs: observations are normalised unless it says not.
            return not re.search(r"norm_obs['\"]?\s*:\s*false", value, re.IGNORECASE)
    return None


def find_normalizer(model: Path, explicit: str | Path | None = None) -> Path | None:
    """The ``vecnormalize.pkl`` of an SB3 model: ``explicit`` if given (it must exist); else
    beside the model (``ultraspine train``), else in the one subfolder of the model's folder
    that holds one (RL Baselines3 Zoo: ``<run>/<env>/vecnormalize.pkl``); else None.
    Raises :class:`MissingNormalizerError` when none is found but a Zoo ``config.yml`` beside
    or under the model's folder says the run normalised."""
    if explicit is not None:
        p = Path(explicit)
        if not p.is_file():
            raise MissingNormalizerError(f"no normaliser (vecnormalize.pkl) at {p}")
        return p
    folder = model.parent
    beside = folder / "vecnormalize.pkl"
    if beside.is_file():
        return beside
    nested = sorted(folder.glob("*/vecnormalize.pkl"))
    if len(nested) == 1:
        return nested[0]
    if len(nested) > 1:
        raise MissingNormalizerError(
            f"{model}: several normalisers under {folder} ({', '.join(str(n) for n in nested)}); give one "
            f"explicitly (sb3:{model}@PATH.pkl, or normalizer=PATH)"
        )
    for config in [folder / "config.yml", *sorted(folder.glob("*/config.yml"))]:
        if config.is_file() and _zoo_normalize(config):
            raise MissingNormalizerError(
                f"{model} was trained with observation normalisation ({config}: normalize) but no "
                f"vecnormalize.pkl is beside it or in a subfolder; evaluating it without its statistics would "
                f"score another policy. Give the file: sb3:{model}@PATH.pkl (or normalizer=PATH)"
            )
    return None


class SB3Policy:
    """A saved SB3 model (``ppo_*.zip`` / ``sac_*.zip`` / ``td3_*.zip``, with the
    ``vecnormalize.pkl`` beside it if any) as ``act(obs)``, deterministic, in the environment's
    action units (normalised for the shipped models).

    ``inference``: ``"auto"`` (default) evaluates the network in Rust
    (:class:`ultraspine._core.MlpPolicy`, the same bits on every CPU; see
    :mod:`ultraspine.learned`) when it is a plain MLP and falls back to torch otherwise;
    ``"rust"`` refuses a network the Rust path does not cover; ``"torch"`` uses SB3's own
    ``predict``. The Rust path reads the export beside the model (``NAME.mlp.npz``) when it
    matches the model and normaliser files, without importing torch, and otherwise exports it
    there once (through torch; kept in memory if the folder is read-only).

    Attributes: ``inference`` (the path that runs, ``"rust"`` or ``"torch"``),
    ``fallback_reason`` (why torch runs under ``"auto"``, else None), ``native`` (the
    ``_core.MlpPolicy``, or None), ``normalizer_path`` (or None), ``observation_shape``,
    ``action_shape``.

    ``action_mode``: if given, the mode the caller will act in; a model trained in another
    (recorded inside the model's zip by ``ultraspine train``, or in an older model's
    ``NAME.env.json``) is refused with a ValueError. ``env_kwargs`` holds the recorded kwargs
    (the benchmark observes with them), ``env_record`` where they were found (None: the model
    carries no record and runs with the environment's defaults).

    ``normalizer``: the ``vecnormalize.pkl`` to use; by default :func:`find_normalizer`
    looks beside the model and in the RL Baselines3 Zoo layout, and refuses a model whose
    Zoo ``config.yml`` says it was trained with one that cannot be found.
    """

    _ALGOS = ("PPO", "SAC", "TD3", "A2C")

    def __init__(
        self,
        path: str | Path,
        inference: str = "auto",
        normalizer: str | Path | None = None,
        action_mode: str | None = None,
    ):
        from . import learned

        path = Path(path)
        if inference not in learned.INFERENCE:
            raise ValueError(f"inference must be one of {', '.join(learned.INFERENCE)}, got {inference!r}")
        if not path.is_file():
            raise FileNotFoundError(f"no stable-baselines3 model at {path}")
        self.name = f"sb3:{path}"
        self.path = path
        #: The environment kwargs the model was trained with (``ultraspine train`` records
        #: them inside the zip; none recorded: the defaults), and where that record was found
        #: (None: the model carries none).
        self.env_kwargs: dict
        self.env_record: str | None
        self.env_kwargs, self.env_record = learned.read_model_record(path)
        learned.check_action_mode(self.env_kwargs, action_mode, str(path))
        self.normalizer_path: Path | None = find_normalizer(path, normalizer)
        self.native = None
        self.fallback_reason: str | None = None
        self.model = None
        self._normalizer = None
        if inference != "torch":
            self.native = self._native(path, inference == "rust")
        if self.native is None:
            self._load_torch(path)
        self.inference = "rust" if self.native is not None else "torch"
        if self.native is not None:
            self.observation_shape = (self.native.observation_dim,)
            self.action_shape = (self.native.action_dim,)
        else:
            #: Shapes the model was trained with.
            self.observation_shape = tuple(self.model.observation_space.shape)
            self.action_shape = tuple(self.model.action_space.shape)

    def _native(self, path: Path, required: bool):
        """The Rust policy from a current export, or made now; None (torch fallback) for an
        architecture the Rust path does not cover, unless ``required``."""
        from . import learned

        export = learned.exported_path(path)
        model_sha = learned.file_sha256(path)
        norm_sha = learned.file_sha256(self.normalizer_path)
        if export.is_file():
            try:
                native, header = learned.load_export(export, self.name)
                if learned.is_current(header, model_sha, norm_sha):
                    return native
            except ValueError:
                pass  # unreadable or of another format: made again below
        self._load_torch(path)
        try:
            network = learned.sb3_network(self.model, str(path))
            norm = learned.sb3_normalizer(self._normalizer)
        except learned.UnsupportedArchitecture as e:
            if required:
                raise
            self.fallback_reason = str(e)
            return None
        header = dict(
            source="stable-baselines3",
            model=path.name,
            model_sha256=model_sha,
            normalizer=None if self.normalizer_path is None else self.normalizer_path.name,
            normalizer_sha256=norm_sha,
        )
        try:
            learned.save_export(export, network, norm, header)
        except OSError:
            pass  # a read-only folder: evaluate from memory
        norm = norm or {}
        return learned.build(
            network["layers"],
            network["activation"],
            network["output"],
            network["action_low"],
            network["action_high"],
            norm.get("obs_mean"),
            norm.get("obs_divisor"),
            norm.get("obs_clip"),
            self.name,
        )

    def _load_torch(self, path: Path) -> None:
        """SB3's own model and the frozen ``VecNormalize`` (torch path, and for exporting)."""
        if self.model is not None:
            return
        import pickle

        try:
            import stable_baselines3 as sb3
        except ImportError as e:
            raise ImportError(
                f"{path}: loading this model with torch (to export it for the Rust path, or to run it on torch) "
                f"needs stable-baselines3 and torch: pip install 'ultraspine[train]' (in a checkout: "
                f"requirements/train.txt) ({e})"
            ) from e

        # The algorithm the file name says (ppo_*/sac_*/td3_* from `ultraspine train`) first.
        prefix = path.name.split("_", 1)[0].upper()
        order = sorted(self._ALGOS, key=lambda a: a != prefix)
        errors = []
        for algo in order:
            try:
                self.model = getattr(sb3, algo).load(path, device="cpu")
                break
            except Exception as e:  # SB3 raises zipfile/KeyError/ValueError for foreign files
                errors.append(f"{algo}: {e}")
        else:
            raise ValueError(f"{path} is not a stable-baselines3 {'/'.join(self._ALGOS)} model: {errors[0]}")
        if self.normalizer_path is not None:
            with open(self.normalizer_path, "rb") as f:
                self._normalizer = pickle.load(f)
            self._normalizer.training = False

    def reset(self, seed: int | None = None) -> None:
        pass

    def act(self, obs) -> np.ndarray:
        if self.native is not None:
            return self.native.act(obs)
        if self._normalizer is not None:
            obs = self._normalizer.normalize_obs(obs)
        return self.model.predict(obs, deterministic=True)[0]

    def torch_act(self, obs) -> np.ndarray:
        """SB3's own deterministic ``predict`` (float32 through torch's math library), for
        comparisons with the Rust path."""
        self._load_torch(self.path)
        if self._normalizer is not None:
            obs = self._normalizer.normalize_obs(obs)
        return self.model.predict(obs, deterministic=True)[0]


__all__ = [
    "ControllerPolicy",
    "SB3Policy",
    "CONTROLLERS",
    "PRESETS",
    "builtin_name",
    "MissingNormalizerError",
    "find_normalizer",
]
