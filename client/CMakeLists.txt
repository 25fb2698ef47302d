# dextwin: the command-line client. For now it runs scenes offline in-process (`simulate`).
add_executable(dextwin
  cli/main.cpp
  cli/image_run.cpp
  cli/patch_output.cpp
  cli/simulate_command.cpp)
target_link_libraries(dextwin PRIVATE dextwin_sim_scene dextwin_render spdlog::spdlog Boost::json CLI11::CLI11 dextwin_warnings)
