# Integration tests: the dextwin CLI and dextwin-server run as programs on the standard scenes.
add_executable(cli_tests cli_simulate_test.cpp)
# dextwin_sim_topography: the readers of what --patches writes.
target_link_libraries(cli_tests PRIVATE dextwin_sim_topography GTest::gtest_main Boost::json dextwin_warnings)
target_compile_definitions(cli_tests PRIVATE
  DEXTWIN_CLI="$<TARGET_FILE:dextwin>"
  DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
add_dependencies(cli_tests dextwin)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "integration")

# dextwin-server as a program over HTTP and WebSockets, fed by `dextwin record` and `replay`.
add_executable(server_http_tests server_http_test.cpp)
target_include_directories(server_http_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(server_http_tests PRIVATE dextwin_server_client dextwin_server_internals
                      dextwin_sim_scene GTest::gtest_main Boost::json dextwin_warnings)
target_compile_definitions(server_http_tests PRIVATE
  DEXTWIN_SERVER="$<TARGET_FILE:dextwin-server>"
  DEXTWIN_CLI="$<TARGET_FILE:dextwin>"
  DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
add_dependencies(server_http_tests dextwin-server dextwin)
gtest_discover_tests(server_http_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "integration;server" TIMEOUT 300)

# The gRPC service dextwin.v1.Twin of the real dextwin-server, started by
# tests/support/server_process.h on ports it picks.
add_executable(server_grpc_tests server_grpc_test.cpp)
target_link_libraries(server_grpc_tests PRIVATE GTest::gtest_main dextwin_proto_grpc
                      dextwin_sim_scene dextwin_sim_process dextwin_warnings)
target_compile_definitions(server_grpc_tests PRIVATE
  DEXTWIN_SERVER="$<TARGET_FILE:dextwin-server>"
  DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
add_dependencies(server_grpc_tests dextwin-server)
gtest_discover_tests(server_grpc_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "integration")

# --tls-cert/--tls-key: HTTPS, WSS and gRPC over TLS, and each refusal (certificates by openssl).
add_executable(server_tls_tests server_tls_test.cpp)
target_include_directories(server_tls_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(server_tls_tests PRIVATE dextwin_server_client dextwin_server_internals
                      dextwin_proto_grpc dextwin_sim_scene dextwin_sim_process GTest::gtest_main
                      Boost::json dextwin_warnings)
target_compile_definitions(server_tls_tests PRIVATE
  DEXTWIN_SERVER="$<TARGET_FILE:dextwin-server>"
  DEXTWIN_CLI="$<TARGET_FILE:dextwin>"
  DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
add_dependencies(server_tls_tests dextwin-server dextwin)
gtest_discover_tests(server_tls_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "integration;server" TIMEOUT 300)

# --data: the journal through restarts, kill -9 while streaming, a damaged tail, a full disk;
# every standard recording replayed at two speeds and recovered.
add_executable(server_journal_tests server_journal_test.cpp)
target_include_directories(server_journal_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(server_journal_tests PRIVATE dextwin_server_client dextwin_sim_scene
                      dextwin_sim_process GTest::gtest_main Boost::json dextwin_warnings)
target_compile_definitions(server_journal_tests PRIVATE
  DEXTWIN_SERVER="$<TARGET_FILE:dextwin-server>"
  DEXTWIN_CLI="$<TARGET_FILE:dextwin>"
  DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
add_dependencies(server_journal_tests dextwin-server dextwin)
gtest_discover_tests(server_journal_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "integration;server" TIMEOUT 900)

# `dextwin snapshot`, `watch` and `figures` (and every subcommand's --help, exit codes and
# progress bar) run as programs against the real dextwin-server fed by `dextwin replay`.
add_executable(cli_server_tests cli_server_test.cpp)
target_include_directories(cli_server_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(cli_server_tests PRIVATE dextwin_server_client PkgConfig::OpenImageIO
                      GTest::gtest_main Boost::json dextwin_warnings)
target_compile_definitions(cli_server_tests PRIVATE
  DEXTWIN_SERVER="$<TARGET_FILE:dextwin-server>"
  DEXTWIN_CLI="$<TARGET_FILE:dextwin>"
  DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
add_dependencies(cli_server_tests dextwin-server dextwin)
gtest_discover_tests(cli_server_tests DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS "integration;server" TIMEOUT 600)
