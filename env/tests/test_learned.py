"""Learned policies on the Rust inference path (ultraspine.learned, _core.MlpPolicy): every
SB3 MLP algorithm is exported and agrees with torch to float32 rounding, other networks fall
back to torch and say so, and networks that do not fit are refused with a message."""

import json
import shutil
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch
import ultraspine  # noqa: F401
from stable_baselines3 import A2C, PPO, SAC, TD3
from ultraspine import _core
from ultraspine.bench import resolve
from ultraspine.cli import main
from ultraspine.learned import UnsupportedArchitecture, build, exported_path
from ultraspine.policies import SB3Policy

# Largest |rust − torch| allowed on actions in [-1, 1]. torch rounds every product and sum to
# float32 (6e-8 relative); the shipped PPO policies measure 1.2e-7 (bend2d) and 3.7e-7
# (bend3d), the fresh networks below less than 1e-6 (ReLU layers of 256 widen the sums).
# 2e-6 is a few float32 ulps of the range; two different weight draws differ by > 1e-2.
FLOAT32_ROUNDING = 2e-6

PPO_2D = Path(__file__).resolve().parents[1] / "policies" / "bend2d" / "ppo_bend2d.zip"


def _observations(env, n=64, seed=0):
    rng = np.random.default_rng(seed)
    obs, _ = env.reset(seed=seed)
    out = [obs]
    for _ in range(n - 1):
        obs, *_ = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        out.append(obs)
    return np.stack(out)


@pytest.mark.parametrize(
    "algo, kwargs, activation, output",
    [
        (PPO, {}, "tanh", "clip"),
        (
            PPO,
            {"policy_kwargs": {"net_arch": [32, 16, 8], "activation_fn": torch.nn.ReLU}},
            "relu",
            "clip",
        ),
        (A2C, {}, "tanh", "clip"),
        (SAC, {}, "relu", "tanh-unscale"),
        (TD3, {}, "relu", "tanh-unscale"),
    ],
    ids=["ppo", "ppo-relu-3-layers", "a2c", "sac", "td3"],
)
def test_sb3_mlp_algorithms_run_in_rust_within_float32_rounding(tmp_path, algo, kwargs, activation, output):
    env = gym.make("ultraspine/Bend2D-v0")
    model = algo("MlpPolicy", env, seed=0, device="cpu", **kwargs)
    path = tmp_path / f"{algo.__name__.lower()}_bend2d.zip"
    model.save(path)
    policy = SB3Policy(path)
    assert policy.inference == "rust", policy.fallback_reason
    assert policy.native.activation == activation and policy.native.output == output
    assert exported_path(path).is_file()
    obs = _observations(env)
    rust = policy.act(obs)
    torch_ = np.stack([policy.torch_act(o) for o in obs])
    assert rust.dtype == np.float32
    assert np.abs(rust.astype(np.float64) - torch_).max() < FLOAT32_ROUNDING
    assert env.action_space.contains(rust[0])
    # One observation gives the batch's row, bit for bit (no batched-kernel rounding).
    np.testing.assert_array_equal(policy.act(obs[5]), rust[5])


def test_a_network_outside_the_rust_path_falls_back_to_torch_and_says_why(tmp_path, capsys):
    env = gym.make("ultraspine/Bend2D-v0")
    path = tmp_path / "ppo_sde.zip"
    PPO("MlpPolicy", env, use_sde=True, seed=0, device="cpu").save(path)
    policy = SB3Policy(path)
    assert policy.inference == "torch" and policy.native is None
    assert "action distribution" in policy.fallback_reason
    assert np.isfinite(policy.act(_observations(env, 1)[0])).all()
    with pytest.raises(UnsupportedArchitecture, match="action distribution"):
        SB3Policy(path, inference="rust")
    # The benchmark records which path ran and why.
    r = resolve(f"sb3:{path}", "bend2d")
    assert r.info["inference"] == "torch" and "action distribution" in r.info["inference_fallback_reason"]
    assert (
        main(
            [
                "bench",
                "--task",
                "bend2d",
                "--policy",
                f"sb3:{path}",
                "--inference",
                "rust",
                "--out",
                str(tmp_path / "out"),
                "--no-progress",
            ]
        )
        == 2
    )
    assert "action distribution" in capsys.readouterr().err


def test_the_benchmark_json_says_which_inference_path_ran(tmp_path):
    spec = f"sb3:{PPO_2D}"
    for inference in ("rust", "torch"):
        out = tmp_path / inference
        assert (
            main(
                [
                    "bench",
                    "--task",
                    "bend2d",
                    "--policy",
                    spec,
                    "--steps",
                    "20",
                    "--inference",
                    inference,
                    "--out",
                    str(out),
                    "--no-progress",
                ]
            )
            == 0
        )
        (path,) = (out / "bend2d").glob("*.json")
        r = json.loads(path.read_text())
        assert r["inference"] == inference
        assert r["normalizer"].endswith("vecnormalize.pkl")
        assert ("--inference" in r["command"]) == (inference != "auto")


