// A bounded, deterministic mutation fuzz of loadSceneJson: mutants of the standard scenes and of
// small scenes with every tool kind either load or fail with a message, and the ones that load
// simulate (coarsely) to a finite volume no larger than the stock's.
#include "dextwin/sim/kernel/volume.h"
#include "dextwin/sim/process/motion_plan.h"
#include "dextwin/sim/process/simulation.h"
#include "dextwin/sim/scene/scene_load.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace dextwin::sim {
namespace {

// The default run; DEXTWIN_SCENE_FUZZ_SEED and DEXTWIN_SCENE_FUZZ_MUTANTS override them for longer
// runs by hand.
constexpr std::uint32_t kSeed = 20240611;
constexpr int kMutants = 3000;
constexpr double kFuzzResolutionMm = 2.0;
// Mutants that load are simulated unless they are too big to be quick: more poses than this,
constexpr std::size_t kMaxPoses = 2000;
// more rays than this in the lattice (a mutated stock can be a million mm wide),
constexpr double kMaxDexels = 2e5;
// or more planned moves times rays than this (an upper bound on the ray tests).
constexpr double kMaxRayTests = 1e6;

long envOr(const char* name, long fallback) {
  const char* text = std::getenv(name);
  return text != nullptr && *text != '\0' ? std::strtol(text, nullptr, 10) : fallback;
}

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// Box stock; flat, ball and bull-nose end mills, three processes.
constexpr std::string_view kMillsScene = R"({"name": "mills",
 "stock": {"box": {"min_mm": {"x": 0, "y": 0, "z": 0}, "max_mm": {"x": 30, "y": 20, "z": 10}}},
 "tools": [{"id": 1, "name": "flat", "flat_end_mill": {"radius_mm": 2, "length_mm": 10}},
           {"id": 2, "ball_end_mill": {"radius_mm": 3, "length_mm": 12}},
           {"id": 3, "bull_nose_end_mill": {"radius_mm": 4, "corner_radius_mm": 1,
                                            "length_mm": 15}}],
 "processes": [
  {"name": "flat", "toolpath": {"tool_id": 1, "poses": [
    {"position_mm": {"x": -5, "y": 5, "z": 8}}, {"position_mm": {"x": 35, "y": 5, "z": 8}}]}},
  {"name": "ball", "toolpath": {"tool_id": 2, "poses": [
    {"position_mm": {"x": -5, "y": 10, "z": 7}}, {"position_mm": {"x": 35, "y": 10, "z": 7}},
    {"position_mm": {"x": 35, "y": 15, "z": 6}}]}},
  {"name": "bull", "toolpath": {"tool_id": 3, "poses": [
    {"position_mm": {"x": -5, "y": 15, "z": 9}}, {"position_mm": {"x": 35, "y": 15, "z": 9}}]}}],
 "settings": {"resolution_mm": 0.5}})";

// Cylinder stock; tapered end mill on a 5-axis path, turning insert.
constexpr std::string_view kLatheScene = R"({"name": "lathe",
 "stock": {"cylinder": {"base_center_mm": {"x": 0, "y": 0, "z": 0},
                        "axis": {"x": 0, "y": 0, "z": 1}, "radius_mm": 10, "length_mm": 20}},
 "tools": [{"id": 4, "tapered_end_mill": {"tip_radius_mm": 1, "half_angle_rad": 0.2,
                                          "length_mm": 10}},
           {"id": 5, "turning_insert": {"nose_radius_mm": 0.4, "included_angle_rad": 1.0,
                                        "edge_length_mm": 6, "thickness_mm": 3,
                                        "orientation_rad": 0.5}}],
 "processes": [
  {"toolpath": {"tool_id": 4, "poses": [
    {"position_mm": {"x": -12, "y": 0, "z": 18}},
    {"position_mm": {"x": 12, "y": 0, "z": 18}, "axis": {"x": 0.3, "y": 0, "z": 1}},
    {"position_mm": {"x": 12, "y": 5, "z": 16}}]}},
  {"toolpath": {"tool_id": 5, "poses": [
    {"position_mm": {"x": 10, "y": 0, "z": 2}, "axis": {"x": 1, "y": 0, "z": 0}},
    {"position_mm": {"x": 9, "y": 0, "z": 15}}]}}],
 "settings": {"grid_offset_cells": {"x": 0.25, "y": 0.5, "z": 0}, "axis_tolerance_mm": 0.05}})";

