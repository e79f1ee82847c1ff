# vessel-harness: set-up and common jobs. Everything runs inside .venv (created on demand).
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PIP_FLAGS ?= --disable-pip-version-check -q
SUITE ?= suites/quick.yaml
JOBS ?=
SCALE ?=
OUT ?=
# test workers (pytest-xdist): one per core, one torch thread each (tests/conftest.py)
TEST_WORKERS ?= auto

.PHONY: setup quick report run test test-learning docs leaderboard lint bench bench-check bench-baseline bench-device compare-sb3 clean help

help:
	@echo "make quick        set up and run the quick suite (the main job)"
	@echo "make test         set up and run the tests (what CI runs)"
	@echo "make run SUITE=…  run any suite file (JOBS=N SCALE=0.1 OUT=dir)"
	@echo "make report       the HTML report of the last quick run (results/quick/report.html)"
	@echo "make test-learning  every learning statement over seeds 0-2, ddpg and td3 too (~10 min)"
	@echo "make docs         the documentation site in site/ (mkdocs-material, --strict)"
	@echo "make leaderboard  the leaderboard site of the reference results in leaderboard/ (harness site)"
	@echo "make lint         ruff"
	@echo "make bench        run the pytest-benchmark suite, save JSON under results/benchmarks/"
	@echo "make bench-check  compare against the committed baseline (fails on >30 % slower medians)"
	@echo "make bench-baseline  replace the committed baseline with a new run (this machine)"
	@echo "make bench-device updates/s (batch 32, 256) and a training loop on the device present (GPU if any;"
	@echo "                  BENCH_DEVICE=cpu BENCH_THREADS=2)"
	@echo "make compare-sb3  Stable-Baselines3 vs the built-in agents (SB3_ARGS='--steps 20000')"

$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install $(PIP_FLAGS) --upgrade "pip>=23.1" "setuptools>=68" wheel
	$(BIN)/python -m pip install $(PIP_FLAGS) -c constraints.txt -e ".[test,ray,ais,marl,docs,offline,tensorboard]"
	touch $(STAMP)

setup: $(STAMP)

# --resume: a second `make quick` keeps the finished cells, runs only missing ones and prints
# the leaderboard again (results/<suite name>/, never tracked; references: results/reference/)
quick: $(STAMP)
	$(BIN)/harness run $(SUITE) --resume $(if $(JOBS),--jobs $(JOBS)) $(if $(SCALE),--scale $(SCALE)) $(if $(OUT),--out $(OUT))

run: quick

report: $(STAMP)
	$(BIN)/harness report $(or $(OUT),results/quick)

# every benchmark body (tests/benchmarks) runs too, once, untimed and small (--benchmark-disable)
test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadgroup --durations=10 --benchmark-disable

# the leaderboard site of every reference result (open leaderboard/index.html; docs/submit.md)
leaderboard: $(STAMP)
	$(BIN)/harness site results/reference/* --out leaderboard

# the documentation site, built into site/ (open site/index.html)
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

# the learning tests with every statement over seeds 0-2 (ddpg and td3 on Halifax too, which
# `make test` leaves out: ~10 min on an AVX-512 CPU, ~5x on an AVX2-only one)
test-learning: $(STAMP)
	HARNESS_LEARNING=full $(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadgroup tests/training/test_learning.py

lint: $(STAMP)
	$(BIN)/ruff check .

# Benchmarks (pytest-benchmark). `make test` runs each body once, untimed and small
# (--benchmark-disable in pyproject), so a broken benchmark fails CI; timings never gate it. The baseline is a
# pytest-benchmark storage run: $(BENCH_STORAGE)/<machine-id>/0001_baseline.json, found with
# --benchmark-compare='*/0001_baseline' (--benchmark-compare takes a run number or name
# prefix inside --benchmark-storage, any machine-id folder). `make bench-baseline` replaces it.
# BENCH_ARGS='-k planners' selects benchmarks; BENCH_FIELD=min is steadier on a loaded machine.
BENCH_DIR := results/benchmarks
BENCH_STORAGE ?= $(BENCH_DIR)/storage
BENCH_BASELINE ?= */0001_baseline
BENCH_TOLERANCE ?= 30
BENCH_FIELD ?= median
BENCH_ARGS ?=
BENCH_PYTEST = $(BIN)/python -m pytest tests/benchmarks -q --benchmark-only --benchmark-enable \
  --benchmark-columns=min,median,mean,ops,rounds --benchmark-sort=fullname $(BENCH_ARGS)

bench: $(STAMP)
	mkdir -p $(BENCH_DIR)
	$(BENCH_PYTEST) --benchmark-json=$(BENCH_DIR)/latest.json

bench-baseline: $(STAMP)
	rm -rf $(BENCH_DIR)/.new-baseline
	$(BENCH_PYTEST) --benchmark-storage=file://$(BENCH_DIR)/.new-baseline --benchmark-save=baseline
	rm -rf $(BENCH_STORAGE)
	mv $(BENCH_DIR)/.new-baseline $(BENCH_STORAGE)
	@ls $(BENCH_STORAGE)/*/0001_baseline.json

bench-check: $(STAMP)
	@ls $(BENCH_STORAGE)/$(BENCH_BASELINE)*.json >/dev/null 2>&1 || \
	  { echo "bench-check: no baseline $(BENCH_STORAGE)/$(BENCH_BASELINE)*.json; run make bench-baseline"; exit 2; }
	$(BENCH_PYTEST) --benchmark-storage=file://$(BENCH_STORAGE) \
	  --benchmark-compare='$(BENCH_BASELINE)' --benchmark-compare-fail=$(BENCH_FIELD):$(BENCH_TOLERANCE)%

# Updates/s (batch 32, 256) and a training loop on whatever device is present (CUDA when torch
# sees one): tests/benchmarks/test_bench_device.py, timed, JSON in $(BENCH_DIR)/device.json,
# then its table with the rates. BENCH_DEVICE=cpu|cuda:N and BENCH_THREADS=N pick the device and
# the torch threads (default: torch's). Figures: docs/benchmarks.md.
BENCH_DEVICE ?= auto
BENCH_THREADS ?=
bench-device: $(STAMP)
	mkdir -p $(BENCH_DIR)
	HARNESS_BENCH_DEVICE=$(BENCH_DEVICE) $(if $(BENCH_THREADS),HARNESS_BENCH_THREADS=$(BENCH_THREADS)) \
	  $(BENCH_PYTEST) -k device --benchmark-json=$(BENCH_DIR)/device.json
	$(BIN)/python -m tests.benchmarks.bench_table $(BENCH_DIR)/device.json

# Stable-Baselines3 side by side (optional [sb3] extra; figures in docs/benchmarks.md).
SB3_ARGS ?=
$(VENV)/.sb3-installed: $(STAMP)
	$(BIN)/python -m pip install $(PIP_FLAGS) -c constraints.txt -e ".[sb3]"
	touch $@

compare-sb3: $(VENV)/.sb3-installed
	$(BIN)/python -m harness.runner.sb3_compare $(SB3_ARGS)

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .benchmarks
