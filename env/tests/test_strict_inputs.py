"""Bad input at the Python boundary gets a clear TypeError or ValueError naming the argument,
never a silent coercion: the environments' kwargs go to Rust as one strictly typed struct
(env/src/options.rs), and `ultraspine bench` refuses flags that would fail every episode before
anything runs."""

import json

import gymnasium as gym
import numpy as np
import pytest
import ultraspine
from ultraspine import _core
from ultraspine.cli import main
from ultraspine.envs._base import DEFAULTS

IDS = ["ultraspine/Bend2D-v0", "ultraspine/Bend3D-v0"]


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        ({"noise": "false"}, TypeError, 'noise: invalid type: string "false", expected a boolean'),
        ({"noise": 1}, TypeError, "noise: invalid type: integer `1`, expected a boolean"),
        ({"reference_lookahead": (1.7,)}, TypeError, "reference_lookahead[0]: invalid type: floating point `1.7`"),
        ({"reference_lookahead": (-1,)}, ValueError, "reference_lookahead[0]: invalid value: integer `-1`"),
        ({"action_mode": "radians"}, TypeError, "action_mode: unknown variant `radians`"),
        ({"timing": "fast"}, TypeError, "timing: unknown variant `fast`, expected `default` or `paper`"),
        ({"variant": "legacy"}, ValueError, "variant: the legacy variant exists with the paper timing only"),
        ({"bogus": 1}, TypeError, "unknown keyword argument `bogus`"),
        ({"action_margin": -1.0}, ValueError, "action_margin"),
        ({"position_weight": float("nan")}, ValueError, "position_weight: must be finite, got nan"),
        ({"reset_noise_scale": float("inf")}, ValueError, "reset_noise_scale: must be finite, got inf"),
        ({"reset_noise_scale": -1.0}, ValueError, "reset_noise_scale: must be finite and >= 0, got -1"),
        ({"angle_weight": object()}, TypeError, "a keyword argument of type object"),
    ],
)
def test_bad_kwargs_are_refused_naming_the_argument(env_id, kwargs, error, message):
    with pytest.raises(error) as e:
        gym.make(env_id, **kwargs)
    assert message in str(e.value)
    with pytest.raises(error) as e:
        gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", **kwargs)
    assert message in str(e.value)


@pytest.mark.parametrize(
    "vertebrae, error, message",
    [
        (2.5, TypeError, "vertebrae: invalid type: floating point `2.5`, expected usize"),
        ("3", TypeError, 'vertebrae: invalid type: string "3", expected usize'),
        (True, TypeError, "vertebrae: invalid type: boolean `true`"),
        (-1, ValueError, "vertebrae: invalid value: integer `-1`, expected usize"),
        (0, ValueError, "vertebrae: the bending task takes 1 to 7 moving vertebrae"),
        (8, ValueError, "vertebrae: the bending task takes 1 to 7 moving vertebrae"),
    ],
)
def test_bad_vertebra_counts_are_refused(vertebrae, error, message):
    with pytest.raises(error) as e:
        gym.make("ultraspine/Bend3D-v0", vertebrae=vertebrae)
    assert message in str(e.value)


def test_numpy_scalars_are_taken_as_the_values_they_hold():
    env = gym.make("ultraspine/Bend3D-v0", vertebrae=np.int64(2), noise=np.bool_(True), action_margin=np.float32(0.03))
    assert env.unwrapped._task.info()["n_bodies"] == 2


def test_the_defaults_are_the_rust_options_defaults():
    rust = json.loads(_core.ENV_DEFAULTS)
    assert rust.pop("vertebrae") == 3
    assert DEFAULTS == rust
    # Defaults given explicitly build the same task as no kwargs.
    a = gym.make("ultraspine/Bend2D-v0").unwrapped
    b = gym.make("ultraspine/Bend2D-v0", **DEFAULTS).unwrapped
    assert a.observation_space == b.observation_space and a.action_space == b.action_space
    assert a.reset(seed=1)[0].tobytes() == b.reset(seed=1)[0].tobytes()


def test_the_largest_documented_vertebra_count_is_feasible_and_the_next_is_not():
    """MAX_TASK_VERTEBRAE is the real limit of the bending task: its inverse statics has a
    solution at every reference sample for 7 vertebrae and none at some sample for 8."""
    assert _core.MAX_TASK_VERTEBRAE == 7
    gym.make("ultraspine/Bend3D-v0", vertebrae=7)
    with pytest.raises(ultraspine.InfeasiblePoseError):
        _core.run_episode("bend3d", "zero-change", vertebrae=8, steps=1)


def _bench(tmp_path, *args):
    return main(
        [
            "bench",
            "--task",
            "bend2d",
            "--policy",
            "zero-change",
            "--steps",
            "2",
            "--no-progress",
            "--out",
            str(tmp_path / "out"),
            *args,
        ]
    )


