# The server's parts that need no running server: access tokens.
add_executable(server_unit_tests access_tokens_test.cpp)
target_link_libraries(server_unit_tests PRIVATE dextwin_server_internals GTest::gtest_main
                      dextwin_warnings)
gtest_discover_tests(server_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "server")
