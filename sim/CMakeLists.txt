# dextwin_sim: geometry, tools, the tri-dexel kernel and scenes. Knows no GL, sockets or server
# threads; only scene_load.cpp knows protobuf.
add_library(dextwin_sim STATIC
  src/broach_topography.cpp
  src/broaching_analysis.cpp
  src/chunk_flags.cpp
  src/cluster_lod.cpp
  src/convex_part.cpp
  src/cutter.cpp
  src/dexel_grid.cpp
  src/dual_contouring.cpp
  src/fft.cpp
  src/grid_frame.cpp
  src/grit_field.cpp
  src/math.cpp
  src/mesh_deviation.cpp
  src/mesh_export.cpp
  src/mesh_simplify.cpp
  src/mesh_topology.cpp
  src/interval_arena.cpp
  src/live_turning.cpp
  src/motion_plan.cpp
  src/normal_codec.cpp
  src/page_buffer.cpp
  src/part_distance.cpp
  src/part_sweep.cpp
  src/patch_export.cpp
  src/point_query.cpp
  src/polygon.cpp
  src/qef.cpp
  src/revolved_cut.cpp
  src/revolved_profile.cpp
  src/roughness.cpp
  src/local_roughness.cpp
  src/scene_load.cpp
  src/simulation.cpp
  src/stock.cpp
  src/surface_mesher.cpp
  src/surface_area.cpp
  src/sweep_root_finding.cpp
  src/tool.cpp
  src/tri_dexel.cpp
  src/triangle_mesh.cpp
  src/turning_analysis.cpp
  src/turning_topography.cpp
  src/vibration.cpp
  src/volume.cpp)
target_include_directories(dextwin_sim PUBLIC include)
target_link_libraries(dextwin_sim
  PUBLIC glm::glm
  PRIVATE dextwin_proto TBB::tbb meshoptimizer::meshoptimizer PkgConfig::OpenImageIO
          Boost::headers dextwin_warnings)
