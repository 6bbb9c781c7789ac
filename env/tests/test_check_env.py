"""Gymnasium's and stable-baselines3's environment checkers."""

import warnings

import gymnasium as gym
import pytest
from gymnasium.utils.env_checker import check_env
from stable_baselines3.common.env_checker import check_env as sb3_check_env

NORMALISE_HINT = "symmetric and normalized"


def _run(fn):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fn()
    return [str(w.message) for w in caught]


def test_gymnasium_check_env_default_mode_no_warnings(env_id):
    assert _run(lambda: check_env(gym.make(env_id).unwrapped)) == []


def test_sb3_check_env_default_mode_no_warnings(env_id):
    assert _run(lambda: sb3_check_env(gym.make(env_id).unwrapped, warn=True)) == []


def test_gymnasium_check_env_metres_mode(env_id):
    env = gym.make(env_id, action_mode="metres").unwrapped
    messages = _run(lambda: check_env(env))
    # The only accepted warning: the action box in metres is not [-1, 1] (that is the point).
    assert all(NORMALISE_HINT in m for m in messages), messages
    assert env.action_space.low.min() > 0


@pytest.mark.parametrize("kwargs", [{"noise": True}, {"reset_noise_scale": 1e-3}, {"timing": "paper"}])
def test_gymnasium_check_env_options(env_id, kwargs):
    assert _run(lambda: check_env(gym.make(env_id, **kwargs).unwrapped)) == []


def test_check_env_legacy_variant():
    env = gym.make("ultraspine/Bend2D-v0", timing="paper", variant="legacy").unwrapped
    assert _run(lambda: check_env(env)) == []
    with pytest.raises(ValueError, match="paper"):
        gym.make("ultraspine/Bend2D-v0", variant="legacy")


def test_registration():
    for env_id, n_obs, n_act in [("ultraspine/Bend2D-v0", 28, 4), ("ultraspine/Bend3D-v0", 168, 24)]:
        spec = gym.spec(env_id)
        assert spec.max_episode_steps == 600
        env = gym.make(env_id)
        assert env.observation_space.shape == (n_obs,) and env.action_space.shape == (n_act,)
        # Frames are one per control step, played back at a video rate (slow motion).
        assert env.unwrapped.metadata["render_fps"] == 30
    env = gym.make("ultraspine/Bend3D-v0", vertebrae=2)
    assert env.action_space.shape == (16,)
    with pytest.raises(TypeError, match="unknown keyword"):
        gym.make("ultraspine/Bend2D-v0", vertebrae=2)
