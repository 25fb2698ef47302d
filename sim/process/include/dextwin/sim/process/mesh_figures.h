// MeshFigures: a session's surface measured — the chunked mesh, the merged mesh with its
// topology, volume and areas, and optionally one level of detail — for the report (figures.h)
// and for mesh export.
#pragma once

#include "dextwin/sim/process/session.h"
#include "dextwin/sim/surface/mesh_topology.h"
#include "dextwin/sim/surface/surface_mesher.h"
#include "dextwin/sim/surface/triangle_mesh.h"

#include <map>
#include <memory>
#include <optional>

namespace dextwin::sim {

// One merged mesh and what was measured on it.
struct MeasuredMesh {
  TriangleMesh mesh;
  MeshTopology topology;
  double volume_mm3 = 0;
  std::map<std::uint32_t, double> area_by_tag_mm2;
};

struct MeshFigures {
  MeshUpdateStats stats;
  std::shared_ptr<const MeshSnapshot> snapshot;
  MeasuredMesh full;
  std::optional<double> lod_error_mm;
  std::optional<MeasuredMesh> lod;    // when lod_error_mm is set
  double lod_estimated_error_mm = 0;  // the simplifier's estimate, largest over the chunks
  double merge_ms = 0;                // welding the chunks into one mesh (both levels)
  double measure_ms = 0;              // topology, volume and areas (both levels)
};

// Brings the session's surface up to date (Session::updateMesh) and measures it; lod_error_mm: also
// the first level of detail (the session's mesher must make it).
MeshFigures measureMesh(Session& session, std::optional<double> lod_error_mm);

}  // namespace dextwin::sim