// Tube stock, placed; grinding wheel, broach with a non-convex tooth.
constexpr std::string_view kGrindScene = R"({"name": "grind",
 "stock": {"tube": {"base_center_mm": {"x": 0, "y": 0, "z": 0}, "axis": {"x": 1, "y": 0, "z": 0},
                    "outer_radius_mm": 10, "inner_radius_mm": 4, "length_mm": 30},
           "placement": {"translation_mm": {"x": 1, "y": 2, "z": 3}}},
 "tools": [{"id": 6, "grinding_wheel": {"radius_mm": 15, "width_mm": 4, "edge_radius_mm": 1}},
           {"id": 7, "broach": {"teeth": [
             {"tooth_id": 1, "offset_along_cut_mm": 0, "width_mm": 2, "profile_mm": [
               {"x": 0, "y": 0}, {"x": 0, "y": 4}, {"x": 1, "y": 4}, {"x": 1, "y": 1},
               {"x": 4, "y": 1}, {"x": 4, "y": 0}]},
             {"tooth_id": 2, "offset_along_cut_mm": 3, "width_mm": 2, "profile_mm": [
               {"x": 0, "y": 0}, {"x": 3, "y": 0}, {"x": 0, "y": 3}]}]}}],
 "processes": [
  {"toolpath": {"tool_id": 6, "poses": [
    {"position_mm": {"x": 5, "y": 2, "z": 24}, "axis": {"x": 0, "y": 1, "z": 0}},
    {"position_mm": {"x": 25, "y": 2, "z": 24}}]}},
  {"toolpath": {"tool_id": 7, "poses": [
    {"position_mm": {"x": 10, "y": 2, "z": -10}}, {"position_mm": {"x": 10, "y": 2, "z": 20}}]}}],
 "settings": {"merge_tolerance_mm": -1, "resolution_mm": 0.3}})";

std::vector<std::string> seedScenes() {
  return {readText(std::string(DEXTWIN_SCENES_DIR) + "/pocket.json"),
          readText(std::string(DEXTWIN_SCENES_DIR) + "/scallops.json"),
          readText(std::string(DEXTWIN_SCENES_DIR) + "/turning.json"),
          readText(std::string(DEXTWIN_SCENES_DIR) + "/grinding.json"),
          readText(std::string(DEXTWIN_SCENES_DIR) + "/broaching.json"),
          std::string(kMillsScene),
          std::string(kLatheScene),
          std::string(kGrindScene)};
}

// Uniform in [0, n): plain modulo of mt19937's output (fully specified, unlike the standard
// distributions), so the mutants are the same everywhere.
std::size_t below(std::mt19937& rng, std::size_t n) {
  return n == 0 ? 0 : static_cast<std::size_t>(rng() % n);
}

template <std::size_t N>
std::string_view pick(std::mt19937& rng, const std::array<std::string_view, N>& options) {
  return options[below(rng, N)];
}

constexpr std::array<std::string_view, 26> kNumberTokens = {"1e308",
                                                            "-1e308",
                                                            R"("NaN")",
                                                            R"("Infinity")",
                                                            R"("-Infinity")",
                                                            "-0",
                                                            "0",
                                                            "-1",
                                                            "1",
                                                            "-5",
                                                            "0.5",
                                                            "1e6",
                                                            "1000001",
                                                            "-1000000",
                                                            "1e-300",
                                                            "4.9e-324",
                                                            "4294967295",
                                                            "4294967296",
                                                            "1e-9",
                                                            "2.0000000001",
                                                            "1e400",
                                                            "99999999999999999999",
                                                            "3.14159",
                                                            "0.999999",
                                                            "123456.789",
                                                            "1.5"};

constexpr std::array<std::string_view, 38> kFieldNames = {"name",
                                                          "description",
                                                          "stock",
                                                          "tools",
                                                          "processes",
                                                          "settings",
                                                          "box",
                                                          "cylinder",
                                                          "tube",
                                                          "min_mm",
                                                          "max_mm",
                                                          "base_center_mm",
                                                          "axis",
                                                          "radius_mm",
                                                          "length_mm",
                                                          "outer_radius_mm",
                                                          "inner_radius_mm",
                                                          "placement",
                                                          "translation_mm",
                                                          "id",
                                                          "flat_end_mill",
                                                          "ball_end_mill",
                                                          "bull_nose_end_mill",
                                                          "corner_radius_mm",
                                                          "tapered_end_mill",
                                                          "grinding_wheel",
                                                          "broach",
                                                          "teeth",
                                                          "tooth_id",
                                                          "profile_mm",
                                                          "toolpath",
                                                          "tool_id",
                                                          "poses",
                                                          "position_mm",
                                                          "resolution_mm",
                                                          "grid_offset_cells",
                                                          "x",
                                                          "unknown_field"};