def test_mlp_policy_refuses_shapes_that_do_not_chain_and_bad_values():
    w0, b0 = np.zeros((8, 6)), np.zeros(8)
    w1, b1 = np.zeros((4, 8)), np.zeros(4)
    lo, hi = -np.ones(4), np.ones(4)
    ok = build([(w0, b0), (w1, b1)], "tanh", "clip", lo, hi)
    assert (ok.observation_dim, ok.action_dim, ok.layer_shapes) == (6, 4, [(6, 8), (8, 4)])
    with pytest.raises(ValueError, match="layer 1 takes 7 inputs, but its input has 8 entries"):
        build([(w0, b0), (np.zeros((4, 7)), b1)], "tanh", "clip", lo, hi)
    with pytest.raises(ValueError, match="layer 0 has 8 outputs but a bias of length 3"):
        build([(w0, np.zeros(3)), (w1, b1)], "tanh", "clip", lo, hi)
    with pytest.raises(ValueError, match="action_low has length 3, expected 4"):
        build([(w0, b0), (w1, b1)], "tanh", "clip", lo[:3], hi)
    with pytest.raises(ValueError, match=r"unknown activation \"gelu\""):
        build([(w0, b0), (w1, b1)], "gelu", "clip", lo, hi)
    with pytest.raises(ValueError, match="observation divisor\\[2\\] must be > 0"):
        build([(w0, b0), (w1, b1)], "tanh", "clip", lo, hi, np.zeros(6), np.array([1, 1, 0, 1, 1, 1.0]))
    bad = w0.copy()
    bad[1, 2] = np.nan
    with pytest.raises(ValueError, match=r"layer 0 weight\[8\] is not finite"):
        build([(bad, b0), (w1, b1)], "tanh", "clip", lo, hi)
    with pytest.raises(ValueError, match="observation has 5 entries, the network takes 6"):
        ok.act(np.zeros(5))
    with pytest.raises(ValueError, match=r"shape \(6,\) or \(batch, 6\)"):
        ok.act(np.zeros((2, 3, 6)))
    # An MlpPolicy of other dimensions is refused by the benchmark's runner before it runs.
    observer = resolve(f"sb3:{PPO_2D}", "bend2d").observer
    with pytest.raises(ValueError, match="takes observations \\(6,\\) and gives actions \\(4,\\)"):
        _core.run_episode("bend2d", ok, observer=observer, steps=1)


def test_a_rust_policy_pickles_with_its_weights_and_acts_the_same():
    """Ray sends policies to its workers by pickling them."""
    import pickle

    policy = SB3Policy(PPO_2D)
    copy = pickle.loads(pickle.dumps(policy.native))
    obs = _observations(gym.make("ultraspine/Bend2D-v0"), 16)
    np.testing.assert_array_equal(copy.act(obs), policy.act(obs))
    assert (copy.name, copy.layer_shapes, copy.output) == (policy.native.name, policy.native.layer_shapes, "clip")


ZOO_CONFIG = """!!python/object/apply:collections.OrderedDict
- - - n_envs
    - 8
  - - normalize
    - true
  - - policy
    - MlpPolicy
"""


def _zoo_run(tmp_path, with_normalizer=True):
    """A model in RL Baselines3 Zoo's layout: <run>/<env>.zip, <run>/<env>/config.yml and
    <run>/<env>/vecnormalize.pkl."""
    run = tmp_path / "logs" / "ppo" / "ultraspine-Bend2D-v0_1"
    sub = run / "ultraspine-Bend2D-v0"
    sub.mkdir(parents=True)
    model = run / "ultraspine-Bend2D-v0.zip"
    shutil.copy(PPO_2D, model)
    (sub / "config.yml").write_text(ZOO_CONFIG)
    if with_normalizer:
        shutil.copy(PPO_2D.parent / "vecnormalize.pkl", sub / "vecnormalize.pkl")
    return model, sub


def test_a_zoo_layout_model_is_evaluated_with_its_normaliser_in_the_subfolder(tmp_path):
    """The normaliser in <run>/<env>/ is found and used: the copied shipped model scores
    exactly the shipped (ultraspine train / make policy-results) evaluation."""
    from ultraspine.evaluation import evaluate

    model, sub = _zoo_run(tmp_path)
    policy = SB3Policy(model)
    assert policy.normalizer_path == sub / "vecnormalize.pkl"
    shipped = json.loads((PPO_2D.parent / "result.json").read_text())["policy"]
    assert evaluate(f"sb3:{model}", "bend2d") == shipped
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
                "5",
                "--out",
                str(out),
                "--no-progress",
            ]
        )
        == 0
    )
    r = json.loads((out / "bend2d" / "sb3-ultraspine-Bend2D-v0.json").read_text())
    assert r["normalizer"] == str(sub / "vecnormalize.pkl")


def test_a_model_whose_normaliser_is_missing_is_refused_and_an_explicit_one_is_taken(tmp_path, capsys):
    from ultraspine.policies import MissingNormalizerError

    model, sub = _zoo_run(tmp_path, with_normalizer=False)
    with pytest.raises(MissingNormalizerError, match="trained with observation normalisation"):
        SB3Policy(model)
    assert (
        main(["bench", "--task", "bend2d", "--policy", f"sb3:{model}", "--out", str(tmp_path / "o"), "--no-progress"])
        == 2
    )
    assert "config.yml: normalize" in capsys.readouterr().err
    stats = PPO_2D.parent / "vecnormalize.pkl"
    explicit = SB3Policy(model, normalizer=stats)
    assert explicit.normalizer_path == stats
    assert (
        main(
            [
                "bench",
                "--task",
                "bend2d",
                "--policy",
                f"sb3:{model}@{stats}",
                "--steps",
                "3",
                "--out",
                str(tmp_path / "o"),
                "--no-progress",
            ]
        )
        == 0
    )
    with pytest.raises(MissingNormalizerError, match="no normaliser"):
        SB3Policy(model, normalizer=tmp_path / "nothing.pkl")
    # A Zoo run that did not normalise needs none.
    (sub / "config.yml").write_text(ZOO_CONFIG.replace("    - true", "    - false"))
    assert SB3Policy(model).normalizer_path is None
