"""Bad inputs and illegal calls, each in a subprocess that must exit normally: the FMU
returns Error with a message naming the variable and value, the state stays unchanged, and
no call crashes the host (a crash would show as a non-zero exit code)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent

PRELUDE = '''
import ctypes, math, sys
from fmpy.fmi1 import FMICallException
from fmu_helpers import Slave, H

V, M = sys.argv[1], sys.argv[2]

def expect_error(fn, s, *texts, status=3):
    n = len(s.messages)
    try:
        fn()
    except FMICallException as e:
        assert e.status == status, (e.status, s.messages[n:])
    else:
        raise AssertionError("the call did not fail")
    new = " | ".join(s.messages[n:])
    for t in texts:
        assert t in new, (t, new)

def started(start=None):
    s = Slave(V, M)
    s.init(start)
    s.step(H[M])
    return s
'''

CASES = {
    "nan_rest_length": """
s = started()
before = s.outputs(); u = s.get_vr(s.vr_list("rest_length"))
expect_error(lambda: s.set({"rest_length[2]": float("nan")}), s, "rest_length[2] = NaN")
assert s.outputs() == before and s.get_vr(s.vr_list("rest_length")) == u
s.step(H[M])
""",
    "infinite_rest_length": """
s = started()
before = s.outputs()
expect_error(lambda: s.set({"rest_length[1]": float("inf")}), s, "rest_length[1] = inf", "not finite")
assert s.outputs() == before
""",
    "non_positive_rest_length_in_the_physical_variant": """
s = started()
before = s.outputs()
expect_error(lambda: s.set({"rest_length[3]": 0.0}), s, "rest_length[3] = 0", "> 0")
expect_error(lambda: s.set({"rest_length[4]": -0.05}), s, "rest_length[4] = -0.05")
assert s.outputs() == before
""",
    "negative_rest_length_in_the_legacy_variant_is_accepted": """
from fmu_helpers import LEGACY
s = Slave(V, M); s.enter_init(); s.set(LEGACY[M]); s.set({"rest_length[1]": -0.05}); s.exit_init()
s.step(LEGACY[M]["internal_step"])
assert all(math.isfinite(v) for v in s.outputs())
""",
    "nan_and_negative_parameters": """
s = started()
before = s.outputs()
expect_error(lambda: s.set({"stiffness": float("nan")}), s, "stiffness", "NaN")
expect_error(lambda: s.set({"damping": -3.0}), s, "damping", "-3")
assert s.outputs() == before
g = Slave(V, M); g.enter_init()
expect_error(lambda: g.set({"node_mass": 0.0}), g, "node_mass", "0")
expect_error(lambda: g.set({"internal_step": float("inf")}), g, "internal_step", "inf")
expect_error(lambda: g.set({"gravity": float("nan")}), g, "gravity", "NaN")
expect_error(lambda: g.set({"initial_state[2]": float("nan")}), g, "initial_state[2]", "NaN")
expect_error(lambda: g.set({"variant": 3}), g, "variant = 3")
expect_error(lambda: g.set({"integrator": 9}), g, "integrator = 9")
expect_error(lambda: g.set({"noise_seed": -1}), g, "noise_seed = -1")
g.exit_init(); g.step(H[M])
""",
    "fixed_parameter_and_output_cannot_be_set_in_step_mode": """
s = started()
expect_error(lambda: s.set({"gravity": 9.0}), s, "gravity")
expect_error(lambda: s.set({"state[1]": 0.0}), s, "state[1]", "cannot be set")
expect_error(lambda: s.set({"tension[1]": 0.0}), s, "tension[1]")
""",
    "unknown_value_references": """
s = started()
expect_error(lambda: s.get_vr([123456]), s, "unknown value reference 123456")
expect_error(lambda: s.set_vr([99999], [1.0]), s, "unknown value reference 99999")
expect_error(lambda: s.directional([s.vrs["tension[1]"]], [55555], [1.0]), s, "55555")
expect_error(lambda: s.directional([s.vrs["tension[1]"]], [s.vrs["stiffness"]], [1.0]), s, "stiffness")
""",
    "illegal_call_order": """
