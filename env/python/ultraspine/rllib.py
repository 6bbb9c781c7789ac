"""Training on Ray: PPO on RLlib's new API stack (``ultraspine train --backend rllib``) and
:class:`RLlibPolicy`, a trained checkpoint as a ``reset(seed)`` / ``act(obs)`` policy.

Ray is optional (``pip install ultraspine[ray]``); importing this module does not import it.
Every function that needs Ray raises :class:`RayUnavailableError` (an ``ImportError``) with the
install command when it is missing, and :class:`RayConnectionError` (a ``ConnectionError``)
when the cluster at ``--ray-address`` cannot be reached.

Training layout (``ultraspine train --backend rllib --out DIR``):

* the env runners make their environments with ``gymnasium.make_vec("ultraspine:<id>",
  num_envs=M, vectorization_mode="vector_entry_point")``: the native vector env, every
  sub-environment stepped in Rust; the ``ultraspine:`` prefix imports and registers the
  package inside each Ray worker;
* observations are standardised by RLlib's ``MeanStdFilter`` env-to-module connector (its
  running statistics are part of the checkpoint and applied, frozen, by :class:`RLlibPolicy`);
* one local learner (in the driver process), torch on ``--threads`` threads;
* ``DIR/checkpoint/`` (``Algorithm.save_to_path``), ``DIR/result.json``, ``DIR/progress.csv``
  (one row per training iteration) and ``DIR/learning_curve.png``.
"""

from __future__ import annotations

import functools
import json
import sys
import time
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np

from .raycluster import INSTALL_HINT, RayConnectionError, RayUnavailableError, connect, require_ray
from .rllib_policy import RLLIB_METADATA, RLlibPolicy, checkpoint_dir
from .runtime import TASK_IDS, set_threads

#: PPO hyperparameters of ``--backend rllib`` (close to the stable-baselines3 path's
#: ``PPO_DEFAULTS``: 4096 steps per update, minibatches of 256, 10 epochs, separate 64-64 tanh
#: policy and value networks, gradient norms clipped at 0.5). 300k steps on bend2d: 7.0 mm
#: deterministic top RMS error with RLlib's own head, KL and clipping defaults, 1.9 mm with these.
RLLIB_PPO_DEFAULTS: dict[str, Any] = dict(
    train_batch_size=4096,
    minibatch_size=256,
    num_epochs=10,
    gamma=0.99,
    lambda_=0.95,
    lr=3e-4,
    clip_param=0.2,
    # The clipped objective alone, as sb3 (RLlib adds an adaptive KL penalty by default).
    use_kl_loss=False,
    # Returns reach -1e3 (termination penalty): RLlib's default value-loss clip (10) would
    # stop the value function from learning them.
    vf_clip_param=1e6,
    vf_loss_coeff=0.5,
    entropy_coeff=0.0,
    # Per tensor: without reward normalisation the value loss is large, and a global norm over
    # both networks would shrink the policy's gradients along with the value function's.
    grad_clip=0.5,
    grad_clip_by="norm",
    fcnet_hiddens=(64, 64),
    # Initial log standard deviation of the Gaussian (the sb3 path's log_std_init): RLlib starts
    # at 0 (std 1 on [-1, 1] actions), and a policy trained from there leans on the clipping of
    # wide samples, so that its mean (the deterministic action) does much worse than its samples
    # (see init_policy_head).
    log_std_init=-1.0,
    # The mean's output layer starts at 1/100 of its initial weights (sb3: orthogonal, gain 0.01).
    mean_gain=0.01,
    # A state-independent log-std (a free parameter), as sb3's MlpPolicy.
    free_log_std=True,
)

# --- training -----------------------------------------------------------------------------


