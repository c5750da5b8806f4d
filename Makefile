# Two commands do all the set-up on a fresh machine:  make demo  and  make test.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP_RUN  := $(VENV)/.installed-run
STAMP_TEST := $(VENV)/.installed-test

.PHONY: demo test fuzz lint typecheck architecture check bench clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# (setup.py builds the compiled kernel of the exact method: a change to it reinstalls)
BUILD := pyproject.toml setup.py src/graspopt/methods/_exact.c

$(STAMP_RUN): $(BUILD) | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(STAMP_TEST): $(BUILD) | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e ".[test,dev,dask,notebooks,parquet,mesh]"
	touch $@ $(STAMP_RUN)

demo: $(STAMP_RUN)
	$(BIN)/graspopt demo

test: $(STAMP_TEST)
	$(BIN)/ruff check src tests benchmarks setup.py
	$(BIN)/ruff format --check src tests benchmarks setup.py
	$(BIN)/mypy
	$(BIN)/lint-imports
	GRASPOPT_REQUIRE_COMPILED=1 $(BIN)/python -m pytest -q

# the fuzz suite, FUZZ_EXAMPLES cases per property (about two minutes here), with statistics
FUZZ_EXAMPLES ?= 2000
fuzz: $(STAMP_TEST)
	HYPOTHESIS_PROFILE=fuzz FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(BIN)/python -m pytest -q -m fuzz \
		--hypothesis-show-statistics tests

lint: $(STAMP_TEST)
	$(BIN)/ruff check src tests benchmarks setup.py
	$(BIN)/ruff format --check src tests benchmarks setup.py

typecheck: $(STAMP_TEST)
	$(BIN)/mypy

architecture: $(STAMP_TEST)
	$(BIN)/lint-imports

check: lint typecheck test

bench: $(STAMP_TEST)
	$(BIN)/python benchmarks/bench_programs.py
	$(BIN)/python benchmarks/bench_exact.py
	$(BIN)/python benchmarks/bench_osqp.py
	$(BIN)/python benchmarks/bench_planning.py
	$(BIN)/python benchmarks/bench_mesh.py

clean:
	rm -rf $(VENV) build dist src/*.egg-info src/graspopt/methods/*.so .pytest_cache .mypy_cache .ruff_cache
