// The CLI's reader of /ws frames against the server's writer of their header: every field read
// back as written, the image after the header, and messages that are not frames refused.
#include "viewer_frame.h"

#include "frame_header.h"

#include <gtest/gtest.h>

#include <array>
#include <string>

namespace dextwin::cli {
namespace {

std::string message(const server::FrameHeader& h, const std::string& image) {
  std::array<std::uint8_t, server::kFrameHeaderBytes> bytes{};
  server::writeFrameHeader(h, bytes);
  return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size()) + image;
}

TEST(CliViewerFrame, ReadsWhatTheServerWrites) {
  static_assert(kViewerFrameHeaderBytes == server::kFrameHeaderBytes);
  server::FrameHeader h;
  h.frame_number = 0x0102030405060708ull;
  h.scene_version = 4321;
  h.last_sequence = 0xfedcba9876543210ull;
  h.width = 1920;
  h.height = 1080;
  h.codec = server::kCodecJpeg;
  h.quality = 90;
  h.render_us = 123456;
  h.encode_us = 0x89abcdefu;
  h.latency_us = 987654321012ull;
  const std::string bytes = message(h, "\xff\xd8 a jpeg");
  const auto f = readViewerFrame(bytes);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->frame_number, h.frame_number);
  EXPECT_EQ(f->scene_version, h.scene_version);
  EXPECT_EQ(f->last_sequence, h.last_sequence);
  EXPECT_EQ(f->width_px, h.width);
  EXPECT_EQ(f->height_px, h.height);
  EXPECT_EQ(f->codec, kViewerCodecJpeg);
  EXPECT_EQ(f->quality, h.quality);
  EXPECT_EQ(f->render_us, h.render_us);
  EXPECT_EQ(f->encode_us, h.encode_us);
  EXPECT_EQ(f->latency_us, h.latency_us);
  EXPECT_EQ(f->image, "\xff\xd8 a jpeg");
}

TEST(CliViewerFrame, RefusesWhatIsNotAFrame) {
  server::FrameHeader h;
  h.frame_number = 1;
  const std::string good = message(h, "jpeg");
  ASSERT_TRUE(readViewerFrame(good));
  EXPECT_FALSE(readViewerFrame(""));
  EXPECT_FALSE(readViewerFrame(good.substr(0, kViewerFrameHeaderBytes - 1)));  // too short
  EXPECT_FALSE(readViewerFrame("{\"error\": {\"code\": \"bad_view\"}}"));      // a text reply
  std::string magic = good;
  magic[0] = 'X';
  EXPECT_FALSE(readViewerFrame(magic));
  std::string version = good;
  version[4] = version[5] = 0;
  EXPECT_FALSE(readViewerFrame(version));
  std::string size = good;
  size[6] = 40;  // smaller than version 1's header
  size[7] = 0;
  EXPECT_FALSE(readViewerFrame(size));
}

}  // namespace
}  // namespace dextwin::cli
