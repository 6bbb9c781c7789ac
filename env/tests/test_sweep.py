"""Benchmark sweeps, locally and on a real local Ray instance: the same JSON with and without
Ray (and as a plain ``ultraspine bench`` run), a killed worker retried, a half-done sweep
resumed, and the documented errors."""

from __future__ import annotations

import json
import os
import sys
import textwrap
from pathlib import Path

import pytest
from env_helpers import optional  # noqa: E402

pytestmark = pytest.mark.slow

from ultraspine.bench import BenchError
from ultraspine.cli import main
from ultraspine.sweep import Sweep, run_sweep

ray = optional("ray", reason="Ray is an optional extra (pip install 'ultraspine[ray]')")

TIMING = {"mean_act_time_s", "p95_act_time_s", "max_act_time_s", "command"}

SWEEP = """
tasks = ["bend2d"]
policies = ["feedforward", "reference-mpc"]
episodes = 3
seed = 5
noise = [false, true]
steps = 40
"""

CRASHY = textwrap.dedent(
    """
    import os
    from pathlib import Path

    MARKER = Path({marker!r})

    class CrashOnce:
        \"\"\"Kills its worker process the first time it runs step 3 (a dying machine).\"\"\"
        env_kwargs = {{"action_mode": "metres"}}

        def reset(self, seed):
            self.k = 0

        def act(self, obs):
            self.k += 1
            if self.k == 3 and not MARKER.exists():
                MARKER.write_text("crashed")
                os._exit(1)
            return obs[-4:]
    """
)


def strip(r: dict) -> dict:
    out = {k: v for k, v in r.items() if k not in TIMING}
    out["per_episode"] = [{k: v for k, v in e.items() if k not in TIMING} for e in r.get("per_episode", [])]
    return out


def results(d: Path) -> dict[str, dict]:
    return {str(p.relative_to(d)): strip(json.loads(p.read_text())) for p in sorted(d.rglob("*.json"))}


@pytest.fixture(scope="module")
def ray_instance(tmp_path_factory):
    """A real local Ray instance (2 CPUs); its workers import the test's policy module."""
    mod = tmp_path_factory.mktemp("policies")
    marker = mod / "crashed.marker"
    (mod / "sweep_test_policies.py").write_text(CRASHY.format(marker=str(marker)))
    old = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(mod), old]))
    sys.path.insert(0, str(mod))
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    # A small object store: CI containers may have a small /dev/shm.
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, object_store_memory=256 * 1024**2)
    yield marker
    ray.shutdown()
    sys.path.remove(str(mod))
    if old is None:
        os.environ.pop("PYTHONPATH", None)
    else:
        os.environ["PYTHONPATH"] = old


