// Dexel ends and intervals: the stored form of the workpiece along one ray (12 + 12 bytes).
#pragma once

#include <cstdint>

namespace dextwin::sim {

// One end of a solid interval: fixed-point position along the ray (GridFrame::quantum_mm), the
// material's outward unit normal (normal_codec.h) and the tag of what made the surface there
// (a StockFace below kFirstCutTag, else a cut record, see TriDexel::cutRecord).
// A plain aggregate on purpose: arrays of it are left unfilled until written (hot loops).
struct DexelEnd {
  std::uint32_t pos;
  std::uint32_t normal;
  std::uint32_t tag;

  friend bool operator==(const DexelEnd&, const DexelEnd&) = default;
};

// Solid material from lo.pos to hi.pos (lo.pos < hi.pos).
struct DexelInterval {
  DexelEnd lo;
  DexelEnd hi;

  friend bool operator==(const DexelInterval&, const DexelInterval&) = default;
};

static_assert(sizeof(DexelInterval) == 24);

}  // namespace dextwin::sim
