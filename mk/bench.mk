# The benchmark (`ultraspine bench`, env/python/ultraspine/bench.py): every built-in policy,
# the shipped learned policies and the example C plugin on the bending tasks. Included by the
# root Makefile; `make demo` runs `bench-demo-run` (the runs of `bench-demo`, on what it built).
#
# bench-demo     out/report.md, out/<task>/<policy>.json|.npz and the figures, for bend2d,
#                bend3d, bend2d-paper and bend3d-paper (about 3 minutes on 2 cores; each run draws
#                its own task's figures, report.py keeps the current ones of the others)
# plugin-example the example PD controller plugin, built with the system C compiler

.PHONY: bench-demo plugin-example

PD_PLUGIN := $(OUT)/plugins/pd_policy.so
BUILTIN_POLICIES := --policy smoothing-mpc --policy reference-mpc --policy feedforward --policy zero-change \
	--policy plugin:$(PD_PLUGIN)
BENCH := OMP_NUM_THREADS=1 $(VENV)/bin/ultraspine bench

plugin-example: $(PD_PLUGIN)
$(PD_PLUGIN): plugin/examples/pd_policy.c plugin/include/ultraspine_policy.h
	mkdir -p $(dir $@)
	cc -shared -fPIC -O2 -std=c99 -I plugin/include plugin/examples/pd_policy.c -o $@

# The shipped learned policies of each task (ultraspine.evaluation.SHIPPED_POLICIES;
# env/tests/test_shipped_policies.py checks that this list and the robustness sweep's are whole).
LEARNED_bend2d := --policy sb3:env/policies/bend2d/ppo_bend2d.zip --policy sb3:env/policies/bend2d/sac/sac_bend2d.zip
LEARNED_bend3d := --policy sb3:env/policies/bend3d/ppo_bend3d.zip --policy sb3:env/policies/bend3d/sac/sac_bend3d.zip

# bench-demo-run: the runs alone, on what is built (`make demo` builds first, then runs them
# beside a cargo build that env-develop's cargo call would wait for).
.PHONY: bench-demo-run
bench-demo: env-develop $(PD_PLUGIN)
	$(MAKE) --no-print-directory bench-demo-run
bench-demo-run:
	$(BENCH) --task bend2d $(BUILTIN_POLICIES) $(LEARNED_bend2d) --out $(OUT)
	$(BENCH) --task bend3d $(BUILTIN_POLICIES) $(LEARNED_bend3d) --out $(OUT)
	$(BENCH) --task bend2d-paper $(BUILTIN_POLICIES) --out $(OUT)
	$(BENCH) --task bend3d-paper $(BUILTIN_POLICIES) --out $(OUT)

EXTRA_DEMO_BUILDS += $(PD_PLUGIN)
EXTRA_DEMOS += bench-demo-run

# Every shipped number, regenerated: the benchmark on every task (the demo's runs and the
# legacy tasks), the original controllers' reproductions (one episode without noise; ten
# seeds with the §8 noise), the shipped policies' result.json files and env/README.md's table
# (policy-results), then the README's generated tables and figures (ultraspine.shipped).
# About 25 minutes on 2 cores, once built.
SHIPPED := $(OUT)/shipped
.PHONY: shipped-numbers
shipped-numbers: env-develop $(PD_PLUGIN) policy-results
	$(MAKE) --no-print-directory bench-demo OUT=$(SHIPPED) PD_PLUGIN=$(PD_PLUGIN)
	for t in bend2d-legacy bend3d-legacy; do $(BENCH) --task $$t $(BUILTIN_POLICIES) --out $(SHIPPED) || exit 1; done
	$(BENCH) --task bend2d-legacy --policy reference-mpc@tcst2018 --out $(SHIPPED)/reproduction
	$(BENCH) --task bend3d-legacy --policy smoothing-mpc@acc2017 --out $(SHIPPED)/reproduction
	$(BENCH) --task bend2d-legacy --policy reference-mpc@tcst2018 --noise --episodes 10 --out $(SHIPPED)/reproduction-noise
	$(BENCH) --task bend3d-legacy --policy smoothing-mpc@acc2017 --noise --episodes 10 --out $(SHIPPED)/reproduction-noise
	$(PY) -m ultraspine.shipped --out $(SHIPPED) --readme README.md --figures docs/figures

# The robustness sweep (env/sweeps/robustness.toml: every built-in policy and the shipped
# learned policies on bend2d and bend3d, the plant's stiffness ×0.8/×1.2, damping ×0.5/×2 and
# node mass ×1.2 with the controllers' model nominal, with and without the §8 noise), then
# its table and figure: $(OUT)/robustness/robustness.md|.csv|.png, the README's generated
# robustness block and docs/figures/robustness.png|.csv. `RAY=1` runs the episodes
# as Ray tasks (a local instance; `RAY=ADDRESS` joins a cluster). Resumes an interrupted run.
ROBUSTNESS_SWEEP := env/sweeps/robustness.toml
.PHONY: robustness
robustness: env-develop
	$(BENCH) --sweep $(ROBUSTNESS_SWEEP) --out $(OUT)/robustness $(if $(RAY),--ray $(if $(filter 1,$(RAY)),,$(RAY)))
	$(PY) -m ultraspine.robustness --out $(OUT)/robustness --readme README.md --figures docs/figures
