add_executable(sim_tests
  part_sweep_test.cpp)
target_link_libraries(sim_tests PRIVATE dextwin_sim GTest::gtest_main dextwin_warnings)
gtest_discover_tests(sim_tests DISCOVERY_TIMEOUT 60)
