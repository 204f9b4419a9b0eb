# GoogleTest suite: one folder per module, mirroring cpp/include/uavrelay/.
find_package(GTest REQUIRED)
find_package(GDAL CONFIG REQUIRED)
include(GoogleTest)

set(UAVRELAY_CORE_TESTS
  runtime_test
  io/file_test
  io/folder_lock_test
  io/run_folder_test
  radio/knife_edge_test
  radio/path_loss_test
  radio/diffraction_test
  radio/radio_test
  terrain/terrain_test
  terrain/terrain_file_test
  terrain/terrain_file_forest_test
  terrain/raster_writer_test
  terrain/raster_backend_test
  terrain/terrain_bad_input_test
  coverage/coverage_test
  coverage/simd_test
  coverage/coverage_bad_input_test
  pca/pca_test
  pca/map_compressor_test
  pca/pca_analysis_test
  pca/pca_bad_input_test
  config/config_test
  config/config_messages_test
  config/yaml_field_test
  config/agent_options_test
  config/train_options_test
  config/config_bad_input_test
  config/config_value_test
  env/env_test
  env/env_reward_test
  env/vector_env_test
  env/concurrency_stress_test
  env/oracle_test
  env/baselines_test
  env/env_bad_input_test
  env/env_scenario_test
  env/env_channels_test
  env/env_vector_test
  env/env_hint_test
  env/env_dem_pool_test
  env/env_mobility_test
  env/oracle_joint_test
  env/env_action_test
  config/config_scenario_test
  replay/sum_tree_test
  replay/replay_test
  replay/prioritized_replay_test
  replay/replay_env_test
  replay/memory_estimate_test
)
foreach(path ${UAVRELAY_CORE_TESTS})
  get_filename_component(name ${path} NAME)  # replay/replay_test -> replay_test
  add_executable(${name} ${path}.cpp)
  target_link_libraries(${name} PRIVATE uavrelay GTest::gtest GTest::gtest_main GDAL::GDAL)
  # Tests may use the internal headers (ByteWriter/ByteReader) of cpp/src.
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src
                             ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE UAVRELAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()
# The core loads the GDAL raster plug-in (libuavrelay_gdal.so) beside it.
foreach(path ${UAVRELAY_CORE_TESTS})
  get_filename_component(name ${path} NAME)
  add_dependencies(${name} uavrelay_gdal)
endforeach()

# The agents (uavrelay_rl, LibTorch). networks_test is the one test that
# includes LibTorch (autograd reference), caching_allocator_test includes
# c10's allocator headers; the others use the public API or torch-free
# internals (flat_adam_test).
if(TARGET uavrelay_rl)
  foreach(name td3_update_test td3_io_test td3_runtime_test networks_test flat_adam_test
               caching_allocator_test checkpoint_test trainer_test trained_agent_test
               concurrent_training_test map_channels_test trainer_vector_test)
    add_executable(${name} rl/${name}.cpp)
    target_link_libraries(${name} PRIVATE uavrelay_rl GTest::gtest GTest::gtest_main)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src
                               ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(${name} PRIVATE UAVRELAY_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endforeach()
  target_link_libraries(networks_test PRIVATE ${TORCH_LIBRARIES})
  target_link_libraries(caching_allocator_test PRIVATE ${TORCH_LIBRARIES})
  target_include_directories(networks_test PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
  separate_arguments(UAVRELAY_TORCH_TEST_FLAGS UNIX_COMMAND "${TORCH_CXX_FLAGS}")
  target_compile_options(networks_test PRIVATE ${UAVRELAY_TORCH_TEST_FLAGS})
endif()

# The fuzz harnesses (tests/fuzz/) without libFuzzer: each replays its seed
# corpus and the inputs that once crashed a loader (tests/fuzz/corpus/).
# Small core-only programs; checkpoint.cpp includes no LibTorch header, so
# the checkpoint harness compiles it in instead of linking uavrelay_rl.
set(UAVRELAY_FUZZ_DIR ${PROJECT_SOURCE_DIR}/tests/fuzz)
foreach(h fuzz_config fuzz_terrain_file fuzz_pca_state fuzz_checkpoint)
  add_executable(${h}_replay ${UAVRELAY_FUZZ_DIR}/${h}.cpp ${UAVRELAY_FUZZ_DIR}/replay_main.cpp)
  target_link_libraries(${h}_replay PRIVATE uavrelay GDAL::GDAL)
  target_include_directories(${h}_replay PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src ${UAVRELAY_FUZZ_DIR})
  add_test(NAME ${h}_corpus COMMAND ${h}_replay ${UAVRELAY_FUZZ_DIR}/corpus/${h})
  add_dependencies(${h}_replay uavrelay_gdal)
endforeach()
target_sources(fuzz_checkpoint_replay PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src/rl/checkpoint.cpp)
if(TARGET uavrelay_rl)
  add_executable(fuzz_agent_state_replay ${UAVRELAY_FUZZ_DIR}/fuzz_agent_state.cpp
                 ${UAVRELAY_FUZZ_DIR}/replay_main.cpp)
  target_link_libraries(fuzz_agent_state_replay PRIVATE uavrelay_rl)
  target_include_directories(fuzz_agent_state_replay PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src
                             ${UAVRELAY_FUZZ_DIR})
  add_test(NAME fuzz_agent_state_corpus COMMAND fuzz_agent_state_replay
           ${UAVRELAY_FUZZ_DIR}/corpus/fuzz_agent_state)
endif()

# Without the agents (UAVRELAY_BUILD_RL=OFF) the
# checkpoint container still gets its test: checkpoint.cpp needs no LibTorch.
if(NOT TARGET uavrelay_rl)
  add_executable(checkpoint_test rl/checkpoint_test.cpp ${PROJECT_SOURCE_DIR}/cpp/src/rl/checkpoint.cpp)
  target_link_libraries(checkpoint_test PRIVATE uavrelay GTest::gtest GTest::gtest_main)
  target_include_directories(checkpoint_test PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src
                             ${CMAKE_CURRENT_SOURCE_DIR})
  gtest_discover_tests(checkpoint_test DISCOVERY_TIMEOUT 60)
endif()
