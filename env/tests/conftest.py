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


@pytest.fixture(params=IDS)
def env_id(request):
    return request.param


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
