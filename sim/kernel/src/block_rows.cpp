#include "block_rows.h"

#include <algorithm>

namespace dextwin::sim {

void BlockRows::start(const PartSweep& sweep, const GridFrame& frame, int ray_axis, int v0, int v1,
                      int u0, int u1) {
  sweep_ = &sweep;
  frame_ = &frame;
  ga_ = ray_axis;
  gv_ = axisV(ray_axis);
  v0_ = v0;
  u0_ = u0;
  width_ = u1 - u0 + 1;
  searched_ = 0;
  if (first_.size() < static_cast<std::size_t>(width_))
    first_.resize(static_cast<std::size_t>(width_));
  breaks_.before.clear();
  first_count_ = sweep.intersectRow(frame, v0, u0, u1, first_.data(), &searched_, &breaks_);
  std::swap(breaks_.before, breaks_.now);
  int hit_rays = 0;
  for (int r = 0; r < first_count_; ++r) {
    hit_rays +=
        first_[static_cast<std::size_t>(r)].iu1 - first_[static_cast<std::size_t>(r)].iu0 + 1;
  }
  // By columns where the row searched more than a third of the rays it hit.
  columns_ = v1 > v0 && 3 * searched_ > hit_rays && hit_rays > 0;
  if (!columns_) return;
  const std::size_t cells =
      static_cast<std::size_t>(v1 - v0 + 1) * static_cast<std::size_t>(width_);
  hits_.resize(cells);
  state_.assign(cells, kMiss);
  if (runs_.size() < static_cast<std::size_t>(width_))
    runs_.resize(static_cast<std::size_t>(width_));
  put(v0, first_.data(), first_count_);
  searchRow(v1, u0, u1);
  // One list per bisection depth, made before any is referred to (at most log2(rows) + 2).
  if (need_.size() < 34) need_.resize(34);
  std::vector<int>& all = need_[0];
  all.resize(static_cast<std::size_t>(width_));
  for (int iu = u0; iu <= u1; ++iu) all[static_cast<std::size_t>(iu - u0)] = iu;
  fill(v0, v1, all, 1);
}

void BlockRows::put(int iv, const RowRun* runs, int n) {
  for (int r = 0; r < n; ++r) {
    for (int iu = runs[r].iu0; iu <= runs[r].iu1; ++iu) {
      hits_[cell(iv, iu)] = runs[r].hit;
      state_[cell(iv, iu)] = kHit;
    }
  }
}

void BlockRows::searchRow(int iv, int lo, int hi) {
  put(iv, runs_.data(), sweep_->intersectRow(*frame_, iv, lo, hi, runs_.data(), &searched_));
}

void BlockRows::fill(int va, int vb, const std::vector<int>& cols, std::size_t depth) {
  if (vb - va < 2 || cols.empty()) return;
  const int vm = va + (vb - va) / 2;
  std::vector<int>& need = need_[depth];
  need.clear();
  const double dv = frame_->node(vb) - frame_->node(va);
  const double w = 1.0 / (vb - va);
  for (const int iu : cols) {
    if (state_[cell(va, iu)] == kHit && state_[cell(vb, iu)] == kHit) {
      const SweepHit& a = hits_[cell(va, iu)];
      const SweepHit& b = hits_[cell(vb, iu)];
      Vec3 d0(0.0), d1(0.0);
      d0[gv_] = d1[gv_] = dv;
      d0[ga_] = b.t0 - a.t0;
      d1[ga_] = b.t1 - a.t1;
      if (onOnePlane(a.n0, b.n0, d0) && onOnePlane(a.n1, b.n1, d1)) {
        for (int iv = va + 1; iv < vb; ++iv) {
          const double f = (iv - va) * w;
          SweepHit mid = a;
          mid.t0 = a.t0 + (b.t0 - a.t0) * f;
          mid.t1 = a.t1 + (b.t1 - a.t1) * f;
          hits_[cell(iv, iu)] = mid;
          state_[cell(iv, iu)] = kHit;
        }
        continue;
      }
    }
    need.push_back(iu);
  }
  // The middle row's rays in the columns left, searched in runs of neighbouring columns.
  for (std::size_t i = 0; i < need.size();) {
    std::size_t j = i;
    while (j + 1 < need.size() && need[j + 1] == need[j] + 1) ++j;
    searchRow(vm, need[i], need[j]);
    i = j + 1;
  }
  // `need` is this depth's: the halves use the deeper ones.
  fill(va, vm, need_[depth], depth + 1);
  fill(vm, vb, need_[depth], depth + 1);
}

int BlockRows::rowRuns(int iv, RowRun* out) {
  if (!columns_) {
    if (iv != v0_) {
      const int n =
          sweep_->intersectRow(*frame_, iv, u0_, u0_ + width_ - 1, out, &searched_, &breaks_);
      std::swap(breaks_.before, breaks_.now);
      return n;
    }
    std::copy_n(first_.begin(), first_count_, out);
    return first_count_;
  }
  int n = 0;
  for (int i = 0; i < width_; ++i) {
    const std::size_t c = cell(iv, u0_ + i);
    if (state_[c] != kHit) continue;
    const int iu = u0_ + i;
    if (n > 0 && out[n - 1].iu1 == iu - 1 && out[n - 1].hit == hits_[c]) {
      out[n - 1].iu1 = iu;
    } else {
      out[n++] = {iu, iu, hits_[c]};
    }
  }
  return n;
}

}  // namespace dextwin::sim
