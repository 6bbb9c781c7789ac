"""Learned policies evaluated by the product's own inference path (:class:`_core.MlpPolicy`).

torch evaluates a policy in float32 through a math library (MKL, oneDNN) whose kernels depend
on the CPU, so the same saved model gives a benchmark row that holds only on the machine that
produced it (a 600-step closed loop turns last-bit differences into a 2 % change of the
tracking error). The MLPs that stable-baselines3 (PPO, A2C, SAC, TD3) and RLlib (PPO's default
RLModule) train are therefore exported once to plain arrays and evaluated in Rust, in float64
with a fixed summation order and a CPU-independent ``tanh``: the same bits on every x86-64 or
aarch64 machine.

The export of an SB3 model is an ``.npz`` beside it (``ppo_bend2d.zip`` →
``ppo_bend2d.mlp.npz``) holding the layers, the observation normaliser (from
``vecnormalize.pkl``), the action bounds and a JSON header with the SHA-256 of the model and
normaliser files it came from; a stale or foreign export is re-made (needs torch), a fresh one
is loaded with numpy alone. What the exported network computes:

1. ``x = clip((obs − mean) / divisor, ±clip)`` (SB3 ``VecNormalize``: divisor √(var + ε);
   RLlib ``MeanStdFilter``: std + ε), if the model was trained with a normaliser;
2. dense layers with one activation (tanh or ReLU) after every layer but the last;
3. the deterministic action: the Gaussian mean clipped into the action box (SB3 PPO/A2C), the
   squashed mean ``tanh`` unscaled to the box (SB3 SAC, TD3), or RLlib's ``unsquash_action``
   of the mean, clipped.

Architectures outside that (CNN or dict observations, gSDE, recurrent or custom modules) raise
:class:`UnsupportedArchitecture`; the policy classes then fall back to torch and say so
(``inference == "torch"``).
"""

from __future__ import annotations

import hashlib
import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from ._core import UltraSpineError

#: Header ``format`` of an export, and its version (bumped when the layout changes; older
#: exports are re-made).
FORMAT = "ultraspine-mlp"
VERSION = 1

#: The inference paths a learned policy can run on.
INFERENCE = ("auto", "rust", "torch")


class UnsupportedArchitecture(UltraSpineError, ValueError):
    """The network is not a plain MLP the Rust path evaluates; the message says what is not."""


def exported_path(model_path: str | Path) -> Path:
    """Where the export of an SB3 model lives: beside it, ``NAME.mlp.npz``."""
    p = Path(model_path)
    return p.with_name(p.stem + ".mlp.npz")


def file_sha256(path: str | Path | None) -> str | None:
    """SHA-256 of a file (None for None)."""
    if path is None:
        return None
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def _linear_stack(modules, where: str) -> tuple[list[tuple[np.ndarray, np.ndarray]], list[str]]:
    """The (weight, bias) of every ``nn.Linear`` in ``modules`` (in order, nested containers
    flattened) and the activation after each, as names; anything else is unsupported."""
    import torch.nn as nn

    layers: list[tuple[np.ndarray, np.ndarray]] = []
    after: list[str | None] = []

    def walk(m) -> None:
        if isinstance(m, nn.Linear):
            if m.bias is None:
                raise UnsupportedArchitecture(f"{where}: a Linear layer without bias")
            layers.append((m.weight.detach().cpu().double().numpy(), m.bias.detach().cpu().double().numpy()))
            after.append(None)
        elif isinstance(m, (nn.Tanh, nn.ReLU)):
            name = "tanh" if isinstance(m, nn.Tanh) else "relu"
            if not layers or after[-1] is not None:
                raise UnsupportedArchitecture(f"{where}: an activation not directly after a Linear layer")
            after[-1] = name
        elif isinstance(m, (nn.Identity, nn.Flatten)):
            pass
        elif isinstance(m, (nn.Sequential, nn.ModuleList)):
            for c in m:
                walk(c)
        elif type(m).__name__ == "TorchMLP" and hasattr(m, "mlp"):
            walk(m.mlp)  # RLlib's MLP wrapper: the Sequential inside
        else:
            raise UnsupportedArchitecture(f"{where}: a {type(m).__name__} module")

    for m in modules:
        walk(m)
    return layers, after


