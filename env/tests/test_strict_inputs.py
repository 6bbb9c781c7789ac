"""Bad input at the Python boundary gets a clear TypeError or ValueError naming the argument,
never a silent coercion: the environments' kwargs go to Rust as one strictly typed struct
(env/src/options.rs), and `ultraspine bench` refuses flags that would fail every episode before
anything runs."""

import json
import math

import gymnasium as gym
import numpy as np
import pytest
import ultraspine
from ultraspine import _core
from ultraspine.bench import MAX_EPISODES, BenchError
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
        (["--plant-param", "node_mass=0"], "--plant-param: invalid parameter `node_mass`"),
        (["--model-param", "stiffness=-1"], "--model-param: invalid parameter `stiffness`"),
        (["--episodes", "1000000000"], "--episodes must be in 1..=1000 (every episode is held in memory"),
        (["--episodes", "0"], "--episodes must be in 1..=1000"),
        (["--steps", "0"], "--steps must be in 1..=600 for bend2d, got 0"),
        (["--steps", "601"], "--steps must be in 1..=600 for bend2d, got 601"),
    ],
)
def test_bench_refuses_bad_flags_before_running_with_exit_2(tmp_path, capsys, args, message):
    # argparse keeps the last --task, so a test's own --task wins over _bench's.
    assert _bench(tmp_path, *args) == 2
    err = capsys.readouterr().err
    assert message in err, err
    assert not (tmp_path / "out").exists()


SWEEP_HEAD = 'tasks = ["bend2d", "bend3d"]\npolicies = ["zero-change"]\n'


