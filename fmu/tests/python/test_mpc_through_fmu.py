"""MPC through the FMU (`fmu/examples/mpc_through_fmu.py`): the reference-input MPC drives the
2D FMU in fmpy using only the FMU's interface (outputs, Get/SetFMUState, model-exchange
directional derivatives for the linearisation) and reproduces the native closed loop.

The agreement asserted is exact (bit for bit), not a tolerance: the FMU's co-simulation step
is the core's `integrate` (its outputs equal the core's trajectory bit for bit, see
test_fmu_simulate), its directional derivatives of der(state) apply the core's stage Jacobian
(the kernel's tangent-linear code) with the products of the core's discrete Jacobian, and the
example pushes the tangents through the integrator's stages in that Jacobian's order, so the FMU-side
A, B and x⁺ are the native ones to the last bit; `act_with_model` then forms the offset and
runs the QP with the same code as `act`. Any difference would be a real divergence.

Needs `make fmu` and the `ultraspine` extension (`make env-develop`); `make test-fmu-python`
builds both.
"""

import importlib.util
import sys

import numpy as np
import pytest
from fmu_helpers import ROOT, fmu_path

try:
    from ultraspine import _core
except ImportError as e:  # pragma: no cover - a set-up problem, not a test result
    pytest.fail(f"the ultraspine extension is not importable ({e}): run `make env-develop`", pytrace=False)

_spec = importlib.util.spec_from_file_location("mpc_through_fmu", ROOT / "fmu" / "examples" / "mpc_through_fmu.py")
example = importlib.util.module_from_spec(_spec)
sys.modules["mpc_through_fmu"] = example
_spec.loader.exec_module(example)

STEPS = _core.Simulator("bend2d").episode_steps  # the whole task: about 0.3 s per loop


@pytest.fixture(scope="module")
def native():
    return example.run_native(STEPS)


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_fmu_closed_loop_reproduces_the_native_one_bit_for_bit(version, native):
    fmu = example.run_fmu(version, STEPS, path=fmu_path(version, "UltraSpine2D"))
    assert len(fmu.states) == STEPS + 1
    xs_f, xs_n = np.asarray(fmu.states), np.asarray(native.states)
    diff = float(np.max(np.abs(xs_f - xs_n)))
    print(
        f"\n{version}: max |x_fmu - x_native| = {diff:.3e} over {STEPS} steps; "
        f"time per step FMU {fmu.per_step()['total'] * 1e6:.0f} us, native {native.per_step()['total'] * 1e6:.0f} us"
    )
    assert np.array_equal(xs_f, xs_n), f"states differ by up to {diff}"
    assert np.array_equal(np.asarray(fmu.inputs), np.asarray(native.inputs))
    assert fmu.statuses == native.statuses
    assert all(s == "Solved" for s in fmu.statuses)
    # The FMU held the input the controller linearised at, and the probed x⁺ (a doStep
    # between Get/SetFMUState) equals the one from the oracle's stages.
    assert fmu.checks == {"u_lin_mismatch": 0, "value_mismatch": 0, "max_value_diff": 0.0}
    # The controller tracks (README: 0.0008 cm RMS / 0.0009 cm final on bend2d).
    t = example.tracking(fmu)
    assert t == example.tracking(native)
    assert t["rms_cm"] < 0.002 and t["final_cm"] < 0.002


def test_value_from_the_stages_gives_the_same_loop(native):
    n = 50
    fmu = example.run_fmu("fmi2", n, value="stages", path=fmu_path("fmi2", "UltraSpine2D"))
    assert np.array_equal(np.asarray(fmu.states), np.asarray(native.states[: n + 1]))


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_fmu_linearisation_equals_the_cores_discrete_jacobian(version, tmp_path):
    """At states and inputs away from the closed loop's (moving, tilted, one cable slack),
    the oracle's (x⁺, A, B) equal `Simulator.discrete_jacobian` bit for bit."""
    from fmpy import extract, read_model_description

    sim = _core.Simulator("bend2d")
    d = str(tmp_path)
    extract(fmu_path(version, "UltraSpine2D"), d)
    md = read_model_description(d)
    me = example._Instance(d, md, version, "me", "oracle")
    try:
        x0, u0 = sim.initial_state(), sim.initial_rest_lengths()
        me.initialize({f"initial_state[{i + 1}]": v for i, v in enumerate(x0)})
        lin = example.FmuLinearizer(me, me.get_int("integrator"), float(me.get([me.vr["internal_step"]])[0]), 1)
        rng = np.random.default_rng(7)
        slack = 0
        for _ in range(20):
            x = x0 + rng.normal(0, [5e-3, 5e-3, 5e-2, 0.1, 0.1, 1.0])
            u = u0 * (1 + rng.normal(0, 0.05, 4))
            u[rng.integers(4)] *= 1.3  # often slack
            sim.set_state(x)
            slack += int(np.any(sim.tensions(u) == 0.0))
            got = lin.linearize(x, u)
            want = sim.discrete_jacobian(x, u, 1)
            for g, w, name in zip(got, want, ["x+", "A", "B"]):
                assert np.array_equal(g, w), f"{name}: max diff {np.max(np.abs(g - w))}"
        assert slack > 0, "no case with a slack cable"
    finally:
        me.free()


def test_legacy_staging_is_refused():
    with pytest.raises(ValueError, match="legacy staging"):
        example.FmuLinearizer(None, 2, 1e-3, 1)


# -- the binding: Controller.act_with_model / linearization_input ------------------------------


def _native_model(sim, ctrl, step):
    x = sim.state()
    return (x, *sim.discrete_jacobian(x, ctrl.linearization_input(step), 1))