def _plot_progress(rows: list[dict], png: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pts = [(r["env_steps"], r["episode_return_mean"]) for r in rows if np.isfinite(r["episode_return_mean"])]
    if not pts:
        return
    steps, ret = zip(*pts)
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=120)
    ax.plot(steps, ret, ".-", ms=3, label="mean return of the last episodes")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("return (symlog)")
    ax.set_yscale("symlog", linthresh=10)
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)


def build_config(
    task: str,
    seed: int = 0,
    env_runners: int = 2,
    envs_per_runner: int = 4,
    learning_rate: float | None = None,
    normalize: bool = True,
    train_batch_size: int | None = None,
    env_config: dict | None = None,
):
    """The ``PPOConfig`` of ``ultraspine train --backend rllib`` (new API stack)."""
    require_ray()
    from ray.rllib.algorithms.ppo import PPOConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    if task not in TASK_IDS:
        raise ValueError(f"unknown task {task!r} (one of {sorted(TASK_IDS)})")
    if env_runners < 0 or envs_per_runner < 1:
        raise ValueError(f"need env_runners >= 0 and envs_per_runner >= 1, got {env_runners} and {envs_per_runner}")
    h = dict(RLLIB_PPO_DEFAULTS)
    batch = int(train_batch_size or h["train_batch_size"])
    connector = None
    if normalize:
        from ray.rllib.connectors.env_to_module import MeanStdFilter

        def connector(env, spaces=None, device=None):
            return MeanStdFilter()

    return (
        PPOConfig()
        .api_stack(enable_rl_module_and_learner=True, enable_env_runner_and_connector_v2=True)
        .environment(env=f"ultraspine:{TASK_IDS[task]}", env_config=dict(env_config or {}))
        .env_runners(
            num_env_runners=env_runners,
            num_envs_per_env_runner=envs_per_runner,
            gym_env_vectorize_mode="vector_entry_point",
            rollout_fragment_length="auto",
            env_to_module_connector=connector,
        )
        .learners(num_learners=0)
        .training(
            train_batch_size_per_learner=batch,
            minibatch_size=min(h["minibatch_size"], batch),
            num_epochs=h["num_epochs"],
            gamma=h["gamma"],
            lambda_=h["lambda_"],
            lr=h["lr"] if learning_rate is None else learning_rate,
            clip_param=h["clip_param"],
            use_kl_loss=h["use_kl_loss"],
            vf_clip_param=h["vf_clip_param"],
            vf_loss_coeff=h["vf_loss_coeff"],
            entropy_coeff=h["entropy_coeff"],
            grad_clip=h["grad_clip"],
            grad_clip_by=h["grad_clip_by"],
        )
        .rl_module(
            model_config=DefaultModelConfig(
                fcnet_hiddens=list(h["fcnet_hiddens"]),
                fcnet_activation="tanh",
                vf_share_layers=False,
                free_log_std=h["free_log_std"],
            )
        )
        .callbacks(
            on_algorithm_init=functools.partial(
                _on_algorithm_init, log_std_init=h["log_std_init"], mean_gain=h["mean_gain"]
            )
        )
        .debugging(seed=seed)
    )


def _on_algorithm_init(algorithm, log_std_init: float, mean_gain: float, **kwargs) -> None:
    init_policy_head(algorithm, log_std_init, mean_gain)


def init_policy_head(algo, log_std: float, mean_gain: float) -> None:
    """Initialise the Gaussian policy head of a freshly built algorithm as sb3's MlpPolicy
    does: the log standard deviation at ``log_std`` (the free ``log_std`` parameter with
    ``free_log_std=True``, else the bias of the log-std half of the last layer) and the
    mean's output layer scaled to ``mean_gain`` of its initial weights with a zero bias (the
    first actions are near the middle of the box). On the learner, then the weights go to the
    env runners."""
    import torch
    from ray.rllib.core import DEFAULT_MODULE_ID

    def init(learner):
        head = learner.module[DEFAULT_MODULE_ID].pi
        last = [m for m in head.modules() if isinstance(m, torch.nn.Linear)][-1]
        free = isinstance(getattr(head, "log_std", None), torch.nn.Parameter)
        n = last.out_features if free else last.out_features // 2
        with torch.no_grad():
            last.weight[:n] *= mean_gain
            last.bias[:n] = 0.0
            if free:
                head.log_std.fill_(log_std)
            else:
                last.bias[n:] = log_std

    algo.learner_group.foreach_learner(init)
    # Wait for the runners: RLlib's default (timeout 0, fire-and-forget) drops this first sync,
    # and the first iteration would sample with the weights of before.
    algo.env_runner_group.sync_weights(
        from_worker_or_learner_group=algo.learner_group, inference_only=True, timeout_seconds=60.0
    )


