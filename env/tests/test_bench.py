"""``ultraspine bench``: a short run per policy kind (built-in, sb3, plugin, py) with every
required key, the documented errors, real figures, the report, and metrics equal to the
controllers crate's runner (the Rust `closed_loop` example) for the same seed."""

from __future__ import annotations

import json
import math
import os
import shutil
import signal
import struct
import subprocess
import sys
import textwrap
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from ultraspine import _core
from ultraspine.bench import REQUIRED_KEYS, BenchError, resolve, slug
from ultraspine.cli import main
from ultraspine.policies import SB3Policy
from ultraspine.report import figure_size, write_report

ROOT = Path(__file__).resolve().parents[2]
PPO_2D = ROOT / "env" / "policies" / "bend2d" / "ppo_bend2d.zip"


def bench(tmp_path: Path, *args: str) -> int:
    return main(["bench", "--out", str(tmp_path), "--no-progress", *args])


def load(tmp_path: Path, task: str, spec: str) -> dict:
    return json.loads((tmp_path / task / f"{slug(spec)}.json").read_text())


def check_result(r: dict, task: str, spec: str, steps: int) -> None:
    assert r["status"] == "ok", r
    for key in REQUIRED_KEYS:
        assert key in r, key
    assert r["task"] == task and r["policy"] == spec
    for key in REQUIRED_KEYS[5:]:
        values = r[key] if isinstance(r[key], list) else [r[key]]
        assert all(isinstance(v, (int, float)) and math.isfinite(v) for v in values), (key, r[key])
    assert r["steps"] == steps
    assert len(r["per_episode"]) == r["episodes"]


def png_size(path: Path) -> tuple[int, int]:
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return struct.unpack(">II", head[16:24])


def test_builtin_policies_write_json_trajectories_report_and_figures(tmp_path):
    assert (
        bench(
            tmp_path,
            "--task",
            "bend2d",
            "--policy",
            "feedforward",
            "--policy",
            "reference-mpc",
            "--policy",
            "zero-change",
            "--steps",
            "80",
        )
        == 0
    )
    for spec in ("feedforward", "reference-mpc", "zero-change"):
        r = load(tmp_path, "bend2d", spec)
        check_result(r, "bend2d", spec, 80)
        z = np.load(tmp_path / "bend2d" / r["trajectories"])
        assert z["states"].shape == (1, 81, 6) and z["inputs"].shape == (1, 80, 4)
        assert z["references"].shape == (81, 6) and z["reference_inputs"].shape == (80, 4)
        assert z["act_times_s"].shape == (1, 80) and z["time_s"].shape == (81,)
        assert "ultraspine bench --task bend2d" in r["command"]
    mpc, zero = load(tmp_path, "bend2d", "reference-mpc"), load(tmp_path, "bend2d", "zero-change")
    assert mpc["top_rms_position_error_m"] < 0.1 * zero["top_rms_position_error_m"]
    assert mpc["mean_iterations"] > 0 and zero["mean_iterations"] == 0

    report = (tmp_path / "report.md").read_text()
    table = [line for line in report.splitlines() if line.startswith("| `")]
    assert sorted(line.split("`")[1] for line in table) == ["feedforward", "reference-mpc", "zero-change"]
    assert "80 control steps of 1 ms" in report

    d = tmp_path / "bend2d"
    assert png_size(d / "xz_paths.png") == figure_size("xz")
    assert png_size(d / "tracking_error.png") == figure_size("error")
    for spec in ("feedforward", "reference-mpc", "zero-change"):
        assert png_size(d / f"states_{spec}.png") == figure_size("states", 6, task="bend2d")
        assert png_size(d / f"velocities_{spec}.png") == figure_size("velocities", 6, task="bend2d")
        assert png_size(d / f"inputs_{spec}.png") == figure_size("inputs", n_cables=4)
        assert f"states_{spec}.png" in report and f"velocities_{spec}.png" in report


