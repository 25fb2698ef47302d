# Tests mirror the modules: tests/unit/<module>/ for unit tests (CPU-only, except render's, which
# need EGL + OpenGL and carry the label "render"), tests/integration/ for whole programs;
# tests/bench/ holds Google Benchmark binaries (run by hand, never timed in ctest);
# tests/structure/ checks the include lines against the boundaries of ARCHITECTURE.md;
# tests/fuzz/ holds the libFuzzer targets (built with clang in the sanitizer configuration).
include(GoogleTest)
add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(structure)
if(DEXTWIN_FUZZ)
  add_subdirectory(fuzz)
endif()
if(DEXTWIN_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
