# Integration tests: the dextwin CLI run as a program on the standard scenes.
add_executable(cli_tests cli_simulate_test.cpp)
# dextwin_sim_topography: the readers of what --patches writes.
target_link_libraries(cli_tests PRIVATE dextwin_sim_topography GTest::gtest_main Boost::json dextwin_warnings)
target_compile_definitions(cli_tests PRIVATE
  DEXTWIN_CLI="$<TARGET_FILE:dextwin>"
  DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
add_dependencies(cli_tests dextwin)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "integration")
