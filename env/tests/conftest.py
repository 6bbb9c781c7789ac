import importlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

# The repository's own test helpers (tests/portable_math.py: the libm-call scanner), shared
# by the env and FMU suites.
sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tests"))

import pytest  # noqa: E402
import ultraspine  # noqa: E402, F401

IDS = ["ultraspine/Bend2D-v0", "ultraspine/Bend3D-v0"]


def optional(module: str, reason: str):
    """``pytest.importorskip``, except under CI (``CI`` set), where every optional
    dependency is installed and a missing one must fail the run instead of skipping its
    tests quietly."""
    if os.environ.get("CI"):
        return importlib.import_module(module)
    return pytest.importorskip(module, reason=reason)


@pytest.fixture(params=IDS)
def env_id(request):
    return request.param


def rollout(env, seed, steps, action_seed=0):
    """(observations, rewards, terminated, infos) of a seeded rollout with seeded random actions."""
    env.action_space.seed(action_seed)
    obs, _ = env.reset(seed=seed)
    out = [(obs, None, None, None)]
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(env.action_space.sample())
        out.append((obs, r, term, info))
        if term or trunc:
            obs, _ = env.reset()
            out.append((obs, None, None, None))
    return out


def assert_same(a, b):
    assert len(a) == len(b)
    for (o1, r1, t1, i1), (o2, r2, t2, i2) in zip(a, b):
        assert o1.tobytes() == o2.tobytes()
        assert r1 == r2 and t1 == t2
        assert i1 == i2


PLUGIN_DIR = Path(__file__).resolve().parents[2] / "plugin"


@pytest.fixture
def build_plugin(tmp_path):
    """Compile plugin/examples/pd_policy.c with the system C compiler: ``build_plugin(name,
    *defines)`` → the path of ``tmp_path/name.so``."""
    if shutil.which("cc") is None:
        pytest.skip("needs a C compiler to build the example plugin")

    def build(name: str, *defines: str) -> Path:
        out = tmp_path / f"{name}.so"
        subprocess.run(
            [
                "cc",
                "-shared",
                "-fPIC",
                "-O2",
                "-std=c99",
                "-I",
                str(PLUGIN_DIR / "include"),
                *defines,
                str(PLUGIN_DIR / "examples" / "pd_policy.c"),
                "-o",
                str(out),
            ],
            check=True,
        )
        return out

    return build
