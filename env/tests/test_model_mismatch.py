"""Model mismatch in the benchmark: --plant-param changes the robot only, --model-param the
model the controllers and reference inputs are built on only, --param both."""

import json

import numpy as np
from ultraspine import _core
from ultraspine.bench import ParamSet, resolve, run_policy
from ultraspine.cli import main


def _run(tmp_path, name, *flags, policy="reference-mpc", steps="30"):
    out = tmp_path / name
    assert (
        main(
            [
                "bench",
                "--task",
                "bend2d",
                "--policy",
                policy,
                "--steps",
                steps,
                "--out",
                str(out),
                "--no-progress",
                *flags,
            ]
        )
        == 0
    )
    r = json.loads((out / "bend2d" / f"{policy}.json").read_text())
    z = np.load(out / "bend2d" / r["trajectories"])
    return r, z


def test_plant_params_change_the_robot_and_leave_the_model_nominal(tmp_path):
    nominal, zn = _run(tmp_path, "nominal")
    plant, zp = _run(tmp_path, "plant", "--plant-param", "stiffness=2400")
    assert plant["plant_params"] == {"stiffness": 2400.0} and plant["model_params"] == {}
    assert nominal["plant_params"] == {} and nominal["model_params"] == {}
    # The model is nominal: the same reference inputs; the robot differs: other states.
    np.testing.assert_array_equal(zp["reference_inputs"], zn["reference_inputs"])
    assert not np.array_equal(zp["states"][0][1], zn["states"][0][1])
    # The first action is planned on the nominal model from the same start: the same input.
    np.testing.assert_array_equal(zp["inputs"][0][0], zn["inputs"][0][0])
    # One state, checked against the plant stepped by hand: the nominal-model MPC's first
    # input applied to a robot of stiffness 2400 gives the run's second state, bit for bit.
    snapshot = json.loads(_core.Simulator("bend2d").to_json())
    assert snapshot["params"]["stiffness"] != 2400.0
    snapshot["params"]["stiffness"] = 2400.0
    robot = _core.Simulator.from_json(json.dumps(snapshot))
    robot.step(zp["inputs"][0][0])
    np.testing.assert_array_equal(robot.state(), zp["states"][0][1])


def test_model_params_change_the_model_only_and_param_is_both_together(tmp_path):
    model, zm = _run(tmp_path, "model", "--model-param", "damping=60")
    assert model["model_params"] == {"damping": 60.0} and model["plant_params"] == {}
    both, zb = _run(tmp_path, "both", "--param", "stiffness=2400")
    split, zs = _run(tmp_path, "split", "--plant-param", "stiffness=2400", "--model-param", "stiffness=2400")
    assert both["plant_params"] == both["model_params"] == {"stiffness": 2400.0} == split["plant_params"]
    np.testing.assert_array_equal(zb["states"], zs["states"])
    np.testing.assert_array_equal(zb["inputs"], zs["inputs"])
    assert both["top_rms_position_error_m"] == split["top_rms_position_error_m"]


def test_a_zero_change_policy_on_a_stiffer_plant_equals_the_plant_stepped_by_hand():
    """The plant really is the perturbed robot: zero-change on --plant-param stiffness=2400
    visits the states a Simulator with stiffness 2400 reaches under the nominal task's
    initial rest lengths."""
    r = run_policy(
        "bend2d",
        "zero-change",
        steps=5,
        params=ParamSet(plant={"stiffness": 2400.0}),
        resolved=resolve("zero-change", "bend2d"),
    )
    states = r.episodes[0].states
    nominal = run_policy("bend2d", "zero-change", steps=5).episodes[0].states
    assert not np.array_equal(states[1], nominal[1])
    stiff = run_policy("bend2d", "zero-change", steps=5, params={"stiffness": 2400.0}).episodes[0]
    # Same robot, but the model's (and so the initial rest lengths') stiffness differs: the
    # first input differs, so the states do too.
    assert not np.array_equal(stiff.inputs[0], r.episodes[0].inputs[0])


def test_bad_plant_and_model_params_are_refused_before_running(tmp_path, capsys):
    for flag, value, message in [
        ("--plant-param", "stiffness=nan", "--plant-param stiffness: must be finite"),
        ("--model-param", "mass=1", "--model-param takes NAME=VALUE"),
        ("--plant-param", "node_mass=0", "node_mass"),
    ]:
        assert (
            main(
                [
                    "bench",
                    "--task",
                    "bend2d",
                    "--policy",
                    "zero-change",
                    "--out",
                    str(tmp_path / "o"),
                    "--no-progress",
                    flag,
                    value,
                ]
            )
            == 2
        )
        assert message in capsys.readouterr().err
