// Scene loading: the standard scenes load with their real numbers, and every kind of bad input is
// refused with a message that names the field by its path and the value at fault.
#include "dextwin/sim/scene/scene_load.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>
#include <string_view>
#include <variant>

#include "dextwin/v1/scene.pb.h"

namespace dextwin::sim {
namespace {

std::string readText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string scenePath(const char* file) {
  return std::string(DEXTWIN_SCENES_DIR) + "/" + file;
}

// The parts of a small valid scene; tests replace one to make it invalid.
struct SceneParts {
  std::string stock =
      R"({"box": {"min_mm": {"x": 0, "y": 0, "z": 0}, "max_mm": {"x": 20, "y": 20, "z": 10}}})";
  std::string tools = R"([{"id": 1, "flat_end_mill": {"radius_mm": 2, "length_mm": 10}}])";
  std::string processes = R"([{"name": "cut", "toolpath": {"tool_id": 1, "poses": [
      {"position_mm": {"x": 0, "y": 10, "z": 8}},
      {"position_mm": {"x": 20, "y": 10, "z": 8}}]}}])";
  std::string settings = "{}";
};

std::string sceneJson(const SceneParts& p) {
  std::string s = R"({"name": "test")";
  if (!p.stock.empty()) s += R"(, "stock": )" + p.stock;
  s += R"(, "tools": )" + p.tools + R"(, "processes": )" + p.processes + R"(, "settings": )" +
       p.settings + "}";
  return s;
}

// A scene whose second tool (id 2, unused by the toolpath) has this shape, e.g.
// R"("ball_end_mill": {"radius_mm": -5, "length_mm": 20})".
std::string sceneWithSecondTool(const std::string& shape) {
  SceneParts p;
  p.tools = R"([{"id": 1, "flat_end_mill": {"radius_mm": 2, "length_mm": 10}}, {"id": 2, )" +
            shape + "}]";
  return sceneJson(p);
}

std::string sceneWithStock(const std::string& stock) {
  SceneParts p;
  p.stock = stock;
  return sceneJson(p);
}

std::string sceneWithPoses(const std::string& poses) {
  SceneParts p;
  p.processes = R"([{"name": "cut", "toolpath": {"tool_id": 1, "poses": )" + poses + "}}]";
  return sceneJson(p);
}

std::string sceneWithSettings(const std::string& settings) {
  SceneParts p;
  p.settings = settings;
  return sceneJson(p);
}

// Success when `scene` failed with a message holding every needle.
::testing::AssertionResult failsNaming(const Result<Scene>& scene,
                                       std::initializer_list<std::string_view> needles) {
  if (scene.ok()) return ::testing::AssertionFailure() << "the scene loaded; expected an error";
  const std::string& msg = scene.error().message;
  for (const std::string_view needle : needles) {
    if (msg.find(needle) == std::string::npos) {
      return ::testing::AssertionFailure()
             << "message \"" << msg << "\" does not contain \"" << needle << "\"";
    }
  }
  return ::testing::AssertionSuccess() << msg;
}

::testing::AssertionResult loads(const Result<Scene>& scene) {
  if (!scene.ok()) return ::testing::AssertionFailure() << scene.error().message;
  return ::testing::AssertionSuccess();
}

void expectVec(const Vec3& actual, const Vec3& expected, double tol) {
  EXPECT_NEAR(actual.x, expected.x, tol);
  EXPECT_NEAR(actual.y, expected.y, tol);
  EXPECT_NEAR(actual.z, expected.z, tol);
}

// ---------------------------------------------------------------------------------------------
// The standard scenes.

TEST(SceneLoadStandard, PocketLoadsWithItsNumbers) {
  const auto scene = loadSceneFile(scenePath("pocket.json"));
  ASSERT_TRUE(loads(scene));
  EXPECT_EQ(scene->name, "pocket");
  ASSERT_EQ(scene->tools.size(), 1u);
  const Tool& tool = scene->tools[0];
  EXPECT_EQ(tool.id, 1u);
  EXPECT_EQ(tool.kind, ToolKind::FlatEndMill);
  EXPECT_EQ(tool.name, "flat end mill R5");
  ASSERT_EQ(tool.parts.size(), 1u);
  const auto* cylinder = std::get_if<Frustum>(&tool.parts[0].shape);
  ASSERT_NE(cylinder, nullptr);
  EXPECT_EQ(cylinder->r0, 5.0);
  EXPECT_EQ(cylinder->r1, 5.0);
  EXPECT_EQ(cylinder->z0, 0.0);
  EXPECT_EQ(cylinder->z1, 25.0);
  EXPECT_EQ(tool.tooth_ids, std::vector<std::uint32_t>{0});

  ASSERT_EQ(scene->processes.size(), 1u);
  const Toolpath& path = scene->processes[0].toolpath;
  EXPECT_EQ(path.tool_id, 1u);
  ASSERT_EQ(path.poses.size(), 26u);
  EXPECT_EQ(scene->moveCount(), 25u);
  expectVec(path.poses.front().position_mm, Vec3(20, 20, 40), 0.0);
  expectVec(path.poses[1].position_mm, Vec3(80, 20, 40), 0.0);
  expectVec(path.poses.back().position_mm, Vec3(80, 80, 40), 0.0);
  for (const Pose& pose : path.poses) {
    expectVec(pose.axis, Vec3(0, 0, 1), 0.0);
    EXPECT_EQ(pose.position_mm.z, 40.0);
  }

  const auto* box = std::get_if<BoxShape>(&scene->stock.shape());
  ASSERT_NE(box, nullptr);
  const Aabb bounds = scene->stock.bounds();
  expectVec(bounds.lo, Vec3(0, 0, 0), 0.0);
  expectVec(bounds.hi, Vec3(100, 100, 50), 0.0);
  EXPECT_EQ(scene->stock.volumeMm3(), 500000.0);
  EXPECT_EQ(scene->settings.resolution_mm, 0.1);
}

TEST(SceneLoadStandard, ScallopsLoadsWithItsNumbers) {
  const auto scene = loadSceneFile(scenePath("scallops.json"));
  ASSERT_TRUE(loads(scene));
  EXPECT_EQ(scene->name, "scallops");
  ASSERT_EQ(scene->tools.size(), 1u);
  const Tool& tool = scene->tools[0];
  EXPECT_EQ(tool.id, 1u);
  EXPECT_EQ(tool.kind, ToolKind::BallEndMill);
  ASSERT_EQ(tool.parts.size(), 2u);  // the ball and the shank above it
  const auto* ball = std::get_if<TorusDisk>(&tool.parts[0].shape);
  ASSERT_NE(ball, nullptr);
  EXPECT_EQ(ball->r, 5.0);
  EXPECT_EQ(ball->a, 0.0);
  EXPECT_EQ(ball->zc, 5.0);  // ball centre one radius above the tip
  const auto* shank = std::get_if<Frustum>(&tool.parts[1].shape);
  ASSERT_NE(shank, nullptr);
  EXPECT_EQ(shank->z1, 20.0);
  EXPECT_DOUBLE_EQ(tool.reachMm(), std::hypot(5.0, 20.0));

  ASSERT_EQ(scene->processes.size(), 1u);
  const Toolpath& path = scene->processes[0].toolpath;
  ASSERT_EQ(path.poses.size(), 42u);
  EXPECT_EQ(scene->moveCount(), 41u);
  expectVec(path.poses.front().position_mm, Vec3(-10, 10, 45), 0.0);
  expectVec(path.poses.back().position_mm, Vec3(110, 50, 45), 0.0);

  const Aabb bounds = scene->stock.bounds();
  expectVec(bounds.lo, Vec3(0, 0, 0), 0.0);
  expectVec(bounds.hi, Vec3(100, 60, 50), 0.0);
  EXPECT_EQ(scene->stock.volumeMm3(), 300000.0);
}

