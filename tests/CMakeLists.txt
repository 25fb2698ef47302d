# Tests mirror the modules: tests/unit/<module>/ for unit tests (CPU-only, except render's, which
# need EGL + OpenGL and carry the label "render"), tests/integration/ for whole programs;
# tests/bench/ holds Google Benchmark binaries (run by hand, never timed in ctest);
# tests/structure/ checks the include lines against the boundaries of ARCHITECTURE.md.
include(GoogleTest)
add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(structure)
if(DEXTWIN_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
