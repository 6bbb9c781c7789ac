"""Benchmark sweeps: a grid of (task, policy, seed, noise, model parameters) episodes, run in this
process or as Ray tasks, gathered into the benchmark's own files.

A sweep file (TOML) lists the grid::

    tasks = ["bend2d", "bend3d"]
    policies = ["reference-mpc", "feedforward"]      # on every task
    task_policies = { bend2d = ["sb3:env/policies/bend2d/ppo_bend2d.zip"] }  # on one task only
    episodes = 3          # seeds seed, seed + 1, seed + 2 (as ``--episodes``/``--seed``)
    noise_free_episodes = 1   # optional: episodes of the noise-free variants (default: episodes)
    seed = 0
    noise = [false, true]
    steps = 600           # optional: shorter episodes
    vertebrae = [3]       # 3D tasks: moving vertebrae to try
    [[params]]            # model parameter sets (none: the task's own); each a table of
    stiffness = 2000.0    # stiffness / damping / node_mass (plant and controllers' model)
    [[params]]
    stiffness = 4000.0
    [[params]]            # a robot that is not the model: `plant` changes only the plant,
    plant = { stiffness = 2400.0 }   # `model` only the controllers' model (as the
                                     # --plant-param / --model-param flags)
    [[params]]            # factors of each task's nominal values (the extension's, e.g. damping
    plant_scale = { damping = 2.0 }  # 50 on bend2d, 100 on bend3d): `scale` for plant and
                                     # model, `plant_scale` the plant only, `model_scale` the
                                     # model only

A factor is a finite number > 0; a parameter is given once per ``[[params]]`` table (not both as
a value and as a factor). Each task's JSON records the absolute values the factors resolved to
(``params`` / ``plant_params`` / ``model_params``, as for given values) and the factors
(``scale``: ``{"plant_scale": {"damping": 2.0}}``). Noise-free episodes of a deterministic policy
are identical for every seed, so ``noise_free_episodes = 1`` saves their repeats.

Every episode is one unit of work (a Ray task with ``--ray``): it resolves its policy, runs
through the controllers crate's runner (:func:`ultraspine.bench.run_episode`), and the driver
stores the result as ``DIR/[variant/]<task>/episodes/<policy>/<episode>.npz`` as soon as it
arrives. When every episode is in, each (variant, task, policy) is summarised exactly as
``ultraspine bench`` does (``DIR/[variant/]<task>/<policy>.json``, ``.npz``, figures,
``report.md``). A variant is one (noise, parameter set, vertebrae) combination; with a single
variant the files sit directly in ``DIR``, as a plain ``ultraspine bench`` run's would.

Every value is checked before anything runs by the function that checks the command-line flags
(:func:`ultraspine.bench.check_run`: episodes up to :data:`ultraspine.bench.MAX_EPISODES`,
steps within each task, seeds, vertebra counts, parameters the model accepts); a bad one is a
:class:`ultraspine.bench.BenchError` naming the file, the key and the value.

Resuming: episodes whose files exist are skipped (``--no-resume`` reruns them). A Ray worker
that dies is replaced and its task retried (``max_retries``); an episode that raises is
recorded as failed, and its policy's JSON says so. Ctrl-C stops the sweep: the finished
episodes stay, the runs whose episodes all finished are summarised, and the same command
resumes the rest.
"""

from __future__ import annotations

import functools
import itertools
import json
import math
import os
import sys
import time
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from . import _core
from .bench import (
    FLAG_NAMES,
    PARAMETERS,
    BenchError,
    EpisodeResult,
    ParamSet,
    PolicyResult,
    Resolved,
    check_out,
    check_run,
    check_task,
    check_vertebrae,
    error_text,
    progress_bar,
    resolve,
    run_episode,
    slug,
    write_failure,
    write_result,
)
from .policies import builtin_name

#: Keys of a sweep file.
SWEEP_KEYS = (
    "tasks",
    "policies",
    "task_policies",
    "episodes",
    "noise_free_episodes",
    "seed",
    "noise",
    "steps",
    "vertebrae",
    "params",
)

#: The sub-tables of a ``[[params]]`` table with absolute values, and the side each sets.
VALUE_TABLES = {"plant": "plant", "model": "model"}
#: The sub-tables with factors of the task's nominal parameters, and the side each sets.
SCALE_TABLES = {"scale": "both", "plant_scale": "plant", "model_scale": "model"}