def _chain(
    parts: list[tuple[list, list]], where: str
) -> tuple[list[tuple[np.ndarray, np.ndarray]], str | None, str | None]:
    """Join stacks into one network: every layer but the last followed by one activation of
    a single kind. Returns (layers, activation, the last layer's own activation or None)."""
    layers = [layer for ls, _ in parts for layer in ls]
    after = [a for _, acts in parts for a in acts]
    if not layers:
        raise UnsupportedArchitecture(f"{where}: no Linear layer")
    hidden = after[:-1]
    if any(a is None for a in hidden):
        raise UnsupportedArchitecture(f"{where}: two Linear layers without an activation between them")
    kinds = set(hidden)
    if len(kinds) > 1:
        raise UnsupportedArchitecture(f"{where}: mixed activations {sorted(kinds)}")
    return layers, (kinds.pop() if kinds else "tanh"), after[-1]


def _box_bounds(space, where: str) -> tuple[np.ndarray, np.ndarray]:
    from gymnasium import spaces

    if not isinstance(space, spaces.Box) or len(space.shape) != 1:
        raise UnsupportedArchitecture(f"{where}: the action space is {space}, not a 1-D Box")
    low, high = np.asarray(space.low, np.float64), np.asarray(space.high, np.float64)
    if not (np.all(np.isfinite(low)) and np.all(np.isfinite(high))):
        raise UnsupportedArchitecture(f"{where}: the action space is unbounded")
    return low, high


def sb3_network(model, where: str = "model") -> dict[str, Any]:
    """The exportable network of a loaded SB3 model: ``layers``, ``activation``, ``output``,
    ``action_low``, ``action_high``, ``algo``. Raises :class:`UnsupportedArchitecture`."""
    from gymnasium import spaces
    from stable_baselines3.common.distributions import DiagGaussianDistribution
    from stable_baselines3.common.policies import ActorCriticPolicy
    from stable_baselines3.common.torch_layers import FlattenExtractor

    obs_space = model.observation_space
    if not isinstance(obs_space, spaces.Box) or len(obs_space.shape) != 1:
        raise UnsupportedArchitecture(f"{where}: the observation space is {obs_space}, not a 1-D Box")
    low, high = _box_bounds(model.action_space, where)
    policy = model.policy
    algo = type(model).__name__
    if isinstance(policy, ActorCriticPolicy):  # PPO, A2C
        extractor = policy.pi_features_extractor if not policy.share_features_extractor else policy.features_extractor
        if not isinstance(extractor, FlattenExtractor):
            raise UnsupportedArchitecture(f"{where}: features extractor {type(extractor).__name__}")
        if not isinstance(policy.action_dist, DiagGaussianDistribution) or policy.squash_output:
            raise UnsupportedArchitecture(f"{where}: action distribution {type(policy.action_dist).__name__}")
        layers, act, last = _chain(
            [_linear_stack([policy.mlp_extractor.policy_net], where), _linear_stack([policy.action_net], where)], where
        )
        if last is not None:
            raise UnsupportedArchitecture(f"{where}: an activation after the action layer")
        output = "clip"
    elif hasattr(policy, "actor") and hasattr(policy.actor, "mu"):  # SAC, TD3, DDPG
        actor = policy.actor
        if not isinstance(actor.features_extractor, FlattenExtractor):
            raise UnsupportedArchitecture(f"{where}: features extractor {type(actor.features_extractor).__name__}")
        if getattr(actor, "use_sde", False):
            raise UnsupportedArchitecture(f"{where}: gSDE actor")
        if hasattr(actor, "latent_pi"):  # SAC: tanh(mu(latent_pi(x)))
            layers, act, last = _chain(
                [_linear_stack([actor.latent_pi], where), _linear_stack([actor.mu], where)], where
            )
            if last is not None:
                raise UnsupportedArchitecture(f"{where}: an activation after the mean layer")
        else:  # TD3 / DDPG: mu ends with Tanh
            layers, act, last = _chain([_linear_stack([actor.mu], where)], where)
            if last != "tanh":
                raise UnsupportedArchitecture(f"{where}: the actor does not end in tanh")
        output = "tanh-unscale"
    else:
        raise UnsupportedArchitecture(f"{where}: policy class {type(policy).__name__}")
    return dict(layers=layers, activation=act, output=output, action_low=low, action_high=high, algo=algo)