def test_sweep_files_are_validated(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text('tasks = ["bend2d"]\npolicies = ["feedforward"]\nepisode = 3\n')
    with pytest.raises(BenchError, match=r"unknown keys \['episode'\]"):
        Sweep.from_toml(p)
    p.write_text('policies = ["feedforward"]\n')
    with pytest.raises(BenchError, match="missing `tasks`"):
        Sweep.from_toml(p)
    p.write_text('tasks = ["bend4d"]\npolicies = ["feedforward"]\n')
    with pytest.raises(BenchError, match="unknown task 'bend4d'"):
        Sweep.from_toml(p)
    p.write_text('tasks = ["bend2d"]\npolicies = ["feedforward"]\n[[params]]\nmass = 1.0\n')
    with pytest.raises(BenchError, match="unknown model parameter 'mass'"):
        Sweep.from_toml(p)
    p.write_text('tasks = ["bend2d"\n')
    with pytest.raises(BenchError, match="not valid TOML"):
        Sweep.from_toml(p)
    with pytest.raises(FileNotFoundError, match="no sweep file"):
        Sweep.from_toml(tmp_path / "missing.toml")
    p.write_text(
        'tasks = ["bend2d", "bend3d"]\npolicies = ["feedforward"]\nepisodes = 2\nnoise = [false, true]\n'
        "vertebrae = [3, 4]\n[[params]]\n[[params]]\nstiffness = 3000.0\n"
    )
    s = Sweep.from_toml(p)
    # 2D runs only at its own size: (2 noise × 2 params) × (bend2d + bend3d n=3) + (2 × 2) × bend3d n=4.
    assert len(s.variants()) == 8 and len(s.keys()) == 2 * (4 * 2 + 4)


def test_ray_errors_are_clear(tmp_path, capsys, monkeypatch):
    if ray.is_initialized():
        pytest.skip("needs no Ray instance in this process")
    code = main(
        [
            "bench",
            "--task",
            "bend2d",
            "--policy",
            "feedforward",
            "--ray",
            "127.0.0.1:1",
            "--out",
            str(tmp_path),
            "--no-progress",
        ]
    )
    assert code == 2
    assert "cannot reach the Ray cluster at 127.0.0.1:1" in capsys.readouterr().err
    # Without Ray installed (hidden from the import system), the message says how to get it.
    monkeypatch.setitem(sys.modules, "ray", None)
    code = main(
        ["bench", "--task", "bend2d", "--policy", "feedforward", "--ray", "--out", str(tmp_path), "--no-progress"]
    )
    assert code == 2
    assert "pip install ultraspine[ray]" in capsys.readouterr().err
    assert main(["bench", "--sweep", str(tmp_path / "x.toml"), "--task", "bend2d", "--out", str(tmp_path)]) == 2
    assert "either --sweep FILE or --task/--policy" in capsys.readouterr().err


def test_ray_sweep_gives_the_same_json_as_without_ray(tmp_path, ray_instance):
    sweep_file = tmp_path / "sweep.toml"
    sweep_file.write_text(SWEEP)
    local, on_ray, plain = tmp_path / "local", tmp_path / "ray", tmp_path / "plain"
    assert main(["bench", "--sweep", str(sweep_file), "--out", str(local), "--no-progress"]) == 0
    assert main(["bench", "--sweep", str(sweep_file), "--out", str(on_ray), "--ray", "--no-progress"]) == 0
    a, b = results(local), results(on_ray)
    assert a == b
    assert "noise/bend2d/reference-mpc.json" in a and "no-noise/bend2d/feedforward.json" in a
    assert len(a["noise/bend2d/feedforward.json"]["per_episode"]) == 3
    assert [e["seed"] for e in a["noise/bend2d/feedforward.json"]["per_episode"]] == [5, 6, 7]
    # The same as a single-machine `ultraspine bench` of those episodes.
    assert (
        main(
            [
                "bench",
                "--task",
                "bend2d",
                "--policy",
                "feedforward",
                "--episodes",
                "3",
                "--seed",
                "5",
                "--noise",
                "--steps",
                "40",
                "--out",
                str(plain),
                "--no-progress",
            ]
        )
        == 0
    )
    assert results(plain)["bend2d/feedforward.json"] == b["noise/bend2d/feedforward.json"]
    top = (on_ray / "report.md").read_text()
    assert "[noise/report.md](noise/report.md)" in top
    assert "`reference-mpc`" in (on_ray / "noise" / "report.md").read_text()


def test_a_killed_worker_is_retried_and_the_sweep_finishes(tmp_path, ray_instance):
    marker = ray_instance
    marker.unlink(missing_ok=True)
    out = tmp_path / "out"
    code = main(
        [
            "bench",
            "--task",
            "bend2d",
            "--policy",
            "py:sweep_test_policies:CrashOnce",
            "--policy",
            "zero-change",
            "--episodes",
            "2",
            "--steps",
            "20",
            "--ray",
            "--out",
            str(out),
            "--no-progress",
        ]
    )
    assert code == 0
    assert marker.read_text() == "crashed"  # a worker really died
    r = json.loads((out / "bend2d" / "py-sweep_test_policies.CrashOnce.json").read_text())
    assert r["status"] == "ok" and r["episodes"] == 2 and r["steps"] == 20


def test_a_half_done_sweep_resumes_with_the_missing_episodes_only(tmp_path, ray_instance):
    out = tmp_path / "out"
    half = Sweep(tasks=["bend2d"], policies=["feedforward", "zero-change"], episodes=2, seed=1, noise=[True], steps=30)
    first = run_sweep(half, out, ray=True, progress=False)
    assert (first["ran"], first["skipped"]) == (4, 0)
    episodes = sorted((out / "bend2d" / "episodes").rglob("*.npz"))
    stamps = {p: p.stat().st_mtime_ns for p in episodes}
    full = Sweep(tasks=["bend2d"], policies=["feedforward", "zero-change"], episodes=4, seed=1, noise=[True], steps=30)
    second = run_sweep(full, out, ray=True, progress=False)
    assert (second["ran"], second["skipped"]) == (4, 4)
    assert all(p.stat().st_mtime_ns == t for p, t in stamps.items())  # not rerun
    r = json.loads((out / "bend2d" / "feedforward.json").read_text())
    assert r["episodes"] == 4 and [e["seed"] for e in r["per_episode"]] == [1, 2, 3, 4]
    again = run_sweep(full, out, ray=True, progress=False)
    assert (again["ran"], again["skipped"]) == (0, 8)
    rerun = run_sweep(full, out, ray=False, resume=False, progress=False)
    assert rerun["ran"] == 8
