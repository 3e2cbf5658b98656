# Two commands do everything on a fresh machine: `make demo` (the main job) and `make test`.
SHELL := /bin/bash
.DEFAULT_GOAL := help
ROOT := $(CURDIR)
VENV := $(ROOT)/.venv
PY := $(VENV)/bin/python
REQ_STAMP := $(VENV)/.requirements-installed
SHARED_WHEELS := $(ROOT)/../shared/wheels
BUILT := ros_ws/install/.built
PKG_SOURCES := $(shell find ros_ws/src -name package.xml -o -name setup.py -o -name setup.cfg \
	-o -path '*/config/*' -o -path '*/launch/*' -o -path '*/resource/*' 2>/dev/null) \
	$(shell find interfaces -type f 2>/dev/null)
CORE_MODULES = $(shell find ros_ws/src/*/* -maxdepth 2 -name '*.py' ! -name '*_node.py' \
	! -name 'ros_*.py' ! -path '*/ros_io/*' ! -name '*.launch.py' ! -name 'setup.py' ! -path '*/test/*')
PYTEST_ARGS ?=
ENV := source scripts/env.sh &&

.PHONY: help setup test lint typecheck pytest demo bench stress clean
help:
	@echo "make demo   - set up, then run the main job on the data the project carries"
	@echo "              (ROBOT=g1: on the Unitree G1 too, beside the DB)"
	@echo "make test   - set up, then ruff, mypy and every test"
	@echo "make bench  - set up, then the benchmarks (writes bench/results.json)"
	@echo "make stress - set up, then the long fault and load tests (pytest -m stress)"
	@echo "make setup  - create .venv from requirements.txt and colcon build the workspace"

setup: $(BUILT)

# Offscreen rendering of the robot for the report (MuJoCo on OSMesa, CPU only); a C/C++
# toolchain for the interface package interfaces/tf2_msgs.
APT_PACKAGES = libosmesa6 cmake g++
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)

$(REQ_STAMP): requirements.txt
	dpkg -s $(APT_PACKAGES) >/dev/null 2>&1 || \
		{ $(SUDO) apt-get update -qq && $(SUDO) apt-get install -y -qq $(APT_PACKAGES); }
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check pip==26.3
	$(PY) -m pip install -q --disable-pip-version-check -r requirements.txt
	# ROS 2's launch, launch_testing and launch_ros, built from source (not on PyPI), for the
	# real-launch test, where ../shared has them (tests/test_real_launch.py skips otherwise)
	if [ -d $(SHARED_WHEELS) ]; then $(PY) -m pip install -q --disable-pip-version-check \
		--no-deps $(SHARED_WHEELS)/*.whl osrf-pycommon==2.0.2 lark==1.3.1; fi
	touch $@

$(BUILT): $(REQ_STAMP) $(PKG_SOURCES)
	cd ros_ws && source $(VENV)/bin/activate && AMENT_PREFIX_PATH=$(VENV) \
		colcon --log-base log build --symlink-install --base-paths src ../interfaces \
		--event-handlers console_cohesion- \
		> build.log 2>&1 || { cat build.log; exit 1; }
	touch $@

lint: setup
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

typecheck: setup
	cd ros_ws/src && $(VENV)/bin/mypy $(patsubst ros_ws/src/%,%,$(CORE_MODULES))

pytest: setup
	$(ENV) python -m pytest $(PYTEST_ARGS)

test: lint typecheck pytest

stress: setup
	$(ENV) python -m pytest -m stress $(PYTEST_ARGS)

# ROBOT=g1: the G1 as well, beside the DB (out/demo/<robot>/, one comparison page)
ROBOT ?= db
demo: setup
	$(ENV) python scripts/demo.py --out out/demo --robots db $(ROBOT)

bench: setup
	$(ENV) python bench/run.py --out bench/results.json

clean:
	rm -rf ros_ws/build ros_ws/install ros_ws/log ros_ws/build.log log out
