"""The training recipes where outside tools use them: RL Baselines3 Zoo trains with the shipped
hyperparameter files, and its output (model, normaliser in <run>/<env>/) is benchmarked with
its normaliser."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from env_helpers import optional
from ultraspine.cli import SAC_TIMESTEPS, ZOO_ALGOS, main, zoo_hyperparams
from ultraspine.policies import SB3Policy

HYPERPARAMS = Path(__file__).resolve().parents[1] / "hyperparams"


@pytest.mark.parametrize("algo", ZOO_ALGOS)
def test_the_zoo_hyperparameter_file_is_the_recipe_ultraspine_train_uses(algo):
    """env/hyperparams/<algo>.yml is `make zoo-hyperparams`' rendering of ultraspine.cli's values."""
    assert (HYPERPARAMS / f"{algo}.yml").read_text() == zoo_hyperparams(algo)


def test_the_sac_recipes_first_stage_is_the_one_mk_env_runs():
    """The Zoo file's n_timesteps (SAC_TIMESTEPS) and `make train-<task>-sac`'s first stage."""
    mk = (HYPERPARAMS.parents[1] / "mk" / "env.mk").read_text()
    stage1 = re.search(r"^SAC_STAGE1 = .*--timesteps (\d+)", mk, re.MULTILINE)
    assert stage1 and set(SAC_TIMESTEPS.values()) == {int(stage1.group(1))}


def test_there_is_no_zoo_recipe_for_an_unshipped_algorithm():
    with pytest.raises(ValueError, match="no shipped recipe for 'td3'"):
        zoo_hyperparams("td3")


@pytest.mark.slow
@pytest.mark.parametrize("algo", ZOO_ALGOS)
def test_rl_zoo_trains_with_the_file_and_its_run_is_benchmarked_with_its_normaliser(tmp_path, algo):
    """A short Zoo run from the file (SAC's 4096 steps stay below its learning_starts: the file
    is accepted, the run saved in Zoo's layout), benchmarked with the normaliser Zoo saved."""
    optional("rl_zoo3", reason="rl_zoo3 is installed by requirements/train.txt")
    logs = tmp_path / "logs"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "rl_zoo3.train",
            "--algo",
            algo,
            "--env",
            "ultraspine/Bend2D-v0",
            "--gym-packages",
            "ultraspine",
            "--conf-file",
            str(HYPERPARAMS / f"{algo}.yml"),
            "-n",
            "4096",
            "-f",
            str(logs),
            "--seed",
            "0",
            "--eval-freq",
            "-1",
            "--verbose",
            "0",
        ],
        check=True,
        capture_output=True,
        text=True,
        env={"OMP_NUM_THREADS": "1", **os.environ},
    )
    run = logs / algo / "ultraspine-Bend2D-v0_1"
    model = run / "ultraspine-Bend2D-v0.zip"
    stats = run / "ultraspine-Bend2D-v0" / "vecnormalize.pkl"
    assert model.is_file() and stats.is_file()
    policy = SB3Policy(model)
    assert policy.normalizer_path == stats and policy.inference == "rust"
    out = tmp_path / "bench"
    assert (
        main(
            [
                "bench",
                "--task",
                "bend2d",
                "--policy",
                f"sb3:{model}",
                "--steps",
                "50",
                "--out",
                str(out),
                "--no-progress",
            ]
        )
        == 0
    )
    r = json.loads((out / "bend2d" / "sb3-ultraspine-Bend2D-v0.json").read_text())
    assert r["normalizer"] == str(stats) and r["inference"] == "rust"
    # Without its statistics the run is refused: Zoo's config.yml says it normalised.
    stats.unlink()
    assert (
        main(
            [
                "bench",
                "--task",
                "bend2d",
                "--policy",
                f"sb3:{model}",
                "--steps",
                "5",
                "--out",
                str(out),
                "--no-progress",
            ]
        )
        == 2
    )
