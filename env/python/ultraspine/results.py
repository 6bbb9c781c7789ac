"""The benchmark's result files: the file name of a policy specification and the loading of
every result JSON under an output folder. A leaf module: the benchmark (which writes the
files), the sweeps and the report (which read them) all import it."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

from . import _core
from .policies import CONTROLLERS, builtin_name

#: The task names (product.md §5).
TASKS: tuple[str, ...] = tuple(_core.TASKS)


def slug(spec: str) -> str:
    """A file name for a policy specification: the built-in name, or kind + file stem
    (``sb3:env/policies/bend2d/ppo_bend2d.zip`` → ``sb3-ppo_bend2d``)."""
    if spec in CONTROLLERS:
        return spec
    name = builtin_name(spec)
    if name is not None:
        # smoothing-mpc@acc2017, smoothing-mpc@configs/my_mpc.toml → smoothing-mpc@my_mpc
        source = spec.split("@", 1)[1]
        stem = Path(source).stem if source.endswith((".toml", ".json")) or "/" in source else source
        return f"{name}@" + re.sub(r"[^A-Za-z0-9_.-]+", "_", stem)
    kind, _, rest = spec.partition(":")
    if kind == "py":
        stem = rest.replace(":", ".")
    else:
        rest = rest.partition("@")[0]  # a learned policy's explicit normaliser is not its name
        stem = Path(rest.rstrip("/")).stem or Path(rest.rstrip("/")).name
    return f"{kind}-" + re.sub(r"[^A-Za-z0-9_.-]+", "_", stem)


def load_results(out: str | Path) -> dict[str, list[dict[str, Any]]]:
    """Every result JSON under ``OUT/<task>/``, by task (task order of :data:`TASKS`)."""
    found: dict[str, list[dict[str, Any]]] = {}
    for task in TASKS:
        d = Path(out) / task
        if not d.is_dir():
            continue
        rows = []
        for p in sorted(d.glob("*.json")):
            try:
                r = json.loads(p.read_text())
            except json.JSONDecodeError:
                continue
            if isinstance(r, dict) and r.get("task") == task and "policy" in r:
                r["_path"] = p
                rows.append(r)
        if rows:
            found[task] = rows
    return found


__all__ = ["TASKS", "slug", "load_results"]
