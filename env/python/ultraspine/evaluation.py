"""Evaluating a policy the way shipped numbers are made: through the benchmark's episode
runner (:mod:`ultraspine.bench`), so the metrics are the benchmark's own; the evaluated part
of a shipped ``result.json``, and the table of shipped policies generated from those files."""

from __future__ import annotations

import json
from pathlib import Path

#: The metrics a ``result.json`` records for each policy (from the benchmark's summary).
RESULT_KEYS = (
    "episodes",
    "top_rms_position_error_m",
    "top_max_position_error_m",
    "top_final_position_error_m",
    "top_rms_angle_error_rad",
)

#: The §8-noise evaluation of a ``result.json``: episodes 0..K-1 of a run with base seed
#: NOISY_SEED (noise and policy seeds NOISY_SEED + 0..K-1, as ``ultraspine bench --noise --episodes 10``),
#: for the issue's second figure, the mean over 10 seeds.
NOISY_EPISODES = 10
NOISY_SEED = 0

#: What the noisy evaluation adds to :data:`RESULT_KEYS`: the spread over the seeds and each
#: seed's figure (so a test can check one episode without re-running all of them).
NOISY_KEYS = ("top_rms_position_error_std_m", "per_episode_top_rms_position_error_m")

#: The baselines a ``result.json`` compares a learned policy with, per task.
RESULT_BASELINES = {
    "bend2d": ("feedforward", "reference-mpc", "smoothing-mpc"),
    "bend3d": ("feedforward", "reference-mpc", "smoothing-mpc"),
}


#: The shipped learned policies: task → algorithm → the folder under ``env/policies`` that holds
#: the model ``<algo>_<task>.zip`` (its action mode recorded inside), ``vecnormalize.pkl``, the
#: Rust-path export, ``monitor.csv``, ``learning_curve.png`` and ``result.json``; with the make
#: target that trains it. Every list of shipped policies (the tables, the benches, the tests)
#: is read from here.
SHIPPED_POLICIES = {
    "bend2d": {"ppo": ("bend2d", "train-bend2d"), "sac": ("bend2d/sac", "train-bend2d-sac")},
    "bend3d": {"ppo": ("bend3d", "train-bend3d"), "sac": ("bend3d/sac", "train-bend3d-sac")},
}

#: ``env/policies`` of a source checkout.
POLICIES_DIR = Path(__file__).resolve().parents[2] / "policies"


def shipped_policies() -> list[tuple[str, str]]:
    """Every shipped (task, algorithm), in table order."""
    return [(task, algo) for task, algos in SHIPPED_POLICIES.items() for algo in algos]


def shipped_folder(task: str, algo: str, policies: str | Path = POLICIES_DIR) -> Path:
    """The folder of the shipped ``algo`` policy of ``task`` under ``policies``."""
    return Path(policies) / SHIPPED_POLICIES[task][algo][0]


def shipped_model(task: str, algo: str, policies: str | Path = POLICIES_DIR) -> Path:
    """The model file of the shipped ``algo`` policy of ``task`` under ``policies``."""
    return shipped_folder(task, algo, policies) / f"{algo}_{task}.zip"


def evaluate(
    spec: str, task: str, episodes: int = 1, seed: int = 0, inference: str = "auto", noise: bool = False
) -> dict:
    """``spec`` (any ``--policy`` of the benchmark) on ``task`` through the benchmark's episode
    runner: the :data:`RESULT_KEYS` of its summary, and ``inference`` for a learned policy;
    with ``noise`` (the §8 noise, noise seed ``seed + episode``) also the :data:`NOISY_KEYS`."""
    from .bench import resolve, run_policy

    resolved = resolve(spec, task, inference=inference)
    summary = run_policy(task, spec, episodes=episodes, seed=seed, noise=noise, resolved=resolved).summary()
    out = {k: summary[k] for k in RESULT_KEYS}
    if noise:
        out["top_rms_position_error_std_m"] = summary["top_rms_position_error_std_m"]
        out["per_episode_top_rms_position_error_m"] = [m["top_rms_position_error_m"] for m in summary["per_episode"]]
    if "inference" in summary:
        out["inference"] = summary["inference"]
    return out


def evaluate_noisy_episode(spec: str, task: str, episode: int) -> float:
    """Episode ``episode`` of the noisy evaluation alone (the same seeds as in
    :func:`shipped_result`): its top RMS position error, m."""
    from .bench import resolve, run_episode

    return run_episode(task, resolve(spec, task), episode, NOISY_SEED, True).metrics["top_rms_position_error_m"]


