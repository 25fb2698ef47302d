// MeshRun: the surface products of an offline simulation — the chunked mesh, the merged mesh
// with its measured topology, volume and areas, and optionally one level of detail — for the
// report and for `--mesh` export.
#pragma once

#include "dextwin/sim/process/session.h"
#include "dextwin/sim/surface/mesh_topology.h"
#include "dextwin/sim/surface/surface_mesher.h"
#include "dextwin/sim/surface/triangle_mesh.h"

#include <map>
#include <memory>
#include <optional>

namespace dextwin::cli {

// One merged mesh and what was measured on it.
struct MeasuredMesh {
  sim::TriangleMesh mesh;
  sim::MeshTopology topology;
  double volume_mm3 = 0;
  std::map<std::uint32_t, double> area_by_tag_mm2;
};

struct MeshRun {
  sim::MeshUpdateStats stats;
  std::shared_ptr<const sim::MeshSnapshot> snapshot;
  MeasuredMesh full;
  std::optional<double> lod_error_mm;
  std::optional<MeasuredMesh> lod;    // when lod_error_mm is set
  double lod_estimated_error_mm = 0;  // the simplifier's estimate, largest over the chunks
  double merge_ms = 0;                // welding the chunks into one mesh (both levels)
  double measure_ms = 0;              // topology, volume and areas (both levels)
};

// The mesher settings of `dextwin simulate`: one level of detail at lod_error_mm if given, and
// then the cluster tiers (ascending, zeros dropped).
sim::MesherSettings meshSettings(std::optional<double> lod_error_mm,
                                 std::vector<int> cluster_chunks);

// Meshes the session's model (its mesher made with meshSettings) and measures the result.
MeshRun runMesh(sim::Session& session, std::optional<double> lod_error_mm);

}  // namespace dextwin::cli