def _train_loop(algo, timesteps: int, progress: Path, progress_bar: bool, task: str) -> tuple[list[dict], int, float]:
    """``algo.train()`` until ``timesteps`` env steps are sampled; one ``progress`` CSV row per
    iteration (written as it goes). Returns (rows, steps sampled, wall time)."""
    from ray.rllib.utils.metrics import (
        ENV_RUNNER_RESULTS,
        EPISODE_LEN_MEAN,
        EPISODE_RETURN_MEAN,
        NUM_ENV_STEPS_SAMPLED_LIFETIME,
        NUM_EPISODES_LIFETIME,
    )

    bar = None
    if progress_bar:
        from tqdm import tqdm

        bar = tqdm(total=timesteps, unit="step", desc=f"rllib ppo {task}")
    rows: list[dict] = []
    sampled = 0
    progress.write_text("")
    t0 = time.time()
    while sampled < timesteps:
        r = algo.train()
        env_r = r.get(ENV_RUNNER_RESULTS, {})
        now = int(r.get(NUM_ENV_STEPS_SAMPLED_LIFETIME, env_r.get(NUM_ENV_STEPS_SAMPLED_LIFETIME, 0)))
        if now <= sampled:
            raise RuntimeError(f"RLlib iteration {len(rows) + 1} sampled no environment steps")
        row = {
            "iteration": len(rows) + 1,
            "env_steps": now,
            "episodes": int(env_r.get(NUM_EPISODES_LIFETIME, 0)),
            "episode_return_mean": float(env_r.get(EPISODE_RETURN_MEAN, float("nan"))),
            "episode_len_mean": float(env_r.get(EPISODE_LEN_MEAN, float("nan"))),
            "time_s": time.time() - t0,
        }
        rows.append(row)
        with progress.open("a") as f:
            if len(rows) == 1:
                f.write(",".join(row) + "\n")
            f.write(",".join(str(v) for v in row.values()) + "\n")
        if bar is not None:
            bar.update(min(now, timesteps) - min(sampled, timesteps))
            bar.set_postfix(ret=f"{row['episode_return_mean']:.1f}")
        sampled = now
    if bar is not None:
        bar.close()
    return rows, sampled, time.time() - t0


