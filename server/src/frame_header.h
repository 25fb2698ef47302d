// The header before every frame a viewer receives on /ws (DESIGN.md): fixed size, little-endian.
//
//   offset size  field
//        0    4  magic "DXTF"
//        4    2  header version (1)
//        6    2  header size in bytes (56); the image starts here
//        8    8  frame number (per viewer, from 1)
//       16    8  scene version the frame shows
//       24    8  the last sample-batch sequence the frame shows
//       32    2  width, pixels
//       34    2  height, pixels
//       36    1  codec: 1 JPEG
//       37    1  JPEG quality
//       38    2  reserved, 0
//       40    4  render time, microseconds
//       44    4  encode time, microseconds
//       48    8  latency, microseconds: from the arrival of that batch to the encoded frame (0:
//       none)
//
// Internal to dextwin_server; the browser client reads the same layout.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

namespace dextwin::server {

inline constexpr std::uint16_t kFrameHeaderVersion = 1;
inline constexpr std::size_t kFrameHeaderBytes = 56;
inline constexpr std::uint8_t kCodecJpeg = 1;

struct FrameHeader {
  std::uint64_t frame_number = 0;
  std::uint64_t scene_version = 0;
  std::uint64_t last_sequence = 0;
  std::uint16_t width = 0, height = 0;
  std::uint8_t codec = kCodecJpeg;
  std::uint8_t quality = 0;
  std::uint32_t render_us = 0, encode_us = 0;
  std::uint64_t latency_us = 0;

  bool operator==(const FrameHeader&) const = default;
};

// Writes the header into out[0 .. kFrameHeaderBytes).
void writeFrameHeader(const FrameHeader& header, std::span<std::uint8_t, kFrameHeaderBytes> out);
// The header of a message; nullopt when it is too short, or the magic, version or size differ.
std::optional<FrameHeader> readFrameHeader(std::span<const std::uint8_t> message);

}  // namespace dextwin::server