def _ratios(result: dict) -> dict:
    ref = result["reference-mpc"]
    return {
        "top_rms_position_error": result["policy"]["top_rms_position_error_m"] / ref["top_rms_position_error_m"],
        "top_rms_angle_error": result["policy"]["top_rms_angle_error_rad"] / ref["top_rms_angle_error_rad"],
    }


def baseline_results(task: str, episodes: int = 1, seed: int = 0, noisy_episodes: int = NOISY_EPISODES) -> dict:
    """The baselines' part of a ``result.json`` of ``task``: each of :data:`RESULT_BASELINES`
    noise-free and, with ``noisy_episodes`` > 0, under the §8 noise in ``"noise"``. The same for
    every policy of the task, so :func:`write_shipped_results` computes it once per task (the
    smoothing MPC's ten noisy bend3d episodes take about 8 minutes)."""
    out: dict = {name: evaluate(name, task, episodes, seed) for name in RESULT_BASELINES[task]}
    if noisy_episodes > 0:
        out["noise"] = {
            name: evaluate(name, task, noisy_episodes, NOISY_SEED, noise=True) for name in RESULT_BASELINES[task]
        }
    return out


def shipped_result(
    spec: str,
    task: str,
    episodes: int = 1,
    seed: int = 0,
    noisy_episodes: int = NOISY_EPISODES,
    baselines: dict | None = None,
) -> dict:
    """The evaluated part of a shipped ``result.json``: the policy, the task's baselines and
    the ratios to the reference MPC (every number deterministic, on any CPU); with
    ``noisy_episodes`` > 0 the same under the §8 noise in ``"noise"``, as means over that many
    seeds. ``baselines``: :func:`baseline_results` of the same arguments, when already computed."""
    if baselines is None:
        baselines = baseline_results(task, episodes, seed, noisy_episodes)
    result = {"policy": evaluate(spec, task, episodes, seed)}
    for name in RESULT_BASELINES[task]:
        result[name] = baselines[name]
    result["ratio_to_reference_mpc"] = _ratios(result)
    if noisy_episodes > 0:
        noisy = {
            "episodes": noisy_episodes,
            "seed": NOISY_SEED,
            "policy": evaluate(spec, task, noisy_episodes, NOISY_SEED, noise=True),
        }
        for name in RESULT_BASELINES[task]:
            noisy[name] = baselines["noise"][name]
        noisy["ratio_to_reference_mpc"] = _ratios(noisy)
        result["noise"] = noisy
    return result


#: What ``make policy-results`` runs; recorded in every result.json it writes.
WRITE_COMMAND = "python -m ultraspine.evaluation --policies env/policies --readme env/README.md"


def write_shipped_results(
    policies: str | Path,
    markdown: str | Path | None = None,
    tasks: list[str] | None = None,
    baselines: dict[str, dict] | None = None,
) -> list[Path]:
    """Re-evaluate every shipped policy under ``policies`` (:data:`SHIPPED_POLICIES`; of
    ``tasks`` only, when given) and replace the evaluated part of its ``result.json``, keeping
    the training provenance (commands, wall times, stages); then, with ``markdown``, its table
    of shipped policies. The baselines run once per task, unless ``baselines`` (task →
    :func:`baseline_results` of the defaults) already holds them. Returns the files written."""
    written = []
    for task, algos in SHIPPED_POLICIES.items():
        if tasks is not None and task not in tasks:
            continue
        found = (baselines or {}).get(task) or baseline_results(task)
        for algo in algos:
            path = shipped_folder(task, algo, policies) / "result.json"
            old = json.loads(path.read_text()) if path.exists() else {}
            old.update(shipped_result(f"sb3:{shipped_model(task, algo, policies)}", task, baselines=found))
            old["evaluate_command"] = WRITE_COMMAND
            path.write_text(json.dumps(old, indent=2) + "\n")
            written.append(path)
    if markdown is not None:
        write_policy_table(markdown, policies)
    return written


#: The markers around the generated table of shipped policies in a Markdown file.
TABLE_MARKERS = ("<!-- shipped-policies:begin (make policy-results) -->", "<!-- shipped-policies:end -->")


def _length(m: float) -> str:
    return f"{m * 1e6:.3g} µm" if m < 1e-4 else f"{m * 1e3:.3g} mm"


def _noisy_cell(entry: dict | None) -> str:
    if entry is None:
        return "not evaluated"
    mean, sd = entry["top_rms_position_error_m"], entry["top_rms_position_error_std_m"]
    return f"{_length(mean)} ± {_length(sd)}"


