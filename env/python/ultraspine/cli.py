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


def zoo_hyperparams() -> str:
    """The PPO recipe as an RL Baselines3 Zoo hyperparameter file (``env/hyperparams/ppo.yml``,
    written by ``make zoo-hyperparams``): the same values ``ultraspine train`` uses."""
    lines = [
        "# RL Baselines3 Zoo hyperparameters of the shipped PPO recipe (ultraspine train --algo ppo):",
        "#   python -m rl_zoo3.train --algo ppo --env ultraspine/Bend2D-v0 --gym-packages ultraspine \\",
        "#       --conf-file env/hyperparams/ppo.yml",
        "# Generated from ultraspine.cli (PPO_DEFAULTS and the recipe beside it) by `make zoo-hyperparams`;",
        "# env/tests/test_zoo.py checks it is current and that rl_zoo3 trains with it. What makes it",
        "# work where Zoo's generic PPO defaults learn worse than a zero action: 8 environments,",
        "# observations and rewards normalised (VecNormalize, statistics saved in",
        "# <run>/<env>/vecnormalize.pkl) and a small initial exploration noise (log_std_init = -1).",
        "# Zoo takes environment kwargs on its command line only; the shipped action modes are:",
    ]
    for task, env_id in TASK_IDS.items():
        lines.append(f"#   {env_id}: --env-kwargs action_mode:\"'{PPO_ACTION_MODE[task]}'\"")
    norm = "{" + ", ".join(f"'{k}': {v!r}" for k, v in VECNORMALIZE.items()) + "}"
    for task, env_id in TASK_IDS.items():
        lines += [
            f"{env_id}:",
            f"  n_envs: {PPO_ENVS}",
            f"  n_timesteps: !!float {PPO_TIMESTEPS[task]}",
            "  policy: 'MlpPolicy'",
            f'  normalize: "{norm}"',
        ]
        for k, v in PPO_DEFAULTS.items():
            lines.append(f"  {k}: {'!!float ' if isinstance(v, float) and k == 'learning_rate' else ''}{v}")
        lines.append(f'  policy_kwargs: "dict(log_std_init={PPO_LOG_STD_INIT})"')
    return "\n".join(lines) + "\n"


SAC_DEFAULTS = dict(learning_rate=1e-3, buffer_size=200_000, learning_starts=1_000, batch_size=256, gamma=0.99)


def _plot_curve(monitor_csv: Path, png: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    rows = [line.split(",") for line in monitor_csv.read_text().splitlines()[2:] if line]
    if not rows:
        return
    r = np.array([float(x[0]) for x in rows])
    steps = np.cumsum([int(x[1]) for x in rows])
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=120)
    ax.plot(steps, r, ".", ms=2, alpha=0.4, label="episode return")
    w = max(1, len(r) // 30)
    if len(r) >= w:
        ax.plot(steps[w - 1 :], np.convolve(r, np.ones(w) / w, mode="valid"), label=f"mean of {w}")
    ax.set_xlabel("environment steps")
    ax.set_ylabel("return (symlog)")
    ax.set_yscale("symlog", linthresh=10)
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    fig.savefig(png)
    plt.close(fig)


def cmd_train(args: argparse.Namespace) -> int:
    if args.backend == "rllib":
        from .rllib import cmd_train_rllib

        return cmd_train_rllib(args)
    set_threads(args.threads)
    import gymnasium as gym
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    import ultraspine  # noqa: F401
    from ultraspine.sb3 import SB3VecEnv

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    n_envs = args.n_envs if args.n_envs else (PPO_ENVS if args.algo == "ppo" else 1)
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
        model = SAC("MlpPolicy", venv, seed=args.seed, device="cpu", verbose=0, **hyper)
    t0 = time.time()
    model.learn(total_timesteps=args.timesteps, progress_bar=args.progress_bar, reset_num_timesteps=not args.resume)
    wall = time.time() - t0
    path = out / f"{args.algo}_{args.task}.zip"
    model.save(path)
    from .learned import write_model_record

    write_model_record(path, args.task, env_kwargs)
    if isinstance(venv, VecNormalize):
        venv.save(str(out / "vecnormalize.pkl"))
    venv.close()
    _plot_curve(out / "monitor.csv", out / "learning_curve.png", f"{args.algo.upper()} on {args.task}")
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
        + (f" --action-mode {args.action_mode}" if args.action_mode != "normalized" else ""),
        "env_kwargs": env_kwargs,
    }
    if args.eval:
        # The noise-free part only: `make policy-results` adds the 10-seed noisy evaluation
        # (about 10 minutes, mostly the smoothing MPC on bend3d).
        result.update(shipped_result(f"sb3:{path}", args.task, noisy_episodes=0))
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
    t.add_argument("--resume", default=None, help="continue training a saved model (and its vecnormalize.pkl)")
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
