#include "dextwin/sim/surface/dual_contouring.h"

#include "dextwin/sim/kernel/normal_codec.h"
#include "qef.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <tuple>

namespace dextwin::sim {
namespace {

struct QuadVolumeTerms {
  double gap_mm3 = 0, sag_mm3 = 0;
};

// In-place transpose of a 64 x 64 bit matrix: afterwards bit i of a[j] is what bit j of a[i] was.
void transpose64(std::uint64_t a[64]) {
  std::uint64_t m = 0x00000000FFFFFFFFull;
  for (int j = 32; j != 0; j >>= 1, m ^= (m << j)) {
    for (int k = 0; k < 64; k = ((k | j) + 1) & ~j) {
      const std::uint64_t t = ((a[k] >> j) ^ a[k | j]) & m;
      a[k] ^= t << j;
      a[k | j] ^= t;
    }
  }
}

std::uint64_t lowBits(int n) {
  return n >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << n) - 1;
}

// First node index n with frame.node(n) >= t (inv_h = 1 / h: the guess is corrected exactly).
int firstNodeAtOrAbove(const GridFrame& f, double inv_h, double t) {
  int n = static_cast<int>(std::ceil(t * inv_h - 0.5));
  if (f.node(n - 1) >= t) {
    do --n;
    while (f.node(n - 1) >= t);
  } else {
    while (f.node(n) < t) ++n;
  }
  return n;
}

// The components of a cell's inside corners, connected along the cell's edges, for each of the
// 256 inside/outside patterns (corner b sits at offset (b & 1, b >> 1 & 1, b >> 2)).
struct CornerComponents {
  std::int8_t label[8];  // component of each inside corner, -1 outside
  std::uint8_t count;
};
struct CornerComponentTable {
  CornerComponents of[256];
  constexpr CornerComponentTable() : of{} {
    for (int mask = 0; mask < 256; ++mask) {
      CornerComponents& c = of[mask];
      for (std::int8_t& l : c.label) l = -1;
      c.count = 0;
      for (int seed = 0; seed < 8; ++seed) {
        if (!((mask >> seed) & 1) || c.label[seed] >= 0) continue;
        // Flood fill from the seed along edges (corners differing in one bit).
        int stack[8], top = 0;
        stack[top++] = seed;
        c.label[seed] = static_cast<std::int8_t>(c.count);
        while (top > 0) {
          const int b = stack[--top];
          for (int bit = 1; bit < 8; bit <<= 1) {
            const int n = b ^ bit;
            if (((mask >> n) & 1) && c.label[n] < 0) {
              c.label[n] = static_cast<std::int8_t>(c.count);
              stack[top++] = n;
            }
          }
        }
        ++c.count;
      }
    }
  }
};
constexpr CornerComponentTable kCornerComponents;

// What a quad (triangles (a, b, c) and (a, c, d) of vertices with unit normals na ... nd) says
// about the volume between itself and the true surface near the exact end it was made from
// (`end`, outward normal `normal`, on an edge along k facing `outward` along it).
//  - gap: the quad's area seen along the edge times the signed distance from the end to the quad
//    along the edge, positive where the quad lies outside the material.
//  - sag: the surface curves away from the quad by half its second fundamental form II(t) at a
//    tangential offset t from the end; the vertex normals give II(t_i) ~ t_i . (n_i - n) at the
//    corners, and over a quad the integral of t t^T is its area times the sum of t_i t_i^T over
//    12, so the material the quad holds beyond the surface is area / 24 * sum t_i . (n_i - n)
//    (positive where the material is convex, the quad then lying outside it).
QuadVolumeTerms quadVolumeTerms(const Vec3& end, const Vec3& normal, int k, int outward,
                                const std::array<Vec3, 4>& pos, const std::array<Vec3, 4>& nrm) {
  QuadVolumeTerms out;
  const int u = axisU(k), v = axisV(k);
  double area_k = 0, area = 0, nearest = std::numeric_limits<double>::infinity(), inside = NAN;
  for (const auto& [p, q, r] :
       {std::tuple(pos[0], pos[1], pos[2]), std::tuple(pos[0], pos[2], pos[3])}) {
    const Vec3 n = glm::cross(q - p, r - p);
    area_k += 0.5 * std::abs(n[k]);
    area += 0.5 * glm::length(n);
    if (n[k] == 0.0) continue;
    const double t = glm::dot(n, p - end) / n[k];
    if (std::abs(t) < std::abs(nearest)) nearest = t;
    // The end's projection inside the triangle (signed areas about it of one sign).
    const auto side = [&](const Vec3& e0, const Vec3& e1) {
      return (e0[u] - end[u]) * (e1[v] - end[v]) - (e0[v] - end[v]) * (e1[u] - end[u]);
    };
    const double s0 = side(p, q), s1 = side(q, r), s2 = side(r, p);
    if ((s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0)) inside = t;
  }
  if (std::isfinite(nearest))
    out.gap_mm3 = area_k * (std::isnan(inside) ? nearest : inside) * outward;
  double bend = 0;
  for (int i = 0; i < 4; ++i) bend += glm::dot(pos[i] - end, nrm[i] - normal);
  out.sag_mm3 = area / 24.0 * bend;
  return out;
}

}  // namespace

