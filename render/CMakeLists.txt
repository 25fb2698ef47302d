# dextwin_render: headless EGL contexts, GL object ownership, offscreen targets, shader compiling.
# Knows no sockets or protobuf. GL entry points come straight from glvnd's libOpenGL (no loader).
add_library(dextwin_render STATIC
  src/egl_context.cpp
  src/offscreen_target.cpp
  src/shader_compile.cpp)
target_include_directories(dextwin_render PUBLIC include)
# EGL_NO_X11: the EGL headers must not pull in Xlib (and its macros) on any vendor's headers.
target_compile_definitions(dextwin_render PUBLIC GL_GLEXT_PROTOTYPES PRIVATE EGL_NO_X11)
target_link_libraries(dextwin_render
  PUBLIC dextwin_sim OpenGL::OpenGL spdlog::spdlog
  PRIVATE OpenGL::EGL dextwin_warnings)
