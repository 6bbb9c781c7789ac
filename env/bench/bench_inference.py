"""Act time of a learned policy on the Rust inference path against torch, in the same run.

Runs the shipped learned policies (PPO and SAC of each task) through the benchmark's episode runner
(``ultraspine.bench``) with ``inference="rust"`` and ``inference="torch"``, alternating
``--repeats`` times so both see the same machine load, and reports the runner's mean and p95
act times (the wall time of ``act`` around the policy, as in every benchmark row) and their
ratio. torch runs on one thread (``OMP_NUM_THREADS=1``, as ``make demo``). Prints a Markdown
table; writes JSON to ``--out``.

    .venv/bin/python env/bench/bench_inference.py [--repeats 3] [--out out/bench_inference.json]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

from ultraspine.bench import resolve, run_policy  # noqa: E402
from ultraspine.evaluation import shipped_model, shipped_policies  # noqa: E402


def measure(spec: str, task: str, inference: str) -> tuple[float, float]:
    resolved = resolve(spec, task, inference=inference)
    summary = run_policy(task, spec, resolved=resolved).summary()
    assert summary["inference"] == inference
    return summary["mean_act_time_s"], summary["p95_act_time_s"]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--out", default="out/bench_inference.json")
    args = p.parse_args()
    import torch

    torch.set_num_threads(1)
    rows = []
    for task, algo in shipped_policies():
        spec = f"sb3:{shipped_model(task, algo)}"
        best = {"rust": (float("inf"), 0.0), "torch": (float("inf"), 0.0)}
        for _ in range(args.repeats):
            for inference in ("rust", "torch"):
                mean, p95 = measure(spec, task, inference)
                if mean < best[inference][0]:
                    best[inference] = (mean, p95)
        rows.append(
            {
                "task": task,
                "algo": algo,
                "rust_mean_act_s": best["rust"][0],
                "rust_p95_act_s": best["rust"][1],
                "torch_mean_act_s": best["torch"][0],
                "torch_p95_act_s": best["torch"][1],
                "torch_over_rust": best["torch"][0] / best["rust"][0],
            }
        )
    print("| task | policy | Rust act (mean / p95) | torch act (mean / p95) | torch / Rust |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(
            f"| {r['task']} | {r['algo'].upper()} | {r['rust_mean_act_s'] * 1e6:.1f} / {r['rust_p95_act_s'] * 1e6:.1f} µs "
            f"| {r['torch_mean_act_s'] * 1e6:.0f} / {r['torch_p95_act_s'] * 1e6:.0f} µs | {r['torch_over_rust']:.0f}× |"
        )
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(
        json.dumps(
            {
                "machine": platform.processor() or platform.machine(),
                "torch": torch.__version__,
                "repeats": args.repeats,
                "rows": rows,
            },
            indent=2,
        )
        + "\n"
    )
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
