"""pytest configuration of the FMU tests (run `make fmu` first; `make test-fmu` does)."""

import fmu_helpers


def pytest_sessionfinish(session, exitstatus):
    fmu_helpers.cleanup()


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "slow: subprocess batteries and whole closed loops (`make test-fast` skips them)"
    )
