"""pytest configuration of the FMU tests (run `make fmu` first; `make test-fmu` does)."""

import fmu_helpers


def pytest_sessionfinish(session, exitstatus):
    fmu_helpers.cleanup()
