// TriDexel: the in-process workpiece as three orthogonal dexel grids over one lattice, with the
// records that say which tool, tooth and move made each cut surface.
#pragma once

#include "dextwin/sim/core/error.h"
#include "dextwin/sim/kernel/chunk_flags.h"
#include "dextwin/sim/kernel/dexel_grid.h"
#include "dextwin/sim/kernel/grid_frame.h"
#include "dextwin/sim/kernel/stock.h"

#include <array>
#include <cstdint>
#include <vector>

namespace dextwin::sim {

// Which cut made a surface: ends whose tag is kFirstCutTag + i were made by cutRecords()[i].
struct CutRecord {
  std::uint32_t tool_id = 0;
  std::uint32_t tooth_id = 0;
  std::uint32_t process = 0;     // index of the scene's process
  std::uint32_t first_move = 0;  // source moves (pose indices in the process) merged into the cut
  std::uint32_t last_move = 0;
};

struct TriDexelSettings {
  double resolution_mm = 0.1;
  Vec3 grid_offset_cells{0.0};
  int chunk_cells = 48;  // mesh chunk edge in cells, 4 ... 62 (chunk_window.h)
  // Refuse lattices with more rays than this (three grids together).
  std::size_t max_dexels = std::size_t{200} * 1000 * 1000;
};

class TriDexel {
 public:
  // The stock, as a lattice over its bounds; only a slot per ray is set up (no intervals stored).
  static Result<TriDexel> create(const Stock& stock, const TriDexelSettings& settings);

  // The same lattice over the untouched stock: no cut records, no chunk changed.
  TriDexel pristine() const { return TriDexel(stock_, frame_, chunks_.chunkCells()); }

  const GridFrame& frame() const { return frame_; }
  // The stock in lattice-local coordinates (workpiece position minus frame().origin_mm).
  const Stock& localStock() const { return local_stock_; }
  const Stock& stock() const { return stock_; }
  Vec3 toLocal(const Vec3& p_mm) const { return p_mm - frame_.origin_mm; }

  // The dexels, read-only: only cutting changes them (cutter.h, revolved_cut.h), and a cut marks
  // the chunks it changed.
  const DexelGrid& grid(int k) const { return grids_[k]; }

  // The chunks changed since the last takeDirtyChunks().
  const ChunkFlags& chunks() const { return chunks_; }
  // The mesher's hand-over: the dirty chunks, then none are dirty.
  std::vector<glm::ivec3> takeDirtyChunks();

  // Registers a cut and returns the tag its surfaces carry.
  std::uint32_t addCutRecord(const CutRecord& record);
  // A live path's open chord keeps its record while it grows: its last source move moves on.
  void extendCutRecord(std::uint32_t tag, std::uint32_t last_move);
  // The record behind a tag, or nullptr for stock faces and unknown tags.
  const CutRecord* cutRecord(std::uint32_t tag) const;
  const std::vector<CutRecord>& cutRecords() const { return records_; }

  std::size_t dexelCount() const { return frame_.dexels(); }
  // Model memory: slots, interval pools and cut records, bytes.
  std::size_t bytes() const;

 private:
  friend class DexelEditor;  // src/dexel_editor.h: the cuts' write access

  TriDexel(const Stock& stock, const GridFrame& frame, int chunk_cells);

  Stock stock_;
  Stock local_stock_;
  GridFrame frame_;
  std::array<DexelGrid, 3> grids_;
  ChunkFlags chunks_;
  std::vector<CutRecord> records_;
};

}  // namespace dextwin::sim
