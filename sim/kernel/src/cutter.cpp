#include "dextwin/sim/kernel/cutter.h"

#include "block_rows.h"
#include "dexel_editor.h"
#include "dextwin/sim/kernel/normal_codec.h"
#include "part_sweep.h"
#include "span_union.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <deque>
#include <limits>
#include <vector>

namespace dextwin::sim {
namespace {

// One part of one move, set up for the rays of one grid.
struct Setup {
  PartSweep sweep;
  int grid;
  int u0, u1, v0, v1;  // ray index ranges under the sweep's bounds
  std::uint32_t tag;
};

// Caches the code of the last normal: neighbouring rays often share one (flat floors).
class NormalEncoder {
 public:
  std::uint32_t operator()(const Vec3& n) {
    if (n != last_) {
      last_ = n;
      code_ = encodeNormal(n);
    }
    return code_;
  }

 private:
  Vec3 last_{0.0};
  std::uint32_t code_ = encodeNormal(Vec3(0.0));
};

// Scratch of one worker: the runs of one row's hits, a block of rows of a sweep that
// interpolates, the union of a row's spans, and per row of a block the runs waiting for it.
struct RowScratch {
  explicit RowScratch(int count_u) : runs(static_cast<std::size_t>(count_u)), spans(count_u) {}
  std::vector<RowRun> runs;
  BlockRows block;
  SpanUnion spans;
  std::vector<std::vector<SpanUnion::Run>> row_runs;
  std::vector<int> crossing;  // per row of the block: the sweeps crossing it
};

// Where one row's rays lost material, marked for re-meshing: the chunks around each run of
// changed rays, not the whole span the tools sweep over the row (a 1 ms move changes a
// crescent, and re-meshing costs what is marked). Changes more than a chunk apart along the row
// are marked apart.
class RowChanges {
 public:
  RowChanges(const DexelEditor& edit, int k, int iv)
      : edit_(edit), k_(k), iv_(iv), gap_(edit.chunks().chunkCells()) {}

  void add(int iu, const DexelGrid::ChangedSpan& span) {
    if (u_hi_ >= 0 && (iu > u_hi_ + gap_ || iu < u_lo_ - gap_)) finish();
    u_lo_ = std::min(u_lo_, iu);
    u_hi_ = std::max(u_hi_, iu);
    span_lo_ = std::min(span_lo_, span.lo);
    span_hi_ = std::max(span_hi_, span.hi);
  }
  // Marks the run of changes held.
  void finish() {
    if (u_hi_ < 0) return;
    const GridFrame& frame = edit_.grid(k_).frame();
    edit_.chunks().markSpan(k_, u_lo_, u_hi_, iv_, frame.position(k_, span_lo_),
                            frame.position(k_, span_hi_), frame.h_mm);
    u_lo_ = std::numeric_limits<int>::max();
    u_hi_ = -1;
    span_lo_ = std::numeric_limits<std::uint32_t>::max();
    span_hi_ = 0;
  }

