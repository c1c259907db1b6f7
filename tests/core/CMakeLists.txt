add_executable(test_core
  status_test.cpp
  file_io_test.cpp
  mesh_test.cpp
)
target_link_libraries(test_core PRIVATE figurine::core GTest::gtest_main)
gtest_discover_tests(test_core DISCOVERY_TIMEOUT 60)
