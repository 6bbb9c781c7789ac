# The Gymnasium environments (env/): the pyo3 extension built into .venv, its pytest suite,
# its throughput bench and the shipped bend2d/bend3d policies. Included by the root Makefile.

.PHONY: env-develop test-env bench-env train-bend2d train-bend3d train-bend2d-sac train-bend3d-sac

# maturin builds the `ultraspine` package (Rust extension + Python sources) into the venv.
env-develop: venv
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --profile optimized --quiet -m env/Cargo.toml

# What the env suite runs with, here and in `make test`'s one pytest run (PYTHON_SUITE_ENV):
# torch on one thread per worker.
ENV_SUITE_ENV := OMP_NUM_THREADS=1
test-env: env-develop venv-test
	$(ENV_SUITE_ENV) $(PYTEST) env/tests

test-env-fast: env-develop venv-test
	$(ENV_SUITE_ENV) $(PYTEST) -m "not slow" env/tests

bench-env: env-develop venv-test
	$(PY) env/bench/bench_env.py --out $(OUT)/bench_env.json

# Reproduces env/policies/bend2d: PPO, 8 native envs, torch on 1 thread, in four stages, each
# resumed from the last (model and normaliser): 3e6 steps; 2e6 more at lr 1e-4; 1.5e6 more at
# lr 5e-5; 1e6 more at lr 2.5e-5 (top RMS 60 / 17.8 / 9.5 / 4.7 µm), about 41 minutes on 2 cores.
train-bend2d: env-develop venv-test
	OMP_NUM_THREADS=1 $(VENV)/bin/ultraspine train --algo ppo --task bend2d --timesteps 3000000 --seed 0 --out $(OUT)/bend2d-stage1
	OMP_NUM_THREADS=1 $(VENV)/bin/ultraspine train --algo ppo --task bend2d --timesteps 2000000 --seed 1 --out $(OUT)/bend2d-stage2 --resume $(OUT)/bend2d-stage1/ppo_bend2d.zip --learning-rate 1e-4
	OMP_NUM_THREADS=1 $(VENV)/bin/ultraspine train --algo ppo --task bend2d --timesteps 1500000 --seed 2 --out $(OUT)/bend2d-stage3 --resume $(OUT)/bend2d-stage2/ppo_bend2d.zip --learning-rate 5e-5
	OMP_NUM_THREADS=1 $(VENV)/bin/ultraspine train --algo ppo --task bend2d --timesteps 1000000 --seed 3 --out env/policies/bend2d --resume $(OUT)/bend2d-stage3/ppo_bend2d.zip --learning-rate 2.5e-5

PYTHON_SUITES += env/tests
PYTHON_SUITE_BUILDS += env-develop
PYTHON_SUITE_ENV += $(ENV_SUITE_ENV)
EXTRA_FAST_TESTS += test-env-fast
EXTRA_BENCHES += bench-env
EXTRA_DEMO_BUILDS += env-develop

# Reproduces env/policies/bend3d: PPO on the residual action mode (a correction around the
# task's inverse-statics reference input), 8 native envs, torch on 1 thread, in two stages
# resumed from each other (model and normaliser): 3e6 steps at the default rate, seed 0
# (59 minutes on this 2-core machine next to other jobs; 0.898 mm top RMS), then 1.5e6 at
# lr 1e-4, seed 1 (31 minutes; 0.598 mm).
train-bend3d: env-develop venv-test
	OMP_NUM_THREADS=1 $(VENV)/bin/ultraspine train --algo ppo --task bend3d --action-mode residual --timesteps 3000000 --seed 0 --out $(OUT)/bend3d-stage1
	OMP_NUM_THREADS=1 $(VENV)/bin/ultraspine train --algo ppo --task bend3d --action-mode residual --timesteps 1500000 --seed 1 --out env/policies/bend3d --resume $(OUT)/bend3d-stage1/ppo_bend3d.zip --learning-rate 1e-4

# Reproduce env/policies/<task>/sac: SAC on the residual action mode (ultraspine.cli's
# SAC_DEFAULTS: 4 native envs, one gradient step per vector step, 64-unit layers), torch on 1
# thread, in two stages: 8e5 steps at lr 3e-4, seed 0, then 4e5 more at lr 1e-4, seed 1,
# resumed with the replay buffer. Each stage checkpoints every 2e5 steps (OUT/...checkpoint/),
# so an interrupted stage goes on with --resume from there. Wall times: result.json.
SAC_STAGE1 = --algo sac --action-mode residual --timesteps 800000 --seed 0
SAC_STAGE2 = --algo sac --action-mode residual --timesteps 400000 --seed 1 --learning-rate 1e-4 --no-replay-buffer
train-bend2d-sac train-bend3d-sac: train-%-sac: env-develop venv-test
	OMP_NUM_THREADS=1 $(VENV)/bin/ultraspine train $(SAC_STAGE1) --task $* --out $(OUT)/sac-$*-stage1
	OMP_NUM_THREADS=1 $(VENV)/bin/ultraspine train $(SAC_STAGE2) --task $* --out env/policies/$*/sac \
		--resume $(OUT)/sac-$*-stage1/sac_$*.zip --checkpoint-dir $(OUT)/sac-$*-stage2-checkpoint

# Act time of the shipped learned policies on the Rust inference path against torch, same run.
.PHONY: bench-inference
bench-inference: env-develop venv-test
	$(PY) env/bench/bench_inference.py --out $(OUT)/bench_inference.json
EXTRA_BENCHES += bench-inference

# Regenerates the evaluated part of every shipped result.json (each learned policy of
# ultraspine.evaluation.SHIPPED_POLICIES on the Rust inference path, the baselines run once
# per task, the ratios; every number deterministic on any CPU) and the
# table of them in env/README.md; env/tests/test_shipped_policies.py and test_shipped_noisy.py check both exactly.
.PHONY: policy-results
policy-results: env-develop venv-test
	OMP_NUM_THREADS=1 $(PY) -m ultraspine.evaluation --policies env/policies --readme env/README.md

# The PPO and SAC recipes as RL Baselines3 Zoo hyperparameter files (env/tests/test_zoo.py checks them).
.PHONY: zoo-hyperparams
zoo-hyperparams: env-develop
	$(PY) -c "from ultraspine.cli import ZOO_ALGOS, zoo_hyperparams; \
		[open(f'env/hyperparams/{a}.yml', 'w').write(zoo_hyperparams(a)) for a in ZOO_ALGOS]"
