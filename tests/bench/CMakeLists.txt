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
