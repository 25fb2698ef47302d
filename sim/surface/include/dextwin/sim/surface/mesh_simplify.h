// Level of detail for drawing: error-bounded simplification of a chunk mesh (meshoptimizer).
//
// Each material of the chunk (triangles whose tags share a material key) is simplified on its
// own with its open border locked, so chunk seams and material borders keep every vertex and stay
// closed, and tags never merge across a material border. Split vertices along sharp edges are
// seams the simplifier collapses only along their own line. The level's triangles keep the tag of
// the group they came from; within one material the tag is the group's first (so a move record
// is only exact in the full-resolution mesh).
#pragma once

#include "dextwin/sim/surface/chunk_mesh.h"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>

namespace dextwin::sim {

// The material a tag draws with: tags with equal keys may be simplified together.
using MaterialKey = std::function<std::uint64_t(std::uint32_t tag)>;

// The level of `mesh` within `error_mm` of it, checked both ways on sample points (lodWithin):
// simplified with meshoptimizer's error at error_mm, then half of it, ... up to kLodAttempts
// times; a chunk none of them fits keeps its full-resolution triangles. A simplification of
// `useful_below` triangles or more is of no use (a cluster no smaller than its members' own
// levels, cluster_lod.h): the halving, which only adds triangles, stops there unchecked, and the
// result is the same as where no attempt held.
MeshLod simplifyChunk(const ChunkMesh& mesh, double error_mm, const MaterialKey& material,
                      std::size_t useful_below = std::numeric_limits<std::size_t>::max());

}  // namespace dextwin::sim