def test_act_with_model_of_the_native_model_equals_act():
    sim_a, sim_b = _core.Simulator("bend2d"), _core.Simulator("bend2d")
    a, b = _core.Controller("reference-mpc", "bend2d"), _core.Controller("reference-mpc", "bend2d")
    for step in range(30):
        ua, da = a.act(sim_a.state(), step)
        x, value, am, bm = _native_model(sim_b, b, step)
        # Lists and other dtypes are converted like numpy does; transposed views are fine.
        ub, db = b.act_with_model(x.tolist(), step, value, np.asfortranarray(am), bm.astype(np.float64))
        assert np.array_equal(ua, ub)
        assert da["status"] == db["status"] and da["iterations"] == db["iterations"]
        sim_a.step(ua)
        sim_b.step(ub)
    np.testing.assert_array_equal(b.linearization_input(30), ub)
    np.testing.assert_array_equal(b.linearization_input(0), sim_b.initial_rest_lengths())


def test_explicit_linearisation_input_is_used():
    sim = _core.Simulator("bend2d")
    c = _core.Controller("reference-mpc", "bend2d")
    x, value, am, bm = _native_model(sim, c, 0)
    u_default, _ = c.act_with_model(x, 0, value, am, bm)
    c.reset(0)
    u_same, _ = c.act_with_model(x, 0, value, am, bm, sim.initial_rest_lengths())
    c.reset(0)
    u_other, _ = c.act_with_model(x, 0, value, am, bm, sim.initial_rest_lengths() * 1.01)
    assert np.array_equal(u_default, u_same)
    assert not np.array_equal(u_default, u_other)


@pytest.mark.parametrize(
    "arg,bad,message",
    [
        ("state", np.zeros(5), r"state must have shape \(6,\), got \(5,\)"),
        ("state", np.zeros((6, 1)), r"state must have shape \(6,\), got \(6, 1\)"),
        ("value", np.zeros(7), r"value must have shape \(6,\)"),
        ("a", np.zeros((6, 5)), r"a must have shape \(6, 6\), got \(6, 5\)"),
        ("a", np.zeros(36), r"a must have shape \(6, 6\)"),
        ("b", np.zeros((4, 6)), r"b must have shape \(6, 4\), got \(4, 6\)"),
        ("b", np.zeros((6, 4, 1)), r"b must have shape \(6, 4\), got \(6, 4, 1\)"),
        ("b", np.float64(1.0), r"b must have shape \(6, 4\), got \(\)"),
        ("u", np.zeros(3), r"u must have shape \(4,\)"),
        ("state", "nan", r"observation state\[2\] is not finite"),
        ("value", "nan", r"value\[2\] is not finite"),
        ("a", "nan", r"affine model A\[2, 3\] is not finite"),
        ("b", "inf", r"affine model B\[2, 3\] is not finite"),
        ("u", "inf", r"u\[2\] is not finite"),
    ],
)
def test_act_with_model_refuses_bad_arguments_with_value_error(arg, bad, message):
    sim = _core.Simulator("bend2d")
    c = _core.Controller("reference-mpc", "bend2d")
    x, value, am, bm = _native_model(sim, c, 0)
    args = {"state": x, "value": value, "a": am, "b": bm, "u": sim.initial_rest_lengths()}
    if isinstance(bad, str):
        v = args[arg].copy()
        v[(2, 3) if v.ndim == 2 else 2] = float(bad)
        bad = v
    args[arg] = bad
    with pytest.raises(ValueError, match=message):
        c.act_with_model(args["state"], 0, args["value"], args["a"], args["b"], args["u"])
    # The refused call changed nothing: the next good call equals a fresh controller's act.
    u, _ = c.act_with_model(x, 0, value, am, bm)
    assert np.array_equal(u, _core.Controller("reference-mpc", "bend2d").act(x, 0)[0])


def test_act_with_model_needs_the_reference_mpc():
    sim = _core.Simulator("bend2d")
    ref = _core.Controller("reference-mpc", "bend2d")
    x, value, am, bm = _native_model(sim, ref, 0)
    for name in ["smoothing-mpc", "feedforward", "zero-change"]:
        c = _core.Controller(name, "bend2d")
        with pytest.raises(ValueError, match="needs the `reference-mpc` controller"):
            c.act_with_model(x, 0, value, am, bm)
        with pytest.raises(ValueError, match="needs the `reference-mpc` controller"):
            c.linearization_input(0)


def test_act_with_model_on_a_3d_controller_checks_its_own_shapes():
    c = _core.Controller("reference-mpc", "bend3d", vertebrae=1)
    x, value, am, bm = _native_model(_core.Simulator("bend2d"), _core.Controller("reference-mpc", "bend2d"), 0)
    with pytest.raises(ValueError, match=r"state must have shape \(12,\)"):
        c.act_with_model(x, 0, value, am, bm)


def test_the_loop_takes_a_configuration_and_refuses_a_bad_one_before_running(tmp_path, capsys):
    f = tmp_path / "r3.toml"
    f.write_text("r = 3.0\n")
    assert example.controller(str(f)).config["r"] == 3.0
    configured = example.run_native(20, str(f))
    default = example.run_native(20)
    assert not np.array_equal(np.asarray(configured.inputs), np.asarray(default.inputs))
    bad = tmp_path / "bad.toml"
    bad.write_text("r = -2.0\n")
    with pytest.raises(SystemExit) as e:
        example.main(["--config", str(bad)])
    assert e.value.code == 2
    assert f"{bad}: reference-mpc.r: must be finite and > 0, got -2" in capsys.readouterr().err
    # The original 2018 controller (u >= 0) does not fit the physical model of this loop.
    with pytest.raises(ValueError, match="u_min: the physical variant needs rest lengths > 0, got u_min = 0"):
        example.controller("tcst2018")
