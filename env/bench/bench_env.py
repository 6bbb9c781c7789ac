"""Throughput of the ultraspine environments, with Gymnasium's CartPole-v1 as the yardstick.

Steps per second (wall clock, best of ``--repeats``) for one environment through the
``gym.make`` wrapper stack and unwrapped, and for the native vector env at 1, 64 and 1024
sub-environments, for both tasks; pre-sampled random actions, resets included. Prints a
Markdown table and writes it as JSON to ``--out``.

    .venv/bin/python env/bench/bench_env.py [--seconds 1.0] [--repeats 3] [--out out/bench_env.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import gymnasium as gym
import ultraspine  # noqa: F401

TASKS = {"CartPole-v1": "CartPole-v1", "Bend2D-v0": "ultraspine/Bend2D-v0", "Bend3D-v0": "ultraspine/Bend3D-v0"}


def _single(env, seconds: float) -> float:
    n_cached = 1000
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(n_cached)]
    env.reset(seed=0)
    steps = 0
    limit = getattr(env, "_bench_limit", None)
    t0 = time.perf_counter()
    elapsed = 0
    while True:
        for _ in range(200):
            _, _, term, trunc, _ = env.step(actions[steps % n_cached])
            steps += 1
            elapsed += 1
            if term or trunc or (limit is not None and elapsed >= limit):
                env.reset()
                elapsed = 0
        if time.perf_counter() - t0 >= seconds:
            break
    return steps / (time.perf_counter() - t0)


def _vector(venv, seconds: float) -> float:
    venv.action_space.seed(0)
    actions = [venv.action_space.sample() for _ in range(16)]
    venv.reset(seed=0)
    calls = 0
    t0 = time.perf_counter()
    while True:
        venv.step(actions[calls % 16])
        calls += 1
        if calls % 4 == 0 and time.perf_counter() - t0 >= seconds:
            break
    return calls * venv.num_envs / (time.perf_counter() - t0)


def best(fn, repeats: int) -> float:
    return max(fn() for _ in range(repeats))


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--seconds", type=float, default=1.0)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--out", default="out/bench_env.json")
    args = p.parse_args()
    rows = []
    for name, env_id in TASKS.items():
        made = gym.make(env_id)
        rows.append((name, "gym.make", 1, best(lambda made=made: _single(made, args.seconds), args.repeats)))
        raw = gym.make(env_id).unwrapped
        raw._bench_limit = gym.spec(env_id).max_episode_steps
        rows.append((name, "unwrapped", 1, best(lambda raw=raw: _single(raw, args.seconds), args.repeats)))
        for n in (1, 64, 1024):
            venv = gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")
            rows.append((name, "make_vec native", n, best(lambda venv=venv: _vector(venv, args.seconds), args.repeats)))
            venv.close()
    cart = {(mode, n): sps for env, mode, n, sps in rows if env == "CartPole-v1"}
    print(f"load average {os.getloadavg()[0]:.1f}, {os.cpu_count()} CPUs, {platform.processor() or platform.machine()}")
    print()
    print("| env | how | envs | steps/s | × CartPole (same mode) |")
    print("|---|---|---:|---:|---:|")
    out = []
    for env, mode, n, sps in rows:
        ratio = sps / cart[(mode, n)]
        print(f"| {env} | {mode} | {n} | {sps:,.0f} | {ratio:.2f} |")
        out.append({"env": env, "mode": mode, "num_envs": n, "steps_per_s": sps, "cartpole_ratio": ratio})
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps({"load_average": os.getloadavg()[0], "rows": out}, indent=2) + "\n")


if __name__ == "__main__":
    main()
