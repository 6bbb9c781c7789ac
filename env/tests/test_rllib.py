"""Training on Ray (``ultraspine train --backend rllib``) and :class:`ultraspine.rllib.RLlibPolicy`,
against a real local Ray instance started here (2 CPUs, no dashboard) and shut down at the end;
the environments round-tripped through Ray's object store and remote tasks."""

import json
import os
import socket
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
from env_helpers import optional  # noqa: E402

pytestmark = pytest.mark.slow

ray = optional("ray", reason="Ray is not installed (pip install ultraspine[ray]); CI installs requirements/ray.txt")
optional("ray.rllib", reason="RLlib cannot be imported (pip install ultraspine[ray])")

from ultraspine.cli import main  # noqa: E402
from ultraspine.rllib import RayUnavailableError, RLlibPolicy, checkpoint_dir, require_ray  # noqa: E402

IDS = ["ultraspine/Bend2D-v0", "ultraspine/Bend3D-v0"]


@pytest.fixture(scope="module")
def local_ray():
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    started = not ray.is_initialized()
    if started:
        # A small object store: enough here, and it never exceeds a small /dev/shm's fallback
        # threshold (Ray refuses a store above 10 GB outside /dev/shm).
        ray.init(num_cpus=2, include_dashboard=False, object_store_memory=256 * 2**20)
    yield ray
    if started:
        ray.shutdown()


def _train(out, task, timesteps, n_envs, env_runners=2):
    return main(
        [
            "train",
            "--backend",
            "rllib",
            "--task",
            task,
            "--timesteps",
            str(timesteps),
            "--env-runners",
            str(env_runners),
            "--n-envs",
            str(n_envs),
            "--seed",
            "0",
            "--out",
            str(out),
            "--no-progress-bar",
            "--no-eval",
        ]
    )


@pytest.fixture(scope="module")
def trained(local_ray, tmp_path_factory):
    """A short real PPO run on Bend2D: 2 env runners x 2 native envs, 4000 steps."""
    out = tmp_path_factory.mktemp("rllib") / "bend2d"
    assert _train(out, "bend2d", 4000, 2) == 0
    return out


def test_train_writes_checkpoint_and_result(trained, local_ray):
    result = json.loads((trained / "result.json").read_text())
    assert result["backend"] == "rllib" and result["algo"] == "ppo" and result["task"] == "bend2d"
    assert result["env_runners"] == 2 and result["n_envs"] == 2
    assert result["timesteps_sampled"] >= 4000 and result["iterations"] >= 1
    assert result["versions"]["ray"] == ray.__version__
    assert checkpoint_dir(trained) == trained / "checkpoint"
    assert (trained / "checkpoint" / "learner_group" / "learner" / "rl_module" / "default_policy").is_dir()
    assert (trained / "checkpoint" / "env_runner" / "env_to_module_connector" / "MeanStdFilter").is_dir()
    rows = (trained / "progress.csv").read_text().splitlines()
    assert rows[0].startswith("iteration,env_steps") and len(rows) == result["iterations"] + 1
    assert (trained / "learning_curve.png").stat().st_size > 0
    # The CLI joined the test's Ray instance and left it running.
    assert local_ray.is_initialized()


def test_policy_runs_a_whole_episode(trained):
    policy = RLlibPolicy(trained)
    assert policy.name == f"rllib:{trained}"
    assert RLlibPolicy(trained / "checkpoint").checkpoint == policy.checkpoint
    env = gym.make("ultraspine/Bend2D-v0")
    assert policy.action_space == env.action_space
    assert policy.observation_space == env.observation_space
    obs, _ = env.reset(seed=0)
    policy.reset(0)
    observations, actions, done, steps = [], [], False, 0
    while not done:
        a = policy.act(obs)
        assert a.shape == (4,) and a.dtype == np.float32
        assert np.isfinite(a).all() and env.action_space.contains(a)
        observations.append(obs)
        actions.append(a)
        obs, _, term, trunc, info = env.step(a)
        assert info["clipped_actions"] == 0
        done, steps = term or trunc, steps + 1
    assert steps == 600 or term
    # Deterministic; a batch gives the rows of single calls (up to the rounding of a batched
    # matrix product).
    np.testing.assert_array_equal(policy.act(observations[3]), actions[3])
    batch = policy.act(np.stack(observations))
    assert batch.shape == (len(actions), 4)
    np.testing.assert_allclose(batch, np.stack(actions), rtol=0, atol=1e-6)