ContourStats& ContourStats::operator+=(const ContourStats& o) {
  chunks += o.chunks;
  cells += o.cells;
  quads += o.quads;
  ambiguous_nodes += o.ambiguous_nodes;
  borrowed_crossings += o.borrowed_crossings;
  synthetic_crossings += o.synthetic_crossings;
  lost_ends += o.lost_ends;
  return *this;
}

ChunkContourer::ChunkContourer(const ContourSettings& settings)
    : settings_(settings), cos_crease_(std::cos(glm::radians(settings.crease_angle_deg))) {}

bool ChunkContourer::gatherRays(const TriDexel& model, const ChunkWindow& w) {
  const GridFrame& f = model.frame();
  ends_.clear();
  bool any_end = false;
  const double inv_h = 1.0 / f.h_mm;
  for (int k = 0; k < 3; ++k) {
    const int u = axisU(k), v = axisV(k);
    const DexelGrid& grid = model.grid(k);
    const double t_min = f.node(w.lo[k] - kMeshHaloAlong);
    const double t_max = f.node(w.hi[k] + kMeshHaloAlong);
    const int n0 = node0_[k], nn = nodes_[k];
    const double node_first = f.node(n0 - 1), node_last = f.node(n0 + nn);
    std::vector<RayWindow>& rays = rays_[k];
    rays.resize(static_cast<std::size_t>(nodes_[u]) * nodes_[v]);
    DexelGrid::Scratch scratch;
    for (int wv = 0; wv < nodes_[v]; ++wv) {
      const int iv = node0_[v] + wv;
      for (int wu = 0; wu < nodes_[u]; ++wu) {
        const int iu = node0_[u] + wu;
        RayWindow& rw = rays[static_cast<std::size_t>(wv) * nodes_[u] + wu];
        rw.inside = 0;
        rw.first_end = static_cast<std::uint32_t>(ends_.size());
        rw.end_count = 0;
        if (iv < 0 || iv >= f.cells[v] || iu < 0 || iu >= f.cells[u]) continue;  // virtual
        for (const DexelInterval& in : grid.ray(iu, iv, scratch)) {
          const double t0 = f.position(k, in.lo.pos), t1 = f.position(k, in.hi.pos);
          if (t1 < t_min) continue;
          if (t0 > t_max) break;
          // Ends beyond the window's nodes need no search (most rays cross a chunk untouched).
          const int above0 = t0 < node_first ? n0 : firstNodeAtOrAbove(f, inv_h, t0);
          const int above1 = t1 > node_last ? n0 + nn : firstNodeAtOrAbove(f, inv_h, t1);
          if (t0 >= t_min) ends_.push_back({t0, in.lo.normal, in.lo.tag, above0 - 1, true});
          if (t1 <= t_max) ends_.push_back({t1, in.hi.normal, in.hi.tag, above1 - 1, false});
          // Window nodes with t0 <= node < t1 (virtual nodes outside [0, cells) stay outside).
          const int a = std::max({above0, n0, 0});
          const int b = std::min({above1 - 1, n0 + nn - 1, f.cells[k] - 1});
          if (a <= b) rw.inside |= lowBits(b - a + 1) << (a - n0);
        }
        rw.end_count = static_cast<std::uint32_t>(ends_.size()) - rw.first_end;
        any_end |= rw.end_count > 0;
      }
    }
  }
  return any_end;
}

