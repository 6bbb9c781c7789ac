"""The native vector environment and the stable-baselines3 adapter."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env import DummyVecEnv
from ultraspine.envs import BendVectorEnv
from ultraspine.envs.vector import INFO_KEYS
from ultraspine.sb3 import SB3VecEnv

N = 3
LIMIT = 25


def test_make_vec_returns_native_env(env_id):
    venv = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point")
    assert isinstance(venv, BendVectorEnv)
    assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert venv.max_episode_steps == 600
    obs, _ = venv.reset(seed=0)
    assert obs.shape == (N,) + venv.single_observation_space.shape and obs.dtype == np.float32
    assert venv.observation_space.contains(obs)


# The batch steps its sub-environments' spines four at a time in SIMD lanes (env/src/batch.rs):
# 3 is one padded group; "split" is enough sub-environments for two runs on two threads (2D
# 150 = 37 groups and 2 left, 3D 11 = 2 groups and 3 left), each lane equal to a single env.
@pytest.mark.parametrize("kwargs", [{}, {"noise": True, "reset_noise_scale": 1e-3}])
@pytest.mark.parametrize(("num_envs", "num_threads"), [(N, None), ("split", 1), ("split", 2)])
def test_vector_equals_sequential_envs_step_for_step(env_id, kwargs, num_envs, num_threads):
    if num_envs == "split":
        num_envs = 150 if "2D" in env_id else 11
    venv = gym.make_vec(env_id, num_envs=num_envs, max_episode_steps=LIMIT, num_threads=num_threads, **kwargs)
    envs = [gym.make(env_id, max_episode_steps=LIMIT, **kwargs) for _ in range(num_envs)]
    obs, _ = venv.reset(seed=5)
    single = [e.reset(seed=5 + i)[0] for i, e in enumerate(envs)]
    assert np.array_equal(obs, np.stack(single))
    rng = np.random.default_rng(0)
    pending = [False] * num_envs
    resets = 0
    for _ in range(2 * LIMIT + 7):
        actions = rng.uniform(-1.2, 1.2, size=venv.action_space.shape).astype(np.float32)
        obs, rewards, term, trunc, infos = venv.step(actions)
        for i, e in enumerate(envs):
            if pending[i]:  # NEXT_STEP: this step resets sub-env i
                o, _ = e.reset()
                r, t, tr = 0.0, False, False
                assert not infos["_reward_position"][i]
            else:
                o, r, t, tr, info = e.step(actions[i])
                assert infos["reward_angle"][i] == info["reward_angle"]
                assert infos["clipped_actions"][i] == info["clipped_actions"]
            assert obs[i].tobytes() == o.tobytes()
            assert rewards[i] == r and term[i] == t and trunc[i] == tr
            pending[i] = t or tr
            resets += pending[i]
    assert resets >= 2 * num_envs


# Enough sub-environments that the batch is split into several runs (env/src/batch.rs sizes a
# run by the work per environment: at least 73 in 2D, 5 in 3D n = 3), noise on, actions wide
# enough to clip and terminate, and a time limit: every per-environment path runs on threads.
@pytest.mark.parametrize(("env_id", "num_envs"), [("ultraspine/Bend2D-v0", 320), ("ultraspine/Bend3D-v0", 12)])
def test_batch_result_does_not_depend_on_the_thread_count(env_id, num_envs):
    kwargs = {"noise": True, "reset_noise_scale": 1e-3}
    runs = {}
    for threads in (1, 2, 3, None):
        venv = gym.make_vec(env_id, num_envs=num_envs, max_episode_steps=LIMIT, num_threads=threads, **kwargs)
        assert venv.unwrapped._batch.num_threads == threads
        rng = np.random.default_rng(0)
        obs, _ = venv.reset(seed=11)
        out = [obs.tobytes()]
        for _ in range(LIMIT + 5):
            actions = rng.uniform(-1.5, 1.5, size=venv.action_space.shape).astype(np.float32)
            obs, rewards, term, trunc, infos = venv.step(actions)
            out += [obs.tobytes(), rewards.tobytes(), term.tobytes(), trunc.tobytes()]
            out += [infos[k].tobytes() for k in INFO_KEYS]
        runs[threads] = out
        venv.close()
    assert runs[2] == runs[1] and runs[3] == runs[1] and runs[None] == runs[1]


def test_num_threads_is_checked_and_pickled():
    import pickle

    for bad in (0, -2):
        with pytest.raises(ValueError, match="num_threads must be at least 1"):
            gym.make_vec("ultraspine/Bend2D-v0", num_envs=2, num_threads=bad)
    venv = gym.make_vec("ultraspine/Bend2D-v0", num_envs=2, num_threads=2)
    assert pickle.loads(pickle.dumps(venv)).unwrapped._batch.num_threads == 2


def test_reset_mask_and_seed_list():
    venv = gym.make_vec("ultraspine/Bend2D-v0", num_envs=4)
    obs0, _ = venv.reset(seed=[1, 2, 3, 4])
    for _ in range(5):
        obs, *_ = venv.step(np.full((4, 4), 0.5, dtype=np.float32))
    mask = np.array([True, False, True, False])
    obs2, _ = venv.reset(options={"reset_mask": mask})
    assert np.array_equal(obs2[mask], obs0[mask])
    assert np.array_equal(obs2[~mask], obs[~mask])
    with pytest.raises(ValueError):
        venv.reset(options={"reset_mask": np.zeros(4, dtype=bool)})
    bad = np.zeros((4, 4), dtype=np.float32)
    bad[2, 3] = np.nan
    with pytest.raises(ValueError, match=r"action\[2, 3\]"):
        venv.step(bad)


def test_sb3_adapter_equals_dummy_vec_env(env_id):
    venv = SB3VecEnv(gym.make_vec(env_id, num_envs=N, max_episode_steps=LIMIT))
    dummy = DummyVecEnv([lambda: gym.make(env_id, max_episode_steps=LIMIT) for _ in range(N)])
    venv.seed(3)
    dummy.seed(3)
    assert np.array_equal(venv.reset(), dummy.reset())
    rng = np.random.default_rng(1)
    dones_seen = 0
    for _ in range(2 * LIMIT + 3):
        a = rng.uniform(-1, 1, size=(N,) + venv.action_space.shape).astype(np.float32)
        o1, r1, d1, i1 = venv.step(a)
        o2, r2, d2, i2 = dummy.step(a)
        assert np.array_equal(o1, o2) and np.array_equal(r1, r2) and np.array_equal(d1, d2)
        for x, y in zip(i1, i2):
            if "terminal_observation" in y:
                dones_seen += 1
                assert np.array_equal(x["terminal_observation"], y["terminal_observation"])
                assert x["TimeLimit.truncated"] == y["TimeLimit.truncated"]
            assert x["reward_position"] == y["reward_position"]
    assert dones_seen >= N


def test_vector_env_pickles():
    import pickle

    venv = gym.make_vec("ultraspine/Bend2D-v0", num_envs=2)
    venv.reset(seed=0)
    venv.step(np.zeros((2, 4), dtype=np.float32))
    clone = pickle.loads(pickle.dumps(venv))
    a = np.full((2, 4), 0.2, dtype=np.float32)
    assert np.array_equal(venv.step(a)[0], clone.step(a)[0])


@pytest.mark.slow
def test_sb3_subproc_vec_env():
    from stable_baselines3.common.vec_env import SubprocVecEnv

    # A forkserver child has not imported ultraspine: the "module:" prefix makes gym.make do it.
    fns = [lambda: gym.make("ultraspine:ultraspine/Bend2D-v0") for _ in range(2)]
    sub = SubprocVecEnv(fns)
    dummy = DummyVecEnv(fns)
    sub.seed(0)
    dummy.seed(0)
    assert np.array_equal(sub.reset(), dummy.reset())
    a = np.full((2, 4), 0.1, dtype=np.float32)
    assert np.array_equal(sub.step(a)[0], dummy.step(a)[0])
    sub.close()
