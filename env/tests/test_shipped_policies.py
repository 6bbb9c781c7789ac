"""The shipped SB3 policies: evaluated in Rust, they reproduce the numbers recorded beside them
exactly, on any CPU and under any math-library setting."""

import json
import os
import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from ultraspine.evaluation import (
    NOISY_EPISODES,
    NOISY_SEED,
    RESULT_BASELINES,
    SHIPPED_POLICIES,
    TABLE_MARKERS,
    evaluate,
    evaluate_noisy_episode,
    policy_table,
    shipped_folder,
    shipped_model,
    shipped_policies,
    shipped_result,
    shipped_results,
)
from ultraspine.learned import exported_path, file_sha256, load_export
from ultraspine.policies import SB3Policy

POLICIES = Path(__file__).resolve().parents[1] / "policies"
SHIPPED = shipped_policies()
IDS = [f"{task}-{algo}" for task, algo in SHIPPED]


def model(task: str, algo: str = "ppo") -> Path:
    return shipped_model(task, algo, POLICIES)


def result(task: str, algo: str) -> dict:
    return json.loads((shipped_folder(task, algo, POLICIES) / "result.json").read_text())


@pytest.mark.parametrize(("task", "algo"), SHIPPED, ids=IDS)
def test_shipped_policy_reproduces_its_result(task, algo):
    """Every evaluated number of result.json (the policy, the baselines, the ratios) is
    deterministic and comes out exactly: `make policy-results` made it."""
    recorded = result(task, algo)
    assert recorded["algo"] == algo and recorded["task"] == task
    # The baselines run with a task's first policy only (about 50 s for bend3d's smoothing
    # MPC); the others share them (test_the_results_of_a_task_share_their_baselines).
    first = algo == next(iter(SHIPPED_POLICIES[task]))
    baselines = None if first else {name: recorded[name] for name in RESULT_BASELINES[task]}
    got = shipped_result(f"sb3:{model(task, algo)}", task, noisy_episodes=0, baselines=baselines)
    assert got["policy"]["inference"] == "rust"
    for key in ("policy", *RESULT_BASELINES[task], "ratio_to_reference_mpc"):
        assert got[key] == recorded[key], key
    # Learning made a difference: better than its untrained start and than the feedforward.
    assert got["policy"]["top_rms_position_error_m"] < got["feedforward"]["top_rms_position_error_m"]


def test_the_ppo_policies_track_within_2x_of_the_reference_mpc():
    """The first goal set for the learned baselines; the figures against the smoothing MPC are
    in env/README.md."""
    for task in SHIPPED_POLICIES:
        r = result(task, "ppo")
        assert r["policy"]["top_rms_position_error_m"] < 2 * r["reference-mpc"]["top_rms_position_error_m"], task


@pytest.mark.parametrize("task", list(SHIPPED_POLICIES))
def test_the_results_of_a_task_share_their_baselines(task):
    """Every learned policy of a task is compared with the same baseline runs (computed once
    per task by `make policy-results`), with and without the noise."""
    results = [result(task, algo) for algo in SHIPPED_POLICIES[task]]
    for name in RESULT_BASELINES[task]:
        assert all(r[name] == results[0][name] for r in results), name
        assert all(r["noise"][name] == results[0]["noise"][name] for r in results), name


