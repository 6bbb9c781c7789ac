"""Bench of the UltraSpine FMUs through fmpy (not a timed test; `make bench-fmu`).

Per FMU (FMI 2 / FMI 3, 2D / 3D): the loop set inputs + doStep + get outputs per second with
one internal step per communication step (so the FMI layer's share is visible), the same loop
calling the core directly and the FMU's instance in process (`xtask bench-native`, release
build), and the cost of reset (+ re-initialisation), get FMU state and set FMU state.
Usage: python fmu/bench/bench_fmu.py [--seconds S]
"""

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "tests" / "python"))

from fmu_helpers import CASES, ROOT, H, Slave  # noqa: E402


def rate(fn, seconds):
    """Calls of fn per second (at least 200 calls, about `seconds` long)."""
    n, t0 = 0, time.perf_counter()
    while True:
        for _ in range(100):
            fn()
        n += 100
        el = time.perf_counter() - t0
        if el > seconds and n >= 200:
            return n / el


def bench_fmu(version, model, seconds):
    s = Slave(version, model, "bench")
    s.init()
    f = s.fmu
    in_vrs = s.vr_list("rest_length")
    out_vrs = s.vr_list("state") + s.vr_list("tension") + s.vr_list("cable_length")
    u = s.get_vr(in_vrs)
    h = H[model]
    setr = f.setReal if version == "fmi2" else f.setFloat64
    getr = f.getReal if version == "fmi2" else f.getFloat64
    clock = {"t": 0.0}

    def step():
        setr(in_vrs, u)
        f.doStep(currentCommunicationPoint=clock["t"], communicationStepSize=h)
        clock["t"] += h
        getr(out_vrs)

    steps = rate(step, seconds)

    def do_reset():
        f.reset()
        clock["t"] = 0.0
        s.init()

    resets = rate(do_reset, seconds / 2)
    state = f.getFMUState()
    gets = rate(lambda: f.getFMUState(), seconds / 4)  # fmpy allocates a new state each call

    def set_state():
        f.setFMUState(state)

    sets = rate(set_state, seconds / 2)
    s.free()
    return {"fmpy_steps_per_s": steps, "reset_per_s": resets, "get_state_per_s": gets, "set_state_per_s": sets}


def native(seconds):
    exe = ROOT / "target" / "release" / "xtask"
    r = subprocess.run([str(exe), "bench-native", str(seconds)], capture_output=True, text=True, check=True)
    return json.loads(r.stdout)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=1.0)
    args = ap.parse_args()
    nat = native(args.seconds)
    rows = []
    for version, model in CASES:
        b = bench_fmu(version, model, args.seconds)
        n = nat[model]
        rows.append((version, model, b, n))
    print(
        "| FMU | fmpy set+doStep+get, steps/s | µs/step | core direct, steps/s | µs/step "
        "| FMU instance in process, µs/step | fmpy overhead, µs/step | reset+init /s | getFMUState /s | setFMUState /s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for version, model, b, n in rows:
        us = 1e6 / b["fmpy_steps_per_s"]
        core_us = 1e6 / n["core_steps_per_s"]
        inproc_us = 1e6 / n["instance_steps_per_s"]
        print(
            f"| {version}/{model} | {b['fmpy_steps_per_s']:,.0f} | {us:.1f} | {n['core_steps_per_s']:,.0f} | "
            f"{core_us:.2f} | {inproc_us:.2f} | {us - core_us:.1f} | {b['reset_per_s']:,.0f} | "
            f"{b['get_state_per_s']:,.0f} | {b['set_state_per_s']:,.0f} |"
        )
    print(
        "\nOne internal step per communication step (2D h = 1e-3 s, 3D h = 1e-4 s, RK4); "
        "outputs = all states, tensions and cable lengths; inputs = all rest lengths."
    )


if __name__ == "__main__":
    main()
