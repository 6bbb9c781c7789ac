"""The benchmark (product.md §5): any policy on a bending task, tracking error and compute time.

Every policy runs through the controllers crate's runner (``ultraspine._core.run_episode``):
the built-in controllers and C-ABI plugins entirely in Rust, Python policies (stable-baselines3
models, ``py:module:attr`` objects) called back from it once per control step. The metrics are
therefore computed in one place, whichever kind of policy is measured; this module only
resolves policy specifications, loops over episodes and writes the results.

Policy specifications (``--policy``):

* ``smoothing-mpc``, ``reference-mpc``, ``feedforward``, ``zero-change``: the built-ins;
* ``sb3:PATH.zip``: a stable-baselines3 model, with its ``vecnormalize.pkl`` beside it or in
  RL Baselines3 Zoo's layout (``<run>/<env>/vecnormalize.pkl``), or the one given by
  ``sb3:PATH.zip@NORMALIZER.pkl``; a Zoo run that normalised but whose statistics are missing is
  refused;
* ``rllib:PATH``: an RLlib checkpoint of ``ultraspine train --backend rllib`` (needs Ray);
  both evaluated in Rust (``--inference rust``, the default where the network is a plain MLP:
  the same row on every CPU) or through torch (``--inference torch``; the fallback for other
  networks); the JSON's ``inference`` says which ran;
* ``plugin:PATH.so``: a C-ABI policy plugin (``plugin/include/ultraspine_policy.h``);
* ``py:module:attr``: a Python object with ``reset(seed)`` and ``act(obs)``; ``attr`` may be
  the object, a class (instantiated without arguments) or a factory function. It sees the
  Gymnasium observation (float32: state, reference samples ahead, previous action) and
  answers in the environment's action units; an ``env_kwargs`` attribute (e.g.
  ``{"action_mode": "metres", "reference_lookahead": (1,)}``) chooses them, as for
  ``gym.make``.

Episode ``e`` of a run with ``--seed S`` resets the policy with ``S + e`` and, with
``--noise``, disturbs the plant with the §8 noise seeded ``S + e``.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import json
import sys
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from . import _core
from ._core import UltraSpineError
from .envs._base import options_json, task_options
from .learned import INFERENCE
from .policies import builtin_name
from .results import TASKS, slug

#: The kinds of ``--policy`` specification.
POLICY_FORMS = (
    "smoothing-mpc, reference-mpc, feedforward, zero-change (an MPC with @PRESET or @FILE.toml|.json: "
    "smoothing-mpc@acc2017), sb3:PATH.zip, rllib:PATH, plugin:PATH.so, py:module:attr"
)

#: Keys every result JSON carries (product.md §5).
REQUIRED_KEYS = (
    "task",
    "policy",
    "episodes",
    "seed",
    "noise",
    "top_rms_position_error_m",
    "top_max_position_error_m",
    "top_final_position_error_m",
    "top_rms_angle_error_rad",
    "rms_position_error_m",
    "mean_act_time_s",
    "p95_act_time_s",
    "solver_failures",
    "constraint_violations",
)


@dataclass(frozen=True)
class ParamSet:
    """The parameters a run varies: ``both`` (``--param``: the plant and the model the
    controllers and reference inputs are built on), ``plant`` (``--plant-param``: the robot
    only) and ``model`` (``--model-param``: the controllers' model only), each a dict of
    :data:`PARAMETERS` names → values; ``plant`` and ``model`` apply on top of ``both``.
    ``scale``: the factors of the task's nominal values these were resolved from, if any (a
    sweep file's ``scale`` / ``plant_scale`` / ``model_scale`` tables; recorded, not applied)."""

    both: dict[str, float] = field(default_factory=dict)
    plant: dict[str, float] = field(default_factory=dict)
    model: dict[str, float] = field(default_factory=dict)
    scale: dict[str, dict[str, float]] = field(default_factory=dict)

    @staticmethod
    def of(params: "ParamSet | dict[str, float] | None") -> "ParamSet":
        """A ParamSet from itself, a dict (``both``: today's ``params``) or None."""
        if isinstance(params, ParamSet):
            return params
        return ParamSet(both=dict(params or {}))

    def effective_plant(self) -> dict[str, float]:
        return {**self.both, **self.plant}

    def effective_model(self) -> dict[str, float]:
        return {**self.both, **self.model}

    def core_kwargs(self) -> dict[str, dict[str, float]]:
        """The ``params``, ``plant_params`` and ``model_params`` of ``_core.run_episode``."""
        return {"params": self.both, "plant_params": self.plant, "model_params": self.model}


#: Model parameters a run may vary (``params``).
PARAMETERS: tuple[str, ...] = tuple(_core.PARAMETERS)


class BenchError(UltraSpineError, ValueError):
    """A benchmark request that cannot be run (unknown task or policy, a policy that does not
    fit the task); the message says what is wrong and what is accepted."""


def check_task(task: str) -> str:
    if task not in TASKS:
        raise BenchError(f"unknown task {task!r} (known: {', '.join(TASKS)})")
    return task


@dataclass
class Resolved:
    """What ``_core.run_episode`` needs for one policy: the policy (a name or an object), its
    observer (the BendTask of its observation and action units; Python policies only) and
    the name it is reported under."""

    spec: str
    policy: Any
    name: str
    observer: Any = None
    kind: str = "builtin"
    #: Facts recorded in the result JSON (learned policies: ``inference``, ``normalizer``).
    info: dict[str, Any] = field(default_factory=dict)
    #: A built-in MPC's resolved configuration (every field), else None.
    config: dict[str, Any] | None = None


def _observer(task: str, vertebrae: int, env_kwargs: dict[str, Any] | None) -> Any:
    """The BendTask whose observation and action units a Python policy uses: the one
    ``gym.make`` would build with ``env_kwargs``, on ``task``."""
    # Timing, variant and noise are the episode's; the rest is validated as the environments do.
    kw = {**(env_kwargs or {}), **task_options(task), "noise": False}
    model = task[4:6]
    try:
        return _core.BendTask(model, options_json(kw, vertebrae if model == "3d" else None))
    except (TypeError, ValueError) as e:
        raise BenchError(f"env_kwargs: {e}") from e


def _check_shapes(name: str, obs_shape, act_shape, observer) -> None:
    info = observer.info()
    lo, _ = observer.observation_bounds()
    want_obs, want_act = (len(lo),), (info["n_cables"],)
    if tuple(obs_shape) != want_obs or tuple(act_shape) != want_act:
        raise BenchError(
            f"policy {name} takes observations {tuple(obs_shape)} and gives actions {tuple(act_shape)}; "
            f"task {info['task']} has observations {want_obs} and actions {want_act}"
        )


def _python_object(target: str) -> Any:
    module_name, _, attr = target.partition(":")
    if not module_name or not attr:
        raise BenchError(f"py: policies are py:module:attr, got py:{target}")
    try:
        module = importlib.import_module(module_name)
    except Exception as e:  # noqa: BLE001 - any error of the user's module refuses the policy
        # One line naming the module and the error (a SyntaxError, or whatever its top level
        # raised), not the traceback of our import machinery.
        reason = " ".join(error_text(e).split())
        raise BenchError(f"cannot import module {module_name!r} for py:{target}: {reason}") from e
    obj: Any = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise BenchError(f"module {module_name!r} has no attribute {attr!r}")
        obj = getattr(obj, part)
    if inspect.isclass(obj) or (callable(obj) and not hasattr(obj, "act")):
        obj = obj()
    for method in ("reset", "act"):
        if not callable(getattr(obj, method, None)):
            raise BenchError(
                f"py:{target} gives a {type(obj).__name__} without {method}(); a policy needs reset(seed) and act(obs)"
            )
    return obj


def _learned(spec: str, policy: Any, observer: Any, kind: str, obs_shape, act_shape) -> Resolved:
    """A learned policy: run as its Rust ``MlpPolicy`` when it has one (no call back into
    Python), else as the Python object (torch)."""
    _check_shapes(spec, obs_shape, act_shape, observer)
    info = {"inference": policy.inference, "env_kwargs": dict(policy.env_kwargs)}
    if policy.fallback_reason:
        info["inference_fallback_reason"] = policy.fallback_reason
    if kind == "sb3":
        info["normalizer"] = None if policy.normalizer_path is None else str(policy.normalizer_path)
        info["env_record"] = policy.env_record
    runner = policy.native if policy.native is not None else policy
    return Resolved(spec, runner, spec, observer, kind=kind, info=info)


def resolve(spec: str, task: str, vertebrae: int = 3, inference: str = "auto") -> Resolved:
    """Load the policy of a ``--policy`` specification for ``task``.

    ``inference`` (learned policies): ``auto``, ``rust`` or ``torch``, see
    :class:`ultraspine.policies.SB3Policy`.

    Raises :class:`BenchError` for an unknown name or a policy of other dimensions,
    ``FileNotFoundError`` for a missing model or plugin, ``ultraspine.PluginError`` for a
    plugin of another ABI version or other dimensions."""
    check_task(task)
    if builtin_name(spec) is not None:
        return Resolved(spec, spec, spec, config=builtin_config(spec, task, vertebrae))
    kind, sep, rest = spec.partition(":")
    if not sep or not rest:
        raise BenchError(f"unknown policy {spec!r} (one of: {POLICY_FORMS})")
    if kind == "plugin":
        path = Path(rest)
        if not path.is_file():
            raise FileNotFoundError(f"no policy plugin at {path}")
        # Load it once now so a wrong ABI or wrong dimensions fail before any episode runs.
        _core.Controller(spec, task, vertebrae)
        return Resolved(spec, spec, spec, kind="plugin")
    if kind == "sb3":
        from .policies import SB3Policy

        model, at, norm = rest.partition("@")
        policy = SB3Policy(model, inference=inference, normalizer=norm if at else None)
        observer = _observer(task, vertebrae, policy.env_kwargs)
        return _learned(spec, policy, observer, "sb3", policy.observation_shape, policy.action_shape)
    if kind == "rllib":
        try:
            from .rllib_policy import RLlibPolicy
        except ImportError as e:
            raise BenchError(f"rllib: policies need Ray RLlib (pip install 'ultraspine[ray]'): {e}") from e
        policy = RLlibPolicy(rest, inference=inference)
        observer = _observer(task, vertebrae, policy.env_kwargs)
        return _learned(spec, policy, observer, "rllib", policy.observation_space.shape, policy.action_space.shape)
    if kind == "py":
        obj = _python_object(rest)
        observer = _observer(task, vertebrae, getattr(obj, "env_kwargs", None))
        return Resolved(spec, obj, spec, observer, kind="py")
    raise BenchError(f"unknown policy {spec!r} (one of: {POLICY_FORMS})")


def builtin_config(spec: str, task: str, vertebrae: int = 3) -> dict[str, Any] | None:
    """The resolved configuration of a built-in spec (``smoothing-mpc@acc2017``), checked by
    building the controller for ``task`` once. :class:`BenchError` (the message names the
    file, the key and the value) for a bad configuration or one that does not fit the task."""
    try:
        return _core.Controller(spec, task, vertebrae).config
    except ValueError as e:
        raise BenchError(f"{spec}: {e}") from e


@dataclass
class EpisodeResult:
    """One episode: the runner's metrics (a dict of the controllers crate's ``Metrics``) and
    the trajectories."""

    index: int
    metrics: dict[str, Any]
    states: np.ndarray
    inputs: np.ndarray
    #: The runner's per-step tracking errors of x_1..x_T, (T, vertebrae): m and rad.
    position_errors_m: np.ndarray
    angle_errors_rad: np.ndarray
    references: np.ndarray
    reference_inputs: np.ndarray
    act_times_s: np.ndarray
    fallback: np.ndarray
    clipped_actions: int
    control_period_s: float

    def arrays(self) -> dict[str, np.ndarray]:
        """Every field as a numpy array (``metrics`` as its JSON text), for ``np.savez``."""
        d: dict[str, Any] = {f.name: getattr(self, f.name) for f in fields(self)}
        d["metrics"] = json.dumps(d["metrics"])
        return {k: np.asarray(v) for k, v in d.items()}

    @classmethod
    def from_arrays(cls, z: Mapping[str, np.ndarray]) -> EpisodeResult:
        """The inverse of :meth:`arrays`."""
        missing = [f.name for f in fields(cls) if f.name not in z]
        if missing:
            raise ValueError(f"episode data without {', '.join(missing)}: written by another version, run it again")
        d: dict[str, Any] = {f.name: z[f.name] for f in fields(cls)}
        d.update(
            index=int(d["index"]),
            metrics=json.loads(str(d["metrics"])),
            clipped_actions=int(d["clipped_actions"]),
            control_period_s=float(d["control_period_s"]),
        )
        return cls(**d)


def run_episode(
    task: str,
    resolved: Resolved,
    episode: int,
    seed: int,
    noise: bool,
    *,
    vertebrae: int = 3,
    params: ParamSet | dict[str, float] | None = None,
    steps: int | None = None,
    progress: Callable[[int], None] | None = None,
) -> EpisodeResult:
    """Episode ``episode`` of a run with base seed ``seed`` (policy seed and noise seed
    ``seed + episode``); ``params`` a :class:`ParamSet` or a dict of ``both``."""
    s = int(seed) + int(episode)
    r = _core.run_episode(
        task,
        resolved.policy,
        vertebrae=vertebrae,
        noise_seed=s if noise else None,
        policy_seed=s,
        steps=steps,
        **ParamSet.of(params).core_kwargs(),
        observer=resolved.observer,
        name=resolved.name,
        progress=progress,
    )
    metrics = json.loads(r["metrics_json"])
    # The name the run is reported under (a plugin names itself after the path it was loaded
    # from, which a Ray worker may have made absolute).
    metrics["policy"] = resolved.name
    return EpisodeResult(
        index=int(episode),
        metrics=metrics,
        states=r["states"],
        inputs=r["inputs"],
        position_errors_m=r["position_errors_m"],
        angle_errors_rad=r["angle_errors_rad"],
        references=r["references"],
        reference_inputs=r["reference_inputs"],
        act_times_s=r["act_times_s"],
        fallback=r["fallback"],
        clipped_actions=int(r["clipped_actions"]),
        control_period_s=float(r["control_period_s"]),
    )


@dataclass
class PolicyResult:
    """Every episode of one policy on one task, and their summary (the JSON's keys)."""

    task: str
    spec: str
    seed: int
    noise: bool
    episodes: list[EpisodeResult]
    vertebrae: int = 3
    params: ParamSet | dict[str, float] = field(default_factory=dict)
    #: The resolved policy's recorded facts (:attr:`Resolved.info`).
    info: dict[str, Any] = field(default_factory=dict)
    #: A built-in MPC's resolved configuration (resolved from ``spec`` if not given).
    config: dict[str, Any] | None = None

    def summary(self) -> dict[str, Any]:
        eps = sorted(self.episodes, key=lambda e: e.index)
        s = json.loads(
            _core.summarize(int(self.seed), [json.dumps(e.metrics) for e in eps], [e.act_times_s for e in eps])
        )
        s["policy"] = self.spec
        s["clipped_actions"] = sum(e.clipped_actions for e in eps)
        s["control_period_s"] = eps[0].control_period_s
        s["vertebrae"] = self.vertebrae
        ps = ParamSet.of(self.params)
        s["params"] = dict(ps.both)
        # Both sets the run used: the robot's, and the model's the controllers and the
        # reference inputs were built on.
        s["plant_params"] = ps.effective_plant()
        s["model_params"] = ps.effective_model()
        if ps.scale:
            s["scale"] = {table: dict(factors) for table, factors in ps.scale.items()}
        s.update(self.info)
        if builtin_name(self.spec) is not None:
            config = self.config
            if config is None:
                config = _core.controller_config(self.spec)
            if config is not None:
                # The full resolved configuration, so the run can be repeated from the JSON.
                s["config"] = config
        s["per_episode"] = [e.metrics for e in eps]
        return s


def _increments(progress: Callable[[int], None] | None) -> Callable[[int], None]:
    """A callback taking the control steps done so far in an episode that passes on the steps
    done since its last call (a progress bar's ``update``)."""
    last = 0

    def tick(done: int) -> None:
        nonlocal last
        if progress is not None:
            progress(done - last)
        last = done

    return tick


def run_policy(
    task: str,
    spec: str,
    *,
    episodes: int = 1,
    seed: int = 0,
    noise: bool = False,
    vertebrae: int = 3,
    params: ParamSet | dict[str, float] | None = None,
    steps: int | None = None,
    resolved: Resolved | None = None,
    progress: Callable[[int], None] | None = None,
) -> PolicyResult:
    """``episodes`` episodes of one policy on one task (``progress`` gets the control steps
    done since the last call)."""
    if not 1 <= episodes <= MAX_EPISODES:
        raise BenchError(f"episodes must be in 1..={MAX_EPISODES}, got {episodes}")
    resolved = resolved or resolve(spec, task, vertebrae)
    results = []
    for e in range(episodes):
        tick = _increments(progress)
        results.append(
            run_episode(task, resolved, e, seed, noise, vertebrae=vertebrae, params=params, steps=steps, progress=tick)
        )
    return PolicyResult(
        task, spec, seed, noise, results, vertebrae, ParamSet.of(params), dict(resolved.info), resolved.config
    )


def write_result(out: str | Path, result: PolicyResult, command: str | None = None) -> Path:
    """``OUT/<task>/<slug>.json`` (summary, per-episode metrics) and ``<slug>.npz`` (the
    trajectories: ``states`` (K, T+1, n), ``inputs`` (K, T, m), the runner's tracking errors
    ``position_errors_m`` and ``angle_errors_rad`` (K, T, vertebrae) of x_1..x_T,
    ``references`` (T+1, n), ``reference_inputs`` (T, m), ``act_times_s`` (K, T), ``time_s``
    (T+1,))."""
    d = Path(out) / result.task
    d.mkdir(parents=True, exist_ok=True)
    name = slug(result.spec)
    eps = sorted(result.episodes, key=lambda e: e.index)
    t = np.arange(eps[0].states.shape[0]) * eps[0].control_period_s
    np.savez_compressed(
        d / f"{name}.npz",
        states=np.stack([e.states for e in eps]),
        inputs=np.stack([e.inputs for e in eps]),
        position_errors_m=np.stack([e.position_errors_m for e in eps]),
        angle_errors_rad=np.stack([e.angle_errors_rad for e in eps]),
        references=eps[0].references,
        reference_inputs=eps[0].reference_inputs,
        act_times_s=np.stack([e.act_times_s for e in eps]),
        time_s=t,
    )
    summary = result.summary()
    summary["status"] = "ok"
    summary["trajectories"] = f"{name}.npz"
    if command:
        summary["command"] = command
    path = d / f"{name}.json"
    path.write_text(json.dumps(summary, indent=2) + "\n")
    return path


def error_text(error: BaseException) -> str:
    """``Type: message (notes)``: how a failed run is reported."""
    notes = "; ".join(getattr(error, "__notes__", []) or [])
    return f"{type(error).__name__}: {error}" + (f" ({notes})" if notes else "")


def write_failure(
    out: str | Path, task: str, spec: str, seed: int, noise: bool, episodes: int, error: BaseException | str
) -> Path:
    """``OUT/<task>/<slug>.json`` of a policy whose run failed: the error (an exception or
    its :func:`error_text`), no metrics."""
    d = Path(out) / task
    d.mkdir(parents=True, exist_ok=True)
    name = slug(spec)
    (d / f"{name}.npz").unlink(missing_ok=True)
    record = {
        "task": task,
        "policy": spec,
        "episodes": episodes,
        "seed": seed,
        "noise": noise,
        "status": "failed",
        "error": error if isinstance(error, str) else error_text(error),
    }
    path = d / f"{name}.json"
    path.write_text(json.dumps(record, indent=2) + "\n")
    return path


def main(args) -> int:
    """``ultraspine bench`` (see :func:`add_parser`)."""
    from .report import write_report

    try:
        if args.task is None:
            raise BenchError(f"give --task (one of {', '.join(TASKS)}) or --sweep FILE")
        task = check_task(args.task)
        if not args.policy:
            raise BenchError(f"give at least one --policy (one of: {POLICY_FORMS})")
        params = ParamSet(
            both=parse_params(args.param, "--param"),
            plant=parse_params(args.plant_param, "--plant-param"),
            model=parse_params(args.model_param, "--model-param"),
        )
        steps = check_run(task, args.vertebrae, args.seed, args.episodes, params, args.out, args.steps)
        # Resolve every policy first: a typo or a wrong plugin fails before hours of MPC.
        resolved = [resolve(spec, task, args.vertebrae, args.inference) for spec in dict.fromkeys(args.policy)]
    except (ValueError, FileNotFoundError, ImportError, _core.PluginError) as e:
        # BenchError, PluginError and UnsupportedArchitecture are ValueErrors: every refusal
        # of a policy or flag before anything runs.
        print(f"ultraspine bench: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("ultraspine bench: interrupted before any policy ran; nothing written", file=sys.stderr)
        return 130
    total = steps * args.episodes * len(resolved)
    command = command_line(args)
    failed = 0
    interrupted = False
    bar = progress_bar(total, args.progress)
    try:
        for r in resolved:
            bar.set_description(f"{task} {slug(r.spec)}")
            try:
                result = run_policy(
                    task,
                    r.spec,
                    episodes=args.episodes,
                    seed=args.seed,
                    noise=args.noise,
                    vertebrae=args.vertebrae,
                    params=params,
                    steps=args.steps,
                    resolved=r,
                    progress=bar.update,
                )
            except KeyboardInterrupt:
                bar.write(f"ultraspine bench: interrupted during {r.spec}; the finished policies are kept")
                interrupted = True
                break
            except Exception as e:  # noqa: BLE001 - recorded in the JSON and reported
                failed += 1
                write_failure(args.out, task, r.spec, args.seed, args.noise, args.episodes, e)
                bar.write(f"ultraspine bench: {r.spec} failed: {e}")
                continue
            write_result(args.out, result, command)
    finally:
        bar.close()
    report = write_report(args.out, redraw=(task,))
    print(f"wrote {report} and {Path(args.out) / task}/")
    if interrupted:
        return 130
    return 1 if failed else 0


#: Seeds are unsigned 64-bit integers (the ChaCha streams' seeds).
SEED_RANGE = (0, 2**64 - 1)

#: The most episodes of one policy a run or a sweep takes. Every episode's trajectories stay in
#: memory until the policy's ``.npz`` is written, and are stacked once more to write it: an
#: episode of the largest task (``bend3d`` with 7 vertebrae, 600 steps: states 601 × 84,
#: inputs 600 × 56, the per-step tracking errors, and the reference beside them) holds 1.42
#: MB, one of ``bend2d`` 0.1 MB, so 1000 episodes need up to about 2.8 GB (0.2 GB for ``bend2d``). More is a typo, or a job for
#: several runs with other seeds.
MAX_EPISODES = 1000

#: How :func:`check_run` names each setting in its messages: the command-line flags.
FLAG_NAMES = {
    "vertebrae": "--vertebrae",
    "seed": "--seed",
    "episodes": "--episodes",
    "steps": "--steps",
    "params": "--param",
    "plant_params": "--plant-param",
    "model_params": "--model-param",
    "out": "--out",
}


def _integer(name: str, value: Any) -> int:
    """``value`` if it is an integer (a bool is not, though Python says it is)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise BenchError(f"{name} must be an integer, got {value!r}")
    return int(value)


def check_vertebrae(vertebrae: Any, name: str = "--vertebrae", task: str | None = None) -> int:
    """A moving-vertebra count of the 3D tasks: an integer in 1..=``MAX_TASK_VERTEBRAE``."""
    n = _integer(name, vertebrae)
    if not 1 <= n <= _core.MAX_TASK_VERTEBRAE:
        of = f" for {task}" if task else ""
        raise BenchError(f"{name} must be in 1..={_core.MAX_TASK_VERTEBRAE}{of}, got {n}")
    return n


def check_run(
    task: str,
    vertebrae: int,
    seed: int,
    episodes: int,
    params: ParamSet | dict[str, float],
    out: str | Path | None = None,
    steps: int | None = None,
    *,
    names: dict[str, str] = FLAG_NAMES,
) -> int:
    """Refuse, before anything runs, what would fail every episode, exhaust the memory or lose
    the results: a vertebra count, seed, episode count, step count or parameter the task cannot
    take, an output path under a file. The one check of the command-line flags and of a sweep
    file's values; ``names`` says how each setting is named in the messages (:data:`FLAG_NAMES`,
    or a sweep file's ``FILE: key``). Raises :class:`BenchError` naming the setting and the
    value; returns the control steps an episode runs."""
    check_task(task)
    if task.startswith("bend3d"):
        check_vertebrae(vertebrae, names["vertebrae"], task)
    else:
        vertebrae = _integer(names["vertebrae"], vertebrae)
    episodes = _integer(names["episodes"], episodes)
    if not 1 <= episodes <= MAX_EPISODES:
        raise BenchError(
            f"{names['episodes']} must be in 1..={MAX_EPISODES} (every episode is held in memory until "
            f"its policy's results are written), got {episodes}"
        )
    seed = _integer(names["seed"], seed)
    last = seed + episodes - 1
    if not SEED_RANGE[0] <= seed <= SEED_RANGE[1]:
        raise BenchError(f"{names['seed']} must be in 0..={SEED_RANGE[1]}, got {seed}")
    if last > SEED_RANGE[1]:
        raise BenchError(
            f"{names['seed']} must be in 0..={SEED_RANGE[1]} for every episode; with {episodes} episodes "
            f"from {seed} the last is {last}"
        )
    ps = ParamSet.of(params)
    for key, values in (("params", ps.both), ("plant_params", ps.plant), ("model_params", ps.model)):
        for name, value in values.items():
            if name not in PARAMETERS:
                raise BenchError(f"{names[key]}: unknown model parameter {name!r} (known: {', '.join(PARAMETERS)})")
            if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise BenchError(f"{names[key]} {name}: must be a number, got {value!r}")
            if not np.isfinite(value):
                raise BenchError(f"{names[key]} {name}: must be finite, got {value}")
    # One step of the cheapest policy builds the task and the plant with these parameters as
    # the run will (cached for it), so a parameter the model refuses fails here; each side on
    # its own, to name the one refused.
    sides = (
        ("params", {"params": ps.both}),
        ("plant_params", {"params": ps.both, "plant_params": ps.plant}),
        ("model_params", {"params": ps.both, "model_params": ps.model}),
    )
    for key, kwargs in sides:
        if key != "params" and not kwargs[key]:
            continue
        try:
            _core.run_episode(task, "zero-change", vertebrae=vertebrae, steps=1, **kwargs)
        except ValueError as e:
            raise BenchError(f"{names[key]}: {e}") from None
    episode_steps = _core.Simulator(task, vertebrae).episode_steps
    if steps is not None and not 1 <= _integer(names["steps"], steps) <= episode_steps:
        raise BenchError(f"{names['steps']} must be in 1..={episode_steps} for {task}, got {steps}")
    if out is not None:
        check_out(out, names["out"])
    return steps or episode_steps


def check_out(out: str | Path, name: str = "--out") -> None:
    """Refuse an output directory that is a file or lies under one (before the run, not after
    it, when the results would be lost)."""
    path = Path(out)
    for parent in (path, *path.parents):
        if parent.exists():
            if not parent.is_dir():
                raise BenchError(f"{name} {out}: {parent} is a file, not a directory")
            break


def command_line(args) -> str:
    """The ``ultraspine bench`` command that reproduces a run."""
    words = ["ultraspine", "bench", "--task", args.task]
    for p in dict.fromkeys(args.policy):
        words += ["--policy", p]
    words += ["--episodes", str(args.episodes), "--seed", str(args.seed)]
    if args.noise:
        words.append("--noise")
    if getattr(args, "inference", "auto") != "auto":
        words += ["--inference", args.inference]
    if args.task.startswith("bend3d") and args.vertebrae != 3:
        words += ["--vertebrae", str(args.vertebrae)]
    if args.steps:
        words += ["--steps", str(args.steps)]
    for flag, items in (
        ("--param", args.param),
        ("--plant-param", args.plant_param),
        ("--model-param", args.model_param),
    ):
        for item in items:
            words += [flag, item]
    return " ".join(words + ["--out", str(args.out)])


def parse_params(items: list[str] | None, flag: str = "--param") -> dict[str, float]:
    """``--param stiffness=1200`` items → a dict (names from :data:`PARAMETERS`)."""
    out: dict[str, float] = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or key not in PARAMETERS:
            raise BenchError(f"{flag} takes NAME=VALUE with NAME one of {', '.join(PARAMETERS)}, got {item!r}")
        try:
            out[key] = float(value)
        except ValueError:
            raise BenchError(f"{flag} {key}: {value!r} is not a number") from None
    return out


class _NoBar:
    def update(self, n: int = 1) -> None:
        pass

    def set_description(self, s: str) -> None:
        pass

    def write(self, s: str) -> None:
        print(s, file=sys.stderr)

    def close(self) -> None:
        pass


def progress_bar(total: int, enabled: bool | None, unit: str = "step", initial: int = 0):
    """A tqdm bar (or a stand-in without output): ``enabled`` None shows it on a terminal
    only, True always, False never."""
    if enabled is False:
        return _NoBar()
    try:
        from tqdm import tqdm
    except ImportError:
        return _NoBar()
    # disable=None: a bar on a terminal, nothing in a log file, unless --progress forces it.
    return tqdm(total=total, initial=initial, unit=unit, dynamic_ncols=True, disable=None if enabled is None else False)


def add_parser(sub) -> None:
    """The ``bench`` subcommand of the ``ultraspine`` command line."""
    b = sub.add_parser(
        "bench",
        help="run policies on a bending task: metrics JSON, trajectories, report.md and figures",
        description=__doc__.split("\n\n")[0],
    )
    b.add_argument("--task", default=None, help=f"one of {', '.join(TASKS)}")
    b.add_argument("--policy", action="append", default=[], help=f"repeatable; one of {POLICY_FORMS}")
    b.add_argument("--episodes", type=int, default=1, help="episodes per policy (seeds S, S+1, ...)")
    b.add_argument("--seed", type=int, default=0, help="base seed S of the policies and the noise")
    b.add_argument("--noise", action="store_true", help="disturb the plant with the §8 noise")
    b.add_argument("--out", default="out/bench", help="output directory")
    b.add_argument("--vertebrae", type=int, default=3, help="moving vertebrae of the 3D tasks")
    b.add_argument("--steps", type=int, default=None, help="run only this many control steps (smoke runs)")
    b.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help=f"vary a model parameter ({', '.join(PARAMETERS)}); plant and controllers use it",
    )
    b.add_argument(
        "--plant-param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="vary a parameter of the plant only: a robot that is not the controllers' model",
    )
    b.add_argument(
        "--model-param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="vary a parameter of the model the controllers and reference inputs are built on only",
    )
    b.add_argument(
        "--progress",
        action=argparse.BooleanOptionalAction,
        default=None,
        help="progress bar (default: on a terminal only)",
    )
    b.add_argument("--threads", type=int, default=1, help="torch threads for learned policies")
    b.add_argument(
        "--inference",
        choices=INFERENCE,
        default="auto",
        help="learned policies (sb3:, rllib:): rust evaluates plain MLPs in Rust, the same bits on "
        "every CPU; torch uses the framework; auto (default) takes rust where it applies",
    )
    b.add_argument(
        "--sweep",
        default=None,
        metavar="FILE.toml",
        help="run the grid of a sweep file instead of --task/--policy (see ultraspine.sweep)",
    )
    b.add_argument(
        "--ray",
        nargs="?",
        const="local-default",
        default=None,
        metavar="ADDRESS",
        help="every episode a Ray task: no ADDRESS starts or joins a local instance, `auto` "
        "joins a running cluster, host:port or ray://host:port a given one",
    )
    b.add_argument(
        "--resume",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="sweeps and --ray runs: skip episodes whose results exist in --out (default)",
    )
    b.set_defaults(func=main)
