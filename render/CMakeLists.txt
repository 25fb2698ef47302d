# dextwin_render: headless EGL contexts, GL object ownership, offscreen targets, shader programs
# (files, built-in copies, variants, hot reload), materials, cameras, chunk meshes on the GPU,
# frame readback and encoding. Knows no sockets or protobuf. GL entry points come straight from
# glvnd's libOpenGL (no loader).

# shaders/ compiled in as the fallback copy (builtin_shaders.h), regenerated when a file changes.
file(GLOB_RECURSE dextwin_shader_files CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/shaders/*.glsl ${PROJECT_SOURCE_DIR}/shaders/*.vert
     ${PROJECT_SOURCE_DIR}/shaders/*.frag ${PROJECT_SOURCE_DIR}/shaders/*.geom
     ${PROJECT_SOURCE_DIR}/shaders/*.comp)
set(dextwin_builtin_shaders_cpp ${CMAKE_CURRENT_BINARY_DIR}/builtin_shaders.cpp)
add_custom_command(
  OUTPUT ${dextwin_builtin_shaders_cpp}
  COMMAND ${CMAKE_COMMAND} -DSHADER_DIR=${PROJECT_SOURCE_DIR}/shaders
          "-DSOURCES=${dextwin_shader_files}" -DOUTPUT=${dextwin_builtin_shaders_cpp}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${dextwin_shader_files} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding shaders/ into dextwin_render"
  VERBATIM)

add_library(dextwin_render STATIC
  src/egl_context.cpp
  src/driver_pin.cpp
  src/offscreen_target.cpp
  src/shader_compile.cpp
  src/shader_library.cpp
  src/height_texture.cpp
  src/frame_encode.cpp
  src/readback_pool.cpp
  src/environment.cpp
  src/environment_source.cpp
  src/environment_lights.cpp
  src/environment_sources.cpp
  src/camera.cpp
  src/material.cpp
  src/parameter_schema.cpp
  src/parameter_values.cpp
  src/lod_select.cpp
  src/chunk_buffers.cpp
  src/gbuffer.cpp
  src/frame_settings.cpp
  src/frame_plan.cpp
  src/frame_passes.cpp
  src/frame_renderer.cpp
  src/legend_ranges.cpp
  src/scene_resources.cpp
  ${dextwin_builtin_shaders_cpp})
# Public headers (include/) are free of GL and EGL, so a client (the server, the CLI) sees none;
# the GL internals (gl.h, gl_object.h, the GL owners) live in src/ and are included by bare name.
# GL is linked privately: a static library still hands libOpenGL to whatever links it, but not
# the headers. gl.h defines GL_GLEXT_PROTOTYPES itself.
target_include_directories(dextwin_render PUBLIC include)
# EGL_NO_X11: the EGL headers must not pull in Xlib (and its macros) on any vendor's headers.
# DEXTWIN_SHADER_DIR: the source tree's shaders/ (ShaderLibrary::sourceTreeDirectory()), which
# the CLI and tests use when no directory is configured and it exists.
target_compile_definitions(dextwin_render PRIVATE EGL_NO_X11
                           DEXTWIN_SHADER_DIR="${PROJECT_SOURCE_DIR}/shaders")
target_link_libraries(dextwin_render
  PUBLIC dextwin_sim_process spdlog::spdlog
  PRIVATE OpenGL::OpenGL OpenGL::EGL PkgConfig::OpenImageIO ${CMAKE_DL_LIBS} dextwin_warnings)

# White-box tests and benchmarks that call GL or use render's internals (gl.h, gl_object.h,
# shader_compile.h, chunk_buffers.h, ...) link this: render's src/ as an include directory, and
# OpenGL for the GL calls of their own.
add_library(dextwin_render_internals INTERFACE)
target_include_directories(dextwin_render_internals INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(dextwin_render_internals INTERFACE dextwin_render OpenGL::OpenGL)
