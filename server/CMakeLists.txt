# dextwin_server: the live service — sessions and their writers, the renderer that owns the EGL
# context, HTTP/WebSockets (Boost.Beast, only in http_server.cpp: its translation units are heavy),
# the gRPC service dextwin.v1.Twin (gRPC only in grpc_service.cpp) and the embedded demo;
# dextwin-server: the binary. Knows no GL details (render's public API).

# The browser page and the demo's scene, compiled in.
set(dextwin_server_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/server_assets.cpp)
add_custom_command(
  OUTPUT ${dextwin_server_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${dextwin_server_assets_cpp}
          -DINDEX=${CMAKE_CURRENT_SOURCE_DIR}/web/index.html
          -DDEMO_SCENE=${CMAKE_CURRENT_SOURCE_DIR}/scenes/pocket.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/web/index.html ${CMAKE_CURRENT_SOURCE_DIR}/scenes/pocket.json
          ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the browser page and the demo scene into dextwin_server"
  VERBATIM)

find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # Asio's TLS (HTTPS, WSS); gRPC brings its own

add_library(dextwin_server STATIC
  src/access_tokens.cpp
  src/data_directory.cpp
  src/demo.cpp
  src/frame_header.cpp
  src/grpc_service.cpp
  src/http_server.cpp
  src/journal.cpp
  src/material_settings.cpp
  src/metrics.cpp
  src/render_service.cpp
  src/server.cpp
  src/session_host.cpp
  src/session_registry.cpp
  src/tls_files.cpp
  src/view.cpp
  ${dextwin_server_assets_cpp})
target_include_directories(dextwin_server PUBLIC include PRIVATE src)
target_link_libraries(dextwin_server
  PUBLIC dextwin_sim_core spdlog::spdlog
  PRIVATE dextwin_sim_scene dextwin_render dextwin_proto_grpc Boost::headers Boost::json
          OpenSSL::SSL Threads::Threads dextwin_warnings)
# Beast's error codes need no separate library with Boost 1.81 (header-only system).

# Tests reach the internals (frame header, view parsing) through this.
add_library(dextwin_server_internals INTERFACE)
target_include_directories(dextwin_server_internals INTERFACE src)
target_link_libraries(dextwin_server_internals INTERFACE dextwin_server dextwin_sim_scene
                      dextwin_render Boost::headers Boost::json)

add_executable(dextwin-server src/main.cpp)
target_link_libraries(dextwin-server PRIVATE dextwin_server CLI11::CLI11 dextwin_warnings)
