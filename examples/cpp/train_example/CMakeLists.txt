# A C++ program that trains an E-TD3 agent with the installed uavrelay_rl
# library (needs LibTorch, found again by the package):
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<uavrelay install prefix>
#   cmake --build build && ./build/train_example [run folder]
cmake_minimum_required(VERSION 3.18)
project(train_example LANGUAGES CXX)
find_package(uavrelay 0.2 REQUIRED COMPONENTS rl)
add_executable(train_example main.cpp)
target_link_libraries(train_example PRIVATE uavrelay::uavrelay_rl)
target_compile_features(train_example PRIVATE cxx_std_17)
