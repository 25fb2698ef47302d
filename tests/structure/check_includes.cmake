# Checks the include lines of the production code against the boundaries of ARCHITECTURE.md
# ("The rooms of sim/", "The renderer"). Run as a test (tests/structure/CMakeLists.txt):
#   cmake -DROOT=<source tree> -P check_includes.cmake
# Prints one line per violation, `path:line: #include ...: why`, and fails if there is any.
#
# The rules:
#  1. A sim room includes only its own headers and those of the rooms below it:
#       core: -; kernel: core; surface: core kernel; topography: core kernel;
#       process: core kernel surface topography; scene: all of them.
#  2. sim knows no GL, EGL, sockets, server, renderer or (but for sim/scene/src) protobuf.
#  3. Internals stay in their room: a quoted include that is not "dextwin/..." names a file in
#     the including file's own directory, and public headers (include/) include no internals.
#  4. render knows no protobuf (so not sim/scene either), no sockets; render's public headers
#     (render/include/) include no GL or EGL header (GL lives in render/src/).
#  5. "dextwin/..." includes name headers that exist (a moved header leaves no stale include).
#  6. server knows no GL or EGL and no renderer internals: it renders through render's public API.
# tests/ may include anything (white-box tests link a room's _internals target).
cmake_minimum_required(VERSION 3.25)

if(NOT DEFINED ROOT)
  message(FATAL_ERROR "check_includes.cmake: pass -DROOT=<source tree>")
endif()

set(rooms core kernel surface topography process scene)
set(allowed_core "")
set(allowed_kernel core)
set(allowed_surface core kernel)
set(allowed_topography core kernel)
set(allowed_process core kernel surface topography)
set(allowed_scene core kernel surface topography process)
string(REPLACE ";" " " rooms_text "${rooms}")
foreach(r IN LISTS rooms)
  string(REPLACE ";" " " allowed_text_${r} "${allowed_${r}}")
  if(allowed_text_${r} STREQUAL "")
    set(allowed_text_${r} "nothing else")
  endif()
endforeach()

set(violations "")
macro(violation file line text why)
  file(RELATIVE_PATH rel "${ROOT}" "${file}")
  string(STRIP "${text}" stripped)
  list(APPEND violations "${rel}:${line}: ${stripped}: ${why}")
endmacro()

# Where a "dextwin/..." include resolves: a sim room's, render's or the generated protobuf's.
function(dextwin_header_exists path out)
  set(found FALSE)
  if(path MATCHES "^dextwin/sim/([a-z]+)/")
    if(EXISTS "${ROOT}/sim/${CMAKE_MATCH_1}/include/${path}")
      set(found TRUE)
    endif()
  elseif(path MATCHES "^dextwin/render/")
    if(EXISTS "${ROOT}/render/include/${path}")
      set(found TRUE)
    endif()
  elseif(path MATCHES "^dextwin/server/")
    if(EXISTS "${ROOT}/server/include/${path}")
      set(found TRUE)
    endif()
  elseif(path MATCHES "^dextwin/v1/(.+)\\.pb\\.h$")
    string(REGEX REPLACE "\\.grpc$" "" proto_name "${CMAKE_MATCH_1}")
    if(EXISTS "${ROOT}/proto/dextwin/v1/${proto_name}.proto")
      set(found TRUE)
    endif()
  endif()
  set(${out} ${found} PARENT_SCOPE)
endfunction()

file(GLOB_RECURSE sources LIST_DIRECTORIES false
     "${ROOT}/sim/*.h" "${ROOT}/sim/*.cpp" "${ROOT}/render/*.h" "${ROOT}/render/*.cpp"
     "${ROOT}/client/*.h" "${ROOT}/client/*.cpp" "${ROOT}/server/*.h" "${ROOT}/server/*.cpp")

