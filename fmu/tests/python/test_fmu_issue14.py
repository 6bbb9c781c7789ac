"""Issue 14 through the packaged FMUs, each check in a process of its own (fmu_helpers.run_isolated).

* fmusim's restart workflow: run 0-0.3 s, serialize; in a NEW process instantiate,
  deserialize, set the state and go straight on to 0.6 s (no initialization calls): the
  outputs equal an uninterrupted 0-0.6 s run bit for bit. Before the fix the restored instance
  stayed in `Instantiated` and every get/doStep failed with "illegal call sequence".
* FreeInstance frees the FMU states the importer still holds: 10 000 cycles of instantiate,
  GetFMUstate, FreeInstance through ctypes keep RSS flat (they grew it by 1.4-2.9 KiB per cycle).
"""

import json

import pytest
from fmu_helpers import CASES, VERSIONS, run_isolated, unzipped

RESTART = r"""
import json, math, sys
from fmu_helpers import Slave

V, M, MODE, PATH = sys.argv[1:5]
DT = 0.01

def drive(s, k0, k1):
    r0 = [float(v.start) for v in s.md.modelVariables if v.name.startswith("rest_length[")]
    vrs = s.vr_list("rest_length")
    out = []
    for k in range(k0, k1):
        s.set_vr(vrs, [r * (1 - 0.03 * abs(math.sin(0.7 * k + j))) for j, r in enumerate(r0)])
        s.step(DT)
        out.append([v.hex() for v in s.outputs()])
    return out

if MODE == "first":
    s = Slave(V, M, "first")
    s.init({"noise": True, "noise_seed": 11})
    drive(s, 0, 30)
    state = s.get_state()
    blob = s.serialize(state)
    rest = drive(s, 30, 60)
    json.dump({"blob": bytes(blob).hex(), "uninterrupted": rest}, open(PATH, "w"))
else:
    d = json.load(open(PATH))
    s = Slave(V, M, "restarted")          # instantiate only: no setup/initialization calls
    state = s.deserialize(bytes.fromhex(d["blob"]))
    s.set_state(state)
    t = 0.0
    for _ in range(30):
        t += DT                               # the master's time, accumulated as in "first"
    s.t = t
    json.dump({"restarted": drive(s, 30, 60)}, open(PATH + ".out", "w"))
print("CASE-OK")
"""

HELD_STATES = r"""
import ctypes, os, sys
from fmu_helpers import unzipped

V, M = sys.argv[1:3]
d, md = unzipped(V, M)
plat = "linux64" if V == "fmi2" else "x86_64-linux"
lib = ctypes.CDLL(os.path.join(d, "binaries", plat, M + ".so"))
token = md.guid.encode()

def rss():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")

if V == "fmi2":
    class Callbacks(ctypes.Structure):
        _fields_ = [("logger", ctypes.c_void_p), ("allocateMemory", ctypes.c_void_p),
                    ("freeMemory", ctypes.c_void_p), ("stepFinished", ctypes.c_void_p),
                    ("componentEnvironment", ctypes.c_void_p)]
    cb = Callbacks()
    inst = lib.fmi2Instantiate
    inst.restype = ctypes.c_void_p
    inst.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_void_p,
                     ctypes.c_int, ctypes.c_int]
    new = lambda: inst(b"held", 1, token, b"", ctypes.byref(cb), 0, 0)
    get, free = lib.fmi2GetFMUstate, lib.fmi2FreeInstance
else:
    inst = lib.fmi3InstantiateCoSimulation
    inst.restype = ctypes.c_void_p
    inst.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_bool, ctypes.c_bool,
                     ctypes.c_bool, ctypes.c_bool, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p,
                     ctypes.c_void_p, ctypes.c_void_p]
    new = lambda: inst(b"held", token, b"", False, False, False, False, None, 0, None, None, None)
    get, free = lib.fmi3GetFMUState, lib.fmi3FreeInstance
get.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_void_p)]
get.restype = ctypes.c_int
free.argtypes = [ctypes.c_void_p]
free.restype = None

def cycle():
    c = new()
    assert c
    for _ in range(2):                        # two states held, never freed by the importer
        s = ctypes.c_void_p()
        assert get(c, ctypes.byref(s)) == 0 and s.value
    free(c)

for _ in range(1000):                         # warm-up: allocator pools, lazy statics
    cycle()
base = rss()
for _ in range(10000):
    cycle()
growth = rss() - base
print("RSS growth", growth)
assert growth < 256 * 1024, f"RSS grew by {growth} bytes over 10 000 cycles"
print("CASE-OK")
"""


def run_script(code, *args):
    output = run_isolated(code, *args, timeout=300)
    assert "CASE-OK" in output, output
    return output


@pytest.mark.parametrize("version,model", CASES)
def test_a_state_restored_in_a_new_process_continues_bit_identically(version, model, tmp_path):
    unzipped(version, model)  # fails early with a clear message if the FMU is missing
    path = str(tmp_path / "state.json")
    run_script(RESTART, version, model, "first", path)
    run_script(RESTART, version, model, "restart", path)
    expected = json.load(open(path))["uninterrupted"]
    got = json.load(open(path + ".out"))["restarted"]
    assert len(got) == 30
    assert got == expected


@pytest.mark.slow
@pytest.mark.parametrize("version", VERSIONS)
def test_free_instance_frees_the_states_the_importer_still_holds(version):
    unzipped(version, "UltraSpine2D")
    run_script(HELD_STATES, version, "UltraSpine2D")
