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
    """`ultraspine train --action-mode residual` records the mode beside the model; loading
    it for another mode is refused, the benchmark observes and acts in the recorded one, and
    resuming in another mode is refused."""
    import json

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
    record = json.loads((out / "ppo_bend2d.env.json").read_text())
    assert record == {"task": "bend2d", "env_kwargs": {"action_mode": "residual"}}
    model = out / "ppo_bend2d.zip"
    assert SB3Policy(model, action_mode="residual").env_kwargs == {"action_mode": "residual"}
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
