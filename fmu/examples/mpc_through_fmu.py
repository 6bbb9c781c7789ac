"""MPC through the FMU: the reference-input MPC drives the 2D FMU in fmpy.

The controller is the Rust `reference-mpc` of `ultraspine` (the same QP code as the native
closed loop); everything it needs about the plant comes through the FMU's FMI interface only:

* the plant is a **co-simulation** instance of ``UltraSpine2D.fmu``: at every control step the
  state is read from its outputs ``state[i]``, the linearisation input ū from its inputs
  ``rest_length[j]`` (the rest lengths it is holding), the new rest lengths are set and
  ``doStep`` advances one control period;
* the MPC's prediction model is the linearisation x⁺ ≈ A x + B u + c of one control period of
  that plant at (x_t, ū). A co-simulation step is a map the FMU does not differentiate: its
  directional derivatives are those of the continuous dynamics (knowns ``state[i]``,
  ``rest_length[j]``; unknowns ``der(state[i])``, ...). So a **model-exchange** instance of
  the same FMU is the linearisation oracle: the map's Jacobians are pushed through the
  FMU's declared integrator (parameters ``integrator``, ``internal_step``; forward Euler or
  RK4) stage by stage, each stage's state set with ``SetContinuousStates``, its derivative
  read with ``GetDerivatives``, and ∂der(state)/∂(state, rest_length) applied to the tangent
  directions with ``GetDirectionalDerivative`` (one call per direction: 10 per stage in 2D).
  That is forward-mode differentiation of the step: the FMU applies the core's stage
  Jacobian along each direction with the products of the core's discrete Jacobian, and the
  stages are combined in its order, so A and B come out bit for bit as the native ones;
* the map's value x⁺ = F(x_t, ū) is probed on the plant itself: ``GetFMUState``, ``doStep``,
  read the outputs, ``SetFMUState`` (``--value stages`` takes it from the oracle's stages
  instead; both agree bit for bit).

A and B and x⁺ go to ``Controller.act_with_model``, which forms c = x⁺ − A x − B ū in Rust
as the native controller does and runs the same QP. The native closed loop
(``Controller.act`` on ``ultraspine.Simulator``) runs next to it, and the script prints both
tracking errors, the largest state difference between the two loops and the time per step.

Run (after ``make fmu`` and building the ``ultraspine`` extension, ``make env-develop``)::

    .venv/bin/python fmu/examples/mpc_through_fmu.py                 # FMI 2, whole bend2d
    .venv/bin/python fmu/examples/mpc_through_fmu.py --fmi 3 --steps 100 --repeat 5

It exits with status 1 if the two closed loops differ at all.
"""

from __future__ import annotations

import argparse
import ctypes
import json
import shutil
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Model, FMU2Slave
from fmpy.fmi3 import FMU3Model, FMU3Slave
from ultraspine import _core

ROOT = Path(__file__).resolve().parents[2]
TASK = "bend2d"
EULER, RK4 = 0, 1