def policy_table(results: dict[tuple[str, str], dict]) -> str:
    """The Markdown table of shipped policies (``results``: (task, algorithm) → its
    result.json, as :func:`shipped_results` reads them): each task's learned policies, then its
    baselines (the same in every result of the task). Every number comes from the files."""
    names = {"reference-mpc": "reference-input MPC", "smoothing-mpc": "smoothing MPC", "feedforward": "feedforward"}
    lines = [
        "| task | policy | RMS position error | RMS angle error | with the §8 noise (mean ± sd) | inference | training |",
        "|---|---|---:|---:|---:|---|---|",
    ]
    tasks = list(dict.fromkeys(task for task, _ in results))
    for task in tasks:
        mine = [(algo, r) for (t, algo), r in results.items() if t == task]
        for algo, r in mine:
            p = r["policy"]
            noisy = r.get("noise", {})
            minutes = r["train_wall_time_s"] / 60
            mode = r.get("env_kwargs", {}).get("action_mode", "normalized")
            folder, target = SHIPPED_POLICIES[task][algo]
            lines.append(
                f"| {task} | {r['algo'].upper()} (`policies/{folder}`) | {_length(p['top_rms_position_error_m'])} "
                f"| {p['top_rms_angle_error_rad'] * 1e3:.3g} mrad | {_noisy_cell(noisy.get('policy'))} "
                f"| {p['inference']} | {mode} actions, {r['timesteps'] / 1e6:g} M steps, {minutes:.0f} min "
                f"(`make {target}`) |"
            )
        r = mine[0][1]
        noisy = r.get("noise", {})
        for name in RESULT_BASELINES[task]:
            b = r[name]
            lines.append(
                f"| {task} | {names[name]} | {_length(b['top_rms_position_error_m'])} "
                f"| {b['top_rms_angle_error_rad'] * 1e3:.3g} mrad | {_noisy_cell(noisy.get(name))} | | |"
            )
    episodes = {r.get("noise", {}).get("episodes") for r in results.values()} - {None}
    if episodes:
        lines.append("")
        lines.append(
            f"The noisy column: top RMS position error over {', '.join(map(str, sorted(episodes)))} episodes "
            "with the §8 noise (noise seeds 0, 1, ...; sample standard deviation)."
        )
    return "\n".join(lines)


def shipped_results(policies: str | Path = POLICIES_DIR) -> dict[tuple[str, str], dict]:
    """(task, algorithm) → the ``result.json`` of every shipped policy under ``policies``, in
    :data:`SHIPPED_POLICIES` order."""
    return {
        (task, algo): json.loads((shipped_folder(task, algo, policies) / "result.json").read_text())
        for task, algo in shipped_policies()
    }


def write_policy_table(markdown: str | Path, policies: str | Path) -> None:
    """Replace the table between :data:`TABLE_MARKERS` in ``markdown`` with
    :func:`policy_table` of the ``result.json`` files under ``policies``."""
    markdown = Path(markdown)
    results = shipped_results(policies)
    text = markdown.read_text()
    begin, end = TABLE_MARKERS
    head, sep, rest = text.partition(begin)
    _, sep2, tail = rest.partition(end)
    if not sep or not sep2:
        raise ValueError(f"{markdown} has no {begin} ... {end} markers")
    markdown.write_text(f"{head}{begin}\n{policy_table(results)}\n{end}{tail}")


def main(argv: list[str] | None = None) -> int:
    """``python -m ultraspine.evaluation``: :func:`write_shipped_results` (``make policy-results``)."""
    import argparse

    p = argparse.ArgumentParser(prog="python -m ultraspine.evaluation", description=write_shipped_results.__doc__)
    p.add_argument("--policies", default=str(POLICIES_DIR), help="the shipped policies' folder (env/policies)")
    p.add_argument("--readme", default=None, help="a Markdown file whose table of shipped policies to rewrite")
    p.add_argument(
        "--task",
        action="append",
        choices=sorted(SHIPPED_POLICIES),
        help="re-evaluate this task's policies only (repeatable; default: every task)",
    )
    args = p.parse_args(argv)
    for path in write_shipped_results(args.policies, args.readme, tasks=args.task):
        print(f"wrote {path}")
    return 0


__all__ = [
    "SHIPPED_POLICIES",
    "POLICIES_DIR",
    "shipped_policies",
    "shipped_folder",
    "shipped_model",
    "baseline_results",
    "WRITE_COMMAND",
    "write_shipped_results",
    "RESULT_KEYS",
    "RESULT_BASELINES",
    "NOISY_EPISODES",
    "NOISY_SEED",
    "NOISY_KEYS",
    "evaluate_noisy_episode",
    "TABLE_MARKERS",
    "evaluate",
    "shipped_result",
    "shipped_results",
    "policy_table",
    "write_policy_table",
]


if __name__ == "__main__":
    raise SystemExit(main())
