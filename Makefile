# uavrelay: the two commands of the README, and the developer targets.
#   make demo   install what is missing, build, compare TD3 with E-TD3 on the
#               quick preset (3 seeds each) and write the report with its
#               learning curves (results/demo/report/)
#   make test   install what is missing, build, run every C++ and Python test
#   make pretrain  train the generalist of docs/generalisation.md (5 seeds) and
#               benchmark it on the shipped suites (results/generalist/)
#   make reproduce PART=accept|compare|table3|ablate|printed|tune|tuned|medium|all  the
#               sweeps of docs/reproduction.md (long; each part resumable)
#   make lint   flake8 over the Python code (.flake8), clang-format over the C++
#               (.clang-format); make format applies clang-format
#   make bench  Release build and the benchmarks (bench/; about 20 minutes)
#   make test-asan  the library (core and agents) and its C++ tests under
#               AddressSanitizer and UndefinedBehaviorSanitizer (GCC, build-asan/)
#   make test-asan-python  the Python tests against the instrumented module
#   make test-tsan  VectorEnv, coverage, oracle, the stress tests and
#               concurrent trainers under ThreadSanitizer (clang-14, libomp
#               + archer, build-tsan/)
#   make fuzz SECONDS=60  libFuzzer harnesses of the loaders (tests/fuzz/,
#               clang-14, build-fuzz/), each run for SECONDS seconds
#   docs/testing.md: what each covers, durations, what is not covered.
SHELL := /bin/bash
BUILD ?= build
VENV ?= .venv
PY := $(VENV)/bin/python
JOBS ?= 2
SYSTEM_PYTHON := /usr/bin/python3
STAMP := $(BUILD)/.stamps

.PHONY: all deps venv build install demo pretrain reproduce test test-layers test-cpp test-python test-package lint format bench clean \
  asan-build test-asan test-asan-python tsan-build test-tsan fuzz fuzz-build fuzz-corpus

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

# The generalist of docs/generalisation.md: TD3 on configs/generalist.yaml
# (a new scenario every episode, training splits), 5 training seeds on 2
# worker processes, then the shipped benchmark suites over the 5 runs
# (PRETRAIN_ARGS: more `uavrelay experiment` options, e.g. --episodes 8).
PRETRAIN_OUT ?= results/generalist
PRETRAIN_SEEDS ?= 0 1 2 3 4
PRETRAIN_ARGS ?=
pretrain: install
	$(VENV)/bin/uavrelay experiment --config configs/generalist.yaml --algos td3 \
	  --seeds $(shell echo $(PRETRAIN_SEEDS) | tr ' ' ',') --out $(PRETRAIN_OUT) --workers $(JOBS) \
	  $(PRETRAIN_ARGS)
	mkdir -p $(PRETRAIN_OUT)/benchmark
	$(VENV)/bin/uavrelay benchmark $(foreach s,$(PRETRAIN_SEEDS),$(PRETRAIN_OUT)/runs/td3/seed-$(s)) \
	  --suite layouts --suite terrain --suite dem \
	  --json $(PRETRAIN_OUT)/benchmark/benchmark.json --plot $(PRETRAIN_OUT)/benchmark/benchmark.png

