"""The training recipe where outside tools use it: RL Baselines3 Zoo trains with the shipped
hyperparameter file, and its output (model, normaliser in <run>/<env>/) is benchmarked with
its normaliser."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import optional
from ultraspine.cli import main, zoo_hyperparams
from ultraspine.policies import SB3Policy

HYPERPARAMS = Path(__file__).resolve().parents[1] / "hyperparams" / "ppo.yml"


def test_the_zoo_hyperparameter_file_is_the_recipe_ultraspine_train_uses():
    """env/hyperparams/ppo.yml is `make zoo-hyperparams`' rendering of ultraspine.cli's values."""
    assert HYPERPARAMS.read_text() == zoo_hyperparams()


@pytest.mark.slow
def test_rl_zoo_trains_with_the_file_and_its_run_is_benchmarked_with_its_normaliser(tmp_path):
    optional("rl_zoo3", reason="rl_zoo3 is installed by requirements/train.txt")
    logs = tmp_path / "logs"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "rl_zoo3.train",
            "--algo",
            "ppo",
            "--env",
            "ultraspine/Bend2D-v0",
            "--gym-packages",
            "ultraspine",
            "--conf-file",
            str(HYPERPARAMS),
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
    run = logs / "ppo" / "ultraspine-Bend2D-v0_1"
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
