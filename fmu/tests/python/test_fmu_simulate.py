"""fmpy co-simulation runs: input CSVs, the shipped reference result, and replays of the
published input sequences through the legacy variants."""

import csv
import math
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmu_helpers import CASES, LEGACY, ROOT, fmu_path, unzipped

VECTORS = ROOT / "tests" / "vectors"


def rest_start(version, model):
    _, md = unzipped(version, model)
    return [(v.name, float(v.start)) for v in md.modelVariables if v.name.startswith("rest_length[")]


def staircase(times, rows, names):
    """A zero-order-hold input table: row k holds on [times[k], times[k+1]] (fmpy applies the
    value after a duplicated time stamp at that instant)."""
    data = []
    for k in range(len(rows)):
        data.append((times[k], *rows[k]))
        data.append((times[k + 1], *rows[k]))
    dtype = [("time", np.float64)] + [(n, np.float64) for n in names]
    return np.array(data, dtype=dtype)


@pytest.mark.parametrize("version,model", CASES)
def test_simulate_with_input_signal(version, model):
    names, r0 = zip(*rest_start(version, model))
    t = np.linspace(0.0, 0.1, 11)
    rows = [[r * (1.0 - 0.03 * math.sin(20 * tk)) for r in r0] for tk in t[:-1]]
    signal = staircase(list(t), rows, names)
    res = simulate_fmu(
        fmu_path(version, model),
        fmi_type="CoSimulation",
        stop_time=0.1,
        output_interval=1e-3,
        input=signal,
        validate=True,
    )
    assert len(res) == 101
    for n in res.dtype.names:
        assert np.all(np.isfinite(res[n])), n
    # The input moved the spine, and tensions respond.
    assert np.ptp(res["state[1]"]) > 0 or np.ptp(res["tension[1]"]) > 1e-6


