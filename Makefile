# uavrelay: the two commands of the README, and the developer targets.
#   make demo   install what is missing, build, compare TD3 with E-TD3 on the
#               quick preset (3 seeds each) and write the report with its
#               learning curves (results/demo/report/)
#   make test   install what is missing, build, run every C++ and Python test
#   make bench  Release build and the benchmarks (bench/; a few minutes)
SHELL := /bin/bash
BUILD ?= build
VENV ?= .venv
PY := $(VENV)/bin/python
JOBS ?= 2
SYSTEM_PYTHON := /usr/bin/python3
STAMP := $(BUILD)/.stamps

.PHONY: all deps venv build install demo test test-cpp test-python test-package bench clean

all: build

deps:
	@bash scripts/install-deps.sh

$(PY):
	$(SYSTEM_PYTHON) -m venv --system-site-packages $(VENV)

venv: deps $(PY)

$(BUILD)/CMakeCache.txt:
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release \
	  -DPython_EXECUTABLE=$(SYSTEM_PYTHON)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

# Installs the Python package into the venv, reusing the CMake build tree.
install: venv build
	UAVRELAY_BUILD_DIR=$(abspath $(BUILD)) CMAKE_BUILD_PARALLEL_LEVEL=$(JOBS) \
	  $(PY) -m pip install --no-build-isolation --no-deps --no-index -q .

# The quick comparison: TD3 against E-TD3 on configs/quick.yaml, 3 seeds
# each, on 2 worker processes; running it again reuses finished runs.
DEMO_OUT ?= results/demo
demo: install
	$(VENV)/bin/uavrelay experiment --config configs/quick.yaml --algos td3,etd3 \
	  --seeds 0-2 --episodes 80 --out $(DEMO_OUT) --workers $(JOBS)
	$(VENV)/bin/uavrelay report $(DEMO_OUT) --oracle-episodes 1
	@echo "demo: learning curves in $(abspath $(DEMO_OUT))/report/learning_curves.png," \
	  "report in $(abspath $(DEMO_OUT))/report/report.md"

test-cpp: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

test-package: build
	bash tests/cmake/run_package_test.sh $(abspath $(BUILD))

test-python: install
	$(PY) -m pytest -q tests/python

test: deps test-cpp test-package test-python

bench: install
	cmake --build $(BUILD) -j $(JOBS) --target bench_programs
	$(PY) bench/run.py --build $(BUILD)

clean:
	rm -rf $(BUILD) $(VENV)