TEST(SceneLoadStandard, FileAndTextGiveTheSameScene) {
  for (const char* file : {"pocket.json", "scallops.json"}) {
    SCOPED_TRACE(file);
    const std::string text = readText(scenePath(file));
    ASSERT_FALSE(text.empty());
    const auto from_text = loadSceneJson(text);
    const auto from_file = loadSceneFile(scenePath(file));
    ASSERT_TRUE(loads(from_text));
    ASSERT_TRUE(loads(from_file));
    EXPECT_EQ(from_text->name, from_file->name);
    ASSERT_EQ(from_text->processes.size(), from_file->processes.size());
    const auto& a = from_text->processes[0].toolpath.poses;
    const auto& b = from_file->processes[0].toolpath.poses;
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].position_mm, b[i].position_mm) << "pose " << i;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Valid scenes beyond the standard ones.

TEST(SceneLoad, EveryToolKindLoads) {
  SceneParts p;
  p.tools = R"([
    {"id": 1, "flat_end_mill": {"radius_mm": 2, "length_mm": 10}},
    {"id": 2, "ball_end_mill": {"radius_mm": 3, "length_mm": 12}},
    {"id": 3, "bull_nose_end_mill": {"radius_mm": 4, "corner_radius_mm": 1, "length_mm": 15}},
    {"id": 4, "tapered_end_mill": {"tip_radius_mm": 1, "half_angle_rad": 0.1, "length_mm": 10}},
    {"id": 5, "turning_insert": {"nose_radius_mm": 0.4, "included_angle_rad": 1.0,
                                 "edge_length_mm": 6, "thickness_mm": 3}},
    {"id": 6, "grinding_wheel": {"radius_mm": 20, "width_mm": 6, "edge_radius_mm": 1}},
    {"id": 7, "broach": {"teeth": [{"tooth_id": 4, "width_mm": 2,
        "profile_mm": [{"x": 0, "y": 0}, {"x": 3, "y": 0}, {"x": 3, "y": 1}]}]}}])";
  const auto scene = loadSceneJson(sceneJson(p));
  ASSERT_TRUE(loads(scene));
  ASSERT_EQ(scene->tools.size(), 7u);
  const ToolKind kinds[] = {ToolKind::FlatEndMill,     ToolKind::BallEndMill,
                            ToolKind::BullNoseEndMill, ToolKind::TaperedEndMill,
                            ToolKind::TurningInsert,   ToolKind::GrindingWheel,
                            ToolKind::Broach};
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(scene->tools[i].id, i + 1);
    EXPECT_EQ(scene->tools[i].kind, kinds[i]) << toolKindName(kinds[i]);
    EXPECT_FALSE(scene->tools[i].parts.empty());
  }
  EXPECT_EQ(scene->toolIndex(5), std::optional<std::size_t>(4));
  EXPECT_EQ(scene->tools[6].tooth_ids, std::vector<std::uint32_t>{4});
  // Tapered: the top radius is tip + length * tan(half angle).
  const auto* cone = std::get_if<Frustum>(&scene->tools[3].parts[0].shape);
  ASSERT_NE(cone, nullptr);
  EXPECT_NEAR(cone->r1, 1.0 + 10.0 * std::tan(0.1), 1e-12);
  // Grinding wheel: two rounded rims and the core between them.
  EXPECT_EQ(scene->tools[5].parts.size(), 3u);
}

TEST(SceneLoad, CylinderAndTubeStocksWithPlacement) {
  const auto cylinder = loadSceneJson(sceneWithStock(R"({
      "cylinder": {"base_center_mm": {"x": 1, "y": 2, "z": 3}, "axis": {"z": 4},
                   "radius_mm": 5, "length_mm": 10},
      "placement": {"translation_mm": {"x": 10}}})"));
  ASSERT_TRUE(loads(cylinder));
  const auto* c = std::get_if<CylinderShape>(&cylinder->stock.shape());
  ASSERT_NE(c, nullptr);
  expectVec(c->axis, Vec3(0, 0, 1), 1e-15);  // normalised
  expectVec(c->base_center_mm, Vec3(11, 2, 3), 0.0);
  EXPECT_EQ(c->inner_radius_mm, 0.0);
  const Aabb b = cylinder->stock.bounds();
  expectVec(b.lo, Vec3(6, -3, 3), 1e-12);
  expectVec(b.hi, Vec3(16, 7, 13), 1e-12);

  const auto tube = loadSceneJson(sceneWithStock(R"({
      "tube": {"axis": {"x": -2}, "outer_radius_mm": 5, "inner_radius_mm": 3,
               "length_mm": 8}})"));
  ASSERT_TRUE(loads(tube));
  const auto* t = std::get_if<CylinderShape>(&tube->stock.shape());
  ASSERT_NE(t, nullptr);
  expectVec(t->axis, Vec3(-1, 0, 0), 1e-15);
  EXPECT_EQ(t->radius_mm, 5.0);
  EXPECT_EQ(t->inner_radius_mm, 3.0);
  EXPECT_NEAR(tube->stock.volumeMm3(), std::acos(-1.0) * (25.0 - 9.0) * 8.0, 1e-9);
}

TEST(SceneLoad, NonConvexBroachToothSplitsIntoConvexParts) {
  // An L-shaped tooth (non-convex, clockwise) and a triangular one.
  const auto scene = loadSceneJson(sceneWithSecondTool(R"("broach": {"teeth": [
      {"tooth_id": 5, "offset_along_cut_mm": 1.5, "width_mm": 2, "profile_mm": [
          {"x": 0, "y": 0}, {"x": 0, "y": 4}, {"x": 1, "y": 4}, {"x": 1, "y": 1},
          {"x": 4, "y": 1}, {"x": 4, "y": 0}]},
      {"tooth_id": 9, "offset_along_cut_mm": 6, "width_mm": 1, "profile_mm": [
          {"x": 0, "y": 0}, {"x": 2, "y": 0}, {"x": 0, "y": 2}]}]})"));
  ASSERT_TRUE(loads(scene));
  ASSERT_EQ(scene->tools.size(), 2u);
  const Tool& broach = scene->tools[1];
  EXPECT_EQ(broach.kind, ToolKind::Broach);
  EXPECT_EQ(broach.tooth_ids, (std::vector<std::uint32_t>{5, 9}));
  std::size_t l_parts = 0;
  double l_area_mm2 = 0;
  for (const ConvexPart& part : broach.parts) {
    const auto* prism = std::get_if<Prism>(&part.shape);
    ASSERT_NE(prism, nullptr);
    double twice_area = 0;
    for (std::size_t i = 0; i < prism->polygon.size(); ++i) {
      const Vec2& a = prism->polygon[i];
      const Vec2& b = prism->polygon[(i + 1) % prism->polygon.size()];
      twice_area += a.x * b.y - a.y * b.x;
    }
    EXPECT_GT(twice_area, 0.0);  // counter-clockwise convex parts
    if (part.tooth_slot == 0) {
      ++l_parts;
      l_area_mm2 += 0.5 * twice_area;
      EXPECT_EQ(prism->w0, 1.5);
      EXPECT_EQ(prism->w1, 3.5);
    } else {
      EXPECT_EQ(part.tooth_slot, 1u);
      EXPECT_EQ(prism->w0, 6.0);
      EXPECT_EQ(prism->w1, 7.0);
    }
  }
  EXPECT_GT(l_parts, 1u);                   // the L cannot be one convex part
  EXPECT_NEAR(l_area_mm2, 7.0, 1e-12);      // the parts tile the L: 4 + 3 mm^2
  EXPECT_GT(broach.parts.size(), l_parts);  // and the triangle has its own
}