class _Instance:
    """One fmpy instance (FMI 2 or 3, co-simulation or model exchange) with the few calls the
    loop needs, on preallocated ctypes buffers (the raw FMI functions of fmpy's low-level
    classes; every call is status-checked by fmpy and raises on Error)."""

    def __init__(self, unzipped: str, md, version: str, kind: str, name: str):
        self.version, self.kind = version, kind
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.ns = sum(1 for v in md.modelVariables if v.name.startswith("state["))
        self.nu = sum(1 for v in md.modelVariables if v.name.startswith("rest_length["))
        self.state_vrs = [self.vr[f"state[{i + 1}]"] for i in range(self.ns)]
        self.input_vrs = [self.vr[f"rest_length[{j + 1}]"] for j in range(self.nu)]
        self.der_vrs = [self.vr[f"der(state[{i + 1}])"] for i in range(self.ns)]
        self.messages: list[str] = []  # FMI 3 log (FMI 2: fmpy's default logger prints)
        mid = (md.coSimulation if kind == "cs" else md.modelExchange).modelIdentifier
        if version == "fmi2":
            cls = FMU2Slave if kind == "cs" else FMU2Model
            self.fmu = cls(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=mid, instanceName=name)
            self.fmu.instantiate()
            self._get_real, self._set_real = self.fmu.fmi2GetReal, self.fmu.fmi2SetReal
            self.vref = ctypes.c_uint  # fmi2ValueReference
        else:
            cls = FMU3Slave if kind == "cs" else FMU3Model
            self.fmu = cls(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=mid, instanceName=name)
            self.fmu.instantiate(logMessage=lambda *a: self.messages.append(a[-1].decode()))
            self._get_real, self._set_real = self.fmu.fmi3GetFloat64, self.fmu.fmi3SetFloat64
            self.vref = ctypes.c_uint32  # fmi3ValueReference
        self.c = self.fmu.component
        self._vrs = {}  # value-reference tuple -> (ctypes refs, ctypes value buffer)

    def _vr_array(self, vrs):
        key = tuple(vrs)
        if key not in self._vrs:
            self._vrs[key] = ((self.vref * len(vrs))(*vrs), (ctypes.c_double * len(vrs))())
        return self._vrs[key]

    def get(self, vrs) -> np.ndarray:
        refs, out = self._vr_array(vrs)
        if self.version == "fmi2":
            self._get_real(self.c, refs, len(vrs), out)
        else:
            self._get_real(self.c, refs, len(vrs), out, len(vrs))
        return np.array(out, dtype=float)

    def set(self, vrs, values) -> None:
        refs, buf = self._vr_array(vrs)
        for i, v in enumerate(values):
            buf[i] = float(v)
        if self.version == "fmi2":
            self._set_real(self.c, refs, len(vrs), buf)
        else:
            self._set_real(self.c, refs, len(vrs), buf, len(vrs))

    def get_int(self, name: str) -> int:
        vr = [self.vr[name]]
        return int((self.fmu.getInteger if self.version == "fmi2" else self.fmu.getInt32)(vr)[0])

    def initialize(self, values: dict[str, float]) -> None:
        """Initialization mode with these start values, then step (CS) / continuous-time (ME)
        mode."""
        if self.version == "fmi2":
            self.fmu.setupExperiment(startTime=0.0)
            self.fmu.enterInitializationMode()
        else:
            self.fmu.enterInitializationMode(startTime=0.0)
        names = list(values)
        self.set([self.vr[n] for n in names], [values[n] for n in names])
        self.fmu.exitInitializationMode()
        if self.kind == "me":
            if self.version == "fmi2":
                while self.fmu.newDiscreteStates()[0]:
                    pass
            else:
                while self.fmu.updateDiscreteStates()[0]:
                    pass
            self.fmu.enterContinuousTimeMode()

    def free(self) -> None:
        """Terminate (if that is still allowed) and free the instance."""
        try:
            self.fmu.terminate()
        except Exception:  # e.g. after an Error status; freeing is always allowed
            pass
        self.fmu.freeInstance()


class FmuPlant:
    """The co-simulation instance: the plant, stepped in control periods of `dt` (the
    communication point is n·dt, not a running sum)."""

    def __init__(self, inst: _Instance, dt: float):
        self.inst, self.dt, self.n = inst, dt, 0

    @property
    def t(self) -> float:
        return self.n * self.dt

    def state(self) -> np.ndarray:
        return self.inst.get(self.inst.state_vrs)

    def inputs(self) -> np.ndarray:
        return self.inst.get(self.inst.input_vrs)

    def set_inputs(self, u) -> None:
        self.inst.set(self.inst.input_vrs, u)

    def do_step(self) -> None:
        self.inst.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=self.dt)
        self.n += 1

    def probe_step(self) -> np.ndarray:
        """The state one control period ahead under the inputs held now, the plant left as it
        was (GetFMUState, doStep, outputs, SetFMUState, FreeFMUState)."""
        fmu = self.inst.fmu
        snap = fmu.getFMUState()
        fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=self.dt)
        x_next = self.state()
        fmu.setFMUState(snap)
        fmu.freeFMUState(snap)
        return x_next