#: Retries of an episode whose Ray worker died.
MAX_RETRIES = 3


@dataclass(frozen=True)
class Variant:
    """One (noise, parameter set, vertebrae) combination of a sweep."""

    noise: bool
    params: tuple[tuple[str, float], ...] = ()
    vertebrae: int = 3

    @property
    def name(self) -> str:
        words = ["noise" if self.noise else "no-noise"]
        words += [f"{k}-{v:g}" for k, v in self.params]
        if self.vertebrae != 3:
            words.append(f"vertebrae-{self.vertebrae}")
        return "_".join(words)


def _flatten(table: dict, name: str = "params") -> dict[str, float]:
    """A ``[[params]]`` table as flat keys: ``stiffness`` (plant and model), ``plant.stiffness``
    and ``model.stiffness`` (its ``plant`` / ``model`` sub-tables), ``scale.stiffness``,
    ``plant_scale.stiffness`` and ``model_scale.stiffness`` (factors of the task's nominal
    value); ``name`` names the table in errors."""
    if not isinstance(table, dict):
        raise BenchError(f"{name} must be a table ([[params]]), got {table!r}")
    out: dict[str, float] = {}
    for k, v in table.items():
        if k in VALUE_TABLES or k in SCALE_TABLES:
            if not isinstance(v, dict):
                raise BenchError(f"{name}.{k} must be a table of parameters, got {v!r}")
            out.update({f"{k}.{p}": x for p, x in v.items()})
        else:
            out[k] = v
    return out


def check_factors(flat: dict[str, Any], name: str) -> None:
    """Refuse a factor that is not a finite number > 0 or names no parameter, and a parameter
    given both as a factor and in another table of the same set (which would win is not
    obvious); ``name`` names the ``[[params]]`` table in the messages."""
    tables: dict[str, list[str]] = {}
    for k, v in flat.items():
        table, dot, param = k.partition(".")
        tables.setdefault(param if dot else k, []).append(table if dot else "")
        if table not in SCALE_TABLES or not dot:
            continue
        if param not in PARAMETERS:
            raise BenchError(f"{name}.{table}: unknown model parameter {param!r} (known: {', '.join(PARAMETERS)})")
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise BenchError(f"{name}.{table} {param}: a factor must be a finite number > 0, got {v!r}")
    for param, where in tables.items():
        if len(where) > 1 and any(w in SCALE_TABLES for w in where):
            listed = ", ".join(w or "the table itself" for w in where)
            raise BenchError(f"{name}: {param} is set in more than one of its tables ({listed}); give it once")


@functools.lru_cache(maxsize=None)
def nominal_params(task: str, vertebrae: int = 3) -> dict[str, float]:
    """The task's own values of :data:`ultraspine.bench.PARAMETERS` (from the extension)."""
    p = json.loads(_core.Simulator(task, vertebrae).params_json())
    return {name: float(p[name]) for name in PARAMETERS}


def param_set(flat, task: str | None = None, vertebrae: int = 3) -> ParamSet:
    """The :class:`ultraspine.bench.ParamSet` of a variant's flat parameters on ``task``: values
    as given (:func:`ultraspine.bench.check_run` refuses those that are not numbers), factors
    times the task's nominal values (:func:`nominal_params`; ``task`` is needed only then)."""
    parts: dict[str, dict[str, Any]] = {"both": {}, "plant": {}, "model": {}}
    scale: dict[str, dict[str, float]] = {}
    for k, v in dict(flat).items():
        table, dot, name = k.partition(".")
        if not dot:
            parts["both"][k] = v
        elif table in SCALE_TABLES:
            if task is None:
                raise BenchError(f"{table} needs a task to scale the nominal parameters of")
            scale.setdefault(table, {})[name] = float(v)
            parts[SCALE_TABLES[table]][name] = nominal_params(task, vertebrae)[name] * float(v)
        else:
            parts[VALUE_TABLES[table]][name] = v
    return ParamSet(**parts, scale=scale)


@dataclass(frozen=True)
class EpisodeKey:
    """One episode of a sweep."""

    task: str
    policy: str
    variant: Variant
    episode: int