TEST(SceneLoad, PoseAxisCarriesToLaterPosesAndIsNormalised) {
  SceneParts p;
  p.processes = R"([
    {"name": "five-axis", "toolpath": {"tool_id": 1, "poses": [
      {"position_mm": {"x": 0, "y": 0, "z": 8}},
      {"position_mm": {"x": 1, "y": 0, "z": 8}, "axis": {"x": 0, "y": 3, "z": 4}},
      {"position_mm": {"x": 2, "y": 0, "z": 8}},
      {"position_mm": {"x": 3, "y": 0, "z": 8}},
      {"position_mm": {"x": 4, "y": 0, "z": 8}, "axis": {"x": -0.001, "y": 0, "z": 0}},
      {"position_mm": {"x": 5, "y": 0, "z": 8}}]}},
    {"name": "next", "toolpath": {"tool_id": 1, "poses": [
      {"position_mm": {"x": 6, "y": 0, "z": 8}},
      {"position_mm": {"x": 7, "y": 0, "z": 8}, "axis": {"x": 1, "y": 1, "z": 1}}]}}])";
  const auto scene = loadSceneJson(sceneJson(p));
  ASSERT_TRUE(loads(scene));
  ASSERT_EQ(scene->processes.size(), 2u);
  const auto& a = scene->processes[0].toolpath.poses;
  ASSERT_EQ(a.size(), 6u);
  expectVec(a[0].axis, Vec3(0, 0, 1), 0.0);  // first pose without axis: +z
  expectVec(a[1].axis, Vec3(0, 0.6, 0.8), 1e-15);
  expectVec(a[2].axis, Vec3(0, 0.6, 0.8), 1e-15);  // carried
  expectVec(a[3].axis, Vec3(0, 0.6, 0.8), 1e-15);
  expectVec(a[4].axis, Vec3(-1, 0, 0), 1e-15);  // short axes are normalised too
  expectVec(a[5].axis, Vec3(-1, 0, 0), 1e-15);
  for (const Pose& pose : a) EXPECT_NEAR(glm::length(pose.axis), 1.0, 1e-15);
  expectVec(a[4].position_mm, Vec3(4, 0, 8), 0.0);
  // A process starts again from +z, whatever the previous process ended with.
  const auto& b = scene->processes[1].toolpath.poses;
  ASSERT_EQ(b.size(), 2u);
  expectVec(b[0].axis, Vec3(0, 0, 1), 0.0);
  expectVec(b[1].axis, Vec3(1, 1, 1) / std::sqrt(3.0), 1e-15);
  EXPECT_EQ(scene->moveCount(), 6u);
}

TEST(SceneLoad, SettingsAreTakenAndDefaulted) {
  const auto defaulted = loadSceneJson(sceneWithSettings("{}"));
  ASSERT_TRUE(loads(defaulted));
  EXPECT_EQ(defaulted->settings.resolution_mm, 0.1);
  expectVec(defaulted->settings.grid_offset_cells, Vec3(0.0), 0.0);
  EXPECT_EQ(defaulted->settings.merge_tolerance_mm, 0.0);
  EXPECT_EQ(defaulted->settings.axis_tolerance_mm, 0.0);

  const auto given = loadSceneJson(sceneWithSettings(R"({"resolution_mm": 0.25,
      "grid_offset_cells": {"x": 0.5, "y": 0, "z": 0.999}, "merge_tolerance_mm": -1,
      "axis_tolerance_mm": 0.01})"));
  ASSERT_TRUE(loads(given));
  EXPECT_EQ(given->settings.resolution_mm, 0.25);
  expectVec(given->settings.grid_offset_cells, Vec3(0.5, 0, 0.999), 0.0);
  EXPECT_EQ(given->settings.merge_tolerance_mm, -1.0);  // negative: never merge
  EXPECT_EQ(given->settings.axis_tolerance_mm, 0.01);
}

TEST(SceneLoad, CoordinatesUpToTheLimitAreAccepted) {
  const auto scene = loadSceneJson(sceneWithPoses(R"([
      {"position_mm": {"x": 1000000, "y": -1000000, "z": 8}}])"));
  ASSERT_TRUE(loads(scene));
  EXPECT_EQ(scene->processes[0].toolpath.poses[0].position_mm.x, kMaxLengthMm);
  EXPECT_EQ(scene->processes[0].toolpath.poses[0].position_mm.y, -kMaxLengthMm);
}

// ---------------------------------------------------------------------------------------------
// Non-finite numbers: protobuf's JSON mapping takes "NaN", "Infinity" and "-Infinity" for doubles.

TEST(SceneLoadErrors, NanAndInfinityAreRefusedWithTheirField) {
  struct Case {
    std::string json;
    std::string needle;  // "path: value"
  };
  const Case cases[] = {
      {sceneWithSecondTool(R"("ball_end_mill": {"radius_mm": "NaN", "length_mm": 20})"),
       "tools[1].ball_end_mill.radius_mm: nan"},
      {sceneWithSecondTool(R"("flat_end_mill": {"radius_mm": 2, "length_mm": "Infinity"})"),
       "tools[1].flat_end_mill.length_mm: inf"},
      {sceneWithSecondTool(
           R"("turning_insert": {"nose_radius_mm": 0.4, "included_angle_rad": 1,
               "edge_length_mm": 5, "thickness_mm": 2, "orientation_rad": "-Infinity"})"),
       "tools[1].turning_insert.orientation_rad: -inf"},
      {sceneWithSecondTool(R"("broach": {"teeth": [{"width_mm": 1, "profile_mm": [
           {"x": 0, "y": 0}, {"x": 1, "y": 0}, {"x": 1, "y": "NaN"}]}]})"),
       "tools[1].broach.teeth[0].profile_mm[2].y: nan"},
      {sceneWithPoses(R"([{"position_mm": {"x": 0, "y": 0, "z": 8}},
                         {"position_mm": {"x": 0, "y": "Infinity", "z": 8}}])"),
       "processes[0].toolpath.poses[1].position_mm.y: inf"},
      {sceneWithPoses(R"([{"position_mm": {"z": 8}, "axis": {"x": "NaN", "z": 1}}])"),
       "processes[0].toolpath.poses[0].axis.x: nan"},
      {sceneWithStock(R"({"box": {"min_mm": {"z": "-Infinity"},
                                  "max_mm": {"x": 1, "y": 1, "z": 1}}})"),
       "stock.box.min_mm.z: -inf"},
      {sceneWithStock(R"({"cylinder": {"axis": {"z": 1}, "radius_mm": "Infinity",
                                       "length_mm": 5}})"),
       "stock.cylinder.radius_mm: inf"},
      {sceneWithStock(R"({"box": {"max_mm": {"x": 1, "y": 1, "z": 1}},
                          "placement": {"translation_mm": {"y": "NaN"}}})"),
       "stock.placement.translation_mm.y: nan"},
      {sceneWithSettings(R"({"resolution_mm": "NaN"})"), "settings.resolution_mm: nan"},
      {sceneWithSettings(R"({"grid_offset_cells": {"x": "Infinity"}})"),
       "settings.grid_offset_cells.x: inf"},
      {sceneWithSettings(R"({"merge_tolerance_mm": "-Infinity"})"),
       "settings.merge_tolerance_mm: -inf"},
      {sceneWithSettings(R"({"axis_tolerance_mm": "NaN"})"), "settings.axis_tolerance_mm: nan"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.needle);
    EXPECT_TRUE(failsNaming(loadSceneJson(c.json), {c.needle, "is not a finite number"}));
  }
}

