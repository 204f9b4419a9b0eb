# GoogleTest suite, one file per core module (mirrors cpp/include/uavrelay/).
find_package(GTest REQUIRED)
find_package(GDAL CONFIG REQUIRED)
include(GoogleTest)

set(UAVRELAY_CORE_TESTS
  knife_edge_test
  path_loss_test
  diffraction_test
  radio_test
  terrain_test
  terrain_file_test
  terrain_file_forest_test
  raster_writer_test
  coverage_test
  pca_test
  map_compressor_test
  pca_analysis_test
  config_test
  env_test
  env_reward_test
  vector_env_test
  oracle_test
)
foreach(name ${UAVRELAY_CORE_TESTS})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE uavrelay GTest::gtest GTest::gtest_main GDAL::GDAL)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()