def test_a_run_draws_its_own_tasks_figures_and_keeps_the_others(tmp_path):
    """Runs of several tasks into one folder (the demo's four) each draw their own task's
    figures: the report lists every task, another task's current figures are kept as they
    are, and one whose results changed or whose figure is missing is drawn again."""
    assert bench(tmp_path, "--task", "bend2d", "--policy", "zero-change", "--steps", "20") == 0
    first = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "bend2d").glob("*.png")}
    assert sorted(first) == [
        "inputs_zero-change.png",
        "states_zero-change.png",
        "tracking_error.png",
        "velocities_zero-change.png",
        "xz_paths.png",
    ]
    assert bench(tmp_path, "--task", "bend2d-paper", "--policy", "zero-change", "--steps", "20") == 0
    assert {p.name: p.stat().st_mtime_ns for p in (tmp_path / "bend2d").glob("*.png")} == first
    report = (tmp_path / "report.md").read_text()
    assert "## bend2d" in report and "## bend2d-paper" in report
    assert "bend2d/states_zero-change.png" in report and "bend2d-paper/states_zero-change.png" in report
    # The report of a run that redraws no task of its own (as a sweep's gather would): a task
    # whose figure is gone is drawn again ...
    (tmp_path / "bend2d" / "xz_paths.png").unlink()
    write_report(tmp_path, redraw=())
    assert (tmp_path / "bend2d" / "xz_paths.png").is_file()
    # ... and so is one whose results are newer than its figures (rewritten by another process).
    redrawn = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "bend2d").glob("*.png")}
    (tmp_path / "bend2d" / "zero-change.json").touch()
    write_report(tmp_path, redraw=())
    again = {p.name: p.stat().st_mtime_ns for p in (tmp_path / "bend2d").glob("*.png")}
    assert all(again[name] > redrawn[name] for name in redrawn)


def test_3d_figures_have_every_state_and_cable(tmp_path):
    assert bench(tmp_path, "--task", "bend3d", "--policy", "feedforward", "--steps", "30") == 0
    r = load(tmp_path, "bend3d", "feedforward")
    check_result(r, "bend3d", "feedforward", 30)
    assert len(r["rms_position_error_m"]) == 3
    d = tmp_path / "bend3d"
    # A row per vertebra and a column per coordinate (x, y, z, T, G, P): 3 × 6 panels of
    # 260 × 190 px, and the rates in a figure of their own.
    assert figure_size("states", 36, task="bend3d") == figure_size("velocities", 36, task="bend3d") == (1560, 640)
    assert png_size(d / "states_feedforward.png") == figure_size("states", 36, task="bend3d")
    assert png_size(d / "velocities_feedforward.png") == figure_size("velocities", 36, task="bend3d")
    assert png_size(d / "inputs_feedforward.png") == figure_size("inputs", n_cables=24)


def test_bench_metrics_equal_the_controllers_runner(tmp_path):
    """The Rust runner (controllers/examples/closed_loop.rs, a separate process) and the bench
    give the same metrics, bit for bit, for the same task, policy and seed."""
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.skip("needs cargo to run the Rust runner")
    assert (
        bench(tmp_path, "--task", "bend3d", "--policy", "feedforward", "--noise", "--seed", "11", "--steps", "40") == 0
    )
    assert bench(tmp_path, "--task", "bend2d", "--policy", "reference-mpc", "--steps", "40") == 0
    # The runner is built with the target selection of `make test`'s own test build (its
    # packages, RUST_TEST_PACKAGES, asked of the Makefile; their tests and examples in the
    # optimized profile, so the same feature resolution): after that build nothing is compiled
    # here. `cargo run -p ultraspine-controllers` would resolve features for that package alone
    # and rebuild the core, the controllers and clarabel (about 150 s of CPU in a fresh `make
    # test`), and so did `--workspace` once the benchmarks' crate, which it leaves out, existed.
    packages = subprocess.run(
        ["make", "--no-print-directory", "-s", "print-rust-test-packages"],
        cwd=ROOT,
        check=True,
        capture_output=True,
        text=True,
    ).stdout.split()
    assert "--workspace" in packages, packages
    build = [cargo, "build", "--quiet", "--profile", "optimized", *packages, "--tests", "--examples"]
    subprocess.run(build, cwd=ROOT, check=True)
    metadata = subprocess.run(
        [cargo, "metadata", "--format-version", "1", "--no-deps"], cwd=ROOT, check=True, capture_output=True, text=True
    ).stdout
    runner = Path(json.loads(metadata)["target_directory"]) / "optimized" / "examples" / "closed_loop"
    for task, policy, noise in (("bend3d", "feedforward", ["--noise", "11"]), ("bend2d", "reference-mpc", [])):
        out = subprocess.run(
            [
                str(runner),
                "--tasks",
                task,
                "--policies",
                policy,
                "--steps",
                "40",
                "--json",
                *noise,
            ],
            cwd=ROOT,
            check=True,
            capture_output=True,
            text=True,
        ).stdout
        rust = json.loads([line for line in out.splitlines() if line.startswith("{")][0])
        ours = load(tmp_path, task, policy)["per_episode"][0]
        timing = {"mean_act_time_s", "p95_act_time_s", "max_act_time_s"}
        assert set(rust) == set(ours)
        for key in set(rust) - timing:
            assert rust[key] == ours[key], (task, key, rust[key], ours[key])