def test_policy_acts_as_rllibs_own_inference_path(trained):
    """RLlibPolicy == RLlib's env-to-module pipeline (its MeanStdFilter frozen), the module's
    forward_inference and RLlib's module-to-env pipeline (explore=False), bit for bit."""
    import torch
    from ray.rllib.connectors.connector_pipeline_v2 import ConnectorPipelineV2
    from ray.rllib.connectors.env_to_module import MeanStdFilter
    from ray.rllib.core import Columns
    from ray.rllib.core.rl_module.rl_module import RLModule
    from ray.rllib.env.single_agent_episode import SingleAgentEpisode

    ckpt = trained / "checkpoint"
    env_to_module = ConnectorPipelineV2.from_checkpoint(ckpt / "env_runner" / "env_to_module_connector")
    frozen = MeanStdFilter(update_stats=False)
    frozen.input_action_space = env_to_module.input_action_space
    frozen.input_observation_space = env_to_module.input_observation_space
    frozen.restore_from_path(ckpt / "env_runner" / "env_to_module_connector" / "MeanStdFilter")
    env_to_module.remove("MeanStdFilter")
    env_to_module.prepend(frozen)
    module_to_env = ConnectorPipelineV2.from_checkpoint(ckpt / "env_runner" / "module_to_env_connector")
    module = RLModule.from_checkpoint(ckpt / "learner_group" / "learner" / "rl_module" / "default_policy")
    policy = RLlibPolicy(trained, inference="torch")
    assert policy.inference == "torch" and policy.native is None

    env = gym.make("ultraspine/Bend2D-v0")
    obs, _ = env.reset(seed=0)
    episode = SingleAgentEpisode(
        observations=[obs], observation_space=env.observation_space, action_space=env.action_space
    )
    for _ in range(60):
        shared: dict = {}
        batch = env_to_module(rl_module=module, batch={}, episodes=[episode], explore=False, shared_data=shared)
        with torch.no_grad():
            out = module.forward_inference(batch)
        out = module_to_env(rl_module=module, batch=out, episodes=[episode], explore=False, shared_data=shared)
        expected = np.asarray(out[Columns.ACTIONS_FOR_ENV])[0]
        got = policy.act(obs)
        np.testing.assert_array_equal(got, expected)
        obs, r, term, trunc, _ = env.step(got)
        episode.add_env_step(obs, np.asarray(out[Columns.ACTIONS])[0], r, terminated=term, truncated=trunc)
        if term or trunc:
            break


def test_policy_head_initialised_on_learner_and_env_runners(local_ray):
    """The sb3-like start (std e^-1, mean near the middle of the box) reaches the env runners
    before the first sample (RLlib's default weight sync is fire-and-forget)."""
    from ultraspine.rllib import RLLIB_PPO_DEFAULTS, build_config

    algo = build_config("bend2d", env_runners=1, envs_per_runner=1, train_batch_size=64).build_algo()
    try:

        def head(module):
            pi = module.pi
            return pi.log_std.detach().numpy().copy(), float(pi.net.mlp[-1].weight.detach().abs().max())

        learner = [
            r.get()
            for r in algo.learner_group.foreach_learner(lambda learner_: head(learner_.module["default_policy"]))
        ][0]
        (runner,) = algo.env_runner_group.foreach_env_runner(lambda er: head(er.module), local_env_runner=False)
        for log_std, weight in (learner, runner):
            np.testing.assert_array_equal(log_std, np.full(4, RLLIB_PPO_DEFAULTS["log_std_init"], np.float32))
            assert weight < 0.01
        assert learner[1] == runner[1]
    finally:
        algo.stop()


