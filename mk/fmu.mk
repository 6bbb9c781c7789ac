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

.PHONY: fmu fmu-xml test-fmu test-fmu-rust test-fmu-python bench-fmu

fmu:
	$(CARGO) run -p xtask -- fmu

fmu-xml:
	$(CARGO) run -p xtask -- xml

test-fmu-rust:
	$(CARGO) test -p ultraspine-fmu

# env-develop: test_mpc_through_fmu.py drives the FMU with the `ultraspine` extension's MPC.
test-fmu-python: fmu venv env-develop
	$(PY) -m pytest -q fmu/tests/python

test-fmu: test-fmu-rust test-fmu-python

bench-fmu: fmu venv
	$(CARGO) build --release -p xtask
	$(PY) fmu/bench/bench_fmu.py

# Hooks of the root Makefile: `make test` runs the pytest FMU suite (the Rust FMU tests run
# in `cargo test`), `make bench` the FMU bench.
EXTRA_TESTS += test-fmu-python
EXTRA_BENCHES += bench-fmu
