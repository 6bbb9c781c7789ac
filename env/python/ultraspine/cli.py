"""``ultraspine`` command line: ``bench`` (policies on a bending task: metrics, trajectories,
report and figures; see :mod:`ultraspine.bench`), ``train`` (stable-baselines3 on the native
vector env) and ``evaluate`` (a saved model, the feedforward baseline, and their tracking
errors)."""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

from .evaluation import RESULT_BASELINES, evaluate, shipped_result
from .runtime import TASK_IDS, set_threads

#: Hyperparameters of the shipped runs (rl-zoo style; PPO on 8 native envs).
PPO_DEFAULTS = dict(n_steps=512, batch_size=256, n_epochs=10, gamma=0.99, gae_lambda=0.95, learning_rate=3e-4)
#: The rest of the PPO recipe: environments, initial exploration noise, VecNormalize.
PPO_ENVS = 8
PPO_LOG_STD_INIT = -1.0
VECNORMALIZE = dict(norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=0.99)
#: Steps of the first stage of the shipped runs (bend2d has four, bend3d two: mk/env.mk).
PPO_TIMESTEPS = {"bend2d": 3_000_000, "bend3d": 3_000_000}
#: The action mode each shipped policy was trained in (``--action-mode``).
PPO_ACTION_MODE = {"bend2d": "normalized", "bend3d": "residual"}


#: The algorithms with a shipped recipe in RL Baselines3 Zoo's format (env/hyperparams/<algo>.yml).
ZOO_ALGOS = ("ppo", "sac")


def _zoo_value(key: str, value) -> str:
    if isinstance(value, str):
        return f"'{value}'"
    if isinstance(value, float) and key == "learning_rate":
        return f"!!float {value}"
    return str(value)


def zoo_hyperparams(algo: str = "ppo") -> str:
    """A shipped recipe as an RL Baselines3 Zoo hyperparameter file (``env/hyperparams/<algo>.yml``,
    written by ``make zoo-hyperparams``): the same values ``ultraspine train --algo <algo>`` uses."""
    if algo not in ZOO_ALGOS:
        raise ValueError(f"no shipped recipe for {algo!r}: one of {', '.join(ZOO_ALGOS)}")
    ppo = algo == "ppo"
    name, hyper = ("PPO_DEFAULTS", PPO_DEFAULTS) if ppo else ("SAC_DEFAULTS", SAC_DEFAULTS)
    lines = [
        f"# RL Baselines3 Zoo hyperparameters of the shipped {algo.upper()} recipe (ultraspine train --algo {algo}):",
        f"#   python -m rl_zoo3.train --algo {algo} --env ultraspine/Bend2D-v0 --gym-packages ultraspine \\",
        f"#       --conf-file env/hyperparams/{algo}.yml",
        f"# Generated from ultraspine.cli ({name} and the recipe beside it) by `make zoo-hyperparams`;",
        "# env/tests/test_zoo.py checks it is current and that rl_zoo3 trains with it.",
    ]
    if ppo:
        lines += [
            "# What makes it work where Zoo's generic PPO defaults learn worse than a zero action: 8",
            "# environments, observations and rewards normalised (VecNormalize, statistics saved in",
            "# <run>/<env>/vecnormalize.pkl) and a small initial exploration noise (log_std_init = -1).",
        ]
    else:
        lines += [
            "# 4 environments with one gradient step per vector step, observations and rewards",
            "# normalised (VecNormalize, statistics saved in <run>/<env>/vecnormalize.pkl), 64-unit",
            "# layers and an entropy coefficient tuned from 0.001 (from SB3's 1.0 the policy first",
            "# maximises its entropy with bang-bang corrections). n_timesteps is the first stage;",
            "# the shipped policies add a second one at lr 1e-4 (mk/env.mk, train-<task>-sac).",
        ]
    modes = PPO_ACTION_MODE if ppo else SAC_ACTION_MODE
    lines.append("# Zoo takes environment kwargs on its command line only; the shipped action modes are:")
    for task, env_id in TASK_IDS.items():
        lines.append(f"#   {env_id}: --env-kwargs action_mode:\"'{modes[task]}'\"")
    norm = "{" + ", ".join(f"'{k}': {v!r}" for k, v in VECNORMALIZE.items()) + "}"
    for task, env_id in TASK_IDS.items():
        lines += [
            f"{env_id}:",
            f"  n_envs: {PPO_ENVS if ppo else SAC_ENVS}",
            f"  n_timesteps: !!float {PPO_TIMESTEPS[task] if ppo else SAC_TIMESTEPS[task]}",
            "  policy: 'MlpPolicy'",
            f'  normalize: "{norm}"',
        ]
        lines += [f"  {k}: {_zoo_value(k, v)}" for k, v in hyper.items()]
        kwargs = f"log_std_init={PPO_LOG_STD_INIT}" if ppo else f"net_arch={list(SAC_NET_ARCH)}"
        lines.append(f'  policy_kwargs: "dict({kwargs})"')
    return "\n".join(lines) + "\n"


