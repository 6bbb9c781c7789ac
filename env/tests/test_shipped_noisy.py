"""The shipped SB3 policies under the §8 noise and under other math-library settings: the
10-seed evaluation in result.json comes out exactly, and the closed loop is the same bit for
bit whatever MKL is told (the noise-free checks: test_shipped_policies.py)."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest
from shipped_helpers import IDS, SHIPPED, checks_the_baselines, model, result
from ultraspine.evaluation import (
    NOISY_EPISODES,
    NOISY_SEED,
    SHIPPED_POLICIES,
    evaluate,
    evaluate_noisy_episode,
)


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
    if not checks_the_baselines(task, algo):
        return
    assert evaluate("feedforward", task, NOISY_EPISODES, NOISY_SEED, noise=True) == noisy["feedforward"]
    for name in ("reference-mpc", "smoothing-mpc"):
        per_episode = noisy[name]["per_episode_top_rms_position_error_m"]
        assert len(per_episode) == NOISY_EPISODES
        assert evaluate_noisy_episode(name, task, 0) == per_episode[0], name
        assert noisy[name]["top_rms_position_error_m"] == pytest.approx(np.mean(per_episode), rel=1e-12)
        assert noisy[name]["top_rms_position_error_std_m"] == pytest.approx(np.std(per_episode, ddof=1), rel=1e-9)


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