def sb3_normalizer(normalizer) -> dict[str, Any] | None:
    """``obs_mean``, ``obs_divisor``, ``obs_clip`` of a frozen SB3 ``VecNormalize`` (None if it
    does not normalise observations), exactly its ``normalize_obs``: clip((o − mean) /
    √(var + ε), ±clip_obs)."""
    if normalizer is None or not normalizer.norm_obs:
        return None
    rms = normalizer.obs_rms
    if isinstance(rms, dict):
        raise UnsupportedArchitecture("dict observation statistics")
    mean = np.asarray(rms.mean, np.float64)
    divisor = np.sqrt(np.asarray(rms.var, np.float64) + float(normalizer.epsilon))
    return dict(obs_mean=mean, obs_divisor=divisor, obs_clip=float(normalizer.clip_obs))


def save_export(path: Path, network: dict[str, Any], norm: dict[str, Any] | None, header: dict[str, Any]) -> None:
    """Write an export (atomically: a reader never sees half a file)."""
    arrays: dict[str, np.ndarray] = {}
    for i, (w, b) in enumerate(network["layers"]):
        arrays[f"layer{i}.weight"] = w
        arrays[f"layer{i}.bias"] = b
    arrays["action_low"] = network["action_low"]
    arrays["action_high"] = network["action_high"]
    if norm is not None:
        arrays["obs_mean"] = norm["obs_mean"]
        arrays["obs_divisor"] = norm["obs_divisor"]
    head = dict(
        header,
        format=FORMAT,
        version=VERSION,
        layers=len(network["layers"]),
        activation=network["activation"],
        output=network["output"],
        algo=network.get("algo"),
        obs_clip=None if norm is None else norm["obs_clip"],
    )
    arrays["header"] = np.array(json.dumps(head, sort_keys=True))
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        np.savez(f, **arrays)
    tmp.replace(path)


def load_export(path: str | Path, name: str = "mlp") -> tuple[Any, dict[str, Any]]:
    """(``_core.MlpPolicy``, header) of an export; ValueError for a file that is not one."""
    path = Path(path)
    try:
        with np.load(path, allow_pickle=False) as z:
            head = json.loads(str(z["header"]))
            if head.get("format") != FORMAT:
                raise ValueError(f"{path} is not an {FORMAT} export")
            layers = [(z[f"layer{i}.weight"], z[f"layer{i}.bias"]) for i in range(int(head["layers"]))]
            norm = ("obs_mean" in z.files) and (z["obs_mean"], z["obs_divisor"])
            low, high = z["action_low"], z["action_high"]
    except (OSError, KeyError, json.JSONDecodeError, ValueError) as e:
        raise ValueError(f"{path}: not a readable {FORMAT} export ({e})") from e
    return build(
        layers,
        head["activation"],
        head["output"],
        low,
        high,
        norm[0] if norm else None,
        norm[1] if norm else None,
        head.get("obs_clip"),
        name,
    ), head


