"""Frames and videos a person can read: a playable frame rate, the legend, time and error
drawn on every frame, the optional inset of the top vertebra."""

from __future__ import annotations

import json
import warnings

import gymnasium as gym
import imageio_ffmpeg
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.wrappers import RecordVideo
from ultraspine import _core

DEFAULTS = json.loads(_core.ENV_DEFAULTS)
#: The colours of the text and of the ends of the tension scale (env/src/render.rs).
TEXT = (20, 20, 20)
SLACK = (40, 60, 255)
TAUT = (255, 60, 0)
BORDER = (120, 120, 120)


def frames_after(env_id: str, steps: list[int], feedforward: bool = True, **kwargs) -> list[np.ndarray]:
    """rgb_array frames after each of ``steps`` control steps of one episode, under the
    feedforward policy (the reference inputs) or, if not ``feedforward``, the mid-range input."""
    env = gym.make(env_id, render_mode="rgb_array", **kwargs)
    env.reset(seed=0)
    ref = env.unwrapped.reference_inputs()
    frames, k = [], 0
    for target in steps:
        while k < target:
            mid = np.zeros(env.action_space.shape, np.float32)
            env.step(env.unwrapped.rest_lengths_to_action(ref[k]) if feedforward else mid)
            k += 1
        frames.append(env.render())
    return frames


def has(region: np.ndarray, colour: tuple[int, int, int]) -> bool:
    return bool(np.all(region == colour, axis=-1).any())


def test_the_default_frame_rate_is_a_video_rate_not_the_control_rate(env_id):
    assert DEFAULTS["render_fps"] == 30
    for kwargs in ({}, {"timing": "paper"}):
        env = gym.make(env_id, **kwargs).unwrapped
        assert env.metadata["render_fps"] == 30, kwargs
    assert gym.make(env_id, render_fps=60).unwrapped.metadata["render_fps"] == 60
    venv = gym.make_vec(env_id, num_envs=2, render_fps=24)
    assert venv.metadata["render_fps"] == 24


@pytest.mark.parametrize(
    ("value", "error", "message"),
    [
        (0, ValueError, "render_fps: must be 1 to 240"),
        (1000, ValueError, "render_fps: must be 1 to 240"),
        (-1, ValueError, "render_fps: invalid value"),
        (29.97, TypeError, "render_fps: invalid type: floating point"),
        ("30", TypeError, "render_fps: invalid type: string"),
    ],
)
def test_a_bad_render_fps_is_refused_naming_it(env_id, value, error, message):
    with pytest.raises(error, match=message):
        gym.make(env_id, render_fps=value)


def test_render_inset_must_be_a_bool(env_id):
    with pytest.raises(TypeError, match="render_inset: invalid type"):
        gym.make(env_id, render_inset=1)


@pytest.mark.parametrize(
    ("env_id", "kwargs", "steps"),
    [
        ("ultraspine/Bend2D-v0", {}, 45),
        # The paper timings: 1 ms (3D) and 10 µs (2D) control periods, 1000 and 100 000 fps
        # when the frame rate was the control rate.
        ("ultraspine/Bend3D-v0", {"timing": "paper"}, 79),
        ("ultraspine/Bend2D-v0", {"timing": "paper"}, 30),
    ],
)
def test_a_recorded_video_plays_at_the_frame_rate_with_a_frame_per_step(tmp_path, env_id, kwargs, steps):
    env = gym.make(env_id, render_mode="rgb_array", width=160, height=160, max_episode_steps=steps, **kwargs)
    env = RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda e: True)
    env.reset(seed=0)
    ref = env.unwrapped.reference_inputs()
    taken, done = 0, False
    while not done:
        action = env.unwrapped.rest_lengths_to_action(ref[taken])
        _, _, term, trunc, _ = env.step(action)
        taken += 1
        done = term or trunc
    # The reset frame and one per step.
    assert len(env.recorded_frames) == taken + 1
    env.close()
    assert taken == steps and trunc
    (video,) = (tmp_path / "videos").glob("*.mp4")
    reader = imageio_ffmpeg.read_frames(str(video))
    meta = next(reader)
    frames = sum(1 for _ in reader)
    assert meta["fps"] == 30
    assert meta["size"] == (160, 160)
    # moviepy writes the frames at k/30 s below the clip's duration (taken + 1)/30 s, and its
    # rounding drops the last one for some counts (31 frames give 30).
    assert frames in (taken, taken + 1)
    assert meta["duration"] == pytest.approx((taken + 1) / 30, abs=0.05)