@pytest.mark.parametrize("version,model", CASES)
def test_fmpy_cli_simulate_with_input_file(tmp_path, version, model):
    names, r0 = zip(*rest_start(version, model))
    inp = tmp_path / "in.csv"
    with open(inp, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time", *names])
        w.writerow([0.0, *r0])
        w.writerow([0.05, *[r * 0.98 for r in r0]])
    out = tmp_path / "out.csv"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "fmpy",
            "simulate",
            fmu_path(version, model),
            "--interface-type",
            "CoSimulation",
            "--validate",
            "--input-file",
            str(inp),
            "--output-interval",
            "0.001",
            "--stop-time",
            "0.05",
            "--output-file",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    header = out.read_text().splitlines()[0]
    assert '"state[1]"' in header and '"tension[1]"' in header


@pytest.mark.parametrize("version,model", CASES)
def test_default_experiment_reproduces_the_shipped_reference(version, model):
    with zipfile.ZipFile(fmu_path(version, model)) as z:
        lines = z.read(f"extra/org.ultraspine.reference/{model}_ref.csv").decode().splitlines()
    header = [h.strip('"') for h in lines[0].split(",")]
    ref = np.array([[float(x) for x in line.split(",")] for line in lines[1:]])
    _, md = unzipped(version, model)
    de = md.defaultExperiment
    res = simulate_fmu(
        fmu_path(version, model),
        fmi_type="CoSimulation",
        output=header[1:],
        stop_time=float(de.stopTime),
        output_interval=float(de.stepSize),
    )
    assert len(res) == len(ref)
    # Time is fmpy's own clock (within rounding of the FMU's t0 + n h); every output is exact.
    np.testing.assert_allclose(res["time"], ref[:, 0], rtol=0, atol=1e-12)
    for c, name in enumerate(header[1:], start=1):
        np.testing.assert_array_equal(res[name], ref[:, c], err_msg=name)


def read_vectors(name):
    with open(VECTORS / name) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    return rows


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_legacy_2d_replays_the_published_closed_loop(version):
    """tcst2018, forward Euler, h = 1e-5: the recorded inputs of the published 2D MPC run
    (absolute rest lengths) replayed open loop through fmpy reproduce the recorded states."""
    rows = read_vectors("2d_mpc_published_nodisturb_replay.csv")
    keys = ["x", "z", "theta", "dx", "dz", "dtheta"]
    n = len(rows) - 1
    times = [k * 1e-5 for k in range(n + 1)]
    inputs = [[float(r[f"u{j}_applied"]) for j in range(1, 5)] for r in rows[:n]]
    signal = staircase(times, inputs, [f"rest_length[{j}]" for j in range(1, 5)])
    start = dict(LEGACY["UltraSpine2D"])
    start.update({f"initial_state[{i + 1}]": float(rows[0][f"{k}_rec"]) for i, k in enumerate(keys)})
    res = simulate_fmu(
        fmu_path(version, "UltraSpine2D"),
        fmi_type="CoSimulation",
        start_values=start,
        input=signal,
        stop_time=times[-1],
        output_interval=1e-5,
        output=[f"state[{i}]" for i in range(1, 7)],
    )
    assert len(res) == n + 1
    worst = 0.0
    for k in range(n + 1):
        for i, key in enumerate(keys):
            ref = float(rows[k][f"{key}_replay"])
            err = abs(res[f"state[{i + 1}]"][k] - ref)
            worst = max(worst, err / (1.0 + abs(ref)))
    print(f"2D replay: worst relative error {worst:.3g}")
    assert worst < 1e-12, worst


@pytest.mark.parametrize("version", ["fmi2", "fmi3"])
def test_legacy_3d_replays_the_published_run(version):
    """acc2017, legacy staging, h = 1e-3: the published retractions u (rest length r0 - u)
    replayed open loop reproduce the recorded no-noise 3D run (to the accuracy the
    original's generated L-dot allows, 1.5e-6 m / 2.4e-5 rad per tests/vectors/README.md)."""
    rows = read_vectors("3d_mpc_published_nonoise_recorded.csv")
    _, md = unzipped(version, "UltraSpine3D")
    r0 = [0.1] * 4 + [0.187] * 4
    r0 = r0 * 3
    n = len(rows) - 1
    times = [k * 1e-3 for k in range(n + 1)]
    inputs = [[r0[j] - float(rows[k][f"u{j + 1}"]) for j in range(24)] for k in range(1, n + 1)]
    signal = staircase(times, inputs, [f"rest_length[{j}]" for j in range(1, 25)])
    res = simulate_fmu(
        fmu_path(version, "UltraSpine3D"),
        fmi_type="CoSimulation",
        start_values=dict(LEGACY["UltraSpine3D"]),
        input=signal,
        stop_time=times[-1],
        output_interval=1e-3,
        output=[f"state[{i}]" for i in range(1, 37)],
    )
    assert len(res) == n + 1
    names = ["x", "y", "z", "T", "G", "P"]
    worst_pos = 0.0
    for k in range(n + 1):
        for b in range(3):
            for c in range(6):
                ref = float(rows[k][f"{names[c]}{b + 2}_rec"])
                got = res[f"state[{12 * b + c + 1}]"][k]
                worst_pos = max(worst_pos, abs(got - ref))
    print(f"3D replay: worst state error {worst_pos:.3g}")
    assert worst_pos < 5e-5, worst_pos


@pytest.mark.parametrize("version,model", CASES)
def test_model_exchange_with_fmpy_cvode_agrees_with_co_simulation(version, model):
    """The importer integrates der(state) itself (CVode, tight tolerance); the result agrees
    with the FMU's own RK4 co-simulation."""
    names, r0 = zip(*rest_start(version, model))
    t = [0.0, 0.05, 0.1]
    rows = [[r * 0.97 for r in r0], [r * 0.99 for r in r0]]
    signal = staircase(t, rows, names)
    outputs = [f"state[{i}]" for i in (1, 2, 3)]
    kw = dict(stop_time=0.1, output_interval=1e-3, input=signal, output=outputs, validate=True)
    cs = simulate_fmu(fmu_path(version, model), fmi_type="CoSimulation", **kw)
    me = simulate_fmu(fmu_path(version, model), fmi_type="ModelExchange", solver="CVode", relative_tolerance=1e-9, **kw)
    for n in outputs:
        np.testing.assert_allclose(me[n][-1], cs[n][-1], rtol=1e-5, atol=1e-7, err_msg=n)
