// A viewer's text message (/ws): its view keys applied to the current view, "params" taken apart
// for the session, and each kind of bad message answered with the error that names it.
#include "view.h"

#include <gtest/gtest.h>
#include <boost/json/parse.hpp>
#include <boost/json/serialize.hpp>

#include <cmath>

namespace dextwin::server {
namespace {

TEST(ViewerMessage, AppliesItsKeysAndTakesParamsApart) {
  ViewSettings current;
  const ViewerMessage m = readViewerMessage(
      R"({"mode": "pbr", "width": 320, "zoom": 2.5, "params": {"materials": {"stock": {}}}})",
      current);
  ASSERT_FALSE(m.error) << m.error->message;
  EXPECT_EQ(m.view.mode, render::ViewMode::Pbr);
  EXPECT_EQ(m.view.width_px, 320);
  EXPECT_EQ(m.view.height_px, current.height_px);
  EXPECT_DOUBLE_EQ(m.view.zoom, 2.5);
  ASSERT_TRUE(m.params);
  EXPECT_EQ(boost::json::serialize(*m.params), R"({"materials":{"stock":{}}})");
}

TEST(ViewerMessage, NamesWhatIsWrongAndKeepsTheView) {
  ViewSettings current;
  current.width_px = 640;
  const ViewerMessage not_json = readViewerMessage("{\"mode\": ", current);
  ASSERT_TRUE(not_json.error);
  EXPECT_EQ(not_json.error->code, "bad_json");
  EXPECT_FALSE(not_json.params);
  const ViewerMessage array = readViewerMessage("[1, 2]", current);
  ASSERT_TRUE(array.error);
  EXPECT_NE(array.error->message.find("not an object"), std::string::npos);
  // A bad view key: the view stays, the params are still taken.
  const ViewerMessage bad =
      readViewerMessage(R"({"width": 5, "params": {"materials": {}}})", current);
  ASSERT_TRUE(bad.error);
  EXPECT_EQ(bad.error->code, "bad_view");
  EXPECT_EQ(bad.error->field, "width");
  EXPECT_NE(bad.error->message.find("5"), std::string::npos) << bad.error->message;
  EXPECT_EQ(bad.view, current);
  EXPECT_TRUE(bad.params);
  // Found by fuzz_viewer_message: a width beyond any integer type was converted (undefined).
  const ViewerMessage huge = readViewerMessage(R"({"width": 3.3e66})", current);
  ASSERT_TRUE(huge.error);
  EXPECT_NE(huge.error->message.find("width: 3.3e+66 is outside 16 ... 4096"), std::string::npos)
      << huge.error->message;
}

}  // namespace
}  // namespace dextwin::server

namespace dextwin::server {
namespace {

constexpr double kTolMm = 1e-9;  // the camera's arithmetic, on coordinates of about 100 mm

sim::Aabb standardBox() {
  return {sim::Vec3(0, 0, 0), sim::Vec3(100, 100, 50)};
}

TEST(CameraFor, PanMovesEyeAndTargetAcrossTheViewByHalfHeights) {
  ViewSettings view;
  view.width_px = 640;
  view.height_px = 360;
  const render::Camera still = cameraFor(view, standardBox());
  view.pan_x = 0.5;
  view.pan_y = -1.0;
  const render::Camera panned = cameraFor(view, standardBox());
  // The same direction and distance; the target moved by 0.5 half heights right, 1 down.
  EXPECT_NEAR(glm::length(panned.viewDirection() - still.viewDirection()), 0.0, 1e-12);
  const sim::Vec3 shift = panned.target_mm - still.target_mm;
  EXPECT_NEAR(glm::length((panned.eye_mm - still.eye_mm) - shift), 0.0, kTolMm);
  const sim::Vec3 forward = still.viewDirection();
  const sim::Vec3 right = glm::normalize(glm::cross(forward, still.up));
  const sim::Vec3 up = glm::cross(right, forward);
  const double half_height =
      glm::length(still.target_mm - still.eye_mm) * std::tan(0.5 * still.vertical_fov_rad);
  EXPECT_NEAR(glm::dot(shift, right), 0.5 * half_height, kTolMm);
  EXPECT_NEAR(glm::dot(shift, up), -1.0 * half_height, kTolMm);
  EXPECT_NEAR(glm::dot(shift, forward), 0.0, kTolMm);
  // The target, panned up one half height, projects to the top edge of the old view.
  const glm::dvec4 clip =
      still.viewProjection() * glm::dvec4(still.target_mm + up * half_height, 1);
  EXPECT_NEAR(clip.y / clip.w, 1.0, 1e-9);
}

TEST(CameraFor, AlongTheSpindleLooksDownItsAxisAtTheFramingDistance) {
  ViewSettings view;
  const render::Camera iso = cameraFor(view, standardBox());
  ASSERT_TRUE(applyQuery({{"view", "spindle"}}, view));
  EXPECT_TRUE(view.along_spindle);
  const render::Camera along_x = cameraFor(view, standardBox(), sim::Vec3(1, 0, 0));
  EXPECT_NEAR(glm::length(along_x.viewDirection() - sim::Vec3(-1, 0, 0)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(along_x.target_mm - iso.target_mm), 0.0, kTolMm);
  EXPECT_NEAR(glm::length(along_x.eye_mm - along_x.target_mm),
              glm::length(iso.eye_mm - iso.target_mm), kTolMm);
  EXPECT_NEAR(glm::dot(along_x.up, sim::Vec3(0, 0, 1)), 1.0, 1e-12);
  // Along z (a milling spindle, or a lathe's along z): from above, with +y up the image.
  const render::Camera along_z = cameraFor(view, standardBox(), sim::Vec3(0, 0, 1));
  EXPECT_NEAR(glm::length(along_z.viewDirection() - sim::Vec3(0, 0, -1)), 0.0, 1e-12);
  EXPECT_NEAR(glm::dot(along_z.up, sim::Vec3(0, 1, 0)), 1.0, 1e-12);
  // Another preset takes it back.
  ASSERT_TRUE(applyQuery({{"view", "front"}}, view));
  EXPECT_FALSE(view.along_spindle);
  EXPECT_EQ(view.preset, render::ViewPreset::Front);
}

TEST(CameraFor, SpindleAxisIsTheFirstRevolvingProcesssElseZ) {
  sim::Scene milling;
  EXPECT_EQ(spindleAxis(milling), sim::Vec3(0, 0, 1));
  sim::Scene lathe;
  sim::Process p;
  p.turning.emplace();
  p.turning->pass.axis = 0;
  lathe.processes.push_back(p);
  EXPECT_EQ(spindleAxis(lathe), sim::Vec3(1, 0, 0));
}

TEST(CameraFor, PanAndSpindleAreCheckedLikeTheOtherKeys) {
  ViewSettings view;
  auto s = applyJson(boost::json::parse(R"({"pan_x": 25})").as_object(), view);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().message, "pan_x: 25 is outside -20 ... 20");
  s = applyJson(boost::json::parse(R"({"pan_y": "up"})").as_object(), view);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("pan_y"), std::string::npos);
  s = applyQuery({{"view", "sideways"}}, view);
  ASSERT_FALSE(s);
  EXPECT_NE(s.error().message.find("or spindle"), std::string::npos) << s.error().message;
  ASSERT_TRUE(applyJson(boost::json::parse(R"({"pan_x": -1.5, "pan_y": 2})").as_object(), view));
  EXPECT_DOUBLE_EQ(view.pan_x, -1.5);
  EXPECT_DOUBLE_EQ(view.pan_y, 2.0);
}

}  // namespace
}  // namespace dextwin::server
