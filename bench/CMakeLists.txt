# Google Benchmark programs (make bench). Not part of make test.
find_package(benchmark REQUIRED)
add_executable(coverage_bench coverage_bench.cpp)
target_link_libraries(coverage_bench PRIVATE uavrelay benchmark::benchmark)
add_executable(env_bench env_bench.cpp)
target_link_libraries(env_bench PRIVATE uavrelay benchmark::benchmark)
