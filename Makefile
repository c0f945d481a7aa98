# dualsteer: `make run` and `make test` work on a fresh machine with Python >= 3.11 and make.
PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp

.PHONY: install run test test-fast fuzz derive check validate bench images fmu clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $(STAMP)

install: $(STAMP)

## run the seed's figure-eight manoeuvre (results/figure8)
run: install
	$(BIN)/dualsteer simulate scenarios/figure8.toml --out results/figure8

## the whole test suite (what CI runs)
test: install
	$(BIN)/python -m pytest

## tests without the slow full-tractor integration runs
test-fast: install
	$(BIN)/python -m pytest -m "not slow"

## fuzz the loaders of user files and the options of every command (tests/test_fuzz*.py)
## with FUZZ_EXAMPLES examples each (make test runs 40 each); prints how many each passed
FUZZ_EXAMPLES ?= 2000
fuzz: install
	DUALSTEER_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(BIN)/python -m pytest -s -q tests/test_fuzz*.py

## regenerate generated/ from derive/ after a structural change
derive: install
	$(BIN)/dualsteer derive

## fail when generated/ or docs/equations.md is stale, ruff finds a fault ([tool.ruff] in pyproject.toml) or the
## public API does not type-check (mypy: tools/typecheck.py)
check: install
	$(BIN)/dualsteer derive --check
	$(BIN)/dualsteer describe tractor --check docs/equations.md
	$(BIN)/ruff check .
	$(BIN)/python tools/typecheck.py

## run every validation check and write docs/validation.md (+ docs/img/validation)
validate: install
	$(BIN)/python -m validation.report

## benchmark suite (about 12 minutes): docs/performance.md and bench/results.json
bench: install
	$(BIN)/python -m bench.run

## the tractor (vega85) as an FMI 2.0 co-simulation FMU for figure8 and other runs: results/fmu/tractor.fmu
## (C inside, no Python; docs/fmu.md)
fmu: install
	$(BIN)/dualsteer export-fmu tractor --out results/fmu/tractor.fmu

## regenerate the example images in docs/img (needs Chromium for the animation frame)
images: install
	$(BIN)/python tools/docs_images.py

clean:
	rm -rf $(VENV) results .pytest_cache
