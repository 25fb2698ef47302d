// ChunkWindow: which lattice edges, cells, nodes and rays the mesh of one chunk is made from.
//
// The dual-contouring lattice has the nodes 0 ... cells - 1 of the dexel lattice plus a virtual
// layer at -1 and cells on each axis, always outside the part, so that the stock's own faces
// close the surface. Chunk c owns the edges whose lower node has index c*S ... c*S + S - 1 on
// every axis (S = chunk cells; chunk 0 also owns the edges from the virtual node -1): each edge,
// and so each quad, belongs to exactly one chunk. Its quads use the cells [lo - 1, hi] and the
// node states [lo - 1, hi + 1]; crossings that a disagreement between the grids leaves without an
// end on their own edge borrow the nearest end within one more edge, so the ends it reads lie
// within nodes [lo - 2, hi + 2] along their ray. The mesh of a chunk is a function of the dexels
// inside this window only, which is what makes incremental and from-scratch meshes equal.
#pragma once

#include "dextwin/sim/kernel/grid_frame.h"

namespace dextwin::sim {

// How far (in nodes) beyond its own edges a chunk's mesh reads the dexels: rays across, ends along.
inline constexpr int kMeshHaloRays = 1;
inline constexpr int kMeshHaloAlong = 2;

struct ChunkWindow {
  glm::ivec3 lo{0};  // first owned edge start per axis (-1 for chunk 0)
  glm::ivec3 hi{0};  // last owned edge start per axis

  static ChunkWindow of(const glm::ivec3& chunk, int chunk_cells, const glm::ivec3& cells) {
    ChunkWindow w;
    for (int a = 0; a < 3; ++a) {
      const int first = chunk[a] * chunk_cells;
      w.lo[a] = chunk[a] == 0 ? -1 : first;
      w.hi[a] = std::min(first + chunk_cells - 1, cells[a] - 1);
    }
    return w;
  }
};

}  // namespace dextwin::sim
