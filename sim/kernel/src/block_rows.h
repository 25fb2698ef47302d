// BlockRows: the spans a sweep whose rows interpolate (PartSweep::interpolates(): the general
// method, capsules, polytopes) gives a block of neighbouring rows of one grid, searching fewer
// rays than row by row.
//
// The block's first row is searched (PartSweep::intersectRow, which along a row interpolates rays
// whose neighbours end on the same planes). Where that left more than a third of the rays it
// hit searched, the block goes by columns: the last row is searched too, and between two searched
// rows, a ray whose two neighbours in its column (the same iu) end on the same planes (onOnePlane)
// ends on them too, by the same convexity argument, and is interpolated; the other columns are
// searched in the middle row, and the halves are done alike. Surfaces swept along a grid axis are
// planes along it (a move along x makes every row of z rays and every column of y rays such a
// line), so the rows see them one way and the columns the other. Otherwise each row is searched as
// it is asked for, guessing its stretches from the row before's (RowBreaks); a table of the
// block's hits would cost more than it saves.
#pragma once

#include "part_sweep.h"

#include <cstdint>
#include <vector>

namespace dextwin::sim {

class BlockRows {
 public:
  // Rows v0 .. v1 (v0 <= v1), rays u0 .. u1 (u0 <= u1) of the grid along the sweep's ray axis.
  void start(const PartSweep& sweep, const GridFrame& frame, int ray_axis, int v0, int v1, int u0,
             int u1);

  // Row iv's hits (v0 <= iv <= v1) in runs of neighbours with the same span, in order, written
  // to `out` (room for u1 - u0 + 1); returns the runs' count. The same spans as
  // PartSweep::intersectRow gives the row, to its tolerance.
  int rowRuns(int iv, RowRun* out);

  // The rays searched since start(), and whether the block goes by columns.
  int searched() const { return searched_; }
  bool byColumns() const { return columns_; }

 private:
  enum : std::uint8_t { kMiss, kHit };

  std::size_t cell(int iv, int iu) const {
    return static_cast<std::size_t>(iv - v0_) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(iu - u0_);
  }
  // Row iv's `n` runs into the table.
  void put(int iv, const RowRun* runs, int n);
  // Searches row iv's rays lo .. hi.
  void searchRow(int iv, int lo, int hi);
  // Rows strictly between va and vb (both known) in the columns `cols` (ascending).
  void fill(int va, int vb, const std::vector<int>& cols, std::size_t depth);

  const PartSweep* sweep_ = nullptr;
  const GridFrame* frame_ = nullptr;
  int ga_ = 0, gv_ = 0;
  int v0_ = 0, u0_ = 0, width_ = 0;
  int searched_ = 0;
  bool columns_ = false;
  std::vector<RowRun> first_;  // the first row's runs
  int first_count_ = 0;
  std::vector<SweepHit> hits_;  // by columns: the block's hits, row by row
  std::vector<std::uint8_t> state_;
  std::vector<RowRun> runs_;            // one row's runs, as intersectRow gives them
  RowBreaks breaks_;                    // by rows: the row before's stretches, guesses for the next
  std::vector<std::vector<int>> need_;  // per bisection depth: the columns left to search
};

}  // namespace dextwin::sim