class FmuLinearizer:
    """The model-exchange instance: the exact Jacobians of the plant's control period at
    (x, u), by pushing the tangent directions through the FMU's integrator with its
    directional derivatives."""

    def __init__(self, inst: _Instance, integrator: int, h: float, substeps: int):
        if integrator not in (EULER, RK4):
            raise ValueError(
                f"integrator {integrator} (legacy staging) lags tensions between stages, which the "
                "model-exchange interface does not expose; only forward Euler (0) and RK4 (1) are supported"
            )
        self.inst, self.integrator, self.h, self.substeps = inst, integrator, h, substeps
        ns, nu = inst.ns, inst.nu
        self.ns, self.nu = ns, nu
        self._x = (ctypes.c_double * ns)()
        self._xdot = (ctypes.c_double * ns)()
        knowns = inst.state_vrs + inst.input_vrs
        self._unknowns = (inst.vref * ns)(*inst.der_vrs)
        self._knowns = (inst.vref * len(knowns))(*knowns)
        self._seed = (ctypes.c_double * len(knowns))()
        self._sens = (ctypes.c_double * ns)()
        self._seed_np = np.ctypeslib.as_array(self._seed)
        self._sens_np = np.ctypeslib.as_array(self._sens)
        self._x_np = np.ctypeslib.as_array(self._x)
        self._xdot_np = np.ctypeslib.as_array(self._xdot)
        fmu = inst.fmu
        if inst.version == "fmi2":
            self._set_x = lambda: fmu.fmi2SetContinuousStates(inst.c, self._x, ns)
            self._get_xdot = lambda: fmu.fmi2GetDerivatives(inst.c, self._xdot, ns)
            nk = len(knowns)
            self._dd = lambda: fmu.fmi2GetDirectionalDerivative(
                inst.c, self._unknowns, ns, self._knowns, nk, self._seed, self._sens
            )
        else:
            self._set_x = lambda: fmu.fmi3SetContinuousStates(inst.c, self._x, ns)
            self._get_xdot = lambda: fmu.fmi3GetContinuousStateDerivatives(inst.c, self._xdot, ns)
            nk = len(knowns)
            self._dd = lambda: fmu.fmi3GetDirectionalDerivative(
                inst.c, self._unknowns, ns, self._knowns, nk, self._seed, nk, self._sens, ns
            )
        # Tangent directions of the inputs (constant over the period): the last nu knowns.
        self._du = np.hstack([np.zeros((nu, ns)), np.eye(nu)])

    def _eval(self, x: np.ndarray, dx: np.ndarray):
        """der(state) at (x, u) and its directional derivatives along every column of the
        tangent [dx; du]."""
        self._x_np[:] = x
        self._set_x()
        self._get_xdot()
        k = self._xdot_np.copy()
        ns = self.ns
        dk = np.empty_like(dx)
        for col in range(dx.shape[1]):
            self._seed_np[:ns] = dx[:, col]
            self._seed_np[ns:] = self._du[:, col]
            self._dd()
            dk[:, col] = self._sens_np
        return k, dk

    def linearize(self, x, u):
        """(x⁺, A, B) of one control period at (x, u): the value from the integrator's stages,
        A = ∂x⁺/∂x, B = ∂x⁺/∂u. The arithmetic mirrors the core's operation for operation: the
        value as `integrate` (stage = x + k·(h/2), x⁺ = x + (k1 + (k2 + k3)·2 + k4)·(h/6)), the
        tangent as `discrete_jacobian` (stage = X + K·(h/2), X⁺ = X + ((K1 + K2·2) + K3·2 + K4)·(h/6))
        with the FMU's directional derivatives as K = A·S + B·S_u."""
        ns, nu, h = self.ns, self.nu, self.h
        self.inst.set(self.inst.input_vrs, u)
        x = np.array(x, dtype=float)
        dx = np.hstack([np.eye(ns), np.zeros((ns, nu))])
        for _ in range(self.substeps):
            if self.integrator == EULER:
                k1, d1 = self._eval(x, dx)
                x = x + k1 * h
                dx = dx + d1 * h
                continue
            k1, d1 = self._eval(x, dx)
            k2, d2 = self._eval(x + k1 * (0.5 * h), dx + d1 * (0.5 * h))
            k3, d3 = self._eval(x + k2 * (0.5 * h), dx + d2 * (0.5 * h))
            k4, d4 = self._eval(x + k3 * h, dx + d3 * h)
            x = x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0)
            # The tangent's stages combine in the core's discrete-Jacobian order, which differs
            # from the value's: the kernel accumulates them as it goes.
            acc = d1 + d2 * 2.0
            acc = acc + d3 * 2.0
            dx = dx + (acc + d4) * (h / 6.0)
        return x, dx[:, :ns].copy(), dx[:, ns:].copy()