@pytest.mark.slow
@pytest.mark.parametrize(("task", "algo"), SHIPPED, ids=IDS)
def test_shipped_noisy_evaluation_reproduces_its_result(task, algo):
    """The 10-seed evaluation under the §8 noise in result.json comes out exactly: in full for
    the learned policy and the feedforward; for the MPCs (the smoothing MPC takes about 50 s
    per bend3d episode) their first episode, with the mean and the spread checked against
    their recorded per-episode figures. The baselines are checked with a task's first policy
    (the others share them)."""
    noisy = result(task, algo)["noise"]
    assert noisy["episodes"] == NOISY_EPISODES and noisy["seed"] == NOISY_SEED
    assert evaluate(f"sb3:{model(task, algo)}", task, NOISY_EPISODES, NOISY_SEED, noise=True) == noisy["policy"]
    ref = noisy["reference-mpc"]
    assert noisy["ratio_to_reference_mpc"]["top_rms_position_error"] == (
        noisy["policy"]["top_rms_position_error_m"] / ref["top_rms_position_error_m"]
    )
    if algo != next(iter(SHIPPED_POLICIES[task])):
        return
    assert evaluate("feedforward", task, NOISY_EPISODES, NOISY_SEED, noise=True) == noisy["feedforward"]
    for name in ("reference-mpc", "smoothing-mpc"):
        per_episode = noisy[name]["per_episode_top_rms_position_error_m"]
        assert len(per_episode) == NOISY_EPISODES
        assert evaluate_noisy_episode(name, task, 0) == per_episode[0], name
        assert noisy[name]["top_rms_position_error_m"] == pytest.approx(np.mean(per_episode), rel=1e-12)
        assert noisy[name]["top_rms_position_error_std_m"] == pytest.approx(np.std(per_episode, ddof=1), rel=1e-9)


@pytest.mark.parametrize(("task", "algo"), SHIPPED, ids=IDS)
def test_shipped_export_is_current_and_loads_without_torch(task, algo):
    """The export beside each shipped model matches the model and normaliser files, so the
    benchmark reads it with numpy alone; a fresh process never imports torch for it."""
    path = model(task, algo)
    _, header = load_export(exported_path(path))
    assert header["model_sha256"] == file_sha256(path)
    assert header["normalizer_sha256"] == file_sha256(path.parent / "vecnormalize.pkl")
    code = (
        "import sys; from ultraspine.policies import SB3Policy; "
        f"p = SB3Policy({str(path)!r}); "
        "assert p.inference == 'rust', p.inference; "
        "print('torch' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_the_benchmark_and_the_robustness_sweep_run_every_shipped_policy():
    """mk/bench.mk's LEARNED_<task> lists and the sweep's task_policies name exactly the
    shipped policies (ultraspine.evaluation.SHIPPED_POLICIES), as paths from the repository."""
    root = POLICIES.parents[1]
    mk = (root / "mk" / "bench.mk").read_text()
    sweep = tomllib.loads((root / "env" / "sweeps" / "robustness.toml").read_text())["task_policies"]
    for task, algos in SHIPPED_POLICIES.items():
        specs = {f"sb3:{shipped_model(task, algo, 'env/policies')}" for algo in algos}
        line = re.search(rf"^LEARNED_{task} := (.*)$", mk, re.MULTILINE)
        assert line, f"mk/bench.mk has no LEARNED_{task}"
        assert set(re.findall(r"--policy (\S+)", line.group(1))) == specs, task
        assert set(sweep[task]) == specs, task


def test_every_shipped_folder_holds_the_whole_policy_and_no_training_state():
    """What a shipped policy is made of (the learning curve and its monitor.csv too), and no
    replay buffer or checkpoint left from its training (hundreds of MB)."""
    for task, algo in SHIPPED:
        folder = shipped_folder(task, algo, POLICIES)
        for name in (f"{algo}_{task}.zip", f"{algo}_{task}.mlp.npz", "vecnormalize.pkl", "result.json"):
            assert (folder / name).is_file(), folder / name
        assert (folder / "learning_curve.png").is_file() and (folder / "monitor.csv").is_file(), folder
        assert not (folder / "replay_buffer.pkl").exists() and not (folder / "checkpoint").exists(), folder


# A closed loop of a shipped policy, run in a child process from a fresh copy of the model (so
# the child exports the weights through torch itself): the digest of every visited state and
# the metrics, as text.
_CHILD = """
import hashlib, json, shutil, sys, tempfile
from pathlib import Path
from ultraspine.bench import resolve, run_policy
task, inference, *models = sys.argv[1:]
out = []
for src in map(Path, models):
    d = Path(tempfile.mkdtemp())
    # The model and its normaliser: the action mode travels inside the model's zip.
    for f in (src, src.parent / "vecnormalize.pkl"):
        shutil.copy(f, d / f.name)
    spec = f"sb3:{d / src.name}"
    r = resolve(spec, task, inference=inference)
    e = run_policy(task, spec, resolved=r).episodes[0]
    out.append({"inference": r.info["inference"],
                "states": hashlib.sha256(e.states.tobytes()).hexdigest(),
                "inputs": hashlib.sha256(e.inputs.tobytes()).hexdigest(),
                "top_rms": repr(e.metrics["top_rms_position_error_m"])})
    shutil.rmtree(d)
print(json.dumps(out))
"""


def _child_run(task: str, inference: str, mkl_cbwr: str | None) -> list[dict]:
    """Every shipped policy of ``task`` in one child (torch is imported once)."""
    env = {k: v for k, v in os.environ.items() if k != "MKL_CBWR"}
    if mkl_cbwr is not None:
        env["MKL_CBWR"] = mkl_cbwr
    models = [str(model(task, algo)) for algo in SHIPPED_POLICIES[task]]
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, task, inference, *models],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.slow
@pytest.mark.parametrize("task", list(SHIPPED_POLICIES))
def test_closed_loop_is_bit_identical_under_math_library_settings(task):
    """MKL_CBWR unset and COMPATIBLE pick different MKL kernels on most CPUs (on the AMD
    EPYC that found the bug they moved torch's bend2d row from 9.379e-6 to 9.758e-6 m). The
    Rust path, exporting afresh in each child, visits the same states bit for bit in both,
    and scores the shipped number, for every shipped policy of the task."""
    runs = [_child_run(task, "rust", setting) for setting in (None, "COMPATIBLE")]
    assert runs[0] == runs[1]
    for algo, run in zip(SHIPPED_POLICIES[task], runs[0], strict=True):
        assert run["inference"] == "rust", algo
        assert float(run["top_rms"]) == result(task, algo)["policy"]["top_rms_position_error_m"], algo


