# The C++ benchmark programs of make bench (bench/cpp/, Google Benchmark). Not
# part of make test.
find_package(benchmark REQUIRED)
add_executable(coverage_bench cpp/coverage_bench.cpp)
target_link_libraries(coverage_bench PRIVATE uavrelay benchmark::benchmark)
add_executable(env_bench cpp/env_bench.cpp)
target_link_libraries(env_bench PRIVATE uavrelay benchmark::benchmark)
# One E-TD3 update (LibTorch agents), against
# bench/references/etd3_update_torch.py.
if(TARGET uavrelay_rl)
  add_executable(etd3_update_bench cpp/etd3_update_bench.cpp)
  target_link_libraries(etd3_update_bench PRIVATE uavrelay_rl benchmark::benchmark BLAS::BLAS)
  # What the trainer builds (shapes, parameter count, schedule), for the
  # same-work check of bench/parts/train_loop.py.
  add_executable(train_loop_bench cpp/train_loop_bench.cpp)
  target_link_libraries(train_loop_bench PRIVATE uavrelay_rl)
  # The same update with LibTorch autograd and torch::optim::Adam (A / B of
  # the hand-written backward passes); the one bench program with torch,
  # built by make bench only.
  add_executable(update_ab_bench EXCLUDE_FROM_ALL cpp/update_ab_bench.cpp)
  target_link_libraries(update_ab_bench PRIVATE uavrelay_rl ${TORCH_LIBRARIES})
  # The torch::nn reference network it shares with tests/cpp/rl/networks_test.cpp.
  target_include_directories(update_ab_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/cpp)
  separate_arguments(UAVRELAY_TORCH_BENCH_FLAGS UNIX_COMMAND "${TORCH_CXX_FLAGS}")
  target_compile_options(update_ab_bench PRIVATE ${UAVRELAY_TORCH_BENCH_FLAGS})
endif()
# Everything `make bench` runs.
add_custom_target(bench_programs DEPENDS coverage_bench env_bench)
if(TARGET uavrelay_rl)
  add_dependencies(bench_programs etd3_update_bench train_loop_bench update_ab_bench)
endif()