def build(layers, activation, output, low, high, mean=None, divisor=None, clip=None, name="mlp"):
    """The Rust policy (``_core.MlpPolicy``) from arrays; ValueError for shapes that do not
    chain."""
    return _core.MlpPolicy(
        [(np.ascontiguousarray(w, np.float64), np.ascontiguousarray(b, np.float64)) for w, b in layers],
        activation,
        output,
        np.asarray(low, np.float64),
        np.asarray(high, np.float64),
        None if mean is None else np.asarray(mean, np.float64),
        None if divisor is None else np.asarray(divisor, np.float64),
        None if clip is None else float(clip),
        name,
    )


def is_current(header: dict[str, Any], model_sha: str, normalizer_sha: str | None) -> bool:
    """Whether an export's header says it came from these exact files in this format."""
    return (
        header.get("version") == VERSION
        and header.get("model_sha256") == model_sha
        and header.get("normalizer_sha256") == normalizer_sha
    )


#: The environment kwargs a model was trained with, recorded by ``ultraspine train``: inside an
#: SB3 model's ``.zip`` as an extra member (SB3's loader reads only its own members and ignores
#: it) and as a file in an RLlib checkpoint. Inside the zip, the record travels with the model:
#: a model copied on its own still acts in the mode it was trained in (a residual policy
#: evaluated in the default mode scored 23.5 mm on bend3d instead of 0.898 mm).
RECORD_NAME = "ultraspine_env.json"

#: Only the kwargs that change what a policy sees or does are recorded.
RECORDED_KWARGS = ("action_mode", "residual_scale", "reference_lookahead", "reference_input_lookahead", "action_margin")


def metadata_path(model_path: str | Path) -> Path:
    """``NAME.env.json`` beside ``NAME.zip``: where models trained before the record moved into
    the zip keep it; still read (:func:`read_model_record`), no longer written."""
    p = Path(model_path)
    return p.with_name(p.stem + ".env.json")


def _record_text(task: str, env_kwargs: dict[str, Any]) -> str:
    kept = {k: (list(v) if isinstance(v, tuple) else v) for k, v in env_kwargs.items() if k in RECORDED_KWARGS}
    return json.dumps({"task": task, "env_kwargs": kept}, indent=2, sort_keys=True) + "\n"


def write_metadata(path: str | Path, task: str, env_kwargs: dict[str, Any]) -> None:
    """Record the task and the (recorded) environment kwargs in a file (an RLlib checkpoint's
    :data:`RECORD_NAME`)."""
    Path(path).write_text(_record_text(task, env_kwargs))


def write_model_record(model_path: str | Path, task: str, env_kwargs: dict[str, Any]) -> None:
    """Record the task and environment kwargs inside an SB3 model's zip, replacing an older
    record."""
    path = Path(model_path)
    with zipfile.ZipFile(path) as z:
        members = [(info, z.read(info)) for info in z.infolist() if info.filename != RECORD_NAME]
    tmp = path.with_name(path.name + ".tmp")
    with zipfile.ZipFile(tmp, "w") as z:
        for info, data in members:
            z.writestr(info, data)
        z.writestr(zipfile.ZipInfo(RECORD_NAME, date_time=(1980, 1, 1, 0, 0, 0)), _record_text(task, env_kwargs))
    tmp.replace(path)


def _parse_record(text: str, where: str) -> dict[str, Any]:
    try:
        record = json.loads(text)
        kwargs = record["env_kwargs"]
    except (json.JSONDecodeError, KeyError, TypeError) as e:
        raise ValueError(f"{where}: not an ultraspine environment record ({e})") from e
    if not isinstance(kwargs, dict) or set(kwargs) - set(RECORDED_KWARGS):
        raise ValueError(f"{where}: env_kwargs must be an object with keys among {', '.join(RECORDED_KWARGS)}")
    return kwargs


def read_metadata(path: str | Path) -> dict[str, Any]:
    """The environment kwargs recorded in a file (empty when there is none: the defaults);
    ValueError for a file that is not a record."""
    path = Path(path)
    if not path.is_file():
        return {}
    return _parse_record(path.read_text(), str(path))


