"""Short real PPO and SAC runs through `ultraspine train` (torch on one thread): checkpoints,
resumption and the stages of a run."""

import json
from pathlib import Path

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


def _train(*args: str) -> int:
    return main(["train", "--task", "bend2d", "--no-progress-bar", "--no-eval", *args])


def test_sac_checkpoints_and_resumes_with_its_replay_buffer_and_stages(tmp_path, capsys):
    """SAC (the shipped recipe: 4 envs, learning from step 10 000) checkpoints while it trains;
    a run resumed from the checkpoint continues with the replay buffer it had, and a run
    resumed from a finished one lists both stages, with the totals over them."""
    from stable_baselines3 import SAC
    from stable_baselines3.common.save_util import load_from_pkl

    first = tmp_path / "first"
    assert _train("--algo", "sac", "--timesteps", "12000", "--checkpoint-every", "6000", "--out", str(first)) == 0
    checkpoint = first / "checkpoint"
    assert json.loads((checkpoint / "checkpoint.json").read_text())["num_timesteps"] == 12000
    for name in ("sac_bend2d.zip", "vecnormalize.pkl", "replay_buffer.pkl"):
        assert (checkpoint / name).is_file() and (first / name).is_file(), name
    assert not (first / "checkpoint.new").exists() and not (first / "checkpoint.old").exists()
    # From the checkpoint: 3000 vector steps of 4 transitions in the buffer, 500 more added.
    resumed = tmp_path / "resumed"
    assert (
        _train(
            "--algo", "sac", "--timesteps", "2000", "--seed", "1", "--out", str(resumed),
            "--resume", str(checkpoint / "sac_bend2d.zip"), "--checkpoint-every", "0",
        )
        == 0
    )  # fmt: skip
    assert load_from_pkl(resumed / "replay_buffer.pkl").size() == 3500
    assert SAC.load(resumed / "sac_bend2d.zip", device="cpu").num_timesteps == 14000
    assert not (resumed / "checkpoint").exists()
    # From the finished run, without keeping the buffer: two stages (enough steps in the
    # second for every environment to finish an episode of at most 600).
    second = tmp_path / "second"
    assert (
        _train(
            "--algo", "sac", "--timesteps", "2400", "--seed", "1", "--learning-rate", "1e-4",
            "--out", str(second), "--resume", str(first / "sac_bend2d.zip"), "--no-replay-buffer",
        )
        == 0
    )  # fmt: skip
    assert not (second / "replay_buffer.pkl").exists()
    result = json.loads((second / "result.json").read_text())
    assert [st["timesteps"] for st in result["stages"]] == [12000, 2400]
    assert [Path(st["monitor"]).parent for st in result["stages"]] == [first, second]
    assert result["timesteps"] == 14400
    assert result["train_wall_time_s"] == sum(st["train_wall_time_s"] for st in result["stages"])
    assert (second / "learning_curve.png").is_file()
    curve = (second / "learning_curve.csv").read_text().splitlines()
    assert curve[0] == "stage,env_steps,return,length"
    stages = [int(line.split(",")[0]) for line in curve[1:]]
    assert stages == sorted(stages) and set(stages) == {1, 2}
    # Every finished episode of both stages' monitors (an episode may end early).
    episodes = [len((d / "monitor.csv").read_text().splitlines()) - 2 for d in (first, second)]
    assert [stages.count(1), stages.count(2)] == episodes
    # Without a buffer beside it, a resumed SAC run says it starts from an empty one.
    (first / "replay_buffer.pkl").unlink()
    capsys.readouterr()
    third = tmp_path / "third"
    assert (
        _train("--algo", "sac", "--timesteps", "400", "--out", str(third), "--resume", str(first / "sac_bend2d.zip"))
        == 0
    )
    assert "resuming with an empty replay buffer" in capsys.readouterr().err


def test_train_refuses_a_negative_checkpoint_interval(tmp_path, capsys):
    assert _train("--algo", "sac", "--timesteps", "100", "--checkpoint-every", "-1", "--out", str(tmp_path)) == 2
    assert "--checkpoint-every non-negative" in capsys.readouterr().err
