"""The robustness sweep through the real CLI, shortened: relative plant perturbations resolved
against each task's own parameters (the model stays nominal), per-task policies, one noise-free
seed, and the table / CSV / figure written from the sweep's JSON with the JSON's numbers; bad
factors refused with exit 2 and a message naming the file, the key and the value."""

from __future__ import annotations

import csv
import json
import re
from pathlib import Path

import matplotlib.image
import pytest
from ultraspine import _core, robustness
from ultraspine.cli import main
from ultraspine.shipped import markers
from ultraspine.sweep import Sweep

SWEEP = """
tasks = ["bend2d", "bend3d"]
policies = ["feedforward"]
task_policies = { bend2d = ["reference-mpc"] }
episodes = 2
seed = 3
noise = [true]
steps = 8
[[params]]
[[params]]
plant_scale = { stiffness = 0.8 }
"""


def test_noise_free_variants_run_noise_free_episodes(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(SWEEP.replace("noise = [true]", "noise = [false, true]\nnoise_free_episodes = 1"))
    keys = Sweep.from_toml(p).keys()
    # 2 parameter sets × (bend2d: 2 policies, bend3d: 1) × (1 noise-free + 2 noisy seeds).
    assert len(keys) == 2 * 3 * (1 + 2)
    assert {k.episode for k in keys if not k.variant.noise} == {0}
    assert {k.episode for k in keys if k.variant.noise} == {0, 1}


def nominal(task: str) -> dict:
    return json.loads(_core.Simulator(task).params_json())


@pytest.fixture(scope="module")
def sweep_out(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("robustness")
    (d / "sweep.toml").write_text(SWEEP)
    out = d / "out"
    assert main(["bench", "--sweep", str(d / "sweep.toml"), "--out", str(out), "--no-progress"]) == 0
    assert robustness.main(["--out", str(out)]) == 0
    return out


def records(out: Path) -> dict[Path, dict]:
    return {p: json.loads(p.read_text()) for p in sorted(out.glob("*/*/*.json"))}


@pytest.mark.slow
def test_plant_scale_changes_the_plant_only_against_each_tasks_own_values(sweep_out):
    recs = records(sweep_out)
    # reference-mpc on bend2d only; feedforward on both; 2 parameter sets.
    assert sorted({(r["task"], r["policy"]) for r in recs.values()}) == [
        ("bend2d", "feedforward"),
        ("bend2d", "reference-mpc"),
        ("bend3d", "feedforward"),
    ]
    assert len(recs) == 6
    for r in recs.values():
        assert r["status"] == "ok" and r["noise"] and r["episodes"] == 2
        assert r["params"] == {} and r["model_params"] == {}
        if "scale" in r:
            assert r["scale"] == {"plant_scale": {"stiffness": 0.8}}
            assert r["plant_params"] == {"stiffness": nominal(r["task"])["stiffness"] * 0.8}
        else:
            assert r["plant_params"] == {}
    # The perturbed plant is simulated: the error moves (the same seeds, the same noise).
    nom = json.loads((sweep_out / "noise" / "bend2d" / "feedforward.json").read_text())
    soft = json.loads((sweep_out / "noise_plant_scale.stiffness-0.8" / "bend2d" / "feedforward.json").read_text())
    assert soft["top_rms_position_error_m"] != nom["top_rms_position_error_m"]


@pytest.mark.slow
def test_the_table_and_csv_hold_the_json_numbers(sweep_out):
    recs = {p.resolve(): r for p, r in records(sweep_out).items()}
    rows = list(csv.DictReader((sweep_out / "robustness.csv").open()))
    assert len(rows) == len(recs)
    for row in rows:
        r = recs[Path(row["json"]).resolve()]
        assert float(row[robustness.METRIC]) == r["top_rms_position_error_m"]
        assert float(row[robustness.METRIC_SD]) == r["top_rms_position_error_std_m"]
        assert row["perturbation"] == ("plant stiffness ×0.8" if "scale" in r else "nominal")
    # The markdown: a table per (task, noise), cells mean ± sd in mm, rounded.
    text = (sweep_out / "robustness.md").read_text()
    sections = re.split(r"^## ", text, flags=re.M)[1:]
    assert [s.splitlines()[0] for s in sections] == [
        "bend2d, with the §8 noise (2 seeds)",
        "bend3d, with the §8 noise (2 seeds)",
    ]
    checked = 0
    for s in sections:
        head = s.splitlines()[0]
        task, noise = head.split(",")[0], "with the" in head
        lines = [line for line in s.splitlines() if line.startswith("| ")]
        cols = [c.strip() for c in lines[0].strip("|").split("|")][1:]
        assert cols == ["nominal", "plant stiffness ×0.8"]
        for line in lines[1:]:
            policy, *cells = [c.strip() for c in line.strip("|").split("|")]
            for col, c in zip(cols, cells):
                variant = ("noise" if noise else "no-noise") + (
                    "" if col == "nominal" else "_plant_scale.stiffness-0.8"
                )
                r = json.loads((sweep_out / variant / task / f"{policy}.json").read_text())
                mean, sd = (float(x) for x in c.split("±"))
                assert mean == pytest.approx(r["top_rms_position_error_m"] * 1e3, rel=5e-3)
                assert sd == pytest.approx(r["top_rms_position_error_std_m"] * 1e3, rel=5e-2)
                checked += 1
    assert checked == 6
    image = matplotlib.image.imread(sweep_out / "robustness.png")
    # One panel per task (columns) and noise setting (rows).
    assert image.shape[0] == 420 + 80 and image.shape[1] == 2 * 560


@pytest.mark.slow
def test_the_readme_block_and_the_figure_copies_are_written(sweep_out, tmp_path):
    begin, end = markers(robustness.README_BLOCK, "make robustness")
    readme = tmp_path / "README.md"
    readme.write_text(f"before\n{begin}\nan old table\n{end}\nafter\n")
    figures = tmp_path / "figures"
    assert robustness.main(["--out", str(sweep_out), "--readme", str(readme), "--figures", str(figures)]) == 0
    text = readme.read_text()
    assert text.startswith(f"before\n{begin}\n") and text.endswith(f"\n{end}\nafter\n")
    assert "an old table" not in text
    block = text.split(begin)[1].split(end)[0]
    md = (sweep_out / "robustness.md").read_text()
    # The same tables as robustness.md, under bold captions instead of headings.
    assert [x for x in block.splitlines() if x.startswith("|")] == [x for x in md.splitlines() if x.startswith("|")]
    assert "**bend2d, with the §8 noise (2 seeds)**" in block.splitlines()
    assert "##" not in block
    for name in ("robustness.png", "robustness.csv"):
        assert (figures / name).read_bytes() == (sweep_out / name).read_bytes()
    # A file without the block's markers is refused, and left as it was.
    other = tmp_path / "other.md"
    other.write_text("no markers\n")
    assert robustness.main(["--out", str(sweep_out), "--readme", str(other)]) == 2
    assert other.read_text() == "no markers\n"


def test_the_readmes_robustness_block_holds_the_shipped_csvs_numbers():
    """The README's block and docs/figures/robustness.csv come from the same `make robustness`
    run: every cell is the CSV row's mean ± sd as robustness.cell formats it, and every row
    has its cell."""
    root = Path(__file__).resolve().parents[2]
    rows = list(csv.DictReader((root / "docs" / "figures" / "robustness.csv").open()))
    by = {(r["task"], r["noise"] == "True", robustness.short_policy(r["policy"]), r["perturbation"]): r for r in rows}
    begin, end = markers(robustness.README_BLOCK, "make robustness")
    block = (root / "README.md").read_text().split(begin, 1)[1].split(end, 1)[0]
    checked, task, noise, cols = 0, None, None, []
    for line in block.splitlines():
        if line.startswith("**"):
            head = line.strip("*")
            task, noise = head.split(",")[0], "with the" in head
        elif line.startswith("| policy |"):
            cols = [c.strip() for c in line.strip("|").split("|")][1:]
        elif line.startswith("| "):
            policy, *cells = [c.strip() for c in line.strip("|").split("|")]
            for col, text in zip(cols, cells, strict=True):
                r = by[(task, noise, policy, col)]
                run = robustness.Run(
                    task=task,
                    noise=noise,
                    policy=r["policy"],
                    perturbation=col,
                    order=(),
                    mean_m=float(r[robustness.METRIC]),
                    sd_m=float(r[robustness.METRIC_SD]),
                    episodes=int(r["episodes"]),
                    path=Path(r["json"]),
                )
                assert text == robustness.cell(run), (task, noise, policy, col)
                checked += 1
    assert checked == len(rows) > 0


@pytest.mark.parametrize(
    "table, message",
    [
        (
            "plant_scale = { stiffness = -0.5 }",
            "params[0].plant_scale stiffness: a factor must be a finite number > 0, got -0.5",
        ),
        (
            "plant_scale = { damping = 0.0 }",
            "params[0].plant_scale damping: a factor must be a finite number > 0, got 0.0",
        ),
        (
            "plant_scale = { damping = inf }",
            "params[0].plant_scale damping: a factor must be a finite number > 0, got inf",
        ),
        (
            'plant_scale = { damping = "2" }',
            "params[0].plant_scale damping: a factor must be a finite number > 0, got '2'",
        ),
        ("plant_scale = { mass = 1.2 }", "params[0].plant_scale: unknown model parameter 'mass'"),
        ("plant_scale = 1.2", "params[0].plant_scale must be a table of parameters, got 1.2"),
        (
            "plant = { damping = 60.0 }\nplant_scale = { damping = 1.2 }",
            "params[0]: damping is set in more than one of its tables (plant, plant_scale)",
        ),
    ],
)
def test_bad_factors_are_refused_with_the_file_key_and_value(tmp_path, capsys, table, message):
    p = tmp_path / "bad.toml"
    p.write_text(f'tasks = ["bend2d"]\npolicies = ["feedforward"]\n[[params]]\n{table}\n')
    assert main(["bench", "--sweep", str(p), "--out", str(tmp_path / "out"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert f"ultraspine bench: error: {p}: {message}" in err
    assert not (tmp_path / "out").exists()


def test_task_policies_must_name_a_task_of_the_sweep(tmp_path, capsys):
    p = tmp_path / "bad.toml"
    p.write_text('tasks = ["bend2d"]\npolicies = ["feedforward"]\ntask_policies = { bend3d = ["zero-change"] }\n')
    assert main(["bench", "--sweep", str(p), "--out", str(tmp_path / "out")]) == 2
    assert "task_policies.bend3d: 'bend3d' is not one of the sweep's tasks" in capsys.readouterr().err


def test_no_results_is_a_clear_error(tmp_path, capsys):
    assert robustness.main(["--out", str(tmp_path)]) == 2
    assert "no benchmark results" in capsys.readouterr().err
