"""The README's generated numbers: tables rendered from a benchmark output directory (the JSON
and ``.npz`` files ``ultraspine bench`` writes), written between markers, and the README's
figures copied from it. ``make shipped-numbers`` runs the benchmarks and then this module::

    python -m ultraspine.shipped --out out/shipped --readme README.md --figures docs/figures

Every table is rendered from the files, never typed: error figures are deterministic (the same
on every x86-64 CPU), act times are the wall times of that run.
"""

from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from .evaluation import shipped_model, shipped_policies
from .report import reproduced
from .results import slug

#: Every block this module writes: marker name -> what it holds.
BLOCKS = {
    "controllers-table": "top RMS / final error of every built-in policy on every task",
    "benchmark-table": "the benchmark's table of every policy on the four default and paper tasks, with act times",
    "reproduction-table": "the published figures of the original runs beside the reproduced ones",
}

#: The built-in policies of the controllers table, in its column order.
CONTROLLER_COLUMNS = ("smoothing-mpc", "reference-mpc", "feedforward", "zero-change")
#: The tasks of the controllers table, in its row order.
CONTROLLER_TASKS = ("bend2d", "bend3d", "bend2d-paper", "bend3d-paper", "bend2d-legacy", "bend3d-legacy")
#: The benchmark table's tasks (columns) and rows: (label, policy spec per task or None).
BENCHMARK_TASKS = ("bend2d", "bend3d", "bend2d-paper", "bend3d-paper")
BENCHMARK_ROWS: tuple[tuple[str, dict[str, str]], ...] = (
    ("`smoothing-mpc`", {t: "smoothing-mpc" for t in BENCHMARK_TASKS}),
    ("`reference-mpc`", {t: "reference-mpc" for t in BENCHMARK_TASKS}),
    *(
        (
            f"`sb3:` shipped {algo.upper()} (Rust inference)",
            {t: f"sb3:{shipped_model(t, algo, 'env/policies')}" for t, a in shipped_policies() if a == algo},
        )
        for algo in dict.fromkeys(a for _, a in shipped_policies())
    ),
    # The plugin's spec names its path, which depends on the output directory: matched by prefix.
    ("`plugin:` example PD (C)", {t: "plugin:*" for t in BENCHMARK_TASKS}),
    ("`feedforward`", {t: "feedforward" for t in BENCHMARK_TASKS}),
    ("`zero-change`", {t: "zero-change" for t in BENCHMARK_TASKS}),
)
#: The README figures: (bench output file, README copy).
FIGURES = (("bend3d/xz_paths.png", "bend3d_xz_paths.png"), ("bend3d/tracking_error.png", "bend3d_tracking_error.png"))


class ShippedError(ValueError):
    """A missing benchmark result or a README without a block's markers."""


def markers(name: str, command: str = "make shipped-numbers") -> tuple[str, str]:
    """The begin and end markers of generated block ``name``, made by ``command``."""
    return f"<!-- generated:{name} ({command}) -->", f"<!-- generated:end {name} -->"


def replace_block(text: str, begin: str, end: str, content: str, where: str = "the text") -> str:
    """``text`` with what lies between ``begin`` and ``end`` replaced by ``content``."""
    head, sep, rest = text.partition(begin)
    _, sep2, tail = rest.partition(end)
    if not sep or not sep2:
        raise ShippedError(f"{where} has no {begin} ... {end} markers")
    return f"{head}{begin}\n{content}\n{end}{tail}"


def load_result(out: Path, task: str, spec: str) -> dict[str, Any]:
    """The benchmark's JSON of ``spec`` on ``task`` under ``out`` (``prefix*``: the one policy
    whose spec starts with ``prefix``); it must have run."""
    if spec.endswith("*"):
        found = [
            p
            for p in sorted((out / task).glob("*.json"))
            if json.loads(p.read_text()).get("policy", "").startswith(spec[:-1])
        ]
        if len(found) != 1:
            raise ShippedError(f"{len(found)} results of a {spec} policy under {out / task}, expected one")
        path = found[0]
    else:
        path = out / task / f"{slug(spec)}.json"
    if not path.exists():
        raise ShippedError(f"no benchmark result {path}: run `make shipped-numbers` (or the bench for {task})")
    r = json.loads(path.read_text())
    if r.get("status") != "ok":
        raise ShippedError(f"{path}: the run failed: {r.get('error', '?')}")
    return r


def _cm(m: float) -> str:
    v = m * 100
    return f"{v:.3g}" if abs(v) >= 0.01 else f"{v:.2g}"


