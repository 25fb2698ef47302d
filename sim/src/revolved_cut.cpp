#include "dextwin/sim/revolved_cut.h"

#include "dextwin/sim/normal_codec.h"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>

namespace dextwin::sim {
namespace {

std::string bad(const char* field, double v, const char* why) {
  std::ostringstream s;
  s << field << ": " << v << " " << why;
  return s.str();
}

// The cut in lattice-local coordinates: ρ measured from the axis, a along it.
struct Local {
  int axis;
  Vec3 point;                                      // on the axis, local
  double radius, nose, a0, a1;                     // a0 <= a1
  double centre() const { return radius + nose; }  // the nose centre's distance from the axis

  // The radius beyond which material goes at axial position a (infinite: none removed).
  double limit(double a) const {
    if (a >= a0 && a <= a1) return radius;
    const double d = a < a0 ? a0 - a : a - a1;
    if (d >= nose) return std::numeric_limits<double>::infinity();
    return centre() - std::sqrt(nose * nose - d * d);
  }
  // The material's outward normal (into the removed region) at a boundary point with axial
  // position a and unit radial direction rho_hat at radius rho = limit(a).
  Vec3 normal(double a, double rho, const Vec3& rho_hat) const {
    Vec3 e(0.0);
    e[axis] = 1.0;
    if (a >= a0 && a <= a1) return rho_hat;
    const double end = a < a0 ? a0 : a1;
    const Vec3 n = (centre() - rho) * rho_hat + (end - a) * e;  // towards the nose centre
    const double len = glm::length(n);
    return len > 0 ? n / len : rho_hat;
  }
};

}  // namespace

std::string RevolvedCut::problem() const {
  if (axis < 0 || axis > 2) return bad("axis", axis, "is not 0, 1 or 2 (x, y, z)");
  if (!isFinite(axis_point_mm)) return "axis_point_mm: not finite";
  if (!(radius_mm > 0) || !std::isfinite(radius_mm)) {
    return bad("radius_mm", radius_mm, "must be a finite number > 0");
  }
  if (!(nose_radius_mm > 0) || !std::isfinite(nose_radius_mm)) {
    return bad("nose_radius_mm", nose_radius_mm, "must be a finite number > 0");
  }
  if (!std::isfinite(start_mm)) return bad("start_mm", start_mm, "is not finite");
  if (!std::isfinite(end_mm)) return bad("end_mm", end_mm, "is not finite");
  return {};
}

Result<RevolvedCutStats> cutRevolved(TriDexel& model, const RevolvedCut& cut, int threads) {
  if (const std::string p = cut.problem(); !p.empty()) return Error{p};
  const GridFrame& f = model.frame();
  Local c;
  c.axis = cut.axis;
  c.point = model.toLocal(cut.axis_point_mm);
  c.radius = cut.radius_mm;
  c.nose = cut.nose_radius_mm;
  const double o = f.origin_mm[cut.axis];
  c.a0 = std::min(cut.start_mm, cut.end_mm) - o;
  c.a1 = std::max(cut.start_mm, cut.end_mm) - o;
  RevolvedCutStats stats;
  tbb::task_arena arena(std::max(1, threads));
  const auto enc = [](const Vec3& n) { return encodeNormal(n); };
  for (int k = 0; k < 3; ++k) {
    DexelGrid& grid = model.grid(k);
    const double length = f.rayLength(k);
    const std::uint32_t q_end = f.quantize(k, length);
    // One row of rays; rows of different pool blocks may be cut from different threads.
    const auto cutRow = [&](int iv, RevolvedCutStats& row_stats) {
      int changed_lo = std::numeric_limits<int>::max(), changed_hi = -1;
      double t_lo = std::numeric_limits<double>::infinity(), t_hi = -t_lo;
      for (int iu = 0; iu < grid.countU(); ++iu) {
        const Vec3 p = grid.rayPoint(iu, iv);  // local, its own axis coordinate 0
        ++row_stats.ray_tests;
        bool changed = false;
        double lo = 0, hi = 0;
        if (k == c.axis) {
          // Along the axis: the radius is constant; the removed span is the pass widened by
          // the nose at this radius.
          Vec3 d = p - c.point;
          d[k] = 0;
          const double rho = glm::length(d);
          if (!(rho > c.radius)) continue;
          const double off =
              rho >= c.centre()
                  ? c.nose
                  : std::sqrt(c.nose * c.nose - (c.centre() - rho) * (c.centre() - rho));
          lo = std::max(c.a0 - off, 0.0);
          hi = std::min(c.a1 + off, length);
          if (!(lo < hi)) continue;
          const Vec3 rho_hat = d / rho;
          Vec3 e(0.0);
          e[k] = 1.0;
          const Vec3 n0 = rho >= c.centre() ? e : c.normal(c.a0 - off, rho, rho_hat);
          const Vec3 n1 = rho >= c.centre() ? -e : c.normal(c.a1 + off, rho, rho_hat);
          changed = grid.subtract(iu, iv, f.quantize(k, lo), f.quantize(k, hi), enc(n0), enc(n1),
                                  cut.tag);
        } else {
          // Across the axis: the axial position is constant; material goes where the distance
          // from the axis exceeds the limit there, on both sides of the axis.
          const double a = p[c.axis];
          const double g = c.limit(a);
          if (!std::isfinite(g)) continue;
          // w: the ray's offset from the axis across both (the third axis' coordinate).
          const int w_axis = 3 - k - c.axis;
          const double w = p[w_axis] - c.point[w_axis];
          const double tc = c.point[k];
          const double s2 = g * g - w * w;
          const double s = s2 > 0 ? std::sqrt(s2) : 0.0;
          const auto normalAt = [&](double t) {
            Vec3 d(0.0);
            d[k] = t - tc;
            d[w_axis] = w;
            const double rho = glm::length(d);
            return c.normal(a, rho, rho > 0 ? d / rho : Vec3(0.0));
          };
          // Below the axis' crossing: (0, tc - s); above: (tc + s, length).
          const double below = std::min(tc - s, length), above = std::max(tc + s, 0.0);
          if (s2 <= 0) {  // the whole ray lies beyond the limit
            changed = grid.subtract(iu, iv, 0, q_end, enc(Vec3(0.0)), enc(Vec3(0.0)), cut.tag);
            lo = 0;
            hi = length;
          } else {
            if (below > 0) {
              changed |= grid.subtract(iu, iv, 0, f.quantize(k, below), enc(Vec3(0.0)),
                                       enc(normalAt(below)), cut.tag);
            }
            if (above < length) {
              changed |= grid.subtract(iu, iv, f.quantize(k, above), q_end, enc(normalAt(above)),
                                       enc(Vec3(0.0)), cut.tag);
            }
            lo = below > 0 ? 0 : above;
            hi = above < length ? length : below;
          }
        }
        if (changed) {
          ++row_stats.interval_updates;
          changed_lo = std::min(changed_lo, iu);
          changed_hi = std::max(changed_hi, iu);
          t_lo = std::min(t_lo, std::max(lo, 0.0));
          t_hi = std::max(t_hi, std::min(hi, length));
        }
      }
      if (changed_hi >= 0) {
        model.chunks().markSpan(k, changed_lo, changed_hi, iv, t_lo, t_hi, f.h_mm);
      }
    };
    const int rows = grid.countV(), block = DexelGrid::kRowsPerPool;
    const int blocks = (rows + block - 1) / block;
    std::atomic<std::uint64_t> tests{0}, updates{0};
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<int>(0, blocks, 1), [&](const auto& r) {
        RevolvedCutStats local;
        for (int b = r.begin(); b != r.end(); ++b) {
          for (int iv = b * block; iv < std::min(rows, (b + 1) * block); ++iv) cutRow(iv, local);
        }
        tests += local.ray_tests;
        updates += local.interval_updates;
      });
    });
    stats.ray_tests += tests;
    stats.interval_updates += updates;
  }
  return stats;
}

}  // namespace dextwin::sim
