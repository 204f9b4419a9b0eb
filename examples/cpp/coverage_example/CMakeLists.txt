# A C++ program that links the installed uavrelay library:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<uavrelay install prefix>
#   cmake --build build && ./build/coverage_example
cmake_minimum_required(VERSION 3.18)
project(coverage_example LANGUAGES CXX)
find_package(uavrelay 0.2 REQUIRED)
add_executable(coverage_example main.cpp)
target_link_libraries(coverage_example PRIVATE uavrelay::uavrelay)
target_compile_features(coverage_example PRIVATE cxx_std_17)
