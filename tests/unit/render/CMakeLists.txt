# Unit tests of dextwin_render. Unlike the CPU-only suites they need an OpenGL 4.3+ core context
# through EGL — Mesa's llvmpipe is enough, no GPU — and carry the label "render", so GL failures
# point at GL (`ctest -L render` runs only them, `ctest -LE render` skips them). They are
# white-box: they call GL and use render's internals (dextwin_render_internals).
# render_plan_tests needs no context and carries the label "plan" (not matching `-L render` or
# `-LE render`, which are regular expressions): the frame planner, and a translation unit that
# includes every public header and fails to compile if GL or EGL leaks into them.
#
# One executable per area, so that each links only what it tests.

# What every render test shares: the captured logger and the per-test context (gl_test.h).
add_library(render_test_support STATIC gl_test.cpp)
target_include_directories(render_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           ${PROJECT_SOURCE_DIR}/tests/support)
target_link_libraries(render_test_support PUBLIC dextwin_render_internals GTest::gtest
                      PRIVATE dextwin_warnings)

function(dextwin_render_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE render_test_support GTest::gtest_main dextwin_warnings)
  target_compile_definitions(${name} PRIVATE
    DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes"
    DEXTWIN_GOLDEN_DIR="${PROJECT_SOURCE_DIR}/tests/golden")
  # No LeakSanitizer suppressions are needed: what LSan reported inside Mesa came from its driver
  # being unloaded at eglTerminate, which keepGlDriversLoaded() prevents (driver_pin.h).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "render")
endfunction()

# Context, GL objects, targets, compiling; cameras, materials, chunk meshes, the frame renderer.
dextwin_render_test(render_tests
  egl_context_test.cpp
  gl_object_test.cpp
  offscreen_target_test.cpp
  shader_compile_test.cpp
  frame_renderer_test.cpp)
# Shader files, built-in copies, variants, hot reload, parameter introspection.
dextwin_render_test(render_shader_tests shader_library_test.cpp)
# Noise and height-field normals, their filtering.
dextwin_render_test(render_detail_tests surface_detail_test.cpp)
# Environment maps, prefiltering and the DFG table.
dextwin_render_test(render_environment_tests environment_test.cpp)
# Pixel-buffer readback and image encoding.
dextwin_render_test(render_io_tests frame_encode_test.cpp readback_pool_test.cpp)
# Every view of every standard scene against tests/golden/, and drawn forward against deferred
# (simulates the scenes, so it links sim's analyses too; the fixtures are in
# tests/support/render_scene.h).
if(DEXTWIN_PIXEL_TESTS)
  dextwin_render_test(render_golden_tests golden_test.cpp deferred_test.cpp look_test.cpp
                      occlusion_test.cpp)
  target_link_libraries(render_golden_tests PRIVATE dextwin_sim_scene)
endif()

# The frame planner without GL, and the public headers without GL: links dextwin_render only
# (not its internals), so render/src is not on its include path.
add_executable(render_plan_tests frame_plan_test.cpp gl_free_api_test.cpp material_test.cpp
                                 environment_source_test.cpp
                                 parameter_values_test.cpp)
target_link_libraries(render_plan_tests PRIVATE dextwin_render GTest::gtest_main dextwin_warnings)
gtest_discover_tests(render_plan_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "plan")
