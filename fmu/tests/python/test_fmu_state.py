"""FMU state through fmpy: get/set, serialize across instances, reset and instantiate cycles
with flat memory, two instances in two threads."""

import math
import threading

import pytest
from fmu_helpers import CASES, H, Slave, rss_bytes, run_isolated


def drive(s, n, dt, phase=0.0, scale=1.0):
    r0 = [float(v.start) for v in s.md.modelVariables if v.name.startswith("rest_length[")]
    vrs = s.vr_list("rest_length")
    out = []
    for k in range(n):
        s.set_vr(vrs, [r * scale * (1 - 0.02 * math.sin(0.5 * k + phase + j)) for j, r in enumerate(r0)])
        s.step(dt)
        out.append(s.outputs())
    return out


@pytest.mark.parametrize("version,model", CASES)
def test_get_step_set_step_gives_identical_outputs(version, model):
    s = Slave(version, model)
    s.init({"noise": True, "noise_seed": 7})
    dt = 10 * H[model]
    drive(s, 3, dt)
    state, t = s.get_state(), s.t
    a = drive(s, 5, dt)
    s.set_state(state)
    s.t = t
    b = drive(s, 5, dt)
    assert a == b
    s.free_state(state)
    s.free()


@pytest.mark.parametrize("version,model", CASES)
def test_serialize_free_new_instance_deserialize(version, model):
    s = Slave(version, model, "first")
    s.init({"noise": True, "noise_seed": 3})
    dt = 10 * H[model]
    drive(s, 4, dt)
    state, t = s.get_state(), s.t
    blob = s.serialize(state)
    a = drive(s, 6, dt)
    s.free_state(state)
    s.free()
    g = Slave(version, model, "second")
    g.init()
    restored = g.deserialize(blob)
    g.set_state(restored)
    g.t = t
    assert drive(g, 6, dt) == a
    g.free_state(restored)
    g.free()


@pytest.mark.parametrize("version,model", CASES)
def test_reset_cycles_return_to_the_start_with_flat_memory(version, model):
    s = Slave(version, model)
    s.init()
    first = drive(s, 2, H[model])
    base = None
    for k in range(10_000):
        s.reset()
        s.init()
        if k == 200:
            base = rss_bytes()
    assert drive(s, 2, H[model]) == first
    growth = rss_bytes() - base
    assert growth < 2 << 20, f"RSS grew by {growth} bytes over 10 000 resets"
    s.free()


# 1 000 instantiate/free cycles in a process of their own (fmu_helpers.run_isolated), its RSS
# growth over the last 900 printed: the worker that runs the test may have run anything before
# (torch, Ray, thread pools), whose allocator arenas move its RSS by megabytes on their own.
_CYCLES = """
import sys
from fmu_helpers import H, Slave, rss_bytes
version, model = sys.argv[1:]
for k in range(1000):
    s = Slave(version, model, f"i{k}")
    s.init()
    s.step(H[model])
    st = s.get_state()
    s.free_state(st)
    s.fmu.terminate()
    s.free()
    if k == 100:
        base = rss_bytes()
print(rss_bytes() - base)
"""


@pytest.mark.slow
@pytest.mark.parametrize("version,model", CASES)
def test_instantiate_free_cycles_with_flat_memory(version, model):
    out = run_isolated(_CYCLES, version, model)
    growth = int(out.strip().splitlines()[-1])
    assert growth < 4 << 20, f"RSS grew by {growth} bytes over 900 instantiate/free cycles"


@pytest.mark.parametrize("version,model", CASES)
def test_two_instances_in_two_threads_evolve_independently(version, model):
    dt = 10 * H[model]
    results = {}

    def run(key, scale):
        s = Slave(version, model, key)
        s.init()
        results[key] = drive(s, 200, dt, scale=scale)
        s.free()

    run("a_seq", 1.0)
    run("b_seq", 0.98)
    threads = [threading.Thread(target=run, args=("a", 1.0)), threading.Thread(target=run, args=("b", 0.98))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results["a"] == results["a_seq"]
    assert results["b"] == results["b_seq"]
    assert results["a"] != results["b"]