constexpr std::array<std::string_view, 14> kFragments = {
    "{}",   "[]",   "null",     ",", ":",    "\"",   "{\"x\": 1}",
    "[{}]", "true", "\"text\"", "-", "]]]]", "{{{{", "\\u0000"};

bool isNumberChar(char c) {
  return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E';
}

// [begin, end) of every number token (a run of number characters after ':', '[', ',' or space).
std::vector<std::pair<std::size_t, std::size_t>> numberTokens(const std::string& s) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool starts = (s[i] == '-' || (s[i] >= '0' && s[i] <= '9')) &&
                        (i == 0 || s[i - 1] == ':' || s[i - 1] == ' ' || s[i - 1] == '[' ||
                         s[i - 1] == ',' || s[i - 1] == '\n');
    if (!starts) continue;
    std::size_t j = i;
    while (j < s.size() && isNumberChar(s[j])) ++j;
    out.emplace_back(i, j);
    i = j;
  }
  return out;
}

// [begin, end) of every object key's name (between the quotes of "name" followed by ':').
std::vector<std::pair<std::size_t, std::size_t>> keyTokens(const std::string& s) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '"') continue;
    const std::size_t close = s.find('"', i + 1);
    if (close == std::string::npos) break;
    std::size_t k = close + 1;
    while (k < s.size() && s[k] == ' ') ++k;
    if (k < s.size() && s[k] == ':') out.emplace_back(i + 1, close);
    i = close;
  }
  return out;
}

void mutate(std::mt19937& rng, std::string& s) {
  const std::size_t op = below(rng, 20);
  if (s.empty()) {
    s = std::string(pick(rng, kFragments));
    return;
  }
  const std::size_t pos = below(rng, s.size());
  if (op < 7) {  // replace a number with an awkward one
    const auto numbers = numberTokens(s);
    if (numbers.empty()) return;
    const auto [b, e] = numbers[below(rng, numbers.size())];
    if (below(rng, 3) == 0) {  // an ordinary number, often still a valid scene
      const long value = static_cast<long>(below(rng, 241)) - 60;
      s.replace(b, e - b, std::to_string(value) + (below(rng, 2) == 0 ? "" : ".5"));
    } else {
      s.replace(b, e - b, pick(rng, kNumberTokens));
    }
  } else if (op < 10) {  // replace a field name with another (or an unknown one)
    const auto keys = keyTokens(s);
    if (keys.empty()) return;
    const auto [b, e] = keys[below(rng, keys.size())];
    s.replace(b, e - b, pick(rng, kFieldNames));
  } else if (op < 12) {  // flip a character
    static constexpr std::string_view kChars = "{}[]:,\"-+.0123456789eExyz \n\\";
    s[pos] =
        below(rng, 4) == 0 ? static_cast<char>(below(rng, 256)) : kChars[below(rng, kChars.size())];
  } else if (op < 14) {  // delete a span
    s.erase(pos, 1 + below(rng, 48));
  } else if (op < 17) {  // duplicate a span (repeats poses, tools, teeth, keys)
    const std::size_t len = 1 + below(rng, std::min<std::size_t>(400, s.size() - pos));
    s.insert(pos + len, s.substr(pos, len));
  } else if (op < 18) {  // truncate
    s.resize(pos);
  } else {  // insert a JSON fragment
    s.insert(pos, pick(rng, kFragments));
  }
}

// Rays of the lattice of `scene` at spacing h, as TriDexel would lay it out (an estimate: one
// cell more per axis than the bounds need).
double dexelEstimate(const Scene& scene, double h_mm) {
  const Aabb b = scene.stock.bounds();
  Vec3 cells(0.0);
  for (int k = 0; k < 3; ++k) cells[k] = std::ceil((b.hi[k] - b.lo[k]) / h_mm) + 1.0;
  return cells.x * cells.y + cells.y * cells.z + cells.z * cells.x;
}

std::size_t poseCount(const Scene& scene) {
  std::size_t n = 0;
  for (const Process& p : scene.processes) n += p.toolpath.poses.size();
  return n;
}

std::string excerpt(const std::string& text) {
  return text.size() <= 3000 ? text : text.substr(0, 3000) + "...";
}

struct CutCheck {
  bool ran = false;
  std::string problem;  // empty when all is well
  double removed_mm3 = 0;
};