void ChunkContourer::resolveStates(ContourStats& stats) {
  const int nx = nodes_.x, ny = nodes_.y, nz = nodes_.z;
  const std::size_t words = static_cast<std::size_t>(ny) * nz;
  for (auto& v : votes_) v.resize(words);
  // x rays: u = y, v = z, bits along x already.
  for (int z = 0; z < nz; ++z) {
    for (int y = 0; y < ny; ++y) {
      votes_[0][static_cast<std::size_t>(z) * ny + y] =
          rays_[0][static_cast<std::size_t>(z) * ny + y].inside;
    }
  }
  std::uint64_t m[64];
  // y rays: u = z, v = x, bits along y. For each z, rows x of bits along y -> rows y of bits x.
  for (int z = 0; z < nz; ++z) {
    std::fill(std::begin(m), std::end(m), 0);
    bool any = false;
    for (int x = 0; x < nx; ++x) {
      m[x] = rays_[1][static_cast<std::size_t>(x) * nz + z].inside;
      any |= m[x] != 0;
    }
    if (any) transpose64(m);
    for (int y = 0; y < ny; ++y) votes_[1][static_cast<std::size_t>(z) * ny + y] = m[y];
  }
  // z rays: u = x, v = y, bits along z. For each y, rows x of bits along z -> rows z of bits x.
  for (int y = 0; y < ny; ++y) {
    std::fill(std::begin(m), std::end(m), 0);
    bool any = false;
    for (int x = 0; x < nx; ++x) {
      m[x] = rays_[2][static_cast<std::size_t>(y) * nx + x].inside;
      any |= m[x] != 0;
    }
    if (any) transpose64(m);
    for (int z = 0; z < nz; ++z) votes_[2][static_cast<std::size_t>(z) * ny + y] = m[z];
  }
  states_.resize(words);
  const std::uint64_t valid = lowBits(nx);
  std::uint64_t ambiguous = 0;
  for (std::size_t i = 0; i < words; ++i) {
    const std::uint64_t a = votes_[0][i], b = votes_[1][i], c = votes_[2][i];
    states_[i] = (a & b) | (a & c) | (b & c);
    ambiguous += static_cast<std::uint64_t>(std::popcount(((a ^ b) | (a ^ c)) & valid));
  }
  stats.ambiguous_nodes += ambiguous;
}

bool ChunkContourer::insideAt(const glm::ivec3& n) const {
  return (states_[static_cast<std::size_t>(n.z) * nodes_.y + n.y] >> n.x) & 1u;
}

void ChunkContourer::findCrossing(int k, const glm::ivec3& start, bool lower_inside, Crossing& out,
                                  ContourStats& stats) const {
  const GridFrame& f = *frame_;
  const int u = axisU(k), v = axisV(k);
  const RayWindow& rw = rays_[k][static_cast<std::size_t>(start[v]) * nodes_[u] + start[u]];
  const int s = node0_[k] + start[k];  // global index of the lower node
  const double ta = f.node(s), tb = f.node(s + 1);
  const double ext_lo = f.node(s - 1), ext_hi = f.node(s + 2);
  const WindowEnd* ends = ends_.data() + rw.first_end;
  const int n = static_cast<int>(rw.end_count);
  // The end bounding the inside node's material: going up from the lower node, the first upper
  // end; going down from the upper node, the last lower end. Within the edge, or else the
  // nearest such end within one more edge.
  const WindowEnd* pick = nullptr;
  bool borrowed = false;
  if (lower_inside) {
    for (int i = 0; i < n; ++i) {
      if (!ends[i].lower && ends[i].t >= ta && ends[i].t <= ext_hi) {
        pick = &ends[i];
        break;
      }
    }
    if (pick && pick->t > tb) borrowed = true;
    if (!pick || borrowed) {  // below the edge, nearest first
      for (int i = n - 1; i >= 0; --i) {
        if (!ends[i].lower && ends[i].t < ta && ends[i].t >= ext_lo) {
          if (!pick || ta - ends[i].t < pick->t - tb) pick = &ends[i];
          borrowed = true;
          break;
        }
      }
    }
  } else {
    for (int i = n - 1; i >= 0; --i) {
      if (ends[i].lower && ends[i].t <= tb && ends[i].t >= ext_lo) {
        pick = &ends[i];
        break;
      }
    }
    if (pick && pick->t < ta) borrowed = true;
    if (!pick || borrowed) {  // above the edge, nearest first
      for (int i = 0; i < n; ++i) {
        if (ends[i].lower && ends[i].t > tb && ends[i].t <= ext_hi) {
          if (!pick || ends[i].t - tb < ta - pick->t) pick = &ends[i];
          borrowed = true;
          break;
        }
      }
    }
  }
  Vec3 p;
  p[u] = f.node(node0_[u] + start[u]);
  p[v] = f.node(node0_[v] + start[v]);
  out.axis = static_cast<std::int8_t>(k);
  out.outward = static_cast<std::int8_t>(lower_inside ? 1 : -1);
  out.start = start;
  if (pick) {
    p[k] = std::clamp(pick->t, ta, tb);
    out.normal_code = pick->normal;
    out.normal = decodeNormal(pick->normal);
    out.tag = pick->tag;
    if (borrowed) ++stats.borrowed_crossings;
  } else {
    p[k] = 0.5 * (ta + tb);
    Vec3 axis_normal(0.0);
    axis_normal[k] = out.outward;
    out.normal = axis_normal;
    out.normal_code = encodeNormal(axis_normal);
    // The tag of the nearest end on the ray within the extended edge, if any.
    out.tag = kNoTag;
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i) {
      if (ends[i].t < ext_lo || ends[i].t > ext_hi) continue;
      const double d = std::abs(ends[i].t - p[k]);
      if (d < best) best = d, out.tag = ends[i].tag;
    }
    ++stats.synthetic_crossings;
  }
  out.point = p;
}

