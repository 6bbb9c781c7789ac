"""How many results of the platform libm change with the CPU: glibc's elementary functions
evaluated at the same random arguments twice, once as loaded and once with the FMA variants
masked (``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA``, what a CPU without FMA runs).

This is why the product computes with ``ultraspine_core::math`` instead of the platform's
libm (core/src/math.rs). The counts depend on the glibc version and the CPU, so they are
printed by this command, not written down:

    python tests/glibc_variants.py [--samples 2000000]

Needs a C compiler (``cc``) and glibc ≥ 2.33 (older versions spell the tunable
``AVX2_Usable,FMA_Usable``). On a CPU without FMA both runs take the same variants and every
count is 0.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

WITHOUT_FMA = "glibc.cpu.hwcaps=-AVX2,-FMA"

#: The functions probed and the range their arguments are drawn from (uniform).
FUNCTIONS = {
    "sin": (-10.0, 10.0),
    "cos": (-10.0, 10.0),
    "exp": (-20.0, 20.0),
    "log": (1e-3, 1e3),
    "pow": (0.1, 10.0),
}

# Writes each function's results as raw doubles to stdout; the arguments come from a fixed
# 64-bit LCG, so both runs see the same ones. pow's exponent is a second draw in [-3, 3].
_PROBE = r"""
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
static uint64_t state = 0x9e3779b97f4a7c15u;
static double uniform(double lo, double hi) {
    state = state * 6364136223846793005u + 1442695040888963407u;
    return lo + (hi - lo) * (double)(state >> 11) / 9007199254740992.0;
}
int main(int argc, char **argv) {
    long n = atol(argv[1]);
    double lo[5] = {%(lo)s}, hi[5] = {%(hi)s};
    for (int f = 0; f < 5; f++) {
        for (long i = 0; i < n; i++) {
            double x = uniform(lo[f], hi[f]), y;
            switch (f) {
            case 0: y = sin(x); break;
            case 1: y = cos(x); break;
            case 2: y = exp(x); break;
            case 3: y = log(x); break;
            default: y = pow(x, uniform(-3.0, 3.0)); break;
            }
            fwrite(&y, sizeof y, 1, stdout);
        }
    }
    return 0;
}
"""


def count_differences(samples: int) -> dict[str, int]:
    """Function name → how many of ``samples`` results differ between the two runs."""
    import numpy as np

    with tempfile.TemporaryDirectory() as tmp:
        src, exe = Path(tmp) / "probe.c", Path(tmp) / "probe"
        lo = ", ".join(repr(a) for a, _ in FUNCTIONS.values())
        hi = ", ".join(repr(b) for _, b in FUNCTIONS.values())
        src.write_text(_PROBE % {"lo": lo, "hi": hi})
        # -O0 and -fno-builtin: every call goes to the library, none is folded by the compiler.
        subprocess.run(["cc", "-O0", "-fno-builtin", str(src), "-o", str(exe), "-lm"], check=True)
        runs = []
        for tunables in (None, WITHOUT_FMA):
            env = {k: v for k, v in os.environ.items() if k != "GLIBC_TUNABLES"}
            if tunables:
                env["GLIBC_TUNABLES"] = tunables
            out = subprocess.run([str(exe), str(samples)], capture_output=True, env=env, check=True).stdout
            runs.append(np.frombuffer(out, dtype=np.float64).reshape(len(FUNCTIONS), samples))
    return {name: int((runs[0][i] != runs[1][i]).sum()) for i, name in enumerate(FUNCTIONS)}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--samples", type=int, default=2_000_000, help="arguments per function")
    args = p.parse_args(argv)
    if args.samples < 1:
        p.error("--samples must be positive")
    counts = count_differences(args.samples)
    libc = os.confstr("CS_GNU_LIBC_VERSION") if hasattr(os, "confstr") else "?"
    print(f"{libc}; results that change with the FMA variants masked, of {args.samples} arguments each:")
    for name, n in counts.items():
        lo, hi = FUNCTIONS[name]
        print(f"  {name:4} {n:8d}  (arguments in [{lo:g}, {hi:g}])")
    return 0


if __name__ == "__main__":
    sys.exit(main())