def test_sb3_policy_scores_the_same_in_the_bench_and_the_environment(tmp_path):
    spec = f"sb3:{PPO_2D}"
    assert bench(tmp_path, "--task", "bend2d", "--policy", spec, "--steps", "120") == 0
    r = load(tmp_path, "bend2d", spec)
    check_result(r, "bend2d", spec, 120)
    z = np.load(tmp_path / "bend2d" / r["trajectories"])
    # The same model stepping the Gymnasium environment visits the same states, bit for bit.
    env = gym.make("ultraspine/Bend2D-v0")
    policy = SB3Policy(PPO_2D)
    obs, _ = env.reset(seed=0)
    states = [env.unwrapped.state]
    for _ in range(120):
        obs, *_ = env.step(policy.act(obs))
        states.append(env.unwrapped.state)
    assert np.array_equal(np.array(states), z["states"][0])
    env.close()


def test_sb3_policy_of_another_task_and_missing_model_are_refused(tmp_path, capsys):
    assert bench(tmp_path, "--task", "bend3d", "--policy", f"sb3:{PPO_2D}") == 2
    assert "task bend3d has observations" in capsys.readouterr().err
    assert bench(tmp_path, "--task", "bend2d", "--policy", f"sb3:{tmp_path / 'nothing.zip'}") == 2
    assert "no stable-baselines3 model at" in capsys.readouterr().err
    with pytest.raises(BenchError, match="unknown policy"):
        resolve("sb4:x.zip", "bend2d")


def test_unknown_task_and_policy_give_clear_errors(tmp_path, capsys):
    assert bench(tmp_path, "--task", "bend4d", "--policy", "feedforward") == 2
    err = capsys.readouterr().err
    assert "unknown task 'bend4d'" in err and "bend3d-legacy" in err
    assert bench(tmp_path, "--task", "bend2d", "--policy", "lqr") == 2
    err = capsys.readouterr().err
    assert "unknown policy 'lqr'" in err and "plugin:PATH.so" in err
    assert bench(tmp_path, "--task", "bend2d") == 2
    assert "at least one --policy" in capsys.readouterr().err
    assert bench(tmp_path, "--task", "bend2d", "--policy", "feedforward", "--param", "mass=2") == 2
    assert "--param takes NAME=VALUE" in capsys.readouterr().err
    assert not (tmp_path / "bend2d").exists()


