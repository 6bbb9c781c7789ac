"""A short real PPO run through `ultraspine train` (torch on one thread)."""

import json

import numpy as np
import pytest
from stable_baselines3 import PPO
from ultraspine.cli import main

pytestmark = pytest.mark.slow


def test_ultraspine_train_ppo_short_run(tmp_path):
    out = tmp_path / "run"
    rc = main(
        [
            "train",
            "--algo",
            "ppo",
            "--task",
            "bend2d",
            "--timesteps",
            "2048",
            "--n-envs",
            "4",
            "--seed",
            "1",
            "--out",
            str(out),
            "--no-progress-bar",
            "--no-eval",
        ]
    )
    assert rc == 0
    result = json.loads((out / "result.json").read_text())
    assert result["timesteps"] == 2048 and result["n_envs"] == 4
    model = PPO.load(out / "ppo_bend2d.zip", device="cpu")
    obs = np.zeros(model.observation_space.shape, dtype=np.float32)
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (4,)
    assert (out / "monitor.csv").exists()
    assert (out / "vecnormalize.pkl").exists()
    # resume from it for a few more steps
    again = tmp_path / "again"
    assert (
        main(
            [
                "train",
                "--algo",
                "ppo",
                "--task",
                "bend2d",
                "--timesteps",
                "512",
                "--n-envs",
                "4",
                "--out",
                str(again),
                "--resume",
                str(out / "ppo_bend2d.zip"),
                "--learning-rate",
                "1e-4",
                "--no-progress-bar",
                "--no-eval",
            ]
        )
        == 0
    )
    assert PPO.load(again / "ppo_bend2d.zip", device="cpu").num_timesteps > 2048


def test_ultraspine_train_sac_tiny_run(tmp_path):
    out = tmp_path / "sac"
    assert (
        main(
            [
                "train",
                "--algo",
                "sac",
                "--task",
                "bend2d",
                "--timesteps",
                "300",
                "--seed",
                "0",
                "--out",
                str(out),
                "--no-progress-bar",
                "--no-eval",
            ]
        )
        == 0
    )
    assert (out / "sac_bend2d.zip").exists()
