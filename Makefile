# vessel-harness: set-up and common jobs. Everything runs inside .venv (created on demand).
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
PIP_FLAGS ?= --disable-pip-version-check -q
SUITE ?= suites/quick.yaml
JOBS ?=

.PHONY: setup quick run test lint bench bench-check bench-baseline clean help

help:
	@echo "make quick        set up and run the quick suite (the main job)"
	@echo "make test         set up and run the tests (what CI runs)"
	@echo "make run SUITE=…  run any suite file"
	@echo "make lint         ruff"
	@echo "make bench        run the pytest-benchmark suite, save JSON under results/benchmarks/"
	@echo "make bench-check  compare against the committed baseline (fails on >30 % slower medians)"

$(STAMP): pyproject.toml constraints.txt
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install $(PIP_FLAGS) --upgrade "pip>=23.1" "setuptools>=68" wheel
	$(BIN)/python -m pip install $(PIP_FLAGS) -c constraints.txt -e ".[test,ray]"
	touch $(STAMP)

setup: $(STAMP)

quick: $(STAMP)
	$(BIN)/harness run $(SUITE) $(if $(JOBS),--jobs $(JOBS))

run: quick

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -q

lint: $(STAMP)
	$(BIN)/ruff check .

BENCH_DIR := results/benchmarks
bench: $(STAMP)
	mkdir -p $(BENCH_DIR)
	$(BIN)/python -m pytest tests/benchmarks --benchmark-only --benchmark-enable \
	  --benchmark-json=$(BENCH_DIR)/latest.json --benchmark-columns=min,median,mean,ops,rounds

bench-baseline: bench
	cp $(BENCH_DIR)/latest.json $(BENCH_DIR)/baseline.json

bench-check: $(STAMP)
	$(BIN)/python -m pytest tests/benchmarks --benchmark-only --benchmark-enable \
	  --benchmark-storage=file://$(BENCH_DIR)/storage --benchmark-compare=$(BENCH_DIR)/baseline.json \
	  --benchmark-compare-fail=median:30% --benchmark-columns=min,median,mean,ops,rounds

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .benchmarks
