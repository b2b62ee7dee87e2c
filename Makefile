# uuvkit: every target sets up what it needs first and is quick when nothing changed.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export NUMBA_CACHE_DIR := $(CURDIR)/.cache/numba
export MPLBACKEND := Agg

.PHONY: venv system-deps test demo lint bench clean

venv: $(STAMP)

# Debian packages the browser tests need (headless Chromium); installed once, as root.
system-deps:
	@command -v chromium >/dev/null 2>&1 || { \
	  echo "installing Debian chromium for the browser tests"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; }

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

test: venv system-deps
	$(BIN)/python -m pytest -n 2 --dist loadgroup

demo: venv
	$(BIN)/uuvkit demo --out results/demo

lint: venv
	$(BIN)/ruff check src tests
	$(BIN)/mypy

bench: venv
	$(BIN)/python -m pip install --quiet -e '.[dev,bench]'
	$(BIN)/python -m benchmarks.run --out results/bench

clean:
	rm -rf $(VENV) .cache results build src/*.egg-info
