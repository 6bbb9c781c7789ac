"""What the shipped-policy tests share (test_shipped_policies.py, test_shipped_noisy.py): the
shipped (task, algorithm) pairs of ``ultraspine.evaluation`` and their files. Two files so
that ``--dist loadfile`` puts their two bend3d smoothing-MPC episodes (about 50-70 s each) on
different workers."""

from __future__ import annotations

import json
from pathlib import Path

from ultraspine.evaluation import POLICIES_DIR, SHIPPED_POLICIES, shipped_folder, shipped_model, shipped_policies

SHIPPED = shipped_policies()
IDS = [f"{task}-{algo}" for task, algo in SHIPPED]


def model(task: str, algo: str) -> Path:
    """The shipped model file."""
    return shipped_model(task, algo, POLICIES_DIR)


def result(task: str, algo: str) -> dict:
    """The shipped ``result.json``."""
    return json.loads((shipped_folder(task, algo, POLICIES_DIR) / "result.json").read_text())


def checks_the_baselines(task: str, algo: str) -> bool:
    """Whether the tests of ``algo`` on ``task`` run the task's baselines: only its first
    listed policy's do, the others share them (test_the_results_of_a_task_share_their_baselines)."""
    return algo == next(iter(SHIPPED_POLICIES[task]))