@pytest.mark.parametrize(("width", "height"), [(480, 480), (320, 240), (160, 160), (900, 700)])
def test_the_frame_keeps_its_shape_with_and_without_the_inset(env_id, width, height):
    for inset in (True, False):
        (frame,) = frames_after(env_id, [3], width=width, height=height, render_inset=inset)
        assert frame.shape == (height, width, 3) and frame.dtype == np.uint8


def test_legend_time_and_error_are_drawn(env_id):
    (frame,) = frames_after(env_id, [50])
    status = frame[:30, :160]
    legend = frame[:40, -100:]
    assert has(status, TEXT)
    assert has(legend, TEXT) and has(legend, SLACK) and has(legend, TAUT)
    # The colour bar runs from slack blue to taut red, left to right, in one row.
    bar_row = legend[np.all(legend == SLACK, axis=-1).any(axis=1)][0]
    assert np.flatnonzero(np.all(bar_row == SLACK, axis=-1))[0] < np.flatnonzero(np.all(bar_row == TAUT, axis=-1))[0]


def test_the_time_and_error_text_change_as_the_episode_runs(env_id):
    first, later = frames_after(env_id, [0, 10], feedforward=False)
    time_line = (slice(4, 12), slice(4, 120))
    error_line = (slice(14, 22), slice(4, 160))
    assert not np.array_equal(first[time_line], later[time_line])
    assert not np.array_equal(first[error_line], later[error_line])


def test_the_inset_appears_only_when_enabled_in_one_square_under_the_legend(env_id):
    (on,) = frames_after(env_id, [200], render_inset=True)
    (off,) = frames_after(env_id, [200], render_inset=False)
    assert DEFAULTS["render_inset"] is True
    (default,) = frames_after(env_id, [200])
    assert np.array_equal(default, on)
    changed = np.any(on != off, axis=-1)
    rows, cols = np.flatnonzero(changed.any(axis=1)), np.flatnonzero(changed.any(axis=0))
    side = int(480 * 0.26)
    # Every difference lies in one side × side square at the right edge, framed by a border.
    assert rows[-1] - rows[0] + 1 <= side and cols[-1] - cols[0] + 1 <= side
    assert 480 - cols[-1] <= 8 and rows[0] > 30
    box = on[rows[0] : rows[0] + side, cols[-1] - side + 1 : cols[-1] + 1]
    assert np.all(box[0] == BORDER) and np.all(box[:, -1] == BORDER)
    assert has(box, TEXT)
    assert not has(off[rows[0] : rows[0] + side, cols[-1] - side + 1 : cols[-1] + 1], BORDER)


def test_the_raw_render_takes_the_inset_and_defaults_to_the_option():
    task = _core.BendTask("3d")
    assert np.array_equal(task.render(200, 200), task.render(200, 200, DEFAULTS["render_inset"]))
    assert not np.array_equal(task.render(200, 200, True), task.render(200, 200, False))
    with pytest.raises(ValueError, match="frame size"):
        task.render(0, 10)


def test_frames_are_deterministic(env_id):
    a = frames_after(env_id, [0, 30])
    b = frames_after(env_id, [0, 30])
    assert all(np.array_equal(x, y) for x, y in zip(a, b))


def test_gymnasium_check_env_passes_with_rgb_array_rendering_and_no_warnings(env_id):
    env = gym.make(env_id, render_mode="rgb_array", width=120, height=120).unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    assert [str(w.message) for w in caught] == []