def train(
    task: str = "bend2d",
    timesteps: int = 100_000,
    seed: int = 0,
    out: str | Path = "out/train-rllib",
    env_runners: int = 2,
    envs_per_runner: int = 4,
    ray_address: str | None = None,
    learning_rate: float | None = None,
    normalize: bool = True,
    evaluate: bool = True,
    progress_bar: bool = True,
    command: str | None = None,
    env_kwargs: dict | None = None,
) -> dict:
    """Train PPO on RLlib until ``timesteps`` environment steps are sampled; writes
    ``out/checkpoint/``, ``out/progress.csv``, ``out/learning_curve.png`` and
    ``out/result.json`` (returned)."""
    ray = require_ray()
    out = Path(out).resolve()
    out.mkdir(parents=True, exist_ok=True)
    # Each update gathers at most `timesteps` steps (short runs), at least one fragment per env.
    batch = max(min(RLLIB_PPO_DEFAULTS["train_batch_size"], timesteps), max(1, env_runners) * envs_per_runner)
    env_kwargs = dict(env_kwargs or {})
    config = build_config(task, seed, env_runners, envs_per_runner, learning_rate, normalize, batch, env_kwargs)
    started = connect(ray_address)
    try:
        t_build = time.time()
        algo = config.build_algo()
        try:
            build_s = time.time() - t_build
            rows, sampled, wall = _train_loop(algo, timesteps, out / "progress.csv", progress_bar, task)
            ckpt = Path(algo.save_to_path(str(out / "checkpoint")))
            from .learned import write_metadata

            write_metadata(ckpt / RLLIB_METADATA, task, env_kwargs)
        finally:
            algo.stop()
    finally:
        if started:
            ray.shutdown()
    _plot_progress(rows, out / "learning_curve.png", f"PPO (RLlib) on {task}")
    result: dict[str, Any] = {
        "task": task,
        "algo": "ppo",
        "backend": "rllib",
        "timesteps": timesteps,
        "timesteps_sampled": sampled,
        "iterations": len(rows),
        "env_runners": env_runners,
        "n_envs": envs_per_runner,
        "seed": seed,
        "normalize": normalize,
        "build_time_s": build_s,
        "train_wall_time_s": wall,
        "model": str(ckpt),
        "versions": {"ray": ray.__version__, "gymnasium": gymnasium.__version__},
        "command": command
        or f"ultraspine train --backend rllib --task {task} --timesteps {timesteps} --env-runners {env_runners} "
        f"--n-envs {envs_per_runner} --seed {seed} --out {out}",
    }
    if evaluate:
        from .evaluation import shipped_result

        result.update(shipped_result(f"rllib:{ckpt}", task))
    (out / "result.json").write_text(json.dumps(result, indent=2) + "\n")
    return result


def cmd_train_rllib(args) -> int:
    """``ultraspine train --backend rllib``: :func:`train` from the parsed arguments; a
    missing Ray or an unreachable cluster is an error message and exit status 2."""
    if args.algo != "ppo":
        print("ultraspine train: error: --backend rllib trains PPO only (--algo ppo)", file=sys.stderr)
        return 2
    if args.resume:
        print("ultraspine train: error: --resume is not supported with --backend rllib", file=sys.stderr)
        return 2

    envs_per_runner = args.n_envs if args.n_envs else 4
    command = (
        f"ultraspine train --backend rllib --task {args.task} --timesteps {args.timesteps} "
        f"--env-runners {args.env_runners} --n-envs {envs_per_runner} --seed {args.seed} --out {args.out}"
        + (f" --ray-address {args.ray_address}" if args.ray_address else "")
        + (f" --learning-rate {args.learning_rate}" if args.learning_rate is not None else "")
        + ("" if args.normalize else " --no-normalize")
        + (f" --action-mode {args.action_mode}" if args.action_mode != "normalized" else "")
    )
    try:
        require_ray()
        set_threads(args.threads)
        result = train(
            task=args.task,
            timesteps=args.timesteps,
            seed=args.seed,
            out=args.out,
            env_runners=args.env_runners,
            envs_per_runner=envs_per_runner,
            ray_address=args.ray_address,
            learning_rate=args.learning_rate,
            normalize=args.normalize,
            evaluate=args.eval,
            progress_bar=args.progress_bar,
            command=command,
            env_kwargs={"action_mode": args.action_mode},
        )
    except (RayUnavailableError, RayConnectionError) as e:
        print(f"ultraspine train: error: {e}", file=sys.stderr)
        return 2
    print(json.dumps(result, indent=2))
    return 0


__all__ = [
    "RLlibPolicy",
    "RayUnavailableError",
    "RayConnectionError",
    "require_ray",
    "connect",
    "checkpoint_dir",
    "build_config",
    "train",
    "RLLIB_PPO_DEFAULTS",
    "INSTALL_HINT",
]
