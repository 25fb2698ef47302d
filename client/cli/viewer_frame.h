// ViewerFrame: a frame message of the viewer WebSocket (/ws) as the client reads it — the
// little-endian "DXTF" header README.md describes (frame number, scene version, last sample
// sequence, size, codec, quality, render and encode time, sample-to-frame latency), then the
// image. The server writes it (server/src/frame_header.h); the client reads its own copy of the
// layout, as the browser page does, and a test holds the two to each other.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace dextwin::cli {

inline constexpr std::size_t kViewerFrameHeaderBytes = 56;  // version 1's; a later one may grow
inline constexpr std::uint8_t kViewerCodecJpeg = 1;

struct ViewerFrame {
  std::uint64_t frame_number = 0;   // per viewer, from 1
  std::uint64_t scene_version = 0;  // the version of the session the frame shows
  std::uint64_t last_sequence = 0;  // the last sample batch's sequence it shows
  std::uint16_t width_px = 0, height_px = 0;
  std::uint8_t codec = 0;  // kViewerCodecJpeg
  std::uint8_t quality = 0;
  std::uint32_t render_us = 0, encode_us = 0;
  std::uint64_t latency_us = 0;  // from that batch's arrival to the encoded frame (0: none)
  std::string_view image;        // into the message
};

// The frame of `message`; nullopt when it is too short, the magic is not "DXTF", the header
// version is 0 or its size is below version 1's. The image starts at the size the header gives.
std::optional<ViewerFrame> readViewerFrame(std::string_view message);

}  // namespace dextwin::cli