 private:
  const DexelEditor& edit_;
  int k_, iv_, gap_;
  int u_lo_ = std::numeric_limits<int>::max(), u_hi_ = -1;
  std::uint32_t span_lo_ = std::numeric_limits<std::uint32_t>::max(), span_hi_ = 0;
};

// The runs of sweep `s` on one row, quantized, each handed to `take(run)`.
template <typename Take>
void takeRuns(const Setup& s, const GridFrame& frame, std::span<const RowRun> runs,
              NormalEncoder& enc0, NormalEncoder& enc1, CutStats& stats, Take&& take) {
  const int k = s.grid;
  const double length = frame.rayLength(k);
  for (const RowRun& run : runs) {
    const SweepHit& hit = run.hit;
    if (hit.t1 <= 0.0 || hit.t0 >= length) continue;
    const std::uint32_t q0 = frame.quantize(k, hit.t0);
    const std::uint32_t q1 = frame.quantize(k, hit.t1);
    if (q0 >= q1) continue;
    stats.ray_hits += static_cast<std::uint64_t>(run.iu1 - run.iu0 + 1);
    // The material left behind faces into the swept volume: its normals are the sweep's
    // outward normals turned round.
    take(
        SpanUnion::Run{run.iu0, run.iu1, {{q0, enc0(-hit.n0), s.tag}, {q1, enc1(-hit.n1), s.tag}}});
  }
}

// Cuts rows [v_begin, v_end) of one grid with the sweeps `setups[bucket[...]]`, in that order,
// sweep by sweep over the block (the rows of a sweep that interpolates are found together,
// block_rows.h). A row that several sweeps cross subtracts the union of their spans per ray
// (span_union.h), which is the same as subtracting them one after another; a row that one
// sweep crosses, or every row when not merging, subtracts each sweep's spans as they come. Rows
// are independent, so each row sees its sweeps in the bucket's order either way.
void runRows(std::span<const Setup> setups, std::span<const std::uint32_t> bucket, int k,
             int v_begin, int v_end, bool merge, TriDexel& model, RowScratch& scratch,
             CutStats& stats) {
  const DexelEditor edit(model);
  DexelGrid& grid = edit.grid(k);
  const GridFrame& frame = model.frame();
  NormalEncoder enc0, enc1;
  const auto rows = static_cast<std::size_t>(v_end - v_begin);
  std::vector<int>& crossing = scratch.crossing;
  crossing.assign(rows, 0);
  for (std::uint32_t idx : bucket) {
    const Setup& s = setups[idx];
    for (int iv = std::max(v_begin, s.v0); iv <= std::min(v_end - 1, s.v1); ++iv) {
      ++crossing[static_cast<std::size_t>(iv - v_begin)];
    }
  }
  if (scratch.row_runs.size() < rows) scratch.row_runs.resize(rows);
  std::vector<RowChanges> changes;
  changes.reserve(rows);
  for (int iv = v_begin; iv < v_end; ++iv) changes.emplace_back(edit, k, iv);
  const auto subtract = [&](int iv, int iu0, int iu1, std::span<const SpanUnion::Span> spans) {
    RowChanges& row_changes = changes[static_cast<std::size_t>(iv - v_begin)];
    for (int iu = iu0; iu <= iu1; ++iu) {
      for (const SpanUnion::Span& span : spans) {
        DexelGrid::ChangedSpan changed;
        if (grid.subtract(iu, iv, span.lo, span.hi, &changed)) {
          ++stats.interval_updates;
          row_changes.add(iu, changed);
        }
      }
    }
  };
  // One sweep's runs on row iv: subtracted now, or kept for the row's union.
  const auto takeRow = [&](const Setup& s, int iv, std::span<const RowRun> runs) {
    const auto r = static_cast<std::size_t>(iv - v_begin);
    if (crossing[r] == 1 || !merge) {
      takeRuns(s, frame, runs, enc0, enc1, stats, [&](const SpanUnion::Run& run) {
        subtract(iv, run.iu0, run.iu1, std::span(&run.span, 1));
      });
    } else {
      takeRuns(s, frame, runs, enc0, enc1, stats,
               [&](const SpanUnion::Run& run) { scratch.row_runs[r].push_back(run); });
    }
  };
  for (std::uint32_t idx : bucket) {
    const Setup& s = setups[idx];
    const int lo = std::max(v_begin, s.v0), hi = std::min(v_end - 1, s.v1);
    if (lo > hi) continue;
    const auto rays =
        static_cast<std::uint64_t>(hi - lo + 1) * static_cast<std::uint64_t>(s.u1 - s.u0 + 1);
    stats.ray_tests += rays;
    if (s.sweep.interpolates()) {
      scratch.block.start(s.sweep, frame, k, lo, hi, s.u0, s.u1);
      for (int iv = lo; iv <= hi; ++iv) {
        const int n = scratch.block.rowRuns(iv, scratch.runs.data());
        takeRow(s, iv, std::span(scratch.runs.data(), static_cast<std::size_t>(n)));
      }
      if (s.sweep.method() == PartSweep::Method::General) {
        stats.general_rays += rays;
        stats.general_searched += static_cast<std::uint64_t>(scratch.block.searched());
      }
    } else {
      for (int iv = lo; iv <= hi; ++iv) {
        const int n = s.sweep.intersectRow(frame, iv, s.u0, s.u1, scratch.runs.data());
        takeRow(s, iv, std::span(scratch.runs.data(), static_cast<std::size_t>(n)));
      }
    }
  }
  for (std::size_t r = 0; r < rows; ++r) {
    std::vector<SpanUnion::Run>& waiting = scratch.row_runs[r];
    if (!waiting.empty()) {
      for (const SpanUnion::Run& run : waiting) scratch.spans.add(run);
      waiting.clear();
      const int iv = v_begin + static_cast<int>(r);
      scratch.spans.flush([&](int iu0, int iu1, std::span<const SpanUnion::Span> spans) {
        subtract(iv, iu0, iu1, spans);
      });
    }
    changes[r].finish();
  }
}

}  // namespace

CutStats& CutStats::operator+=(const CutStats& o) {
  moves += o.moves;
  sweeps += o.sweeps;
  ray_tests += o.ray_tests;
  ray_hits += o.ray_hits;
  interval_updates += o.interval_updates;
  general_rays += o.general_rays;
  general_searched += o.general_searched;
  return *this;
}

Cutter::Cutter(const CutterOptions& options) : options_(options) {
  options_.threads = std::max(1, options_.threads);
  options_.batch_moves = std::max<std::size_t>(1, options_.batch_moves);
  // Work items must not share interval pools: whole pool blocks of rows each.
  const int pool = DexelGrid::kRowsPerPool;
  options_.rows_per_block = std::max(pool, (options_.rows_per_block + pool - 1) / pool * pool);
}

CutStats Cutter::cut(TriDexel& model, std::span<const PlacedMove> moves) const {
  CutStats total;
  total.moves = moves.size();
  const GridFrame& frame = model.frame();
  const int rpb = options_.rows_per_block;
  std::array<int, 3> blocks;
  std::array<int, 3> block_base;
  int work_items = 0;
  for (int k = 0; k < 3; ++k) {
    blocks[k] = (model.grid(k).countV() + rpb - 1) / rpb;
    block_base[k] = work_items;
    work_items += blocks[k];
  }
  tbb::task_arena arena(options_.threads);
  // One scratch per worker, for the widest grid's rows.
  int max_u = 0;
  for (int k = 0; k < 3; ++k) max_u = std::max(max_u, model.grid(k).countU());
  RowScratch serial_scratch(options_.threads == 1 ? max_u : 0);
  tbb::enumerable_thread_specific<RowScratch> scratches([max_u] { return RowScratch(max_u); });
  // The lattice with a margin of two cells, so that a part's cut ends lie clear of every ray.
  Aabb lattice;
  for (int k = 0; k < 3; ++k) {
    lattice.lo[k] = -2.0 * frame.h_mm;
    lattice.hi[k] = frame.rayLength(k) + 2.0 * frame.h_mm;
  }

  for (std::size_t first = 0; first < moves.size(); first += options_.batch_moves) {
    const std::size_t last = std::min(moves.size(), first + options_.batch_moves);
    std::vector<Setup> setups;
    std::deque<ConvexPart> parts;  // the setups' parts, cut back to the lattice (stable addresses)
    std::vector<std::vector<std::uint32_t>> buckets(static_cast<std::size_t>(work_items));
    for (std::size_t mi = first; mi < last; ++mi) {
      const PlacedMove& move = moves[mi];
      const Vec3 from = model.toLocal(move.from_mm);
      const Vec3 to = model.toLocal(move.to_mm);
      for (const ConvexPart& whole : move.tool->parts) {
        // Only what can reach the lattice: a tilted tool's shank above the stock would otherwise
        // widen its sweep's rows by the shank's lean. Other parts, and frusta left whole, are
        // used as they are (no copy per move).
        const ConvexPart* cut = &whole;
        if (const auto* f = std::get_if<Frustum>(&whole.shape)) {
          const std::optional<Frustum> within = frustumWithin(*f, move.rotation, from, to, lattice);
          if (!within) continue;
          if (within->z0 != f->z0 || within->z1 != f->z1) {
            cut = &parts.emplace_back(ConvexPart{*within, whole.tooth_slot});
          }
        }
        const ConvexPart& part = *cut;
        for (int k = 0; k < 3; ++k) {
          PartSweep sweep(part, move.rotation, from, to, k);
          const Aabb& b = sweep.bounds();
          if (b.hi[k] < 0.0 || b.lo[k] > frame.rayLength(k)) continue;
          const int u = axisU(k), v = axisV(k);
          int u0, u1, v0, v1;
          frame.nodeRange(u, b.lo[u], b.hi[u], u0, u1);
          frame.nodeRange(v, b.lo[v], b.hi[v], v0, v1);
          if (u0 > u1 || v0 > v1) continue;
          const auto idx = static_cast<std::uint32_t>(setups.size());
          setups.push_back({std::move(sweep), k, u0, u1, v0, v1, move.first_tag + part.tooth_slot});
          for (int blk = v0 / rpb; blk <= v1 / rpb; ++blk) {
            buckets[static_cast<std::size_t>(block_base[k] + blk)].push_back(idx);
          }
        }
      }
    }
    total.sweeps += setups.size();

    std::vector<CutStats> item_stats(static_cast<std::size_t>(work_items));
    const auto runItem = [&](int item, RowScratch& scratch) {
      int k = 0;
      while (k < 2 && item >= block_base[k + 1]) ++k;
      const int blk = item - block_base[k];
      const std::vector<std::uint32_t>& bucket = buckets[static_cast<std::size_t>(item)];
      if (bucket.empty()) return;
      runRows(setups, bucket, k, blk * rpb, std::min((blk + 1) * rpb, model.grid(k).countV()),
              options_.merge_spans, model, scratch, item_stats[static_cast<std::size_t>(item)]);
    };
    if (options_.threads == 1) {
      for (int item = 0; item < work_items; ++item) runItem(item, serial_scratch);
    } else {
      arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, work_items, 1),
                          [&](const tbb::blocked_range<int>& r) {
                            RowScratch& scratch = scratches.local();
                            for (int item = r.begin(); item != r.end(); ++item) {
                              runItem(item, scratch);
                            }
                          });
      });
    }
    for (const CutStats& st : item_stats) {
      CutStats s = st;
      s.moves = 0;
      total += s;
    }
  }
  return total;
}

}  // namespace dextwin::sim
