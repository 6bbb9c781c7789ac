"""C-ABI policy plugins from Python: the example PD plugin (plugin/examples/pd_policy.c),
compiled here with the system C compiler, drives the environment; incompatible plugins and
missing files raise the documented exceptions; a plugin that fails (an error code, a NaN or a
negative rest length) fails its run, as a Python policy does."""

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import ultraspine
from ultraspine.cli import main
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


FAILURES = [
    ("-DPD_FAIL_AT_STEP=5", 5, "act returned error code 2"),
    ("-DPD_NAN_AT_STEP=5", 5, "act returned a non-finite rest length: cable 3 is NaN m"),
    ("-DPD_NEGATIVE_AT_STEP=5", 5, "act returned a non-positive rest length: cable 0 is -0.01 m"),
    ("-DPD_FAIL_RESET", 0, "reset returned error code 3"),
]


@pytest.mark.parametrize("define, step, reason", FAILURES)
def test_a_failing_plugin_fails_its_run_as_a_python_policy_does(tmp_path, capsys, build_plugin, define, step, reason):
    """An error code, a NaN or a negative rest length is not scored as a held input: the
    benchmark records the run as failed with the reason, keeps the other policies, exits 1."""
    path = build_plugin("pd_failing", define)
    spec = f"plugin:{path}"
    out = tmp_path / "out"
    code = main(
        ["bench", "--task", "bend2d", "--policy", spec, "--policy", "feedforward", "--steps", "10"]
        + ["--no-progress", "--out", str(out)]
    )
    assert code == 1
    r = json.loads((out / "bend2d" / "plugin-pd_failing.json").read_text())
    assert r["status"] == "failed", r
    assert f"policy `plugin:pd_failing` failed at step {step}: {reason}" in r["error"], r["error"]
    assert json.loads((out / "bend2d" / "feedforward.json").read_text())["status"] == "ok"
    assert f"{spec} failed" in capsys.readouterr().err
    # The same refusal in the environment: the controller's act raises, it does not hold.
    env = gym.make("ultraspine/Bend2D-v0", action_mode="metres")
    policy = ControllerPolicy(spec, env)
    obs, _ = env.reset(seed=0)
    policy.reset(0)
    with pytest.raises(ValueError, match=reason):
        for _ in range(step + 1):
            obs, *_ = env.step(policy.act(obs))
    env.close()


def test_a_library_the_loader_refuses_is_reported_with_the_loaders_reason(tmp_path, capsys):
    not_elf = tmp_path / "policy.so"
    not_elf.write_bytes(b"#!/bin/sh\necho not a shared library, but long enough to have a header\n")
    code = main(["bench", "--task", "bend2d", "--policy", f"plugin:{not_elf}", "--out", str(tmp_path / "out")])
    assert code == 2
    err = capsys.readouterr().err
    assert f"cannot load plugin {not_elf}: dlopen failed: {not_elf}: invalid ELF header" in err, err
    with pytest.raises(ultraspine.PluginError, match="invalid ELF header"):
        ControllerPolicy(f"plugin:{not_elf}", gym.make("ultraspine/Bend2D-v0", action_mode="metres"))