def read_model_record(model_path: str | Path) -> tuple[dict[str, Any], str | None]:
    """The environment kwargs an SB3 model was trained with and where they were found: the
    record inside its zip, or an older model's ``NAME.env.json``; ``({}, None)`` for a model
    that carries none (trained elsewhere: the environment's defaults). ValueError for an
    unreadable record, or for two records that disagree."""
    path = Path(model_path)
    inside = None
    try:
        with zipfile.ZipFile(path) as z:
            if RECORD_NAME in z.namelist():
                inside = _parse_record(z.read(RECORD_NAME).decode("utf-8"), f"{path}:{RECORD_NAME}")
    except zipfile.BadZipFile as e:
        raise ValueError(f"{path}: not a stable-baselines3 model archive ({e})") from e
    beside_path = metadata_path(path)
    beside = read_metadata(beside_path) if beside_path.is_file() else None
    if inside is not None and beside is not None and inside != beside:
        raise ValueError(
            f"{path} records env_kwargs {inside} but {beside_path} says {beside}; remove the stale {beside_path.name}"
        )
    if inside is not None:
        return inside, f"{path.name}:{RECORD_NAME}"
    if beside is not None:
        return beside, str(beside_path)
    return {}, None


def check_action_mode(recorded: dict[str, Any], wanted: str | None, where: str) -> None:
    """Refuse a model trained in another action mode than ``wanted`` (None: no check): its
    actions would mean other rest lengths."""
    if wanted is None:
        return
    trained = recorded.get("action_mode", "normalized")
    if trained != wanted:
        raise ValueError(
            f"{where} was trained with action_mode={trained!r}; it cannot act in action_mode={wanted!r} "
            f"(its actions would mean other rest lengths)"
        )


def rllib_network(module, where: str = "checkpoint") -> dict[str, Any]:
    """The exportable network of a new-API-stack RLlib PPO RLModule (MLP actor encoder, MLP
    pi head, diagonal Gaussian): the pi head's mean rows only. Raises
    :class:`UnsupportedArchitecture`."""
    dist = module.get_inference_action_dist_cls()
    if "DiagGaussian" not in getattr(dist, "__name__", ""):
        raise UnsupportedArchitecture(f"{where}: action distribution {getattr(dist, '__name__', dist)}")
    encoder = getattr(module, "encoder", None)
    pi = getattr(module, "pi", None)
    if encoder is None or pi is None:
        raise UnsupportedArchitecture(f"{where}: an RLModule without encoder and pi head")
    actor = getattr(encoder, "actor_encoder", None) or getattr(encoder, "encoder", None)
    if actor is None:
        raise UnsupportedArchitecture(f"{where}: encoder {type(encoder).__name__}")
    parts = [_linear_stack([getattr(actor, "net", actor)], where), _linear_stack([getattr(pi, "net", pi)], where)]
    layers, act, last = _chain(parts, where)
    if last is not None:
        raise UnsupportedArchitecture(f"{where}: an activation after the pi head")
    low, high = _box_bounds(module.action_space, where)
    m = len(low)
    w, b = layers[-1]
    if w.shape[0] == 2 * m:  # mean and log-std: the deterministic action is the mean
        layers[-1] = (w[:m], b[:m])
    elif w.shape[0] != m:
        raise UnsupportedArchitecture(f"{where}: pi head gives {w.shape[0]} outputs for {m} actions")
    return dict(
        layers=layers, activation=act, output="unsquash-clip", action_low=low, action_high=high, algo="rllib-ppo"
    )


__all__ = [
    "FORMAT",
    "VERSION",
    "INFERENCE",
    "UnsupportedArchitecture",
    "exported_path",
    "file_sha256",
    "sb3_network",
    "sb3_normalizer",
    "rllib_network",
    "save_export",
    "load_export",
    "build",
    "is_current",
    "RECORDED_KWARGS",
    "metadata_path",
    "write_metadata",
    "write_model_record",
    "read_metadata",
    "read_model_record",
    "RECORD_NAME",
    "check_action_mode",
]
