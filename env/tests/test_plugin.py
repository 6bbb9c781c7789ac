"""C-ABI policy plugins from Python: the example PD plugin (plugin/examples/pd_policy.c),
compiled here with the system C compiler, drives the environment; incompatible plugins and
missing files raise the documented exceptions."""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import ultraspine
from ultraspine.policies import ControllerPolicy

ROOT = Path(__file__).resolve().parents[2]
PLUGIN = ROOT / "plugin"


def test_pd_plugin_drives_the_environment(build_plugin):
    path = build_plugin("pd_policy")
    env = gym.make("ultraspine/Bend2D-v0", action_mode="metres")
    policy = ControllerPolicy(f"plugin:{path}", env)
    obs, _ = env.reset(seed=0)
    policy.reset(0)
    errors = []
    for _ in range(100):
        u = policy.act(obs)
        assert u.shape == (4,) and np.all(np.isfinite(u)) and np.all(u > 0)
        assert policy.diagnostics["fallback"] is False
        obs, reward, terminated, truncated, info = env.step(u)
        errors.append(-reward)
        assert not terminated
    assert np.all(np.isfinite(errors))
    env.close()


def test_incompatible_plugins_are_refused_with_a_message(tmp_path, build_plugin):
    env = gym.make("ultraspine/Bend2D-v0", action_mode="metres")
    wrong_abi = build_plugin("wrong_abi", "-DPD_WRONG_ABI")
    with pytest.raises(ultraspine.PluginError, match="ABI version 42"):
        ControllerPolicy(f"plugin:{wrong_abi}", env)
    wrong_dims = build_plugin("wrong_dims", "-DPD_WRONG_DIMS")
    with pytest.raises(ultraspine.PluginError, match="7 states / 5 cables"):
        ControllerPolicy(f"plugin:{wrong_dims}", env)
    with pytest.raises(FileNotFoundError, match="no_such_plugin.so"):
        ControllerPolicy(f"plugin:{tmp_path / 'no_such_plugin.so'}", env)
    env.close()
