"""The shipped numbers do not depend on the CPU's math library (core/src/math.rs says why).

Two checks. The built extension calls no platform libm elementary function from the product's
code (tests/portable_math.py lists every call and the few that may stay). And the shipped
results come out exactly in a process where glibc runs its SSE2 variants instead of the FMA
ones (``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA``, what a CPU without FMA runs): before
the product stopped calling the platform libm, bend2d's smoothing-MPC row moved by 1e-14
there, and its final error from the shipped 1.8e-9 m to 2.4e-14 m.
"""

import hashlib
import importlib.util
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest
import ultraspine._core as core
from ultraspine.evaluation import NOISY_EPISODES, NOISY_SEED, RESULT_BASELINES

ROOT = Path(__file__).resolve().parents[2]
POLICIES = ROOT / "env" / "policies"
# glibc ≥ 2.33 spells the hardware capabilities this way (2.26-2.32: AVX2_Usable, FMA_Usable).
WITHOUT_FMA = "glibc.cpu.hwcaps=-AVX2,-FMA"

_spec = importlib.util.spec_from_file_location("portable_math", ROOT / "tests" / "portable_math.py")
portable_math = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(portable_math)


def test_the_scan_finds_a_libm_call_and_names_its_caller(tmp_path):
    """The scanner on a library that does call the platform's sine: it is found, by caller,
    and not allowed (so the clean result below means something)."""
    src = tmp_path / "calls_sin.c"
    src.write_text("#include <math.h>\ndouble spin(double x) { return sin(x) + log(x); }\n")
    lib = tmp_path / "libcalls_sin.so"
    subprocess.run(["cc", "-O2", "-fPIC", "-shared", str(src), "-o", str(lib), "-lm"], check=True)
    assert portable_math.disallowed_callers(lib) == {"sin": {"spin"}, "log": {"spin"}}


def test_the_extension_calls_the_platform_libm_only_where_allowed():
    """Every libm call left in the extension is one tests/portable_math.py explains (clarabel's
    non-symmetric cones, the legacy tcst2018 model's nalgebra calls), and the kernel,
    the noise, the references and the inverse statics make none."""
    lib = Path(core.__file__)
    assert portable_math.disallowed_callers(lib) == {}
    callers = {c for cs in portable_math.libm_callers(lib).values() for c in cs}
    assert not [c for c in callers if "ultraspine" in c], callers


# Rows of a task's result.json, evaluated in the child: the learned policy and the named
# baselines without noise, and the policy and the feedforward over the ten noisy seeds.
_CHILD = """
import json, math, sys
from ultraspine.evaluation import NOISY_EPISODES, NOISY_SEED, evaluate
task, model, *baselines = sys.argv[1:]
specs = {"policy": f"sb3:{model}", **{b: b for b in baselines}}
out = {name: evaluate(spec, task) for name, spec in specs.items()}
out["noise"] = {name: evaluate(specs.get(name, name), task, NOISY_EPISODES, NOISY_SEED, noise=True)
                for name in ("policy", "feedforward")}
# The platform's own sine in this process, to show which glibc variant ran.
out["glibc_sin"] = [math.sin(1e-3 * i).hex() for i in range(20000)]
print(json.dumps(out))
"""
# bend3d leaves out its smoothing MPC (50 s an episode): its QP path is bend2d's, and the 3D
# kernel, statics and reference run in the other rows.
ROWS = {"bend2d": RESULT_BASELINES["bend2d"], "bend3d": ("feedforward", "reference-mpc")}


def _glibc_sin_digest(values) -> str:
    return hashlib.sha256("".join(values).encode()).hexdigest()


def _fma_cpu() -> bool:
    cpuinfo = Path("/proc/cpuinfo")
    flags = set(cpuinfo.read_text().split()) if cpuinfo.exists() else set()
    return {"fma", "avx2"} <= flags


# A subprocess with ten-seed evaluations: the slow tier (`make test` runs it, `make test-fast` not).
@pytest.mark.slow
@pytest.mark.parametrize("task", ["bend2d", "bend3d"])
def test_shipped_results_come_out_the_same_without_the_cpus_fma(task):
    result = json.loads((POLICIES / task / "result.json").read_text())
    env = dict(os.environ, GLIBC_TUNABLES=WITHOUT_FMA)
    model = POLICIES / task / f"ppo_{task}.zip"
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, task, str(model), *ROWS[task]],
        capture_output=True,
        text=True,
        env=env,
        check=True,
    ).stdout
    got = json.loads(out.strip().splitlines()[-1])
    if _fma_cpu():
        # The tunable took effect: glibc's own sine differs from this process's somewhere.
        here = _glibc_sin_digest(math.sin(1e-3 * i).hex() for i in range(20000))
        assert here != _glibc_sin_digest(got["glibc_sin"]), "GLIBC_TUNABLES did not switch glibc's variants"
    for name in ("policy", *ROWS[task]):
        assert got[name] == result[name], name
    assert result["noise"]["episodes"] == NOISY_EPISODES and result["noise"]["seed"] == NOISY_SEED
    for name in ("policy", "feedforward"):
        assert got["noise"][name] == result["noise"][name], name
