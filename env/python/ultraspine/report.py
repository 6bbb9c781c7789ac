"""``report.md`` and the PNG figures of a benchmark directory.

Reads every ``OUT/<task>/<policy>.json`` (and its ``.npz`` trajectories) and writes, per task:

* ``xz_paths.png``: the X-Z path of every vertebra under every policy, against the reference
  (the papers' figure);
* ``states_<policy>.png``: every vertebra's positions and angles against the reference over
  time, a row per vertebra and a column per coordinate;
* ``velocities_<policy>.png``: their rates, in the same grid;
* ``inputs_<policy>.png``: every rest length against the reference input;
* ``tracking_error.png``: the top vertebra's position error over time, every policy;

and ``OUT/report.md``: one table of all policies per task, a note on the task and its
timing, and links to the figures. The figures show the first episode of each policy.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from . import _core
from .policies import builtin_name
from .results import load_results, slug

DPI = 100

#: What each task is (the report's note).
TASK_NOTES = {
    "bend2d": "2D spine (one moving vertebra), physical model, default timing: a 0.5 s minimum-jerk "
    "bend along an arc of radius 0.1 m to -π/16 rad and a 0.1 s hold, one control step per millisecond.",
    "bend3d": "3D spine, physical model, default timing: a 0.5 s minimum-jerk bend and a 0.1 s hold, "
    "one control step per millisecond.",
    "bend2d-paper": "2D spine, physical model, the TCST 2018 paper's timing: 399 control steps of 10 µs "
    "(the published reference, 4 ms).",
    "bend3d-paper": "3D spine, physical model, the ACC 2017 paper's timing: 79 control steps along the "
    "published bend, starting at rest.",
    "bend2d-legacy": "2D spine, the original code's model (tcst2018 variant) and the paper's timing.",
    "bend3d-legacy": "3D spine, the original code's model (acc2017 variant: its cable law and "
    "retraction inputs) and the paper's timing.",
}


def task_layout(task: str, n_states: int) -> _core.StateLayout:
    """The core's state layout of a task's state vector of length ``n_states``."""
    block = 2 * _core.StateLayout.of_task(task, 1).dof_per_vertebra
    layout = _core.StateLayout.of_task(task, max(1, n_states // block))
    if layout.state_len != n_states:
        raise ValueError(f"{task}: a state of length {n_states} is not a whole number of vertebrae")
    return layout


def state_layout(task: str, n_states: int) -> dict[str, Any]:
    """:func:`task_layout` as the figures read it: per vertebra (bottom first) the indices of
    its ``positions``, ``angles``, ``position_rates``, ``angle_rates``, ``x_position``,
    ``height`` and ``bend_angle``, and the ``position_names`` / ``angle_names`` to label them."""
    layout = task_layout(task, n_states)
    v = range(layout.vertebrae)
    p = layout.positions_per_vertebra
    return {
        "model": layout.model,
        "vertebrae": layout.vertebrae,
        "state_len": layout.state_len,
        "dof": layout.dof_per_vertebra,
        "position_names": layout.coordinate_names[:p],
        "angle_names": ["θ" if n == "theta" else n for n in layout.coordinate_names[p:]],
        "positions": [layout.positions(b) for b in v],
        "angles": [layout.angles(b) for b in v],
        "position_rates": [layout.position_rates(b) for b in v],
        "angle_rates": [layout.angle_rates(b) for b in v],
        "x_position": [layout.x_position(b) for b in v],
        "height": [layout.height(b) for b in v],
        "bend_angle": [layout.bend_angle(b) for b in v],
    }


#: Units of the coordinate groups of a state (positions, angles) and of their rates.
_UNITS = {"positions": "m", "angles": "rad", "position_rates": "m/s", "angle_rates": "rad/s"}


def _panels(layout: dict[str, Any], rates: bool) -> list[tuple[str, str]]:
    """The (group, label) of each column of a state grid: positions, then angles (or their
    rates), one column per coordinate."""
    names = [("positions", n) for n in layout["position_names"]] + [("angles", n) for n in layout["angle_names"]]
    if rates:
        return [(g[:-1] + "_rates", f"d{n}/dt ({_UNITS[g[:-1] + '_rates']})") for g, n in names]
    return [(g, f"{n} ({_UNITS[g]})") for g, n in names]


def figure_size(kind: str, n_states: int = 0, n_cables: int = 0, task: str = "bend2d") -> tuple[int, int]:
    """Pixel size (width, height) of a figure: ``xz``, ``error``, ``states`` (positions and
    angles), ``velocities`` (their rates), ``inputs``."""
    if kind == "xz":
        return (700, 500)
    if kind == "error":
        return (800, 450)
    if kind in ("states", "velocities"):
        layout = state_layout(task, n_states)
        return (260 * layout["dof"], 190 * layout["vertebrae"] + 70)
    if kind == "inputs":
        cols = min(8, max(1, n_cables))
        rows = math.ceil(n_cables / cols)
        return (220 * cols, 170 * rows + 60)
    raise ValueError(f"unknown figure kind {kind!r}")


def _figure(plt, size: tuple[int, int], rows: int = 1, cols: int = 1):
    fig, axes = plt.subplots(rows, cols, figsize=(size[0] / DPI, size[1] / DPI), dpi=DPI, squeeze=False)
    return fig, axes


def _save(fig, path: Path) -> None:
    # No bbox_inches="tight": the file keeps the documented pixel size.
    fig.savefig(path, dpi=DPI)


def _trajectories(row: dict[str, Any]) -> Path | None:
    """The trajectory file of a successful result row, if it exists."""
    if row.get("status") != "ok" or not row.get("trajectories"):
        return None
    p = Path(row["_path"]).with_name(row["trajectories"])
    return p if p.is_file() else None


def _load(row: dict[str, Any]) -> dict[str, np.ndarray] | None:
    p = _trajectories(row)
    if p is None:
        return None
    with np.load(p) as z:
        return {k: z[k] for k in z.files}


#: One policy's run: its result row and its trajectories (``_load``).
Run = tuple[dict[str, Any], dict[str, np.ndarray]]


def xz_paths_figure(plt, path: Path, task: str, runs: list[Run], layout: dict[str, Any]) -> None:
    """The X-Z path of every vertebra under every policy against the reference (the papers'
    figure)."""
    ref = runs[0][1]["references"]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, ax = _figure(plt, figure_size("xz"))
    a = ax[0, 0]
    for b, (ix, iz) in enumerate(zip(layout["x_position"], layout["height"])):
        a.plot(ref[:, ix], ref[:, iz], "k--", lw=1.5, label="reference" if b == 0 else None)
        for c, (r, z) in enumerate(runs):
            x = z["states"][0]
            a.plot(x[:, ix], x[:, iz], color=colors[c % len(colors)], lw=1, label=r["policy"] if b == 0 else None)
        a.annotate(
            f"vertebra {b + 1}", (ref[-1, ix], ref[-1, iz]), fontsize=7, xytext=(4, 4), textcoords="offset points"
        )
    a.set_xlabel("X (m)")
    a.set_ylabel("Z (m)")
    a.set_title(f"{task}: X-Z paths of the vertebrae (first episode)")
    a.axis("equal")
    a.legend(fontsize=7, loc="best")
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def tracking_error_figure(plt, path: Path, task: str, runs: list[Run], layout: dict[str, Any]) -> None:
    """The top vertebra's position error over time, every policy."""
    ref, t = runs[0][1]["references"], runs[0][1]["time_s"]
    top = layout["positions"][-1]
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, ax = _figure(plt, figure_size("error"))
    a = ax[0, 0]
    for c, (r, z) in enumerate(runs):
        x = z["states"][0]
        err = np.sqrt(np.sum((x[:, top] - ref[: len(x), top]) ** 2, axis=1))
        a.semilogy(t[1 : len(x)], np.maximum(err[1:], 1e-12), color=colors[c % len(colors)], lw=1, label=r["policy"])
    a.set_xlabel("time (s)")
    a.set_ylabel("top vertebra position error (m)")
    a.set_title(f"{task}: tracking error of the top vertebra")
    a.grid(True, which="both", alpha=0.3)
    a.legend(fontsize=7)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def state_grid_figure(
    plt, path: Path, task: str, run: Run, layout: dict[str, Any], color: str, rates: bool = False
) -> None:
    """One policy's positions and angles (``rates``: their rates) against the reference: a
    row per vertebra (top row the top vertebra, as it stands), a column per coordinate."""
    r, z = run
    ref, t, x = z["references"], z["time_s"], z["states"][0]
    panels = _panels(layout, rates)
    n = layout["vertebrae"]
    fig, ax = _figure(
        plt, figure_size("velocities" if rates else "states", layout["state_len"], task=task), n, len(panels)
    )
    for row in range(n):
        b = n - 1 - row
        offsets: dict[str, int] = {}
        for col, (group, label) in enumerate(panels):
            k = layout[group][b][offsets.get(group, 0)]
            offsets[group] = offsets.get(group, 0) + 1
            a = ax[row, col]
            a.plot(t, ref[:, k], "k--", lw=1)
            a.plot(t[: len(x)], x[:, k], color=color, lw=1)
            a.tick_params(labelsize=7)
            a.grid(True, alpha=0.3)
            if row == 0:
                a.set_title(label, fontsize=9, pad=12)
            if row == n - 1:
                a.set_xlabel("time (s)", fontsize=8)
            if col == 0:
                a.set_ylabel(f"vertebra {b + 1}", fontsize=9)
    what = "velocities" if rates else "positions and angles"
    fig.suptitle(f"{task}, {r['policy']}: {what} (solid) against the reference (dashed)", fontsize=10)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def inputs_figure(plt, path: Path, task: str, run: Run, color: str) -> None:
    """One policy's rest lengths against the reference inputs, a panel per cable."""
    r, z = run
    t, u, uref = z["time_s"], z["inputs"][0], z["reference_inputs"]
    m = u.shape[1]
    cols = min(8, m)
    rows = math.ceil(m / cols)
    fig, ax = _figure(plt, figure_size("inputs", n_cables=m), rows, cols)
    for j in range(rows * cols):
        a = ax[j // cols, j % cols]
        if j >= m:
            a.axis("off")
            continue
        a.plot(t[:-1][: len(uref)], uref[:, j], "k--", lw=1)
        a.plot(t[:-1][: len(u)], u[:, j], color=color, lw=1)
        a.set_title(f"cable {j + 1} rest length (m)", fontsize=7)
        a.tick_params(labelsize=6)
    fig.suptitle(f"{task}, {r['policy']}: inputs (solid) against the reference inputs (dashed)", fontsize=9)
    fig.tight_layout()
    _save(fig, path)
    plt.close(fig)


def figure_files(task: str, rows: list[dict[str, Any]]) -> list[str]:
    """The figures :func:`task_figures` writes for these result rows, relative to ``OUT``
    (none for a task without a successful run with trajectories)."""
    names = [slug(r["policy"]) for r in rows if _trajectories(r) is not None]
    if not names:
        return []
    written = [f"{task}/xz_paths.png", f"{task}/tracking_error.png"]
    for name in names:
        written += [f"{task}/states_{name}.png", f"{task}/velocities_{name}.png", f"{task}/inputs_{name}.png"]
    return written


def figures_are_current(out: Path, task: str, rows: list[dict[str, Any]]) -> bool:
    """Whether every figure of ``task`` exists and is newer than every result and trajectory
    file it is drawn from (as make decides): a task the current run did not touch keeps its
    figures instead of being drawn again (the 3D tasks' grids take about a minute each)."""
    files = figure_files(task, rows)
    if not files:
        return True  # nothing to draw
    sources = [Path(r["_path"]) for r in rows] + [p for r in rows if (p := _trajectories(r)) is not None]
    try:
        oldest = min((out / f).stat().st_mtime_ns for f in files)
    except FileNotFoundError:
        return False
    return oldest > max(p.stat().st_mtime_ns for p in sources)


def task_figures(out: Path, task: str, rows: list[dict[str, Any]]) -> list[str]:
    """Write the figures of one task; their file names relative to ``out``
    (:func:`figure_files`)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    d = out / task
    runs = [(r, z) for r in rows if (z := _load(r)) is not None]
    if not runs:
        return []
    layout = state_layout(task, runs[0][1]["references"].shape[1])
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    xz_paths_figure(plt, d / "xz_paths.png", task, runs, layout)
    tracking_error_figure(plt, d / "tracking_error.png", task, runs, layout)
    for c, run in enumerate(runs):
        name, color = slug(run[0]["policy"]), colors[c % len(colors)]
        state_grid_figure(plt, d / f"states_{name}.png", task, run, layout, color)
        state_grid_figure(plt, d / f"velocities_{name}.png", task, run, layout, color, rates=True)
        inputs_figure(plt, d / f"inputs_{name}.png", task, run, color)
    return figure_files(task, [r for r, _ in runs])


def _g(v: float, scale: float = 1.0) -> str:
    return f"{v * scale:.3g}"


def config_lines(rows: list[dict[str, Any]]) -> list[str]:
    """One line per configured MPC: where its configuration comes from and what differs from
    the defaults (the full configuration is in its JSON)."""
    lines = []
    for r in rows:
        config = r.get("config")
        name = builtin_name(r["policy"])
        if not config or name is None:
            continue
        at = r["policy"].split("@", 1)[1] if "@" in r["policy"] else None
        if at is None:
            source = "the defaults (`paper`)"
        elif at.endswith((".toml", ".json")) or "/" in at:
            source = f"from file `{at}`"
        else:
            source = f"preset `{at}`"
        default = _core.controller_config(name)
        changed = [f"{k} = {config[k]}" for k in sorted(config) if k != "solver" and config[k] != default.get(k)]
        solver = config.get("solver", {})
        changed += [f"solver.{k} = {v}" for k, v in sorted(solver.items()) if v != default["solver"].get(k)]
        what = ", ".join(changed) if changed else "no change from the defaults"
        lines.append(f"* `{r['policy']}`: {source}; {what} (every field in its JSON).")
    return lines


def reproduced(metric: str, row: dict[str, Any], data: dict[str, np.ndarray] | None, task: str) -> float | None:
    """The reproduced value of a published figure's metric: a JSON metric, or an error RMS
    (``rms_ex_m[i]``) or final error (``final_ex_m[i]``) of one coordinate (named as in
    :attr:`StateLayout.coordinate_names`) of vertebra ``i`` from the trajectories, averaged
    over the episodes."""
    base, _, idx = metric.partition("[")
    i = int(idx.rstrip("]")) if idx else None
    if base in row:
        v = row[base]
        return float(v[i] if i is not None else v)
    kind, _, coord = base.partition("_e")
    coord = coord.rsplit("_", 1)[0]
    if data is None or i is None or kind not in ("rms", "final"):
        return None
    layout = task_layout(task, data["states"].shape[2])
    if coord not in layout.coordinate_names:
        return None
    col = layout.coordinates(i)[layout.coordinate_names.index(coord)]
    err = data["states"][:, 1:, col] - data["references"][None, 1 : data["states"].shape[1], col]
    per = np.sqrt(np.mean(err**2, axis=1)) if kind == "rms" else np.abs(err[:, -1])
    return float(np.mean(per))


def published_lines(task: str, rows: list[dict[str, Any]]) -> list[str]:
    """The published figures of the original runs (one table, from the controllers crate) next
    to the reproduced ones, for every run here of the policy that reproduces them."""
    figures = [f for f in _core.published_figures() if f["task"] == task]
    lines = []
    for r in rows:
        if r.get("status") != "ok":
            continue
        mine = [f for f in figures if f["policy"] == r["policy"] and f["noise"] == bool(r["noise"])]
        if not mine:
            continue
        data = _load(r)
        if not lines:
            lines += [
                "",
                "Published figures of the original runs next to the reproduction (cm or degrees; "
                "e_x, e_G: RMS of one coordinate's error over the run; with several episodes, their mean):",
                "",
                "| policy | noise | figure | published | reproduced | ratio |",
                "|---|---|---|---|---|---|",
            ]
        for f in mine:
            got = reproduced(f["metric"], r, data, task)
            angle = f["metric"].split("_")[1].startswith(("eG", "etheta"))
            scale = 180 / math.pi if angle else 100.0
            shown = "n/a" if got is None else _g(got, scale)
            ratio = "" if got is None else f"{got / f['value']:.3f}"
            lines.append(
                f"| `{r['policy']}` | {'yes' if r['noise'] else 'no'} | {f['metric']} | {_g(f['value'], scale)} "
                f"| {shown} | {ratio} |"
            )
    if lines:
        lines += ["", f"Source: {figures[0]['source']}."]
    return lines


def task_section(task: str, rows: list[dict[str, Any]], figures: list[str]) -> str:
    ok = [r for r in rows if r.get("status") == "ok"]
    lines = [f"## {task}", "", TASK_NOTES.get(task, "")]
    if ok:
        r0 = ok[0]
        dt = r0["control_period_s"]
        steps = r0["steps"]
        bits = [f"{steps} control steps of {dt * 1e3:.3g} ms ({steps * dt:.3g} s)"]
        bits.append("with the §8 noise" if r0["noise"] else "no noise")
        bits.append(f"{r0['episodes']} episode(s) from seed {r0['seed']}")
        if task.startswith("bend3d"):
            bits.append(f"{r0.get('vertebrae', 3)} moving vertebrae")
        if r0.get("params"):
            bits.append("parameters " + ", ".join(f"{k} = {v:g}" for k, v in sorted(r0["params"].items())))
        lines += ["", "Run: " + "; ".join(bits) + "."]
    lines += [
        "",
        "| policy | top RMS error (cm) | top max (cm) | top final (cm) | top RMS angle (rad) "
        "| mean act (ms) | p95 act (ms) | solver failures | constraint violations |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sorted(rows, key=lambda r: (r.get("status") != "ok", r.get("top_rms_position_error_m", math.inf))):
        if r.get("status") != "ok":
            lines.append(f"| `{r['policy']}` | failed: {r.get('error', '?')} | | | | | | | |")
            continue
        lines.append(
            f"| `{r['policy']}` | {_g(r['top_rms_position_error_m'], 100)} | {_g(r['top_max_position_error_m'], 100)} "
            f"| {_g(r['top_final_position_error_m'], 100)} | {_g(r['top_rms_angle_error_rad'])} "
            f"| {_g(r['mean_act_time_s'], 1e3)} | {_g(r['p95_act_time_s'], 1e3)} | {r['solver_failures']} "
            f"| {r['constraint_violations']} |"
        )
    configured = config_lines(ok)
    if configured:
        lines += ["", "Configurations:", "", *configured]
    lines += published_lines(task, rows)
    if figures:
        lines += ["", "Figures: " + ", ".join(f"[{Path(f).name}]({f})" for f in figures), ""]
        lines += [
            f"![{task} X-Z paths]({task}/xz_paths.png)",
            "",
            f"![{task} tracking error]({task}/tracking_error.png)",
        ]
    return "\n".join(lines) + "\n"


def write_report(out: str | Path, redraw: tuple[str, ...] | None = None) -> Path:
    """``out/report.md`` over every task in ``out``, and the figures of the tasks in ``redraw``
    (default: every task) and of any other task whose figures are missing or older than its
    results (:func:`figures_are_current`); returns the report's path. A benchmark run redraws
    its own task only, so that the runs of a multi-task demo into one folder draw each task
    once."""
    out = Path(out)
    results = load_results(out)
    parts = [
        "# UltraSpine benchmark",
        "",
        "Tracking errors are of the top vertebra's centre against the reference, at every control "
        "step after the start; act times are wall times of the policy's `act` call measured by the "
        "runner (this machine; compare ratios, not absolute values). Solver failures are steps whose "
        "QP was not solved (the controller fell back); constraint violations count rest lengths "
        "outside [0, 0.3] m and vertebrae closer than h/2. Written by `ultraspine bench`; every "
        "number is in the JSON beside the figures.",
        "",
    ]
    for task, rows in results.items():
        if redraw is not None and task not in redraw and figures_are_current(out, task, rows):
            figures = figure_files(task, rows)
        else:
            figures = task_figures(out, task, rows)
        parts.append(task_section(task, rows, figures))
    path = out / "report.md"
    out.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(parts))
    return path
