#include "surface_data.h"

#include <boost/json/array.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace dextwin::server {
namespace {

constexpr double kPi = std::numbers::pi;

struct Surface {
  sim::PatchSource source;
  const char* kind = "";
};

std::vector<Surface> surfacesOf(const sim::ProcessAnalyses& analyses) {
  std::vector<Surface> out;
  for (const sim::RevolvingRun& r : analyses.revolving)
    out.push_back({sim::patchSource(r.process, r.analysis), r.kind});
  for (const sim::BroachingRun& b : analyses.broaching)
    out.push_back({sim::patchSource(b.process, b.analysis), "broaching"});
  return out;
}

boost::json::object summary(const Surface& s, std::size_t index) {
  const sim::HeightPatch& patch = *s.source.patch;
  return {
      {"index", index},          {"process", s.source.process},
      {"kind", s.kind},          {"name", patch.name},
      {"ra_um", s.source.ra_um}, {"profiles", s.source.profiles ? s.source.profiles->size() : 0},
      {"rows", patch.rows},      {"cols", patch.cols}};
}

// The sample indices a thinned profile of n samples keeps: all of them, or per run of `run`
// samples its first and its middle position (where its two extremes are drawn).
struct Thinning {
  std::size_t n = 0, run = 1;
  bool thinned() const { return run > 1; }
  std::size_t runs() const { return (n + run - 1) / run; }
};

Thinning thinningFor(std::size_t n, std::size_t max_points) {
  Thinning t{n, 1};
  if (n > max_points) t.run = (n + max_points / 2 - 1) / (max_points / 2);
  return t;
}

boost::json::array positions(const sim::ProfileTrace& trace, const Thinning& t) {
  boost::json::array u;
  if (!t.thinned()) {
    u.reserve(t.n);
    for (std::size_t i = 0; i < t.n; ++i)
      u.emplace_back(trace.u0_mm + static_cast<double>(i) * trace.spacing_mm);
    return u;
  }
  u.reserve(2 * t.runs());
  for (std::size_t r = 0; r < t.runs(); ++r) {
    const std::size_t first = r * t.run, last = std::min(t.n, first + t.run) - 1;
    u.emplace_back(trace.u0_mm + static_cast<double>(first) * trace.spacing_mm);
    u.emplace_back(trace.u0_mm + 0.5 * static_cast<double>(first + last) * trace.spacing_mm);
  }
  return u;
}

boost::json::array heights(const sim::ProfileTrace& trace, const Thinning& t) {
  const std::vector<double>& h = trace.heights_um;
  boost::json::array out;
  if (!t.thinned()) {
    out.reserve(h.size());
    for (double v : h) out.emplace_back(v);
    return out;
  }
  out.reserve(2 * t.runs());
  for (std::size_t r = 0; r < t.runs(); ++r) {
    const std::size_t first = r * t.run, end = std::min(t.n, first + t.run);
    const auto [lo, hi] = std::minmax_element(h.begin() + static_cast<std::ptrdiff_t>(first),
                                              h.begin() + static_cast<std::ptrdiff_t>(end));
    const bool low_first = lo <= hi;
    out.emplace_back(low_first ? *lo : *hi);
    out.emplace_back(low_first ? *hi : *lo);
  }
  return out;
}

bool sameGrid(const sim::ProfileTrace& a, const sim::ProfileTrace& b) {
  return a.u0_mm == b.u0_mm && a.spacing_mm == b.spacing_mm &&
         a.heights_um.size() == b.heights_um.size();
}

boost::json::object profilesJson(const std::vector<sim::ProfileTrace>& traces,
                                 std::size_t max_points) {
  boost::json::object out;
  boost::json::array series;
  const bool shared = std::all_of(traces.begin(), traces.end(), [&](const sim::ProfileTrace& t) {
    return sameGrid(t, traces.front());
  });
  for (const sim::ProfileTrace& trace : traces) {
    const Thinning t = thinningFor(trace.heights_um.size(), max_points);
    boost::json::object s{
        {"label", trace.label}, {"angle_rad", trace.angle_rad}, {"heights_um", heights(trace, t)}};
    if (!shared) s["u_mm"] = positions(trace, t);
    series.push_back(std::move(s));
  }
  if (shared && !traces.empty()) {
    out["u_mm"] =
        positions(traces.front(), thinningFor(traces.front().heights_um.size(), max_points));
  }
  out["series"] = std::move(series);
  return out;
}

boost::json::object heightsJson(const sim::HeightPatch& patch, std::size_t max_cells) {
  // Blocks of k x k cells, k the smallest that brings the map within max_cells.
  const auto rows = static_cast<std::size_t>(std::max(patch.rows, 0));
  const auto cols = static_cast<std::size_t>(std::max(patch.cols, 0));
  std::size_t k = 1;
  while (((rows + k - 1) / k) * ((cols + k - 1) / k) > max_cells) ++k;
  const std::size_t out_rows = (rows + k - 1) / k, out_cols = (cols + k - 1) / k;
  boost::json::array values;
  values.reserve(out_rows * out_cols);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (std::size_t br = 0; br < out_rows; ++br) {
    for (std::size_t bc = 0; bc < out_cols; ++bc) {
      double sum = 0;
      std::size_t count = 0;
      for (std::size_t r = br * k; r < std::min(rows, br * k + k); ++r) {
        for (std::size_t c = bc * k; c < std::min(cols, bc * k + k); ++c) {
          sum += patch.offsets_um[r * cols + c];
          ++count;
        }
      }
      const double mean = sum / static_cast<double>(count);
      lo = std::min(lo, mean);
      hi = std::max(hi, mean);
      values.emplace_back(mean);
    }
  }
  const bool planar = patch.kind == sim::PatchParametrisation::Planar;
  // Cylindrical rows are angles row * 2 pi / rows.
  const double v0 = planar ? patch.v0_mm : 0.0;
  const double v1 = planar ? patch.v1_mm
                    : rows > 0
                        ? 2.0 * kPi * static_cast<double>(rows - 1) / static_cast<double>(rows)
                        : 0.0;
  return {{"rows", out_rows},
          {"cols", out_cols},
          {"u0_mm", patch.u0_mm},
          {"u1_mm", patch.u1_mm},
          {"v0", v0},
          {"v1", v1},
          {"v_unit", planar ? "mm" : "rad"},
          {"min_um", values.empty() ? 0.0 : lo},
          {"max_um", values.empty() ? 0.0 : hi},
          {"values_um", std::move(values)}};
}

}  // namespace

boost::json::object surfaceList(const sim::ProcessAnalyses& analyses) {
  boost::json::array list;
  const std::vector<Surface> surfaces = surfacesOf(analyses);
  for (std::size_t i = 0; i < surfaces.size(); ++i) list.push_back(summary(surfaces[i], i));
  return {{"surfaces", std::move(list)}};
}

std::variant<boost::json::object, ServiceError> surfaceData(const sim::ProcessAnalyses& analyses,
                                                            std::size_t index,
                                                            std::size_t max_points,
                                                            std::size_t max_cells) {
  const std::vector<Surface> surfaces = surfacesOf(analyses);
  if (index >= surfaces.size()) {
    return ServiceError{404, "no_surface",
                        "surface " + std::to_string(index) + ": the session has " +
                            std::to_string(surfaces.size()) + " analysed surfaces",
                        "index"};
  }
  const Surface& s = surfaces[index];
  boost::json::object out = summary(s, index);
  out["profiles"] = profilesJson(
      s.source.profiles ? *s.source.profiles : std::vector<sim::ProfileTrace>{}, max_points);
  out["heights"] = heightsJson(*s.source.patch, max_cells);
  return out;
}

}  // namespace dextwin::server
