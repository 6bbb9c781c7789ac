"""action_mode="residual": the action scales a correction around the task's inverse-statics
reference input at the current step."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env
from ultraspine import _core

IDS = {"ultraspine/Bend2D-v0": "bend2d", "ultraspine/Bend3D-v0": "bend3d"}


@pytest.mark.parametrize("env_id", IDS)
def test_both_checkers_pass_with_no_warnings(env_id):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gym.make(env_id, action_mode="residual").unwrapped)
        sb3_check_env(gym.make(env_id, action_mode="residual").unwrapped, warn=True)
    assert [str(w.message) for w in caught] == []
    env = gym.make(env_id, action_mode="residual")
    assert env.action_space.low.min() == -1 and env.action_space.high.max() == 1


@pytest.mark.parametrize("env_id", IDS)
def test_a_zero_action_is_the_feedforward_policy_bit_for_bit(env_id):
    env = gym.make(env_id, action_mode="residual")
    obs, _ = env.reset(seed=0)
    zero = np.zeros(env.action_space.shape, np.float32)
    states = [env.unwrapped.state]
    done = False
    while not done:
        obs, _, term, trunc, info = env.step(zero)
        assert info["clipped_actions"] == 0
        states.append(env.unwrapped.state)
        done = term or trunc
    feedforward = _core.run_episode(IDS[env_id], "feedforward")
    np.testing.assert_array_equal(np.array(states), feedforward["states"])
    # The previous-action part of the observation is the residual (zero), not the rest length.
    m = env.action_space.shape[0]
    assert np.all(obs[-m:] == 0)


def test_the_correction_is_scaled_and_clipping_is_counted_at_both_stages():
    env = gym.make("ultraspine/Bend2D-v0", action_mode="residual", residual_scale=0.005)
    base = env.unwrapped
    env.reset(seed=0)
    ref = base.reference_inputs()[0]
    a = np.array([0.5, -0.5, 0.0, 1.0], np.float32)
    _, _, _, _, info = env.step(a)
    np.testing.assert_array_equal(base._task.rest_lengths(), ref + 0.005 * a.astype(np.float64))
    assert info["clipped_actions"] == 0
    np.testing.assert_allclose(base.rest_lengths_to_action(ref + 0.005 * a.astype(np.float64), step=0), a, atol=1e-6)
    # Beyond [-1, 1]: clipped to ±1 and counted.
    _, _, _, _, info = env.step(np.array([3.0, 0, 0, 0], np.float32))
    assert info["clipped_actions"] == 1
    # A correction that leaves the rest-length box: clipped into it and counted.
    wide = gym.make("ultraspine/Bend2D-v0", action_mode="residual", residual_scale=1.0)
    wide.reset(seed=0)
    _, _, _, _, info = wide.step(np.array([1.0, -1.0, 0.0, 0.0], np.float32))
    assert info["clipped_actions"] == 2
    lo, hi = wide.unwrapped._task.info()["rest_length_low"], wide.unwrapped._task.info()["rest_length_high"]
    u = wide.unwrapped._task.rest_lengths()
    assert u[0] == hi[0] and u[1] == lo[1]
    with pytest.raises(ValueError, match="residual_scale"):
        gym.make("ultraspine/Bend2D-v0", action_mode="residual", residual_scale=0.0)


def test_the_benchmark_runs_a_residual_python_policy_like_the_environment(tmp_path):
    """A py: policy declaring action_mode="residual" scores the feedforward policy with zeros."""
    from ultraspine.bench import resolve, run_policy

    class Zero:
        env_kwargs = {"action_mode": "residual"}

        def reset(self, seed):
            pass

        def act(self, obs):
            return np.zeros(4, np.float32)

    import sys
    import types

    module = types.ModuleType("residual_zero_policy")
    module.Zero = Zero
    sys.modules["residual_zero_policy"] = module
    r = resolve("py:residual_zero_policy:Zero", "bend2d")
    zero = run_policy("bend2d", "py:residual_zero_policy:Zero", resolved=r).episodes[0]
    ff = run_policy("bend2d", "feedforward").episodes[0]
    np.testing.assert_array_equal(zero.states, ff.states)


def test_a_model_records_its_action_mode_and_is_refused_in_another(tmp_path, capsys):
    """`ultraspine train --action-mode residual` records the mode inside the model's zip;
    loading it for another mode is refused, the benchmark observes and acts in the recorded
    one and says where it found it, and resuming in another mode is refused."""
    import json
    import zipfile

    from ultraspine.cli import main
    from ultraspine.policies import SB3Policy

    out = tmp_path / "run"
    assert (
        main(
            [
                "train",
                "--algo",
                "ppo",
                "--task",
                "bend2d",
                "--timesteps",
                "256",
                "--n-envs",
                "2",
                "--action-mode",
                "residual",
                "--out",
                str(out),
                "--no-progress-bar",
                "--no-eval",
            ]
        )
        == 0
    )
    model = out / "ppo_bend2d.zip"
    with zipfile.ZipFile(model) as z:
        record = json.loads(z.read("ultraspine_env.json"))
    assert record == {"task": "bend2d", "env_kwargs": {"action_mode": "residual"}}
    assert not (out / "ppo_bend2d.env.json").exists()
    loaded = SB3Policy(model, action_mode="residual")
    assert loaded.env_kwargs == {"action_mode": "residual"}
    assert loaded.env_record == "ppo_bend2d.zip:ultraspine_env.json"
    with pytest.raises(
        ValueError, match="trained with action_mode='residual'; it cannot act in action_mode='normalized'"
    ):
        SB3Policy(model, action_mode="normalized")
    bench = tmp_path / "bench"
    assert (
        main(
            [
                "bench",
                "--task",
                "bend2d",
                "--policy",
                f"sb3:{model}",
                "--steps",
                "3",
                "--out",
                str(bench),
                "--no-progress",
            ]
        )
        == 0
    )
    r = json.loads((bench / "bend2d" / "sb3-ppo_bend2d.json").read_text())
    assert r["env_kwargs"] == {"action_mode": "residual"}
    assert r["env_record"] == "ppo_bend2d.zip:ultraspine_env.json"
    assert (
        main(
            [
                "train",
                "--algo",
                "ppo",
                "--task",
                "bend2d",
                "--timesteps",
                "256",
                "--n-envs",
                "2",
                "--resume",
                str(model),
                "--out",
                str(tmp_path / "again"),
                "--no-progress-bar",
                "--no-eval",
            ]
        )
        == 2
    )
    assert "trained with action_mode='residual'" in capsys.readouterr().err


@pytest.mark.parametrize("env_id", IDS)
def test_reference_inputs_ahead_are_an_optional_part_of_the_observation(env_id):
    plain = gym.make(env_id)
    env = gym.make(env_id, reference_input_lookahead=(0, 1))
    m = env.action_space.shape[0]
    assert env.observation_space.shape[0] == plain.observation_space.shape[0] + 2 * m
    obs, _ = env.reset(seed=0)
    base = env.unwrapped
    refs = base.reference_inputs()
    # Just before the previous action: the current and the next step's reference inputs, in
    # the action box's units.
    np.testing.assert_allclose(obs[-3 * m : -2 * m], base.rest_lengths_to_action(refs[0]), atol=1e-6)
    np.testing.assert_allclose(obs[-2 * m : -m], base.rest_lengths_to_action(refs[1]), atol=1e-6)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(gym.make(env_id, reference_input_lookahead=(0, 1)).unwrapped)
    assert [str(w.message) for w in caught] == []


def _copy_shipped(task: str, into, *, record: bool = True):
    """The shipped model of ``task`` with its normaliser and export, copied into ``into``;
    ``record=False`` strips the action-mode record from the copy (a model trained elsewhere)."""
    import shutil
    import zipfile
    from pathlib import Path

    src = Path(__file__).resolve().parents[1] / "policies" / task
    for name in (f"ppo_{task}.zip", "vecnormalize.pkl", f"ppo_{task}.mlp.npz"):
        shutil.copy(src / name, into / name)
    model = into / f"ppo_{task}.zip"
    if not record:
        with zipfile.ZipFile(model) as z:
            members = [(i, z.read(i)) for i in z.infolist() if i.filename != "ultraspine_env.json"]
        with zipfile.ZipFile(model, "w") as z:
            for i, data in members:
                z.writestr(i, data)
    return model


def test_a_model_copied_on_its_own_keeps_its_action_mode(tmp_path):
    """The record travels inside the zip: the residual bend3d policy copied without any other
    file still acts in the residual mode (in the default mode it would score 23.5 mm)."""
    from ultraspine.bench import resolve

    model = _copy_shipped("bend3d", tmp_path)
    r = resolve(f"sb3:{model}", "bend3d")
    assert r.info["env_kwargs"] == {"action_mode": "residual"}
    assert r.info["env_record"] == "ppo_bend3d.zip:ultraspine_env.json"


def test_an_older_models_record_beside_it_is_read_and_a_conflicting_one_refused(tmp_path):
    import json

    from ultraspine import learned
    from ultraspine.policies import SB3Policy

    model = _copy_shipped("bend3d", tmp_path, record=False)
    bare = SB3Policy(model)
    # A model that carries no record runs with the defaults, and says so.
    assert (bare.env_kwargs, bare.env_record) == ({}, None)
    beside = tmp_path / "ppo_bend3d.env.json"
    beside.write_text(json.dumps({"task": "bend3d", "env_kwargs": {"action_mode": "residual"}}))
    older = SB3Policy(model)
    assert (older.env_kwargs, older.env_record) == ({"action_mode": "residual"}, str(beside))
    learned.write_model_record(model, "bend3d", {"action_mode": "metres"})
    with pytest.raises(ValueError, match="remove the stale ppo_bend3d.env.json"):
        SB3Policy(model)
    beside.unlink()
    assert SB3Policy(model).env_kwargs == {"action_mode": "metres"}


def test_a_malformed_record_or_archive_is_refused_naming_it(tmp_path):
    import zipfile

    from ultraspine import learned
    from ultraspine.policies import SB3Policy

    model = _copy_shipped("bend2d", tmp_path, record=False)
    with zipfile.ZipFile(model, "a") as z:
        z.writestr("ultraspine_env.json", '{"env_kwargs": {"action_mod": "residual"}}')
    with pytest.raises(ValueError, match=r"ppo_bend2d.zip:ultraspine_env.json: env_kwargs must be an object with keys"):
        SB3Policy(model)
    junk = tmp_path / "junk.zip"
    junk.write_bytes(b"not a zip")
    with pytest.raises(ValueError, match="junk.zip: not a stable-baselines3 model archive"):
        learned.read_model_record(junk)
