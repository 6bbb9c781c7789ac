"""The shipped SB3 policies: evaluated in Rust, they reproduce the numbers recorded beside them
exactly, on any CPU and under any math-library setting."""

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from test_learned import FLOAT32_ROUNDING
from ultraspine.evaluation import (
    NOISY_EPISODES,
    NOISY_SEED,
    RESULT_BASELINES,
    TABLE_MARKERS,
    evaluate,
    evaluate_noisy_episode,
    policy_table,
    shipped_result,
    shipped_results,
)
from ultraspine.learned import exported_path, file_sha256, load_export
from ultraspine.policies import SB3Policy

POLICIES = Path(__file__).resolve().parents[1] / "policies"
TASKS = ["bend2d", "bend3d"]


def model(task: str) -> Path:
    return POLICIES / task / f"ppo_{task}.zip"


@pytest.mark.parametrize("task", TASKS)
def test_shipped_policy_reproduces_its_result(task):
    """Every evaluated number of result.json (the policy, the baselines, the ratios) is
    deterministic and comes out exactly: `ultraspine evaluate --write` made it."""
    result = json.loads((POLICIES / task / "result.json").read_text())
    got = shipped_result(f"sb3:{model(task)}", task, noisy_episodes=0)
    assert got["policy"]["inference"] == "rust"
    for key in ("policy", *RESULT_BASELINES[task], "ratio_to_reference_mpc"):
        assert got[key] == result[key], key
    # The goal: within 2x of the reference-input MPC on the same task.
    assert got["policy"]["top_rms_position_error_m"] < 2 * result["reference-mpc"]["top_rms_position_error_m"]


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_shipped_noisy_evaluation_reproduces_its_result(task):
    """The 10-seed evaluation under the §8 noise in result.json comes out exactly: in full for
    the learned policy and the feedforward; for the MPCs (the smoothing MPC takes about 50 s
    per bend3d episode) their first episode, with the mean and the spread checked against
    their recorded per-episode figures."""
    noisy = json.loads((POLICIES / task / "result.json").read_text())["noise"]
    assert noisy["episodes"] == NOISY_EPISODES and noisy["seed"] == NOISY_SEED
    for name, spec in (("policy", f"sb3:{model(task)}"), ("feedforward", "feedforward")):
        assert evaluate(spec, task, NOISY_EPISODES, NOISY_SEED, noise=True) == noisy[name], name
    for name in ("reference-mpc", "smoothing-mpc"):
        per_episode = noisy[name]["per_episode_top_rms_position_error_m"]
        assert len(per_episode) == NOISY_EPISODES
        assert evaluate_noisy_episode(name, task, 0) == per_episode[0], name
        assert noisy[name]["top_rms_position_error_m"] == pytest.approx(np.mean(per_episode), rel=1e-12)
        assert noisy[name]["top_rms_position_error_std_m"] == pytest.approx(np.std(per_episode, ddof=1), rel=1e-9)
    ref = noisy["reference-mpc"]
    assert noisy["ratio_to_reference_mpc"]["top_rms_position_error"] == (
        noisy["policy"]["top_rms_position_error_m"] / ref["top_rms_position_error_m"]
    )


@pytest.mark.parametrize("task", TASKS)
def test_shipped_export_is_current_and_loads_without_torch(task):
    """The export beside each shipped model matches the model and normaliser files, so the
    benchmark reads it with numpy alone; a fresh process never imports torch for it."""
    _, header = load_export(exported_path(model(task)))
    assert header["model_sha256"] == file_sha256(model(task))
    assert header["normalizer_sha256"] == file_sha256(POLICIES / task / "vecnormalize.pkl")
    code = (
        "import sys; from ultraspine.policies import SB3Policy; "
        f"p = SB3Policy({str(model(task))!r}); "
        "assert p.inference == 'rust', p.inference; "
        "print('torch' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


# A closed loop of a shipped policy, run in a child process from a fresh copy of the model (so
# the child exports the weights through torch itself): the digest of every visited state and
# the metrics, as text.
_CHILD = """
import hashlib, json, shutil, sys, tempfile
from pathlib import Path
from ultraspine.bench import resolve, run_policy
src, task, inference = Path(sys.argv[1]), sys.argv[2], sys.argv[3]
d = Path(tempfile.mkdtemp())
# The model and its normaliser: the action mode travels inside the model's zip.
for f in (src, src.parent / "vecnormalize.pkl"):
    shutil.copy(f, d / f.name)
spec = f"sb3:{d / src.name}"
r = resolve(spec, task, inference=inference)
res = run_policy(task, spec, resolved=r)
e = res.episodes[0]
print(json.dumps({"inference": r.info["inference"],
                  "states": hashlib.sha256(e.states.tobytes()).hexdigest(),
                  "inputs": hashlib.sha256(e.inputs.tobytes()).hexdigest(),
                  "top_rms": repr(e.metrics["top_rms_position_error_m"])}))
shutil.rmtree(d)
"""


def _child_run(task: str, inference: str, mkl_cbwr: str | None) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "MKL_CBWR"}
    if mkl_cbwr is not None:
        env["MKL_CBWR"] = mkl_cbwr
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, str(model(task)), task, inference],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    ).stdout
    return json.loads(out.strip().splitlines()[-1])


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_closed_loop_is_bit_identical_under_math_library_settings(task):
    """MKL_CBWR unset and COMPATIBLE pick different MKL kernels on most CPUs (on the AMD
    EPYC that found the bug they moved torch's bend2d row from 9.379e-6 to 9.758e-6 m). The
    Rust path, exporting afresh in each child, visits the same states bit for bit in both,
    and scores the shipped number."""
    runs = [_child_run(task, "rust", setting) for setting in (None, "COMPATIBLE")]
    assert runs[0] == runs[1]
    assert runs[0]["inference"] == "rust"
    shipped = json.loads((POLICIES / task / "result.json").read_text())["policy"]
    assert float(runs[0]["top_rms"]) == shipped["top_rms_position_error_m"]


@pytest.mark.parametrize("task", TASKS)
def test_rust_forward_pass_agrees_with_torch_to_float32_rounding(task):
    """On random observations (standard normal around the normaliser's mean, scaled by its
    spread: the states the policy was trained on and beyond) the Rust action is torch's to
    float32 rounding: see test_learned.FLOAT32_ROUNDING (measured here: 1.2e-7 on bend2d,
    3.7e-7 on bend3d)."""
    policy = SB3Policy(model(task))
    assert policy.inference == "rust"
    rng = np.random.default_rng(1)
    with np.load(exported_path(model(task))) as z:
        mu, div = z["obs_mean"], z["obs_divisor"]
    obs = (mu + div * rng.standard_normal((256, mu.size))).astype(np.float32)
    rust = policy.act(obs)
    torch_ = np.stack([policy.torch_act(o) for o in obs])
    assert rust.dtype == np.float32 and rust.shape == torch_.shape
    diff = np.abs(rust.astype(np.float64) - torch_.astype(np.float64)).max()
    assert diff < FLOAT32_ROUNDING, diff
    # Not trivially equal: the two paths round differently somewhere.
    assert not np.array_equal(rust, torch_) or diff == 0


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


def test_readme_table_of_shipped_policies_is_generated_from_the_result_files():
    """env/README.md's table is `make policy-results`' rendering of the result.json files."""
    text = (POLICIES.parent / "README.md").read_text()
    begin, end = TABLE_MARKERS
    table = text.split(begin, 1)[1].split(end, 1)[0].strip()
    assert table == policy_table(shipped_results(POLICIES))
