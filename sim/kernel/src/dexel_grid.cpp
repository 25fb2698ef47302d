#include "dextwin/sim/kernel/dexel_grid.h"

#include "dextwin/sim/kernel/normal_codec.h"
#include "interval_arena.h"
#include "page_buffer.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <new>
#include <stdexcept>

namespace dextwin::sim {
namespace {

int capacityClass(std::size_t n) {
  return n <= 1 ? 0 : static_cast<int>(std::bit_width(n - 1));
}

// a[0..n) minus (q0, q1) into out (room for n + 1); returns the new count.
std::size_t subtractInto(const DexelInterval* a, std::size_t n, std::uint32_t q0, std::uint32_t q1,
                         const DexelEnd& e0, const DexelEnd& e1, DexelInterval* out) {
  std::size_t m = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const DexelInterval& iv = a[i];
    if (iv.hi.pos <= q0 || iv.lo.pos >= q1) {
      out[m++] = iv;
      continue;
    }
    if (iv.lo.pos < q0) out[m++] = {iv.lo, e0};
    if (iv.hi.pos > q1) out[m++] = {e1, iv.hi};
  }
  return m;
}

int encodeSpans(const GridFrame& f, int axis, const StockSpan* spans, int n,
                DexelGrid::Scratch& out) {
  int m = 0;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t q0 = f.quantize(axis, spans[i].t0);
    const std::uint32_t q1 = f.quantize(axis, spans[i].t1);
    if (q0 >= q1) continue;
    out[m++] = {{q0, encodeNormal(spans[i].n0), spans[i].tag0},
                {q1, encodeNormal(spans[i].n1), spans[i].tag1}};
  }
  return m;
}

}  // namespace

struct DexelGrid::Storage {
  explicit Storage(std::size_t slot_bytes) : slots(slot_bytes) {}
  PageBuffer slots;
  IntervalArena arena;
};

DexelGrid::~DexelGrid() = default;
DexelGrid::DexelGrid(DexelGrid&&) noexcept = default;
DexelGrid& DexelGrid::operator=(DexelGrid&&) noexcept = default;

std::uint32_t DexelGrid::allocate(Pool& pool, int cls) {
  if (pool.free_head[cls] != Pool::kNone) {
    const std::uint32_t off = pool.free_head[cls];
    pool.free_head[cls] = intervals_[off].lo.pos;
    return off;
  }
  const std::uint32_t n = std::uint32_t{1} << cls;
  if (n > kChunkIntervals) return storage_->arena.take(n);
  if (pool.end - pool.next < n) {  // the rest of the chunk is too small: a new chunk
    pool.next = storage_->arena.take(kChunkIntervals);
    pool.end = pool.next + kChunkIntervals;
  }
  const std::uint32_t off = pool.next;
  pool.next += n;
  return off;
}

