# fc_monitor: set-up, tests and the demo. `make test` and `make run` work on a fresh
# machine with Python 3.11: they create .venv first.

PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# the real Foxglove client (npm: @foxglove/ws-protocol) the operator's view is tested,
# benchmarked and drawn with (test/view_client, its node_modules kept out of git)
VIEW_CLIENT := test/view_client
NPM_STAMP := $(VIEW_CLIENT)/node_modules/.installed

# DDS traffic of anything started here stays on this machine
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
export ROS_DOMAIN_ID ?= 42

.PHONY: venv test check portable run bench test-cpu lint clean model view-picture

venv: $(STAMP) $(NPM_STAMP)

# re-run pip only when the pins or the package metadata change
$(STAMP): requirements.txt setup.py setup.cfg package.xml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $@

# npm ci installs exactly the lock file's versions; no install scripts are run
$(NPM_STAMP): $(VIEW_CLIENT)/package.json $(VIEW_CLIENT)/package-lock.json
	npm ci --prefix $(VIEW_CLIENT) --no-audit --no-fund --ignore-scripts --loglevel=error
	touch $@

# on two cores at once (pytest-xdist: each worker its own DDS domains, test/conftest.py),
# numpy's BLAS on one thread per process: two workers of two busy-waiting BLAS threads
# each on two cores made a numerical test five times slower
TEST_WORKERS ?= 2
ONE_BLAS_THREAD := OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
# (test/test_portable.py runs the golden and live == replay tests a second time on numpy's
# lower SIMD path, as make portable does, beside the other tests)
test: venv
	$(ONE_BLAS_THREAD) $(BIN)/python -m pytest -n $(TEST_WORKERS)

# the fast tier, while changing code: every test but those that start DDS (marker dds)
# or take more than 2 s on a quiet machine (slow; pytest.ini); about 3 minutes on a quiet
# 2-core machine. make test runs everything: it is what the README and CI run
check: venv
	$(ONE_BLAS_THREAD) $(BIN)/python -m pytest -n $(TEST_WORKERS) -m "not dds and not slow"

# the tests that compare with numbers computed on another machine (the golden decisions
# and bags, live == replay) once more on numpy's next lower SIMD path of this CPU
# (test/simd_path.py: AVX-512 -> AVX2 -> baseline): CI's next machine may be either;
# make test runs the same pass as one of its tests (test/test_portable.py)
PORTABLE_TESTS := test/replay/test_golden.py test/replay/test_live_vs_replay.py
portable: venv
	@groups="$$($(BIN)/python test/simd_path.py)"; \
	if [ -z "$$groups" ]; then \
	    echo "numpy runs its baseline SIMD path only here: no lower path to check"; \
	else \
	    echo "again on numpy's lower SIMD path: NPY_DISABLE_CPU_FEATURES='$$groups'"; \
	    NPY_DISABLE_CPU_FEATURES="$$groups" $(ONE_BLAS_THREAD) $(BIN)/python -m pytest -q \
	        -n $(TEST_WORKERS) $(PORTABLE_TESTS); \
	fi

# the paper's two boom positions (its Tables 1 and 2, from its model file as printed), then
# the live demo on the default, physically consistent model: the node, a played scenario on
# loopback DDS, its alerts; about a minute
run: venv
	$(BIN)/fc-monitor modes --config config/omae2011_barge.yaml --slew 180
	@echo
	$(BIN)/fc-monitor modes --config config/omae2011_barge.yaml --slew 90
	@echo
	$(BIN)/fc-monitor demo

# the default model config/omae2011_consistent.yaml from its hand-written part (crane, wire,
# pile) and the box barge's hydrodynamics from Capytaine; about 4 minutes on 2 cores
# (docs/hydrodynamics.md, "A physically consistent default model")
model: venv
	$(BIN)/fc-monitor hydro box --length 78.5 --breadth 31 --draught 2 --cog 0 0 0.14 \
	    --mass 4.8285e6 --radii-of-gyration 25 31 29 \
	    --omega-max 2.0 --n-omega 40 --panel-size 1.5 --heading-step 10 --hydrostatics \
	    --config config/source/omae2011_consistent_base.yaml --out config/omae2011_consistent.yaml

bench: venv
	$(BIN)/fc-monitor bench

# where the suite's CPU goes (test/cpu_timing.py): every test, as make test runs them,
# with its CPU and that of the processes it started; the table in build/test_cpu.txt
test-cpu: venv
	rm -rf build/test_cpu
	PYTHONPATH=test $(ONE_BLAS_THREAD) $(BIN)/python -m pytest -q -n $(TEST_WORKERS) -p cpu_timing
	$(BIN)/python test/cpu_timing.py build/test_cpu | tee build/test_cpu.txt

# the picture of the operator's view (docs/view.md): a shipped bag replayed, its decision
# log served as `fc-monitor view` serves it, drawn from what the real client received
view-picture: venv
	$(BIN)/fc-monitor replay bags/swell_on_pendulum.mcap --out build/view/decisions.mcap --force
	$(BIN)/python -m fc_monitor.cli.view_picture build/view/decisions.mcap docs/view.png --force

lint: venv
	$(BIN)/python -m pytest -m linter

clean:
	rm -rf $(VENV) build install log .pytest_cache *.egg-info demo_logs $(VIEW_CLIENT)/node_modules