s = Slave(V, M)
expect_error(lambda: s.step(H[M]), s, "illegal call sequence")
expect_error(lambda: s.exit_init(), s, "illegal call sequence")
expect_error(lambda: s.get_vr([s.vrs["state[1]"]]), s, "illegal call sequence")
s.init()
expect_error(lambda: s.fmu.enterInitializationMode(), s, "illegal call sequence")
s.step(H[M]); s.fmu.terminate()
expect_error(lambda: s.step(H[M]), s, "illegal call sequence")
s.reset(); s.init(); s.step(H[M])
""",
    "bad_communication_step": """
s = started()
expect_error(lambda: s.fmu.doStep(currentCommunicationPoint=s.t, communicationStepSize=-1.0), s, "communicationStepSize = -1")
expect_error(lambda: s.fmu.doStep(currentCommunicationPoint=s.t, communicationStepSize=float("nan")), s, "communicationStepSize = NaN")
expect_error(lambda: s.fmu.doStep(currentCommunicationPoint=5.0, communicationStepSize=H[M]), s, "currentCommunicationPoint = 5")
""",
    "wrong_and_missing_token_give_null": """
for token, text in [("{00000000-0000-0000-0000-000000000000}", "wrong"), ("", "missing")]:
    try:
        Slave(V, M, token=token)
    except Exception as e:
        assert "instantiate" in str(e).lower(), e
    else:
        raise AssertionError("instantiation with a wrong token succeeded")
""",
    "zero_counts_with_null_arrays_are_ok_and_null_with_counts_are_errors": """
s = started()
c = s.fmu.component
if V == "fmi2":
    f = s.fmu.dll.fmi2GetReal
    f.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p]
    assert f(c, None, 0, None) == 0
    assert f(c, None, 2, None) == 3
    g = s.fmu.dll.fmi2SetString
    g.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p]
    assert g(c, None, 0, None) == 0
else:
    f = s.fmu.dll.fmi3GetFloat64
    f.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p, ctypes.c_size_t]
    assert f(c, None, 0, None, 0) == 0
    assert f(c, None, 2, None, 2) == 3
    vr = (ctypes.c_uint32 * 1)(s.vrs["state[1]"]); out = (ctypes.c_double * 2)()
    assert f(c, vr, 1, out, 2) == 3
    assert "nValues" in s.messages[-1], s.messages
    g = s.fmu.dll.fmi3GetInt64
    g.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p, ctypes.c_size_t]
    assert g(c, None, 0, None, 0) == 0
assert any("NULL" in m for m in s.messages), s.messages
name = "fmi2DoStep" if V == "fmi2" else "fmi3Terminate"
h = getattr(s.fmu.dll, name); h.argtypes = [ctypes.c_void_p] + ([ctypes.c_double, ctypes.c_double, ctypes.c_int] if V == "fmi2" else [])
assert (h(None, 0.0, 1e-3, 1) if V == "fmi2" else h(None)) == 3
""",
    "corrupt_serialized_state": """
s = started()
st = s.get_state(); blob = bytearray(s.serialize(st)); before = s.outputs()
blob[20] ^= 0xFF
expect_error(lambda: s.deserialize(bytes(blob)), s, "checksum")
expect_error(lambda: s.deserialize(b"not a state"), s, "magic")
expect_error(lambda: s.deserialize(bytes(blob[:-3])), s, "truncated")
assert s.outputs() == before
s.free_state(st)
""",
    "unsupported_functions_log_and_return_error": """
s = started()
if V == "fmi2":
    expect_error(lambda: s.fmu.cancelStep(), s, "not supported")
    expect_error(lambda: s.fmu.setRealInputDerivatives([s.vrs["rest_length[1]"]], [1], [0.0]), s, "canInterpolateInputs")
