"""Gymnasium wrappers, rendering, video recording, async vector envs."""

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import NormalizeObservation, RecordEpisodeStatistics, RecordVideo, TimeLimit


def test_record_episode_statistics_and_time_limit(env_id):
    env = RecordEpisodeStatistics(TimeLimit(gym.make(env_id, max_episode_steps=-1), 30))
    env.reset(seed=0)
    total = 0.0
    for _ in range(30):
        _, r, term, trunc, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
        total += r
    assert trunc and not term
    assert info["episode"]["l"] == 30
    assert np.isclose(info["episode"]["r"], total)


def test_normalize_observation(env_id):
    env = NormalizeObservation(gym.make(env_id))
    obs, _ = env.reset(seed=0)
    for _ in range(10):
        obs, *_ = env.step(env.action_space.sample())
    assert obs.dtype == np.float32 and np.isfinite(obs).all()


def test_rgb_array_frames(env_id):
    env = gym.make(env_id, render_mode="rgb_array", width=320, height=240)
    env.reset(seed=0)
    first = env.render()
    assert first.shape == (240, 320, 3) and first.dtype == np.uint8
    colours = np.unique(first.reshape(-1, 3), axis=0)
    assert len(colours) >= 5  # background, vertebrae, nodes, cables, reference path
    for _ in range(100):
        env.step(np.ones(env.action_space.shape, dtype=np.float32))
    assert not np.array_equal(first, env.render())


def test_record_video(tmp_path):
    env = gym.make("ultraspine/Bend2D-v0", render_mode="rgb_array", width=160, height=160, max_episode_steps=30)
    env = RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda e: True, fps=30)
    env.reset(seed=0)
    frames = [env.render()]
    done = False
    while not done:
        _, _, term, trunc, _ = env.step(env.action_space.sample())
        done = term or trunc
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000
    assert frames[0].std() > 10  # a non-blank frame
    from moviepy import VideoFileClip

    with VideoFileClip(str(videos[0])) as clip:
        first, last = clip.get_frame(0), clip.get_frame(clip.duration * 0.9)
        assert first.shape == (160, 160, 3)
        assert first.std() > 10 and last.std() > 10  # the video holds the drawn spine
        assert np.abs(first.astype(float) - frames[0]).mean() < 20  # and it is our frame


def test_vector_record_episode_statistics():
    from gymnasium.wrappers.vector import RecordEpisodeStatistics as VecStats

    venv = VecStats(gym.make_vec("ultraspine/Bend2D-v0", num_envs=2, max_episode_steps=10))
    venv.reset(seed=0)
    seen = False
    for _ in range(12):
        _, _, term, trunc, info = venv.step(np.zeros((2, 4), dtype=np.float32))
        if "episode" in info:
            seen = True
            assert info["episode"]["l"][info["_episode"]].tolist() == [10, 10]
    assert seen


def test_async_vector_env_with_factories():
    venv = gym.vector.AsyncVectorEnv([lambda: gym.make("ultraspine/Bend2D-v0") for _ in range(2)])
    obs, _ = venv.reset(seed=0)
    obs2, *_ = venv.step(np.zeros((2, 4), dtype=np.float32))
    venv.close()
    sync = gym.vector.SyncVectorEnv([lambda: gym.make("ultraspine/Bend2D-v0") for _ in range(2)])
    s_obs, _ = sync.reset(seed=0)
    s_obs2, *_ = sync.step(np.zeros((2, 4), dtype=np.float32))
    assert np.array_equal(obs, s_obs) and np.array_equal(obs2, s_obs2)


def test_human_mode_is_quiet_when_headless(env_id):
    env = gym.make(env_id, render_mode="human")
    env.reset(seed=0)
    env.step(env.action_space.sample())
    assert env.render() is None
    env.close()
    env.close()
