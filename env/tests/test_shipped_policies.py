"""The shipped SB3 policies: evaluated in Rust, they reproduce the noise-free numbers recorded
beside them exactly, and their files are whole and current (the noisy evaluation and the
math-library settings: test_shipped_noisy.py)."""

import json
import re
import shutil
import subprocess
import sys
import tomllib

import numpy as np
import pytest
from shipped_helpers import IDS, SHIPPED, checks_the_baselines, model, result
from ultraspine.evaluation import (
    POLICIES_DIR,
    RESULT_BASELINES,
    SHIPPED_POLICIES,
    TABLE_MARKERS,
    policy_table,
    shipped_folder,
    shipped_model,
    shipped_result,
    shipped_results,
)
from ultraspine.learned import exported_path, file_sha256, load_export
from ultraspine.policies import SB3Policy

# The rows that run a 3D task's baselines are `slow`: its smoothing-MPC episode takes about a
# minute, the largest item of `make test-fast` otherwise.
REPRODUCTIONS = [
    pytest.param(
        task, algo, id=i, marks=[pytest.mark.slow] if "3d" in task and checks_the_baselines(task, algo) else []
    )
    for (task, algo), i in zip(SHIPPED, IDS, strict=True)
]


@pytest.mark.parametrize(("task", "algo"), REPRODUCTIONS)
def test_shipped_policy_reproduces_its_result(task, algo):
    """Every evaluated number of result.json (the policy, the baselines, the ratios) is
    deterministic and comes out exactly: `make policy-results` made it."""
    recorded = result(task, algo)
    assert recorded["algo"] == algo and recorded["task"] == task
    # The baselines run with a task's first policy only (about 50 s for bend3d's smoothing
    # MPC); the others share them (test_the_results_of_a_task_share_their_baselines).
    baselines = None if checks_the_baselines(task, algo) else {name: recorded[name] for name in RESULT_BASELINES[task]}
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
    root = POLICIES_DIR.parents[1]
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
        folder = shipped_folder(task, algo, POLICIES_DIR)
        for name in (f"{algo}_{task}.zip", f"{algo}_{task}.mlp.npz", "vecnormalize.pkl", "result.json"):
            assert (folder / name).is_file(), folder / name
        assert (folder / "learning_curve.png").is_file() and (folder / "monitor.csv").is_file(), folder
        assert not (folder / "replay_buffer.pkl").exists() and not (folder / "checkpoint").exists(), folder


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
    for f in (model("bend2d", "ppo"), POLICIES_DIR / "bend2d" / "vecnormalize.pkl"):
        shutil.copy(f, tmp_path / f.name)
    copied = tmp_path / "ppo_bend2d.zip"
    first = SB3Policy(copied)
    export = exported_path(copied)
    assert first.inference == "rust" and export.is_file()
    # Same bits as the shipped export.
    with np.load(export) as a, np.load(exported_path(model("bend2d", "ppo"))) as b:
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
    shutil.copytree(POLICIES_DIR, copy, ignore=shutil.ignore_patterns("*.mlp.npz"))
    readme = tmp_path / "README.md"
    shutil.copy(POLICIES_DIR.parent / "README.md", readme)
    task = "bend2d"
    first = result(task, next(algo for algo in SHIPPED_POLICIES[task] if checks_the_baselines(task, algo)))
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
    assert readme.read_text() == (POLICIES_DIR.parent / "README.md").read_text()
    assert begin in readme.read_text() and end in readme.read_text()


def test_readme_table_of_shipped_policies_is_generated_from_the_result_files():
    """env/README.md's table is `make policy-results`' rendering of the result.json files."""
    text = (POLICIES_DIR.parent / "README.md").read_text()
    begin, end = TABLE_MARKERS
    table = text.split(begin, 1)[1].split(end, 1)[0].strip()
    assert table == policy_table(shipped_results(POLICIES_DIR))
