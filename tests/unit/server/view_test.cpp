// A viewer's text message (/ws): its view keys applied to the current view, "params" taken apart
// for the session, and each kind of bad message answered with the error that names it.
#include "view.h"

#include <gtest/gtest.h>
#include <boost/json/serialize.hpp>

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