@pytest.mark.parametrize(("task", "algo"), SHIPPED, ids=IDS)
def test_rust_forward_pass_is_the_torch_network_in_float64(task, algo):
    """On random observations (standard normal around the normaliser's mean, scaled by its
    spread: the states the policy was trained on and beyond) the Rust action is the torch
    network evaluated in float64 and rounded once to float32, at every component. torch's own
    float32 evaluation differs from both by its rounding: 1e-7 to 4e-7 for the PPO policies'
    tanh layers, a few 1e-6 for the SAC policies' ReLU layers, whose sums run larger."""
    import copy

    import torch

    policy = SB3Policy(model(task, algo))
    assert policy.inference == "rust"
    rng = np.random.default_rng(1)
    export = exported_path(model(task, algo))
    with np.load(export) as z:
        mu, div = z["obs_mean"], z["obs_divisor"]
    clip = load_export(export)[1]["obs_clip"]
    obs = (mu + div * rng.standard_normal((256, mu.size))).astype(np.float32)
    rust = policy.act(obs)
    torch32 = np.stack([policy.torch_act(o) for o in obs])
    # The same modules in float64, from the observation normalised in float64 (SB3's
    # VecNormalize and predict round it to float32), with SB3's output step: unscaling a
    # squashed action (SAC), clipping an unsquashed one (PPO).
    net = copy.deepcopy(policy.model.policy).double()
    x = torch.as_tensor(np.clip((obs.astype(np.float64) - mu) / div, -clip, clip))
    with torch.no_grad():
        if hasattr(net, "actor"):  # SAC: tanh(mu(latent_pi(x)))
            a = torch.tanh(net.actor.mu(net.actor.latent_pi(x))).numpy()
        else:  # PPO: the Gaussian's mean
            a = net.action_net(net.mlp_extractor.forward_actor(x)).numpy()
    low, high = policy.model.action_space.low.astype(np.float64), policy.model.action_space.high.astype(np.float64)
    a = low + 0.5 * (a + 1.0) * (high - low) if net.squash_output else np.clip(a, low, high)
    assert rust.dtype == np.float32 and rust.shape == a.shape
    one_rounding = 2.0**-24 * np.maximum(np.abs(a), 2.0**-126) + 1e-12
    assert (np.abs(rust.astype(np.float64) - a) <= one_rounding).all()
    # torch's float32 run is the same function, to its rounding (two different weight draws
    # differ by more than 1e-2).
    assert np.abs(torch32.astype(np.float64) - a).max() < 1e-4


