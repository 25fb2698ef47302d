# dextwin: the command-line client: scenes offline in-process (`simulate`), recordings of them
# (`record`) and their replay into a dextwin-server (`replay`, Boost.Beast in server_client.cpp),
# and a live session's snapshot, frames and figures (`snapshot`, `watch`, `figures`).
# The CLI's client of a running server (REST, /ws/ingest, /ws), also used by the integration tests.
add_library(dextwin_server_client STATIC cli/server_client.cpp)
target_include_directories(dextwin_server_client PUBLIC cli)
find_package(OpenSSL REQUIRED)  # Asio's TLS: https:// and wss:// servers
target_link_libraries(dextwin_server_client PUBLIC dextwin_sim_core PRIVATE Boost::headers Boost::json OpenSSL::SSL dextwin_warnings)

# The CLI's parts that need neither a server nor the engine (unit-tested in tests/unit/cli/):
# the terminal progress bar and the reader of /ws frame headers.
add_library(dextwin_cli_parts STATIC cli/progress_bar.cpp cli/viewer_frame.cpp)
target_include_directories(dextwin_cli_parts PUBLIC cli)
target_link_libraries(dextwin_cli_parts PRIVATE dextwin_warnings)

add_executable(dextwin
  cli/main.cpp
  cli/figures_command.cpp
  cli/image_run.cpp
  cli/patch_output.cpp
  cli/record_command.cpp
  cli/replay_command.cpp
  cli/server_args.cpp
  cli/simulate_command.cpp
  cli/snapshot_command.cpp
  cli/view_args.cpp
  cli/watch_command.cpp)
target_link_libraries(dextwin PRIVATE dextwin_server_client dextwin_cli_parts dextwin_sim_scene dextwin_render spdlog::spdlog Boost::headers Boost::json CLI11::CLI11 dextwin_warnings)
