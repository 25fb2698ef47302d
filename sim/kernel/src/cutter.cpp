#include "dextwin/sim/kernel/cutter.h"

#include "dexel_editor.h"
#include "dextwin/sim/kernel/normal_codec.h"
#include "part_sweep.h"

#include <tbb/blocked_range.h>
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

// Scratch of one worker: the hits of one row.
struct RowScratch {
  std::vector<RowHit> hits;
};

void runSetup(const Setup& s, int v_begin, int v_end, TriDexel& model, RowScratch& scratch,
              CutStats& stats) {
  const DexelEditor edit(model);
  DexelGrid& grid = edit.grid(s.grid);
  const GridFrame& frame = model.frame();
  const int k = s.grid;
  const double length = frame.rayLength(k);
  const bool general = s.sweep.method() == PartSweep::Method::General;
  scratch.hits.resize(static_cast<std::size_t>(s.u1 - s.u0 + 1));
  NormalEncoder enc0, enc1;
  for (int iv = std::max(v_begin, s.v0); iv <= std::min(v_end - 1, s.v1); ++iv) {
    const int n = s.sweep.intersectRow(frame, iv, s.u0, s.u1, scratch.hits.data());
    stats.ray_tests += static_cast<std::uint64_t>(s.u1 - s.u0 + 1);
    if (general) stats.general_rays += static_cast<std::uint64_t>(s.u1 - s.u0 + 1);
    // The row marks the chunks around the material its rays lost, not the whole span the tool
    // sweeps over them: a 1 ms move changes a crescent, and re-meshing costs what is marked.
    int changed_lo = std::numeric_limits<int>::max(), changed_hi = -1;
    std::uint32_t span_lo = std::numeric_limits<std::uint32_t>::max(), span_hi = 0;
    for (int h = 0; h < n; ++h) {
      const SweepHit& hit = scratch.hits[static_cast<std::size_t>(h)].hit;
      if (hit.t1 <= 0.0 || hit.t0 >= length) continue;
      const std::uint32_t q0 = frame.quantize(k, hit.t0);
      const std::uint32_t q1 = frame.quantize(k, hit.t1);
      if (q0 >= q1) continue;
      ++stats.ray_hits;
      const int iu = scratch.hits[static_cast<std::size_t>(h)].iu;
      // The material left behind faces into the swept volume: its normals are the sweep's
      // outward normals turned round.
      DexelGrid::ChangedSpan span;
      if (grid.subtract(iu, iv, q0, q1, enc0(-hit.n0), enc1(-hit.n1), s.tag, &span)) {
        ++stats.interval_updates;
        changed_lo = std::min(changed_lo, iu);
        changed_hi = std::max(changed_hi, iu);
        span_lo = std::min(span_lo, span.lo);
        span_hi = std::max(span_hi, span.hi);
      }
    }
    if (changed_hi >= 0) {
      edit.chunks().markSpan(k, changed_lo, changed_hi, iv, frame.position(k, span_lo),
                             frame.position(k, span_hi), frame.h_mm);
    }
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
    const auto runItem = [&](int item) {
      int k = 0;
      while (k < 2 && item >= block_base[k + 1]) ++k;
      const int blk = item - block_base[k];
      CutStats& st = item_stats[static_cast<std::size_t>(item)];
      RowScratch scratch;
      for (std::uint32_t idx : buckets[static_cast<std::size_t>(item)]) {
        runSetup(setups[idx], blk * rpb, (blk + 1) * rpb, model, scratch, st);
      }
    };
    if (options_.threads == 1) {
      for (int item = 0; item < work_items; ++item) runItem(item);
    } else {
      arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, work_items, 1),
                          [&](const tbb::blocked_range<int>& r) {
                            for (int item = r.begin(); item != r.end(); ++item) runItem(item);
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
