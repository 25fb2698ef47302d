// SpanUnion: the spans one row of rays gets from several sweeps, merged per ray before they are
// subtracted, so that overlapping sweeps (a pocket's neighbouring passes, a stream's consecutive
// moves) cost one subtraction per ray rather than one per sweep.
//
// Subtracting the union is subtracting the spans one after another, end attributes included:
// the same set is removed, and where two spans end at the same position the earlier span's end
// (normal and tag) is kept, as a later subtraction that only reaches an existing end leaves it.
// So spans must be added in the order they would have been subtracted, and a ray that holds
// kInline disjoint spans is handed to the sink before the next one is added.
#pragma once

#include "dextwin/sim/kernel/dexel.h"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

namespace dextwin::sim {

class SpanUnion {
 public:
  struct Span {
    DexelEnd lo, hi;  // lo.pos < hi.pos
  };
  static constexpr int kInline = 4;

  // Rays 0 .. count-1 of one row, all empty.
  explicit SpanUnion(int count) : rays_(static_cast<std::size_t>(count)) {}

  // Adds span s (s.lo.pos < s.hi.pos) to ray iu; `sink(iu, span)` takes a full ray's spans first.
  template <typename Sink>
  void add(int iu, const Span& s, Sink&& sink) {
    Ray& r = rays_[static_cast<std::size_t>(iu)];
    // Spans i .. j-1 overlap or touch s.
    int i = 0;
    while (i < r.n && r.s[i].hi.pos < s.lo.pos) ++i;
    int j = i;
    while (j < r.n && r.s[j].lo.pos <= s.hi.pos) ++j;
    if (i == j) {
      if (r.n == kInline) {
        drain(iu, r, sink);
        i = 0;
      }
      std::copy_backward(r.s + i, r.s + r.n, r.s + r.n + 1);
      r.s[i] = s;
      ++r.n;
    } else {
      // On a tie the earlier span's end stays.
      const Span merged{s.lo.pos < r.s[i].lo.pos ? s.lo : r.s[i].lo,
                        s.hi.pos > r.s[j - 1].hi.pos ? s.hi : r.s[j - 1].hi};
      r.s[i] = merged;
      for (int t = j; t < r.n; ++t) r.s[t - (j - i - 1)] = r.s[t];
      r.n = static_cast<std::uint8_t>(r.n - (j - i - 1));
    }
    lo_ = std::min(lo_, iu);
    hi_ = std::max(hi_, iu);
  }

  // Hands every ray's spans to `sink(iu, span)`, in ray order and along each ray, and empties
  // the union.
  template <typename Sink>
  void flush(Sink&& sink) {
    for (int iu = lo_; iu <= hi_; ++iu) drain(iu, rays_[static_cast<std::size_t>(iu)], sink);
    lo_ = std::numeric_limits<int>::max();
    hi_ = -1;
  }

 private:
  struct Ray {
    std::uint8_t n = 0;
    Span s[kInline];
  };

  template <typename Sink>
  static void drain(int iu, Ray& r, Sink& sink) {
    for (int t = 0; t < r.n; ++t) sink(iu, r.s[t]);
    r.n = 0;
  }

  std::vector<Ray> rays_;
  int lo_ = std::numeric_limits<int>::max(), hi_ = -1;  // rays that may hold spans
};

}  // namespace dextwin::sim
