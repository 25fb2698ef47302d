#include "dextwin/sim/kernel/tri_dexel.h"

#include "dextwin/sim/core/format.h"

#include <cassert>

namespace dextwin::sim {

Result<TriDexel> TriDexel::create(const Stock& stock, const TriDexelSettings& settings) {
  for (int k = 0; k < 3; ++k) {
    const double o = settings.grid_offset_cells[k];
    if (!(o >= 0.0 && o < 1.0)) {
      return Error{"settings.grid_offset_cells." + std::string(1, "xyz"[k]) + ": " +
                   formatNumber(o) + " is outside [0, 1)"};
    }
  }
  if (settings.chunk_cells < 4 || settings.chunk_cells > 62) {
    return Error{"chunk_cells: " + std::to_string(settings.chunk_cells) +
                 " is outside 4 ... 62 (a chunk and its mesh window must fit 64 nodes)"};
  }
  auto frame = GridFrame::fit(stock.bounds(), settings.resolution_mm, settings.grid_offset_cells,
                              settings.max_dexels);
  if (!frame) return frame.error();
  return TriDexel(stock, *frame, settings.chunk_cells);
}

TriDexel::TriDexel(const Stock& stock, const GridFrame& frame, int chunk_cells)
    : stock_(stock),
      local_stock_(stock.translated(-frame.origin_mm)),
      frame_(frame),
      grids_{DexelGrid(0, frame, local_stock_), DexelGrid(1, frame, local_stock_),
             DexelGrid(2, frame, local_stock_)},
      chunks_(frame.cells, chunk_cells) {}

std::uint32_t TriDexel::addCutRecord(const CutRecord& record) {
  records_.push_back(record);
  return static_cast<std::uint32_t>(kFirstCutTag + records_.size() - 1);
}

void TriDexel::extendCutRecord(std::uint32_t tag, std::uint32_t last_move) {
  assert(tag >= kFirstCutTag && tag - kFirstCutTag < records_.size());
  records_[tag - kFirstCutTag].last_move = last_move;
}

const CutRecord* TriDexel::cutRecord(std::uint32_t tag) const {
  if (tag < kFirstCutTag || tag - kFirstCutTag >= records_.size()) return nullptr;
  return &records_[tag - kFirstCutTag];
}

std::vector<glm::ivec3> TriDexel::takeDirtyChunks() {
  std::vector<glm::ivec3> dirty = chunks_.dirtyChunks();
  chunks_.clear();
  return dirty;
}

std::size_t TriDexel::bytes() const {
  std::size_t b = records_.capacity() * sizeof(CutRecord) + chunks_.size();
  for (const DexelGrid& g : grids_) b += g.bytes();
  return b;
}

}  // namespace dextwin::sim
