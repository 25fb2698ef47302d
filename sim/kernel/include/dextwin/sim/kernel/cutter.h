// Cutter: subtracts the volumes tools sweep along linear moves from a TriDexel, in parallel over
// rows of rays, with the same result bit for bit whatever the thread count.
#pragma once

#include "dextwin/sim/kernel/tool.h"
#include "dextwin/sim/kernel/tri_dexel.h"

#include <cstdint>
#include <span>

namespace dextwin::sim {

// A tool placed along one linear move, workpiece frame. The surface its part of tooth slot s
// leaves is tagged first_tag + s.
struct PlacedMove {
  const Tool* tool = nullptr;
  Mat3 rotation{1.0};  // tool frame to workpiece frame
  Vec3 from_mm{0.0};
  Vec3 to_mm{0.0};
  std::uint32_t first_tag = 0;
};

struct CutStats {
  std::uint64_t moves = 0;
  std::uint64_t sweeps = 0;            // (part, grid) pairs whose bounds met the lattice
  std::uint64_t ray_tests = 0;         // rays under a sweep's bounds that were intersected
  std::uint64_t ray_hits = 0;          // rays that met a sweep inside the lattice
  std::uint64_t interval_updates = 0;  // rays whose intervals a sweep changed
  std::uint64_t general_rays = 0;      // ray tests that needed the general (GJK) method
  std::uint64_t general_searched = 0;  // of those, rays searched (the rest lie on planes)

  CutStats& operator+=(const CutStats& o);
};

struct CutterOptions {
  int threads = 1;
  std::size_t batch_moves = 4096;  // moves set up at once (bounds memory)
  int rows_per_block = 16;  // rows of rays per parallel work item (a multiple of kRowsPerPool)
  // Subtract, per ray, the union of the spans a batch's sweeps give it (the same model, fewer
  // subtractions); off, each sweep's spans are subtracted as they come (tests and benchmarks
  // compare the two).
  bool merge_spans = true;
};

class Cutter {
 public:
  explicit Cutter(const CutterOptions& options = {});

  // Cuts the moves into the model in order.
  CutStats cut(TriDexel& model, std::span<const PlacedMove> moves) const;

 private:
  CutterOptions options_;
};

}  // namespace dextwin::sim
