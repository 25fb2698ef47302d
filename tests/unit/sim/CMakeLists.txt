# Unit tests of dextwin_sim, CPU only. Three executables so that each can be built alone.
function(dextwin_sim_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE dextwin_sim GTest::gtest_main dextwin_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "sim")
endfunction()

# Kernel: ray/sweep intersection, cutting accuracy, stress and determinism.
dextwin_sim_test(sim_kernel_tests
  part_sweep_test.cpp
  kernel_accuracy_test.cpp)

# Building blocks: dexel storage, normal codec, polygons, stock, motion planning, queries.
dextwin_sim_test(sim_core_tests
  dexel_grid_test.cpp
  normal_codec_test.cpp
  polygon_test.cpp
  stock_test.cpp
  motion_plan_test.cpp
  queries_test.cpp)

# Scene loading: field-naming errors and a bounded fuzz of the JSON parser.
dextwin_sim_test(sim_scene_tests
  scene_load_test.cpp
  scene_fuzz_test.cpp)
target_link_libraries(sim_scene_tests PRIVATE dextwin_proto)  # sceneFromProto takes the message

# Surfaces: dual contouring against exact geometry, chunks and snapshots, levels of detail,
# topology, measures and export.
dextwin_sim_test(sim_mesh_tests
  mesh_topology_test.cpp
  mesh_export_test.cpp
  surface_mesher_test.cpp
  mesh_accuracy_test.cpp
  mesh_incremental_test.cpp
  mesh_lod_test.cpp
  cluster_lod_test.cpp
  dual_contouring_test.cpp)

# Micro-topography: vibration inputs, turning height fields, roughness parameters, filters, spectra,
# patch and profile export.
dextwin_sim_test(sim_topography_tests
  broaching_scene_test.cpp
  live_turning_test.cpp
  broach_topography_test.cpp
  grinding_test.cpp
  patch_export_test.cpp
  revolved_cut_test.cpp
  roughness_test.cpp
  local_roughness_test.cpp
  turning_topography_test.cpp
  vibration_test.cpp)
