# Algebraic vision: Macaulay2 packages DistortionVarieties and RigidMultiview, Python driver.
#   make reproduce-tables   recompute the papers' tables into tables/reproduced/ (PROFILE=quick|full)
#   make test               Macaulay2 TESTs (one process each), documentation examples, pytest
#   make bench              strategies against plain elimination, as ratios
#   make deps               Macaulay2, gfan, 4ti2, gcc from Debian; the driver with its test extras

SHELL   := /bin/bash
PYTHON  ?= python3
PROFILE ?= quick
SUDO    := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
STAMP   := build/.deps-python

.PHONY: deps deps-system deps-python test test-m2 test-python reproduce-tables bench clean

deps: deps-system deps-python

# gcc: the f+E+λ solver's C kernel (driver/fel_kernel.c) is compiled at first use.  Without
# Recommends: macaulay2 recommends TeX, xterm, a browser and more; of them the packages need only
# gfan and 4ti2, named here
deps-system:
	@if ! command -v M2 >/dev/null || ! command -v gfan >/dev/null || ! command -v 4ti2-markov >/dev/null \
	    || ! command -v cc >/dev/null; then \
	  echo "make deps: installing Macaulay2, gfan, 4ti2 and gcc from Debian ..."; \
	  $(SUDO) apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -qq --no-install-recommends \
	    macaulay2 gfan 4ti2 gcc libc6-dev >/dev/null; \
	fi

deps-python: $(STAMP)

$(STAMP): pyproject.toml
	@echo "make deps: installing the Python driver (editable, with test extras) ..."
	@$(PYTHON) -m pip install -q --disable-pip-version-check --root-user-action=ignore -e '.[test]'
	@mkdir -p build && touch $@

# the M2 checks (two M2 processes at a time), then pytest on both cores (pytest-xdist, tests
# spread one by one: keeping a module on one worker left one worker with the long M2 module);
# side by side the two put four processes on two cores and took longer
test: deps
	@status=0; \
	$(PYTHON) tests/m2check.py || status=1; \
	OPENBLAS_NUM_THREADS=1 $(PYTHON) -m pytest -q -n 2 --durations=10 tests || status=1; \
	exit $$status

test-m2: deps
	$(PYTHON) tests/m2check.py

test-python: deps
	$(PYTHON) -m pytest -q -n 2 tests

# each paper's sweeps (DV: its algebra, then its solver experiments); one BLAS thread per worker,
# the workers use the cores
reproduce-tables: deps
	OPENBLAS_NUM_THREADS=1 $(PYTHON) -m driver reproduce --paper dv --profile $(PROFILE)
	OPENBLAS_NUM_THREADS=1 $(PYTHON) -m driver reproduce --paper rm --profile $(PROFILE)

bench: deps
	$(PYTHON) -m driver bench --paper dv
	$(PYTHON) -m driver bench --paper rm
	$(PYTHON) -m driver bench --paper driver
	OPENBLAS_NUM_THREADS=1 $(PYTHON) -m driver bench --paper solver
	OPENBLAS_NUM_THREADS=1 $(PYTHON) -m driver bench --paper minimal
	OPENBLAS_NUM_THREADS=1 $(PYTHON) -m driver bench --paper interp
	$(PYTHON) -m driver bench --paper tropical --timeout 1800

clean:
	rm -rf build results .pytest_cache