@dataclass
class Sweep:
    """The grid of a sweep (see the module docstring)."""

    tasks: list[str]
    policies: list[str]
    #: Policies run on one task only (a learned policy trained for it), by task.
    task_policies: dict[str, list[str]] = field(default_factory=dict)
    episodes: int = 1
    #: Episodes of the noise-free variants (None: ``episodes``).
    noise_free_episodes: int | None = None
    seed: int = 0
    noise: list[bool] = field(default_factory=lambda: [False])
    steps: int | None = None
    vertebrae: list[int] = field(default_factory=lambda: [3])
    params: list[dict[str, float]] = field(default_factory=lambda: [{}])

    def validate(self, source: str | Path | None = None) -> "Sweep":
        """Refuse, before anything runs, every value the command-line flags would refuse
        (:func:`ultraspine.bench.check_run`, the one check of both) and what only a sweep can
        get wrong (the shape of its lists). ``source``: the sweep file, named in every message
        with the key and the value (None: the values came from the flags)."""
        where = f"{source}: " if source is not None else ""
        if not self.tasks or not self.policies:
            raise BenchError(f"{where}a sweep needs at least one task and one policy")
        for t in self.tasks:
            try:
                check_task(t)
            except BenchError as e:
                raise BenchError(f"{where}tasks: {e}") from None
        if not self.noise or any(not isinstance(n, bool) for n in self.noise):
            raise BenchError(f"{where}noise must be a list of true/false, got {self.noise!r}")
        if not self.vertebrae:
            raise BenchError(f"{where}vertebrae must be a list of integers, got {self.vertebrae!r}")
        if not isinstance(self.task_policies, dict):
            raise BenchError(f"{where}task_policies must be a table of task = [policies], got {self.task_policies!r}")
        for t, ps in self.task_policies.items():
            if t not in self.tasks:
                raise BenchError(f"{where}task_policies.{t}: {t!r} is not one of the sweep's tasks {self.tasks}")
            if not isinstance(ps, list) or any(not isinstance(x, str) for x in ps):
                raise BenchError(f"{where}task_policies.{t} must be a list of strings, got {ps!r}")
        for i, p in enumerate(self.params):
            check_factors(_flatten(p, f"{where}params[{i}]"), f"{where}params[{i}]")
        for n in self.vertebrae:
            check_vertebrae(n, f"{where}vertebrae" if source is not None else "--vertebrae")
        for i, p in enumerate(self.params or [{}]):
            flat = _flatten(p)
            if source is None:
                names = FLAG_NAMES
            else:
                at = f"{where}params[{i}]"
                # A resolved value the model refuses is named after the tables it came from.
                used = {k.partition(".")[0] for k in flat if "." in k}
                names = {
                    "vertebrae": f"{where}vertebrae",
                    "seed": f"{where}seed",
                    "episodes": f"{where}episodes",
                    "steps": f"{where}steps",
                    "params": f"{at}.scale" if "scale" in used else at,
                    "plant_params": f"{at}.plant_scale" if "plant_scale" in used else f"{at}.plant",
                    "model_params": f"{at}.model_scale" if "model_scale" in used else f"{at}.model",
                    "out": "--out",
                }
            counts = {"episodes": self.episodes}
            if self.noise_free_episodes is not None and False in self.noise:
                counts["noise_free_episodes"] = self.noise_free_episodes
            for task in self.tasks:
                for n in self.vertebrae if task.startswith("bend3d") else [3]:
                    for key, count in counts.items():
                        at_key = names if key == "episodes" else {**names, "episodes": f"{where}{key}"}
                        check_run(task, n, self.seed, count, param_set(flat, task, n), None, self.steps, names=at_key)
        return self

    def episodes_for(self, noise: bool) -> int:
        """Episodes of a variant with or without the noise."""
        if noise or self.noise_free_episodes is None:
            return self.episodes
        return self.noise_free_episodes

    def policies_for(self, task: str) -> list[str]:
        """The policies run on ``task``: ``policies`` and its ``task_policies``."""
        return list(dict.fromkeys([*self.policies, *self.task_policies.get(task, [])]))

    @classmethod
    def from_toml(cls, path: str | Path) -> "Sweep":
        path = Path(path)
        if not path.is_file():
            raise FileNotFoundError(f"no sweep file at {path}")
        raw = path.read_bytes()
        try:
            text = raw.decode("utf-8")
        except UnicodeDecodeError as e:
            raise BenchError(
                f"{path}: not UTF-8 text (byte {e.start} is {raw[e.start : e.start + 1]!r}); TOML files are UTF-8"
            ) from None
        try:
            data = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise BenchError(f"{path}: not valid TOML: {e}") from e
        unknown = set(data) - set(SWEEP_KEYS)
        if unknown:
            raise BenchError(f"{path}: unknown keys {sorted(unknown)} (known: {', '.join(SWEEP_KEYS)})")
        kw: dict[str, Any] = {}
        for key in SWEEP_KEYS:
            if key not in data:
                continue
            v = data[key]
            if key in ("tasks", "policies", "noise", "vertebrae", "params") and not isinstance(v, list):
                v = [v]
            if key == "task_policies":
                v = {t: ([x] if isinstance(x, str) else x) for t, x in v.items()} if isinstance(v, dict) else v
            if key in ("tasks", "policies") and any(not isinstance(x, str) for x in v):
                raise BenchError(f"{path}: {key} must be a list of strings, got {v!r}")
            if key == "params" and any(not isinstance(x, dict) for x in v):
                raise BenchError(f"{path}: params must be tables ([[params]]), got {v!r}")
            kw[key] = v
        for key in ("tasks", "policies"):
            if key not in kw:
                raise BenchError(f"{path}: missing `{key}`")
        return cls(**kw).validate(path)

    def variants(self) -> list[Variant]:
        out = []
        for noise, params, n in itertools.product(self.noise, self.params or [{}], self.vertebrae):
            out.append(Variant(bool(noise), tuple(sorted((k, float(v)) for k, v in _flatten(params).items())), int(n)))
        return list(dict.fromkeys(out))

    def keys(self) -> list[EpisodeKey]:
        keys = []
        for v in self.variants():
            for task in self.tasks:
                if task.startswith("bend2d") and v.vertebrae != 3:
                    continue  # the 2D spine has one moving vertebra: its variants are the n = 3 ones
                for policy in self.policies_for(task):
                    keys += [EpisodeKey(task, policy, v, e) for e in range(self.episodes_for(v.noise))]
        return keys

    def task_dir(self, out: Path, variant: Variant) -> Path:
        """Where a variant's files go: ``out`` itself when the sweep has one variant."""
        return out if len(self.variants()) == 1 else out / variant.name


