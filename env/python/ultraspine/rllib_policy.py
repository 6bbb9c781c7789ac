"""A trained RLlib checkpoint as a policy (:class:`RLlibPolicy`): what the benchmark loads for
``rllib:DIR``. Training lives in :mod:`ultraspine.rllib`, which depends on this module, not the
other way round."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .learned import RECORD_NAME
from .raycluster import require_ray

#: The record of the environment kwargs inside an RLlib checkpoint (see
#: :data:`ultraspine.learned.RECORDED_KWARGS`).
RLLIB_METADATA = RECORD_NAME

#: Where the pieces sit in an algorithm checkpoint (``Algorithm.save_to_path``).
MODULE_SUBDIR = ("learner_group", "learner", "rl_module")
ENV_TO_MODULE_SUBDIR = ("env_runner", "env_to_module_connector")


def checkpoint_dir(path: str | Path) -> Path:
    """The algorithm checkpoint of ``path``: the directory itself, or ``path/checkpoint`` for
    the output directory of ``ultraspine train --backend rllib``. ``FileNotFoundError``
    naming what is missing otherwise."""
    p = Path(path)
    if not p.exists():
        raise FileNotFoundError(f"no RLlib checkpoint at {str(path)!r}: the path does not exist")
    for cand in (p, p / "checkpoint"):
        if cand.joinpath(*MODULE_SUBDIR).is_dir():
            return cand
    raise FileNotFoundError(
        f"{str(path)!r} is not an RLlib algorithm checkpoint: no {'/'.join(MODULE_SUBDIR)}/ in it "
        "(pass the directory written by Algorithm.save_to_path, or the --out directory of "
        "`ultraspine train --backend rllib`)"
    )


class RLlibPolicy:
    """A PPO (or any new-API-stack RLlib) checkpoint as ``act(obs) -> action``.

    ``path``: the ``--out`` directory of ``ultraspine train --backend rllib`` or the algorithm
    checkpoint directory in it (``DIR/checkpoint``). Only the RLModule (the networks) and the
    observation filter's statistics are loaded: no algorithm, no env runners, no Ray
    instance. ``act`` is deterministic and reproduces RLlib's own evaluation path
    (``explore=False``): observations through the checkpoint's ``MeanStdFilter`` (frozen), the
    module's ``forward_inference``, the action distribution's deterministic value (the
    Gaussian's mean), then RLlib's default module-to-env mapping (``normalize_actions=True``:
    from [-1, 1] to the action space's bounds, clipped to them). For the Bend envs' default
    action space [-1, 1] that is the mean clipped to [-1, 1]: actions in the env's default
    (normalised) units, as :class:`ultraspine.policies.SB3Policy`.

    Attributes: ``name`` (``"rllib:PATH"``), ``checkpoint`` (the resolved directory),
    ``module`` (the torch RLModule), ``observation_space`` (the env's, before the filter),
    ``action_space``, ``inference`` (``"rust"``: the module and filter evaluated by
    :class:`ultraspine._core.MlpPolicy`, the same bits on every CPU; ``"torch"``: the module
    itself), ``native`` and ``fallback_reason`` (as :class:`ultraspine.policies.SB3Policy`).
    ``inference="auto"`` (default) takes the Rust path for the default MLP module, ``"rust"``
    requires it, ``"torch"`` forces torch.
    """

    def __init__(
        self, path: str | Path, module_id: str | None = None, inference: str = "auto", action_mode: str | None = None
    ):
        from . import learned

        if inference not in learned.INFERENCE:
            raise ValueError(f"inference must be one of {', '.join(learned.INFERENCE)}, got {inference!r}")
        ckpt = checkpoint_dir(path)
        #: The environment kwargs the checkpoint was trained with (``ultraspine_env.json``).
        self.env_kwargs: dict = learned.read_metadata(ckpt / RLLIB_METADATA)
        learned.check_action_mode(self.env_kwargs, action_mode, str(ckpt))
        require_ray()
        from ray.rllib.core import DEFAULT_MODULE_ID, Columns
        from ray.rllib.core.rl_module.rl_module import RLModule

        module_id = module_id or DEFAULT_MODULE_ID
        module_path = ckpt.joinpath(*MODULE_SUBDIR, module_id)
        if not module_path.is_dir():
            found = sorted(d.name for d in ckpt.joinpath(*MODULE_SUBDIR).iterdir() if d.is_dir())
            raise FileNotFoundError(f"no module {module_id!r} in {ckpt} (modules: {found})")
        self._obs_key = Columns.OBS
        self._logits_key = Columns.ACTION_DIST_INPUTS
        self.module = RLModule.from_checkpoint(module_path)
        self.module.eval()
        if self.module.is_stateful():
            raise ValueError(f"{ckpt}: recurrent RLModules are not supported by RLlibPolicy")
        self._dist_cls = self.module.get_inference_action_dist_cls()
        self.action_space = self.module.action_space
        self.observation_space = self.module.observation_space
        self._filter = None
        connector_path = ckpt.joinpath(*ENV_TO_MODULE_SUBDIR)
        if connector_path.is_dir():
            self._filter = self._load_filter(connector_path)
        self.checkpoint = ckpt
        self.name = f"rllib:{path}"
        self.native = None
        self.fallback_reason: str | None = None
        if inference != "torch":
            self.native = self._native(inference == "rust")
        self.inference = "rust" if self.native is not None else "torch"

    def _native(self, required: bool):
        """The module as a Rust ``MlpPolicy`` (with the filter folded into its normaliser), or
        None (torch fallback) for an architecture the Rust path does not cover."""
        from ray.rllib.utils.numpy import SMALL_NUMBER

        from . import learned

        try:
            net = learned.rllib_network(self.module, str(self.checkpoint))
        except learned.UnsupportedArchitecture as e:
            if required:
                raise
            self.fallback_reason = str(e)
            return None
        mean = divisor = clip = None
        if self._filter is not None:
            f_mean, f_std, f_clip = self._filter
            dim = self.observation_space.shape[0]
            # As `normalize`: x − mean (if de-meaned), / (std + SMALL_NUMBER) (if de-stded).
            mean = np.zeros(dim) if f_mean is None else np.asarray(f_mean, np.float64)
            divisor = np.ones(dim) if f_std is None else np.asarray(f_std, np.float64) + SMALL_NUMBER
            clip = float(f_clip) if f_clip else None
        return learned.build(
            net["layers"],
            net["activation"],
            net["output"],
            net["action_low"],
            net["action_high"],
            mean,
            divisor,
            clip,
            self.name,
        )

    def _load_filter(self, connector_path: Path):
        """(mean, std, clip) of the checkpoint's MeanStdFilter, or None if it has none; sets
        ``observation_space`` to the env's (the pipeline's input)."""
        from ray.rllib.connectors.connector_pipeline_v2 import ConnectorPipelineV2
        from ray.rllib.connectors.env_to_module import MeanStdFilter
        from ray.rllib.utils.filter import RunningStat

        pipeline = ConnectorPipelineV2.from_checkpoint(connector_path)
        if pipeline.input_observation_space is not None:
            self.observation_space = pipeline.input_observation_space
        pieces = [c for c in pipeline.connectors if isinstance(c, MeanStdFilter)]
        if not pieces:
            return None
        state = pieces[0].get_state()
        if len(state) != 1:
            raise ValueError(f"{connector_path}: a multi-agent MeanStdFilter is not supported by RLlibPolicy")
        (agent,) = state.values()
        stats = agent["running_stats"]
        if len(stats) != 1:
            raise ValueError(f"{connector_path}: a MeanStdFilter over a nested observation space is not supported")
        rs = RunningStat.from_state(stats[0])
        mean = rs.mean if agent["de_mean_to_zero"] else None
        std = rs.std if agent["de_std_to_one"] else None
        return mean, std, agent["clip_by_value"]

    def normalize(self, obs) -> np.ndarray:
        """``obs`` (one or a batch) as the module sees it: through the frozen filter,
        element for element as RLlib's ``MeanStdFilter(update=False)``."""
        from ray.rllib.utils.numpy import SMALL_NUMBER

        x = np.asarray(obs, dtype=np.float32)
        if self._filter is None:
            return x
        mean, std, clip = self._filter
        if mean is not None:
            x = x - mean
        if std is not None:
            x = x / (std + SMALL_NUMBER)
        if clip:
            x = np.clip(x, -clip, clip)
        return x.astype(np.float32)

    def reset(self, seed: int | None = None) -> None:
        """Nothing to reset (a feed-forward policy)."""

    def act(self, obs) -> np.ndarray:
        """The deterministic action for one observation (shape ``(obs_dim,)`` →
        ``(act_dim,)``) or a batch (``(n, obs_dim)`` → ``(n, act_dim)``): through the Rust
        path when ``inference == "rust"``, else torch (:meth:`torch_act`)."""
        if self.native is not None:
            return self.native.act(obs)
        return self.torch_act(obs)

    def torch_act(self, obs) -> np.ndarray:
        """RLlib's own explore=False path through torch (float32, CPU-dependent rounding)."""
        import torch
        from ray.rllib.utils.spaces.space_utils import unsquash_action

        x = self.normalize(obs)
        single = x.ndim == len(self.observation_space.shape)
        batch = x[None] if single else x
        with torch.no_grad():
            out = self.module.forward_inference({self._obs_key: torch.from_numpy(np.ascontiguousarray(batch))})
            dist = self._dist_cls.from_logits(out[self._logits_key]).to_deterministic()
            a = dist.sample().numpy()
        a = np.asarray(unsquash_action(a, self.action_space), dtype=self.action_space.dtype)
        return a[0] if single else a


__all__ = ["RLlibPolicy", "checkpoint_dir", "RLLIB_METADATA", "MODULE_SUBDIR", "ENV_TO_MODULE_SUBDIR"]
