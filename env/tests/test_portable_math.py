"""The shipped numbers do not depend on the CPU's math library (core/src/math.rs says why).

Two checks. The built extension calls no platform libm elementary function from the product's
code (tests/portable_math.py lists every call and the few that may stay). And the shipped
results come out exactly in a process where glibc runs its SSE2 variants instead of the FMA
ones (``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA``, what a CPU without FMA runs): before
the product stopped calling the platform libm, bend2d's smoothing-MPC row moved by 1e-14
there, and its final error from the shipped 1.8e-9 m to 2.4e-14 m.
"""

import hashlib
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import glibc_variants  # the repository's tests/ (conftest.py puts them on the path)
import portable_math
import pytest
import ultraspine._core as core
from ultraspine.evaluation import (
    NOISY_EPISODES,
    NOISY_SEED,
    RESULT_BASELINES,
    SHIPPED_POLICIES,
    shipped_folder,
    shipped_model,
)

ROOT = Path(__file__).resolve().parents[2]
POLICIES = ROOT / "env" / "policies"
# glibc ≥ 2.33 spells the hardware capabilities this way (2.26-2.32: AVX2_Usable, FMA_Usable).
WITHOUT_FMA = "glibc.cpu.hwcaps=-AVX2,-FMA"


def test_the_scan_finds_a_libm_call_and_names_its_caller(tmp_path):
    """The scanner on a library that does call the platform's sine: it is found, by caller,
    and not allowed (so the clean result below means something)."""
    src = tmp_path / "calls_sin.c"
    src.write_text("#include <math.h>\ndouble spin(double x) { return sin(x) + log(x); }\n")
    lib = tmp_path / "libcalls_sin.so"
    subprocess.run(["cc", "-O2", "-fPIC", "-shared", str(src), "-o", str(lib), "-lm"], check=True)
    assert portable_math.disallowed_callers(lib) == {"sin": {"spin"}, "log": {"spin"}}


def test_the_platform_libm_gives_other_results_without_the_cpus_fma():
    """The premise (tests/glibc_variants.py): on a CPU with FMA, glibc's masked variants change
    some results of each of sine, cosine, exponential and power."""
    if not _fma_cpu():
        pytest.skip("no FMA on this CPU: both runs take the same variants")
    counts = glibc_variants.count_differences(200_000)
    assert all(counts[name] > 0 for name in ("sin", "cos", "exp", "pow")), counts


def test_the_extension_calls_the_platform_libm_only_where_allowed():
    """Every libm call left in the extension is one tests/portable_math.py explains (clarabel's
    non-symmetric cones, the legacy tcst2018 model's nalgebra calls), and the kernel,
    the noise, the references and the inverse statics make none."""
    callers = portable_math.libm_callers(Path(core.__file__))  # one disassembly, about 2 s
    assert portable_math.disallowed(callers) == {}
    every = {c for cs in callers.values() for c in cs}
    assert not [c for c in every if "ultraspine" in c], every


# Rows of a task's result.json files, evaluated in the child: each shipped learned policy
# (argument ALGO=MODEL) and the named baselines without noise, and the policies and the
# feedforward over the ten noisy seeds.
_CHILD = """
import json, math, sys
from ultraspine.evaluation import NOISY_EPISODES, NOISY_SEED, evaluate
task, models, *baselines = sys.argv[1:]
specs = {algo: f"sb3:{path}" for algo, path in (m.split("=", 1) for m in models.split(","))}
specs.update({b: b for b in baselines})
out = {name: evaluate(spec, task) for name, spec in specs.items()}
out["noise"] = {name: evaluate(spec, task, NOISY_EPISODES, NOISY_SEED, noise=True)
                for name, spec in specs.items() if name not in baselines or name == "feedforward"}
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
@pytest.mark.parametrize("task", list(SHIPPED_POLICIES))
def test_shipped_results_come_out_the_same_without_the_cpus_fma(task):
    results = {
        algo: json.loads((shipped_folder(task, algo, POLICIES) / "result.json").read_text())
        for algo in SHIPPED_POLICIES[task]
    }
    env = dict(os.environ, GLIBC_TUNABLES=WITHOUT_FMA)
    models = ",".join(f"{algo}={shipped_model(task, algo, POLICIES)}" for algo in results)
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, task, models, *ROWS[task]],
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
    for algo, result in results.items():
        assert got[algo] == result["policy"], algo
        for name in ROWS[task]:
            assert got[name] == result[name], name
        assert result["noise"]["episodes"] == NOISY_EPISODES and result["noise"]["seed"] == NOISY_SEED
        assert got["noise"][algo] == result["noise"]["policy"], algo
        assert got["noise"]["feedforward"] == result["noise"]["feedforward"]
