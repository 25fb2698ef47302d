# Tests mirror the modules: tests/unit/<module>/ for unit tests (CPU-only, except render's, which
# need EGL + OpenGL and carry the label "render"), tests/integration/ for whole programs;
# tests/bench/ holds Google Benchmark binaries (run by hand, never timed in ctest);
# tests/structure/ checks the include lines against the boundaries of ARCHITECTURE.md;
# tests/fuzz/ holds the libFuzzer targets (built with clang in the sanitizer configuration);
# tests/e2e/ the browser monitor's end-to-end tests (Node.js, playwright-core, Debian's chromium).
include(GoogleTest)
add_subdirectory(unit)
add_subdirectory(integration)
add_subdirectory(structure)
if(DEXTWIN_E2E_TESTS)
  add_subdirectory(e2e)
endif()
if(DEXTWIN_FUZZ)
  add_subdirectory(fuzz)
endif()
if(DEXTWIN_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