// ---------------------------------------------------------------------------------------------
// Tool dimensions.

TEST(SceneLoadErrors, NegativeAndZeroToolDimensionsForEveryKind) {
  struct Case {
    std::string shape;
    std::string needle;  // "path: value"
    std::string_view rule;
  };
  const Case cases[] = {
      {R"("flat_end_mill": {"radius_mm": -5, "length_mm": 20})",
       "tools[1].flat_end_mill.radius_mm: -5", "must be > 0"},
      {R"("flat_end_mill": {"radius_mm": 0, "length_mm": 20})",
       "tools[1].flat_end_mill.radius_mm: 0", "must be > 0"},
      {R"("flat_end_mill": {"radius_mm": 5, "length_mm": -20})",
       "tools[1].flat_end_mill.length_mm: -20", "must be > 0"},
      {R"("ball_end_mill": {"radius_mm": -5, "length_mm": 20})",
       "tools[1].ball_end_mill.radius_mm: -5", "must be > 0"},
      {R"("ball_end_mill": {"radius_mm": 0, "length_mm": 20})",
       "tools[1].ball_end_mill.radius_mm: 0", "must be > 0"},
      {R"("ball_end_mill": {"radius_mm": 5})", "tools[1].ball_end_mill.length_mm: 0",
       "must be > 0"},
      {R"("bull_nose_end_mill": {"radius_mm": -4, "corner_radius_mm": 1, "length_mm": 20})",
       "tools[1].bull_nose_end_mill.radius_mm: -4", "must be > 0"},
      {R"("bull_nose_end_mill": {"radius_mm": 0, "corner_radius_mm": 1, "length_mm": 20})",
       "tools[1].bull_nose_end_mill.radius_mm: 0", "must be > 0"},
      {R"("bull_nose_end_mill": {"radius_mm": 4, "corner_radius_mm": -1, "length_mm": 20})",
       "tools[1].bull_nose_end_mill.corner_radius_mm: -1", "must be > 0"},
      {R"("bull_nose_end_mill": {"radius_mm": 4, "length_mm": 20})",
       "tools[1].bull_nose_end_mill.corner_radius_mm: 0", "must be > 0"},
      {R"("tapered_end_mill": {"tip_radius_mm": -1, "half_angle_rad": 0.1, "length_mm": 9})",
       "tools[1].tapered_end_mill.tip_radius_mm: -1", "must be > 0"},
      {R"("tapered_end_mill": {"tip_radius_mm": 0, "half_angle_rad": 0.1, "length_mm": 9})",
       "tools[1].tapered_end_mill.tip_radius_mm: 0", "must be > 0"},
      {R"("tapered_end_mill": {"tip_radius_mm": 1, "half_angle_rad": -0.1, "length_mm": 9})",
       "tools[1].tapered_end_mill.half_angle_rad: -0.1", "must be >= 0"},
      {R"("tapered_end_mill": {"tip_radius_mm": 1, "half_angle_rad": 1.5, "length_mm": 9})",
       "tools[1].tapered_end_mill.half_angle_rad: 1.5", "must be below 1.5"},
      {R"("turning_insert": {"nose_radius_mm": -0.4, "included_angle_rad": 1,
                             "edge_length_mm": 5, "thickness_mm": 2})",
       "tools[1].turning_insert.nose_radius_mm: -0.4", "must be > 0"},
      {R"("turning_insert": {"nose_radius_mm": 0, "included_angle_rad": 1,
                             "edge_length_mm": 5, "thickness_mm": 2})",
       "tools[1].turning_insert.nose_radius_mm: 0", "must be > 0"},
      {R"("turning_insert": {"nose_radius_mm": 0.4, "included_angle_rad": 1,
                             "edge_length_mm": 5, "thickness_mm": -2})",
       "tools[1].turning_insert.thickness_mm: -2", "must be > 0"},
      {R"("turning_insert": {"nose_radius_mm": 0.4, "included_angle_rad": 3.5,
                             "edge_length_mm": 5, "thickness_mm": 2})",
       "tools[1].turning_insert.included_angle_rad: 3.5", "must be in [0.01, pi)"},
      {R"("grinding_wheel": {"radius_mm": -20, "width_mm": 6})",
       "tools[1].grinding_wheel.radius_mm: -20", "must be > 0"},
      {R"("grinding_wheel": {"radius_mm": 0, "width_mm": 6})",
       "tools[1].grinding_wheel.radius_mm: 0", "must be > 0"},
      {R"("grinding_wheel": {"radius_mm": 20, "width_mm": 0})",
       "tools[1].grinding_wheel.width_mm: 0", "must be > 0"},
      {R"("grinding_wheel": {"radius_mm": 20, "width_mm": 6, "edge_radius_mm": -0.5})",
       "tools[1].grinding_wheel.edge_radius_mm: -0.5", "must be >= 0"},
      {R"("broach": {"teeth": [{"width_mm": -1, "profile_mm": [
           {"x": 0, "y": 0}, {"x": 1, "y": 0}, {"x": 0, "y": 1}]}]})",
       "tools[1].broach.teeth[0].width_mm: -1", "must be > 0"},
      {R"("broach": {"teeth": [{"profile_mm": [
           {"x": 0, "y": 0}, {"x": 1, "y": 0}, {"x": 0, "y": 1}]}]})",
       "tools[1].broach.teeth[0].width_mm: 0", "must be > 0"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.needle);
    EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(c.shape)), {c.needle, c.rule}));
  }
}

TEST(SceneLoadErrors, BullNoseCornerLargerThanRadius) {
  EXPECT_TRUE(failsNaming(
      loadSceneJson(sceneWithSecondTool(
          R"("bull_nose_end_mill": {"radius_mm": 2, "corner_radius_mm": 3, "length_mm": 20})")),
      {"tools[1].bull_nose_end_mill.corner_radius_mm: 3", "must not exceed radius_mm (2)"}));
  // Equal is a ball nose and loads.
  EXPECT_TRUE(loads(loadSceneJson(sceneWithSecondTool(
      R"("bull_nose_end_mill": {"radius_mm": 2, "corner_radius_mm": 2, "length_mm": 20})"))));
}

TEST(SceneLoadErrors, GrindingWheelEdgeRadiusAboveHalfTheWidth) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(
                              R"("grinding_wheel": {"radius_mm": 20, "width_mm": 4,
                                                    "edge_radius_mm": 2.5})")),
                          {"tools[1].grinding_wheel.edge_radius_mm: 2.5", "width_mm"}));
  // Exactly half the width: fully rounded rims, no cylindrical core.
  const auto full = loadSceneJson(sceneWithSecondTool(
      R"("grinding_wheel": {"radius_mm": 20, "width_mm": 4, "edge_radius_mm": 2})"));
  ASSERT_TRUE(loads(full));
  EXPECT_EQ(full->tools[1].parts.size(), 2u);
}

