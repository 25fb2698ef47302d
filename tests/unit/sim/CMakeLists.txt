# Unit tests of sim's rooms, CPU only: one executable per room (tests/unit/sim/<room>/), each
# linking the rooms it tests and those its fixtures load scenes with. White-box tests of a room's
# internals link dextwin_sim_<room>_internals.
function(dextwin_sim_test name)
  cmake_parse_arguments(TEST "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${TEST_SOURCES})
  target_link_libraries(${name} PRIVATE ${TEST_LIBS} GTest::gtest_main dextwin_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE DEXTWIN_SCENES_DIR="${PROJECT_SOURCE_DIR}/server/scenes")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "sim")
endfunction()

# Core: number formatting.
dextwin_sim_test(sim_core_tests
  SOURCES core/format_test.cpp
  LIBS dextwin_sim_core)

# Kernel: dexel storage, normal codec, polygons, stock, ray/sweep intersection (white-box, against
# an independent reference), cutting accuracy, stress and determinism, the revolved cut, queries.
dextwin_sim_test(sim_kernel_tests
  SOURCES kernel/dexel_grid_test.cpp kernel/normal_codec_test.cpp kernel/polygon_test.cpp
          kernel/stock_test.cpp kernel/part_sweep_test.cpp kernel/kernel_accuracy_test.cpp
          kernel/queries_test.cpp kernel/revolved_cut_test.cpp
          kernel/span_union_test.cpp kernel/block_rows_test.cpp
  LIBS dextwin_sim_kernel_internals dextwin_sim_scene)

# Surface: dual contouring against exact geometry, chunks and snapshots, levels of detail,
# clusters, topology, measures and export.
dextwin_sim_test(sim_surface_tests
  SOURCES surface/mesh_topology_test.cpp surface/mesh_export_test.cpp surface/sharp_edges_test.cpp
          surface/surface_mesher_test.cpp surface/mesh_accuracy_test.cpp
          surface/mesh_incremental_test.cpp surface/mesh_lod_test.cpp surface/cluster_lod_test.cpp
          surface/dual_contouring_test.cpp surface/removed_volume_test.cpp
          surface/sliver_flip_test.cpp
  LIBS dextwin_sim_surface_internals dextwin_sim_kernel_internals dextwin_sim_scene)

# Micro-topography: vibration inputs, turning and broaching height fields, roughness parameters,
# filters, spectra, patch and profile export.
dextwin_sim_test(sim_topography_tests
  SOURCES topography/broach_topography_test.cpp topography/patch_export_test.cpp
          topography/roughness_test.cpp topography/local_roughness_test.cpp
          topography/turning_topography_test.cpp topography/vibration_test.cpp
  LIBS dextwin_sim_topography dextwin_sim_process)

# Processes: the motion plan, live turning, grinding and broaching scenes end to end, sessions fed
# by samples.
dextwin_sim_test(sim_process_tests
  SOURCES process/motion_plan_test.cpp process/live_turning_test.cpp process/grinding_test.cpp
          process/broaching_scene_test.cpp process/session_test.cpp process/chord_fit_test.cpp
  LIBS dextwin_sim_process dextwin_sim_scene)

# Scene and sample loading: field-naming errors, the wire forms of sample batches and their
# acknowledgements, and bounded fuzzes of the JSON and binary parsers.
dextwin_sim_test(sim_scene_tests
  SOURCES scene/scene_load_test.cpp scene/scene_fuzz_test.cpp scene/sample_load_test.cpp
          scene/sample_fuzz_test.cpp scene/recording_file_test.cpp
  LIBS dextwin_sim_scene dextwin_proto)  # sceneFromProto and samplesFromProto take the message
