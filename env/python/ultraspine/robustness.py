"""The robustness table and figure of a benchmark sweep whose variants perturb the parameters
(e.g. ``env/sweeps/robustness.toml``: the plant's stiffness, damping and node mass scaled, the
controllers' model nominal), written from the sweep's result files::

    python -m ultraspine.robustness --out DIR

reads every ``DIR/<variant>/<task>/<policy>.json`` a sweep wrote (:func:`ultraspine.sweep.gather`)
and writes

* ``DIR/robustness.md``: per task and noise setting, a table of policy × perturbation with the
  top vertebra's RMS position error, mean ± sd over the seeds (the JSON's
  ``top_rms_position_error_m`` and ``top_rms_position_error_std_m``, in mm);
* ``DIR/robustness.csv``: the same numbers unrounded, one row per (task, noise, policy,
  perturbation);
* ``DIR/robustness.png``: each policy's error against the perturbation, one panel per task (a
  row per noise setting), log y axis, bars of ± one sd.

A perturbation is named after the factors the JSON records (``scale``: ``plant damping ×2``), or
after the parameters it sets when they were given as values, or ``nominal``. Runs that failed
are listed under the tables.
"""

from __future__ import annotations

import argparse
import csv
import json
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: The JSON's mean and sd (over the seeds) of the top vertebra's RMS position error.
METRIC = "top_rms_position_error_m"
METRIC_SD = "top_rms_position_error_std_m"
#: The table's unit: millimetres.
MM = 1e3
#: Which parameters a ``scale`` table sets, as named in the labels.
SIDES = {"scale": "plant+model", "plant_scale": "plant", "model_scale": "model"}
NOMINAL = "nominal"


@dataclass(frozen=True)
class Run:
    """One (task, noise, policy, perturbation) of a sweep: its JSON's numbers."""

    task: str
    noise: bool
    policy: str
    perturbation: str
    #: The perturbation's order in tables and figures: nominal first, then by label.
    order: tuple
    mean_m: float | None
    sd_m: float | None
    episodes: int
    path: Path
    error: str | None = None


def perturbation(record: dict[str, Any]) -> tuple[str, tuple]:
    """A run's perturbation label and sort key, from what its JSON records."""
    words, key = [], []
    for table, factors in sorted(record.get("scale", {}).items()):
        for name, f in sorted(factors.items()):
            words.append(f"{SIDES.get(table, table)} {name} ×{f:g}")
            key.append((SIDES.get(table, table), name, f))
    if not words:
        both = record.get("params", {})
        for side, values in (
            ("plant+model", both),
            ("plant", record.get("plant_params", {})),
            ("model", record.get("model_params", {})),
        ):
            for name, v in sorted(values.items()):
                if side != "plant+model" and both.get(name) == v:
                    continue  # the plant+model value, already named
                words.append(f"{side} {name} = {v:g}")
                key.append((side, name, v))
    if not words:
        return NOMINAL, ()
    return ", ".join(words), tuple(key)


def short_policy(spec: str) -> str:
    """A policy's name in the table and legend: file policies by their file name."""
    kind, sep, rest = spec.partition(":")
    if sep and kind in ("sb3", "plugin", "rllib", "py"):
        return f"{kind}:{Path(rest).name}"
    return spec


def collect(out: str | Path) -> list[Run]:
    """Every policy JSON under a sweep's output directory (``out`` itself or its variants)."""
    out = Path(out)
    runs = []
    for path in sorted(out.glob("*/*.json")) + sorted(out.glob("*/*/*.json")):
        try:
            record = json.loads(path.read_text())
        except (OSError, ValueError):
            continue
        if not isinstance(record, dict) or "task" not in record or "policy" not in record:
            continue
        if path.parent.name != record["task"]:
            continue
        label, order = perturbation(record)
        ok = record.get("status") == "ok"
        runs.append(
            Run(
                task=record["task"],
                noise=bool(record.get("noise")),
                policy=record["policy"],
                perturbation=label,
                order=order,
                mean_m=record.get(METRIC) if ok else None,
                sd_m=record.get(METRIC_SD) if ok else None,
                episodes=int(record.get("episodes", 0)),
                path=path,
                error=None if ok else str(record.get("error", record.get("status"))),
            )
        )
    return runs


