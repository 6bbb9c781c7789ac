"""One state layout and one metrics path: the extension's ``StateLayout`` is the core's, the
benchmark's ``.npz`` carries the runner's per-step tracking errors and its metrics derive from
them, and the names Python relies on (policies, termination reasons, info keys, episode
length) come from the extension."""

from __future__ import annotations

import json
import pickle
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import ultraspine
from ultraspine import StateLayout, _core
from ultraspine.bench import slug
from ultraspine.cli import main


@pytest.mark.parametrize(
    "model,vertebrae,names",
    [("2d", 1, ["x", "z", "theta"]), ("3d", 1, ["x", "y", "z", "T", "G", "P"]), ("3d", 3, None), ("3d", 10, None)],
)
def test_layout_indices_cover_the_state_once_in_block_order(model, vertebrae, names):
    layout = StateLayout(model, vertebrae)
    dof = 3 if model == "2d" else 6
    assert layout.dof_per_vertebra == dof and layout.state_len == 2 * dof * vertebrae
    if names is not None:
        assert layout.coordinate_names == names
    seen = []
    for b in range(vertebrae):
        block = layout.block(b)
        assert block == list(range(2 * dof * b, 2 * dof * (b + 1)))
        assert layout.coordinates(b) + layout.velocities(b) == block
        assert layout.positions(b) + layout.angles(b) == layout.coordinates(b)
        assert layout.position_rates(b) + layout.angle_rates(b) == layout.velocities(b)
        assert layout.height(b) == layout.positions(b)[-1]
        # The bending angle: 2D θ, 3D G (the second Euler angle).
        bend = "theta" if model == "2d" else "G"
        assert layout.coordinate_names[layout.coordinate_of(layout.bend_angle(b))] == bend
        for i in block:
            assert layout.vertebra_of(i) == b
            assert layout.is_velocity(i) == (i in layout.velocities(b))
            assert layout.is_angle(i) == (layout.coordinate_of(i) >= layout.positions_per_vertebra)
        seen += block
    assert seen == list(range(layout.state_len))
    assert layout.top_vertebra == vertebrae - 1
    assert pickle.loads(pickle.dumps(layout)) == layout


def test_layout_matches_the_environments_and_the_tasks():
    env = gym.make("ultraspine/Bend3D-v0", vertebrae=4)
    layout = env.unwrapped.state_layout
    assert layout == StateLayout("3d", 4) == StateLayout.of_task("bend3d", 4)
    obs, _ = env.reset(seed=0)
    # The rest pose: vertebra k's centre at z = 0.1 (k + 1) (product.md), every angle 0.
    x = env.unwrapped._initial_state
    assert [x[layout.height(b)] for b in range(4)] == pytest.approx([0.1, 0.2, 0.3, 0.4])
    assert StateLayout.of_task("bend2d-legacy") == StateLayout("2d", 1)
    vec = gym.make_vec("ultraspine/Bend2D-v0", num_envs=2, vectorization_mode="vector_entry_point")
    assert vec.unwrapped.state_layout == StateLayout("2d", 1)


def test_bad_layout_arguments_are_refused_with_a_message():
    with pytest.raises(ValueError, match='model must be "2d" or "3d", got "4d"'):
        StateLayout("4d", 1)
    with pytest.raises(ValueError, match=r"vertebrae must be in 1..=1 for this model, got 2"):
        StateLayout("2d", 2)
    with pytest.raises(ValueError, match=r"vertebrae must be in 1..=10"):
        StateLayout("3d", 0)
    with pytest.raises(IndexError, match="vertebra 3 out of range: the spine has 3 moving vertebrae"):
        StateLayout("3d", 3).positions(3)
    with pytest.raises(IndexError, match="state index 36 beyond the state of length 36"):
        StateLayout("3d", 3).vertebra_of(36)
    with pytest.raises(ValueError, match="bend4d"):
        StateLayout.of_task("bend4d")