#: Hyperparameters of the shipped SAC runs: one gradient step per vector step of SAC_ENVS
#: environments (an update-to-data ratio of 1/4). On this 2-core machine a gradient step costs
#: about 14 ms with 64-unit layers and 23 ms with SB3's default 256 (torch's per-operation
#: overhead, not arithmetic), so the small network buys 1.7x the updates in the same hours.
SAC_DEFAULTS = dict(
    learning_rate=3e-4,
    buffer_size=1_000_000,
    learning_starts=10_000,
    batch_size=256,
    gamma=0.99,
    tau=0.005,
    train_freq=1,
    gradient_steps=1,
    # The entropy coefficient tunes itself towards SB3's target entropy, -(action dimensions),
    # from 0.001. From SB3's 1.0 it takes about 100 k steps to come down, and meanwhile the
    # policy maximises its entropy: tanh-squashed wide Gaussians, bang-bang corrections that
    # tracked 3x worse than uniform random ones on bend3d (returns -750 -> -2550 in 60 k steps).
    ent_coef="auto_0.001",
)
SAC_ENVS = 4
#: Steps of the first stage of the shipped SAC runs (the second: mk/env.mk).
SAC_TIMESTEPS = {"bend2d": 800_000, "bend3d": 800_000}
SAC_NET_ARCH = [64, 64]
#: The action mode of the shipped SAC policies: a zero action is the feedforward policy, so
#: exploration starts around a 1 mm (bend2d) tracker instead of a random one.
SAC_ACTION_MODE = {"bend2d": "residual", "bend3d": "residual"}
#: The off-policy algorithms, whose replay buffer a resumed run needs to continue.
OFF_POLICY = ("sac",)


def _monitor_returns(monitor_csv: Path):
    """Episode returns and episode lengths of a VecMonitor ``monitor.csv``."""
    import numpy as np

    rows = [line.split(",") for line in monitor_csv.read_text().splitlines()[2:] if line]
    return np.array([float(x[0]) for x in rows]), np.array([int(x[1]) for x in rows])