def test_plugin_policy_is_benchmarked_and_wrong_plugins_are_refused(tmp_path, capsys, build_plugin):
    pd = build_plugin("pd_policy")
    spec = f"plugin:{pd}"
    out = tmp_path / "out"
    assert bench(out, "--task", "bend2d", "--policy", spec, "--policy", "feedforward", "--steps", "60") == 0
    r = load(out, "bend2d", spec)
    check_result(r, "bend2d", spec, 60)
    assert slug(spec) == "plugin-pd_policy"
    assert "`plugin:" in (out / "report.md").read_text()

    wrong_abi = build_plugin("wrong_abi", "-DPD_WRONG_ABI")
    assert bench(out, "--task", "bend2d", "--policy", f"plugin:{wrong_abi}") == 2
    assert "ABI version 42" in capsys.readouterr().err
    wrong_dims = build_plugin("wrong_dims", "-DPD_WRONG_DIMS")
    assert bench(out, "--task", "bend2d", "--policy", f"plugin:{wrong_dims}") == 2
    assert "7 states / 5 cables" in capsys.readouterr().err
    assert bench(out, "--task", "bend2d", "--policy", f"plugin:{tmp_path / 'missing.so'}") == 2
    assert "no policy plugin at" in capsys.readouterr().err
    # Refused before anything ran: the earlier results are still there, nothing else is.
    assert sorted(p.name for p in (out / "bend2d").glob("*.json")) == ["feedforward.json", "plugin-pd_policy.json"]


POLICIES_MODULE = textwrap.dedent(
    """
    import numpy as np

    class Hold:
        \"\"\"Holds the previous action (the observation's last entries), in metres.\"\"\"
        env_kwargs = {"action_mode": "metres", "reference_lookahead": (1,)}

        def __init__(self):
            self.seeds = []

        def reset(self, seed):
            self.seeds.append(seed)

        def act(self, obs):
            return obs[-4:]

    class Fails:
        def reset(self, seed):
            self.k = 0

        def act(self, obs):
            self.k += 1
            if self.k == 5:
                raise RuntimeError("controller lost its mind")
            return np.zeros(4, dtype=np.float32)

    class ReturnsNan:
        def reset(self, seed):
            pass

        def act(self, obs):
            return np.full(4, np.nan)

    class Interrupts:
        def reset(self, seed):
            pass

        def act(self, obs):
            raise KeyboardInterrupt

    def make_hold():
        return Hold()

    not_a_policy = 42
    """
)


@pytest.fixture
def policies_module(tmp_path, monkeypatch):
    (tmp_path / "bench_test_policies.py").write_text(POLICIES_MODULE)
    monkeypatch.syspath_prepend(str(tmp_path))
    yield "bench_test_policies"
    sys.modules.pop("bench_test_policies", None)


def test_python_policy_runs_through_the_same_loop(tmp_path, policies_module):
    out = tmp_path / "out"
    spec = f"py:{policies_module}:Hold"
    assert (
        bench(
            out,
            "--task",
            "bend2d",
            "--policy",
            spec,
            "--policy",
            "zero-change",
            "--steps",
            "50",
            "--episodes",
            "2",
            "--seed",
            "3",
        )
        == 0
    )
    r = load(out, "bend2d", spec)
    check_result(r, "bend2d", spec, 50)
    zero = load(out, "bend2d", "zero-change")
    # Holding the previous action (through float32) is the zero-change policy, to float32 rounding.
    assert r["top_rms_position_error_m"] == pytest.approx(zero["top_rms_position_error_m"], rel=1e-5)
    assert [e["seed"] for e in r["per_episode"]] == [None, None]
    assert r["episodes"] == 2 and r["seed"] == 3
    # A factory works as well as a class.
    assert bench(out, "--task", "bend2d", "--policy", f"py:{policies_module}:make_hold", "--steps", "10") == 0


def test_python_policy_gets_the_seeds_and_noise_of_every_episode(tmp_path, policies_module):
    resolved = resolve(f"py:{policies_module}:Hold", "bend2d")
    from ultraspine.bench import run_policy

    result = run_policy("bend2d", resolved.spec, episodes=3, seed=7, noise=True, steps=20, resolved=resolved)
    assert resolved.policy.seeds == [7, 8, 9]
    s = result.summary()
    assert [e["seed"] for e in s["per_episode"]] == [7, 8, 9]
    rms = [e["top_rms_position_error_m"] for e in s["per_episode"]]
    assert len(set(rms)) == 3
    assert s["top_rms_position_error_m"] == pytest.approx(np.mean(rms), rel=1e-15)