def _ordered(values, key=None):
    return list(dict.fromkeys(sorted(values, key=key)))


def perturbations(runs: list[Run]) -> list[str]:
    orders = {r.perturbation: r.order for r in runs}
    return _ordered(orders, key=lambda p: (p != NOMINAL, orders[p]))


def cell(run: Run | None) -> str:
    """A table cell: mean ± sd in mm (only the mean for a single seed)."""
    if run is None:
        return "–"
    if run.mean_m is None:
        return "failed"
    if run.episodes <= 1 or run.sd_m is None:
        return f"{run.mean_m * MM:.3g}"
    return f"{run.mean_m * MM:.3g} ± {run.sd_m * MM:.2g}"


def sections(runs: list[Run], relative_to: Path, heading: str = "## ") -> list[str]:
    """The tables (one per task and noise setting, under ``heading`` captions) and the list of
    failed runs: the body of ``robustness.md`` and of the README's block."""
    lines: list[str] = []
    cols = perturbations(runs)
    for task in _ordered(r.task for r in runs):
        for noise in _ordered({r.noise for r in runs if r.task == task}):
            here = [r for r in runs if r.task == task and r.noise == noise]
            cols_here = [c for c in cols if any(r.perturbation == c for r in here)]
            by = {(r.policy, r.perturbation): r for r in here}
            seeds = max(r.episodes for r in here)
            lines += [
                "",
                f"{heading}{task}, {'with' if noise else 'without'} the §8 noise"
                + (f" ({seeds} seeds)" if noise else "")
                + ("**" if heading == "**" else ""),
                "",
                "| policy | " + " | ".join(cols_here) + " |",
                "|---|" + "---|" * len(cols_here),
            ]
            for policy in dict.fromkeys(r.policy for r in here):
                cells = [cell(by.get((policy, c))) for c in cols_here]
                lines.append(f"| {short_policy(policy)} | " + " | ".join(cells) + " |")
    failed = [r for r in runs if r.error is not None]
    if failed:
        lines += ["", "Failed runs:", ""]
        lines += [f"- `{r.path.relative_to(relative_to)}`: {r.error}" for r in failed]
    return lines


def table(runs: list[Run], relative_to: Path) -> str:
    """``robustness.md``: one table per (task, noise setting)."""
    lines = [
        "# Robustness: the parameters perturbed",
        "",
        "Top vertebra's RMS position error in mm, mean ± sd over the seeds (one number: one seed;",
        "noise-free episodes are deterministic). Columns: the plant's (or model's) parameters as",
        "factors of each task's nominal values. From `python -m ultraspine.robustness`.",
    ]
    lines += sections(runs, relative_to)
    lines += ["", "![robustness](robustness.png)"]
    return "\n".join(lines) + "\n"


#: The README block the full sweep's tables go into (``--readme``), between these markers.
README_BLOCK = "robustness-table"


def readme_block(runs: list[Run], relative_to: Path) -> str:
    """The README's block: the tables with bold captions (no headings in the README's outline)."""
    return "\n".join(sections(runs, relative_to, heading="**")).strip("\n")


def write_readme(readme: Path, runs: list[Run], relative_to: Path) -> None:
    """Replace the README's :data:`README_BLOCK` with :func:`readme_block`."""
    from .shipped import markers, replace_block

    begin, end = markers(README_BLOCK, "make robustness")
    readme.write_text(replace_block(readme.read_text(), begin, end, readme_block(runs, relative_to), str(readme)))