def absolute_policy(spec: str) -> str:
    """File policies with absolute paths (Ray workers may run in another directory)."""
    kind, sep, rest = spec.partition(":")
    if sep and kind in ("sb3", "plugin", "rllib"):
        return f"{kind}:{Path(rest).expanduser().resolve()}"
    name, at, source = spec.partition("@")
    if at and builtin_name(spec) and (source.endswith((".toml", ".json")) or "/" in source):
        return f"{name}@{Path(source).expanduser().resolve()}"
    return spec


def episode_path(out: Path, sweep: Sweep, key: EpisodeKey) -> Path:
    return sweep.task_dir(out, key.variant) / key.task / "episodes" / slug(key.policy) / f"{key.episode:04d}.npz"


def resolve_for(key: EpisodeKey) -> Resolved:
    """The policy of an episode, loaded from absolute paths, reported under its sweep name."""
    resolved = resolve(absolute_policy(key.policy), key.task, key.variant.vertebrae)
    resolved.name = resolved.spec = key.policy
    return resolved


def run_one(key: EpisodeKey, seed: int, steps: int | None, resolved: Resolved | None = None) -> EpisodeResult | str:
    """One episode (the body of a Ray task): its result, or the error text if it failed.
    ``resolved``: the episode's policy if already loaded (else it is loaded here)."""
    try:
        return run_episode(
            key.task,
            resolved or resolve_for(key),
            key.episode,
            seed,
            key.variant.noise,
            vertebrae=key.variant.vertebrae,
            params=param_set(key.variant.params, key.task, key.variant.vertebrae),
            steps=steps,
        )
    except Exception as e:  # noqa: BLE001 - a failed episode is data for the report
        return error_text(e)


def save_episode(path: Path, result: EpisodeResult | str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.stem + ".partial.npz")
    if isinstance(result, str):
        np.savez_compressed(tmp, error=np.array(result))
    else:
        np.savez_compressed(tmp, **result.arrays())
    # Atomic: a result file exists whole or not at all, so a resumed sweep never reads half
    # of one.
    os.replace(tmp, path)