// Simulates `scene` at kFuzzResolutionMm when it is small enough, and checks the volumes.
CutCheck simulateAndCheck(const Scene& scene) {
  CutCheck check;
  if (poseCount(scene) > kMaxPoses) return check;
  const double dexels = dexelEstimate(scene, kFuzzResolutionMm);
  if (!(dexels <= kMaxDexels)) return check;
  MotionPlanOptions plan;
  plan.merge_tolerance_mm = scene.settings.merge_tolerance_mm == 0.0
                                ? kFuzzResolutionMm / 20.0
                                : scene.settings.merge_tolerance_mm;
  plan.axis_tolerance_mm = scene.settings.axis_tolerance_mm > 0.0 ? scene.settings.axis_tolerance_mm
                                                                  : kFuzzResolutionMm / 20.0;
  const double moves = static_cast<double>(planMoves(scene, plan).size());
  if (moves * dexels > kMaxRayTests) return check;

  check.ran = true;
  SimulationOptions options;
  options.resolution_mm = kFuzzResolutionMm;
  const auto run = simulate(scene, options);
  if (!run.ok()) {
    if (run.error().message.empty()) check.problem = "simulate failed with an empty message";
    return check;
  }
  const VolumeEstimate& stock = run->stock_volume;
  const VolumeEstimate final = measureVolume(run->model);
  std::ostringstream problem;
  // Cutting only removes material; the slack covers summation order over the rays.
  const double slack_mm3 = 1e-6 + 1e-12 * std::abs(stock.mean_mm3);
  if (!std::isfinite(stock.mean_mm3) || stock.mean_mm3 < 0.0) {
    problem << "stock volume " << stock.mean_mm3 << " is not finite and >= 0; ";
  }
  if (!std::isfinite(final.mean_mm3) || final.mean_mm3 < 0.0) {
    problem << "final volume " << final.mean_mm3 << " is not finite and >= 0; ";
  }
  if (!(final.mean_mm3 <= stock.mean_mm3 + slack_mm3)) {
    problem << "final volume " << final.mean_mm3 << " exceeds the stock's " << stock.mean_mm3
            << "; ";
  }
  for (int k = 0; k < 3; ++k) {
    if (!(final.grid_mm3[k] >= 0.0 && final.grid_mm3[k] <= stock.grid_mm3[k] + slack_mm3)) {
      problem << "grid " << k << ": final " << final.grid_mm3[k] << " vs stock "
              << stock.grid_mm3[k] << "; ";
    }
  }
  check.problem = problem.str();
  check.removed_mm3 = stock.mean_mm3 - final.mean_mm3;
  return check;
}

// The seeds themselves load and cut something, so that their mutants start from real scenes.
TEST(SceneFuzz, SeedsLoadAndCut) {
  const std::vector<std::string> seeds = seedScenes();
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    SCOPED_TRACE("seed " + std::to_string(i));
    ASSERT_FALSE(seeds[i].empty());
    const auto scene = loadSceneJson(seeds[i]);
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    const CutCheck check = simulateAndCheck(*scene);
    EXPECT_TRUE(check.ran);
    EXPECT_EQ(check.problem, "");
    EXPECT_GT(check.removed_mm3, 1.0);  // mm^3; every seed's paths pass through its stock
  }
}

TEST(SceneFuzz, MutantsLoadOrFailWithAMessage) {
  const std::vector<std::string> seeds = seedScenes();
  const auto seed = static_cast<std::uint32_t>(envOr("DEXTWIN_SCENE_FUZZ_SEED", kSeed));
  const int mutants = static_cast<int>(envOr("DEXTWIN_SCENE_FUZZ_MUTANTS", kMutants));
  std::mt19937 rng(seed);
  int loaded = 0, refused = 0, simulated = 0, failures = 0;
  for (int i = 0; i < mutants && failures < 10; ++i) {
    std::string text = seeds[below(rng, seeds.size())];
    const std::size_t edits = 1 + below(rng, 2);
    for (std::size_t e = 0; e < edits; ++e) mutate(rng, text);

    const auto scene = loadSceneJson(text);
    if (!scene.ok()) {
      ++refused;
      if (scene.error().message.empty()) {
        ++failures;
        ADD_FAILURE() << "mutant " << i << ": an error without a message for\n" << excerpt(text);
      }
      continue;
    }
    ++loaded;
    const CutCheck check = simulateAndCheck(*scene);
    if (check.ran) ++simulated;
    if (!check.problem.empty()) {
      ++failures;
      ADD_FAILURE() << "mutant " << i << ": " << check.problem << "for\n" << excerpt(text);
    }
  }
  // The fuzz is only worth something when it exercises both paths (fixed seed: exact counts).
  EXPECT_GT(loaded, mutants / 10);
  EXPECT_GT(refused, mutants / 10);
  EXPECT_GT(simulated, loaded / 2);
  std::printf("scene fuzz (seed %u): %d mutants, %d loaded (%d simulated), %d refused\n", seed,
              loaded + refused, loaded, simulated, refused);
}