@dataclass
class Loop:
    """A closed-loop run: states x_0..x_T, inputs u_0..u_{T−1}, seconds per step by phase."""

    states: list = field(default_factory=list)
    inputs: list = field(default_factory=list)
    statuses: list = field(default_factory=list)
    times: dict = field(default_factory=dict)
    checks: dict = field(default_factory=dict)

    def tick(self, phase: str, seconds: float) -> None:
        self.times.setdefault(phase, []).append(seconds)

    def per_step(self) -> dict:
        return {k: float(np.mean(v)) for k, v in self.times.items()}


def fmu_path(version: str) -> Path:
    return ROOT / "dist" / version / "UltraSpine2D.fmu"


def controller(config: str | None = None):
    """The reference MPC, with its configuration: None (the defaults), a preset name or a
    ``.toml`` / ``.json`` file (the grammar of ``controllers/examples/acc2017.toml``). Only the
    ``exact`` formulation plans on an outside model. ValueError (naming the file, the key and
    the value) for a bad configuration."""
    spec = "reference-mpc" if config is None else f"reference-mpc@{config}"
    ctrl = _core.Controller(spec, TASK)
    if ctrl.config["formulation"] != "exact":
        raise ValueError(f'{config}: the FMU loop needs formulation "exact", got {ctrl.config["formulation"]!r}')
    return ctrl


def run_native(steps: int, config: str | None = None) -> Loop:
    """The native closed loop: `Controller.act` (the core's exact linearisation) on the
    simulator of the same task."""
    sim = _core.Simulator(TASK)
    ctrl = controller(config)
    ctrl.reset(0)
    loop = Loop()
    loop.states.append(sim.state())
    for step in range(steps):
        t0 = time.perf_counter()
        x = sim.state()
        t1 = time.perf_counter()
        u, diag = ctrl.act(x, step)
        t2 = time.perf_counter()
        sim.step(u)
        t3 = time.perf_counter()
        loop.tick("read state", t1 - t0)
        loop.tick("mpc", t2 - t1)
        loop.tick("plant step", t3 - t2)
        loop.tick("total", t3 - t0)
        loop.inputs.append(np.array(u))
        loop.statuses.append(diag["status"])
        loop.states.append(sim.state())
    return loop


