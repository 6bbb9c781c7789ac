"""Seeding, determinism, reward components, bad actions, termination, pickling, simulator."""

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest
import ultraspine
from env_helpers import assert_same, rollout
from gymnasium.utils.env_checker import data_equivalence
from ultraspine import Simulator

REWARD_KEYS = ("reward_position", "reward_angle", "reward_action_rate", "reward_termination")


@pytest.mark.parametrize("kwargs", [{}, {"noise": True}, {"noise": True, "reset_noise_scale": 2e-3}])
def test_same_seed_same_trajectory_bitwise(env_id, kwargs):
    a = rollout(gym.make(env_id, max_episode_steps=40, **kwargs), seed=7, steps=100)
    b = rollout(gym.make(env_id, max_episode_steps=40, **kwargs), seed=7, steps=100)
    assert_same(a, b)


def test_noise_depends_on_seed(env_id):
    a = rollout(gym.make(env_id, noise=True), seed=1, steps=5)
    b = rollout(gym.make(env_id, noise=True), seed=2, steps=5)
    assert a[-1][0].tobytes() != b[-1][0].tobytes()
    c = rollout(gym.make(env_id), seed=1, steps=5)
    d = rollout(gym.make(env_id), seed=2, steps=5)
    assert_same(c, d)  # without noise and reset noise the seed does not matter


def test_reward_is_sum_of_components(env_id):
    env = gym.make(env_id)
    env.reset(seed=0)
    env.action_space.seed(0)
    for _ in range(20):
        _, reward, _, _, info = env.step(env.action_space.sample())
        assert isinstance(reward, float)
        assert reward == sum(info[k] for k in REWARD_KEYS)
        assert info["reward_position"] == -100.0 * info["position_error"]
    reward, parts = env.unwrapped._get_rew()
    assert reward == sum(parts.values())


def test_feedforward_tracks_reference(env_id):
    """The inverse-statics reference input applied open loop stays near the reference."""
    env = gym.make(env_id, action_mode="metres")
    env.reset(seed=0)
    u = env.unwrapped.reference_inputs()
    errors = []
    for k in range(600):
        _, _, term, trunc, info = env.step(u[min(k + 1, len(u) - 1)])
        errors.append(info["top_position_error"])
        assert not term
    assert trunc
    assert np.sqrt(np.mean(np.square(errors))) < 0.02
    assert errors[-1] < 1e-3


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_action_raises_and_leaves_env_unchanged(env_id, bad):
    env = gym.make(env_id, noise=True).unwrapped
    env.reset(seed=3)
    env.step(env.action_space.sample())
    before = pickle.dumps(env._task)
    action = np.zeros(env.action_space.shape, dtype=np.float32)
    action[2] = bad
    with pytest.raises(ValueError, match=r"action\[2\]"):
        env.step(action)
    assert pickle.dumps(env._task) == before
    # and the env goes on exactly as a twin that never saw the bad action
    twin = pickle.loads(pickle.dumps(env))
    ok = np.full(env.action_space.shape, 0.3, dtype=np.float32)
    assert env.step(ok)[0].tobytes() == twin.step(ok)[0].tobytes()


