"""``ultraspine`` command line: ``bench`` (policies on a bending task: metrics, trajectories,
report and figures; see :mod:`ultraspine.bench`), ``train`` (stable-baselines3 on the native
vector env) and ``evaluate`` (a saved model, the feedforward baseline, and their tracking
errors)."""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

TASK_IDS = {"bend2d": "ultraspine/Bend2D-v0", "bend3d": "ultraspine/Bend3D-v0"}

#: Hyperparameters of the shipped runs (rl-zoo style; PPO on 8 native envs).
PPO_DEFAULTS = dict(n_steps=512, batch_size=256, n_epochs=10, gamma=0.99, gae_lambda=0.95, learning_rate=3e-4)
SAC_DEFAULTS = dict(learning_rate=1e-3, buffer_size=200_000, learning_starts=1_000, batch_size=256, gamma=0.99)


def _threads(n: int) -> None:
    os.environ.setdefault("OMP_NUM_THREADS", str(n))
    import torch

    torch.set_num_threads(n)


def evaluate_policy_errors(act, task: str, episodes: int = 1, seed: int = 0, **env_kwargs) -> dict:
    """Run ``act(obs) -> action`` for whole episodes; the top vertebra's tracking errors."""
    import gymnasium as gym
    import numpy as np

    import ultraspine  # noqa: F401

    env = env_kwargs.pop("_env", None) or gym.make(TASK_IDS[task], **env_kwargs)
    rms, final, maximum, rms_angle, returns = [], [], [], [], []
    for ep in range(episodes):
        obs, _ = env.reset(seed=seed + ep)
        pos, ang, ret = [], [], 0.0
        done = False
        while not done:
            obs, r, term, trunc, info = env.step(act(obs))
            pos.append(info["top_position_error"])
            ang.append(info["top_angle_error"])
            ret += r
            done = term or trunc
        rms.append(float(np.sqrt(np.mean(np.square(pos)))))
        rms_angle.append(float(np.sqrt(np.mean(np.square(ang)))))
        final.append(float(pos[-1]))
        maximum.append(float(np.max(pos)))
        returns.append(ret)
    return {
        "episodes": episodes,
        "top_rms_position_error_m": float(np.mean(rms)),
        "top_max_position_error_m": float(np.mean(maximum)),
        "top_final_position_error_m": float(np.mean(final)),
        "top_rms_angle_error_rad": float(np.mean(rms_angle)),
        "mean_return": float(np.mean(returns)),
    }


def feedforward_errors(task: str, **env_kwargs) -> dict:
    """The inverse-statics reference input applied open loop (the ``feedforward`` policy)."""
    import gymnasium as gym

    import ultraspine  # noqa: F401

    probe = gym.make(TASK_IDS[task], action_mode="metres", **env_kwargs).unwrapped
    u = probe.reference_inputs()

    def act(obs, state={"k": 0}):
        state["k"] += 1
        return u[min(state["k"], len(u) - 1)]

    return evaluate_policy_errors(act, task, action_mode="metres", **env_kwargs)


def controller_errors(name: str, task: str, **env_kwargs) -> dict:
    """A built-in Rust controller (e.g. ``reference-mpc``) on the task, in metres mode."""
    import gymnasium as gym

    import ultraspine  # noqa: F401
    from ultraspine.policies import ControllerPolicy

    env = gym.make(TASK_IDS[task], action_mode="metres", **env_kwargs)
    policy = ControllerPolicy(name, env)
    policy.reset(0)
    return evaluate_policy_errors(lambda o: policy.act(o), task, action_mode="metres", _env=env, **env_kwargs)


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
    _threads(args.threads)
    import gymnasium as gym
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    import ultraspine  # noqa: F401
    from ultraspine.sb3 import SB3VecEnv

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    n_envs = args.n_envs if args.n_envs else (8 if args.algo == "ppo" else 1)
    venv = VecMonitor(
        SB3VecEnv(gym.make_vec(TASK_IDS[args.task], num_envs=n_envs)),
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
        venv = VecNormalize(venv, norm_obs=True, norm_reward=True, clip_obs=10.0, gamma=0.99)
    if args.resume:
        pass
    elif args.algo == "ppo":
        hyper = dict(PPO_DEFAULTS)
        if args.learning_rate is not None:
            hyper["learning_rate"] = args.learning_rate
        hyper["n_steps"] = min(hyper["n_steps"], max(64, args.timesteps // n_envs))
        hyper["batch_size"] = min(hyper["batch_size"], hyper["n_steps"] * n_envs)
        model = PPO("MlpPolicy", venv, seed=args.seed, device="cpu", verbose=0, policy_kwargs=dict(log_std_init=-1.0), **hyper)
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
    normalizer = None
    if isinstance(venv, VecNormalize):
        venv.save(str(out / "vecnormalize.pkl"))
        normalizer = venv
        normalizer.training = False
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
        + (f" --learning-rate {args.learning_rate}" if args.learning_rate is not None else ""),
    }
    if args.eval:
        result["policy"] = evaluate_policy_errors(_actor(model, normalizer), args.task)
        result["feedforward"] = feedforward_errors(args.task)
        result["reference-mpc"] = controller_errors("reference-mpc", args.task)
    (out / "result.json").write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))
    return 0


