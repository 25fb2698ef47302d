cmake_minimum_required(VERSION 3.25)
project(dextwin VERSION 0.1.0 LANGUAGES CXX)

# dextwin: digital-twin render service for machining. See ARCHITECTURE.md for the map.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# Off by default, so that a packager's compiler (or a new -O level) warning does not break a
# build; the presets and CI turn it on.
option(DEXTWIN_WERROR "Treat compiler warnings as errors" OFF)
option(DEXTWIN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DEXTWIN_BUILD_TESTS "Build the unit and integration tests" ON)
option(DEXTWIN_BUILD_BENCHMARKS "Build the Google Benchmark binaries under tests/bench" ON)
option(DEXTWIN_E2E_TESTS "The browser monitor's end-to-end tests (Node.js and chromium)" ON)
# The pixel tests (golden images, forward against deferred, the looks, ambient occlusion and the
# backdrop) compare frames; the sanitizer configuration leaves them out (the render code they run
# is the one render_tests and the server's tests run there too), which keeps CI in its budget.
option(DEXTWIN_PIXEL_TESTS "Build the render tests that compare frames (render_golden_tests)" ON)

# Warnings for our own targets only (generated protobuf code gets a lighter set).
add_library(dextwin_warnings INTERFACE)
target_compile_options(dextwin_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Woverloaded-virtual -Wimplicit-fallthrough
  $<$<BOOL:${DEXTWIN_WERROR}>:-Werror>)

if(DEXTWIN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC 12 reports maybe-uninitialized false positives through std::variant under the
    # sanitizers' instrumentation; the release build keeps the warning.
    add_compile_options(-Wno-maybe-uninitialized)
  elseif(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    # libFuzzer's coverage in every library, so that the fuzz targets (tests/fuzz/) see inside
    # them; only the fuzz targets link the fuzzer's main. Without UBSan's vptr check: it probes
    # the object's memory through a pipe, so with every file descriptor in use (what the abuse
    # test does to the server) it reports any virtual call (Boost.System's error categories
    # first) as one on an invalid vptr.
    add_compile_options(-fsanitize=fuzzer-no-link -fno-sanitize=vptr)
    add_link_options(-fno-sanitize=vptr)
    set(DEXTWIN_FUZZ ON)
  endif()
endif()

# GLM vectors start at zero, never indeterminate.
add_compile_definitions(GLM_FORCE_CTOR_INIT)

find_package(Protobuf REQUIRED)
# gRPC's config checks for every /usr/bin/grpc_*_plugin: needs protobuf-compiler-grpc.
find_package(gRPC CONFIG REQUIRED)
find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(Boost 1.81 REQUIRED COMPONENTS json)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(meshoptimizer REQUIRED)
# OpenImageIO through pkg-config: Debian 12's CMake config wants openimageio-tools and a missing
# /usr/include/opencv4 (../shared/BUILD-NOTES.md).
find_package(PkgConfig REQUIRED)
pkg_check_modules(OpenImageIO REQUIRED IMPORTED_TARGET OpenImageIO)
# Headless rendering: glvnd's libOpenGL + libEGL (OpenGL::OpenGL, OpenGL::EGL), no GLX.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)

add_subdirectory(proto)
add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(server)
add_subdirectory(client)

if(DEXTWIN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
