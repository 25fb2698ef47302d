# sim: the engine, in rooms by responsibility (ARCHITECTURE.md, "The rooms of sim/"). Each room is
# a static library with its public headers under <room>/include/dextwin/sim/<room>/ and its
# internals under <room>/src/ (included by the room's own sources, and by white-box tests through
# dextwin_sim_<room>_internals). Dependencies point one way:
#
#   core <- kernel <- surface
#             ^  ^
#             |  topography
#             |  ^
#           process (on kernel, surface, topography) <- scene (the only room that sees protobuf)
#
# No room knows GL, sockets or the server's threads. tests/structure checks the include lines.

# Declares room `name` from its src/*.cpp, with its public include directory; the internals target
# gives tests the room's src/.
function(dextwin_sim_room name)
  cmake_parse_arguments(ROOM "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  list(TRANSFORM ROOM_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src/)
  add_library(dextwin_sim_${name} STATIC ${ROOM_SOURCES})
  target_include_directories(dextwin_sim_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/${name}/include)
  target_link_libraries(dextwin_sim_${name} PUBLIC ${ROOM_PUBLIC}
                        PRIVATE ${ROOM_PRIVATE} dextwin_warnings)
  add_library(dextwin_sim_${name}_internals INTERFACE)
  target_include_directories(dextwin_sim_${name}_internals INTERFACE
                             ${CMAKE_CURRENT_SOURCE_DIR}/${name}/src)
  target_link_libraries(dextwin_sim_${name}_internals INTERFACE dextwin_sim_${name})
endfunction()

# What every room uses: Error/Result, GLM vectors and boxes, number formatting, the stopwatch.
dextwin_sim_room(core
  SOURCES format.cpp math.cpp
  PUBLIC glm::glm)

# The tri-dexel kernel: lattice, dexel storage, stock, tools, ray/sweep intersection, cutting
# (linear moves and the revolved cut), and the queries on the model.
dextwin_sim_room(kernel
  SOURCES block_rows.cpp chunk_flags.cpp convex_part.cpp cutter.cpp dexel_grid.cpp
          frustum_sweep.cpp grid_frame.cpp interval_arena.cpp normal_codec.cpp page_buffer.cpp
          part_distance.cpp part_sweep.cpp point_query.cpp polygon.cpp revolved_cut.cpp revolved_profile.cpp
          stock.cpp surface_area.cpp sweep_root_finding.cpp tool.cpp torus_sweep.cpp
          tri_dexel.cpp volume.cpp
  PUBLIC dextwin_sim_core
  PRIVATE TBB::tbb)

# The surface: dual contouring of the dexels per chunk, snapshots, levels of detail, clusters,
# topology, deviation and export.
dextwin_sim_room(surface
  SOURCES cluster_lod.cpp dual_contouring.cpp mesh_deviation.cpp mesh_export.cpp
          mesh_simplify.cpp mesh_topology.cpp qef.cpp removed_volume.cpp sharp_edges.cpp
          sliver_flip.cpp surface_mesher.cpp triangle_mesh.cpp
  PUBLIC dextwin_sim_kernel
  PRIVATE TBB::tbb meshoptimizer::meshoptimizer)

# The micro-topography: vibration, grit, turning and broaching height fields, roughness, patch and
# profile export.
dextwin_sim_room(topography
  SOURCES broach_topography.cpp fft.cpp grit_field.cpp local_roughness.cpp patch_export.cpp
          roughness.cpp turning_topography.cpp vibration.cpp
  PUBLIC dextwin_sim_kernel
  PRIVATE Boost::headers PkgConfig::OpenImageIO)

# Processes: the scene's description, the motion plan, sessions (offline runs and live samples),
# live turning, the analyses of each process and the figures (JSON, through Boost.JSON).
dextwin_sim_room(process
  SOURCES analyses.cpp broaching_analysis.cpp figures.cpp live_turning.cpp mesh_figures.cpp
          chord_fit.cpp motion_plan.cpp patch_source.cpp recording.cpp revolving_pass.cpp session.cpp
          simulation.cpp turning_analysis.cpp
  PUBLIC dextwin_sim_kernel dextwin_sim_surface dextwin_sim_topography Boost::json)

# Scene loading: dextwin.v1.Scene (protobuf JSON) to the engine's Scene, validated.
dextwin_sim_room(scene
  SOURCES recording_file.cpp sample_load.cpp scene_load.cpp
  PUBLIC dextwin_sim_process
  PRIVATE dextwin_proto)
