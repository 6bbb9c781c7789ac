"""Shared helpers of the FMU tests: where the FMUs are, one wrapper over fmpy's FMI 2 and FMI 3
co-simulation classes so that every test runs against both versions, and the isolated runs of
scripts that must not take the test process down with them.

pytest is imported only where it is used: the isolated scripts import this module, and pytest
would be two thirds of its import time."""

import atexit
import multiprocessing
import os
import shutil
import sys
import tempfile
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi3 import FMU3Slave

ROOT = Path(__file__).resolve().parents[3]
DIST = Path(os.environ.get("ULTRASPINE_DIST", ROOT / "dist"))
VERSIONS = ["fmi2", "fmi3"]
MODELS = ["UltraSpine2D", "UltraSpine3D"]
CASES = [(v, m) for v in VERSIONS for m in MODELS]
# Physical defaults: internal step and the default experiment's communication step.
H = {"UltraSpine2D": 1e-3, "UltraSpine3D": 1e-4}
LEGACY = {  # variant = 1 with the matching integrator and internal step
    "UltraSpine2D": {"variant": 1, "integrator": 0, "internal_step": 1e-5},
    "UltraSpine3D": {"variant": 1, "integrator": 2, "internal_step": 1e-3},
}


def fmu_path(version, model):
    p = DIST / version / f"{model}.fmu"
    if not p.exists():
        import pytest

        pytest.fail(f"{p} is missing: run `make fmu` (cargo run -p xtask -- fmu) first")
    return str(p)


_unzipped = {}


def unzipped(version, model):
    """One extraction per FMU per process, removed when the process exits. (The isolated
    scripts never reach pytest's session hooks: `atexit` and `run_isolated` cover them.)"""
    key = (version, model)
    if key not in _unzipped:
        if not _unzipped:
            atexit.register(cleanup)
        d = tempfile.mkdtemp(prefix=f"ultraspine_{version}_{model}_")
        extract(fmu_path(version, model), d)
        _unzipped[key] = (d, read_model_description(d))
    return _unzipped[key]


def cleanup():
    for d, _ in _unzipped.values():
        shutil.rmtree(d, ignore_errors=True)
    _unzipped.clear()


class Slave:
    """A co-simulation instance of either FMI version, with its log captured."""

    def __init__(self, version, model, name="instance", token=None):
        self.version, self.model = version, model
        d, md = unzipped(version, model)
        self.md = md
        self.vrs = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.messages = []
        self.t = 0.0
        token = md.guid if token is None else token
        mid = md.coSimulation.modelIdentifier
        if version == "fmi2":
            self.fmu = FMU2Slave(guid=token, unzipDirectory=d, modelIdentifier=mid, instanceName=name)
            cb = fmi2CallbackFunctions()

            def log(env, inst, status, category, message):
                self.messages.append(message.decode().replace("%%", "%"))

            from fmpy import calloc, free

            cb.logger = fmi2CallbackLoggerTYPE(log)
            cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
            cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
            self._cb = cb
            self.fmu.instantiate(callbacks=cb)
        else:
            self.fmu = FMU3Slave(guid=token, unzipDirectory=d, modelIdentifier=mid, instanceName=name)

            def log3(env, status, category, message):
                self.messages.append(message.decode())

            self._log3 = log3
            self.fmu.instantiate(logMessage=log3)

    # -- lifecycle -------------------------------------------------------------------------
    def enter_init(self):
        if self.version == "fmi2":
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=0.0)

    def exit_init(self):
        self.fmu.exitInitializationMode()

    def init(self, start_values=None):
        self.enter_init()
        if start_values:
            self.set(start_values)
        self.exit_init()
        self.t = 0.0

    def reset(self):
        self.fmu.reset()
        self.t = 0.0

    def free(self):
        self.fmu.freeInstance()

    def step(self, dt):
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=dt)
        self.t += dt

    # -- values ----------------------------------------------------------------------------
    def set(self, values):
        """Set {name: value}, grouped by type (ints/bools handled)."""
        groups = {}
        for name, v in values.items():
            groups.setdefault(self.types[name], []).append((self.vrs[name], v))
        for ty, items in groups.items():
            vrs = [i[0] for i in items]
            vals = [i[1] for i in items]
            if ty in ("Real", "Float64"):
                (self.fmu.setReal if self.version == "fmi2" else self.fmu.setFloat64)(vrs, [float(x) for x in vals])
            elif ty in ("Integer", "Int32"):
                (self.fmu.setInteger if self.version == "fmi2" else self.fmu.setInt32)(vrs, [int(x) for x in vals])
            else:
                self.fmu.setBoolean(vrs, [bool(x) for x in vals])

    def set_vr(self, vrs, values):
        (self.fmu.setReal if self.version == "fmi2" else self.fmu.setFloat64)(list(vrs), list(values))

    def get_vr(self, vrs):
        return list((self.fmu.getReal if self.version == "fmi2" else self.fmu.getFloat64)(list(vrs)))

    def names(self, prefix):
        return [n for n in self.vrs if n.startswith(prefix + "[")]

    def vr_list(self, prefix):
        return [self.vrs[n] for n in self.names(prefix)]

    def outputs(self):
        return self.get_vr(self.vr_list("state") + self.vr_list("tension") + self.vr_list("cable_length"))

    # -- FMU state -------------------------------------------------------------------------
    def get_state(self):
        return self.fmu.getFMUState()

    def set_state(self, s):
        self.fmu.setFMUState(s)

    def free_state(self, s):
        self.fmu.freeFMUState(s)

    def serialize(self, s):
        return (self.fmu.serializeFMUstate if self.version == "fmi2" else self.fmu.serializeFMUState)(s)

    def deserialize(self, b):
        return (self.fmu.deSerializeFMUstate if self.version == "fmi2" else self.fmu.deserializeFMUState)(b)

    def directional(self, unknowns, knowns, seed):
        return list(self.fmu.getDirectionalDerivative(list(unknowns), list(knowns), list(seed)))