def test_failing_python_policies_are_reported_and_the_others_kept(tmp_path, policies_module, capsys):
    out = tmp_path / "out"
    code = bench(
        out,
        "--task",
        "bend2d",
        "--policy",
        f"py:{policies_module}:Fails",
        "--policy",
        f"py:{policies_module}:ReturnsNan",
        "--policy",
        "feedforward",
        "--steps",
        "20",
    )
    assert code == 1
    fails = load(out, "bend2d", f"py:{policies_module}:Fails")
    assert fails["status"] == "failed"
    assert "controller lost its mind" in fails["error"] and "control step 4" in fails["error"]
    nan = load(out, "bend2d", f"py:{policies_module}:ReturnsNan")
    assert nan["status"] == "failed" and "non-finite" in nan["error"]
    check_result(load(out, "bend2d", "feedforward"), "bend2d", "feedforward", 20)
    report = (out / "report.md").read_text()
    assert "failed: " in report and "`feedforward`" in report
    with pytest.raises(BenchError, match="without reset"):
        resolve(f"py:{policies_module}:not_a_policy", "bend2d")
    with pytest.raises(BenchError, match="cannot import module"):
        resolve("py:no_such_module_here:Policy", "bend2d")


def test_core_run_episode_rejects_misuse():
    with pytest.raises(ValueError, match="steps must be in 1..=600"):
        _core.run_episode("bend2d", "feedforward", steps=601)
    with pytest.raises(ValueError, match="needs `observer`"):
        _core.run_episode("bend2d", _Hold(), steps=5)
    with pytest.raises(ValueError, match="reset\\(seed\\) and act\\(obs\\)"):
        _core.run_episode("bend2d", object(), steps=5)
    with pytest.raises(ValueError, match="unknown model parameter `mass`"):
        _core.run_episode("bend2d", "feedforward", steps=5, params={"mass": 1.0})
    with pytest.raises(ValueError, match="stiffness"):
        _core.run_episode("bend2d", "feedforward", steps=5, params={"stiffness": -1.0})
    observer = _core.BendTask("3d", '{"reference_lookahead": [1], "position_weight": 0.0}')
    with pytest.raises(ValueError, match="observer is a `bend3d` task"):
        _core.run_episode("bend2d", _Hold(), steps=5, observer=observer)


class _Hold:
    def reset(self, seed):
        pass

    def act(self, obs):
        return obs[-4:]


def test_varied_parameters_change_the_plant_and_the_reference_inputs(tmp_path):
    base = _core.run_episode("bend2d", "feedforward", steps=50)
    stiff = _core.run_episode("bend2d", "feedforward", steps=50, params={"stiffness": 4000.0})
    assert not np.array_equal(base["reference_inputs"], stiff["reference_inputs"])
    assert not np.array_equal(base["states"], stiff["states"])
    # Feedforward on its own model's reference inputs still tracks the reference.
    m = json.loads(stiff["metrics_json"])
    assert m["top_rms_position_error_m"] < 0.01
    assert (
        bench(
            tmp_path,
            "--task",
            "bend2d",
            "--policy",
            "feedforward",
            "--steps",
            "20",
            "--param",
            "stiffness=4000",
            "--param",
            "damping=5",
        )
        == 0
    )
    r = load(tmp_path, "bend2d", "feedforward")
    assert r["params"] == {"stiffness": 4000.0, "damping": 5.0}
    assert "stiffness = 4000" in (tmp_path / "report.md").read_text()


def test_compute_metrics_of_a_recorded_trajectory_equals_the_run(tmp_path):
    r = _core.run_episode("bend3d", "feedforward", steps=30, noise_seed=4)
    again = _core.compute_metrics("bend3d", "feedforward", r["states"], r["inputs"], r["act_times_s"], noise_seed=4)
    a, b = json.loads(r["metrics_json"]), json.loads(again)
    for key in a:
        if key != "mean_iterations":
            assert a[key] == b[key], key
    with pytest.raises(ValueError, match="expected states"):
        _core.compute_metrics("bend3d", "feedforward", r["states"][:-1], r["inputs"], r["act_times_s"])