def test_a_copied_model_is_exported_once_and_a_stale_export_is_made_again(tmp_path):
    for f in (model("bend2d"), POLICIES / "bend2d" / "vecnormalize.pkl"):
        shutil.copy(f, tmp_path / f.name)
    copied = tmp_path / "ppo_bend2d.zip"
    first = SB3Policy(copied)
    export = exported_path(copied)
    assert first.inference == "rust" and export.is_file()
    # Same bits as the shipped export.
    with np.load(export) as a, np.load(exported_path(model("bend2d"))) as b:
        assert a.files == b.files
        for k in a.files:
            if k != "header":
                np.testing.assert_array_equal(a[k], b[k])
    # Another normaliser makes the export stale: it is made again, with the new statistics.
    import gymnasium as gym
    from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize

    norm = VecNormalize(DummyVecEnv([lambda: gym.make("ultraspine/Bend2D-v0")]))
    norm.obs_rms.mean = norm.obs_rms.mean + 1.0
    norm.save(str(tmp_path / "vecnormalize.pkl"))
    again = SB3Policy(copied)
    _, header = load_export(export)
    assert header["normalizer_sha256"] == file_sha256(tmp_path / "vecnormalize.pkl")
    obs = np.zeros(again.observation_shape, np.float32)
    assert not np.array_equal(again.act(obs), first.act(obs))


@pytest.mark.slow
def test_policy_results_rewrites_a_tasks_files_and_table_as_shipped(tmp_path):
    """`make policy-results` (write_shipped_results) on a copy of the bend2d policies, with the
    recorded baselines handed in: every result.json comes out as shipped, training provenance
    kept, and the table of the copied README matches the shipped one's rows."""
    from ultraspine.evaluation import WRITE_COMMAND, write_shipped_results

    copy = tmp_path / "policies"
    shutil.copytree(POLICIES, copy, ignore=shutil.ignore_patterns("*.mlp.npz"))
    readme = tmp_path / "README.md"
    shutil.copy(POLICIES.parent / "README.md", readme)
    task = "bend2d"
    first = result(task, next(iter(SHIPPED_POLICIES[task])))
    recorded = {name: first[name] for name in RESULT_BASELINES[task]}
    recorded["noise"] = {name: first["noise"][name] for name in RESULT_BASELINES[task]}
    for algo in SHIPPED_POLICIES[task]:  # the evaluated part is rewritten, the rest kept
        path = shipped_folder(task, algo, copy) / "result.json"
        r = json.loads(path.read_text())
        r["policy"] = r["noise"]["policy"] = None
        path.write_text(json.dumps(r))
    written = write_shipped_results(copy, readme, tasks=[task], baselines={task: recorded})
    assert written == [shipped_folder(task, algo, copy) / "result.json" for algo in SHIPPED_POLICIES[task]]
    for algo, path in zip(SHIPPED_POLICIES[task], written, strict=True):
        got, shipped = json.loads(path.read_text()), result(task, algo)
        assert got["evaluate_command"] == WRITE_COMMAND
        assert got == shipped, algo
    begin, end = TABLE_MARKERS
    assert readme.read_text() == (POLICIES.parent / "README.md").read_text()
    assert begin in readme.read_text() and end in readme.read_text()


def test_readme_table_of_shipped_policies_is_generated_from_the_result_files():
    """env/README.md's table is `make policy-results`' rendering of the result.json files."""
    text = (POLICIES.parent / "README.md").read_text()
    begin, end = TABLE_MARKERS
    table = text.split(begin, 1)[1].split(end, 1)[0].strip()
    assert table == policy_table(shipped_results(POLICIES))
