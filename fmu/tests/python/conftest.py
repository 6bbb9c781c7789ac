"""pytest configuration of the FMU tests (run `make fmu` first; `make test-fmu` does)."""

import multiprocessing
import sys
from pathlib import Path

import fmu_helpers

# The repository's own test helpers (tests/portable_math.py: the libm-call scanner), shared
# by the env and FMU suites.
sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "tests"))


def pytest_sessionfinish(session, exitstatus):
    fmu_helpers.cleanup()


def pytest_configure(config):
    # Before any test can start multiprocessing's fork server (SB3's SubprocVecEnv does, in the
    # env suite that shares the workers): run_isolated's children then start with fmpy imported.
    multiprocessing.set_forkserver_preload(fmu_helpers.FORK_SERVER_PRELOAD)
    config.addinivalue_line(
        "markers", "slow: subprocess batteries and whole closed loops (`make test-fast` skips them)"
    )