def test_ctrl_c_stops_the_run_and_keeps_the_finished_policies(tmp_path, policies_module):
    out = tmp_path / "out"
    code = bench(
        out,
        "--task",
        "bend2d",
        "--policy",
        "feedforward",
        "--policy",
        f"py:{policies_module}:Interrupts",
        "--policy",
        "zero-change",
        "--steps",
        "20",
    )
    assert code == 130
    check_result(load(out, "bend2d", "feedforward"), "bend2d", "feedforward", 20)
    assert not (out / "bend2d" / "zero-change.json").exists()
    assert "`feedforward`" in (out / "report.md").read_text()


@pytest.mark.parametrize(
    "source, reason",
    [
        ('raise RuntimeError("no GPU on this machine")\n', "RuntimeError: no GPU on this machine"),
        ("def act(obs:\n", "SyntaxError: "),
        ("import no_such_dependency_anywhere\n", "ModuleNotFoundError: No module named 'no_such_dependency_anywhere'"),
    ],
)
def test_a_py_module_that_fails_to_import_is_refused_in_one_line(tmp_path, monkeypatch, capsys, source, reason):
    (tmp_path / "broken_policies.py").write_text(source)
    monkeypatch.syspath_prepend(str(tmp_path))
    try:
        out = tmp_path / "out"
        assert bench(out, "--task", "bend2d", "--policy", "py:broken_policies:Pd", "--steps", "2") == 2
    finally:
        sys.modules.pop("broken_policies", None)
    err = capsys.readouterr().err
    assert err.startswith(
        "ultraspine bench: error: cannot import module 'broken_policies' for py:broken_policies:Pd: " + reason
    ), err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not out.exists()


SIGINT_POLICY = textwrap.dedent(
    """
    import os
    import signal

    class CtrlCInThirdEpisode:
        \"\"\"Presses Ctrl-C (a real SIGINT to its own process) in episode 2's third step.\"\"\"
        env_kwargs = {"action_mode": "metres", "reference_lookahead": (1,)}

        def reset(self, seed):
            self.seed, self.k = seed, 0

        def act(self, obs):
            self.k += 1
            if self.seed == 2 and self.k == 3:
                os.kill(os.getpid(), signal.SIGINT)
            return obs[-4:]
    """
)


def test_ctrl_c_during_a_sweep_keeps_the_finished_episodes_and_runs_and_exits_130(tmp_path):
    (tmp_path / "sigint_policies.py").write_text(SIGINT_POLICY)
    sweep = tmp_path / "sweep.toml"
    sweep.write_text(
        'tasks = ["bend2d"]\npolicies = ["zero-change", "py:sigint_policies:CtrlCInThirdEpisode"]\n'
        "episodes = 4\nsteps = 5\n"
    )
    out = tmp_path / "out"
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path), os.environ.get("PYTHONPATH", "")])}
    run = subprocess.run(
        [sys.executable, "-m", "ultraspine.cli", "bench", "--sweep", str(sweep), "--out", str(out), "--no-progress"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=env,
        timeout=300,
        # A shell without job control starts background commands with SIGINT ignored, and the
        # child would inherit that (Python then installs no KeyboardInterrupt handler): start
        # it as a terminal's foreground command would be, with SIGINT at its default.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    assert run.returncode == 128 + signal.SIGINT, run.stderr
    assert "Traceback" not in run.stderr
    assert (
        f"ultraspine bench: interrupted after 6 of 8 episodes; they are kept in {out}, with the results and "
        "report of every policy whose episodes all finished (1 unfinished; the same command resumes them)"
    ) in run.stderr, run.stderr
    # zero-change finished all its episodes: its JSON and the report are written; the
    # interrupted policy keeps its two finished episodes for a resumed sweep, and has no JSON.
    check_result(load(out, "bend2d", "zero-change"), "bend2d", "zero-change", 5)
    assert "`zero-change`" in (out / "report.md").read_text()
    spec = "py:sigint_policies:CtrlCInThirdEpisode"
    assert not (out / "bend2d" / f"{slug(spec)}.json").exists()
    kept = sorted(p.name for p in (out / "bend2d" / "episodes" / slug(spec)).iterdir())
    assert kept == ["0000.npz", "0001.npz"]
