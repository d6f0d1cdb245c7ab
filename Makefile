# icsus: the two commands a newcomer needs are `make demo` and `make test`.
# Both create .venv from the pinned requirements on first use.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
export PYTHONHASHSEED := 0
export MPLBACKEND := Agg

.PHONY: all venv derive check-derived lint format test test-fast test-deep fuzz demo bench notebooks shell clean

all: test

$(STAMP): requirements/lock.txt pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements/lock.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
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

# tests run on both cores of the 2-core machines (pytest-xdist); TEST_WORKERS=0 runs them in one process
TEST_WORKERS ?= 2

## test: the whole suite: drift check, lint, every test (slow ones too) but the deep cross-checks
test: $(STAMP) check-derived lint
	$(PY) -m pytest -q -n $(TEST_WORKERS) -m "not deep"

test-fast: $(STAMP)
	$(PY) -m pytest -q -n $(TEST_WORKERS) -m "not slow and not deep"

## test-deep: the Lagrange cross-checks of the layouts make test leaves to hybrid (about 10 min)
test-deep: $(STAMP)
	$(PY) -m pytest -q -n $(TEST_WORKERS) -m deep

## fuzz: the CLI contract under a long randomized run (make test runs a short fixed-seed one)
FUZZ_EXAMPLES ?= 2000
fuzz: $(STAMP)
	ICSUS_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(PY) -m pytest -q tests/test_fuzz.py

## demo: the main job
demo: $(STAMP)
	$(PY) -m icsus.demo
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
	$(PY) -m icsus.bench

clean:
	rm -rf $(VENV) out build *.egg-info src/*.egg-info
