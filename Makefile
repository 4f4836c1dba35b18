# Two commands do all the set-up on a fresh machine: `make demo` and `make test`.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
OUT ?= results/demo
# The extras `make test` installs: the suite tests the Dask executor and OMPL's planners and log
# reader too. With the dev extra alone those tests skip, each saying why:
#   make test EXTRAS=dev VENV=.venv-dev
EXTRAS ?= dev,dask,ompl
# pytest-xdist workers (auto: one a core); each file's module fixtures stay on one worker.
JOBS ?= auto
comma := ,
DEV_STAMP := $(VENV)/.stamp-$(subst $(comma),-,$(EXTRAS))

.PHONY: demo test docs lint success optimality bench bench-maps bench-footprint clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# Stamps record what was installed, so a change to pyproject.toml reinstalls.
# pip compiles the packages it installs to bytecode one file after another (16 of its 42 s here);
# compileall does the same on every core. As with pip, a file that does not compile is left to
# compile when imported.
INSTALL = $(BIN)/python -m pip install --quiet --no-compile
BYTECODE = $(BIN)/python -m compileall -q -j 0 $(VENV)/lib >/dev/null || true

$(VENV)/.stamp-run: pyproject.toml | $(BIN)/python
	$(INSTALL) -e .
	$(BYTECODE)
	touch $@

$(DEV_STAMP): pyproject.toml | $(BIN)/python
	$(INSTALL) -e '.[$(EXTRAS)]'
	$(BYTECODE)
	touch $@ $(VENV)/.stamp-run

demo: $(VENV)/.stamp-run
	$(BIN)/mprrt plan --map maze_small --primitives CAR1 --seed 0 --animate --out $(OUT)
	@echo "wrote $(OUT)/plan.png, $(OUT)/path.json and $(OUT)/robot.gif"

# Lint first, so a style slip fails here as it would in CI; then build the docs (`make docs`). The tests run on every core
# (pytest-xdist) in a random order (pytest-randomly: the header gives its seed, and
# `make test PYTEST_ARGS=--randomly-seed=N` shuffles them the same way again).
# compileall: the suite starts many Python processes (its workers, the CLI runs, sweep workers),
# and where PYTHONDONTWRITEBYTECODE is set (as it is on these machines) none of them may save
# mprrt's bytecode, so each would compile the package's source on import (0.3 s of CPU).
test: $(DEV_STAMP)
	$(BIN)/ruff check src tests benchmarks scripts docs/_griffe
	$(MKDOCS)
	$(BIN)/python -m compileall -q src
	$(BIN)/python -m pytest -n $(JOBS) --dist loadgroup $(PYTEST_ARGS)

# The documentation site, from docs/ into site/ (git-ignored). --strict: a broken link, anchor or
# API reference fails the build. Quiet on success; it reads nothing from the network. Material's
# notice about its successor is switched off, as it says it may be.
MKDOCS = NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --quiet --site-dir site
docs: $(DEV_STAMP)
	$(MKDOCS)
	@echo "wrote site/index.html"

lint: $(DEV_STAMP)
	$(BIN)/ruff check src tests benchmarks scripts docs/_griffe
	$(BIN)/ruff format --check src tests benchmarks scripts docs/_griffe

# The success-rate table of the README: every paper maze and built-in set over 10 seeds.
success: $(VENV)/.stamp-run
	$(BIN)/python benchmarks/success.py --seeds 10

# The path-quality table of the README: lattice, rrt, sst and ao-rrt over 10 seeds (about 30 min).
optimality: $(VENV)/.stamp-run
	$(BIN)/python benchmarks/optimality.py --seeds 10 --out results/optimality

# The speed table of the README, OMPL included (its PyPI package comes with the [ompl] extra).
$(VENV)/.stamp-bench: pyproject.toml | $(BIN)/python
	$(INSTALL) -e '.[ompl]'
	$(BYTECODE)
	touch $@ $(VENV)/.stamp-run

bench: $(VENV)/.stamp-bench
	$(BIN)/python benchmarks/speed.py

# The real-maps table of the README: the MovingAI maze and the ROS depot, grid against rectangles.
bench-maps: $(VENV)/.stamp-run
	$(BIN)/python benchmarks/maps.py

# A 0.6 x 1.2 m rectangle against discs on maze_large: time and checks per iteration.
bench-footprint: $(VENV)/.stamp-run
	$(BIN)/python benchmarks/footprint.py --seeds 5

clean:
	rm -rf $(VENV) .venv-dev results site .pytest_cache
