# Google Benchmark binaries: run time together with the error reached, against DESIGN.md's answers.
find_package(benchmark REQUIRED)
add_executable(bench_cut bench_cut.cpp)
target_link_libraries(bench_cut PRIVATE dextwin_sim_scene benchmark::benchmark dextwin_warnings)
target_compile_definitions(bench_cut PRIVATE DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
target_include_directories(bench_cut PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

add_executable(bench_mesh bench_mesh.cpp)
target_link_libraries(bench_mesh PRIVATE dextwin_sim_scene benchmark::benchmark dextwin_warnings)
target_compile_definitions(bench_mesh PRIVATE DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
target_include_directories(bench_mesh PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

add_executable(bench_topography bench_topography.cpp)
target_link_libraries(bench_topography PRIVATE dextwin_sim_scene benchmark::benchmark dextwin_warnings)
target_include_directories(bench_topography PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(bench_topography PRIVATE DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")

add_executable(bench_render_io bench_render_io.cpp)
target_link_libraries(bench_render_io PRIVATE dextwin_render_internals benchmark::benchmark dextwin_warnings)
target_include_directories(bench_render_io PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE dextwin_render_internals dextwin_sim_scene benchmark::benchmark dextwin_warnings)
target_include_directories(bench_render PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(bench_render PRIVATE DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")

add_executable(bench_session bench_session.cpp)
target_link_libraries(bench_session PRIVATE dextwin_sim_scene benchmark::benchmark dextwin_warnings)
target_include_directories(bench_session PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(bench_session PRIVATE DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")

# The service from outside: a real dextwin-server, producers over /ws/ingest and gRPC, viewers.
add_executable(bench_service bench_service.cpp)
target_link_libraries(bench_service PRIVATE dextwin_server_client dextwin_server_internals
                      dextwin_sim_scene dextwin_proto_grpc Boost::json dextwin_warnings)
target_include_directories(bench_service PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(bench_service PRIVATE
  DEXTWIN_SERVER="$<TARGET_FILE:dextwin-server>"
  DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
add_dependencies(bench_service dextwin-server)

# Durability: acknowledgement latency and ingest with and without sync (a real dextwin-server with
# --data), and recovery of a 10-minute pocket journal through the server's registry.
add_executable(bench_journal bench_journal.cpp)
target_link_libraries(bench_journal PRIVATE dextwin_server_client dextwin_server_internals
                      dextwin_sim_scene benchmark::benchmark Boost::json dextwin_warnings)
target_include_directories(bench_journal PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
target_compile_definitions(bench_journal PRIVATE
  DEXTWIN_SERVER="$<TARGET_FILE:dextwin-server>"
  DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
add_dependencies(bench_journal dextwin-server)
