# Google Benchmark binaries: run time together with the error reached, against DESIGN.md's answers.
find_package(benchmark REQUIRED)
add_executable(bench_cut bench_cut.cpp)
target_link_libraries(bench_cut PRIVATE dextwin_sim benchmark::benchmark dextwin_warnings)
target_compile_definitions(bench_cut PRIVATE DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
