# uuvkit: every target sets up what it needs first and is quick when nothing changed.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export NUMBA_CACHE_DIR := $(CURDIR)/.cache/numba
# The package's bytecode, written once: an editable install has none, and where the environment
# sets PYTHONDONTWRITEBYTECODE every `uuvkit` process would compile ~60 modules again (40 ms).
BYTECODE = $(BIN)/python -m compileall -q src/uuvkit
export MPLBACKEND := Agg

.PHONY: venv compiler system-deps test demo lint bench bench-planning tuned-params clean

# The planner's kernels compiled ahead of time (docs/kernels.md): rebuilt whenever a source
# changes, since uuvkit.jit serves them only while the sources are the ones they were built from.
AOT := src/uuvkit/_aot_kernels.json
SOURCES := $(shell find src/uuvkit -name '*.py')

venv: $(STAMP) $(AOT)

# A failed build does not stop the other targets: numba's JIT serves every kernel as without
# it (the tests then say that no build is served).
$(AOT): $(STAMP) $(SOURCES) | compiler
	$(BIN)/python -m uuvkit.cli.aot || echo "uuvkit: the kernels were not compiled ahead of \
	time (the error is above); numba's JIT serves them, each command then starts 0.4-0.7 s later"

# Debian packages: a C compiler for the ahead-of-time kernels (numba.pycc links them with the
# system's cc) and headless Chromium for the browser tests; installed once, as root.
compiler:
	@command -v cc >/dev/null 2>&1 || { \
	  echo "installing Debian gcc for the ahead-of-time kernels"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq gcc libc6-dev >/dev/null; }

system-deps: compiler
	@command -v chromium >/dev/null 2>&1 || { \
	  echo "installing Debian chromium for the browser tests"; \
	  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null; }

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	$(BYTECODE)
	@# numba's cache checks a kernel's own file, not the modules it calls: after an upgrade
	@# that moves modules (issue 26 moved scene/ into subpackages) a stale entry fails to load
	rm -rf .cache/numba
	touch $(STAMP)

test: venv system-deps
	$(BIN)/python -m pytest -n 2 --dist loadgroup

# The report must stay a page a browser opens quickly: at most 5 MB (docs/report.md).
PAGE_LIMIT := 5000000
demo: venv
	$(BIN)/uuvkit reproduce --quick --out results/demo
	@size=$$(wc -c < results/demo/report.html); \
	  if [ $$size -gt $(PAGE_LIMIT) ]; then \
	    echo "results/demo/report.html is $$size bytes, over the $(PAGE_LIMIT)-byte page limit"; \
	    exit 1; fi; \
	  echo "results/demo/report.html: $$size bytes (limit $(PAGE_LIMIT))"

# Regenerate the tuned controller parameters shipped in src/uuvkit/data/tuned/<vehicle>/ for
# every preset vehicle (Table 4 setup; deterministic: the same files every time).
# VEHICLE:C pairs, C the PID's derivative weight (docs/controllers.md: the paper's vehicle keeps
# the derivative on the measurement, the BlueROV2s track with the setpoint-weighted one).
VEHICLES := mUUV-WJ-1:0 BlueROV2-Heavy:1 BlueROV2:1
tuned-params: venv
	for vc in $(VEHICLES); do \
	  v=$${vc%%:*}; w=$${vc##*:}; \
	  $(BIN)/uuvkit tune --vehicle $$v --controller all --evaluations 1000 \
	    --pid-derivative-weight $$w --out results/tuned-params/$$v --force || exit 1; \
	  mkdir -p src/uuvkit/data/tuned/$$v; \
	  for c in pid t1 it2; do \
	    cp results/tuned-params/$$v/$$c/params.json src/uuvkit/data/tuned/$$v/$$c.json; \
	  done; \
	done

lint: venv
	$(BIN)/ruff check src tests
	$(BIN)/mypy

# mealpy pins numpy <= 1.26, so it lives in its own venv and is measured in a subprocess.
PEERS := .venv-peers
$(PEERS)/.installed:
	test -x $(PEERS)/bin/python || $(PYTHON) -m venv $(PEERS)
	$(PEERS)/bin/python -m pip install --quiet 'mealpy==3.0.3' numba tomli-w
	touch $(PEERS)/.installed

# benchmarks.run measures every section twice, in fresh processes: thread variables pinned to 1
# and none set (as users run it); both are reported (issue 26), so nothing is set here.
bench: venv $(PEERS)/.installed
	$(BIN)/python -m pip install --quiet -e '.[dev,bench]'
	$(BYTECODE)
	$(BIN)/python -m benchmarks.run --out results/bench

bench-planning: venv
	$(BIN)/python -m pip install --quiet -e '.[dev,bench,ompl]'
	OPENBLAS_NUM_THREADS=1 $(BIN)/python -m benchmarks.bench_planning --out results/bench-planning
	OPENBLAS_NUM_THREADS=1 NUMBA_NUM_THREADS=1 $(BIN)/python -m benchmarks.bench_planning_seabed \
	  --out results/bench-planning

clean:
	rm -rf $(VENV) $(PEERS) .cache results build src/*.egg-info src/uuvkit/_aot_kernels.*
