"""Configured controllers: presets, configuration files and overrides from Python and the CLI,
the resolved configuration in the results, and bad configurations refused before anything
runs (ValueError / exit 2 naming the file, the key and the value)."""

import json
from pathlib import Path

import gymnasium as gym
import pytest
from ultraspine import _core
from ultraspine.bench import slug
from ultraspine.cli import main
from ultraspine.policies import PRESETS, ControllerPolicy
from ultraspine.sweep import Sweep, run_sweep

ROOT = Path(__file__).resolve().parents[2]


def bench(tmp_path: Path, *args: str) -> int:
    return main(["bench", "--out", str(tmp_path / "out"), "--no-progress", *args])


def test_presets_are_the_crates():
    assert PRESETS == {"smoothing-mpc": ("paper", "acc2017"), "reference-mpc": ("paper", "tcst2018")}


def test_controller_policy_takes_a_preset_and_overrides_and_shows_the_resolved_configuration():
    env = gym.make("ultraspine/Bend2D-v0", action_mode="metres")
    p = ControllerPolicy("reference-mpc", env, preset="paper", config={"r": 3.5, "solver": {"max_iter": 40}})
    assert p.name == "reference-mpc@paper"
    assert p.config["r"] == 3.5
    assert p.config["solver"]["max_iter"] == 40
    assert p.config["solver"]["tolerance"] == 1e-8
    assert p.config["formulation"] == "exact"
    assert ControllerPolicy("feedforward", env).config is None
    obs, _ = env.reset(seed=0)
    p.reset(0)
    assert p.act(obs).shape == (4,)


def test_tcst2018_preset_is_the_original_controller():
    c = _core.Controller("reference-mpc@tcst2018", "bend2d-legacy", 3).config
    assert (c["formulation"], c["q"], c["p"], c["r"], c["u_min"], c["enforce_u_max"], c["min_height"]) == (
        "tcst2018",
        1.0,
        1.0,
        10.0,
        0.0,
        False,
        0.075,
    )
    c = _core.controller_config("smoothing-mpc@acc2017")
    assert (c["formulation"], c["horizon"], c["nominal_box"], c["taut_min_tension"]) == (
        "acc2017-lp",
        10,
        [0.2, 0.0],
        "none",
    )


def test_the_example_file_loads():
    c = _core.controller_config(f"smoothing-mpc@{ROOT / 'controllers/examples/acc2017.toml'}")
    assert c["formulation"] == "acc2017-lp"
    assert c["solver"]["time_limit_s"] == 30.0


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"config": {"horizn": 3}}, "config: unknown key `horizn` for reference-mpc"),
        (
            {"config": {"horizon": "ten"}},
            'config: reference-mpc.horizon = "ten": invalid type: string "ten", expected usize',
        ),
        ({"config": {"r": -1.0}}, "config: reference-mpc.r: must be finite and > 0, got -1"),
        ({"config": {"solver": {"tolerance": 2.0}}}, "reference-mpc.solver.tolerance: must be in (0, 1), got 2"),
        ({"preset": "acc2017"}, "unknown preset `acc2017` for reference-mpc (presets: paper, tcst2018)"),
    ],
)
def test_bad_configurations_are_value_errors_naming_key_and_value(kwargs, message):
    with pytest.raises(ValueError) as e:
        _core.Controller("reference-mpc", "bend2d", 3, **kwargs)
    assert message in str(e.value)


def test_a_configuration_file_round_trips_through_the_result_json(tmp_path):
    f = tmp_path / "my_mpc.toml"
    f.write_text('preset = "tcst2018"\nr = 10.0\n')
    spec = f"reference-mpc@{f}"
    assert bench(tmp_path, "--task", "bend2d-legacy", "--policy", spec, "--steps", "20") == 0
    r = json.loads((tmp_path / "out" / "bend2d-legacy" / f"{slug(spec)}.json").read_text())
    assert slug(spec) == "reference-mpc@my_mpc"
    assert r["config"] == _core.controller_config(spec)
    # The recorded configuration, as a JSON file, resolves to itself.
    saved = tmp_path / "recorded.json"
    saved.write_text(json.dumps(r["config"]))
    assert _core.controller_config(f"reference-mpc@{saved}") == r["config"]
    report = (tmp_path / "out" / "report.md").read_text()
    assert f"`{spec}`: from file `{f}`; enforce_u_max = False, formulation = tcst2018" in report


@pytest.mark.parametrize(
    "text, needles",
    [
        ("horizn = 3\n", ["unknown key `horizn`"]),
        ('horizon = "ten"\n', ['smoothing-mpc.horizon = "ten"', "expected usize"]),
        ('preset = "acc2017"\nhorizon = 0\n', ["smoothing-mpc.horizon: must be >= 2, got 0"]),
        ('preset = "acc2016"\n', ["unknown preset `acc2016`"]),
    ],
)
def test_a_bad_configuration_file_stops_the_bench_with_exit_2(tmp_path, capsys, text, needles):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    assert bench(tmp_path, "--task", "bend2d", "--policy", "feedforward", "--policy", f"smoothing-mpc@{f}") == 2
    err = capsys.readouterr().err
    assert str(f) in err
    for n in needles:
        assert n in err, err
    # Nothing ran.
    assert not (tmp_path / "out").exists()


def test_a_missing_file_or_unknown_preset_stops_the_bench_with_exit_2(tmp_path, capsys):
    missing = tmp_path / "missing.toml"
    assert bench(tmp_path, "--task", "bend2d", "--policy", f"smoothing-mpc@{missing}") == 2
    assert f"{missing}: cannot read the configuration" in capsys.readouterr().err
    assert bench(tmp_path, "--task", "bend2d", "--policy", "reference-mpc@nope") == 2
    assert "unknown preset `nope` for reference-mpc" in capsys.readouterr().err
    assert bench(tmp_path, "--task", "bend2d", "--policy", "feedforward@paper") == 2
    assert "takes no configuration" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_legacy_reproduction_is_reported_beside_the_published_figures(tmp_path):
    assert bench(tmp_path, "--task", "bend2d-legacy", "--policy", "reference-mpc@tcst2018") == 0
    report = (tmp_path / "out" / "report.md").read_text()
    assert "| policy | noise | figure | published | reproduced | ratio |" in report
    # The published 0.197 cm final x error, reproduced (the full closed loop agrees to 2e-9 m).
    row = next(line for line in report.splitlines() if "final_ex_m[0]" in line)
    assert row.split("|")[4].strip() == "0.197"
    assert abs(float(row.split("|")[6]) - 1.0) < 0.005


def test_sweep_files_list_configured_policies(tmp_path):
    f = tmp_path / "sweep.toml"
    f.write_text(
        'tasks = ["bend2d-legacy"]\npolicies = ["reference-mpc@tcst2018", "reference-mpc"]\nepisodes = 1\nsteps = 10\n'
    )
    summary = run_sweep(Sweep.from_toml(f), tmp_path / "out", progress=False)
    assert summary["failed_policies"] == 0
    r = json.loads((tmp_path / "out" / "bend2d-legacy" / "reference-mpc@tcst2018.json").read_text())
    assert r["config"]["formulation"] == "tcst2018"
    assert json.loads((tmp_path / "out" / "bend2d-legacy" / "reference-mpc.json").read_text())["config"]["r"] == 2.0
