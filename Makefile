# fc_monitor: set-up, tests and the demo. `make test` and `make run` work on a fresh
# machine with Python 3.11: they create .venv first.

PYTHON ?= python3
VENV ?= .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

# DDS traffic of anything started here stays on this machine
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
export ROS_DOMAIN_ID ?= 42

.PHONY: venv test run bench lint clean

venv: $(STAMP)

# re-run pip only when the pins or the package metadata change
$(STAMP): requirements.txt setup.py setup.cfg package.xml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements.txt
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $@

test: venv
	$(BIN)/python -m pytest

# the paper's two boom positions (its Tables 1 and 2), then the live demo: the node, a
# played scenario on loopback DDS, its alerts; about a minute
run: venv
	$(BIN)/fc-monitor modes --slew 180
	@echo
	$(BIN)/fc-monitor modes --slew 90
	@echo
	$(BIN)/fc-monitor demo

bench: venv
	$(BIN)/fc-monitor bench

lint: venv
	$(BIN)/python -m pytest -m linter

clean:
	rm -rf $(VENV) build install log .pytest_cache *.egg-info demo_logs
