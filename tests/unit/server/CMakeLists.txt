# The server's parts that need no running server: access tokens, the journal and its data
# directory, material settings, a viewer's messages.
add_executable(server_unit_tests access_tokens_test.cpp journal_test.cpp
                                 material_settings_test.cpp surface_data_test.cpp view_test.cpp)
target_link_libraries(server_unit_tests PRIVATE dextwin_server_internals GTest::gtest_main
                      dextwin_warnings)
target_compile_definitions(server_unit_tests PRIVATE
  DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
gtest_discover_tests(server_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "server")
