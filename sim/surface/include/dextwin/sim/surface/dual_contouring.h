// Dual contouring of a TriDexel, one chunk at a time.
//
// Hermite data: every dexel end is a crossing on a lattice edge, with its normal and tag. Node
// states (inside/outside) are the majority of the three rays through each node; a node where the
// rays disagree (a feature thinner than h, or a surface through the node) is counted. An edge
// whose resolved end states differ gets one crossing: the end on its own ray that bounds the
// material of its inside node; failing that, the nearest such end within one more edge, clamped
// onto the edge; failing that, the edge's midpoint with the axis as normal (both counted). In each
// cell the inside corners form components (connected along the cell's edges); each component is
// one sheet and gets one position, the QEF minimiser (qef.h) of its crossings clamped to the cell
// (manifold dual contouring: two sheets of a wall thinner than h do not share a vertex). Each
// component's crossing normals are clustered by the crease angle, and each cluster becomes a
// vertex whose normal is the cluster's mean, so normals follow the hermite normals on smooth
// surfaces and split at sharp edges. Each sign-changing edge gives a quad of the four cells around
// it, split into two triangles along the diagonal whose triangles' normals agree best with the
// crossing's normal, both tagged with the crossing's tag (the dexel end the face was built from).
#pragma once

#include "dextwin/sim/kernel/chunk_window.h"
#include "dextwin/sim/kernel/tri_dexel.h"
#include "dextwin/sim/surface/chunk_mesh.h"

#include <cstdint>
#include <vector>

namespace dextwin::sim {

// A cell holds at most four separate sheets (inside corners in a checkerboard).
inline constexpr int kMaxCellComponents = 4;

struct ContourSettings {
  double crease_angle_deg = 30.0;  // normals further apart than this split a vertex
  // QEF directions with an eigenvalue below this fraction of the largest stay at the mass point.
  double qef_threshold = 0.01;
};

struct ContourStats {
  std::uint64_t chunks = 0;  // chunks contoured
  std::uint64_t cells = 0;   // cells that got a position
  std::uint64_t quads = 0;
  std::uint64_t ambiguous_nodes = 0;      // nodes whose three rays disagree
  std::uint64_t borrowed_crossings = 0;   // crossings taken from a neighbouring edge
  std::uint64_t synthetic_crossings = 0;  // crossings with no end nearby (edge midpoint)
  std::uint64_t lost_ends = 0;  // ends on edges whose resolved states agree (thinner than h)

  ContourStats& operator+=(const ContourStats& o);
};

// Contours chunks; holds the scratch buffers of one worker thread (reuse it across chunks).
class ChunkContourer {
 public:
  explicit ChunkContourer(const ContourSettings& settings = {});

  // The mesh of `chunk` (empty when its window holds no dexel end). Deterministic: a function of
  // the dexels in the chunk's window (chunk_window.h) and the settings only.
  ChunkMesh contour(const TriDexel& model, const glm::ivec3& chunk, ContourStats& stats);

 private:
  struct WindowEnd {
    double t;  // local position along the ray
    std::uint32_t normal;
    std::uint32_t tag;
    int edge;    // global index s of the node below: node(s) < t <= node(s + 1)
    bool lower;  // the lower end of an interval (material starts here going up the axis)
  };
  struct RayWindow {
    std::uint64_t inside = 0;  // bit i: window node i is inside by this ray
    std::uint32_t first_end = 0, end_count = 0;
  };
  struct Crossing {
    Vec3 point;  // local
    Vec3 normal;
    std::uint32_t normal_code;
    std::uint32_t tag;
    glm::ivec3 start;  // window node at the edge's lower end
    std::int8_t axis;
    std::int8_t outward;  // +1: the lower node is inside (surface faces up the axis), else -1
    bool owned;           // this chunk makes its quad
  };
  struct CellData {
    Vec3 position[kMaxCellComponents];  // local, per component
    std::uint32_t crossing[12];
    std::uint8_t count = 0;
    std::uint8_t component_of[12];  // of each crossing
    std::uint8_t cluster_of[12];    // vertex of each crossing, from first_vertex
    std::uint8_t components = 0;
    std::uint8_t clusters = 0;
    std::uint32_t first_vertex = 0;
    bool used = false;  // by an owned quad
    glm::ivec3 cell;    // window cell (its lowest node)
  };

  bool gatherRays(const TriDexel& model, const ChunkWindow& w);
  void resolveStates(ContourStats& stats);
  bool insideAt(const glm::ivec3& node) const;
  void findCrossing(int k, const glm::ivec3& start, bool lower_inside, Crossing& out,
                    ContourStats& stats) const;
  void addCellCrossing(const glm::ivec3& cell, std::uint32_t crossing);
  int cellIndex(const glm::ivec3& c) const {
    return (c.z * (nodes_.y - 1) + c.y) * (nodes_.x - 1) + c.x;
  }

  ContourSettings settings_;
  double cos_crease_;
  // The chunk being contoured.
  const GridFrame* frame_ = nullptr;
  glm::ivec3 node0_{0}, nodes_{0};  // first window node (global index) and count per axis
  std::vector<RayWindow> rays_[3];
  std::vector<WindowEnd> ends_;
  std::vector<std::uint64_t> votes_[3];  // per grid: node bits along x, word per (y, z)
  std::vector<std::uint64_t> states_;    // resolved, same layout
  std::vector<Crossing> crossings_;      // the first crossing_count_ are this chunk's
  std::size_t crossing_count_ = 0;
  std::vector<std::int32_t> cell_slot_;  // window cell -> index in cells_, or -1
  std::vector<CellData> cells_;          // the first cell_count_ are this chunk's
  std::size_t cell_count_ = 0;
  std::vector<Vec3> vertex_normals_;  // cluster normal sums, unit once the vertices are written
  std::vector<std::uint8_t> vertex_component_;
  std::vector<std::uint32_t> triangles_;  // tag, i0, i1, i2 per triangle before sorting
  std::vector<std::uint32_t> tag_list_, tag_fill_;
};

}  // namespace dextwin::sim