def write_csv(path: Path, runs: list[Run]) -> None:
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["task", "noise", "policy", "perturbation", "episodes", METRIC, METRIC_SD, "json"])
        for r in runs:
            w.writerow(
                [
                    r.task,
                    r.noise,
                    r.policy,
                    r.perturbation,
                    r.episodes,
                    "" if r.mean_m is None else repr(r.mean_m),
                    "" if r.sd_m is None else repr(r.sd_m),
                    r.path,
                ]
            )


def figure(path: Path, runs: list[Run]) -> None:
    """Each policy's error against the perturbation: a panel per task and noise setting."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .report import _figure, _save

    tasks = _ordered(r.task for r in runs)
    noises = _ordered({r.noise for r in runs})
    cols = perturbations(runs)
    fig, axes = _figure(plt, (560 * len(tasks), 420 * len(noises) + 80), len(noises), len(tasks))
    for i, noise in enumerate(noises):
        for j, task in enumerate(tasks):
            ax = axes[i][j]
            here = [r for r in runs if r.task == task and r.noise == noise and r.mean_m is not None]
            policies = list(dict.fromkeys(r.policy for r in here))
            for k, policy in enumerate(policies):
                pts = sorted((cols.index(r.perturbation), r) for r in here if r.policy == policy)
                # Side by side within a perturbation, so the bars do not overlap.
                dx = (k - (len(policies) - 1) / 2) * 0.08
                x = [c + dx for c, _ in pts]
                y = [r.mean_m * MM for _, r in pts]
                sd = [(r.sd_m or 0.0) * MM if r.episodes > 1 else 0.0 for _, r in pts]
                ax.errorbar(x, y, yerr=sd, marker="o", ms=4, capsize=2, lw=1, label=short_policy(policy))
            ax.set_yscale("log")
            ax.set_xticks(range(len(cols)))
            ax.set_xticklabels(cols, rotation=30, ha="right", fontsize=7)
            ax.set_title(f"{task}, {'with' if noise else 'without'} noise", fontsize=9)
            ax.set_ylabel("top RMS position error (mm)")
            ax.grid(True, which="both", alpha=0.3)
            if here:
                ax.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def write(out: str | Path, readme: str | Path | None = None, figures: str | Path | None = None) -> list[Path]:
    """Write ``robustness.md``, ``.csv`` and ``.png`` into a sweep's output directory; with
    ``readme``, its :data:`README_BLOCK` too, and with ``figures``, a copy of the figure and the
    CSV there (``robustness.png``, ``robustness.csv``)."""
    out = Path(out)
    runs = collect(out)
    if not runs:
        raise FileNotFoundError(f"no benchmark results (<task>/<policy>.json) under {out}")
    paths = [out / "robustness.md", out / "robustness.csv", out / "robustness.png"]
    paths[0].write_text(table(runs, out))
    write_csv(paths[1], runs)
    figure(paths[2], runs)
    if readme is not None:
        write_readme(Path(readme), runs, out)
        paths.append(Path(readme))
    if figures is not None:
        figures = Path(figures)
        figures.mkdir(parents=True, exist_ok=True)
        for src in paths[1:3]:
            shutil.copyfile(src, figures / src.name)
            paths.append(figures / src.name)
    return paths


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m ultraspine.robustness", description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", required=True, help="the sweep's output directory")
    parser.add_argument("--readme", help=f"also rewrite this Markdown file's {README_BLOCK} block")
    parser.add_argument("--figures", help="also copy robustness.png and robustness.csv into this directory")
    args = parser.parse_args(argv)
    try:
        paths = write(args.out, args.readme, args.figures)
    except (FileNotFoundError, ValueError) as e:
        print(f"ultraspine.robustness: error: {e}", file=sys.stderr)
        return 2
    print("wrote " + ", ".join(str(p) for p in paths))
    return 0


if __name__ == "__main__":
    sys.exit(main())