TEST(SceneLoadErrors, TaperWhoseTopIsOutOfRange) {
  // tip + length * tan(1.45) = 1 + 9e5 * 8.2 is far beyond kMaxLengthMm.
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(
                              R"("tapered_end_mill": {"tip_radius_mm": 1, "half_angle_rad": 1.45,
                                                      "length_mm": 900000})")),
                          {"tools[1].tapered_end_mill.length_mm: ", "out of range"}));
}

TEST(SceneLoadErrors, ToolWithoutShape) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(R"("name": "nothing")")),
                          {"tools[1]: has no shape", "flat_end_mill"}));
}

// ---------------------------------------------------------------------------------------------
// Tool ids.

TEST(SceneLoadErrors, UnknownToolIdListsTheKnownIds) {
  SceneParts p;
  p.tools = R"([{"id": 3, "flat_end_mill": {"radius_mm": 2, "length_mm": 10}},
                {"id": 8, "ball_end_mill": {"radius_mm": 2, "length_mm": 10}}])";
  p.processes = R"([{"toolpath": {"tool_id": 3, "poses": [{"position_mm": {}}]}},
                    {"toolpath": {"tool_id": 7, "poses": [{"position_mm": {}}]}}])";
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneJson(p)),
                          {"processes[1].toolpath.tool_id: 7", "names no tool", "3, 8"}));

  p.tools = "[]";
  p.processes = R"([{"toolpath": {"tool_id": 1, "poses": [{"position_mm": {}}]}}])";
  EXPECT_TRUE(
      failsNaming(loadSceneJson(sceneJson(p)), {"processes[0].toolpath.tool_id: 1", "none"}));
}

TEST(SceneLoadErrors, DuplicateToolIds) {
  SceneParts p;
  p.tools = R"([{"id": 4, "flat_end_mill": {"radius_mm": 2, "length_mm": 10}},
                {"id": 1, "flat_end_mill": {"radius_mm": 2, "length_mm": 10}},
                {"id": 4, "ball_end_mill": {"radius_mm": 2, "length_mm": 10}}])";
  EXPECT_TRUE(
      failsNaming(loadSceneJson(sceneJson(p)), {"tools[2].id: 4", "already used by tools[0]"}));
}

TEST(SceneLoadErrors, ToolIdZeroIsReserved) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(R"("flat_end_mill": {"radius_mm": 1,
      "length_mm": 1}}, {"id": 0, "flat_end_mill": {"radius_mm": 1, "length_mm": 1})")),
                          {"tools[2].id: 0", "reserved"}));
  // A tool without an id has id 0.
  SceneParts p;
  p.tools = R"([{"flat_end_mill": {"radius_mm": 2, "length_mm": 10}}])";
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneJson(p)), {"tools[0].id: 0", "reserved"}));
}

// ---------------------------------------------------------------------------------------------
// Stock.

TEST(SceneLoadErrors, MissingStockOrStockWithoutShape) {
  SceneParts p;
  p.stock.clear();
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneJson(p)), {"stock: missing"}));
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithStock("{}")), {"stock: has no shape"}));
}

TEST(SceneLoadErrors, BoxMaxNotAboveMin) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithStock(R"({"box": {
      "min_mm": {"x": 0, "y": 5, "z": 0}, "max_mm": {"x": 10, "y": 5, "z": 10}}})")),
                          {"stock.box.max_mm.y: 5", "min_mm.y (5)"}));
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithStock(R"({"box": {
      "min_mm": {"x": 0, "y": 0, "z": 3}, "max_mm": {"x": 10, "y": 10, "z": -2}}})")),
                          {"stock.box.max_mm.z: -2", "min_mm.z (3)"}));
  // An empty box (all zero) fails on x first.
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithStock(R"({"box": {}})")),
                          {"stock.box.max_mm.x: 0", "min_mm.x (0)"}));
}

TEST(SceneLoadErrors, ZeroCylinderOrTubeAxis) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithStock(R"({"cylinder": {
      "axis": {"x": 0, "y": 0, "z": 0}, "radius_mm": 5, "length_mm": 10}})")),
                          {"stock.cylinder.axis", "(0, 0, 0)", "not a direction"}));
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithStock(R"({"tube": {
      "outer_radius_mm": 5, "inner_radius_mm": 2, "length_mm": 10}})")),
                          {"stock.tube.axis", "(0, 0, 0)", "not a direction"}));
}

TEST(SceneLoadErrors, CylinderDimensions) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithStock(R"({"cylinder": {
      "axis": {"z": 1}, "radius_mm": -5, "length_mm": 10}})")),
                          {"stock.cylinder.radius_mm: -5", "must be > 0"}));
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithStock(R"({"cylinder": {
      "axis": {"z": 1}, "radius_mm": 5}})")),
                          {"stock.cylinder.length_mm: 0", "must be > 0"}));
}

TEST(SceneLoadErrors, TubeInnerNotBelowOuter) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithStock(R"({"tube": {"axis": {"z": 1},
      "outer_radius_mm": 5, "inner_radius_mm": 6, "length_mm": 10}})")),
                          {"stock.tube.inner_radius_mm: 6", "outer_radius_mm (5)"}));
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithStock(R"({"tube": {"axis": {"z": 1},
      "outer_radius_mm": 5, "inner_radius_mm": 5, "length_mm": 10}})")),
                          {"stock.tube.inner_radius_mm: 5", "outer_radius_mm (5)"}));
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithStock(R"({"tube": {"axis": {"z": 1},
      "outer_radius_mm": 5, "length_mm": 10}})")),
                          {"stock.tube.inner_radius_mm: 0", "must be > 0"}));
}

// ---------------------------------------------------------------------------------------------
// Broach teeth.

TEST(SceneLoadErrors, BroachWithoutTeeth) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(R"("broach": {})")),
                          {"tools[1].broach.teeth", "empty"}));
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(R"("broach": {"teeth": []})")),
                          {"tools[1].broach.teeth", "empty"}));
}

TEST(SceneLoadErrors, SelfIntersectingBroachProfile) {
  // A bow-tie: edges 0 (0,0)-(2,2) and 2 (2,0)-(0,2) cross.
  EXPECT_TRUE(failsNaming(
      loadSceneJson(sceneWithSecondTool(R"("broach": {"teeth": [
      {"tooth_id": 1, "width_mm": 1, "profile_mm": [{"x": 0, "y": 0}, {"x": 1, "y": 0},
                                                     {"x": 0, "y": 1}]},
      {"tooth_id": 2, "width_mm": 1, "profile_mm": [
          {"x": 0, "y": 0}, {"x": 2, "y": 2}, {"x": 2, "y": 0}, {"x": 0, "y": 2}]}]})")),
      {"tools[1].broach.teeth[1].profile_mm", "not a simple polygon", "edges 0 and 2"}));
}

TEST(SceneLoadErrors, DegenerateBroachProfiles) {
  // Too few vertices, a repeated vertex, collinear vertices (no area).
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(R"("broach": {"teeth": [
      {"width_mm": 1, "profile_mm": [{"x": 0, "y": 0}, {"x": 2, "y": 2}]}]})")),
                          {"tools[1].broach.teeth[0].profile_mm", "has 2 vertices"}));
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(R"("broach": {"teeth": [
      {"width_mm": 1, "profile_mm": [{"x": 0, "y": 0}, {"x": 2, "y": 0}, {"x": 2, "y": 0},
                                     {"x": 0, "y": 2}]}]})")),
                          {"tools[1].broach.teeth[0].profile_mm", "coincide"}));
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(R"("broach": {"teeth": [
      {"width_mm": 1, "profile_mm": [{"x": 0, "y": 0}, {"x": 1, "y": 1}, {"x": 2, "y": 2}]}]})")),
                          {"tools[1].broach.teeth[0].profile_mm", "not a simple polygon"}));
}

