# UltraSpine: the two commands of the README are `make demo` and `make test`.
# Every target sets up what it needs: the Rust build and, where Python is used, `.venv`.

CARGO ?= cargo
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
OUT ?= out
export CARGO_TERM_COLOR ?= never
# The Python suites run on every core (pytest-xdist), one test file per worker so that a
# file's module fixtures (trained models, FMU builds) are made once; the slowest tests are
# listed at the end of each run.
PYTEST_WORKERS ?= 2
PYTEST := $(PY) -m pytest -q -n $(PYTEST_WORKERS) --dist loadfile --durations=8

.PHONY: all demo test test-fast lint lint-rust lint-python test-rust test-rust-build bench venv venv-test fmu clean

all: test

# The virtualenv. `venv`: what the demo runs on (requirements/env.txt: no torch, no Ray);
# `venv-test`: every pinned requirements file (training, FMU tests, Ray), for the tests and
# benches.
DEMO_REQUIREMENTS := requirements/env.txt
REQUIREMENTS := $(sort $(wildcard requirements/*.txt))
# The installs go through uv (from PyPI, into the venv itself): the test requirements (torch's
# CUDA wheels, Ray) took pip 216 s and 190 s of CPU on a fresh machine, uv 50 s and 30 s of
# CPU with an empty cache, and that CPU is taken from the Rust builds `make test` runs beside
# the install. uv reads the requirements files as pip does; SSL_CERT_FILE passes on the CA
# bundle pip is given here, if any. Version checked with `pip index versions uv` (Dec 2026).
UV_VERSION := 0.13.15
PIP_INSTALL = $(if $(PIP_CERT),SSL_CERT_FILE=$(PIP_CERT) )$(VENV)/bin/uv pip install --quiet --python $(PY)
# (A venv made before uv was used gets it on its next install.)
ENSURE_UV = $(VENV)/bin/uv --version 2>/dev/null | grep -qx "uv $(UV_VERSION)" || \
	$(PY) -m pip install --quiet --disable-pip-version-check uv==$(UV_VERSION)
venv: $(VENV)/.installed
$(VENV)/.installed: $(DEMO_REQUIREMENTS)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(ENSURE_UV)
	$(PIP_INSTALL) $(foreach r,$(DEMO_REQUIREMENTS),-r $(r))
	touch $@
venv-test: $(VENV)/.installed-test
$(VENV)/.installed-test: $(REQUIREMENTS) $(VENV)/.installed
	$(ENSURE_UV)
	$(PIP_INSTALL) $(foreach r,$(REQUIREMENTS),-r $(r))
	touch $@

lint: lint-rust lint-python

# One clippy and one rustdoc over the whole workspace (the pyo3 crate included): a single
# feature resolution, so every dependency is checked once. Before them, tests/feature_union.py:
# maturin's build of the extension shares every crate of the test build (RUST_TEST_PACKAGES)
# but pyo3's (env/Cargo.toml's feature union), as `make test` relies on.
lint-rust:
	$(CARGO) fmt --all -- --check
	$(PYTHON) tests/feature_union.py $(RUST_TEST_PACKAGES)
	$(CARGO) clippy --workspace --all-targets -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --no-deps --workspace

# ruff (lint and format) on every Python file; the extension's stubs against the built module.
PY_SOURCES := env/python env/tests env/bench fmu/tests/python fmu/bench fmu/examples tests/portable_math.py tests/glibc_variants.py tests/feature_union.py
# lint-python-run: the same on what is built (`make test` runs it beside the suites).
.PHONY: lint-python-run test-python test-python-run
lint-python: venv-test env-develop
	$(MAKE) --no-print-directory lint-python-run
lint-python-run:
	$(VENV)/bin/ruff check --config env/pyproject.toml $(PY_SOURCES)
	$(VENV)/bin/ruff format --check --config env/pyproject.toml $(PY_SOURCES)
	cd env/python && ../../$(PY) -m mypy.stubtest ultraspine._core

# Every Python suite ($(PYTHON_SUITES), added by the fragments with the builds and the
# environment they need) in one pytest run: one pool of workers over all their files, so that
# the short FMU files fill the gaps the env suite's minute-long files leave at its end (two
# runs each ended on one busy worker). env/pyproject.toml is the configuration of both.
test-python: venv-test $(PYTHON_SUITE_BUILDS)
	$(MAKE) --no-print-directory test-python-run
test-python-run:
	$(PYTHON_SUITE_ENV) $(PYTEST) -c env/pyproject.toml $(PYTHON_SUITES)

# Every crate's tests in one build, the extension crate's unit tests included (linked against
# libpython: its `extension-module` feature is off outside maturin). In the `optimized`
# profile: the dependencies are then the one optimised build that the extension module, the
# heavy tests (the same test binaries, run again with `--ignored`) and the packager use, not
# a second one for the dev profile; that build was a sixth of a fresh `make test`'s CPU time.
# (Plain `cargo test` stays on the dev profile, with debug assertions, for quick rebuilds.)
# The benchmarks' crate is left out: criterion and its stack are for `make bench` only.
RUST_TEST_PACKAGES := --workspace --exclude ultraspine-benches
RUST_TEST := $(CARGO) test $(RUST_TEST_PACKAGES) --profile optimized
# For the tests that build against the test build (env/tests/test_bench.py).
.PHONY: print-rust-test-packages
print-rust-test-packages:
	@echo $(RUST_TEST_PACKAGES)
test-rust:
	$(RUST_TEST)
test-rust-build:
	$(RUST_TEST) --no-run

# Component fragments (FMUs, controllers, ...) add their targets and test steps.
-include $(sort $(wildcard mk/*.mk))

# `make test`, in three phases, each running two things at once so that neither core idles:
# 1. the Rust gates and the optimized test build, beside the virtualenv's install (mostly
#    download and unpacking; torch alone is ~3 GB);
# 2. the Rust tests and the heavy ones, then the Python suites' builds that share the test
#    build's cargo lock ($(LOCKED_SUITE_BUILDS): the extension module), beside the builds that
#    do not ($(EXTRA_TEST_BUILDS): the FMUs, a release build whose last crate compiles and links
#    on one core for half a minute, a core the extension's build takes);
# 3. the Python gates beside every Python suite in one pytest run.
# A background job's output is shown when it ends, and any failure fails the target.
# XTASK_BIN: the packager binary the test build linked (xtask/tests/cli.rs), see mk/fmu.mk.
TEST_MAKE = $(MAKE) XTASK_BIN=$(abspath target/optimized/xtask)
LOCKED_SUITE_BUILDS = $(filter-out $(EXTRA_TEST_BUILDS),$(PYTHON_SUITE_BUILDS))
test:
	@mkdir -p $(OUT)
	$(MAKE) venv-test > $(OUT)/venv-install.log 2>&1 & venv=$$!; \
	$(MAKE) lint-rust test-rust-build; rust=$$?; \
	wait $$venv; installed=$$?; echo "--- make venv-test:"; cat $(OUT)/venv-install.log; \
	test $$rust -eq 0 && test $$installed -eq 0
	$(TEST_MAKE) $(EXTRA_TEST_BUILDS) > $(OUT)/test-builds.log 2>&1 & builds=$$!; \
	$(MAKE) test-rust $(EXTRA_RUST_TESTS) && $(TEST_MAKE) $(LOCKED_SUITE_BUILDS); ran=$$?; \
	wait $$builds; built=$$?; echo "--- make $(EXTRA_TEST_BUILDS):"; cat $(OUT)/test-builds.log; \
	test $$ran -eq 0 && test $$built -eq 0
	$(TEST_MAKE) lint-python-run > $(OUT)/lint-python.log 2>&1 & lint=$$!; \
	$(TEST_MAKE) test-python-run; tests=$$?; \
	wait $$lint; linted=$$?; echo "--- make lint-python:"; cat $(OUT)/lint-python.log; \
	test $$tests -eq 0 && test $$linted -eq 0

# The quick tier: the Rust tests and every Python test not marked `slow` (Ray, RLlib,
# training, subprocess batteries), with the build done: a few minutes on 2 cores.
test-fast: test-rust $(EXTRA_FAST_TESTS)

# The open-loop example is built beside the benchmark, on one job: an example pulls in the core's
# dev-dependencies (proptest, csv) and their features, a build of its own that would otherwise
# run after the benchmark while the benchmark's Python, on one core, leaves the other idle.
FEEDFORWARD_EXAMPLE := target/optimized/examples/feedforward
demo: fmu $(EXTRA_DEMO_BUILDS)
	@mkdir -p $(OUT)
	$(CARGO) build --profile optimized -j 1 -p ultraspine-core --example feedforward > $(OUT)/example-build.log 2>&1 & build=$$!; \
	$(MAKE) --no-print-directory $(EXTRA_DEMOS); ran=$$?; \
	wait $$build; built=$$?; test $$built -eq 0 || cat $(OUT)/example-build.log; \
	test $$ran -eq 0 && test $$built -eq 0
	$(FEEDFORWARD_EXAMPLE) $(OUT)/feedforward
	@cat $(OUT)/report.md
	@echo "wrote $(OUT)/report.md, $(OUT)/<task>/ (JSON, trajectories, figures), $(OUT)/feedforward/*.csv and dist/fmi{2,3}/UltraSpine{2D,3D}.fmu"

bench: $(EXTRA_BENCHES)
	$(CARGO) bench -p ultraspine-benches --bench dynamics

clean:
	$(CARGO) clean
	rm -rf $(VENV) $(OUT) dist
