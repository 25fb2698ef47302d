# dextwin_server: the live service — sessions and their writers, the renderer that owns the EGL
# context, HTTP/WebSockets (Boost.Beast, only in http_server.cpp: its translation units are heavy),
# the gRPC service dextwin.v1.Twin (gRPC only in grpc_service.cpp) and the embedded demo;
# dextwin-server: the binary. Knows no GL details (render's public API).

# The browser monitor (client/web, and the npm packages it uses: installed at build time from
# its package-lock.json, never fetched at run time) and the demo's scene, compiled in.
set(web_dir ${PROJECT_SOURCE_DIR}/client/web)
set(web_npm_dir ${CMAKE_CURRENT_BINARY_DIR}/web-npm)
set(web_vendor_files
    ${web_npm_dir}/node_modules/uplot/dist/uPlot.iife.min.js
    ${web_npm_dir}/node_modules/uplot/dist/uPlot.min.css
    ${web_npm_dir}/node_modules/uplot/LICENSE)
find_program(DEXTWIN_NPM npm REQUIRED DOC "npm, which installs the browser monitor's packages")
add_custom_command(
  OUTPUT ${web_vendor_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${web_npm_dir}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${web_dir}/package.json ${web_dir}/package-lock.json
          ${web_npm_dir}
  COMMAND ${CMAKE_COMMAND} -DNPM=${DEXTWIN_NPM} -DDIR=${web_npm_dir} -DARGS=--omit=dev
          -P ${PROJECT_SOURCE_DIR}/cmake/npm_ci.cmake
  # npm keeps the packages' own file times; the outputs must be newer than the lock file
  COMMAND ${CMAKE_COMMAND} -E touch ${web_vendor_files}
  DEPENDS ${web_dir}/package.json ${web_dir}/package-lock.json ${PROJECT_SOURCE_DIR}/cmake/npm_ci.cmake
  COMMENT "Installing the browser monitor's npm packages (npm ci)"
  VERBATIM)
file(GLOB web_files CONFIGURE_DEPENDS ${web_dir}/*.html ${web_dir}/*.js ${web_dir}/*.css)
set(web_manifest "")
foreach(file IN LISTS web_files)
  get_filename_component(name ${file} NAME)
  if(name STREQUAL "index.html")
    string(APPEND web_manifest "/ ${file}\n")
  else()
    string(APPEND web_manifest "/${name} ${file}\n")
  endif()
endforeach()
foreach(file IN LISTS web_vendor_files)
  get_filename_component(name ${file} NAME)
  if(name STREQUAL "LICENSE")
    set(name "uPlot.LICENSE.txt")
  endif()
  string(APPEND web_manifest "/vendor/${name} ${file}\n")
endforeach()
set(web_manifest_file ${CMAKE_CURRENT_BINARY_DIR}/web_assets.txt)
file(CONFIGURE OUTPUT ${web_manifest_file} CONTENT "${web_manifest}")
set(dextwin_server_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/server_assets.cpp)
add_custom_command(
  OUTPUT ${dextwin_server_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${dextwin_server_assets_cpp} -DMANIFEST=${web_manifest_file}
          -DDEMO_SCENE=${CMAKE_CURRENT_SOURCE_DIR}/scenes/pocket.json
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${web_files} ${web_vendor_files} ${web_manifest_file}
          ${CMAKE_CURRENT_SOURCE_DIR}/scenes/pocket.json
          ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the browser monitor and the demo scene into dextwin_server"
  VERBATIM)

find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # Asio's TLS (HTTPS, WSS); gRPC brings its own

add_library(dextwin_server STATIC
  src/access_tokens.cpp
  src/assets.cpp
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
  src/surface_data.cpp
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
