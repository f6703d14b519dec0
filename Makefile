# Two commands do everything on a fresh machine: `make demo` (the main job) and `make test`.
# Every target keeps DDS discovery on this machine; export ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET
# (and a ROS_DOMAIN_ID of your choice) yourself to opt into a network deployment.
SHELL := /bin/bash
export ROS_AUTOMATIC_DISCOVERY_RANGE ?= LOCALHOST
export PYTHONDONTWRITEBYTECODE := 1

PYTHON ?= python3
# Another interpreter gets a venv and a colcon tree of its own, e.g. `make setup PYTHON=python3.12 VENV=.venv312`
# (its colcon tree in .venv312/colcon): ros2_ws/install stays .venv's.
VENV ?= .venv
BIN := $(VENV)/bin
COLCON_BASE ?= $(if $(filter .venv,$(VENV)),.,$(abspath $(VENV))/colcon)
PACKAGES := $(sort $(wildcard ros2_ws/src/*/package.xml))
PKG_DIRS := $(patsubst %/package.xml,%,$(PACKAGES))
SOURCES := $(shell find ros2_ws/src -type f \( -name '*.py' -o -name '*.xml' -o -name '*.cfg' -o -name '*.yaml' -o -name '*.launch.py' -o -name colcon.pkg -o -name '*.dsv' -o -name '*.urdf' -o -name '*.json' \) -not -path '*/__pycache__/*' 2>/dev/null)
PYTEST_ARGS ?= -n 2 --dist loadgroup --no-loadscope-reorder
OUT ?=
CONFIG ?=

.PHONY: setup demo test test-py lint bench verify clean help

help:
	@echo "make setup  - create .venv, install pinned dependencies, build the workspace with colcon"
	@echo "make demo   - the main job: run the pick-and-place task and write the results"
	@echo "make test   - setup, lint and types (make lint), then the whole test suite"
	@echo "make lint   - setup, then ruff and mypy on youbot_core, youbot_ros and lift_hydraulics"
	@echo "make test-py PYTHON=python3.12 - the interpreter-sensitive tests in a venv of that Python (build/<python>)"
	@echo "make bench  - setup, then the benchmarks (bench/results.json, bench/results.md)"
	@echo "make verify - setup, then the long lift verification: every fault pair with power and supply events, both ends of the ranges"

setup: $(VENV)/.built

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip

$(VENV)/.installed: $(BIN)/python requirements.txt requirements-dev.txt $(PACKAGES) $(wildcard ros2_ws/src/*/setup.py)
	$(BIN)/pip install --quiet -r requirements-dev.txt
	$(BIN)/pip install --quiet --no-deps $(addprefix -e ,$(PKG_DIRS))
	touch $@

# colcon builds the same packages into ros2_ws/install/<pkg>/lib/<pkg>/<exe>, the layout
# `ros2 run` and the launcher's ament-index lookup use.
# Then the servo kernel is compiled once into numba's cache (about a minute), so that the demo and
# every test process load it warm (youbot_core/warm.py).
$(VENV)/.built: $(VENV)/.installed $(SOURCES)
	cd ros2_ws && $(abspath $(BIN))/colcon --log-base log build --symlink-install --base-paths src \
		--build-base $(COLCON_BASE)/build --install-base $(COLCON_BASE)/install \
		--event-handlers console_cohesion- summary- status- >/dev/null
	$(BIN)/python -m youbot_core.warm
	touch $@

DEMO_OUT := $(if $(OUT),$(OUT),runs/$(shell date -u +%Y%m%d-%H%M%S))

# The main job: the whole graph in separate processes, recorded to MCAP, then analysed from the bag.
# CONFIG=params.yaml runs another task (default: the shipped default config).
demo: setup
	$(BIN)/youbot-launch --out $(DEMO_OUT)$(if $(CONFIG), --config $(CONFIG))
	$(BIN)/youbot-analyze $(DEMO_OUT)/bag --out $(DEMO_OUT)/analysis --physics

test: setup lint
	$(BIN)/python -m pytest $(PYTEST_ARGS)

# Lint and types on the pure core, the ROS glue and the lift (ruff.toml, mypy.ini).
LINTED := youbot_core youbot_ros lift_hydraulics
LINT_DIRS := $(foreach p,$(LINTED),ros2_ws/src/$(p)/$(p))
empty :=
space := $(empty) $(empty)
lint: setup
	$(BIN)/ruff check $(LINT_DIRS)
	$(BIN)/ruff format --check $(LINT_DIRS)
	MYPYPATH=$(subst $(space),:,$(PKG_DIRS)) $(BIN)/mypy $(addprefix -p ,$(LINTED))

# The tests whose outcome can depend on the interpreter (the core and its numba kernel, the lift and its
# exploration's fingerprint, the CLIs, one graph run of separate node processes), on PYTHON, in a venv and colcon
# tree of its own under build/ (ignored by git). .ci/run runs it with python3.12, a real Jazzy install's Python.
PY_VENV = build/$(notdir $(PYTHON))
PY_TESTS ?= tests/youbot_core tests/lift_hydraulics tests/cli ros2_ws/src/youbot_core/youbot_core ros2_ws/src/lift_hydraulics/lift_hydraulics \
	tests/youbot_bringup/test_launcher.py::test_default_run_exits_0_names_the_bag_and_reports_placed_wall_and_sim_time
test-py:
	$(MAKE) setup PYTHON=$(PYTHON) VENV=$(PY_VENV)
	AMENT_PREFIX_PATH=$$(ls -d $(abspath $(PY_VENV))/colcon/install/*/ | sed 's:/$$::' | paste -sd:) \
		$(PY_VENV)/bin/python -m pytest $(PYTEST_ARGS) $(PY_TESTS)

# Not part of `make test`: timings belong here. Writes bench/results.json and bench/results.md.
bench: setup
	$(BIN)/python bench/run.py $(BENCH_ARGS)

# Not part of `make test` (which explores no component fault with power and supply lost and back at every scan,
# and one pair, at the defaults, and runs 450 Hypothesis examples): every single component fault and every pair
# of them, with power and supply lost and back at every scan, at the defaults and at both ends of the timing and
# non-timing ranges (hours to days on 2 cores: the lift README says what results/ holds); the worst time to
# detect each fault over the declared ranges; 5000 Hypothesis examples a machine. It prints the figures the lift
# README gives (lift_hydraulics/README.md).
VERIFY_CONFIGS ?= default,low,high,physical_low,physical_high,heavy
verify: setup
	$(BIN)/lift-verify explore --pairs --configs $(VERIFY_CONFIGS) --jobs 2 --json lift-verify.json
	$(BIN)/lift-verify figures lift-verify.json
	mkdir -p build && $(BIN)/lift-verify detection --jobs 2 --json build/lift-detection.json
	$(BIN)/lift-verify table --detection build/lift-detection.json
	LIFT_HYPOTHESIS_EXAMPLES=5000 $(BIN)/python -m pytest -q -s tests/lift_hydraulics/test_lift_hypothesis.py

clean:
	rm -rf ros2_ws/build ros2_ws/install ros2_ws/log $(VENV) build
