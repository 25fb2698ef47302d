# Unit tests of dextwin_render. Unlike the CPU-only suites they need an OpenGL 4.3+ core context
# through EGL — Mesa's llvmpipe is enough, no GPU — and carry the label "render", so GL failures
# point at GL (`ctest -L render` runs only them, `ctest -LE render` skips them).
add_executable(render_tests
  gl_test.cpp
  egl_context_test.cpp
  gl_object_test.cpp
  offscreen_target_test.cpp
  shader_compile_test.cpp)
target_link_libraries(render_tests PRIVATE dextwin_render GTest::gtest_main ${CMAKE_DL_LIBS} dextwin_warnings)

# No LeakSanitizer suppressions are needed: what LSan reported inside Mesa came from its driver
# being unloaded at eglTerminate, which gl_test.h's pinLoadedGlDrivers() prevents (see there).
# Should a real leak inside a driver need one, the driver is then resident and nameable:
# add tests/unit/render/lsan.supp and set ENVIRONMENT "LSAN_OPTIONS=suppressions=..." below.
gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "render")