def run_fmu(
    version: str, steps: int, value: str = "probe", path: Path | None = None, config: str | None = None
) -> Loop:
    """The closed loop through the FMU (see the module docstring). `value`: where x⁺ comes
    from, "probe" (a doStep of the plant between Get/SetFMUState) or "stages" (the oracle's
    integrator stages)."""
    if value not in ("probe", "stages"):
        raise ValueError(f"value must be 'probe' or 'stages', got {value!r}")
    path = fmu_path(version) if path is None else Path(path)
    if not path.exists():
        raise FileNotFoundError(f"{path} is missing: run `make fmu` first")
    task = _core.Simulator(TASK)  # the task's data only: initial state and input, period
    dt = task.control_period
    ctrl = controller(config)
    ctrl.reset(0)
    unzipped = tempfile.mkdtemp(prefix="ultraspine_mpc_fmu_")
    instances = []
    try:
        extract(str(path), unzipped)
        md = read_model_description(unzipped)
        cs = _Instance(unzipped, md, version, "cs", "plant")
        instances.append(cs)
        me = _Instance(unzipped, md, version, "me", "linearizer")
        instances.append(me)
        start = {f"initial_state[{i + 1}]": v for i, v in enumerate(task.initial_state())}
        start |= {f"rest_length[{j + 1}]": v for j, v in enumerate(task.initial_rest_lengths())}
        cs.initialize(start)
        me.initialize(start)
        h = float(cs.get([cs.vr["internal_step"]])[0])
        substeps = round(dt / h)
        if substeps < 1 or abs(substeps * h - dt) > 1e-9 * dt:
            raise ValueError(f"control period {dt} s is not a whole number of internal steps {h} s")
        plant = FmuPlant(cs, dt)
        lin = FmuLinearizer(me, cs.get_int("integrator"), h, substeps)
        loop = Loop()
        loop.checks = {"u_lin_mismatch": 0, "value_mismatch": 0, "max_value_diff": 0.0}
        loop.states.append(plant.state())
        for step in range(steps):
            expected_u_lin = ctrl.linearization_input(step)  # for the check below
            t0 = time.perf_counter()
            x = plant.state()
            u_lin = plant.inputs()
            t1 = time.perf_counter()
            x_stages, a, b = lin.linearize(x, u_lin)
            t2 = time.perf_counter()
            x_next = plant.probe_step() if value == "probe" else x_stages
            t3 = time.perf_counter()
            u, diag = ctrl.act_with_model(x, step, x_next, a, b, u_lin)
            t4 = time.perf_counter()
            plant.set_inputs(u)
            plant.do_step()
            t5 = time.perf_counter()
            loop.tick("read state", t1 - t0)
            loop.tick("linearise (ME directional derivatives)", t2 - t1)
            loop.tick("value (probe)" if value == "probe" else "value (stages)", t3 - t2)
            loop.tick("mpc", t4 - t3)
            loop.tick("plant step", t5 - t4)
            loop.tick("total", t5 - t0)
            # Consistency checks (outside the timed part): the FMU holds the input the
            # controller linearises at, and the two ways to get x⁺ agree.
            if not np.array_equal(u_lin, expected_u_lin):
                loop.checks["u_lin_mismatch"] += 1
            if value == "probe":
                d = float(np.max(np.abs(x_stages - x_next)))
                loop.checks["max_value_diff"] = max(loop.checks["max_value_diff"], d)
                loop.checks["value_mismatch"] += int(d != 0.0)
            loop.inputs.append(np.array(u))
            loop.statuses.append(diag["status"])
            loop.states.append(plant.state())
        return loop
    finally:
        for inst in instances:
            inst.free()
        shutil.rmtree(unzipped, ignore_errors=True)


def tracking(loop: Loop) -> dict:
    """Top-vertebra errors against the reference at the states after each step, by the
    benchmark's own metrics (the controllers' runner, through ``_core.compute_metrics``):
    RMS / max / final distance of the centre (cm), final angle error (rad)."""
    m = json.loads(
        _core.compute_metrics(
            TASK, "reference-mpc", np.asarray(loop.states), np.asarray(loop.inputs), np.zeros(len(loop.inputs))
        )
    )
    return {
        "rms_cm": m["top_rms_position_error_m"] * 100,
        "max_cm": m["top_max_position_error_m"] * 100,
        "final_cm": m["top_final_position_error_m"] * 100,
        "final_angle_rad": m["top_final_angle_error_rad"],
    }