TEST(SceneLoadErrors, DuplicateToothIds) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(R"("broach": {"teeth": [
      {"tooth_id": 3, "width_mm": 1, "profile_mm": [{"x": 0, "y": 0}, {"x": 1, "y": 0},
                                                     {"x": 0, "y": 1}]},
      {"tooth_id": 4, "width_mm": 1, "profile_mm": [{"x": 0, "y": 0}, {"x": 1, "y": 0},
                                                     {"x": 0, "y": 1}]},
      {"tooth_id": 3, "width_mm": 1, "profile_mm": [{"x": 0, "y": 0}, {"x": 1, "y": 0},
                                                     {"x": 0, "y": 1}]}]})")),
                          {"tools[1].broach.teeth[2].tooth_id: 3", "already used by teeth[0]"}));
}

// ---------------------------------------------------------------------------------------------
// Processes and poses.

TEST(SceneLoadErrors, PoseWithoutPosition) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithPoses(R"([
      {"position_mm": {"x": 0, "y": 0, "z": 8}}, {"axis": {"z": 1}}])")),
                          {"processes[0].toolpath.poses[1].position_mm", "missing"}));
}

TEST(SceneLoadErrors, EmptyPoses) {
  EXPECT_TRUE(
      failsNaming(loadSceneJson(sceneWithPoses("[]")), {"processes[0].toolpath.poses", "empty"}));
}

TEST(SceneLoadErrors, ZeroPoseAxis) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithPoses(R"([{"position_mm": {"z": 8}},
      {"position_mm": {"z": 8}, "axis": {"x": 0, "y": 0, "z": 0}}])")),
                          {"processes[0].toolpath.poses[1].axis", "(0, 0, 0)", "not a direction"}));
}

TEST(SceneLoadErrors, ProcessWithoutToolpath) {
  SceneParts p;
  p.processes = R"([{"name": "nothing"}])";
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneJson(p)), {"processes[0]", "has no kind"}));
}

// ---------------------------------------------------------------------------------------------
// Settings.

TEST(SceneLoadErrors, NegativeResolution) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSettings(R"({"resolution_mm": -0.5})")),
                          {"settings.resolution_mm: -0.5", "must be > 0"}));
}

TEST(SceneLoadErrors, GridOffsetOutsideTheUnitInterval) {
  EXPECT_TRUE(failsNaming(
      loadSceneJson(sceneWithSettings(R"({"grid_offset_cells": {"x": 0.5, "y": 1, "z": 0}})")),
      {"settings.grid_offset_cells.y: 1", "outside [0, 1)"}));
  EXPECT_TRUE(
      failsNaming(loadSceneJson(sceneWithSettings(R"({"grid_offset_cells": {"z": -0.25}})")),
                  {"settings.grid_offset_cells.z: -0.25", "outside [0, 1)"}));
}

TEST(SceneLoadErrors, NegativeAxisTolerance) {
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSettings(R"({"axis_tolerance_mm": -0.01})")),
                          {"settings.axis_tolerance_mm: -0.01", "must be >= 0"}));
}

// ---------------------------------------------------------------------------------------------
// Coordinates and lengths beyond kMaxLengthMm (1e6 mm).

TEST(SceneLoadErrors, CoordinatesBeyondTheLimit) {
  struct Case {
    std::string json;
    std::string needle;
  };
  const Case cases[] = {
      {sceneWithPoses(R"([{"position_mm": {"x": 1234567.5, "y": 0, "z": 8}}])"),
       "processes[0].toolpath.poses[0].position_mm.x: 1234567.5"},
      {sceneWithPoses(R"([{"position_mm": {"x": 1000000.5}}])"),
       "processes[0].toolpath.poses[0].position_mm.x: 1000000.5"},
      {sceneWithStock(R"({"box": {"max_mm": {"x": 1234567.5, "y": 1, "z": 1}}})"),
       "stock.box.max_mm.x: 1234567.5"},
      {sceneWithStock(R"({"box": {"max_mm": {"x": 1, "y": 1, "z": 1}},
                          "placement": {"translation_mm": {"z": -1234567.5}}})"),
       "stock.placement.translation_mm.z: -1234567.5"},
      {sceneWithStock(R"({"cylinder": {"base_center_mm": {"y": 1234567.5}, "axis": {"z": 1},
                                       "radius_mm": 5, "length_mm": 10}})"),
       "stock.cylinder.base_center_mm.y: 1234567.5"},
      {sceneWithStock(R"({"tube": {"axis": {"z": 1}, "outer_radius_mm": 5,
                                   "inner_radius_mm": 1, "length_mm": 1234567.5}})"),
       "stock.tube.length_mm: 1234567.5"},
      {sceneWithSecondTool(R"("flat_end_mill": {"radius_mm": 2, "length_mm": 1234567.5})"),
       "tools[1].flat_end_mill.length_mm: 1234567.5"},
      {sceneWithSecondTool(R"("grinding_wheel": {"radius_mm": 1234567.5, "width_mm": 2})"),
       "tools[1].grinding_wheel.radius_mm: 1234567.5"},
      {sceneWithSecondTool(R"("broach": {"teeth": [{"width_mm": 1, "profile_mm": [
           {"x": 0, "y": 0}, {"x": -1234567.5, "y": 0}, {"x": 0, "y": 1}]}]})"),
       "tools[1].broach.teeth[0].profile_mm[1].x: -1234567.5"},
      {sceneWithSecondTool(R"("broach": {"teeth": [{"width_mm": 1,
           "offset_along_cut_mm": 1234567.5,
           "profile_mm": [{"x": 0, "y": 0}, {"x": 1, "y": 0}, {"x": 0, "y": 1}]}]})"),
       "tools[1].broach.teeth[0].offset_along_cut_mm: 1234567.5"},
      {sceneWithSettings(R"({"resolution_mm": 1234567.5})"), "settings.resolution_mm: 1234567.5"},
      {sceneWithSettings(R"({"merge_tolerance_mm": -1234567.5})"),
       "settings.merge_tolerance_mm: -1234567.5"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.needle);
    EXPECT_TRUE(failsNaming(loadSceneJson(c.json), {c.needle, "out of range"}));
  }
}

// ---------------------------------------------------------------------------------------------
// JSON that is not a dextwin.v1.Scene, and files.

TEST(SceneLoadErrors, UnknownFieldsAreRefusedByName) {
  EXPECT_TRUE(failsNaming(
      loadSceneJson(
          sceneWithSecondTool(R"("ball_end_mill": {"radius_inches": 5, "length_mm": 20})")),
      {"does not match dextwin.v1.Scene", "tools[1].ball_end_mill", "radius_inches"}));
  SceneParts p;
  p.settings = R"({"resolution": 0.5})";
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneJson(p)), {"settings", "resolution"}));
  EXPECT_TRUE(failsNaming(loadSceneJson(R"({"stok": {}})"), {"stok"}));
}

