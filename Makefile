# uavrelay: the two commands of the README, and the developer targets.
#   make demo   install what is missing, build, render a coverage map (PNG)
#   make test   install what is missing, build, run every C++ and Python test
#   make bench  Release build and the benchmarks (bench/)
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

demo: install
	@mkdir -p results/demo
	$(VENV)/bin/uavrelay coverage --terrain synthetic --cells 128 --seed 0 \
	  --uav 14000,14000,120 --bs 4000,22000 --out results/demo/coverage.png

test-cpp: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

test-package: build
	bash tests/cmake/run_package_test.sh $(abspath $(BUILD))

test-python: install
	$(PY) -m pytest -q tests/python

test: deps test-cpp test-package test-python

bench: install
	cmake --build $(BUILD) -j $(JOBS) --target coverage_bench env_bench
	$(PY) bench/run.py --build $(BUILD)

clean:
	rm -rf $(BUILD) $(VENV)