def test_the_npz_carries_the_runners_errors_and_the_metrics_derive_from_them(tmp_path: Path):
    spec = "feedforward"
    assert (
        main(["bench", "--out", str(tmp_path), "--no-progress", "--task", "bend3d", "--policy", spec, "--steps", "40"])
        == 0
    )
    r = json.loads((tmp_path / "bend3d" / f"{slug(spec)}.json").read_text())
    with np.load(tmp_path / "bend3d" / f"{slug(spec)}.npz") as z:
        pos, ang, x, ref = z["position_errors_m"], z["angle_errors_rad"], z["states"], z["references"]
    assert pos.shape == ang.shape == (1, 40, 3)
    layout = StateLayout.of_task("bend3d", 3)
    # The errors are those of x_1..x_T against the reference (x_0 is the reference's own).
    for b in range(3):
        d = x[0][1:, layout.positions(b)] - ref[1:41][:, layout.positions(b)]
        np.testing.assert_allclose(pos[0, :, b], np.sqrt(np.sum(d**2, axis=1)), rtol=1e-14, atol=1e-18)
        a = layout.bend_angle(b)
        np.testing.assert_allclose(ang[0, :, b], np.abs(x[0, 1:, a] - ref[1:41, a]), rtol=1e-14, atol=1e-18)
    # ... and the episode metrics are computed from them (same sums, up to numpy's rounding).
    ep = r["per_episode"][0]
    assert ep["top_rms_position_error_m"] == pytest.approx(np.sqrt(np.mean(pos[0, :, -1] ** 2)), rel=1e-14)
    assert ep["top_max_position_error_m"] == np.max(pos[0, :, -1])
    assert ep["top_final_position_error_m"] == pos[0, -1, -1]
    assert ep["rms_angle_error_rad"] == pytest.approx(np.sqrt(np.mean(ang[0] ** 2, axis=0)).tolist(), rel=1e-14)
    assert ep["max_position_error_m"] == np.max(pos[0], axis=0).tolist()


def test_the_environment_info_errors_are_the_runners_definition():
    env = gym.make("ultraspine/Bend3D-v0")
    env.reset(seed=0)
    layout = env.unwrapped.state_layout
    action = env.action_space.sample() * 0
    _, _, _, _, info = env.step(action)
    x = env.unwrapped._task.state()
    ref = env.unwrapped._task.reference_states()[1]
    top = layout.top_vertebra
    d = np.asarray(x)[layout.positions(top)] - np.asarray(ref)[layout.positions(top)]
    assert info["top_position_error"] == pytest.approx(float(np.sqrt(np.sum(d**2))), rel=1e-14)


def test_names_python_relies_on_come_from_the_extension():
    from ultraspine.envs._base import TERMINATION_REASONS
    from ultraspine.envs.vector import INFO_KEYS
    from ultraspine.policies import CONTROLLERS

    assert ultraspine.EPISODE_STEPS == _core.EPISODE_STEPS == 600
    assert CONTROLLERS == tuple(_core.POLICY_NAMES)
    assert TERMINATION_REASONS == tuple(_core.TERMINATION_REASONS) and TERMINATION_REASONS[0] == ""
    assert INFO_KEYS == tuple(_core.INFO_KEYS)
    assert gym.spec("ultraspine/Bend2D-v0").max_episode_steps == _core.EPISODE_STEPS
    # The single env's info has every numeric key (but the batch-only code), the batch every one.
    env = gym.make("ultraspine/Bend2D-v0")
    env.reset(seed=0)
    info = env.step(env.action_space.sample())[4]
    assert set(INFO_KEYS) - {"termination_code"} <= set(info)
    assert info["termination_reason"] in TERMINATION_REASONS
    vec = gym.make_vec("ultraspine/Bend2D-v0", num_envs=2, vectorization_mode="vector_entry_point")
    vec.reset(seed=0)
    vinfo = vec.step(vec.action_space.sample())[4]
    assert {k for k in vinfo if not k.startswith("_")} == set(INFO_KEYS)