TEST(SceneLoadErrors, WrongJsonTypesAreRefused) {
  // A string where a number belongs.
  EXPECT_TRUE(failsNaming(
      loadSceneJson(
          sceneWithSecondTool(R"("ball_end_mill": {"radius_mm": "five", "length_mm": 20})")),
      {"does not match dextwin.v1.Scene", "tools[1].ball_end_mill.radius_mm", "five"}));
  // Unsigned ids out of range.
  SceneParts p;
  p.tools = R"([{"id": -1, "flat_end_mill": {"radius_mm": 2, "length_mm": 10}}])";
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneJson(p)), {"tools[0].id", "-1"}));
  p.tools = R"([{"id": 4294967296, "flat_end_mill": {"radius_mm": 2, "length_mm": 10}}])";
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneJson(p)), {"tools[0].id", "4294967296"}));
  // A number beyond double's range.
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(
                              R"("ball_end_mill": {"radius_mm": 1e400, "length_mm": 20})")),
                          {"does not match dextwin.v1.Scene", "1e400"}));
  // Two shapes for one tool.
  EXPECT_TRUE(failsNaming(loadSceneJson(sceneWithSecondTool(
                              R"("ball_end_mill": {"radius_mm": 1, "length_mm": 2},
                                 "flat_end_mill": {"radius_mm": 1, "length_mm": 2})")),
                          {"tools[1]", "flat_end_mill"}));
}

TEST(SceneLoadErrors, MalformedJson) {
  const std::string good = sceneJson(SceneParts{});
  ASSERT_TRUE(loads(loadSceneJson(good)));
  for (const std::string& bad :
       {good.substr(0, good.size() / 2), good + "}", std::string(""), std::string("[]"),
        std::string("null"), std::string("{\"name\": x}")}) {
    SCOPED_TRACE(bad);
    EXPECT_TRUE(failsNaming(loadSceneJson(bad), {"scene JSON does not match dextwin.v1.Scene: "}));
  }
}

TEST(SceneLoadErrors, MissingFile) {
  const std::string path = ::testing::TempDir() + "dextwin-no-such-scene.json";
  std::remove(path.c_str());
  EXPECT_TRUE(failsNaming(loadSceneFile(path), {path, "cannot open"}));
  // A directory opens as a stream but reads as nothing: still an error that starts with the path.
  const auto dir = loadSceneFile(::testing::TempDir());
  ASSERT_FALSE(dir.ok());
  EXPECT_EQ(dir.error().message.rfind(::testing::TempDir() + ": ", 0), 0u) << dir.error().message;
}

TEST(SceneLoadErrors, FileErrorsStartWithThePath) {
  const std::string path = ::testing::TempDir() + "dextwin-bad-radius.json";
  {
    std::ofstream out(path);
    out << sceneWithSecondTool(R"("ball_end_mill": {"radius_mm": -5, "length_mm": 20})");
  }
  const auto scene = loadSceneFile(path);
  ASSERT_TRUE(failsNaming(scene, {"tools[1].ball_end_mill.radius_mm: -5 must be > 0"}));
  EXPECT_EQ(scene.error().message.rfind(path + ": ", 0), 0u) << scene.error().message;
  std::filesystem::remove(path);
}

// ---------------------------------------------------------------------------------------------
// The message entry point.

TEST(SceneFromProto, ChecksTheMessageAsTheJsonPathDoes) {
  dextwin::v1::Scene msg;
  msg.set_name("proto");
  auto* box = msg.mutable_stock()->mutable_box();
  box->mutable_max_mm()->set_x(10);
  box->mutable_max_mm()->set_y(10);
  box->mutable_max_mm()->set_z(10);
  auto* tool = msg.add_tools();
  tool->set_id(2);
  tool->mutable_ball_end_mill()->set_radius_mm(3);
  tool->mutable_ball_end_mill()->set_length_mm(10);
  auto* path = msg.add_processes()->mutable_toolpath();
  path->set_tool_id(2);
  path->add_poses()->mutable_position_mm()->set_z(5);
  auto* turned = path->add_poses();
  turned->mutable_position_mm()->set_x(5);
  turned->mutable_axis()->set_x(2);

  const auto scene = sceneFromProto(msg);
  ASSERT_TRUE(loads(scene));
  EXPECT_EQ(scene->name, "proto");
  EXPECT_EQ(scene->tools[0].kind, ToolKind::BallEndMill);
  ASSERT_EQ(scene->processes[0].toolpath.poses.size(), 2u);
  expectVec(scene->processes[0].toolpath.poses[1].axis, Vec3(1, 0, 0), 1e-15);

  tool->mutable_ball_end_mill()->set_radius_mm(-5);
  EXPECT_TRUE(failsNaming(sceneFromProto(msg), {"tools[0].ball_end_mill.radius_mm: -5"}));
  tool->mutable_ball_end_mill()->set_radius_mm(std::nan(""));
  EXPECT_TRUE(failsNaming(sceneFromProto(msg), {"tools[0].ball_end_mill.radius_mm: nan"}));
  tool->mutable_ball_end_mill()->set_radius_mm(3);
  path->set_tool_id(9);
  EXPECT_TRUE(failsNaming(sceneFromProto(msg), {"processes[0].toolpath.tool_id: 9", "2"}));
  msg.clear_stock();
  EXPECT_TRUE(failsNaming(sceneFromProto(msg), {"stock: missing"}));
}

TEST(SceneLoadStandard, TurningLoadsWithItsNumbers) {
  const auto scene = loadSceneFile(scenePath("turning.json"));
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  ASSERT_EQ(scene->processes.size(), 1u);
  ASSERT_TRUE(scene->processes[0].turning.has_value());
  const TurningProcess& t = *scene->processes[0].turning;
  EXPECT_EQ(t.pass.axis, 2);
  EXPECT_EQ(t.nose_radius_mm, 0.8);
  EXPECT_EQ(t.pass.spindle_rpm, 1400);
  EXPECT_EQ(t.pass.feed_mm_per_rev, 0.14);
  EXPECT_EQ(t.pass.finished_radius_mm, 50);
  EXPECT_EQ(t.pass.start_mm, 100);
  EXPECT_EQ(t.pass.end_mm, 0);
  ASSERT_EQ(t.pass.vibration.modes().size(), 2u);
  EXPECT_EQ(t.pass.vibration.modes()[1].frequency_hz, 117.83);
  EXPECT_EQ(t.pass.vibration.modes()[1].amplitude_um, 0.5);
  EXPECT_EQ(t.pass.patch_name, "turned surface");
  EXPECT_EQ(t.pass.patch_angles, 359);
  EXPECT_EQ(t.pass.patch_axial_points, 1000);
  EXPECT_TRUE(scene->processes[0].toolpath.poses.empty());
}

