// DexelEditor: the cuts' write access to a TriDexel — its dexel grids and the flags of the
// chunks a change reaches. TriDexel hands out only const grids, so that nothing but cutting
// (cutter.cpp, revolved_cut.cpp) changes the model; whoever changes a ray marks its chunks.
#pragma once

#include "dextwin/sim/kernel/tri_dexel.h"

namespace dextwin::sim {

class DexelEditor {
 public:
  explicit DexelEditor(TriDexel& model) : model_(&model) {}

  DexelGrid& grid(int k) const { return model_->grids_[k]; }
  ChunkFlags& chunks() const { return model_->chunks_; }

 private:
  TriDexel* model_;
};

}  // namespace dextwin::sim
