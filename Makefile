# Two commands do all the set-up on a fresh machine:  make demo  and  make test.
#
# The checks run in a locked environment: requirements/lock-pyX.Y.txt pins every package of the
# virtual environment (the tools, the test libraries, numpy and the rest), as pip constraints, so
# a new release on the registry changes nothing here until `make upgrade` has checked it.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP_RUN  := $(VENV)/.installed-run
STAMP_TEST := $(VENV)/.installed-test
EXTRAS := test,dev,dask,notebooks,parquet,mesh,docs,datasets,sim

PY_VERSION := $(shell $(PYTHON) -c 'import sys; print("%d.%d" % sys.version_info[:2])')
LOCK := requirements/lock-py$(PY_VERSION).txt
ifneq ($(wildcard $(LOCK)),)
CONSTRAINTS := --constraint $(LOCK)
else
CONSTRAINTS :=
$(warning no $(LOCK): installing the newest releases; `make upgrade` checks them and writes it)
endif
# (pip and setuptools come from the lock too; setuptools builds graspopt without build isolation,
#  so the build backend is the locked one, not whatever the registry serves that day)
PIP_INSTALL := $(BIN)/python -m pip install --quiet $(CONSTRAINTS)

.PHONY: demo test checks docs fuzz lint bench upgrade clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# (setup.py builds the compiled kernel of the exact method: a change to it, or to the lock, reinstalls)
INSTALL_INPUTS := pyproject.toml setup.py $(wildcard src/graspopt/methods/exact/kernel/*) $(wildcard $(LOCK))

$(STAMP_RUN): $(INSTALL_INPUTS) | $(BIN)/python
	$(PIP_INSTALL) --upgrade pip setuptools
	$(PIP_INSTALL) --no-build-isolation -e .
	touch $@

$(STAMP_TEST): $(INSTALL_INPUTS) | $(BIN)/python
	$(PIP_INSTALL) --upgrade pip setuptools
	$(PIP_INSTALL) --no-build-isolation -e ".[$(EXTRAS)]"
	touch $@ $(STAMP_RUN)

demo: $(STAMP_RUN)
	$(BIN)/graspopt demo

test: $(STAMP_TEST)
	@$(MAKE) --no-print-directory checks GRASPOPT_LOCK=$(wildcard $(LOCK))

# lint, types, the architecture contract and the tests, with the tools of $(BIN)
LINTED := src tests benchmarks docs/conf.py setup.py
checks:
	$(BIN)/ruff check $(LINTED)
	$(BIN)/ruff format --check $(LINTED)
	$(BIN)/mypy
	$(BIN)/lint-imports
	GRASPOPT_LOCK=$(GRASPOPT_LOCK) GRASPOPT_REQUIRE_COMPILED=1 $(BIN)/python -m pytest -q

# the user guide and the API reference, into docs/_build/html (a warning is an error)
docs: $(STAMP_TEST)
	@$(MAKE) --no-print-directory docs-build

docs-build:
	rm -rf docs/_build docs/api/generated
	$(BIN)/sphinx-build -W --keep-going -q -b html docs docs/_build/html

# Moving the lock is a deliberate, tested step: the newest releases go into a scratch environment,
# every check runs there, and only when all pass is the lock rewritten from what was installed.
UPGRADE_VENV := .venv-upgrade
upgrade:
	rm -rf $(UPGRADE_VENV)
	$(PYTHON) -m venv $(UPGRADE_VENV)
	$(UPGRADE_VENV)/bin/python -m pip install --quiet --upgrade pip setuptools
	$(UPGRADE_VENV)/bin/python -m pip install --quiet --upgrade --no-build-isolation -e ".[$(EXTRAS)]"
	@$(MAKE) --no-print-directory checks docs-build BIN=$(UPGRADE_VENV)/bin GRASPOPT_LOCK=
	mkdir -p requirements
	{ echo "# The environment make test runs in, for Python $(PY_VERSION): written by make upgrade"; \
	  echo "# on $$(date -u +%F) from a virtual environment in which every check passed"; \
	  echo "# ($$(uname -sm)). pip constraints: pins apply to what is asked for, nothing more."; \
	  $(UPGRADE_VENV)/bin/python -m pip freeze --all --exclude-editable; } > $(LOCK).new
	mv $(LOCK).new $(LOCK)
	rm -rf $(UPGRADE_VENV)
	@echo "$(LOCK) moved; the next make test installs it (git diff $(LOCK) shows what changed)"

# the fuzz suite, FUZZ_EXAMPLES cases per property (about two minutes here), with statistics
FUZZ_EXAMPLES ?= 2000
fuzz: $(STAMP_TEST)
	HYPOTHESIS_PROFILE=fuzz FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(BIN)/python -m pytest -q -m fuzz \
		--hypothesis-show-statistics tests

lint: $(STAMP_TEST)
	$(BIN)/ruff check $(LINTED)
	$(BIN)/ruff format --check $(LINTED)

bench: $(STAMP_TEST)
	$(BIN)/python benchmarks/bench_programs.py
	$(BIN)/python benchmarks/bench_exact.py
	$(BIN)/python benchmarks/bench_curved.py
	$(BIN)/python benchmarks/bench_gradient.py
	$(BIN)/python benchmarks/bench_osqp.py
	$(BIN)/python benchmarks/bench_planning.py
	$(BIN)/python benchmarks/bench_mesh.py
	$(BIN)/python benchmarks/bench_labels.py
	$(BIN)/python benchmarks/bench_plan3d.py
	$(BIN)/python benchmarks/bench_graspnet.py
	$(BIN)/python benchmarks/bench_sim.py
	$(BIN)/python benchmarks/bench_startup.py

clean:
	rm -rf $(VENV) $(UPGRADE_VENV) build dist docs/_build docs/api/generated src/*.egg-info src/graspopt/methods/exact/*.so \
		.pytest_cache .mypy_cache .ruff_cache