def test_train_bend3d_short_run(local_ray, tmp_path):
    # Sampling on the local env runner: the remote runners are `trained`'s subject, and two
    # more runner processes (each importing torch and Ray) were most of this test's time.
    out = tmp_path / "bend3d"
    assert _train(out, "bend3d", 800, 1, env_runners=0) == 0
    policy = RLlibPolicy(out)
    env = gym.make("ultraspine/Bend3D-v0")
    obs, _ = env.reset(seed=0)
    for _ in range(20):
        a = policy.act(obs)
        assert a.shape == env.action_space.shape and env.action_space.contains(a)
        obs, _, term, _, _ = env.step(a)
        assert not term


def test_policy_missing_path(tmp_path):
    with pytest.raises(FileNotFoundError, match="does not exist"):
        RLlibPolicy(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(FileNotFoundError, match="not an RLlib algorithm checkpoint"):
        RLlibPolicy(tmp_path / "empty")


def test_clear_error_without_ray(monkeypatch, trained, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "ray", None)
    with pytest.raises(RayUnavailableError, match=r"pip install ultraspine\[ray\]"):
        require_ray()
    with pytest.raises(RayUnavailableError, match=r"pip install ultraspine\[ray\]"):
        RLlibPolicy(trained)
    assert (
        main(["train", "--backend", "rllib", "--timesteps", "100", "--out", str(tmp_path / "x"), "--no-progress-bar"])
        == 2
    )
    assert "pip install ultraspine[ray]" in capsys.readouterr().err


def test_clear_error_for_unreachable_cluster(tmp_path):
    with socket.socket() as s:  # a port nothing listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "ultraspine.cli",
            "train",
            "--backend",
            "rllib",
            "--ray-address",
            f"127.0.0.1:{port}",
            "--timesteps",
            "100",
            "--out",
            str(tmp_path / "x"),
            "--no-progress-bar",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert f"cannot reach the Ray cluster at 127.0.0.1:{port}" in proc.stderr


# --- the environments in Ray workers -------------------------------------------------------


def _step_all(env, actions):
    """Step an environment (single or vector) through ``actions``; the trajectory as bytes."""
    out = []
    for a in actions:
        obs, r, term, trunc, info = env.step(a)
        out.append(
            (
                obs.tobytes(),
                np.asarray(r).tobytes(),
                np.asarray(term).tobytes(),
                np.asarray(trunc).tobytes(),
                np.asarray(info["top_position_error"]).tobytes(),
            )
        )
    return out


_step_remote = ray.remote(_step_all)
# The workers cannot import this test module: ship its functions by value.
ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])


@ray.remote
def _fresh_rollout(env_id, seed, actions, **kwargs):
    """A rollout of an environment made inside the worker (``module:id`` registration)."""
    env = gym.make(f"ultraspine:{env_id}", **kwargs)
    obs, _ = env.reset(seed=seed)
    return [obs.tobytes()] + [env.step(a)[0].tobytes() for a in actions]


@ray.remote
def _acts(policy, observations):
    return [policy.act(o) for o in observations]


def test_policy_travels_to_a_worker(trained, local_ray):
    """The policy pickles with its weights and filter (no checkpoint path needed on the worker)."""
    policy = RLlibPolicy(trained)
    env = gym.make("ultraspine/Bend2D-v0")
    env.observation_space.seed(0)
    observations = [env.observation_space.sample() for _ in range(10)]
    remote = ray.get(_acts.remote(ray.put(policy), observations))
    for a, b in zip(remote, [policy.act(o) for o in observations]):
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("env_id", IDS)
def test_env_round_trips_through_ray(local_ray, env_id):
    env = gym.make(env_id, noise=True)  # the seeded noise stream must travel too
    env.action_space.seed(7)
    obs, _ = env.reset(seed=3)
    for _ in range(5):
        env.step(env.action_space.sample())
    ref = ray.put(env)  # a snapshot: spine, clock, noise stream, step index, previous action
    actions = [env.action_space.sample() for _ in range(40)]
    remote = ray.get([_step_remote.remote(ref, actions) for _ in range(2)])
    local = _step_all(env, actions)
    assert remote[0] == local and remote[1] == local