else:
    expect_error(lambda: s.fmu.enterEventMode(), s, "Co-Simulation instance")
    expect_error(lambda: s.fmu.enterConfigurationMode(), s, "not supported")
    expect_error(lambda: s.fmu.getOutputDerivatives([s.vrs["state[1]"]], [1]), s, "maxOutputDerivativeOrder")
s.step(H[M])
""",
    "debug_logging_categories": """
s = started()
s.fmu.setDebugLogging(True, ["logEvents", "logAll"])
s.reset(); s.init()
assert any("initialized" in m for m in s.messages), s.messages
expect_error(lambda: s.fmu.setDebugLogging(True, ["noSuchCategory"]), s, "noSuchCategory")
s.fmu.setDebugLogging(False, [])
""",
    "unknown_interface_types_are_refused": """
from fmu_helpers import unzipped
d, md = unzipped(V, M)
s = Slave(V, M)
if V == "fmi2":
    f = s.fmu.dll.fmi2Instantiate
    f.restype = ctypes.c_void_p
    f.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int, ctypes.c_int]
    assert f(b"x", 7, md.guid.encode(), b"", ctypes.addressof(s._cb), 0, 0) is None
    assert any("fmuType = 7" in m for m in s.messages), s.messages
else:
    f = s.fmu.dll.fmi3InstantiateScheduledExecution
    f.restype = ctypes.c_void_p
    f.argtypes = [ctypes.c_char_p] * 3 + [ctypes.c_bool] * 2 + [ctypes.c_void_p] * 5
    assert f(b"x", md.guid.encode(), b"", False, False, None, None, None, None, None) is None
""",
    "model_exchange_calls_on_a_co_simulation_instance_and_vice_versa": """
from fmu_helpers import unzipped
from fmpy.fmi2 import FMU2Model
from fmpy.fmi3 import FMU3Model
s = started()
ev = s.fmu.dll.fmi2EnterEventMode if V == "fmi2" else s.fmu.dll.fmi3EnterEventMode
ev.argtypes = [ctypes.c_void_p]
assert ev(s.fmu.component) == 3
assert "Co-Simulation instance" in s.messages[-1], s.messages
d, md = unzipped(V, M)
cls = FMU2Model if V == "fmi2" else FMU3Model
me = cls(guid=md.guid, unzipDirectory=d, modelIdentifier=M, instanceName="me")
me.instantiate()
if V == "fmi2":
    me.setupExperiment(startTime=0.0)
me.enterInitializationMode(); me.exitInitializationMode()
name = "fmi2DoStep" if V == "fmi2" else "fmi3EnterStepMode"
h = getattr(me.dll, name)
if V == "fmi2":
    h.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
    assert h(me.component, 0.0, 1e-3, 1) == 3
else:
    h.argtypes = [ctypes.c_void_p]
    assert h(me.component) == 3
ns = len([v for v in md.modelVariables if v.name.startswith("state[")])
x = (ctypes.c_double * ns)(*([float("nan")] * ns))
g = me.dll.fmi2SetContinuousStates if V == "fmi2" else me.dll.fmi3SetContinuousStates
g.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t]
assert g(me.component, x, ns) == 3
me.terminate(); me.freeInstance()
""",
}

if sys.platform != "linux":  # pragma: no cover
    pytest.skip("Linux binaries only", allow_module_level=True)


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
@pytest.mark.parametrize("model", ["UltraSpine2D", "UltraSpine3D"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_error_case_in_subprocess(case, version, model):
    code = PRELUDE + CASES[case] + "\nprint('CASE-OK')\n"
    env = dict(os.environ, PYTHONPATH=str(HERE) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    r = subprocess.run([sys.executable, "-c", code, version, model], capture_output=True, text=True,
                       env=env, cwd=HERE, timeout=120)
    assert r.returncode == 0, f"exit {r.returncode}\n{r.stdout}\n{r.stderr}"
    assert "CASE-OK" in r.stdout, r.stdout + r.stderr