# The measurements of docs/reproduction.md, in parts that can be run
# separately: one protocol file each, configs/protocols/PART.yaml (config,
# algorithms, seeds, episodes, folder under REPRO_OUT, overrides, report),
# run by `uavrelay experiment --protocol` (each sweep skips finished runs and
# resumes unfinished ones; it prints the commands it amounts to):
#   make reproduce PART=accept   TD3, TD3-PCA, E-TD3 x 10 seeds x 300 episodes, quick preset
#   make reproduce PART=compare  20 seeds x 300 episodes each, learnable default
#                                (the same folder: accept's runs are its seeds 0-9)
#   make reproduce PART=table3   the same with Table 3's rates, batch and discounts
#   make reproduce PART=ablate   E-TD3 without each element, 10 seeds x 300 episodes, in
#                                the comparison's folder (its E-TD3 seeds 0-9 are the reference)
#   make reproduce PART=printed  the paper's printed readings (configs/paper-printed.yaml)
#   make reproduce PART=tune     the same learning-rate grid for each algorithm, study seeds
#                                (a study: bench/studies/learning_study.py tune)
#   make reproduce PART=tuned    20 seeds x 300 episodes with the rates PART=tune chose
#   make reproduce PART=medium   TD3, TD3-PCA, E-TD3 x 10 seeds x 300 episodes, configs/medium.yaml
#   make reproduce PART=all      every part above in turn (compare includes accept)
PART ?= accept
PROTOCOLS := $(sort $(basename $(notdir $(wildcard configs/protocols/*.yaml))))
REPRO_PARTS = compare tune tuned table3 printed ablate medium
REPRO_OUT ?= results
ifeq ($(PART),all)
reproduce:
	@for p in $(REPRO_PARTS); do $(MAKE) --no-print-directory reproduce PART=$$p || exit $$?; done
else
reproduce: install
	@test -f configs/protocols/$(PART).yaml || \
	  { echo "PART: must be one of $(PROTOCOLS) (configs/protocols/PART.yaml) or all, got '$(PART)'"; exit 2; }
	$(VENV)/bin/uavrelay experiment --protocol configs/protocols/$(PART).yaml \
	  --out-root $(REPRO_OUT) --workers $(JOBS)
endif

test-cpp: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

test-package: build
	bash tests/cmake/run_package_test.sh $(abspath $(BUILD))

test-python: install
	$(PY) -m pytest -q tests/python

# The module layering of the C++ includes (scripts/check_layers.py).
test-layers:
	$(SYSTEM_PYTHON) scripts/check_layers.py

test: deps test-layers test-cpp test-package test-python

# Style: flake8 (Debian's python3-flake8) over every Python file, with the
# settings of .flake8 (pycodestyle and pyflakes, 100 columns), and
# clang-format-14 over every C++ file (.clang-format: Google style, 100
# columns); `make format` rewrites the C++ files in place.
LINT_PYTHON := python bench tests/python examples scripts
LINT_CPP = $(shell find cpp bindings tests bench examples -name '*.cpp' -o -name '*.hpp' | sort)
lint: deps
	$(SYSTEM_PYTHON) -m flake8 $(LINT_PYTHON)
	@echo "clang-format-14 --dry-run --Werror over $(words $(LINT_CPP)) C++ files"
	@clang-format-14 --dry-run --Werror $(LINT_CPP)

format: deps
	clang-format-14 -i $(LINT_CPP)

# On a CPU with AVX-512 the kernel-dependent parts run a second time with the
# AVX2 kernel forced (their own blocks of docs/performance.md).
AVX2_PARTS ?= coverage,env,api
bench: install
	cmake --build $(BUILD) -j $(JOBS) --target bench_programs
	$(PY) bench/run.py --build $(BUILD)
	@if [ "$$($(PY) -c 'import uavrelay.machine as m; print(m.best_simd_kernel())')" = avx512 ]; then \
	  echo "UAVRELAY_SIMD=avx2 $(PY) bench/run.py --build $(BUILD) --parts $(AVX2_PARTS)"; \
	  UAVRELAY_SIMD=avx2 $(PY) bench/run.py --build $(BUILD) --parts $(AVX2_PARTS); fi

# ---- sanitizers (docs/testing.md) -------------------------------------------
# The core library, the LibTorch agents, the bindings and every C++ test,
# built with GCC under ASan + UBSan (any UB finding aborts the test).
# LibTorch itself is not instrumented: this checks our side of every tensor
# call and everything around it. -g1 (line tables only) rather than -g: the
# reports keep function, file and line, and the build takes about half the time.
ASAN_BUILD ?= build-asan
SAN_FLAGS := -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

$(ASAN_BUILD)/CMakeCache.txt:
	cmake -S . -B $(ASAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 \
	  -DCMAKE_CXX_FLAGS="-O1 $(SAN_FLAGS)" -DCMAKE_EXE_LINKER_FLAGS="$(SAN_FLAGS)" \
	  -DCMAKE_SHARED_LINKER_FLAGS="$(SAN_FLAGS)" \
	  -DUAVRELAY_BUILD_BENCH=OFF -DPython_EXECUTABLE=$(SYSTEM_PYTHON)

asan-build: deps $(ASAN_BUILD)/CMakeCache.txt
	cmake --build $(ASAN_BUILD) -j $(JOBS)

test-asan: asan-build
	cd $(ASAN_BUILD) && $(SAN_ENV) ctest --output-on-failure -j $(JOBS)

# The Python tests with the instrumented modules (_core, _rl, libuavrelay_gdal): the package's tree
# of .py files and the module are linked into $(ASAN_BUILD)/pyroot (not
# installed, so the console-script test is deselected); libasan is
# preloaded into the (uninstrumented) interpreter; no leak checking, since
# CPython does not free everything at exit by design. libstdc++ is preloaded
# too: the interpreter does not link it, and without it at start-up ASan's
# __cxa_throw interceptor finds no real function and aborts at the first C++
# exception ("CHECK failed: asan_interceptors.cpp ... real___cxa_throw").
test-asan-python: asan-build
	rm -rf $(ASAN_BUILD)/pyroot && mkdir -p $(ASAN_BUILD)/pyroot
	cp -rs $(abspath python/uavrelay) $(ASAN_BUILD)/pyroot/uavrelay
	find $(ASAN_BUILD)/pyroot \( -name __pycache__ -o -name '*.so' \) -prune -exec rm -rf {} +
	ln -s $(abspath $(ASAN_BUILD))/python/uavrelay/*.so $(abspath $(ASAN_BUILD))/python/uavrelay/lib \
	  $(ASAN_BUILD)/pyroot/uavrelay/
	PYTHONPATH=$(abspath $(ASAN_BUILD))/pyroot \
	  LD_PRELOAD="$$(gcc -print-file-name=libasan.so) $$(gcc -print-file-name=libstdc++.so)" \
	  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  $(SYSTEM_PYTHON) -m pytest -q -p no:cacheprovider tests/python \
	  --deselect tests/python/test_cli.py::test_console_script_exists $(PYTEST_ARGS)

# ---- ThreadSanitizer (docs/testing.md) --------------------------------------
# The multithreaded parts (VectorEnv, coverage rows, oracle, the stress test,
# trainers on threads) under TSan, built with clang-14 so that OpenMP is
# LLVM's libomp; libarcher (OMP_TOOL_LIBRARIES) tells TSan about OpenMP's
# barriers and locks, without which every parallel region is a false report.
# The canary must show both: archer loaded, and its deliberate race reported.
TSAN_BUILD ?= build-tsan
TSAN_TESTS := concurrency_stress_test vector_env_test coverage_test oracle_test simd_test \
  concurrent_training_test
TSAN_FLAGS := -fsanitize=thread -g1 -O1
ARCHER := /usr/lib/llvm-14/lib/libarcher.so

$(TSAN_BUILD)/CMakeCache.txt:
	cmake -S . -B $(TSAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	  -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
	  -DCMAKE_CXX_FLAGS="$(TSAN_FLAGS)" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="" \
	  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=thread" -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=thread" \
	  -DUAVRELAY_BUILD_BENCH=OFF -DUAVRELAY_BUILD_PYTHON=OFF

tsan-build: deps $(TSAN_BUILD)/CMakeCache.txt
	cmake --build $(TSAN_BUILD) -j $(JOBS) --target $(TSAN_TESTS)

TSAN_RUN := OMP_TOOL_LIBRARIES=$(ARCHER) \
  TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 history_size=4 ignore_noninstrumented_modules=1"

test-tsan: tsan-build
	clang++-14 -fopenmp $(TSAN_FLAGS) tests/sanitizers/tsan_canary.cpp -o $(TSAN_BUILD)/tsan_canary
	@if ARCHER_OPTIONS=verbose=1 $(TSAN_RUN) $(TSAN_BUILD)/tsan_canary > $(TSAN_BUILD)/tsan_canary.log 2>&1 \
	    || ! grep -q "ThreadSanitizer: data race" $(TSAN_BUILD)/tsan_canary.log \
	    || ! grep -q "Archer detected OpenMP application" $(TSAN_BUILD)/tsan_canary.log; then \
	  cat $(TSAN_BUILD)/tsan_canary.log; \
	  echo "tsan: tests/sanitizers/tsan_canary.cpp: archer not loaded or its race not reported"; exit 1; \
	fi; echo "tsan: canary: archer loaded and the race reported, as they must be"
	@for t in $(TSAN_TESTS); do \
	  echo "tsan: $$t"; \
	  $(TSAN_RUN) $(TSAN_BUILD)/tests/cpp/$$t --gtest_brief=1 || exit 1; \
	done

# ---- fuzzing (tests/fuzz/, docs/testing.md) ---------------------------------
FUZZ_BUILD ?= build-fuzz
SECONDS ?= 60
FUZZERS := fuzz_config fuzz_terrain_file fuzz_pca_state fuzz_checkpoint fuzz_agent_state
# -rss_limit_mb also limits single allocations: a loader that believes a
# corrupt length and asks for gigabytes is a finding.
FUZZ_FLAGS ?= -rss_limit_mb=2048 -timeout=30 -print_final_stats=1

$(FUZZ_BUILD)/CMakeCache.txt:
	cmake -S tests/fuzz -B $(FUZZ_BUILD) -G Ninja -DCMAKE_CXX_COMPILER=clang++-14

fuzz-build: deps $(FUZZ_BUILD)/CMakeCache.txt
	cmake --build $(FUZZ_BUILD) -j $(JOBS)

# Rewrites the seed corpora (tests/fuzz/corpus/) with the library's writers.
fuzz-corpus: fuzz-build
	$(FUZZ_BUILD)/make_fuzz_corpus tests/fuzz/corpus

# Each harness for SECONDS seconds; new inputs go to $(FUZZ_BUILD)/corpus/,
# crashes to $(FUZZ_BUILD)/crashes/ (and the target fails).
fuzz: fuzz-build
	@mkdir -p $(FUZZ_BUILD)/crashes
	@for h in $(FUZZERS); do \
	  mkdir -p $(FUZZ_BUILD)/corpus/$$h; \
	  echo "fuzz: $$h for $(SECONDS) s"; \
	  $(FUZZ_BUILD)/$$h $(FUZZ_FLAGS) -max_total_time=$(SECONDS) \
	    -artifact_prefix=$(FUZZ_BUILD)/crashes/$$h- \
	    $(FUZZ_BUILD)/corpus/$$h tests/fuzz/corpus/$$h 2> $(FUZZ_BUILD)/$$h.log \
	    || { tail -n 60 $(FUZZ_BUILD)/$$h.log; echo "fuzz: $$h failed (log $(FUZZ_BUILD)/$$h.log)"; exit 1; }; \
	  grep -E "^(#[0-9]+.*DONE|stat::number_of_executed_units)" $(FUZZ_BUILD)/$$h.log | tail -n 2; \
	done

clean:
	rm -rf $(BUILD) $(VENV)
