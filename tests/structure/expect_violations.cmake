# Runs check_includes.cmake on fixture/, a tree with one violation of each rule and includes that
# keep the rules, and checks that it fails and reports exactly the violations below: the checker
# itself can fail.
#   cmake -DCHECKER=<check_includes.cmake> -DFIXTURE=<fixture dir> -P expect_violations.cmake
cmake_minimum_required(VERSION 3.25)

set(expected
    "client/cli/main.cpp:1: #include \"dextwin/sim/kernel/missing.h\": no such public header"
    "render/include/dextwin/render/context.h:4: #include <EGL/egl.h>: render's public headers include no GL"
    "render/src/context.cpp:1: #include \"dextwin/v1/scene.pb.h\": render knows no protobuf"
    "server/src/render_call.cpp:1: #include <GL/glcorearb.h>: server knows no GL or EGL"
    "sim/extra/src/room.cpp:1: (file): sim/extra/ is not a room of sim"
    "sim/kernel/include/dextwin/sim/kernel/leak.h:4: #include \"arena.h\": a public header includes an internal header"
    "sim/kernel/include/dextwin/sim/kernel/up.h:4: #include \"dextwin/sim/surface/mesh.h\": sim/kernel may include only kernel and: core"
    "sim/kernel/src/cut.cpp:4: #include \"part.h\": an internal header of another directory"
    "sim/process/src/load.cpp:1: #include \"dextwin/v1/scene.pb.h\": only sim/scene/src sees protobuf"
    "sim/topography/src/draw.cpp:1: #include <GL/gl.h>: sim knows no GL"
    "sim/topography/src/draw.cpp:2: #include <boost/asio.hpp>: sim knows no sockets")

execute_process(COMMAND ${CMAKE_COMMAND} -DROOT=${FIXTURE} -P ${CHECKER}
                RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(text "${out}${err}")
if(result EQUAL 0)
  message(FATAL_ERROR "the checker passed a tree with violations:\n${text}")
endif()
foreach(line IN LISTS expected)
  string(FIND "${text}" "${line}" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "the checker did not report\n  ${line}\nIt printed:\n${text}")
  endif()
endforeach()
list(LENGTH expected n)
if(NOT text MATCHES "check_includes: ${n} include\\(s\\) cross a boundary")
  message(FATAL_ERROR "the checker reported other than the ${n} violations expected:\n${text}")
endif()
message("expect_violations: the checker found the ${n} violations of fixture/ and no others")
