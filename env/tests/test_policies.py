"""The Rust controllers exposed to Python, run in the environments."""

import gymnasium as gym
import numpy as np
import pytest
from ultraspine.policies import ControllerPolicy


def _episode(env, policy, steps=None):
    obs, _ = env.reset(seed=0)
    policy.reset(0)
    errors, done, k = [], False, 0
    while not done and (steps is None or k < steps):
        obs, _, term, trunc, info = env.step(policy.act(obs))
        errors.append(info["top_position_error"])
        done, k = term or trunc, k + 1
    return np.array(errors)


def test_feedforward_controller_matches_reference_inputs():
    env = gym.make("ultraspine/Bend2D-v0", action_mode="metres")
    ff = _episode(env, ControllerPolicy("feedforward", env))
    assert len(ff) == 600
    assert ff.max() < 0.01


def test_reference_mpc_tracks_bend2d():
    env = gym.make("ultraspine/Bend2D-v0", action_mode="metres")
    policy = ControllerPolicy("reference-mpc", env)
    errors = _episode(env, policy)
    assert len(errors) == 600
    assert np.sqrt(np.mean(errors**2)) < 0.01
    assert policy.diagnostics["act_time_s"] >= 0


@pytest.mark.parametrize("name", ["reference-mpc", "smoothing-mpc", "zero-change"])
def test_controllers_run_on_bend3d(name):
    env = gym.make("ultraspine/Bend3D-v0", action_mode="metres")
    errors = _episode(env, ControllerPolicy(name, env), steps=5)
    assert len(errors) == 5 and np.isfinite(errors).all()


def test_unknown_controller():
    env = gym.make("ultraspine/Bend2D-v0")
    with pytest.raises(ValueError, match="unknown policy"):
        ControllerPolicy("pid", env)