def _plot_curve(monitors: list[Path], png: Path, title: str) -> None:
    """The learning curve of a run from its stages' ``monitor.csv`` files, in order (a stage
    whose file is gone is left out); a dotted line where each later stage began. The plotted
    episodes go beside it as CSV (``learning_curve.csv``: stage, environment steps at the
    episode's end, return, length), so the figure's data travels with it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    returns, lengths, starts = [], [], []
    done = 0  # environment steps of the stages before this one
    for path in monitors:
        if not path.is_file():
            continue
        r, n = _monitor_returns(path)
        starts.append(done)
        done += int(n.sum())
        returns.append(r)
        lengths.append(n)
    if not returns or not sum(len(r) for r in returns):
        return
    r = np.concatenate(returns)
    steps = np.cumsum(np.concatenate(lengths))
    stage = np.concatenate([np.full(len(x), i + 1) for i, x in enumerate(returns)])
    rows = "".join(f"{k},{n},{ret!r},{ln}\n" for k, n, ret, ln in zip(stage, steps, r, np.concatenate(lengths)))
    png.with_suffix(".csv").write_text("stage,env_steps,return,length\n" + rows)
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=120)
    ax.plot(steps, r, ".", ms=2, alpha=0.4, label="episode return")
    w = max(1, len(r) // 30)
    if len(r) >= w:
        ax.plot(steps[w - 1 :], np.convolve(r, np.ones(w) / w, mode="valid"), label=f"mean of {w}")
    for x in starts[1:]:
        ax.axvline(x, color="0.5", ls=":", lw=1)
    ax.set_xlabel("environment steps" + (" (dotted: a resumed stage begins)" if len(starts) > 1 else ""))
    ax.set_ylabel("return (symlog)")
    ax.set_yscale("symlog", linthresh=10)
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)


def _previous_stages(resume: Path) -> list[dict]:
    """The stages of the run ``resume`` belongs to, from the ``result.json`` beside it (none
    for a checkpoint, which has no result)."""
    path = resume.parent / "result.json"
    if not path.is_file():
        return []
    prev = json.loads(path.read_text())
    if prev.get("stages"):
        return prev["stages"]
    return [_stage(prev, resume.parent / "monitor.csv")]


def _stage(result: dict, monitor: Path) -> dict:
    """One stage of a run, as ``result.json`` lists it."""
    stage = {k: result[k] for k in ("command", "timesteps", "train_wall_time_s") if k in result}
    if "policy" in result:
        stage["policy"] = result["policy"]
    stage["monitor"] = str(monitor)
    return stage


#: Beside a saved off-policy model: its replay buffer, which ``--resume`` loads.
REPLAY_BUFFER = "replay_buffer.pkl"


def save_run(model, out: Path, algo: str, task: str, env_kwargs: dict, replay_buffer: bool = True) -> Path:
    """Save a run under ``out`` the way ``--resume`` reads it: ``<algo>_<task>.zip`` with its
    environment record, ``vecnormalize.pkl`` (when the run normalises) and, off-policy with
    ``replay_buffer``, :data:`REPLAY_BUFFER` (SAC's holds a million transitions: 250 MB on
    bend2d). Returns the model's path."""
    from stable_baselines3.common.vec_env import VecNormalize

    from .learned import write_model_record

    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{algo}_{task}.zip"
    model.save(path)
    write_model_record(path, task, env_kwargs)
    venv = model.get_env()
    if isinstance(venv, VecNormalize):
        venv.save(str(out / "vecnormalize.pkl"))
    if algo in OFF_POLICY and replay_buffer:
        model.save_replay_buffer(out / REPLAY_BUFFER)
    return path