DexelGrid::DexelGrid(int axis, const GridFrame& frame, const Stock& local_stock)
    : axis_(axis),
      frame_(frame),
      stock_(local_stock),
      nu_(frame.cells[axisU(axis)]),
      nv_(frame.cells[axisV(axis)]),
      storage_(std::make_unique<Storage>(rayCount() * sizeof(Slot))),
      slots_(static_cast<Slot*>(storage_->slots.data())),
      intervals_(storage_->arena.base()),
      pools_(static_cast<std::size_t>((nv_ + kRowsPerPool - 1) / kRowsPerPool)) {
  if (const auto* box = std::get_if<BoxShape>(&stock_.shape())) {
    box_ = true;
    const int u = axisU(axis), v = axisV(axis);
    // Rays in the half-open box [min, max) across the ray, as Stock::raySpans has it.
    // The same comparisons as raySpans makes, so rounding in nodeRange cannot move a face.
    const auto halfOpen = [&](int axis_index, double lo, double hi, int& i0, int& i1) {
      frame_.nodeRange(axis_index, lo, hi, i0, i1);
      const int n = frame_.cells[axis_index];
      while (i0 > 0 && frame_.node(i0 - 1) >= lo) --i0;
      while (i0 < n && frame_.node(i0) < lo) ++i0;
      while (i1 + 1 < n && frame_.node(i1 + 1) < hi) ++i1;
      while (i1 >= 0 && frame_.node(i1) >= hi) --i1;
    };
    halfOpen(u, box->min_mm[u], box->max_mm[u], box_u0_, box_u1_);
    halfOpen(v, box->min_mm[v], box->max_mm[v], box_v0_, box_v1_);
    StockSpan spans[2];
    Vec3 p(0.0);
    p[u] = frame_.node(std::max(0, box_u0_));
    p[v] = frame_.node(std::max(0, box_v0_));
    if (stock_.raySpans(axis, p, spans) == 1) {
      box_interval_ = {
          {frame_.quantize(axis, spans[0].t0), encodeNormal(spans[0].n0), spans[0].tag0},
          {frame_.quantize(axis, spans[0].t1), encodeNormal(spans[0].n1), spans[0].tag1}};
    } else {
      box_u1_ = box_u0_ - 1;  // no ray inside
    }
  } else if (const int j = stock_.latticeAxis(); j >= 0) {
    cyl_j_ = j;
    const int u = axisU(axis), v = axisV(axis);
    if (j != axis) {
      const int m = 3 - j - axis;
      cyl_m_is_u_ = m == u;
      const int nm = frame_.cells[m], nj = frame_.cells[j];
      cyl_slab_.resize(static_cast<std::size_t>(nj));
      int inside = -1;
      for (int i = 0; i < nj; ++i) {
        Vec3 p(0.0);
        p[j] = frame_.node(i);
        // In the slab iff some offset gives spans there: test with the ray through the axis.
        const auto& cyl = std::get<CylinderShape>(stock_.shape());
        p[m] = cyl.base_center_mm[m];
        StockSpan spans[2];
        cyl_slab_[static_cast<std::size_t>(i)] = stock_.raySpans(axis, p, spans) > 0 ? 1 : 0;
        if (cyl_slab_[static_cast<std::size_t>(i)] && inside < 0) inside = i;
      }
      cyl_count_.assign(static_cast<std::size_t>(nm), 0);
      cyl_intervals_.resize(static_cast<std::size_t>(nm));
      if (inside >= 0) {
        for (int i = 0; i < nm; ++i) {
          Vec3 p(0.0);
          p[j] = frame_.node(inside);
          p[m] = frame_.node(i);
          StockSpan spans[2];
          const int n = stock_.raySpans(axis, p, spans);
          cyl_count_[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(
              encodeSpans(frame_, axis, spans, n, cyl_intervals_[static_cast<std::size_t>(i)]));
        }
      }
    } else {
      // Every ray inside holds the interval of a ray in the wall (the middle of a tube's).
      const auto& cyl = std::get<CylinderShape>(stock_.shape());
      Vec3 p(0.0);
      p[u] = cyl.base_center_mm[u] + 0.5 * (cyl.radius_mm + cyl.inner_radius_mm);
      p[v] = cyl.base_center_mm[v];
      StockSpan spans[2];
      Scratch s;
      if (stock_.raySpans(axis, p, spans) == 1 && encodeSpans(frame_, axis, spans, 1, s) == 1) {
        cyl_axial_ = s[0];
        cyl_axial_set_ = true;
      }
    }
  }
}

Vec3 DexelGrid::rayPoint(int iu, int iv) const {
  Vec3 p(0.0);
  p[axisU(axis_)] = frame_.node(iu);
  p[axisV(axis_)] = frame_.node(iv);
  return p;
}

int DexelGrid::stockIntervals(int iu, int iv, Scratch& out) const {
  if (box_) {
    if (iu < box_u0_ || iu > box_u1_ || iv < box_v0_ || iv > box_v1_) return 0;
    out[0] = box_interval_;
    return 1;
  }
  if (cyl_j_ >= 0 && cyl_j_ != axis_) {
    const int mi = cyl_m_is_u_ ? iu : iv, ji = cyl_m_is_u_ ? iv : iu;
    if (!cyl_slab_[static_cast<std::size_t>(ji)]) return 0;
    const int n = cyl_count_[static_cast<std::size_t>(mi)];
    for (int i = 0; i < n; ++i) out[i] = cyl_intervals_[static_cast<std::size_t>(mi)][i];
    return n;
  }
  StockSpan spans[2];
  const int n = stock_.raySpans(axis_, rayPoint(iu, iv), spans);
  if (cyl_j_ == axis_ && n == 1 && cyl_axial_set_) {
    if (frame_.quantize(axis_, spans[0].t0) >= frame_.quantize(axis_, spans[0].t1)) return 0;
    out[0] = cyl_axial_;
    return 1;
  }
  return encodeSpans(frame_, axis_, spans, n, out);
}

std::span<const DexelInterval> DexelGrid::ray(int iu, int iv, Scratch& scratch) const {
  const Slot& s = slot(iu, iv);
  if (s.state == kPristine) {
    return {scratch.data(), static_cast<std::size_t>(stockIntervals(iu, iv, scratch))};
  }
  return {intervals_ + s.offset, s.count};
}

bool DexelGrid::subtract(int iu, int iv, const DexelEnd& e0, const DexelEnd& e1,
                         ChangedSpan* changed) {
  const std::uint32_t q0 = e0.pos, q1 = e1.pos;
  assert(q0 < q1);
  Slot& s = slot(iu, iv);
  Pool& pool = pools_[static_cast<std::size_t>(iv / kRowsPerPool)];

  if (s.state == kPristine && box_) {
    // A box ray holds one stock interval or none: the result in closed form.
    if (iu < box_u0_ || iu > box_u1_ || iv < box_v0_ || iv > box_v1_) return false;
    const DexelInterval& b = box_interval_;
    if (b.hi.pos <= q0 || b.lo.pos >= q1) return false;
    if (changed) *changed = {std::max(q0, b.lo.pos), std::min(q1, b.hi.pos)};
    const bool left = b.lo.pos<q0, right = b.hi.pos> q1;
    s.state = kStored;
    s.count = static_cast<std::uint16_t>(int{left} + int{right});
    if (s.count == 0) {
      s.cap_log2 = kNoBlock;
      return true;
    }
    const int cls = s.count == 2 ? 1 : 0;
    s.offset = allocate(pool, cls);
    s.cap_log2 = static_cast<std::uint8_t>(cls);
    DexelInterval* dst = intervals_ + s.offset;
    if (left) *dst++ = {b.lo, e0};
    if (right) *dst = {e1, b.hi};
    return true;
  }
  if (s.state == kPristine) {
    Scratch stock;
    const int n = stockIntervals(iu, iv, stock);
    DexelInterval result[3];
    const std::size_t m =
        subtractInto(stock.data(), static_cast<std::size_t>(n), q0, q1, e0, e1, result);
    if (m == static_cast<std::size_t>(n) && std::equal(result, result + m, stock.data())) {
      return false;  // the cut missed the stock on this ray: stay pristine
    }
    if (changed) {  // the stock intervals the cut reaches, clipped to it
      *changed = {q1, q0};
      for (int t = 0; t < n; ++t) {
        const DexelInterval& x = stock[static_cast<std::size_t>(t)];
        if (x.hi.pos <= q0 || x.lo.pos >= q1) continue;
        changed->lo = std::min(changed->lo, std::max(q0, x.lo.pos));
        changed->hi = std::max(changed->hi, std::min(q1, x.hi.pos));
      }
    }
    s.state = kStored;
    s.count = static_cast<std::uint16_t>(m);
    if (m == 0) {
      s.cap_log2 = kNoBlock;
      return true;
    }
    const int cls = capacityClass(m);
    s.offset = allocate(pool, cls);
    s.cap_log2 = static_cast<std::uint8_t>(cls);
    DexelInterval* dst = intervals_ + s.offset;
    for (std::size_t i = 0; i < m; ++i) dst[i] = result[i];  // a few: no memmove call
    return true;
  }

  const std::size_t n = s.count;
  if (n == 0) return false;
  DexelInterval* a = intervals_ + s.offset;
  // First interval ending above q0.
  std::size_t i = 0;
  if (n <= 8) {
    while (i < n && a[i].hi.pos <= q0) ++i;
  } else {
    i = static_cast<std::size_t>(
        std::partition_point(a, a + n, [&](const DexelInterval& x) { return x.hi.pos <= q0; }) - a);
  }
  if (i == n || a[i].lo.pos >= q1) return false;
  std::size_t j = i;
  while (j + 1 < n && a[j + 1].lo.pos < q1) ++j;
  if (changed) *changed = {std::max(q0, a[i].lo.pos), std::min(q1, a[j].hi.pos)};
  const bool left = a[i].lo.pos < q0;
  const bool right = a[j].hi.pos > q1;
  const DexelInterval left_piece{a[i].lo, e0};
  const DexelInterval right_piece{e1, a[j].hi};
  const std::size_t pieces = std::size_t{left} + std::size_t{right};
  const std::size_t new_n = n - (j - i + 1) + pieces;
  assert(new_n < 65536);
  if (new_n > (std::size_t{1} << s.cap_log2)) {
    const int cls = s.cap_log2 + 1;
    const std::uint32_t off = allocate(pool, cls);
    std::copy_n(intervals_ + s.offset, n, intervals_ + off);
    release(pool, s.offset, s.cap_log2);
    s.offset = off;
    s.cap_log2 = static_cast<std::uint8_t>(cls);
    a = intervals_ + s.offset;
  }
  // Shift the tail (usually zero to two intervals) to close or open the gap.
  const std::size_t from = j + 1, to = i + pieces;
  if (to < from) {
    for (std::size_t t = 0; t < n - from; ++t) a[to + t] = a[from + t];
  } else if (to > from) {
    for (std::size_t t = n - from; t-- > 0;) a[to + t] = a[from + t];
  }
  if (left) a[i] = left_piece;
  if (right) a[i + (left ? 1 : 0)] = right_piece;
  s.count = static_cast<std::uint16_t>(new_n);
  if (new_n == 0) {
    release(pool, s.offset, s.cap_log2);
    s.cap_log2 = kNoBlock;
  }
  return true;
}

std::size_t DexelGrid::bytes() const {
  return rayCount() * sizeof(Slot) + pools_.capacity() * sizeof(Pool) +
         storage_->arena.used() * sizeof(DexelInterval);
}

std::size_t DexelGrid::storedIntervals() const {
  std::size_t n = 0;
  const Slot* slots = this->slots();
  for (std::size_t i = 0; i < rayCount(); ++i) n += slots[i].state == kStored ? slots[i].count : 0;
  return n;
}

}  // namespace dextwin::sim