void ChunkContourer::addCellCrossing(const glm::ivec3& cell, std::uint32_t crossing) {
  for (int a = 0; a < 3; ++a) {
    if (cell[a] < 0 || cell[a] > nodes_[a] - 2) return;
  }
  std::int32_t& slot = cell_slot_[static_cast<std::size_t>(cellIndex(cell))];
  if (slot < 0) {  // a new cell: reuse a slot of an earlier chunk (no constructor per cell)
    slot = static_cast<std::int32_t>(cell_count_++);
    if (cell_count_ > cells_.size()) cells_.emplace_back();
    CellData& n = cells_[static_cast<std::size_t>(slot)];
    n.cell = cell;
    n.count = 0;
    n.components = 0;
    n.clusters = 0;
    n.used = false;
  }
  CellData& c = cells_[static_cast<std::size_t>(slot)];
  c.crossing[c.count++] = crossing;
}

ChunkMesh ChunkContourer::contour(const TriDexel& model, const glm::ivec3& chunk,
                                  ContourStats& stats) {
  const GridFrame& f = model.frame();
  frame_ = &f;
  const int S = model.chunks().chunkCells();
  const ChunkWindow w = ChunkWindow::of(chunk, S, f.cells);
  ChunkMesh mesh;
  mesh.chunk = chunk;
  const Vec3 origin_local = Vec3(chunk * S) * f.h_mm;
  mesh.origin_mm = f.origin_mm + origin_local;
  for (int a = 0; a < 3; ++a) {
    node0_[a] = std::max(w.lo[a] - 1, -1);
    nodes_[a] = std::min(w.hi[a] + 1, f.cells[a]) - node0_[a] + 1;
  }
  mesh.first_cell = node0_;  // window cell 0 is the cell of window node 0
  mesh.cell_stride = S + 1;  // window cells per axis, at most
  ++stats.chunks;
  if (!gatherRays(model, w)) return mesh;
  resolveStates(stats);

  // Crossings on every sign-changing edge of the window's cells, in a fixed order (axis, then
  // z, y, x of the lower node): the same relative order in every chunk that sees an edge.
  crossing_count_ = 0;
  cell_count_ = 0;
  // All -1 between calls: only the slots of this chunk's cells are reset at the end.
  const std::size_t window_cells =
      static_cast<std::size_t>(nodes_.x - 1) * (nodes_.y - 1) * (nodes_.z - 1);
  if (cell_slot_.size() < window_cells) cell_slot_.assign(window_cells, -1);
  const int nx = nodes_.x, ny = nodes_.y, nz = nodes_.z;
  for (int k = 0; k < 3; ++k) {
    const glm::ivec3 ek(k == 0, k == 1, k == 2);
    const int zmax = nz - (k == 2 ? 1 : 0), ymax = ny - (k == 1 ? 1 : 0);
    for (int z = 0; z < zmax; ++z) {
      for (int y = 0; y < ymax; ++y) {
        const std::uint64_t s0 = states_[static_cast<std::size_t>(z) * ny + y];
        std::uint64_t change;
        if (k == 0) {
          change = (s0 ^ (s0 >> 1)) & lowBits(nx - 1);
        } else {
          const std::uint64_t s1 = states_[static_cast<std::size_t>(z + ek.z) * ny + y + ek.y];
          change = (s0 ^ s1) & lowBits(nx);
        }
        while (change) {
          const int x = std::countr_zero(change);
          change &= change - 1;
          const glm::ivec3 start(x, y, z);
          const auto index = static_cast<std::uint32_t>(crossing_count_++);
          if (crossing_count_ > crossings_.size()) crossings_.emplace_back();
          findCrossing(k, start, (s0 >> x) & 1u, crossings_[index], stats);
          const int u = axisU(k), v = axisV(k);
          for (int d = 0; d < 4; ++d) {
            glm::ivec3 cell = start;
            cell[u] -= d & 1;
            cell[v] -= d >> 1;
            addCellCrossing(cell, index);
          }
        }
      }
    }
  }

  // Ends on owned edges that the resolved states do not cross: features thinner than h.
  for (int k = 0; k < 3; ++k) {
    const int u = axisU(k), v = axisV(k);
    for (int wv = 0; wv < nodes_[v]; ++wv) {
      const int iv = node0_[v] + wv;
      if (iv < w.lo[v] || iv > w.hi[v]) continue;
      for (int wu = 0; wu < nodes_[u]; ++wu) {
        const int iu = node0_[u] + wu;
        if (iu < w.lo[u] || iu > w.hi[u]) continue;
        const RayWindow& rw = rays_[k][static_cast<std::size_t>(wv) * nodes_[u] + wu];
        for (std::uint32_t i = 0; i < rw.end_count; ++i) {
          const int s = ends_[rw.first_end + i].edge;
          if (s < w.lo[k] || s > w.hi[k]) continue;
          glm::ivec3 a;
          a[k] = s - node0_[k];
          a[u] = wu;
          a[v] = wv;
          glm::ivec3 b = a;
          b[k] += 1;
          if (insideAt(a) == insideAt(b)) ++stats.lost_ends;
        }
      }
    }
  }

  // The cells that owned quads use; rim cells that only other chunks' quads use get nothing.
  for (std::size_t ci = 0; ci < crossing_count_; ++ci) {
    Crossing& x = crossings_[ci];
    const int k = x.axis, u = axisU(k), v = axisV(k);
    bool owned = true;
    for (int a = 0; a < 3; ++a) {
      const int g = node0_[a] + x.start[a];
      owned &= g >= w.lo[a] && g <= w.hi[a];
    }
    // An owned edge on a virtual ray (chunk 0's rim) is never crossed, so all four cells exist.
    owned &= x.start[u] >= 1 && x.start[v] >= 1;
    x.owned = owned;
    if (!owned) continue;
    for (int d = 0; d < 4; ++d) {
      glm::ivec3 cell = x.start;
      cell[u] -= d & 1;
      cell[v] -= d >> 1;
      cells_[static_cast<std::size_t>(cell_slot_[static_cast<std::size_t>(cellIndex(cell))])].used =
          true;
    }
  }

  // Per used cell: its inside corners fall into components (connected along the cell's
  // edges), each one sheet of surface with its own position, so two sheets through one cell
  // (a wall thinner than h) stay apart and the mesh stays manifold. Each component's crossing
  // normals cluster by the crease angle into vertices.
  vertex_normals_.clear();
  vertex_component_.clear();
  std::size_t used_cells = 0;
  for (std::size_t ci = 0; ci < cell_count_; ++ci) {
    CellData& c = cells_[ci];
    if (!c.used) continue;
    ++used_cells;
    Vec3 corner;
    for (int a = 0; a < 3; ++a) corner[a] = f.node(node0_[a] + c.cell[a]);
    int mask = 0;
    for (int b = 0; b < 8; ++b) {
      mask |= insideAt(c.cell + glm::ivec3(b & 1, (b >> 1) & 1, b >> 2)) << b;
    }
    const CornerComponents& comp = kCornerComponents.of[mask];
    c.components = comp.count;
    for (int i = 0; i < c.count; ++i) {
      const Crossing& x = crossings_[c.crossing[i]];
      glm::ivec3 o = x.start - c.cell;    // the edge's lower end, relative to the cell
      if (x.outward < 0) o[x.axis] += 1;  // its inside end
      c.component_of[i] = static_cast<std::uint8_t>(comp.label[o.x | (o.y << 1) | (o.z << 2)]);
    }
    c.first_vertex = static_cast<std::uint32_t>(vertex_normals_.size());
    std::uint8_t next_cluster = 0;
    for (std::uint8_t j = 0; j < c.components; ++j) {
      bool one_normal = true;
      int members = 0;
      std::uint32_t code0 = 0;
      for (int i = 0; i < c.count; ++i) {
        if (c.component_of[i] != j) continue;
        const std::uint32_t code = crossings_[c.crossing[i]].normal_code;
        if (members++ == 0) code0 = code;
        one_normal &= code == code0;
      }
      Vec3 p(0.0);
      if (one_normal) {  // one plane (a flat face): its mass point, no solve
        for (int i = 0; i < c.count; ++i) {
          if (c.component_of[i] == j) p += crossings_[c.crossing[i]].point - corner;
        }
        p /= static_cast<double>(std::max(1, members));
      } else {
        Qef qef;
        for (int i = 0; i < c.count; ++i) {
          if (c.component_of[i] != j) continue;
          const Crossing& x = crossings_[c.crossing[i]];
          qef.add(x.point - corner, x.normal);
        }
        p = qef.solve(settings_.qef_threshold);
      }
      c.position[j] = corner + glm::clamp(p, Vec3(0.0), Vec3(f.h_mm));
      // Greedy clustering by the crease angle, seeded by each cluster's first normal.
      const Vec3* seeds[12];
      const std::uint8_t first_cluster = next_cluster;
      for (int i = 0; i < c.count; ++i) {
        if (c.component_of[i] != j) continue;
        const Vec3& n = crossings_[c.crossing[i]].normal;
        int q = first_cluster;
        while (q < next_cluster && glm::dot(n, *seeds[q - first_cluster]) < cos_crease_) ++q;
        if (q == next_cluster) {
          seeds[q - first_cluster] = &n;
          vertex_normals_.push_back(Vec3(0.0));
          vertex_component_.push_back(j);
          ++next_cluster;
        }
        vertex_normals_[c.first_vertex + static_cast<std::uint32_t>(q)] += n;
        c.cluster_of[i] = static_cast<std::uint8_t>(q);
      }
    }
    c.clusters = next_cluster;
  }
  stats.cells += used_cells;

  const std::size_t vertices = vertex_normals_.size();
  mesh.positions.resize(vertices);
  mesh.normals.resize(vertices);
  mesh.vertex_cells.resize(vertices);
  for (std::size_t ci = 0; ci < cell_count_; ++ci) {
    const CellData& c = cells_[ci];
    if (!c.used) continue;
    const auto stride = static_cast<std::uint32_t>(mesh.cell_stride);
    const std::uint32_t cell_key =
        (static_cast<std::uint32_t>(c.cell.z) * stride + static_cast<std::uint32_t>(c.cell.y)) *
            stride +
        static_cast<std::uint32_t>(c.cell.x);
    for (std::uint32_t q = 0; q < c.clusters; ++q) {
      const std::uint32_t v = c.first_vertex + q;
      Vec3& normal = vertex_normals_[v];  // the cluster's sum, made unit here for the quads below
      normal /= glm::length(normal);
      mesh.positions[v] = glm::vec3(c.position[vertex_component_[v]] - origin_local);
      mesh.normals[v] = packNormal(glm::vec3(normal));
      mesh.vertex_cells[v] = cell_key * kMaxCellComponents + vertex_component_[v];
    }
  }

  // A quad per owned sign-changing edge, counter-clockwise seen from outside.
  triangles_.clear();
  for (std::uint32_t ci = 0; ci < crossing_count_; ++ci) {
    const Crossing& x = crossings_[ci];
    if (!x.owned) continue;
    const int u = axisU(x.axis), v = axisV(x.axis);
    std::uint32_t q[4];
    Vec3 pos[4];
    for (int d = 0; d < 4; ++d) {
      // Counter-clockwise about +k: (+u +v), (-u +v), (-u -v), (+u -v) of the edge.
      static constexpr int du[4] = {0, 1, 1, 0}, dv[4] = {0, 0, 1, 1};
      glm::ivec3 cell = x.start;
      cell[u] -= du[d];
      cell[v] -= dv[d];
      const CellData& c =
          cells_[static_cast<std::size_t>(cell_slot_[static_cast<std::size_t>(cellIndex(cell))])];
      int i = 0;
      while (c.crossing[i] != ci) ++i;
      q[d] = c.first_vertex + c.cluster_of[i];
      pos[d] = c.position[c.component_of[i]];
    }
    if (x.outward < 0) {
      std::swap(q[1], q[3]);
      std::swap(pos[1], pos[3]);
    }
    // The diagonal whose worse triangle agrees better with the crossing's normal.
    const auto agreement = [&](int a, int b, int c) {
      const Vec3 n = glm::cross(pos[b] - pos[a], pos[c] - pos[a]);
      const double len = glm::length(n);
      return len > 0 ? glm::dot(n, x.normal) / len : -1.0;
    };
    const double split02 = std::min(agreement(0, 1, 2), agreement(0, 2, 3));
    const double split13 = std::min(agreement(0, 1, 3), agreement(1, 2, 3));
    std::array<Vec3, 4> corner, corner_normal;
    const int first = split02 >= split13 ? 0 : 1;  // the triangles fan from this corner
    for (int d = 0; d < 4; ++d) {
      corner[d] = pos[(first + d) % 4];
      corner_normal[d] = vertex_normals_[q[(first + d) % 4]];
    }
    if (split02 >= split13) {
      triangles_.insert(triangles_.end(), {x.tag, q[0], q[1], q[2], x.tag, q[0], q[2], q[3]});
    } else {
      triangles_.insert(triangles_.end(), {x.tag, q[0], q[1], q[3], x.tag, q[1], q[2], q[3]});
    }
    const QuadVolumeTerms terms =
        quadVolumeTerms(x.point, x.normal, x.axis, x.outward, corner, corner_normal);
    mesh.volume_gap_mm3 += terms.gap_mm3;
    mesh.volume_sag_mm3 += terms.sag_mm3;
    mesh.volume_terms_abs_mm3 += std::abs(terms.gap_mm3) + std::abs(terms.sag_mm3);
    ++stats.quads;
  }

  // Grouped by tag, ascending; triangles keep their order within a tag (a counting sort).
  const std::size_t tris = triangles_.size() / 4;
  tag_list_.clear();
  for (std::size_t t = 0; t < tris; ++t) {
    const std::uint32_t tag = triangles_[4 * t];
    if (tag_list_.empty() || tag_list_.back() != tag) tag_list_.push_back(tag);
  }
  std::sort(tag_list_.begin(), tag_list_.end());
  tag_list_.erase(std::unique(tag_list_.begin(), tag_list_.end()), tag_list_.end());
  mesh.groups.resize(tag_list_.size());
  for (std::size_t g = 0; g < tag_list_.size(); ++g) mesh.groups[g].tag = tag_list_[g];
  const auto groupOf = [&](std::uint32_t tag) {
    return static_cast<std::size_t>(std::lower_bound(tag_list_.begin(), tag_list_.end(), tag) -
                                    tag_list_.begin());
  };
  for (std::size_t t = 0; t < tris; ++t) mesh.groups[groupOf(triangles_[4 * t])].index_count += 3;
  std::uint32_t first = 0;
  for (TagRange& g : mesh.groups) {
    g.first_index = first;
    first += g.index_count;
  }
  mesh.indices.resize(3 * tris);
  tag_fill_.assign(mesh.groups.size(), 0);
  for (std::size_t t = 0; t < tris; ++t) {
    const std::size_t g = groupOf(triangles_[4 * t]);
    std::uint32_t* out = mesh.indices.data() + mesh.groups[g].first_index + tag_fill_[g];
    out[0] = triangles_[4 * t + 1];
    out[1] = triangles_[4 * t + 2];
    out[2] = triangles_[4 * t + 3];
    tag_fill_[g] += 3;
  }
  for (std::size_t ci = 0; ci < cell_count_; ++ci) {
    cell_slot_[static_cast<std::size_t>(cellIndex(cells_[ci].cell))] = -1;
  }
  return mesh;
}

}  // namespace dextwin::sim
