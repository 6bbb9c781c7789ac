# FMUs (ultraspine-fmu + xtask): packaging, tests and bench. Included by the root Makefile.
#
# fmu         package dist/fmi2/UltraSpine{2D,3D}.fmu and dist/fmi3/UltraSpine{2D,3D}.fmu
#             (release build of the cdylib, model descriptions checked against the table)
# fmu-xml     regenerate modelDescription/ from the variable table (then commit it)
# test-fmu    the Rust FMU tests (in-process C API, XML vs table, issue 14, the seeded call-sequence
#             fuzz: ULTRASPINE_FUZZ_SEQUENCES=N for a longer run) and the pytest suite that
#             drives the packaged FMUs through fmpy (validate, simulate, state, derivatives,
#             error cases in subprocesses, exported symbols, glibc floor, the reference MPC
#             driving the 2D FMU through its FMI interface vs the native closed loop)
# bench-fmu   steps/s through fmpy vs the core called directly, reset and set-state costs

.PHONY: fmu fmu-xml fmu-toolchain test-fmu test-fmu-rust test-fmu-python test-fmu-python-fast bench-fmu

# The binary is linked against glibc $(FMU_GLIBC) (2.17: CentOS 7 / manylinux2014, what most
# Linux importers still run on) by cargo-zigbuild with zig from PyPI, so that it loads on
# older distributions than the build machine. `make fmu FMU_GLIBC=` builds against the
# machine's glibc with plain cargo (no toolchain needed). Both tools come from PyPI as
# prebuilt binaries into the venv (`cargo install cargo-zigbuild` would compile it, about two
# minutes of a fresh machine's `make demo`); cargo finds `cargo-zigbuild` on PATH. Checked
# with `pip index versions NAME` (Dec 2026): cargo-zigbuild's newest wheel is 0.24.1, and it
# links the FMUs against GLIBC_2.17 with this zig.
FMU_GLIBC ?= 2.17
# The packager runs in the `optimized` profile: its dependencies (the core, nalgebra, clarabel)
# are then the same build the extension module and the heavy tests use, not a third one.
#
# XTASK_BIN (set by `make test`): run that packager binary instead, the one the workspace's
# test build linked (xtask/tests/cli.rs). `cargo run -p xtask` alone resolves the
# dependencies' features for xtask only (the test build adds the dev-dependencies' and the
# extension's), so it compiled nalgebra, clarabel and the core again: 39 s of a fresh
# `make test`.
XTASK_BIN ?=
XTASK := $(if $(XTASK_BIN),$(XTASK_BIN),$(CARGO) run --profile optimized -p xtask --)
ZIGLANG_VERSION := 0.17.1
CARGO_ZIGBUILD_VERSION := 0.24.1

fmu-toolchain: venv
	($(PY) -m pip show ziglang && $(PY) -m pip show cargo-zigbuild) >/dev/null 2>&1 || \
		{ $(ENSURE_UV) && $(PIP_INSTALL) ziglang==$(ZIGLANG_VERSION) cargo-zigbuild==$(CARGO_ZIGBUILD_VERSION); }

# cargo-zigbuild runs zig as `python3 -m ziglang`: the venv's python comes first on PATH.
ifneq ($(FMU_GLIBC),)
fmu: fmu-toolchain
	PATH="$(abspath $(VENV))/bin:$$PATH" ULTRASPINE_FMU_GLIBC=$(FMU_GLIBC) $(XTASK) fmu
else
fmu:
	$(XTASK) fmu
endif

fmu-xml:
	$(XTASK) xml

test-fmu-rust:
	$(CARGO) test -p ultraspine-fmu

# What the FMU suite runs with, here and in `make test`'s one pytest run (PYTHON_SUITE_ENV): the
# glibc floor its symbol-version test expects.
FMU_SUITE_ENV = ULTRASPINE_FMU_GLIBC=$(FMU_GLIBC)
# env-develop: test_mpc_through_fmu.py drives the FMU with the `ultraspine` extension's MPC.
test-fmu-python: fmu venv-test env-develop
	$(FMU_SUITE_ENV) $(PYTEST) fmu/tests/python

test-fmu-python-fast: fmu venv-test env-develop
	$(FMU_SUITE_ENV) $(PYTEST) -m "not slow" fmu/tests/python

test-fmu: test-fmu-rust test-fmu-python

bench-fmu: fmu venv-test
	$(CARGO) build --release -p xtask
	$(PY) fmu/bench/bench_fmu.py

# Hooks of the root Makefile: `make test` packages the FMUs beside the Rust tests and runs
# the pytest FMU suite (the Rust FMU tests run in `cargo test`), `make bench` the FMU bench.
EXTRA_TEST_BUILDS += fmu
PYTHON_SUITES += fmu/tests/python
PYTHON_SUITE_BUILDS += fmu
PYTHON_SUITE_ENV += $(FMU_SUITE_ENV)
EXTRA_FAST_TESTS += test-fmu-python-fast
EXTRA_BENCHES += bench-fmu
