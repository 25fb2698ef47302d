// SpanUnion: the spans one row of rays gets from several sweeps, merged per ray before they are
// subtracted, so that overlapping sweeps (a pocket's neighbouring passes, a stream's consecutive
// moves) cost one subtraction per ray rather than one per sweep.
//
// Spans come in runs: neighbouring rays that a sweep gives the same span (a flat floor, a
// cylinder's wall seen along its axis). Where runs are long, the row is cut into stretches that
// the same runs cover and each stretch's union is formed once; where they are short (a ball's
// floor), ray by ray.
//
// Subtracting the union is subtracting the spans one after another, end attributes included:
// the same set is removed, and where two spans end at the same position the earlier span's end
// (normal and tag) is kept, as a later subtraction that only reaches an existing end leaves it.
// So runs must be added in the order their spans would have been subtracted.
#pragma once

#include "dextwin/sim/kernel/dexel.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

namespace dextwin::sim {

class SpanUnion {
 public:
  struct Span {
    DexelEnd lo, hi;  // lo.pos < hi.pos
  };
  // Rays iu0 .. iu1 of the row (iu0 <= iu1) all get `span`.
  struct Run {
    int iu0, iu1;
    Span span;
  };
  static constexpr int kInline = 4;
  // Runs at least this many rays long on average are merged stretch by stretch (sorting their
  // ends pays), shorter ones ray by ray.
  static constexpr int kStretchRays = 8;

  // Rays 0 .. count-1 of one row, all empty.
  explicit SpanUnion(int count) : rays_(static_cast<std::size_t>(count)) {}

  // Adds a run after every run added before it.
  void add(const Run& run) {
    runs_.push_back(run);
    rays_covered_ += run.iu1 - run.iu0 + 1;
  }
  bool empty() const { return runs_.empty(); }

  // Calls `sink(iu0, iu1, spans)` with the union's spans (std::span<const Span>: disjoint, in
  // order along the rays) for every ray iu0 .. iu1, until each ray has had its union; a ray may
  // get its spans in several calls, each call's after the one before. Empties the union.
  template <typename Sink>
  void flush(Sink&& sink) {
    if (rays_covered_ >= kStretchRays * static_cast<long>(runs_.size())) {
      byStretch(sink);
    } else {
      byRay(sink);
    }
    runs_.clear();
    rays_covered_ = 0;
  }

 private:
  struct Ray {
    int n = 0;
    Span s[kInline];
  };

  // The runs' ends cut the row into stretches that the same runs cover: one union each.
  template <typename Sink>
  void byStretch(Sink& sink) {
    bounds_.clear();
    for (const Run& r : runs_) {
      bounds_.push_back(r.iu0);
      bounds_.push_back(r.iu1 + 1);
    }
    std::sort(bounds_.begin(), bounds_.end());
    bounds_.erase(std::unique(bounds_.begin(), bounds_.end()), bounds_.end());
    // Runs by their first ray; the runs covering a stretch, in the order they were added.
    by_start_.resize(runs_.size());
    for (std::uint32_t i = 0; i < by_start_.size(); ++i) by_start_[i] = i;
    std::stable_sort(by_start_.begin(), by_start_.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return runs_[a].iu0 < runs_[b].iu0; });
    active_.clear();
    std::size_t next = 0;
    Ray merged;
    for (std::size_t b = 0; b + 1 < bounds_.size(); ++b) {
      const int x = bounds_[b], x_end = bounds_[b + 1] - 1;
      std::erase_if(active_, [&](std::uint32_t i) { return runs_[i].iu1 < x; });
      for (; next < by_start_.size() && runs_[by_start_[next]].iu0 == x; ++next) {
        active_.insert(std::upper_bound(active_.begin(), active_.end(), by_start_[next]),
                       by_start_[next]);
      }
      for (std::uint32_t i : active_) merge(merged, runs_[i].span, x, x_end, sink);
      drain(x, x_end, merged, sink);
    }
  }

  template <typename Sink>
  void byRay(Sink& sink) {
    int lo = static_cast<int>(rays_.size()), hi = -1;
    for (const Run& run : runs_) {
      for (int iu = run.iu0; iu <= run.iu1; ++iu) {
        merge(rays_[static_cast<std::size_t>(iu)], run.span, iu, iu, sink);
      }
      lo = std::min(lo, run.iu0);
      hi = std::max(hi, run.iu1);
    }
    for (int iu = lo; iu <= hi; ++iu) drain(iu, iu, rays_[static_cast<std::size_t>(iu)], sink);
  }

  // Adds s to the union r of rays iu0 .. iu1: spans that overlap or touch s join it (on a tie the
  // earlier span's end stays); a union of kInline disjoint spans goes to the sink first.
  template <typename Sink>
  static void merge(Ray& r, const Span& s, int iu0, int iu1, Sink& sink) {
    int i = 0;
    while (i < r.n && r.s[i].hi.pos < s.lo.pos) ++i;
    int j = i;
    while (j < r.n && r.s[j].lo.pos <= s.hi.pos) ++j;
    if (i == j) {
      if (r.n == kInline) {
        drain(iu0, iu1, r, sink);
        i = 0;
      }
      for (int t = r.n; t > i; --t) r.s[t] = r.s[t - 1];
      r.s[i] = s;
      ++r.n;
      return;
    }
    r.s[i] = {s.lo.pos < r.s[i].lo.pos ? s.lo : r.s[i].lo,
              s.hi.pos > r.s[j - 1].hi.pos ? s.hi : r.s[j - 1].hi};
    const int gone = j - i - 1;
    for (int t = j; t < r.n; ++t) r.s[t - gone] = r.s[t];
    r.n -= gone;
  }

  template <typename Sink>
  static void drain(int iu0, int iu1, Ray& r, Sink& sink) {
    if (r.n == 0) return;
    sink(iu0, iu1, std::span<const Span>(r.s, static_cast<std::size_t>(r.n)));
    r.n = 0;
  }

  std::vector<Run> runs_;
  long rays_covered_ = 0;
  std::vector<Ray> rays_;  // byRay's unions, empty between calls
  std::vector<int> bounds_;
  std::vector<std::uint32_t> by_start_, active_;  // indices into runs_
};

}  // namespace dextwin::sim
