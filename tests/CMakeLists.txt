# Tests mirror the modules: tests/unit/<module>/ for CPU-only unit tests; tests/bench/ for
# Google Benchmark binaries (run by hand, never timed in ctest).
include(GoogleTest)
add_subdirectory(unit)
if(DEXTWIN_BUILD_BENCHMARKS)
  # add_subdirectory(bench)
endif()