TEST(SceneLoad, BadTurningNamesTheField) {
  const std::string insert = R"({"id": 2, "turning_insert": {"nose_radius_mm": 0.8,
      "included_angle_rad": 1, "edge_length_mm": 5, "thickness_mm": 2}})";
  const auto turning = [&](const std::string& fields) {
    SceneParts p;
    p.stock = R"({"cylinder": {"base_center_mm": {}, "axis": {"z": 1}, "radius_mm": 10,
        "length_mm": 20}})";
    p.tools = "[" + insert + R"(, {"id": 1, "flat_end_mill": {"radius_mm": 2, "length_mm": 10}}])";
    p.processes = R"([{"name": "turn", "turning": {)" + fields + "}}]";
    return loadSceneJson(sceneJson(p));
  };
  const std::string good = R"("tool_id": 2, "spindle_axis": {"z": 1}, "spindle_rpm": 1000,
      "feed_mm_per_rev": 0.1, "finished_radius_mm": 9, "start_mm": 20, "end_mm": 0)";
  EXPECT_TRUE(turning(good).ok()) << turning(good).error().message;
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string f = good;
    f.replace(f.find(from), from.size(), to);
    return turning(f);
  };
  EXPECT_TRUE(failsNaming(with(R"("tool_id": 2)", R"("tool_id": 1)"),
                          {"processes[0].turning.tool_id: 1", "not a turning insert"}));
  EXPECT_TRUE(failsNaming(with(R"("tool_id": 2)", R"("tool_id": 9)"),
                          {"processes[0].turning.tool_id: 9", "names no tool"}));
  EXPECT_TRUE(failsNaming(with(R"({"z": 1})", R"({"x": 1, "z": 1})"),
                          {"processes[0].turning.spindle_axis", "not along x, y or z"}));
  EXPECT_TRUE(failsNaming(with(R"("spindle_rpm": 1000)", R"("spindle_rpm": -3)"),
                          {"processes[0].turning.spindle_rpm: -3"}));
  EXPECT_TRUE(failsNaming(with(R"("end_mm": 0)", R"("end_mm": 20)"),
                          {"processes[0].turning.end_mm: 20", "no length"}));
  EXPECT_TRUE(failsNaming(with(R"("end_mm": 0)", R"("end_mm": 0, "vibration": {"modes": [
                              {"axis": 5, "frequency_hz": 10, "amplitude_um": 1}]})"),
                          {"processes[0].turning.vibration.modes[0].axis: 5"}));
  EXPECT_TRUE(failsNaming(with(R"("end_mm": 0)", R"("end_mm": 0, "vibration": {
                              "displacement_um": [{}, {}], "sample_rate_hz": 0})"),
                          {"processes[0].turning.vibration.sample_rate_hz: 0"}));
}

TEST(SceneLoad, BadGrindingNamesTheField) {
  const std::string wheel = R"({"id": 3, "grinding_wheel": {"radius_mm": 100, "width_mm": 20,
      "edge_radius_mm": 1, "grit": {"seed": 4, "rms_um": 0.5}}})";
  const auto grinding = [&](const std::string& wheel_json, const std::string& fields) {
    SceneParts p;
    p.stock = R"({"cylinder": {"base_center_mm": {}, "axis": {"z": 1}, "radius_mm": 10,
        "length_mm": 60}})";
    p.tools =
        "[" + wheel_json + R"(, {"id": 1, "flat_end_mill": {"radius_mm": 2, "length_mm": 10}}])";
    p.processes = R"([{"name": "grind", "grinding": {)" + fields + "}}]";
    return loadSceneJson(sceneJson(p));
  };
  const std::string good = R"("tool_id": 3, "spindle_axis": {"z": 1}, "spindle_rpm": 100,
      "traverse_mm_per_rev": 5, "finished_radius_mm": 9.5, "start_mm": 10, "end_mm": 50)";
  auto ok = grinding(wheel, good);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  const GrindingProcess& g = *ok->processes[0].grinding;
  EXPECT_EQ(g.wheel_width_mm, 20);
  EXPECT_EQ(g.edge_radius_mm, 1);
  EXPECT_EQ(g.grit.rms_um, 0.5);
  EXPECT_EQ(g.grit.seed, 4u);
  EXPECT_EQ(g.grit.axial_correlation_mm, 0.05);  // the defaults
  EXPECT_EQ(g.grit.circumferential_correlation_mm, 0.5);
  EXPECT_EQ(g.pass.patch_name, "grind");
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string f = good;
    f.replace(f.find(from), from.size(), to);
    return grinding(wheel, f);
  };
  EXPECT_TRUE(failsNaming(with(R"("tool_id": 3)", R"("tool_id": 1)"),
                          {"processes[0].grinding.tool_id: 1", "not a grinding wheel"}));
  EXPECT_TRUE(failsNaming(with(R"("traverse_mm_per_rev": 5)", R"("traverse_mm_per_rev": 0)"),
                          {"processes[0].grinding.traverse_mm_per_rev: 0"}));
  EXPECT_TRUE(failsNaming(with(R"({"z": 1})", R"({"x": 1, "y": 1})"),
                          {"processes[0].grinding.spindle_axis", "not along x, y or z"}));
  std::string bad_grit = wheel;
  bad_grit.replace(bad_grit.find(R"("rms_um": 0.5)"), 13, R"("rms_um": -2)");
  EXPECT_TRUE(failsNaming(grinding(bad_grit, good), {"tools[0].grinding_wheel.grit.rms_um: -2"}));
}

TEST(SceneLoad, BadBroachingNamesTheFieldAndOffsetsAreDrawnOnce) {
  const std::string broach = R"({"id": 5, "broach": {"teeth": [
      {"tooth_id": 1, "profile_mm": [{"x": -2, "y": -1}, {"x": 2, "y": -1}, {"x": 2, "y": 1},
                                     {"x": -2, "y": 1}], "offset_along_cut_mm": 10, "width_mm": 2},
      {"tooth_id": 2, "profile_mm": [{"x": -2, "y": -1}, {"x": 2, "y": -1}, {"x": 2, "y": 1.5},
                                     {"x": -2, "y": 1.5}], "offset_along_cut_mm": 0, "width_mm": 2}]}})";
  const auto broaching = [&](const std::string& fields) {
    SceneParts p;
    p.stock = R"({"box": {"min_mm": {}, "max_mm": {"x": 20, "y": 20, "z": 20}}})";
    p.tools = "[" + broach + "]";
    p.processes = R"([{"name": "broach", "broaching": {)" + fields + "}}]";
    return loadSceneJson(sceneJson(p));
  };
  const std::string good = R"("tool_id": 5, "start": {"position_mm": {"x": 10, "y": -20, "z": 20},
      "axis": {"y": 1}}, "stroke_mm": 60, "speed_mm_per_s": 50, "tooth_jitter_um": 2,
      "jitter_seed": 3, "tooth_offsets": [{"tooth_id": 2, "offset_um": {"x": 1.5, "y": -0.5}}])";
  auto ok = broaching(good);
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  const BroachingProcess& b = *ok->processes[0].broaching;
  ASSERT_EQ(b.teeth.size(), 2u);
  ASSERT_EQ(b.motion.tooth_offsets.size(), 2u);
  EXPECT_EQ(b.motion.tooth_offsets[1].offset_um, Vec2(1.5, -0.5));   // given
  EXPECT_GT(glm::length(b.motion.tooth_offsets[0].offset_um), 0.0);  // drawn
  EXPECT_LT(glm::length(b.motion.tooth_offsets[0].offset_um), 20.0);
  auto again = broaching(good);  // the same seed draws the same offsets
  EXPECT_EQ(again->processes[0].broaching->motion.tooth_offsets[0].offset_um,
            b.motion.tooth_offsets[0].offset_um);
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string f = good;
    f.replace(f.find(from), from.size(), to);
    return broaching(f);
  };
  EXPECT_TRUE(failsNaming(with(R"("speed_mm_per_s": 50)", R"("speed_mm_per_s": 0)"),
                          {"processes[0].broaching.speed_mm_per_s: 0"}));
  EXPECT_TRUE(failsNaming(with(R"("tooth_id": 2, "offset_um")", R"("tooth_id": 7, "offset_um")"),
                          {"processes[0].broaching.tooth_offsets[0].tooth_id: 7", "no tooth"}));
  EXPECT_TRUE(failsNaming(with(R"("tooth_jitter_um": 2)", R"("tooth_jitter_um": -1)"),
                          {"processes[0].broaching.tooth_jitter_um: -1"}));
  EXPECT_TRUE(failsNaming(with(R"("tool_id": 5)", R"("tool_id": 6)"),
                          {"processes[0].broaching.tool_id: 6", "names no tool"}));
}

}  // namespace
}  // namespace dextwin::sim