def _checkpoint_callback(every: int, directory: Path, algo: str, task: str, env_kwargs: dict):
    """A callback that saves the run (:func:`save_run`) to ``directory`` every ``every``
    environment steps, with ``checkpoint.json`` saying how many steps it holds. Each checkpoint
    is written beside the last and then swapped in, so a run killed while saving still leaves a
    whole one; ``--resume directory/<algo>_<task>.zip`` continues from it."""
    import shutil

    from stable_baselines3.common.callbacks import BaseCallback

    class Checkpoint(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.saved_at = 0

        def _on_training_start(self) -> None:
            self.saved_at = self.num_timesteps

        def _on_step(self) -> bool:
            return True

        def _on_rollout_end(self) -> None:
            # At a rollout's end, not at a step: SB3 stores a step's transition in the replay
            # buffer after the step's callback, so a checkpoint taken there would lack it.
            if self.num_timesteps - self.saved_at >= every:
                self.saved_at = self.num_timesteps
                fresh = directory.with_name(directory.name + ".new")
                shutil.rmtree(fresh, ignore_errors=True)
                save_run(self.model, fresh, algo, task, env_kwargs)
                (fresh / "checkpoint.json").write_text(
                    json.dumps({"num_timesteps": self.num_timesteps, "algo": algo, "task": task}) + "\n"
                )
                old = directory.with_name(directory.name + ".old")
                shutil.rmtree(old, ignore_errors=True)
                if directory.exists():
                    directory.rename(old)
                fresh.rename(directory)
                shutil.rmtree(old, ignore_errors=True)

    return Checkpoint()


def cmd_train(args: argparse.Namespace) -> int:
    if args.backend == "rllib":
        from .rllib import cmd_train_rllib

        return cmd_train_rllib(args)
    if args.checkpoint_every < 0 or args.timesteps < 1:
        print(
            "ultraspine train: error: --timesteps must be positive and --checkpoint-every non-negative", file=sys.stderr
        )
        return 2
    set_threads(args.threads)
    import gymnasium as gym
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    import ultraspine  # noqa: F401
    from ultraspine.sb3 import SB3VecEnv

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    n_envs = args.n_envs if args.n_envs else (PPO_ENVS if args.algo == "ppo" else SAC_ENVS)
    env_kwargs = {"action_mode": args.action_mode}
    if args.resume:
        from .learned import check_action_mode, read_model_record

        try:
            check_action_mode(read_model_record(args.resume)[0], args.action_mode, str(args.resume))
        except (ValueError, OSError) as e:
            print(f"ultraspine train: error: {e} (give the same --action-mode to resume)", file=sys.stderr)
            return 2
    venv = VecMonitor(
        SB3VecEnv(gym.make_vec(TASK_IDS[args.task], num_envs=n_envs, **env_kwargs)),
        filename=str(out / "monitor.csv"),
    )
    venv.seed(args.seed)
    if args.resume:
        # Continue a saved run: its weights and its observation/reward statistics.
        resume = Path(args.resume)
        if (resume.parent / "vecnormalize.pkl").exists():
            venv = VecNormalize.load(str(resume.parent / "vecnormalize.pkl"), venv)
            venv.training = True
        cls = PPO if args.algo == "ppo" else SAC
        model = cls.load(resume, env=venv, device="cpu", seed=args.seed)
        if args.algo in OFF_POLICY:
            # Without its replay buffer an off-policy run restarts its updates on a few fresh
            # transitions: it trains on, but it is not the run continued.
            buffer = resume.parent / REPLAY_BUFFER
            if buffer.exists():
                model.load_replay_buffer(buffer)
            else:
                print(
                    f"ultraspine train: warning: no {REPLAY_BUFFER} beside {resume}: "
                    "resuming with an empty replay buffer",
                    file=sys.stderr,
                )
        if args.learning_rate is not None:
            model.learning_rate = args.learning_rate
            model.lr_schedule = lambda _: args.learning_rate
    elif args.normalize:
        # Millimetre errors matter: standardise the observations (statistics saved beside the
        # model as vecnormalize.pkl and applied, frozen, at evaluation).
        venv = VecNormalize(venv, **VECNORMALIZE)
    if args.resume:
        pass
    elif args.algo == "ppo":
        hyper = dict(PPO_DEFAULTS)
        if args.learning_rate is not None:
            hyper["learning_rate"] = args.learning_rate
        hyper["n_steps"] = min(hyper["n_steps"], max(64, args.timesteps // n_envs))
        hyper["batch_size"] = min(hyper["batch_size"], hyper["n_steps"] * n_envs)
        model = PPO(
            "MlpPolicy",
            venv,
            seed=args.seed,
            device="cpu",
            verbose=0,
            policy_kwargs=dict(log_std_init=PPO_LOG_STD_INIT),
            **hyper,
        )
    else:
        hyper = dict(SAC_DEFAULTS)
        if args.learning_rate is not None:
            hyper["learning_rate"] = args.learning_rate
        model = SAC(
            "MlpPolicy",
            venv,
            seed=args.seed,
            device="cpu",
            verbose=0,
            policy_kwargs=dict(net_arch=list(SAC_NET_ARCH)),
            **hyper,
        )
    callbacks = []
    if args.checkpoint_every > 0:
        callbacks.append(
            _checkpoint_callback(
                args.checkpoint_every,
                Path(args.checkpoint_dir) if args.checkpoint_dir else out / "checkpoint",
                args.algo,
                args.task,
                env_kwargs,
            )
        )
    t0 = time.time()
    model.learn(
        total_timesteps=args.timesteps,
        progress_bar=args.progress_bar,
        reset_num_timesteps=not args.resume,
        callback=callbacks or None,
    )
    wall = time.time() - t0
    path = save_run(model, out, args.algo, args.task, env_kwargs, replay_buffer=args.replay_buffer)
    venv.close()
    result = {
        "task": args.task,
        "algo": args.algo,
        "timesteps": args.timesteps,
        "n_envs": n_envs,
        "seed": args.seed,
        "train_wall_time_s": wall,
        "model": str(path),
        "command": f"ultraspine train --algo {args.algo} --task {args.task} --timesteps {args.timesteps} "
        f"--n-envs {n_envs} --seed {args.seed} --out {args.out}"
        + (f" --resume {args.resume}" if args.resume else "")
        + (f" --learning-rate {args.learning_rate}" if args.learning_rate is not None else "")
        + (f" --action-mode {args.action_mode}" if args.action_mode != "normalized" else "")
        + ("" if args.replay_buffer or args.algo not in OFF_POLICY else " --no-replay-buffer")
        + (f" --checkpoint-dir {args.checkpoint_dir}" if args.checkpoint_dir else ""),
        "env_kwargs": env_kwargs,
    }
    if args.eval:
        # The noise-free part only: `make policy-results` adds the 10-seed noisy evaluation
        # (about 10 minutes, mostly the smoothing MPC on bend3d).
        result.update(shipped_result(f"sb3:{path}", args.task, noisy_episodes=0))
    # A resumed run continues the stages of the one it resumed: the totals cover them all.
    stages = (_previous_stages(Path(args.resume)) if args.resume else []) + [_stage(result, out / "monitor.csv")]
    result["stages"] = stages
    result["timesteps"] = sum(st["timesteps"] for st in stages)
    result["train_wall_time_s"] = sum(st["train_wall_time_s"] for st in stages)
    _plot_curve(
        [Path(st["monitor"]) for st in stages if "monitor" in st],  # older results name none
        out / "learning_curve.png",
        f"{args.algo.upper()} on {args.task}" + (f", {len(stages)} stages" if len(stages) > 1 else ""),
    )
    (out / "result.json").write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    from .bench import BenchError
    from .learned import UnsupportedArchitecture

    spec = args.model if ":" in args.model else f"sb3:{args.model}"
    if args.normalizer:
        spec += f"@{args.normalizer}"
    try:
        if args.write:
            result = shipped_result(spec, args.task, args.episodes, args.seed)
            path = Path(args.write)
            # Training provenance (commands, wall times, stages) stays; the evaluated part is
            # replaced.
            old = json.loads(path.read_text()) if path.exists() else {}
            old.update(result)
            old["evaluate_command"] = (
                f"ultraspine evaluate --model {args.model} --task {args.task} --episodes {args.episodes} "
                f"--seed {args.seed} --write {args.write}"
            )
            path.write_text(json.dumps(old, indent=2) + "\n")
            print(f"wrote {path}")

        else:
            result = {"policy": evaluate(spec, args.task, args.episodes, args.seed, args.inference)}
            for name in RESULT_BASELINES[args.task][:2]:
                result[name] = evaluate(name, args.task, args.episodes, args.seed)
    except (BenchError, FileNotFoundError, UnsupportedArchitecture, ValueError) as e:
        print(f"ultraspine evaluate: error: {e}", file=sys.stderr)
        return 2
    print(json.dumps(result, indent=2))
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    """``ultraspine bench``: a sweep (``--sweep``, ``--ray``) or one benchmark run."""
    if args.sweep or args.ray is not None:
        from .sweep import main as sweep_main

        return sweep_main(args)
    from .bench import main as bench_main

    os.environ.setdefault("OMP_NUM_THREADS", str(args.threads))
    if args.inference == "torch" and any(p.startswith(("sb3:", "rllib:")) for p in args.policy):
        set_threads(args.threads)
    return bench_main(args)


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ultraspine", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train", help="train a stable-baselines3 (default) or RLlib agent on a bending task")
    t.add_argument(
        "--backend",
        choices=["sb3", "rllib"],
        default="sb3",
        help="sb3: stable-baselines3 in this process; rllib: PPO on Ray RLlib (pip install ultraspine[ray])",
    )
    t.add_argument("--algo", choices=["ppo", "sac"], default="ppo")
    t.add_argument("--task", choices=sorted(TASK_IDS), default="bend2d")
    t.add_argument("--timesteps", type=int, default=1_000_000)
    t.add_argument(
        "--n-envs",
        type=int,
        default=0,
        help="native sub-environments (default: 8 for PPO, 1 for SAC; rllib: per env runner, default 4)",
    )
    t.add_argument("--env-runners", type=int, default=2, help="rllib: Ray env runners (sampling actors)")
    t.add_argument(
        "--ray-address",
        default=None,
        help="rllib: Ray cluster (host:port, ray://host:port, auto, local; default: RAY_ADDRESS or local)",
    )
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--out", default="out/train")
    t.add_argument("--threads", type=int, default=1, help="torch threads (1 on a 2-core machine)")
    t.add_argument("--progress-bar", action=argparse.BooleanOptionalAction, default=True)
    t.add_argument("--learning-rate", type=float, default=None, help="override the algorithm's learning rate")
    t.add_argument(
        "--resume",
        default=None,
        help="continue training a saved model (and its vecnormalize.pkl and, for SAC, replay_buffer.pkl): "
        "a finished run's or OUT/checkpoint/'s; --timesteps counts the steps to add",
    )
    t.add_argument(
        "--replay-buffer",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="SAC: save the replay buffer beside the model at the end (a checkpoint always has it)",
    )
    t.add_argument(
        "--checkpoint-every",
        type=int,
        default=200_000,
        metavar="STEPS",
        help="save the run to OUT/checkpoint/ every STEPS environment steps (0: only at the end)",
    )
    t.add_argument(
        "--checkpoint-dir",
        default=None,
        metavar="DIR",
        help="where --checkpoint-every saves (default: OUT/checkpoint; elsewhere keeps a shipped folder clean)",
    )
    t.add_argument(
        "--normalize",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="VecNormalize observations and rewards (statistics saved with the model)",
    )
    t.add_argument("--eval", action=argparse.BooleanOptionalAction, default=True, help="evaluate after training")
    t.add_argument(
        "--action-mode",
        choices=("normalized", "residual", "metres"),
        default="normalized",
        help="the environments' action_mode (recorded inside the model's zip; residual: a correction "
        "around the reference input)",
    )
    t.set_defaults(func=cmd_train)
    e = sub.add_parser("evaluate", help="tracking errors of a saved model and of the baselines (benchmark runner)")
    e.add_argument("--model", required=True, help="an SB3 .zip, or any --policy of `ultraspine bench` (rllib:DIR, ...)")
    e.add_argument("--task", choices=sorted(TASK_IDS), default="bend2d")
    e.add_argument("--episodes", type=int, default=1)
    e.add_argument("--seed", type=int, default=0)
    e.add_argument("--threads", type=int, default=1)
    e.add_argument(
        "--inference",
        choices=("auto", "rust", "torch"),
        default="auto",
        help="learned policies: Rust (the same bits on every CPU) or torch",
    )
    e.add_argument(
        "--normalizer",
        default=None,
        metavar="VECNORMALIZE.pkl",
        help="the model's observation statistics (default: beside it, or RL Zoo's <run>/<env>/)",
    )
    e.add_argument(
        "--write",
        default=None,
        metavar="RESULT.json",
        help="update the evaluated part of a result.json (policy, baselines, ratios; rust path)",
    )
    e.set_defaults(func=cmd_evaluate)
    from .bench import add_parser as add_bench_parser

    add_bench_parser(sub)
    sub.choices["bench"].set_defaults(func=cmd_bench)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())