foreach(file IN LISTS sources)
  file(RELATIVE_PATH rel "${ROOT}" "${file}")
  get_filename_component(dir "${file}" DIRECTORY)
  set(room "")
  if(rel MATCHES "^sim/([a-z]+)/")
    set(room ${CMAKE_MATCH_1})
    if(NOT room IN_LIST rooms)
      violation("${file}" 1 "(file)" "sim/${room}/ is not a room of sim (${rooms_text})")
      continue()
    endif()
  endif()
  set(public FALSE)
  if(rel MATCHES "/include/")
    set(public TRUE)
  endif()

  file(STRINGS "${file}" lines)
  set(line_no 0)
  foreach(line IN LISTS lines)
    math(EXPR line_no "${line_no} + 1")
    if(NOT line MATCHES "^[ \t]*#[ \t]*include[ \t]*([<\"])([^>\"]+)[>\"]")
      continue()
    endif()
    set(quoted FALSE)
    if(CMAKE_MATCH_1 STREQUAL "\"")
      set(quoted TRUE)
    endif()
    set(path "${CMAKE_MATCH_2}")

    # Rule 5: dextwin headers exist where their path says.
    if(quoted AND path MATCHES "^dextwin/")
      dextwin_header_exists("${path}" exists)
      if(NOT exists)
        violation("${file}" ${line_no} "${line}" "no such public header")
      endif()
    endif()

    # Rule 3: internals stay in their directory; public headers include no internals.
    if(quoted AND NOT path MATCHES "^dextwin/")
      if(public)
        violation("${file}" ${line_no} "${line}"
                  "a public header includes an internal header (only dextwin/... headers)")
      elseif(NOT EXISTS "${dir}/${path}")
        violation("${file}" ${line_no} "${line}"
                  "an internal header of another directory (internals stay in their room)")
      endif()
    endif()

    if(rel MATCHES "^sim/")
      # Rule 1: the rooms' order.
      if(path MATCHES "^dextwin/sim/([a-z]+)/")
        set(target_room ${CMAKE_MATCH_1})
        if(NOT target_room STREQUAL room AND NOT target_room IN_LIST allowed_${room})
          violation("${file}" ${line_no} "${line}"
                    "sim/${room} may include only ${room} and: ${allowed_text_${room}}")
        endif()
      endif()
      # Rule 2: what sim must not know.
      if(path MATCHES "^(GL|EGL|GLES[0-9]*|KHR)/" OR path MATCHES "^dextwin/render/")
        violation("${file}" ${line_no} "${line}" "sim knows no GL or renderer")
      endif()
      if(path MATCHES "^(boost/asio|boost/beast|grpc|grpcpp|sys/socket\\.h|netinet/)")
        violation("${file}" ${line_no} "${line}" "sim knows no sockets")
      endif()
      if(path MATCHES "^dextwin/server/")
        violation("${file}" ${line_no} "${line}" "sim knows no server")
      endif()
      if((path MATCHES "^dextwin/v1/" OR path MATCHES "^google/protobuf/")
         AND NOT rel MATCHES "^sim/scene/src/")
        violation("${file}" ${line_no} "${line}" "only sim/scene/src sees protobuf")
      endif()
    endif()

    if(rel MATCHES "^render/")
      # Rule 4.
      if(path MATCHES "^dextwin/v1/" OR path MATCHES "^google/protobuf/"
         OR path MATCHES "^dextwin/sim/scene/")
        violation("${file}" ${line_no} "${line}" "render knows no protobuf (nor sim/scene)")
      endif()
      if(path MATCHES "^(boost/asio|boost/beast|grpc|grpcpp|sys/socket\\.h|netinet/)")
        violation("${file}" ${line_no} "${line}" "render knows no sockets")
      endif()
      if(public AND path MATCHES "^(GL|EGL|GLES[0-9]*|KHR)/")
        violation("${file}" ${line_no} "${line}"
                  "render's public headers include no GL or EGL (GL lives in render/src/)")
      endif()
    endif()

    if(rel MATCHES "^server/")
      # Rule 6.
      if(path MATCHES "^(GL|EGL|GLES[0-9]*|KHR)/" OR path MATCHES "(^|/)(epoxy|glad)/")
        violation("${file}" ${line_no} "${line}"
                  "server knows no GL or EGL (it renders through render's public API)")
      endif()
    endif()
  endforeach()
endforeach()

list(LENGTH sources checked)
list(LENGTH violations count)
if(count GREATER 0)
  foreach(v IN LISTS violations)
    message("${v}")
  endforeach()
  message(FATAL_ERROR "check_includes: ${count} include(s) cross a boundary (${checked} files)")
endif()
message("check_includes: ${checked} files, every include within its boundaries")