def _time(s: float) -> str:
    v, unit = (s * 1e6, "µs") if s < 1e-4 else (s * 1e3, "ms")
    return f"{v:.0f} {unit}" if v >= 10 else f"{v:.2g} {unit}"


def controllers_table(out: Path) -> str:
    """Top-vertebra RMS / final position error (cm) of every built-in policy on every task."""
    lines = ["| task | " + " | ".join(CONTROLLER_COLUMNS) + " |", "|---" * (len(CONTROLLER_COLUMNS) + 1) + "|"]
    for task in CONTROLLER_TASKS:
        cells = []
        for spec in CONTROLLER_COLUMNS:
            r = load_result(out, task, spec)
            cells.append(f"{_cm(r['top_rms_position_error_m'])} / {_cm(r['top_final_position_error_m'])}")
        lines.append(f"| {task} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def benchmark_table(out: Path) -> str:
    """The benchmark's table: RMS / final error (cm) and the mean ``act`` time of that run."""
    lines = ["| policy | " + " | ".join(BENCHMARK_TASKS) + " |", "|---" * (len(BENCHMARK_TASKS) + 1) + "|"]
    for label, specs in BENCHMARK_ROWS:
        cells = []
        for task in BENCHMARK_TASKS:
            spec = specs.get(task)
            if spec is None:
                cells.append("")
                continue
            r = load_result(out, task, spec)
            cells.append(
                f"{_cm(r['top_rms_position_error_m'])} / {_cm(r['top_final_position_error_m'])} "
                f"({_time(r['mean_act_time_s'])})"
            )
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _shown(metric: str, value: float) -> str:
    angle = metric.split("_")[1].startswith(("eG", "etheta"))
    return f"{math.degrees(value):.3g}°" if angle else f"{value * 100:.3g} cm"


def reproduction_table(out: Path) -> str:
    """Every published figure of the original runs (the controllers crate's table) beside the
    reproduction under ``out``: the mean over its episodes, and ± their standard deviation when
    there are several (the noisy runs: one published draw against several seeds)."""
    lines = ["| task | policy | noise | figure | published | reproduced | ratio |", "|---|---|---|---|---|---|---|"]
    for f in _core.published_figures():
        spec = f["policy"]
        suffix = "-noise" if f["noise"] else ""
        r = load_result(out / f"reproduction{suffix}", f["task"], spec)
        with np.load(out / f"reproduction{suffix}" / f["task"] / r["trajectories"]) as z:
            data = {k: z[k] for k in z.files}
        per = [
            reproduced(f["metric"], ep, {k: v[i : i + 1] if v.ndim == 3 else v for k, v in data.items()}, f["task"])
            for i, ep in enumerate(r["per_episode"])
        ]
        got = float(np.mean(per))
        spread = f" ± {_shown(f['metric'], float(np.std(per, ddof=1)))}" if len(per) > 1 else ""
        lines.append(
            f"| {f['task']} | `{spec}` | {'yes' if f['noise'] else 'no'} | {f['metric']} "
            f"| {_shown(f['metric'], f['value'])} | {_shown(f['metric'], got)}{spread} ({len(per)} ep.) "
            f"| {got / f['value']:.3f} |"
        )
    return "\n".join(lines)


RENDERERS = {
    "controllers-table": controllers_table,
    "benchmark-table": benchmark_table,
    "reproduction-table": reproduction_table,
}


def write_readme(readme: Path, out: Path) -> None:
    """Every generated block of ``readme`` rendered anew from ``out``."""
    text = readme.read_text()
    for name, render in RENDERERS.items():
        begin, end = markers(name)
        text = replace_block(text, begin, end, render(out), str(readme))
    readme.write_text(text)


def copy_figures(out: Path, figures: Path) -> None:
    figures.mkdir(parents=True, exist_ok=True)
    for src, dst in FIGURES:
        if not (out / src).exists():
            raise ShippedError(f"no figure {out / src}: run the bend3d benchmark first")
        shutil.copyfile(out / src, figures / dst)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m ultraspine.shipped", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, required=True, help="the benchmark output directory")
    p.add_argument("--readme", type=Path, required=True)
    p.add_argument("--figures", type=Path, help="where the README's figures go")
    a = p.parse_args(argv)
    try:
        write_readme(a.readme, a.out)
        if a.figures:
            copy_figures(a.out, a.figures)
    except (ShippedError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"wrote the generated blocks of {a.readme}" + (f" and {a.figures}/" if a.figures else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
