# Controllers crate (ultraspine-controllers): tests and benchmarks. Included by the root Makefile.
#
# test-controllers          the crate's tests in debug mode (fast: a few minutes on 2 cores)
# test-controllers-release  adds the heavy closed-loop checks (3D n = 3, full paper episodes;
#                           marked #[ignore]) in release mode
# bench-controllers         criterion: time per control step of each MPC on 2D and 3D n = 3
# results-controllers       the table of every policy on every task (examples/closed_loop.rs)

.PHONY: test-controllers test-controllers-release bench-controllers results-controllers

test-controllers:
	$(CARGO) test -p ultraspine-controllers

test-controllers-release:
	$(CARGO) test --release -p ultraspine-controllers -- --include-ignored

bench-controllers:
	$(CARGO) bench -p ultraspine-benches --bench mpc

results-controllers:
	$(CARGO) run --release -p ultraspine-controllers --example closed_loop

# Hooks of the root Makefile: `make test` runs the heavy closed-loop checks too, `make bench`
# the controllers' benchmark.
EXTRA_RUST_TESTS += test-controllers-heavy
EXTRA_BENCHES += bench-controllers

.PHONY: test-controllers-heavy
# The ignored tests of `make test`'s own test build (RUST_TEST: the whole workspace in the
# optimized profile, so nothing is rebuilt; `--tests` leaves out the doctests, which ran with
# the suite). They are the controllers' heavy closed loops; the ten-seed noise statistics of
# acc2017 (6 minutes) run in test-controllers-release only, and `fuzz_child` is the FMU
# fuzzer's child process, started by its own test.
test-controllers-heavy:
	$(RUST_TEST) --tests -- --ignored --skip over_ten_seeds --skip fuzz_child
