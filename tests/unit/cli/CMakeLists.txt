# The CLI's parts that need no server: the progress bar's line and throttling, and the /ws frame
# reader held to the server's own writer of the header.
add_executable(cli_unit_tests progress_bar_test.cpp viewer_frame_test.cpp)
target_link_libraries(cli_unit_tests PRIVATE dextwin_cli_parts dextwin_server_internals
                      GTest::gtest_main dextwin_warnings)
gtest_discover_tests(cli_unit_tests DISCOVERY_TIMEOUT 60)
