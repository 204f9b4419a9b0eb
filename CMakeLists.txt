cmake_minimum_required(VERSION 3.18)
project(uavrelay VERSION 0.2.0 LANGUAGES CXX)

# uavrelay: relay-UAV planning with reinforcement learning over real terrain.
# Targets: uavrelay (libuavrelay.so, the core: terrain, radio, coverage, pca,
#          config, env, replay; no LibTorch, no GDAL), uavrelay_gdal (the
#          raster plug-in libuavrelay_gdal.so), uavrelay_rl (libuavrelay_rl.so,
#          the LibTorch agents), the pybind11 modules _core and _rl, tests,
#          benchmarks, and an installable CMake package exporting
#          uavrelay::uavrelay and uavrelay::uavrelay_rl.

option(UAVRELAY_BUILD_TESTS "Build the GoogleTest suite" ON)
option(UAVRELAY_BUILD_PYTHON "Build the pybind11 module uavrelay._core" ON)
option(UAVRELAY_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(UAVRELAY_BUILD_RL "Build the uavrelay_rl agents library (LibTorch)" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(GDAL CONFIG REQUIRED)
find_package(yaml-cpp REQUIRED)
# The run folder's JSON (cpp/src/io/run_folder.cpp); headers only, never in an installed header.
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# OpenBLAS for the PCA's Gram products (cblas) and eigensolver (LAPACK).
set(BLA_VENDOR OpenBLAS)
find_package(BLAS REQUIRED)
find_package(LAPACK REQUIRED)

configure_file(cpp/include/uavrelay/version.hpp.in
               ${CMAKE_CURRENT_BINARY_DIR}/generated/uavrelay/version.hpp @ONLY)

# The shared libraries go into the Python package's lib/ folder of the build
# tree, where the modules find them ($ORIGIN/lib) and the tests too.
set(UAVRELAY_LIB_OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/python/uavrelay/lib)

# ---- core library ---------------------------------------------------------
# One shared library under every module, tool and plug-in, so each function
# of the core has one definition and each process-wide switch one copy.
add_library(uavrelay SHARED
  cpp/src/error.cpp
  cpp/src/runtime.cpp
  cpp/src/io/checksum.cpp
  cpp/src/io/byte_stream.cpp
  cpp/src/io/file.cpp
  cpp/src/io/folder_lock.cpp
  cpp/src/io/run_folder.cpp
  cpp/src/terrain/terrain.cpp
  cpp/src/terrain/terrain_synthetic.cpp
  cpp/src/terrain/terrain_file.cpp
  cpp/src/terrain/raster_writer.cpp
  cpp/src/terrain/raster_backend.cpp
  cpp/src/radio/path_loss.cpp
  cpp/src/radio/diffraction.cpp
  cpp/src/radio/radio.cpp
  cpp/src/radio/profile_walk.cpp
  cpp/src/coverage/coverage.cpp
  cpp/src/pca/pca.cpp
  cpp/src/pca/pca_state.cpp
  cpp/src/pca/map_compressor.cpp
  cpp/src/pca/pca_analysis.cpp
  cpp/src/config/config.cpp
  cpp/src/config/config_yaml.cpp
  cpp/src/config/config_emit.cpp
  cpp/src/config/config_keys.cpp
  cpp/src/config/config_yaml_guard.cpp
  cpp/src/config/yaml_field.cpp
  cpp/src/config/agent_options.cpp
  cpp/src/config/train_options.cpp
  cpp/src/config/config_value.cpp
  cpp/src/config/config_to_value.cpp
  cpp/src/config/value_node.cpp
  cpp/src/env/env.cpp
  cpp/src/env/env_mobility.cpp
  cpp/src/env/env_scenario.cpp
  cpp/src/env/env_terrain_pool.cpp
  cpp/src/env/env_channels.cpp
  cpp/src/env/env_vector.cpp
  cpp/src/env/env_hint.cpp
  cpp/src/env/env_reward.cpp
  cpp/src/env/vector_env.cpp
  cpp/src/env/oracle.cpp
  cpp/src/env/oracle_joint.cpp
  cpp/src/env/baselines.cpp
  cpp/src/replay/sum_tree.cpp
  cpp/src/replay/replay.cpp
  cpp/src/replay/replay_io.cpp
  cpp/src/replay/prioritized_replay.cpp
  cpp/src/replay/memory_estimate.cpp
)
add_library(uavrelay::uavrelay ALIAS uavrelay)
target_include_directories(uavrelay PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# The internal headers of each module (cpp/src/<module>/*.hpp), by module path.
target_include_directories(uavrelay PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
target_link_libraries(uavrelay
  PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE yaml-cpp BLAS::BLAS LAPACK::LAPACK ${CMAKE_DL_LIBS})
# Unversioned file names (libuavrelay.so): the Python package ships the
# files its modules name, and the ABI follows the release (version.hpp).
set_target_properties(uavrelay PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${UAVRELAY_LIB_OUTPUT_DIR})
target_link_libraries(uavrelay PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
# -fno-math-errno: sqrt/log10 inline (the library never reads errno).
# -ffp-contract=off: no fused multiply-adds behind our back, so the scalar
# and AVX2 profile walks (cpp/src/radio/profile_walk.hpp) agree bit for bit.
target_compile_options(uavrelay PRIVATE -Wall -Wextra -Wpedantic -fno-math-errno
                       -ffp-contract=off)
# The AVX2 profile walk, on x86-64 only; chosen at run time by CPU support.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(uavrelay PRIVATE cpp/src/radio/profile_walk_avx2.cpp
                                  cpp/src/coverage/coverage_row_avx2.cpp
                                  cpp/src/coverage/coverage_row_avx512.cpp)
  set_source_files_properties(cpp/src/radio/profile_walk_avx2.cpp cpp/src/coverage/coverage_row_avx2.cpp
                              PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(cpp/src/coverage/coverage_row_avx512.cpp
                              PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-mavx512f")
  target_compile_definitions(uavrelay PRIVATE UAVRELAY_HAVE_AVX2_WALK)
endif()
# Our OpenMP parallelism is explicit (coverage rows); Eigen must not split
# small products across threads (it made a 64 x 64 x k product 20x slower).
target_compile_definitions(uavrelay PUBLIC EIGEN_DONT_PARALLELIZE)

# ---- the GDAL raster plug-in ------------------------------------------------
# libuavrelay_gdal.so implements the core's raster backend
# (terrain/raster_backend.hpp) on GDAL; the core loads it with dlopen from its
# own folder on the first raster call, so nothing that never reads a raster
# loads GDAL (about 280 shared libraries). Only its entry point is exported.
add_library(uavrelay_gdal MODULE
  cpp/src/terrain/gdal_backend.cpp
  cpp/src/terrain/gdal_support.cpp
  cpp/src/terrain/gdal_terrain_reader.cpp
  cpp/src/terrain/gdal_raster_bounds.cpp
  cpp/src/terrain/gdal_raster_writer.cpp
)
target_link_libraries(uavrelay_gdal PRIVATE uavrelay GDAL::GDAL)
target_include_directories(uavrelay_gdal PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
target_compile_options(uavrelay_gdal PRIVATE -Wall -Wextra -Wpedantic)
set_target_properties(uavrelay_gdal PROPERTIES CXX_VISIBILITY_PRESET hidden
  LIBRARY_OUTPUT_DIRECTORY ${UAVRELAY_LIB_OUTPUT_DIR}
  BUILD_WITH_INSTALL_RPATH ON INSTALL_RPATH "$ORIGIN")
# Targets that read rasters depend on it too (tests/cpp, bench, uavrelay_python).
install(TARGETS uavrelay_gdal LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# ---- agents library (LibTorch) ---------------------------------------------
# uavrelay_rl: networks, TD3 / TD3-PCA / E-TD3 (cpp/include/uavrelay/rl/),
# libuavrelay_rl.so on top of libuavrelay.so. Its public headers never
# include LibTorch (pimpl), so Torch is PRIVATE. Each LibTorch translation
# unit takes about a minute to compile: keep them few.
if(UAVRELAY_BUILD_RL)
  find_package(Torch REQUIRED)
  add_library(uavrelay_rl SHARED
    cpp/src/rl/caching_allocator.cpp
    cpp/src/rl/flat_adam.cpp
    cpp/src/rl/networks.cpp
    cpp/src/rl/runtime.cpp
    cpp/src/rl/td3.cpp
    cpp/src/rl/td3_io.cpp
    cpp/src/rl/checkpoint.cpp
    cpp/src/rl/trainer.cpp
    cpp/src/rl/trainer_init.cpp
    cpp/src/rl/trainer_round.cpp
    cpp/src/rl/trainer_progress.cpp
    cpp/src/rl/trained_agent.cpp
  )
  add_library(uavrelay::uavrelay_rl ALIAS uavrelay_rl)
  target_link_libraries(uavrelay_rl PUBLIC uavrelay PRIVATE ${TORCH_LIBRARIES} yaml-cpp)
  # Internal headers of the core (YAML guard, ByteWriter/ByteReader).
  target_include_directories(uavrelay_rl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
  separate_arguments(UAVRELAY_TORCH_CXX_FLAGS UNIX_COMMAND "${TORCH_CXX_FLAGS}")
  target_compile_options(uavrelay_rl PRIVATE ${UAVRELAY_TORCH_CXX_FLAGS}
                         -Wall -Wextra -fno-math-errno)
  set_target_properties(uavrelay_rl PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${UAVRELAY_LIB_OUTPUT_DIR} INSTALL_RPATH "$ORIGIN")
  install(TARGETS uavrelay_rl EXPORT uavrelayRlTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(EXPORT uavrelayRlTargets NAMESPACE uavrelay::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uavrelay)
endif()

# ---- install: CMake package uavrelay::uavrelay ----------------------------
install(TARGETS uavrelay EXPORT uavrelayTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATAROOTDIR}/doc/uavrelay)
install(DIRECTORY cpp/include/uavrelay DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
        FILES_MATCHING PATTERN "*.hpp")
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/uavrelay/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/uavrelay)
install(EXPORT uavrelayTargets NAMESPACE uavrelay::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uavrelay)
configure_package_config_file(cmake/uavrelayConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/uavrelayConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uavrelay)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/uavrelayConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/uavrelayConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/uavrelayConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/uavrelay)

# ---- python module ----------------------------------------------------------
if(UAVRELAY_BUILD_PYTHON)
  find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  # Two modules over the shared libraries, so that `import uavrelay` loads
  # neither LibTorch nor GDAL (bindings/module.cpp): _core (libuavrelay.so,
  # which loads the GDAL plug-in on the first raster call) and _rl (the
  # agents, libuavrelay_rl.so, imported on first use). Both find the
  # libraries in the package's lib/ folder ($ORIGIN/lib), in the build tree
  # as once installed.
  pybind11_add_module(_core
    bindings/module.cpp
    bindings/error.cpp
    bindings/io/file.cpp
    bindings/io/folder_lock.cpp
    bindings/terrain/terrain.cpp
    bindings/radio/radio.cpp
    bindings/coverage/coverage.cpp
    bindings/pca/pca.cpp
    bindings/pca/map_compressor.cpp
    bindings/pca/pca_analysis.cpp
    bindings/config/config.cpp
    bindings/config/agent_options.cpp
    bindings/config/train_options.cpp
    bindings/env/env_info.cpp
    bindings/env/env.cpp
    bindings/env/vector_env.cpp
    bindings/env/oracle.cpp
    bindings/env/baselines.cpp
  )
  target_link_libraries(_core PRIVATE uavrelay)
  target_include_directories(_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bindings)
  set(UAVRELAY_PY_MODULES _core)

  # The agents (training, trained agents) when uavrelay_rl is built; without
  # it `import uavrelay` still works and uavrelay.train raises an error
  # naming UAVRELAY_BUILD_RL. The bindings never include LibTorch headers.
  if(TARGET uavrelay_rl)
    target_compile_definitions(_core PRIVATE UAVRELAY_WITH_RL=1)
    pybind11_add_module(_rl
      bindings/rl/module.cpp
      bindings/rl/checkpoint.cpp
      bindings/rl/trainer.cpp
      bindings/rl/trained_agent.cpp
    )
    target_link_libraries(_rl PRIVATE uavrelay_rl uavrelay)
    target_include_directories(_rl PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/bindings)
    target_compile_definitions(_rl PRIVATE UAVRELAY_WITH_RL=1)
    list(APPEND UAVRELAY_PY_MODULES _rl)
  endif()
  set_target_properties(${UAVRELAY_PY_MODULES} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/python/uavrelay
    BUILD_WITH_INSTALL_RPATH ON INSTALL_RPATH "$ORIGIN/lib")
  # `cmake --build --target uavrelay_python` builds every module and library
  # setup.py copies.
  add_custom_target(uavrelay_python DEPENDS ${UAVRELAY_PY_MODULES} uavrelay_gdal)
endif()

# ---- tests and benchmarks --------------------------------------------------
if(UAVRELAY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
if(UAVRELAY_BUILD_BENCH)
  add_subdirectory(bench)
endif()
