// Mesh topology and measures: closed, manifold, consistently oriented — computed from the edges,
// never assumed — and the enclosed volume and area per tag.
#pragma once

#include "dextwin/sim/surface/triangle_mesh.h"

#include <cstdint>
#include <map>

namespace dextwin::sim {

struct MeshTopology {
  std::uint64_t edges = 0;                 // distinct undirected edges
  std::uint64_t boundary_edges = 0;        // used by one triangle
  std::uint64_t non_manifold_edges = 0;    // used by more than two triangles
  std::uint64_t misoriented_edges = 0;     // two triangles traverse it in the same direction
  std::uint64_t degenerate_triangles = 0;  // a repeated vertex index
  // Closed and consistently oriented: every edge used exactly twice, in opposite directions.
  bool watertight = false;
};

MeshTopology analyzeTopology(const TriangleMesh& mesh);

// Enclosed volume by the divergence theorem (positive for outward orientation), mm^3. Summed in
// coordinates relative to the first vertex, so a part far from the origin loses nothing.
double meshVolume(const TriangleMesh& mesh);

// Triangle area per tag, mm^2.
std::map<std::uint32_t, double> meshAreaByTag(const TriangleMesh& mesh);

}  // namespace dextwin::sim