def _actor(model, normalizer):
    """obs -> deterministic action, through the frozen observation statistics if any."""
    if normalizer is None:
        return lambda o: model.predict(o, deterministic=True)[0]
    return lambda o: model.predict(normalizer.normalize_obs(o), deterministic=True)[0]


def load_policy(model_path: str | Path):
    """A saved model (``ppo_*.zip`` / ``sac_*.zip``) and its ``vecnormalize.pkl`` (if beside it)
    as a function obs -> action (:class:`ultraspine.policies.SB3Policy`)."""
    from .policies import SB3Policy

    return SB3Policy(model_path).act


def cmd_evaluate(args: argparse.Namespace) -> int:
    _threads(args.threads)
    act = load_policy(args.model)
    result = {
        "policy": evaluate_policy_errors(act, args.task, episodes=args.episodes, seed=args.seed),
        "feedforward": feedforward_errors(args.task),
        "reference-mpc": controller_errors("reference-mpc", args.task),
    }
    print(json.dumps(result, indent=2))
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ultraspine", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    t = sub.add_parser("train", help="train a stable-baselines3 (default) or RLlib agent on a bending task")
    t.add_argument("--backend", choices=["sb3", "rllib"], default="sb3",
                   help="sb3: stable-baselines3 in this process; rllib: PPO on Ray RLlib (pip install ultraspine[ray])")
    t.add_argument("--algo", choices=["ppo", "sac"], default="ppo")
    t.add_argument("--task", choices=sorted(TASK_IDS), default="bend2d")
    t.add_argument("--timesteps", type=int, default=1_000_000)
    t.add_argument("--n-envs", type=int, default=0,
                   help="native sub-environments (default: 8 for PPO, 1 for SAC; rllib: per env runner, default 4)")
    t.add_argument("--env-runners", type=int, default=2, help="rllib: Ray env runners (sampling actors)")
    t.add_argument("--ray-address", default=None,
                   help="rllib: Ray cluster (host:port, ray://host:port, auto, local; default: RAY_ADDRESS or local)")
    t.add_argument("--seed", type=int, default=0)
    t.add_argument("--out", default="out/train")
    t.add_argument("--threads", type=int, default=1, help="torch threads (1 on a 2-core machine)")
    t.add_argument("--progress-bar", action=argparse.BooleanOptionalAction, default=True)
    t.add_argument("--learning-rate", type=float, default=None, help="override the algorithm's learning rate")
    t.add_argument("--resume", default=None, help="continue training a saved model (and its vecnormalize.pkl)")
    t.add_argument("--normalize", action=argparse.BooleanOptionalAction, default=True,
                   help="VecNormalize observations and rewards (statistics saved with the model)")
    t.add_argument("--eval", action=argparse.BooleanOptionalAction, default=True, help="evaluate after training")
    t.set_defaults(func=cmd_train)
    e = sub.add_parser("evaluate", help="tracking errors of a saved model and of the feedforward baseline")
    e.add_argument("--model", required=True)
    e.add_argument("--task", choices=sorted(TASK_IDS), default="bend2d")
    e.add_argument("--episodes", type=int, default=1)
    e.add_argument("--seed", type=int, default=0)
    e.add_argument("--threads", type=int, default=1)
    e.set_defaults(func=cmd_evaluate)
    from .bench import add_parser as add_bench_parser

    add_bench_parser(sub)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    raise SystemExit(main())
