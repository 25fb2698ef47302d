// The monitor's surface data: the list of analysed surfaces, a profile's samples whole or thinned
// to an envelope that keeps every run's extremes in order, the height map's block means, and the
// 404 past the list.
#include "surface_data.h"

#include <gtest/gtest.h>
#include <boost/json/array.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace dextwin::server {
namespace {

sim::ProfileTrace trace(std::size_t n, double phase) {
  sim::ProfileTrace t;
  t.label = "axial_" + std::to_string(static_cast<int>(phase));
  t.angle_rad = phase;
  t.u0_mm = 2.5;
  t.spacing_mm = 0.004;
  for (std::size_t i = 0; i < n; ++i)
    t.heights_um.push_back(3.0 * std::sin(0.37 * static_cast<double>(i) + phase));
  return t;
}

sim::ProcessAnalyses analyses(std::size_t samples) {
  sim::RevolvingRun run;
  run.process = 2;
  run.kind = "turning";
  sim::TurningAnalysis& a = run.analysis;
  a.patch.name = "turned surface";
  a.patch.rows = 4;
  a.patch.cols = 6;
  a.patch.u0_mm = 10;
  a.patch.u1_mm = 20;
  for (int i = 0; i < 24; ++i) a.patch.offsets_um.push_back(static_cast<float>(i));
  a.roughness.Ra_um = 0.75;
  a.profile_traces = {trace(samples, 0.0), trace(samples, 1.0)};
  sim::ProcessAnalyses out;
  out.revolving.push_back(std::move(run));
  return out;
}

std::vector<double> numbers(const boost::json::value& v) {
  std::vector<double> out;
  for (const auto& x : v.as_array()) out.push_back(x.to_number<double>());
  return out;
}

TEST(SurfaceData, ListsEachAnalysedSurface) {
  const boost::json::object list = surfaceList(analyses(10));
  const auto& surfaces = list.at("surfaces").as_array();
  ASSERT_EQ(surfaces.size(), 1u);
  const auto& s = surfaces[0].as_object();
  EXPECT_EQ(s.at("index").to_number<int>(), 0);
  EXPECT_EQ(s.at("process").to_number<int>(), 2);
  EXPECT_EQ(s.at("kind").as_string(), "turning");
  EXPECT_EQ(s.at("name").as_string(), "turned surface");
  EXPECT_DOUBLE_EQ(s.at("ra_um").to_number<double>(), 0.75);
  EXPECT_EQ(s.at("profiles").to_number<int>(), 2);
  EXPECT_EQ(s.at("rows").to_number<int>(), 4);
  EXPECT_EQ(s.at("cols").to_number<int>(), 6);
}

TEST(SurfaceData, ShortProfilesComeWhole) {
  const sim::ProcessAnalyses a = analyses(10);
  auto data = surfaceData(a, 0, 10, kDefaultHeightCells);
  ASSERT_TRUE(std::holds_alternative<boost::json::object>(data));
  const auto& profiles = std::get<boost::json::object>(data).at("profiles").as_object();
  const std::vector<double> u = numbers(profiles.at("u_mm"));
  ASSERT_EQ(u.size(), 10u);
  for (std::size_t i = 0; i < u.size(); ++i)
    EXPECT_DOUBLE_EQ(u[i], 2.5 + 0.004 * static_cast<double>(i));
  const auto& series = profiles.at("series").as_array();
  ASSERT_EQ(series.size(), 2u);
  EXPECT_EQ(series[1].at("label").as_string(), "axial_1");
  EXPECT_EQ(numbers(series[1].at("heights_um")),
            a.revolving[0].analysis.profile_traces[1].heights_um);
}

TEST(SurfaceData, LongProfilesKeepEachRunsExtremesInOrder) {
  const std::size_t n = 1000, max_points = 100;  // 50 runs of 20 samples
  const sim::ProcessAnalyses a = analyses(n);
  auto data = surfaceData(a, 0, max_points, kDefaultHeightCells);
  const auto& profiles = std::get<boost::json::object>(data).at("profiles").as_object();
  const std::vector<double> u = numbers(profiles.at("u_mm"));
  ASSERT_EQ(u.size(), max_points);
  const std::vector<double>& h = a.revolving[0].analysis.profile_traces[0].heights_um;
  const std::vector<double> thin = numbers(profiles.at("series").as_array()[0].at("heights_um"));
  ASSERT_EQ(thin.size(), max_points);
  for (std::size_t r = 0; r < max_points / 2; ++r) {
    const auto first = h.begin() + static_cast<std::ptrdiff_t>(20 * r);
    const auto [lo, hi] = std::minmax_element(first, first + 20);
    // The extremes, the one found first first; at the run's first and middle positions.
    EXPECT_EQ(thin[2 * r], lo < hi ? *lo : *hi) << "run " << r;
    EXPECT_EQ(thin[2 * r + 1], lo < hi ? *hi : *lo) << "run " << r;
    const double first_index = 20.0 * static_cast<double>(r);
    EXPECT_DOUBLE_EQ(u[2 * r], 2.5 + 0.004 * first_index);
    EXPECT_DOUBLE_EQ(u[2 * r + 1], 2.5 + 0.004 * (first_index + 9.5));
  }
  EXPECT_EQ(*std::max_element(thin.begin(), thin.end()), *std::max_element(h.begin(), h.end()));
  EXPECT_EQ(*std::min_element(thin.begin(), thin.end()), *std::min_element(h.begin(), h.end()));
}

TEST(SurfaceData, HeightMapIsAveragedOverBlocksWithinTheCellBound) {
  const sim::ProcessAnalyses a = analyses(10);
  // 4 x 6 cells into at most 6: blocks of 2 x 2, 2 x 3 of them.
  auto data = surfaceData(a, 0, kDefaultProfilePoints, 6);
  const auto& heights = std::get<boost::json::object>(data).at("heights").as_object();
  EXPECT_EQ(heights.at("rows").to_number<int>(), 2);
  EXPECT_EQ(heights.at("cols").to_number<int>(), 3);
  // Cell (r, c) holds 6 r + c: a block's mean is that of its four corners' values.
  EXPECT_EQ(numbers(heights.at("values_um")),
            (std::vector<double>{3.5, 5.5, 7.5, 15.5, 17.5, 19.5}));
  EXPECT_DOUBLE_EQ(heights.at("min_um").to_number<double>(), 3.5);
  EXPECT_DOUBLE_EQ(heights.at("max_um").to_number<double>(), 19.5);
  EXPECT_EQ(heights.at("v_unit").as_string(), "rad");
  // Rows are angles 2 pi row / rows: the last of 4 at 3/4 of the turn.
  EXPECT_DOUBLE_EQ(heights.at("v1").to_number<double>(), 1.5 * std::numbers::pi);
  // Whole when it fits.
  auto whole = surfaceData(a, 0, kDefaultProfilePoints, 24);
  EXPECT_EQ(std::get<boost::json::object>(whole).at("heights").at("values_um").as_array().size(),
            24u);
}

TEST(SurfaceData, AnIndexPastTheListIsNotFound) {
  auto data = surfaceData(analyses(10), 1, kDefaultProfilePoints, kDefaultHeightCells);
  ASSERT_TRUE(std::holds_alternative<ServiceError>(data));
  const ServiceError& e = std::get<ServiceError>(data);
  EXPECT_EQ(e.status, 404);
  EXPECT_EQ(e.message, "surface 1: the session has 1 analysed surfaces");
  EXPECT_EQ(e.field, "index");
}

}  // namespace
}  // namespace dextwin::server