def rss_bytes():
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


# -- isolated scripts ------------------------------------------------------------------------
# A script that may crash its process (an error case, a restart in a new process, an RSS
# count) runs in a child forked from multiprocessing's fork server, which has imported fmpy
# (and numpy) once: a child costs milliseconds where a fresh interpreter
# took 0.75 s to import them, and the 88 error cases were the FMU suite's longest file. The
# child is still a process of its own: no FMU was ever loaded in the server, and a crash or a
# hang ends the child only, as the exit code the caller checks.
# fmpy's modules are what take the time; this module is listed too, but Python 3.11's fork
# server does not apply the caller's sys.path before its preload (3.12's does), so there it
# fails quietly and each child imports it (in 2 ms) from fmpy's preloaded modules.
FORK_SERVER_PRELOAD = ["fmpy", "fmpy.fmi2", "fmpy.fmi3", "fmpy.model_description", "fmu_helpers"]


def run_isolated(code, *args, timeout=120):
    """Run ``code`` as ``python -c code *args`` would, in a forked child; return what it printed
    (stdout and stderr). Fails with the exit code and the output unless the child exits 0."""
    forks = multiprocessing.get_context("forkserver")
    with tempfile.TemporaryDirectory(prefix="ultraspine_isolated_") as d:
        log = os.path.join(d, "output")
        child = forks.Process(target=_run_script, args=(code, list(args), log))
        child.start()
        child.join(timeout)
        if child.exitcode is None:
            child.kill()
            child.join()
            raise AssertionError(f"the script did not end within {timeout} s")
        output = Path(log).read_text(errors="replace") if os.path.exists(log) else ""
    assert child.exitcode == 0, f"exit {child.exitcode}\n{output}"
    return output


def _run_script(code, argv, log):
    """The forked child's body: stdout and stderr into ``log`` (a crash keeps what was written),
    ``sys.argv`` as ``python -c`` sets it, and this process's FMU extractions removed at the end
    as ``atexit`` would (a multiprocessing child leaves with ``os._exit``)."""
    fd = os.open(log, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    sys.stdout.flush()
    sys.stderr.flush()
    os.dup2(fd, 1)
    os.dup2(fd, 2)
    os.close(fd)
    sys.argv = ["-c", *argv]
    try:
        exec(compile(code, "<isolated script>", "exec"), {"__name__": "__main__"})
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        cleanup()
