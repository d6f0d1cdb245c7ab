# icsus: the two commands a newcomer needs are `make demo` and `make test`.
# Both create .venv from the pinned requirements on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
export PYTHONHASHSEED := 0
export MPLBACKEND := Agg
# bytecode caches are written (under __pycache__/, ignored by git): an environment that turns
# them off (PYTHONDONTWRITEBYTECODE) makes every command compile the package's modules again
export PYTHONDONTWRITEBYTECODE :=

.PHONY: all venv derive check-derived lint format test test-full test-fast test-deep durations fuzz demo bench notebooks shell clean

all: test

# uv (requirements/installer.txt) installs the lock file, compiled to bytecode, in a fraction of
# pip's time; when uv cannot be installed or fails, pip installs the same lock file
PIP := $(PY) -m pip install --quiet --disable-pip-version-check
UV := $(VENV)/bin/uv pip install --quiet --python $(PY)
$(STAMP): requirements/lock.txt requirements/installer.txt pyproject.toml
	$(PYTHON) -m venv $(VENV)
	@if $(PIP) -r requirements/installer.txt && $(UV) --compile-bytecode -r requirements/lock.txt; then \
	  $(UV) --no-deps --no-build-isolation -e .; \
	else \
	  echo "make venv: uv failed; installing with pip"; \
	  $(PIP) -r requirements/lock.txt && $(PIP) --no-deps --no-build-isolation -e .; \
	fi
	touch $(STAMP)

venv: $(STAMP)

## derive: regenerate generated/ from derivation/ (through the derive cache outside the checkout:
## a second run with nothing changed copies the cached tree; ICSUS_DERIVE_CACHE moves the cache)
derive: $(STAMP)
	$(PY) -m derivation.cache derive generated

## check-derived: fail (with a diff) when generated/ is not what derivation/ writes
check-derived: $(STAMP)
	$(PY) -m derivation.check_derived generated

lint: $(STAMP)
	$(PY) -m ruff check derivation src tests notebooks
	$(PY) -m ruff format --check derivation src tests notebooks

format: $(STAMP)
	$(PY) -m ruff format derivation src tests notebooks

# tests run on both cores of the 2-core machines (pytest-xdist); TEST_WORKERS=0 runs them in one process.
# One test at a time to a free worker (--maxschedchunk 1), the dearest modules first
# (tests/conftest.py). xdist's default hands each worker a quarter of the suite up front: the
# worker that got the long modules ran minutes after the other had finished (854 s for 595 s of
# work per worker at 8919fda); one test at a time: 622 s for 600 s (ff2ef19); a whole module at a
# time (--dist loadscope, its module fixtures built once): 709 s for 662 s
TEST_WORKERS ?= 2
XDIST := -n $(TEST_WORKERS) --maxschedchunk 1

## test: the whole suite: drift check, lint, every test (slow ones too) but the deep cross-checks;
## the tests read the derivation check-derived left in the derive cache (no second derivation)
test: $(STAMP) check-derived lint
	$(PY) -m pytest -q $(XDIST) -m "not deep"

## test-full: every case of every test matrix and the tests of minutes (make test runs each
## matrix's representative cases: tests/conftest.py); longer than an hour and a half on 2 cores
test-full: $(STAMP) check-derived lint
	ICSUS_TEST_FULL=1 $(PY) -m pytest -q $(XDIST) -m "not deep"

## test-fast: the inner loop: no test marked slow or deep, and none measured at a second or more
## (tests/data/durations.json, written by make durations; tests/_durations.py)
test-fast: $(STAMP)
	$(PY) -m pytest -q $(XDIST) -m "not slow and not deep"

## durations: measure every test of make test (two workers) into tests/data/durations.json
DURATIONS_XML ?= $(or $(TMPDIR),/tmp)/icsus-durations-$(shell id -u).xml
durations: $(STAMP) check-derived
	$(PY) -m pytest -q $(XDIST) -m "not deep" -p no:cacheprovider --junitxml=$(DURATIONS_XML)
	$(PY) -m tests._durations $(DURATIONS_XML) tests/data/durations.json

## test-deep: the symbolic forms of the Lagrange cross-checks (make test checks them at random
## points in 50-digit arithmetic) and the exact Lagrangian of every layout (not in CI: make test is)
test-deep: $(STAMP)
	$(PY) -m pytest -q $(XDIST) -m deep

## fuzz: the CLI contract under a long randomized run and the whole hostile catalogue
## (make test runs a short fixed-seed sample and the catalogue's quick part)
FUZZ_EXAMPLES ?= 2000
fuzz: $(STAMP)
	ICSUS_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) ICSUS_HOSTILE_FULL=1 $(PY) -m pytest -q tests/test_fuzz.py tests/test_hostile_catalogue.py

## demo: the main job
demo: $(STAMP)
	$(PY) -m icsus.report.demo
	@echo ""
	@echo "icsus is installed in $(VENV)/. To run it:"
	@echo "  $(VENV)/bin/icsus --help           (from this folder)"
	@echo "  source $(VENV)/bin/activate        (then just: icsus --help)"
	@echo "  make shell                      (a shell with icsus on PATH; exit to leave)"

## shell: an interactive shell with the venv's bin/ (icsus, python) first on PATH
shell: $(STAMP)
	@echo "icsus $$($(VENV)/bin/icsus --version | cut -d' ' -f2) on PATH; type exit to leave"
	@VIRTUAL_ENV="$(CURDIR)/$(VENV)" PATH="$(CURDIR)/$(VENV)/bin:$$PATH" $${SHELL:-/bin/sh} -i

bench: $(STAMP)
	$(PY) -m icsus.analysis.bench

## notebooks: execute every notebook into out/notebooks/*.ipynb with its outputs; the .py sources
## are only read (make notebooks PARAMS=my_bike.toml runs them on your set)
PARAMS ?= sport
notebooks: $(STAMP)
	$(PY) notebooks/_run.py --params $(PARAMS) --out out/notebooks

## test-browser: icsus explore driven in the system Chromium (apt-get install chromium), alone
.PHONY: test-browser
test-browser: $(STAMP)
	$(PY) -m pytest -q -n 0 tests/test_browser.py

clean:
	rm -rf $(VENV) out build *.egg-info src/*.egg-info
