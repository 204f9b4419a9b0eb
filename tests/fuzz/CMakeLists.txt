# libFuzzer harnesses (make fuzz; docs/testing.md). A project of its own that
# pulls in the core library from the repository root, so the fuzzing flags
# never reach the normal build:
#   cmake -S tests/fuzz -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++-14
# The core library (and everything else built here) gets
# -fsanitize=fuzzer-no-link,address,undefined; the harnesses link with
# -fsanitize=fuzzer,address,undefined.
cmake_minimum_required(VERSION 3.18)
project(uavrelay_fuzz LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "tests/fuzz needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++-14")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

set(UAVRELAY_FUZZ_SAN "-fsanitize=address,undefined;-fno-sanitize-recover=undefined;-fno-omit-frame-pointer")
string(REPLACE ";" " " _san "${UAVRELAY_FUZZ_SAN}")
set(CMAKE_CXX_FLAGS "${CMAKE_CXX_FLAGS} -fsanitize=fuzzer-no-link ${_san}")
set(CMAKE_EXE_LINKER_FLAGS "${CMAKE_EXE_LINKER_FLAGS} ${_san}")

# The core library, and the agents (uavrelay_rl, LibTorch) for the agent
# state harness unless -DUAVRELAY_FUZZ_RL=OFF: no tests, bindings or
# benchmarks. LibTorch itself is not instrumented; our side of it is.
option(UAVRELAY_FUZZ_RL "Also fuzz the agent state (builds uavrelay_rl with clang)" ON)
set(UAVRELAY_BUILD_TESTS OFF)
set(UAVRELAY_BUILD_PYTHON OFF)
set(UAVRELAY_BUILD_BENCH OFF)
set(UAVRELAY_BUILD_RL ${UAVRELAY_FUZZ_RL})
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../.. uavrelay EXCLUDE_FROM_ALL)
find_package(GDAL CONFIG REQUIRED)

set(UAVRELAY_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
function(uavrelay_fuzzer name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_link_libraries(${name} PRIVATE uavrelay GDAL::GDAL)
  target_include_directories(${name} PRIVATE ${UAVRELAY_ROOT}/cpp/src
                             ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

uavrelay_fuzzer(fuzz_config)
uavrelay_fuzzer(fuzz_terrain_file)
# Terrain::FromFile loads the GDAL raster plug-in beside libuavrelay.so.
add_dependencies(fuzz_terrain_file uavrelay_gdal)
uavrelay_fuzzer(fuzz_pca_state)
# The checkpoint container (cpp/src/rl/checkpoint.cpp) includes no LibTorch
# header and needs nothing of uavrelay_rl but itself, so it is compiled into
# the harness directly; the agent blob inside it is fuzz_agent_state's.
uavrelay_fuzzer(fuzz_checkpoint ${UAVRELAY_ROOT}/cpp/src/rl/checkpoint.cpp)

# Writes the seed corpora (tests/fuzz/corpus/) with the library's writers.
add_executable(make_fuzz_corpus make_fuzz_corpus.cpp)
target_link_libraries(make_fuzz_corpus PRIVATE uavrelay GDAL::GDAL)
target_include_directories(make_fuzz_corpus PRIVATE ${UAVRELAY_ROOT}/cpp/src
                           ${CMAKE_CURRENT_SOURCE_DIR})
set(UAVRELAY_FUZZERS fuzz_config fuzz_terrain_file fuzz_pca_state fuzz_checkpoint)

if(UAVRELAY_FUZZ_RL)
  # Td3Agent::Load: the agent state (networks, targets, Adam moments,
  # counters, noise RNG) inside every checkpoint.
  uavrelay_fuzzer(fuzz_agent_state)
  target_link_libraries(fuzz_agent_state PRIVATE uavrelay_rl)
  target_link_libraries(make_fuzz_corpus PRIVATE uavrelay_rl)
  target_compile_definitions(make_fuzz_corpus PRIVATE UAVRELAY_FUZZ_RL)
  target_include_directories(make_fuzz_corpus PRIVATE ${UAVRELAY_ROOT}/tests/cpp)
  list(APPEND UAVRELAY_FUZZERS fuzz_agent_state)
else()
  target_sources(make_fuzz_corpus PRIVATE ${UAVRELAY_ROOT}/cpp/src/rl/checkpoint.cpp)
endif()

add_custom_target(fuzzers ALL DEPENDS ${UAVRELAY_FUZZERS} make_fuzz_corpus)