def test_out_of_bounds_action_is_clipped_and_counted(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    twin = copy.deepcopy(env)
    n = env.action_space.shape[0]
    wild = np.full(n, 5.0, dtype=np.float32)
    wild[0] = -7.0
    wild[1] = 0.5
    obs, _, _, _, info = env.step(wild)
    assert info["clipped_actions"] == n - 1 and info["clipped_actions_total"] == n - 1
    clipped = np.clip(wild, -1, 1)
    obs2, _, _, _, info2 = twin.step(clipped)
    assert obs.tobytes() == obs2.tobytes() and info2["clipped_actions"] == 0
    assert obs[-n:].tolist() == clipped.tolist()  # previous action = the clipped action
    env.step(wild)
    assert env._last_info["clipped_actions_total"] == 2 * (n - 1)


def test_wrong_action_shape(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action must have shape \(\d+,\), got \(3,\); the environment is unchanged"):
        env.step(np.zeros(3, dtype=np.float32))
    env.step([0.0] * env.action_space.shape[0])  # lists and float64 are accepted


def test_collision_terminates():
    env = gym.make("ultraspine/Bend2D-v0", action_margin=0.1)
    env.reset(seed=0)
    a = np.array([-1, -1, 1, 1], dtype=np.float32)  # shorten the verticals, lengthen the saddles
    for _ in range(600):
        _, reward, term, trunc, info = env.step(a)
        if term:
            break
    assert term and not trunc
    assert info["termination_reason"] in ("collision", "out_of_bounds")
    assert info["reward_termination"] == -1000.0


def test_pickle_round_trip_mid_episode(env_id):
    env = gym.make(env_id, noise=True)
    env.reset(seed=11)
    env.action_space.seed(0)
    for _ in range(5):
        env.step(env.action_space.sample())
    clone = pickle.loads(pickle.dumps(env))
    deep = copy.deepcopy(env)
    actions = [env.action_space.sample() for _ in range(10)]
    ref = [env.step(a) for a in actions]
    for other in (clone, deep):
        got = [other.step(a) for a in actions]
        assert data_equivalence(ref, got, exact=True)
    # reset without a seed continues each copy's own generator identically
    assert data_equivalence(clone.reset(), deep.reset(), exact=True)


def test_simulator_api():
    sim = Simulator("bend3d", vertebrae=3)
    assert (sim.n_states, sim.n_cables, sim.n_bodies) == (36, 24, 3)
    assert sim.control_period == pytest.approx(1e-3) and sim.episode_steps == 600
    u = sim.initial_rest_lengths()
    x0 = sim.state()
    value, a, b = sim.discrete_jacobian(x0, u, 10)
    assert value.shape == (36,) and a.shape == (36, 36) and b.shape == (36, 24)
    _, ac, bc = sim.continuous_jacobian(x0, u)
    assert np.isfinite(ac).all() and np.isfinite(bc).all()
    rest, tensions = sim.inverse_statics(sim.reference_states()[300])
    assert np.allclose(rest, sim.reference_inputs()[300], atol=1e-6)
    assert tensions.min() >= 5.0 - 1e-6
    sim.step(u)
    assert sim.time == pytest.approx(1e-3)
    assert sim.node_positions().shape == (4, 5, 3)
    assert sim.tensions(u).shape == (24,) and sim.cable_lengths().shape == (24,)
    clone = pickle.loads(pickle.dumps(sim))
    sim.advance(u, 50)
    clone.advance(u, 50)
    assert sim.state().tobytes() == clone.state().tobytes()
    with pytest.raises(ValueError, match="rest length 1"):
        bad = u.copy()
        bad[1] = np.nan
        sim.step(bad)
    with pytest.raises(ValueError, match="state entry 0"):
        x = sim.state()
        x[0] = np.inf
        sim.set_state(x)
    x = sim.state()
    x[4] = np.pi / 2
    with pytest.raises(ValueError):
        sim.set_state(x)
    with pytest.raises(ValueError, match="unknown task"):
        Simulator("bend4d")
    assert issubclass(ultraspine.SimulationError, RuntimeError)


def test_paper_timings_run_their_whole_episode():
    """The 2D paper reference turns at 49 rad/s: the velocity bounds follow it."""
    for kwargs in [{"timing": "paper"}, {"timing": "paper", "variant": "legacy"}]:
        env = gym.make("ultraspine/Bend2D-v0", action_mode="metres", max_episode_steps=399, **kwargs)
        env.reset(seed=0)
        assert env.unwrapped.episode_steps == 399
        u = env.unwrapped.reference_inputs()
        for k in range(399):
            obs, _, term, trunc, info = env.step(u[min(k + 1, len(u) - 1)])
            assert not term, info
            assert env.observation_space.contains(obs)
        assert trunc


def test_reaching_the_euler_singularity_terminates_with_its_reason():
    """A vertebra turned onto |G| = π/2 within one control step: the core refuses the step
    with its typed cause, and the episode ends as `euler_singularity` (not as a non-finite
    state), the state left as it was."""
    env = gym.make("ultraspine/Bend3D-v0", vertebrae=1, action_mode="metres").unwrapped
    x0 = env._initial_state.copy()
    layout_g, layout_g_rate = 4, 10  # the 3D block [x y z T G P ẋ ẏ ż Ṫ Ġ Ṗ]
    # Against the cables' pull, 20 rad/s from 1.2 mrad short of π/2 ends the control step
    # inside the 1e-3 rad margin (19 to 22 rad/s do; slower stops short, faster jumps over).
    x0[layout_g], x0[layout_g_rate] = np.pi / 2 - 1.2e-3, 20.0
    env.reset(seed=0, options={"initial_state": x0})
    before = env.state
    _, reward, terminated, truncated, info = env.step(env.rest_lengths())
    assert terminated and not truncated
    assert info["termination_reason"] == "euler_singularity"
    np.testing.assert_array_equal(env.state, before)