def load_episode(path: Path) -> EpisodeResult | str:
    with np.load(path) as z:
        if "error" in z.files:
            return str(z["error"])
        return EpisodeResult.from_arrays(z)


def _run_local(todo: list[EpisodeKey], sweep: Sweep, out: Path, bar, policies: dict) -> None:
    for key in todo:
        bar.set_description(f"{key.task} {slug(key.policy)}")
        resolved = policies[(key.task, key.policy, key.variant.vertebrae)]
        save_episode(episode_path(out, sweep, key), run_one(key, sweep.seed, sweep.steps, resolved))
        bar.update(1)


def _run_ray(todo: list[EpisodeKey], sweep: Sweep, out: Path, bar, address: str | None) -> None:
    from .raycluster import connect, require_ray

    ray = require_ray()
    if not ray.is_initialized():
        # A Ray instance started from here inherits this environment: put this directory and
        # PYTHONPATH on its workers' search path so `py:module:attr` policies import there as
        # they do here. (On a cluster, ship them with a runtime_env working_dir instead.)
        paths = [os.getcwd(), *filter(None, os.environ.get("PYTHONPATH", "").split(os.pathsep))]
        os.environ["PYTHONPATH"] = os.pathsep.join(dict.fromkeys(paths))
    started = connect(address)
    try:
        remote = ray.remote(max_retries=MAX_RETRIES, retry_exceptions=False)(run_one)
        pending = {remote.remote(key, sweep.seed, sweep.steps): key for key in todo}
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            for ref in done:
                key = pending.pop(ref)
                try:
                    result = ray.get(ref)
                except Exception as e:  # noqa: BLE001 - the worker died more than MAX_RETRIES times
                    result = error_text(e)
                save_episode(episode_path(out, sweep, key), result)
                bar.set_description(f"{key.task} {slug(key.policy)}")
                bar.update(1)
    finally:
        if started:
            ray.shutdown()


def run_sweep(
    sweep: Sweep,
    out: str | Path,
    *,
    ray: bool = False,
    address: str | None = None,
    resume: bool = True,
    progress: bool | None = None,
    command: str | None = None,
) -> dict[str, Any]:
    """Run the sweep's missing episodes (all with ``resume=False``), locally or on Ray, then
    write every policy's JSON and the reports. Returns counts: ``episodes``, ``ran``,
    ``skipped``, ``failed_policies`` and ``wall_time_s`` of the episodes."""
    out = Path(out)
    keys = sweep.keys()
    if not keys:
        raise BenchError("the sweep has no episodes (2D tasks only run with vertebrae = 3)")
    # Resolve every policy on every task once up front: typos and wrong plugins fail now, and
    # a local run reuses them for every episode (Ray workers load their own).
    policies: dict[tuple[str, str, int], Resolved] = {}
    for k in keys:
        which = (k.task, k.policy, k.variant.vertebrae)
        if which not in policies:
            policies[which] = resolve_for(k)
    todo = [k for k in keys if not (resume and episode_path(out, sweep, k).is_file())]
    bar = progress_bar(len(keys), progress, unit="episode", initial=len(keys) - len(todo))
    t0 = time.perf_counter()
    interrupted = False
    try:
        if ray:
            _run_ray(todo, sweep, out, bar, address)
        else:
            _run_local(todo, sweep, out, bar, policies)
    except KeyboardInterrupt:
        # Ctrl-C: every finished episode is already on disk (save_episode is atomic); summarise
        # the runs whose episodes are all in, and leave the rest for a resumed sweep.
        interrupted = True
    finally:
        bar.close()
    wall = time.perf_counter() - t0
    done = sum(episode_path(out, sweep, k).is_file() for k in keys)
    failed, pending = gather(sweep, out, keys, command)
    return {
        "episodes": len(keys),
        "ran": done - (len(keys) - len(todo)),
        "skipped": len(keys) - len(todo),
        "failed_policies": failed,
        "pending_policies": pending,
        "interrupted": interrupted,
        "wall_time_s": wall,
    }


