# dextwin_proto: the wire and file schema (dextwin/v1/*.proto), generated C++ messages only.
# dextwin_proto_grpc: the gRPC service Twin (twin.grpc.pb.h/.cc) on top of them.
# Generated code gets no dextwin_warnings.
add_library(dextwin_proto STATIC dextwin/v1/scene.proto dextwin/v1/samples.proto
                                 dextwin/v1/twin.proto)
protobuf_generate(TARGET dextwin_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_include_directories(dextwin_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dextwin_proto PUBLIC protobuf::libprotobuf)
set_target_properties(dextwin_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

add_library(dextwin_proto_grpc STATIC dextwin/v1/twin.proto)
protobuf_generate(TARGET dextwin_proto_grpc LANGUAGE grpc
  GENERATE_EXTENSIONS .grpc.pb.h .grpc.pb.cc
  PLUGIN "protoc-gen-grpc=$<TARGET_FILE:gRPC::grpc_cpp_plugin>"
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dextwin_proto_grpc PUBLIC dextwin_proto gRPC::grpc++)
set_target_properties(dextwin_proto_grpc PROPERTIES POSITION_INDEPENDENT_CODE ON)
