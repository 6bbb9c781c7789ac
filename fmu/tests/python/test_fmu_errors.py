"""Bad inputs and illegal calls, each in a process of its own that must exit normally
(fmu_helpers.run_isolated): the FMU returns Error with a message naming the variable and
value, the state stays unchanged, and no call crashes the host (a crash would show as a
non-zero exit code)."""

import sys

import pytest
from fmu_helpers import run_isolated

PRELUDE = """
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
"""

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
    # -- issue 14 --------------------------------------------------------------------------
    "issue14_non_finite_output_is_discarded_with_a_message": """
s = Slave(V, M); s.enter_init(); s.set({"initial_state[1]": 1e307}); s.exit_init()
get = "fmi2GetReal" if V == "fmi2" else "fmi3GetFloat64"
expect_error(lambda: s.get_vr([s.vrs["tension[1]"]]), s, get + ": tension[1] = ", "is not finite", status=2)
assert s.get_vr([s.vrs["state[1]"]]) == [1e307]
""",
    "issue14_step_past_the_stop_time_is_an_error": """
s = Slave(V, M)
if V == "fmi2":
    s.fmu.setupExperiment(startTime=0.0, stopTime=0.05); s.fmu.enterInitializationMode()
else:
    s.fmu.enterInitializationMode(startTime=0.0, stopTime=0.05)
s.exit_init()
for _ in range(5):
    s.step(0.01)
before = s.outputs()
expect_error(lambda: s.step(0.01), s, "DoStep: currentCommunicationPoint + communicationStepSize", "past the stop time 0.05")
assert s.outputs() == before
""",
    "issue14_internal_step_floor_and_step_limit": """
g = Slave(V, M); g.enter_init()
expect_error(lambda: g.set({"internal_step": 1e-12}), g, "internal_step = ", "must be >= 1e-9 s")
expect_error(lambda: g.set({"max_internal_steps_per_communication_step": 0}), g, "must be >= 1")
g.set({"max_internal_steps_per_communication_step": 10}); g.exit_init()
before = g.outputs()
expect_error(lambda: g.step(11 * H[M]), g, "needs 11 internal steps", "max_internal_steps_per_communication_step = 10")
assert g.outputs() == before
g.step(10 * H[M])
s = started()
expect_error(lambda: s.step(1e7), s, "more than max_internal_steps_per_communication_step = 10000000")
""",
    "issue14_every_unsupported_status_kind_is_logged": """
if V == "fmi2":
    s = started(); c = s.fmu.component
    for name, ctype, ok_kind in [("fmi2GetStatus", ctypes.c_int, 0), ("fmi2GetRealStatus", ctypes.c_double, 2),
                                 ("fmi2GetIntegerStatus", ctypes.c_int, None), ("fmi2GetBooleanStatus", ctypes.c_int, 3),
                                 ("fmi2GetStringStatus", ctypes.c_char_p, None)]:
        f = getattr(s.fmu.dll, name)
        f.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.POINTER(ctype)]
        f.restype = ctypes.c_int
        for kind in (-1, 0, 1, 2, 3, 4):
            n = len(s.messages)
            st = f(c, kind, ctypes.byref(ctype()))
            if kind == ok_kind:
                assert st == 0 and len(s.messages) == n, (name, kind, st, s.messages[n:])
            else:
                assert st == 2, (name, kind, st)
                assert len(s.messages) == n + 1 and s.messages[-1].startswith(name + ": status kind "), (name, kind, s.messages[n:])
""",
    "issue14_messages_carry_the_function_prefix": """
s = Slave(V, M)
if V == "fmi2":
    expect_error(lambda: s.fmu.setupExperiment(startTime=float("nan")), s, "fmi2SetupExperiment: startTime = NaN: not finite")
    expect_error(lambda: s.fmu.setupExperiment(startTime=1.0, stopTime=0.5), s, "fmi2SetupExperiment: stopTime = 0.5")
else:
    expect_error(lambda: s.fmu.enterInitializationMode(startTime=float("nan")), s, "fmi3EnterInitializationMode: startTime = NaN")
s.init(); s.step(H[M])
step = "fmi2DoStep" if V == "fmi2" else "fmi3DoStep"
expect_error(lambda: s.fmu.doStep(currentCommunicationPoint=5.0, communicationStepSize=H[M]), s, step + ": currentCommunicationPoint = 5")
assert s.messages and all(m.startswith(V) for m in s.messages), s.messages
w = Slave.__new__(Slave)
try:
    w.__init__(V, M, token="{00000000-0000-0000-0000-000000000000}")
except Exception:
    pass
else:
    raise AssertionError("instantiated with a wrong token")
inst = "fmi2Instantiate" if V == "fmi2" else "fmi3InstantiateCoSimulation"
assert w.messages and w.messages[0].startswith(inst + ": wrong GUID / instantiation token"), w.messages
""",
    "issue14_deserialized_state_with_a_bad_rest_length_is_refused": """
import struct
def fnv1a(b):
    h = 0xcbf29ce484222325
    for x in b:
        h = ((h ^ x) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h
s = started()
st = s.get_state(); blob = bytearray(s.serialize(st)); before = s.outputs()
assert struct.unpack_from("<I", blob, 8)[0] == 2 and blob[13] == 2  # format version 2, phase step
ns = struct.unpack_from("<I", blob, 14)[0]
for value, text in [(float("nan"), "rest_length[1] = NaN: not finite"), (0.0, "rest_length[1] = 0: must be > 0"),
                    (-1.0, "rest_length[1] = -1: must be > 0")]:
    bad = bytearray(blob[:-8])
    struct.pack_into("<d", bad, 79 + 8 * ns, value)
    bad += struct.pack("<Q", fnv1a(bad))
    expect_error(lambda: s.deserialize(bytes(bad)), s, "serialized state rejected", text)
old = bytearray(blob[:-8]); struct.pack_into("<I", old, 8, 1); old += struct.pack("<Q", fnv1a(old))
expect_error(lambda: s.deserialize(bytes(old)), s, "format version 1 is not supported")
assert s.outputs() == before
s.free_state(st)
""",
}

if sys.platform != "linux":  # pragma: no cover
    pytest.skip("Linux binaries only", allow_module_level=True)


@pytest.mark.slow
@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
@pytest.mark.parametrize("model", ["UltraSpine2D", "UltraSpine3D"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_error_case_in_subprocess(case, version, model):
    output = run_isolated(PRELUDE + CASES[case] + "\nprint('CASE-OK')\n", version, model)
    assert "CASE-OK" in output, output


def test_a_crash_in_an_isolated_script_fails_with_its_signal_and_output():
    """The cases above rely on it: a script that takes its process down (here a read of
    address 0, as a bad FMU call would) is reported by its exit code with what it printed,
    and the test process goes on."""
    with pytest.raises(AssertionError, match=r"exit -11\nbefore the crash"):
        run_isolated("import ctypes, sys\nprint('before the crash', flush=True)\nctypes.string_at(0)")
    with pytest.raises(AssertionError, match="did not end within 1 s"):
        run_isolated("import time\ntime.sleep(30)", timeout=1)