@pytest.mark.parametrize(
    "body, message",
    [
        ("episodes = 1000000000\n", "episodes must be in 1..=1000 (every episode is held in memory"),
        ("episodes = true\n", "episodes must be an integer, got True"),
        ("steps = 0\n", "steps must be in 1..=600 for bend2d, got 0"),
        ("steps = 100000\n", "steps must be in 1..=600 for bend2d, got 100000"),
        ("steps = 2.5\n", "steps must be an integer, got 2.5"),
        ("seed = -1\n", "seed must be in 0..=18446744073709551615, got -1"),
        (
            "seed = 18446744073709551615\nepisodes = 2\n",
            "seed must be in 0..=18446744073709551615 for every episode; with 2 episodes from "
            "18446744073709551615 the last is 18446744073709551616",
        ),
        ("vertebrae = [11]\n", "vertebrae must be in 1..=7, got 11"),
        ("vertebrae = [0]\n", "vertebrae must be in 1..=7, got 0"),
        ("vertebrae = [true]\n", "vertebrae must be an integer, got True"),
        ("vertebrae = [3, 2.5]\n", "vertebrae must be an integer, got 2.5"),
        ("[[params]]\nstiffness = -1.0\n", "params[0]: invalid parameter `stiffness`: must be finite and >= 0, got -1"),
        ("[[params]]\n[[params]]\ndamping = nan\n", "params[1] damping: must be finite, got nan"),
        ("[[params]]\nstiffness = inf\n", "params[0] stiffness: must be finite, got inf"),
        ("[[params]]\nnode_mass = 0.0\n", "params[0]: invalid parameter `node_mass`: must be finite and > 0, got 0"),
        (
            "[[params]]\nplant = { node_mass = 0.0 }\n",
            "params[0].plant: invalid parameter `node_mass`: must be finite and > 0, got 0",
        ),
        ("[[params]]\nmodel = { damping = -2.0 }\n", "params[0].model: invalid parameter `damping`"),
        ("[[params]]\nstiffness = true\n", "params[0] stiffness: must be a number, got True"),
        ('[[params]]\nstiffness = "2000"\n', "params[0] stiffness: must be a number, got '2000'"),
    ],
)
def test_a_sweep_value_the_flags_would_refuse_is_refused_naming_file_key_and_value(tmp_path, capsys, body, message):
    """The sweep file's values go through the check of the flags (``bench.check_run``) before
    any episode runs: exit 2, one message naming the file, the key and the value."""
    f = tmp_path / "sweep.toml"
    f.write_text(SWEEP_HEAD + body)
    out = tmp_path / "out"
    assert main(["bench", "--sweep", str(f), "--no-progress", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"ultraspine bench: error: {f}: {message}" in err, err
    assert "Traceback" not in err and not out.exists()


def test_the_episode_bound_is_what_memory_allows():
    """MAX_EPISODES's documented cost: an episode of the largest task (bend3d, 7 vertebrae, 600
    steps) returns about 1.42 MB of trajectories and errors (bench.py and env/README.md say so),
    so the bound keeps a run's results, with the stacked copy its .npz is written from, under
    3 GB."""
    r = _core.run_episode("bend3d-paper", "zero-change", vertebrae=7, steps=2)
    rows = [v for v in r.values() if isinstance(v, np.ndarray)]
    # Every array has a row per step (or per step and the initial state): scale to 600 steps.
    per_episode = sum(a.nbytes / a.shape[0] for a in rows) * 601
    assert per_episode == pytest.approx(1.42e6, rel=0.01)
    assert MAX_EPISODES * per_episode * 2 < 3e9


def test_a_sweep_file_that_is_not_utf8_is_refused_naming_it(tmp_path, capsys):
    f = tmp_path / "latin1.toml"
    f.write_bytes(SWEEP_HEAD.encode() + "# Stéphane's sweep\n".encode("latin-1"))
    assert main(["bench", "--sweep", str(f), "--no-progress", "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"{f}: not UTF-8 text (byte " in err and "b'\\xe9'" in err, err
    assert "Traceback" not in err


def test_every_package_error_derives_from_ultraspine_error_and_keeps_its_builtin_base(tmp_path):
    """``except ultraspine.UltraSpineError`` catches every error of the package's own making;
    ``except ValueError`` (or RuntimeError, ...) still catches what it caught before."""
    from ultraspine.learned import UnsupportedArchitecture
    from ultraspine.policies import MissingNormalizerError
    from ultraspine.raycluster import RayConnectionError, RayUnavailableError

    assert ultraspine.UltraSpineError is _core.UltraSpineError and "UltraSpineError" in ultraspine.__all__
    bases = {
        ultraspine.SimulationError: RuntimeError,
        ultraspine.InfeasiblePoseError: ValueError,
        ultraspine.PluginError: ValueError,
        BenchError: ValueError,
        UnsupportedArchitecture: ValueError,
        MissingNormalizerError: FileNotFoundError,
        RayUnavailableError: ImportError,
        RayConnectionError: ConnectionError,
    }
    for cls, builtin in bases.items():
        assert issubclass(cls, ultraspine.UltraSpineError) and issubclass(cls, builtin), cls
        assert cls.__doc__, cls
    # Raised for real, from Rust and from Python.
    sim = ultraspine.Simulator("bend3d", 1)
    x = sim.state()
    x[4], x[10] = math.pi / 2 - 1.2e-3, 20.0  # G next to the singularity, turning onto it
    sim.set_state(x)
    with pytest.raises(ultraspine.UltraSpineError) as e:
        sim.step(sim.initial_rest_lengths())
    assert type(e.value) is ultraspine.SimulationError and isinstance(e.value, RuntimeError)
    with pytest.raises(ultraspine.UltraSpineError) as e:
        ultraspine.Simulator("bend2d").inverse_statics(ultraspine.Simulator("bend2d").state(), min_tension=1e6)
    assert type(e.value) is ultraspine.InfeasiblePoseError and isinstance(e.value, ValueError)
    not_a_library = tmp_path / "policy.so"
    not_a_library.write_text("not ELF")
    with pytest.raises(ValueError) as e:
        _core.Controller(f"plugin:{not_a_library}", "bend2d")
    assert type(e.value) is ultraspine.PluginError and isinstance(e.value, ultraspine.UltraSpineError)
    from ultraspine.bench import resolve

    with pytest.raises(ultraspine.UltraSpineError, match="unknown policy"):
        resolve("no-such-policy", "bend2d")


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
