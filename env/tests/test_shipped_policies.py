"""The shipped SB3 policies load and reproduce the tracking errors recorded beside them."""

import json
from pathlib import Path

import pytest

from ultraspine.cli import evaluate_policy_errors
from ultraspine.policies import SB3Policy

POLICIES = Path(__file__).resolve().parents[1] / "policies"


@pytest.mark.parametrize("task", ["bend2d", "bend3d"])
def test_shipped_policy_reproduces_its_result(task):
    result = json.loads((POLICIES / task / "result.json").read_text())
    policy = SB3Policy(POLICIES / task / f"ppo_{task}.zip")
    policy.reset(0)
    got = evaluate_policy_errors(policy.act, task)
    want = result["policy"]
    assert got["top_rms_position_error_m"] == pytest.approx(want["top_rms_position_error_m"], rel=1e-3)
    assert got["top_rms_angle_error_rad"] == pytest.approx(want["top_rms_angle_error_rad"], rel=1e-3)
    # the goal: within 2x of the reference-input MPC on the same task
    assert got["top_rms_position_error_m"] < 2 * result["reference-mpc"]["top_rms_position_error_m"]