def max_state_diff(a: Loop, b: Loop) -> float:
    return float(np.max(np.abs(np.asarray(a.states) - np.asarray(b.states))))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--fmi", choices=["2", "3"], default="2", help="FMI version of the FMU (default 2)")
    p.add_argument("--fmu", type=Path, default=None, help="FMU file (default dist/fmi<V>/UltraSpine2D.fmu)")
    p.add_argument("--steps", type=int, default=None, help="control steps (default: the whole bend2d task)")
    p.add_argument(
        "--value",
        choices=["probe", "stages"],
        default="probe",
        help="x⁺ at the linearisation point: a doStep between Get/SetFMUState (default) or the oracle's stages",
    )
    p.add_argument(
        "--repeat",
        type=int,
        default=1,
        help="run both loops this many times, alternating, and time the fastest run of each "
        "(robust to other load on the machine; default 1)",
    )
    p.add_argument(
        "--config",
        default=None,
        help="the reference MPC's configuration: a preset (paper) or a .toml/.json file (default: the defaults)",
    )
    args = p.parse_args(argv)
    try:
        controller(args.config)  # a bad configuration stops here, before any loop runs
    except ValueError as e:
        p.error(str(e))
    total = _core.Simulator(TASK).episode_steps
    steps = total if args.steps is None else args.steps
    if not 1 <= steps <= total:
        p.error(f"--steps must be in 1..{total}")
    version = f"fmi{args.fmi}"

    if args.repeat < 1:
        p.error("--repeat must be >= 1")
    natives, fmus = [], []
    for _ in range(args.repeat):
        natives.append(run_native(steps, args.config))
        fmus.append(run_fmu(version, steps, args.value, args.fmu, args.config))
    native = min(natives, key=lambda r: r.per_step()["total"])
    fmu = min(fmus, key=lambda r: r.per_step()["total"])

    name = "reference-mpc" + (f"@{args.config}" if args.config else "")
    print(f"{name} on {TASK}, {steps} control steps of 1 ms; FMU: {args.fmu or fmu_path(version)}")
    print(f"{'closed loop':<28} {'RMS cm':>9} {'max cm':>9} {'final cm':>9} {'final |dθ| rad':>15}")
    for name, loop in [("native (Simulator + act)", native), (f"through the FMU ({version})", fmu)]:
        t = tracking(loop)
        print(f"{name:<28} {t['rms_cm']:9.5f} {t['max_cm']:9.5f} {t['final_cm']:9.5f} {t['final_angle_rad']:15.3e}")
    diff = max(max_state_diff(n, f) for n in natives for f in fmus)
    du = max(float(np.max(np.abs(np.asarray(n.inputs) - np.asarray(f.inputs)))) for n in natives for f in fmus)
    print(f"max |x_fmu − x_native| over the run: {diff:.3e}; max |u_fmu − u_native|: {du:.3e}")
    print(
        f"checks: FMU input ≠ controller's linearisation input at {fmu.checks['u_lin_mismatch']} steps; "
        + (
            f"probed x⁺ ≠ oracle stages at {fmu.checks['value_mismatch']} steps (max {fmu.checks['max_value_diff']:.1e})"
            if args.value == "probe"
            else "x⁺ from the oracle's stages"
        )
    )
    bad = [s for s in native.statuses + fmu.statuses if s not in ("Solved", "AlmostSolved")]
    print(f"QP statuses not solved: {len(bad)}")
    print("time per control step, µs (mean" + (f", fastest of {args.repeat} runs" if args.repeat > 1 else "") + "):")
    n, f = native.per_step(), fmu.per_step()
    for phase in [
        "read state",
        "linearise (ME directional derivatives)",
        f"value ({args.value})",
        "mpc",
        "plant step",
        "total",
    ]:
        nv = f"{n[phase] * 1e6:10.1f}" if phase in n else f"{'—':>10}"
        print(f"  {phase:<40} native {nv}   FMU {f[phase] * 1e6:10.1f}")
    print(f"  FMU-driven / native total: {f['total'] / n['total']:.1f}×")
    return 0 if diff == 0.0 else 1


if __name__ == "__main__":
    sys.exit(main())
