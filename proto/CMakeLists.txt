# dextwin_proto: the wire and file schema (dextwin/v1/*.proto), generated C++ only.
add_library(dextwin_proto STATIC dextwin/v1/scene.proto)
protobuf_generate(TARGET dextwin_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(dextwin_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dextwin_proto PUBLIC protobuf::libprotobuf)
set_target_properties(dextwin_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