@pytest.mark.parametrize(
    "args, message",
    [
        (["--task", "bend3d", "--vertebrae", "0"], "--vertebrae must be in 1..=7 for bend3d, got 0"),
        (["--task", "bend3d", "--vertebrae", "11"], "--vertebrae must be in 1..=7 for bend3d, got 11"),
        (["--task", "bend3d", "--vertebrae", "-1"], "--vertebrae must be in 1..=7 for bend3d, got -1"),
        (["--seed", "-1"], "--seed must be in 0..=18446744073709551615"),
        (["--seed", str(2**70)], "--seed must be in 0..=18446744073709551615"),
        (["--param", "stiffness=-1"], "--param: invalid parameter `stiffness`"),
        (["--param", "stiffness=nan"], "--param stiffness: must be finite, got nan"),
        (["--param", "damping=inf"], "--param damping: must be finite, got inf"),
        (["--param", "node_mass=0"], "--param: invalid parameter `node_mass`"),
    ],
)
def test_bench_refuses_bad_flags_before_running_with_exit_2(tmp_path, capsys, args, message):
    # argparse keeps the last --task, so a test's own --task wins over _bench's.
    assert _bench(tmp_path, *args) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert not (tmp_path / "out").exists()


def test_bench_refuses_an_output_path_under_a_file_before_running(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("x")
    for out in (f, f / "sub"):
        assert (
            main(
                [
                    "bench",
                    "--task",
                    "bend2d",
                    "--policy",
                    "zero-change",
                    "--steps",
                    "2",
                    "--no-progress",
                    "--out",
                    str(out),
                ]
            )
            == 2
        )
        assert f"{f} is a file, not a directory" in capsys.readouterr().err


@pytest.mark.parametrize(
    "action, got",
    [(None, "None"), (np.zeros((1, 4)), r"\(1, 4\)"), (np.zeros(3), r"\(3,\)"), ("abc", "array of numbers")],
)
def test_a_single_env_refuses_actions_of_another_shape_unchanged(action, got):
    env = gym.make("ultraspine/Bend2D-v0")
    env.reset(seed=0)
    before = env.unwrapped.state
    with pytest.raises(ValueError, match=got):
        env.step(action)
    np.testing.assert_array_equal(env.unwrapped.state, before)


def test_a_refused_reset_changes_nothing():
    """A bad initial state is refused before any random draw: the next seedless reset is the
    one it would have been without the refused call."""
    a = gym.make("ultraspine/Bend2D-v0", noise=True, reset_noise_scale=1e-3).unwrapped
    b = gym.make("ultraspine/Bend2D-v0", noise=True, reset_noise_scale=1e-3).unwrapped
    a.reset(seed=3)
    b.reset(seed=3)
    with pytest.raises(ValueError, match=r"options\['initial_state'\] must have shape \(6,\), got \(1, 6\)"):
        a.reset(options={"initial_state": np.zeros((1, 6))})
    bad = np.full(6, np.nan)
    with pytest.raises(ValueError):
        a.reset(options={"initial_state": bad})
    np.testing.assert_array_equal(a.reset()[0], b.reset()[0])
    np.testing.assert_array_equal(a.step(np.zeros(4, np.float32))[0], b.step(np.zeros(4, np.float32))[0])


def test_the_native_vector_env_refuses_bad_action_batches_before_any_autoreset():
    env = gym.make_vec("ultraspine/Bend2D-v0", num_envs=8, vectorization_mode="vector_entry_point")
    env.reset(seed=0)
    for bad, got in [(np.zeros(32), r"\(32,\)"), (np.zeros((4, 4)), r"\(4, 4\)"), (None, "None")]:
        with pytest.raises(ValueError, match=rf"actions must have shape \(8, 4\) \(num_envs, action dim\), got {got}"):
            env.step(bad)

    # At an autoreset step a refused batch resets nothing: env 0 is due for its autoreset,
    # env 1 is live and gets a NaN; afterwards the env behaves as its twin that never saw it.
    def make():
        v = gym.make_vec(
            "ultraspine/Bend2D-v0", num_envs=2, vectorization_mode="vector_entry_point", max_episode_steps=2, noise=True
        )
        v.reset(seed=0)
        v.step(np.zeros((2, 4), np.float32))
        v.reset(options={"reset_mask": np.array([False, True])})
        v.step(np.zeros((2, 4), np.float32))  # env 0 truncated now, env 1 not
        return v

    short, twin = make(), make()
    assert short.unwrapped._autoreset.tolist() == [True, False]
    nan = np.zeros((2, 4), np.float32)
    nan[1, 2] = np.nan
    with pytest.raises(ValueError, match=r"action\[1, 2\] is not finite \(nan\); no environment was stepped or reset"):
        short.step(nan)
    assert short.unwrapped._autoreset.tolist() == [True, False]
    ok = np.full((2, 4), 0.1, np.float32)
    np.testing.assert_array_equal(short.step(ok)[0], twin.step(ok)[0])
