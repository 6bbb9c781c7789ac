"""Facts and settings every command shares: the Gymnasium ids of the tasks learned policies
train on, and torch's thread count."""

from __future__ import annotations

import os

#: The learning tasks and their Gymnasium ids.
TASK_IDS = {"bend2d": "ultraspine/Bend2D-v0", "bend3d": "ultraspine/Bend3D-v0"}


def set_threads(n: int) -> None:
    """torch (and OpenMP) on ``n`` threads (1 on a 2-core machine: the simulation runs beside)."""
    os.environ.setdefault("OMP_NUM_THREADS", str(n))
    import torch

    torch.set_num_threads(n)


__all__ = ["TASK_IDS", "set_threads"]