// ---------------------------------------------------------------------------------------------
// Extremes the loader accepts: each must be refused with its field named, or cut right.

std::string insertScene(const std::string& edge_length_mm) {
  return R"({"stock": {"box": {"min_mm": {"x": 0, "y": 0, "z": 0},
                                "max_mm": {"x": 20, "y": 20, "z": 10}}},
   "tools": [{"id": 1, "turning_insert": {"nose_radius_mm": 1, "included_angle_rad": 1,
              "edge_length_mm": )" +
         edge_length_mm + R"(, "thickness_mm": 2}}],
   "processes": [{"toolpath": {"tool_id": 1, "poses": [
     {"position_mm": {"x": -5, "y": 10, "z": 5}}, {"position_mm": {"x": 25, "y": 10, "z": 5}}]}}]})";
}

std::array<double, 3> removedByGrid(const Simulation& run) {
  const VolumeEstimate final = measureVolume(run.model);
  std::array<double, 3> removed{};
  for (int k = 0; k < 3; ++k) removed[k] = run.stock_volume.grid_mm3[k] - final.grid_mm3[k];
  return removed;
}

// A turning insert whose edges are all but zero is its nose: a disk of radius 1 mm, 2 mm thick,
// drawn 20 mm through the stock removes 2 x 2 x 20 = 80 mm^3 on every grid at h = 0.5 mm (the
// nose spans the rays exactly). Edges below kMinLengthMm (1e-6 mm) are refused: at 1e-200 mm the
// z grid removed 160 mm^3 before that limit (squared lengths underflowed in the prism).
TEST(SceneExtremes, TinyTurningInsertEdgeIsRefusedOrCutLikeASmallOne) {
  SimulationOptions options;
  options.resolution_mm = 0.5;
  const auto small = loadSceneJson(insertScene("1e-6"));
  ASSERT_TRUE(small.ok()) << small.error().message;
  const auto small_run = simulate(*small, options);
  ASSERT_TRUE(small_run.ok()) << small_run.error().message;
  const std::array<double, 3> expected = removedByGrid(*small_run);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(expected[k], 80.0, 1e-4) << "grid " << k;

  for (const char* edge : {"1e-9", "1e-170", "1e-200", "1e-300"}) {
    SCOPED_TRACE(std::string("edge_length_mm ") + edge);
    const auto tiny = loadSceneJson(insertScene(edge));
    if (!tiny.ok()) {  // refusing it is a fix too, if the message names the field
      EXPECT_NE(tiny.error().message.find("tools[0].turning_insert.edge_length_mm"),
                std::string::npos)
          << tiny.error().message;
      continue;
    }
    const auto run = simulate(*tiny, options);
    ASSERT_TRUE(run.ok()) << run.error().message;
    const std::array<double, 3> removed = removedByGrid(*run);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(removed[k], expected[k], 1e-6) << "grid " << k;
  }
}

// SimulationOptions::resolution_mm bypasses the scene's checks (the CLI's --resolution sets it):
// a spacing whose square overflows must be refused, not measured as NaN.
TEST(SceneExtremes, HugeResolutionOverrideIsRefusedOrFinite) {
  const auto scene = loadSceneJson(seedScenes()[0]);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  for (const double h_mm : {1e6, 1e200, 1e308}) {
    SCOPED_TRACE(::testing::Message() << "resolution_mm " << h_mm);
    SimulationOptions options;
    options.resolution_mm = h_mm;
    const auto run = simulate(*scene, options);
    if (!run.ok()) {
      EXPECT_NE(run.error().message.find("resolution_mm"), std::string::npos)
          << run.error().message;
      continue;
    }
    const VolumeEstimate final = measureVolume(run->model);
    EXPECT_TRUE(std::isfinite(run->stock_volume.mean_mm3)) << run->stock_volume.mean_mm3;
    EXPECT_TRUE(std::isfinite(final.mean_mm3)) << final.mean_mm3;
    EXPECT_LE(final.mean_mm3, run->stock_volume.mean_mm3 + 1e-6);
  }
}

}  // namespace
}  // namespace dextwin::sim