@pytest.mark.parametrize("env_id", IDS)
def test_vector_env_round_trips_through_ray(local_ray, env_id):
    venv = gym.make_vec(env_id, num_envs=3, noise=True)
    venv.action_space.seed(5)
    venv.reset(seed=11)
    for _ in range(4):
        venv.step(venv.action_space.sample())
    ref = ray.put(venv)
    actions = [venv.action_space.sample() for _ in range(30)]
    remote = ray.get(_step_remote.remote(ref, actions))
    assert remote == _step_all(venv, actions)


@pytest.mark.parametrize("env_id", IDS)
def test_env_made_in_a_worker_matches_local(local_ray, env_id):
    env = gym.make(env_id, noise=True)
    env.action_space.seed(1)
    actions = [env.action_space.sample() for _ in range(30)]
    obs, _ = env.reset(seed=9)
    local = [obs.tobytes()] + [env.step(a)[0].tobytes() for a in actions]
    remote = ray.get([_fresh_rollout.remote(env_id, 9, actions, noise=True) for _ in range(2)])
    assert remote == [local, local]


def test_default_module_is_evaluated_in_rust_within_float32_rounding_of_torch(trained):
    """The default PPO RLModule (tanh MLP encoder, linear pi head, diagonal Gaussian) and its
    MeanStdFilter run on the Rust path; its actions agree with RLlib's torch path to float32
    rounding (the torch path computes the filter and the network in float32, ~6e-8 relative
    per operation; the largest difference measured over these observations is below 1e-6)."""
    policy = RLlibPolicy(trained)
    assert policy.inference == "rust" and policy.fallback_reason is None
    env = gym.make("ultraspine/Bend2D-v0")
    rng = np.random.default_rng(0)
    obs, _ = env.reset(seed=0)
    observations = [obs]
    for _ in range(50):
        obs, *_ = env.step(rng.uniform(-1, 1, 4).astype(np.float32))
        observations.append(obs)
    batch = np.stack(observations)
    np.testing.assert_allclose(policy.act(batch), policy.torch_act(batch), rtol=0, atol=1e-5)
    with pytest.raises(ValueError, match="inference must be one of"):
        RLlibPolicy(trained, inference="onnx")


def test_checkpoint_is_benchmarked(trained, tmp_path):
    """`ultraspine bench --policy rllib:DIR`: the checkpoint runs through the benchmark's loop,
    visiting the states it visits in the Gymnasium environment, bit for bit."""
    from ultraspine.bench import REQUIRED_KEYS, slug

    spec = f"rllib:{trained}"
    assert (
        main(
            [
                "bench",
                "--task",
                "bend2d",
                "--policy",
                spec,
                "--policy",
                "feedforward",
                "--steps",
                "100",
                "--out",
                str(tmp_path),
                "--no-progress",
            ]
        )
        == 0
    )
    r = json.loads((tmp_path / "bend2d" / f"{slug(spec)}.json").read_text())
    assert r["status"] == "ok" and r["policy"] == spec and r["steps"] == 100
    assert r["inference"] == "rust"
    for key in REQUIRED_KEYS:
        assert key in r
    assert np.isfinite(r["top_rms_position_error_m"]) and np.isfinite(r["mean_act_time_s"])
    states = np.load(tmp_path / "bend2d" / r["trajectories"])["states"][0]
    env = gym.make("ultraspine/Bend2D-v0")
    policy = RLlibPolicy(trained)
    obs, _ = env.reset(seed=0)
    visited = [env.unwrapped.state]
    for _ in range(100):
        obs, *_ = env.step(policy.act(obs))
        visited.append(env.unwrapped.state)
    np.testing.assert_array_equal(np.array(visited), states)
    assert f"`{spec}`" in (tmp_path / "report.md").read_text()
    # A checkpoint of the 2D task does not fit the 3D one.
    assert main(["bench", "--task", "bend3d", "--policy", spec, "--out", str(tmp_path), "--no-progress"]) == 2