def gather(sweep: Sweep, out: Path, keys: Iterable[EpisodeKey], command: str | None = None) -> tuple[int, int]:
    """Summarise the stored episodes into each policy's JSON and write the reports; returns
    the numbers of (variant, task, policy) runs with a failed episode, and of those with an
    episode not yet run (an interrupted sweep's; no JSON is written for them)."""
    from .report import write_report

    groups: dict[tuple[Variant, str, str], list[EpisodeKey]] = {}
    for k in keys:
        groups.setdefault((k.variant, k.task, k.policy), []).append(k)
    failed = pending = 0
    for (variant, task, policy), ks in groups.items():
        d = sweep.task_dir(out, variant)
        paths = [episode_path(out, sweep, k) for k in ks]
        if not all(p.is_file() for p in paths):
            pending += 1
            continue
        results = [load_episode(p) for p in paths]
        errors = [r for r in results if isinstance(r, str)]
        if errors:
            failed += 1
            write_failure(d, task, policy, sweep.seed, variant.noise, len(ks), errors[0])
            continue
        result = PolicyResult(
            task,
            policy,
            sweep.seed,
            variant.noise,
            results,
            variant.vertebrae,
            param_set(variant.params, task, variant.vertebrae),
        )
        write_result(d, result, command)
    variants = sweep.variants()
    for v in variants:
        write_report(sweep.task_dir(out, v))
    if len(variants) > 1:
        lines = [
            "# UltraSpine benchmark sweep",
            "",
            "| variant | noise | parameters | vertebrae | report |",
            "|---|---|---|---|---|",
        ]
        for v in variants:
            params = ", ".join(f"{k} = {x:g}" for k, x in v.params) or "task's own"
            lines.append(
                f"| {v.name} | {'on' if v.noise else 'off'} | {params} | {v.vertebrae} | [{v.name}/report.md]({v.name}/report.md) |"
            )
        (out / "report.md").write_text("\n".join(lines) + "\n")
    return failed, pending


def main(args) -> int:
    """``ultraspine bench --sweep FILE`` / ``ultraspine bench ... --ray``."""
    from .raycluster import RayConnectionError

    try:
        if args.sweep:
            if args.task or args.policy:
                raise BenchError("give either --sweep FILE or --task/--policy, not both")
            sweep = Sweep.from_toml(args.sweep)
            command = f"ultraspine bench --sweep {args.sweep} --out {args.out}"
        else:
            if not args.task:
                raise BenchError("give --task (or --sweep FILE)")
            if not args.policy:
                raise BenchError("give at least one --policy")
            from .bench import command_line, parse_params

            params = parse_params(args.param)
            for flag, side in (("--plant-param", "plant"), ("--model-param", "model")):
                extra = parse_params(getattr(args, flag[2:].replace("-", "_")), flag)
                if extra:
                    params[side] = extra
            sweep = Sweep(
                tasks=[args.task],
                policies=list(args.policy),
                episodes=args.episodes,
                seed=args.seed,
                noise=[bool(args.noise)],
                steps=args.steps,
                vertebrae=[args.vertebrae],
                params=[params],
            ).validate()
            command = command_line(args)
        check_out(args.out)
        summary = run_sweep(
            sweep,
            args.out,
            ray=args.ray is not None,
            address=None if args.ray in (None, "local-default") else args.ray,
            resume=args.resume,
            progress=args.progress,
            command=command,
        )
    except (ValueError, FileNotFoundError, ImportError, _core.PluginError, RayConnectionError) as e:
        # As `ultraspine bench`: BenchError, PluginError and UnsupportedArchitecture are
        # ValueErrors, RayUnavailableError an ImportError; every refusal before a run.
        print(f"ultraspine bench: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        # Before the episodes (resolving policies) or while writing the summaries: the stored
        # episodes stay, and a resumed sweep (the same command) starts from them.
        print(
            f"ultraspine bench: interrupted; the finished episodes are kept in {args.out} "
            "(the same command resumes from them)",
            file=sys.stderr,
        )
        return 130
    done = summary["ran"] + summary["skipped"]
    if summary["interrupted"]:
        print(
            f"ultraspine bench: interrupted after {done} of {summary['episodes']} episodes; they are kept in "
            f"{args.out}, with the results and report of every policy whose episodes all finished "
            f"({summary['pending_policies']} unfinished; the same command resumes them)",
            file=sys.stderr,
        )
        return 130
    print(
        f"{summary['episodes']} episodes ({summary['ran']} run, {summary['skipped']} already done) in "
        f"{summary['wall_time_s']:.1f} s; wrote {Path(args.out) / 'report.md'}"
    )
    return 1 if summary["failed_policies"] else 0
